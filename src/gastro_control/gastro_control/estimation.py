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

One source: the arithmetic is :func:`error_rate_channel` (one channel, plain floats and arrays),
which the controller core's compiled tick (:func:`gastro_control.controllers.controller_tick_loops`)
calls per channel and :class:`ErrorRateEstimator` calls through :func:`error_rate_loops`;
compiled by numba when it is there, else the same functions interpreted. ``test_estimation.py``
checks it against closed forms and scipy's ``lfilter``.
"""

from __future__ import annotations

import math

import numpy as np

from gastro_description.kernels import compiled_or_python

__all__ = ['ErrorRateEstimator', 'error_rate_channel', 'error_rate_loops']


def _error_rate_channel(error: float, when_s: float, time_constant_s: float,
                        last_error: float, last_time: float, rate: float,
                        keep_spacing_s: float, keep_factor: float) -> tuple:
    """One channel's sample ``error`` (NaN = missing) taken at ``when_s``, on its state (last
    error, last sample time, rate): returns the state after it (the rate is the new estimate)
    and ``keep_spacing_s``/``keep_factor`` updated, for the next channel (the last
    exp(-spacing / tau) computed and its spacing: the channels nearly always share one
    spacing, so one exponential a tick, not one a channel).

    Plain floats in and out: compiled callers inline it with no array to reference-count at
    every call (the controller tick calls it once a channel).
    """
    valid = math.isfinite(error) and math.isfinite(when_s)
    started = valid and math.isfinite(last_error)
    spacing = when_s - last_time if started else 0.0
    advancing = started and spacing > 0.0
    if advancing:
        if time_constant_s > 0.0:
            if spacing != keep_spacing_s:
                keep_factor = math.exp(-spacing / time_constant_s)
                keep_spacing_s = spacing
            keep = keep_factor
        else:
            keep = 0.0
        difference = (error - last_error) / spacing
        rate = keep * rate + (1.0 - keep) * difference
    if not valid or not started:
        rate = 0.0
    if valid and (advancing or not started):
        last_error = error
        last_time = when_s
    if not valid:
        last_error = math.nan
        last_time = math.nan
    return last_error, last_time, rate, keep_spacing_s, keep_factor


#: :func:`_error_rate_channel`, compiled when kernels are on (numba calls it from the controller
#: tick), else the function itself
error_rate_channel = compiled_or_python(_error_rate_channel, inline=True)


def _error_rate_loops(error: np.ndarray, when_s: np.ndarray, time_constant_s: float,
                      last_error: np.ndarray, last_time: np.ndarray, rate: np.ndarray) -> None:
    """:func:`error_rate_channel` for every channel, in place."""
    keep_spacing_s = math.nan
    keep_factor = 0.0
    for i in range(error.shape[0]):
        last_error[i], last_time[i], rate[i], keep_spacing_s, keep_factor = error_rate_channel(
            error[i], when_s[i], time_constant_s, last_error[i], last_time[i], rate[i],
            keep_spacing_s, keep_factor)


error_rate_loops = compiled_or_python(
    _error_rate_loops, 'void(f8[::1], f8[::1], f8, f8[::1], f8[::1], f8[::1])')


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
        error = np.ascontiguousarray(error, dtype=float)
        times = np.ascontiguousarray(sample_time_s, dtype=float)
        if error.shape != (self._channels,) or times.shape != (self._channels,):
            raise ValueError(f'error and sample_time_s need one value per channel '
                             f'({self._channels}), got {error.shape} and {times.shape}')
        error_rate_loops(error, times, self._time_constant_s, self._last_error,
                         self._last_time, self._rate)
        return self._rate.copy()
