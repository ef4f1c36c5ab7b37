"""Error-rate estimation from position-only measurements (pure, no rclpy).

The rig measures displacement only. The controllers need the rate of the tracking error
e = y - r_ref. The reference's own velocity is known exactly (it comes with the reference), so
only the deviation is estimated: a first-order low-pass on the backward difference of e,

    edot_k = a edot_{k-1} + (1 - a) (e_k - e_{k-1}) / dt_k,   a = exp(-dt_k / tau_f)

and the velocity estimate is r_ref_dot + edot. Why this filter and the default tau_f = 1 s:

* The bellows' velocity follows the force within m / c_t = 1 us, so at the 5 ms control step the
  plant has no inertia left: velocity feedback with gain K_v acts like an algebraic loop. With a
  raw backward difference the sampled loop is unstable as soon as K_v > c_t (the FH-SDRE's K_v
  with the paper's weights is 9 N.s/mm, the PD's kd = 1 N.s/mm sits exactly at the edge); the
  low-pass bounds the difference's gain at high frequency. On the nominal model the sampled loop
  with the FH-SDRE gains is stable while dt / tau_f <~ 0.2 (tau_f >= 0.05 s at 200 Hz).
* On the simulator's truth plant (regulator lag, sensor noise, hysteresis; gastro_sim's batch
  runner, 40 s of the paper's wave) the rate feedback is what hurts: FH-SDRE's mean RMSE was
  0.69 / 0.30 / 0.10 / 0.06 mm with tau_f = 0.1 / 0.5 / 1 / 2 s (saturating 28 % of the time at
  0.1 s, never from 1 s on). 1 s keeps most of that gain while the rate still means something
  over a 20 s ACW period (its phase lag at 0.05 Hz is 17 degrees, on the error's rate only: the
  reference's own velocity is fed forward exactly).
* It keeps the sensor's noise out of the derivative.
* Filtering e rather than y means a perfectly tracked reference gives edot = 0 with no lag.

A channel whose measurement is missing (NaN) is re-initialized when it comes back (rate 0), so
a gap never produces a spike. A sample time that did not advance keeps the estimate.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ['ErrorRateEstimator', 'decay_factors']


def decay_factors(exponents: np.ndarray) -> np.ndarray:
    """exp of each exponent, rounded as the C library (and the compiled controller tick) does.

    numpy's own exp on arrays is vectorised and rounds differently in the last bit; the
    controller core's compiled kernel (:mod:`gastro_control.controllers`) and this numpy path
    must give the same numbers. Nearly always every channel has the same sample spacing: one
    exponential then.
    """
    first = exponents[0]
    if (exponents == first).all():
        return np.full(exponents.shape, math.exp(first))
    return np.array([math.exp(value) for value in exponents.tolist()])


class ErrorRateEstimator:
    """Per-channel filtered rate of the tracking error (units of the inputs per second)."""

    def __init__(self, channels: int, *, time_constant_s: float) -> None:
        if time_constant_s < 0.0:
            raise ValueError(f'time constant must be >= 0, got {time_constant_s}')
        self._channels = channels
        self._time_constant_s = float(time_constant_s)
        self.reset()

    @property
    def time_constant_s(self) -> float:
        return self._time_constant_s

    def retune(self, *, time_constant_s: float) -> None:
        """A new filter time constant from the next sample on; the estimate is kept."""
        if time_constant_s < 0.0:
            raise ValueError(f'time constant must be >= 0, got {time_constant_s}')
        self._time_constant_s = float(time_constant_s)

    def reset(self) -> None:
        self._last_error = np.full(self._channels, np.nan)
        self._last_time = np.full(self._channels, np.nan)
        self._rate = np.zeros(self._channels)

    @property
    def rate(self) -> np.ndarray:
        """The latest estimate (0 for a channel with no valid sample yet)."""
        return self._rate.copy()

    def update(self, error: np.ndarray, sample_time_s: np.ndarray) -> np.ndarray:
        """Feed one error sample per channel (NaN = missing) taken at ``sample_time_s``."""
        error = np.asarray(error, dtype=float)
        times = np.asarray(sample_time_s, dtype=float)
        valid = np.isfinite(error) & np.isfinite(times)
        started = valid & np.isfinite(self._last_error)
        dt = np.where(started, times - self._last_time, 0.0)
        advancing = started & (dt > 0.0)
        if np.any(advancing):
            step = dt[advancing]
            if self._time_constant_s > 0.0:
                keep = decay_factors(-step / self._time_constant_s)
            else:
                keep = np.zeros_like(step)
            difference = (error[advancing] - self._last_error[advancing]) / step
            self._rate[advancing] = keep * self._rate[advancing] + (1.0 - keep) * difference
        fresh = valid & ~started
        self._rate[fresh] = 0.0
        self._rate[~valid] = 0.0
        update = valid & (advancing | fresh)
        self._last_error[update] = error[update]
        self._last_time[update] = times[update]
        self._last_error[~valid] = np.nan
        self._last_time[~valid] = np.nan
        return self._rate.copy()
