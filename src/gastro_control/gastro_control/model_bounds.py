"""How far each channel's plant may be from the model the health monitor uses (pure, no rclpy).

The health checks compare what a bellows shows with what its commands can explain, so every
threshold rests on how well the model is known. :func:`model_intervals` states it per channel,
from the rig file:

* **Without an identified model** (no ``channels.<ch>.identified``, or one without ``ci95``):
  the envelope every default must survive (docs/health.md, DESIGN.md section 9): stiffness and
  damping within +-:data:`ENVELOPE_SPREAD` (30 %) of the model, the pneumatic lag off by up to
  ``health.lag_uncertainty_s``. Wide and safe.
* **With identified 95 % intervals** (``ci95``, written by ``identify``): the spread of k and
  c is :data:`CI_FACTOR` x the relative half-width, never below :data:`IDENTIFIED_FLOOR`
  (what drifts between identification and use: temperature, wear, the bellows seating), and
  wider than the envelope where the interval is wider (a fit identify calls poor keeps
  :data:`POOR_FIT_FLOOR` and narrows neither the area nor the lag); the lag's spread likewise
  from the half-widths of the lag and the dead time (floor :data:`LAG_FLOOR_S`). k and c are fitted
  against the rig's effective area, so the area's own error is inside them: the pressure
  force keeps :data:`IDENTIFIED_FLOOR` (the regulators' linearity and hysteresis).

What identification cannot remove stays in every bound: food in the lumen stiffens a bellows
(up to +28 % of k at 80 ml), the viscoelastic branch, the rest of ``model_force_uncertainty``
beyond the envelope's spread (``u_k = model_force_uncertainty - ENVELOPE_SPREAD + spread_k``).

:class:`PressureEnvelope` bounds the chamber pressure from the commands alone: whatever the lag
(up to the slowest plausible) and the delay (dead time, the sensor chain's filter, a late tick),
a first-order pneumatic path never leaves the band it runs forward in time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gastro_description.rig import Rig

__all__ = [
    'CI_FACTOR',
    'DELAY_ALLOWANCE_S',
    'ENVELOPE_DEAD_TIME_S',
    'ENVELOPE_SPREAD',
    'IDENTIFIED_FLOOR',
    'LAG_FLOOR_S',
    'POOR_FIT_FLOOR',
    'ModelIntervals',
    'PressureEnvelope',
    'SENSOR_DELAY_S',
    'model_intervals',
]

#: the envelope's spread of stiffness and damping about Table 3 (DESIGN.md section 9: +-30 %)
ENVELOPE_SPREAD = 0.3
#: an identified interval counts this many times its 95 % half-width: identify's intervals were
#: measured to miss the truth by up to about twice their width (issue 24), so the bound takes
#: twice theirs rather than trusting them as stated
CI_FACTOR = 2.0
#: the least relative spread an identified k or c keeps (drift between identification and use)
IDENTIFIED_FLOOR = 0.1
#: the least relative spread of a fit identify calls poor (held-out NRMSE above its bar): its k
#: came out 15 % below the plant's with a +-0.7 % interval on the envelope's noisiest corner
#: (bench/results.md, health benchmark, region P identified); such a fit narrows nothing else
POOR_FIT_FLOOR = 0.2
#: the least lag spread an identified pneumatic path keeps (s)
LAG_FLOOR_S = 0.02
#: the envelope's longest pneumatic dead time (DESIGN.md section 9: 0-30 ms)
ENVELOPE_DEAD_TIME_S = 0.030
#: the delay from a reading's instant to the reading that shows it, beyond the pneumatics: the
#: sensors node's 10 Hz order-2 low-pass (group delay ~23 ms), a tick up to 20 ms late
SENSOR_DELAY_S = 0.045
#: the longest delay from a command to the reading that shows its effect, beyond the lag
DELAY_ALLOWANCE_S = ENVELOPE_DEAD_TIME_S + SENSOR_DELAY_S


@dataclass(frozen=True)
class ModelIntervals:
    """Per channel (arrays in the rig's channel order): the relative spread of k and c the
    plant may have about the monitor's model, the relative error of its pressure force A p,
    the largest error of the monitor's lag (s), the slowest plausible pressure lag (s), the
    longest delay (s), and where they come from."""

    stiffness_spread: np.ndarray
    damping_spread: np.ndarray
    area_uncertainty: np.ndarray
    lag_uncertainty_s: np.ndarray
    lag_max_s: np.ndarray
    delay_max_s: float
    source: tuple[str, ...]

    def force_uncertainty(self, model_force_uncertainty: float) -> tuple[np.ndarray, np.ndarray]:
        """(u_k, u_c): the relative error of the spring and of the damper force, per channel:
        the rig file's ``model_force_uncertainty`` with the envelope's spread replaced by this
        channel's (wider where identification is uncertain, narrower where it is sharp)."""
        rest = max(model_force_uncertainty - ENVELOPE_SPREAD, 0.0)
        return rest + self.stiffness_spread, rest + self.damping_spread


def model_intervals(rig: Rig) -> ModelIntervals:
    """The intervals of every channel of ``rig`` (see the module doc)."""
    s = rig.health
    stiffness, damping, area, lag_unc, lag_max, sources = [], [], [], [], [], []
    delay = DELAY_ALLOWANCE_S
    for channel in rig.channels:
        model = channel.identified
        half = dict(model.ci95) if model is not None else {}
        if model is None or not {'k_t_n_per_m', 'c_t_ns_per_m'} <= half.keys():
            stiffness.append(ENVELOPE_SPREAD)
            damping.append(ENVELOPE_SPREAD)
            area.append(s.area_uncertainty)
            lag = model.lag_s + model.dead_time_s if model is not None else (
                s.pressure_time_constant_s)
            lag_unc.append(s.lag_uncertainty_s)
            # the monitor's lag stands for lag + dead time; the envelope's delay carries the
            # dead time, so its lag is the rest
            lag_max.append(lag + s.lag_uncertainty_s - ENVELOPE_DEAD_TIME_S)
            sources.append('envelope (no identified intervals)' if model is not None
                           else 'envelope (not identified)')
            continue
        good = model.quality == 'good'
        floor = IDENTIFIED_FLOOR if good else POOR_FIT_FLOOR
        stiffness.append(_spread(half['k_t_n_per_m'], model.k_t_n_per_m, floor))
        damping.append(_spread(half['c_t_ns_per_m'], model.c_t_ns_per_m, floor))
        # identify fits k and c against the rig's effective area: the area's error (and the
        # regulators' gain) is inside them, where the fit is good; the regulators' linearity
        # and hysteresis stay
        area.append(min(s.area_uncertainty, IDENTIFIED_FLOOR) if good else s.area_uncertainty)
        lag_half = half.get('lag_s', math.nan) + half.get('dead_time_s', 0.0)
        spread_s = (max(LAG_FLOOR_S if good else s.lag_uncertainty_s, CI_FACTOR * lag_half)
                    if math.isfinite(lag_half) else s.lag_uncertainty_s)
        lag_unc.append(spread_s)
        # a second lag (lag_product_s2) slows the tail by about its product over the lag
        second = model.lag_product_s2 / max(model.lag_s, 1e-3)
        lag_max.append(model.lag_s + second + spread_s)
        dead_high = model.dead_time_s + CI_FACTOR * half.get('dead_time_s', 0.0)
        delay = max(delay, dead_high + SENSOR_DELAY_S)
        sources.append('rig file ci95 (identify)')
    return ModelIntervals(
        stiffness_spread=np.array(stiffness), damping_spread=np.array(damping),
        area_uncertainty=np.array(area),
        lag_uncertainty_s=np.array(lag_unc), lag_max_s=np.maximum(np.array(lag_max), 1e-3),
        delay_max_s=float(delay), source=tuple(sources))


def _spread(half_width: float, value: float, floor: float) -> float:
    if not (math.isfinite(half_width) and math.isfinite(value) and value > 0.0):
        return ENVELOPE_SPREAD
    return max(floor, CI_FACTOR * abs(half_width) / value)


class PressureEnvelope:
    """The highest and the lowest chamber pressure each channel can have, from its commands.

    A first-order path ``tau p' = c(t - d) - p`` with ``tau <= lag_max_s`` and
    ``d <= delay_s`` keeps ``p`` below ``high``: ``high`` jumps up to the largest command in
    force over the last ``delay_s`` (and the step since the previous tick) at once and decays
    toward it no faster than ``lag_max_s`` allows
    (at ``p = high > h``, ``p' <= (h - p) / tau <= (h - high) / lag_max``), and likewise above
    ``low``. It starts at the regulators' full range (the chamber's state is not known).
    """

    def __init__(self, lag_max_s: np.ndarray, delay_s: float, *, low_pa: float,
                 high_pa: float) -> None:
        self.lag_max_s = np.asarray(lag_max_s, dtype=float)
        self.delay_s = float(delay_s)
        count = len(self.lag_max_s)
        self._full = (float(low_pa), float(high_pa))
        self.high = np.full(count, float(high_pa))
        self.low = np.full(count, float(low_pa))
        self._t: float | None = None
        self._history_t = np.empty(0)
        self._history_c = np.empty((0, count))

    def reset(self) -> None:
        self.high[:] = self._full[1]
        self.low[:] = self._full[0]
        self._t = None
        self._history_t = np.empty(0)
        self._history_c = np.empty((0, len(self.lag_max_s)))

    def update(self, t_s: np.ndarray, commanded_pa: np.ndarray, *,
               extra_delay_s: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Take n ticks (``t_s`` (n,), ``commanded_pa`` (n, channels), the signed command sent
        at each); returns (high, low), each (n, channels), after each tick. ``extra_delay_s``
        (n,): transport delay measured at each tick beyond ``delay_s`` (a loaded computer)."""
        t = np.asarray(t_s, dtype=float)
        commanded = np.asarray(commanded_pa, dtype=float)
        if len(t) == 0:
            return np.empty_like(commanded), np.empty_like(commanded)
        extra = (np.zeros(len(t)) if extra_delay_s is None
                 else np.maximum(np.asarray(extra_delay_s, dtype=float), 0.0))
        times = np.concatenate((self._history_t, t))
        rows = np.vstack((self._history_c, commanded))
        offset = len(self._history_t)
        # over the step from the previous tick to this one, the chamber follows commands in
        # force from ``delay_s`` before the previous tick on (a command holds until the next)
        previous = np.concatenate(([self._t if self._t is not None else t[0]], t[:-1]))
        delay = self.delay_s + extra
        first = np.maximum(np.searchsorted(times, previous - delay, side='right') - 1, 0)
        high_out = np.empty_like(commanded)
        low_out = np.empty_like(commanded)
        for k in range(len(t)):
            recent = rows[first[k]:offset + k + 1]
            top, bottom = recent.max(axis=0), recent.min(axis=0)
            if self._t is not None and t[k] > self._t:
                decay = np.exp(-(t[k] - self._t) / self.lag_max_s)
                self.high = np.maximum(top, top + (self.high - top) * decay)
                self.low = np.minimum(bottom, bottom + (self.low - bottom) * decay)
            else:
                self.high = np.maximum(self.high, top)
                self.low = np.minimum(self.low, bottom)
            self._t = float(t[k]) if self._t is None else max(self._t, float(t[k]))
            high_out[k], low_out[k] = self.high, self.low
        # keep the command in force delay_s (and up to 1 s of measured delay) before the last
        # tick, and every later one
        start = max(int(np.searchsorted(times, times[-1] - self.delay_s - 1.0, side='right'))
                    - 1, 0)
        self._history_t, self._history_c = times[start:], rows[start:]
        return high_out, low_out
