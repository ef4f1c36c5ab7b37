"""Force -> pressure / vacuum commands per channel (pure, no rclpy).

The control force u (N, per bellows) acts through the bellows' effective area A (per channel,
``rig.channels[i].effective_area_m2``): the gauge pressure asked of the channel is u / A. The
pressure line can only push (>= 0 Pa), the vacuum line only pull (<= 0 Pa), and the 3/2 solenoid
connects one of them, so each channel is on one *line* at a time. Which one (the *rule*):

* ``feedforward`` (the engineered profile's): by the force the reference itself needs, the
  nominal model's m a_ref + c v_ref + k x_ref (:func:`reference_force_n`). It is known ahead,
  smooth and free of sensor noise, so a noisy reading cannot flip the line (issue 25: 0.1 mm of
  noise made the feedback total cross zero ~100 times a second). Hysteresis: the line changes
  only for a reference force the other line's regulator can produce (beyond
  ``pneumatics.pressure_regulator_min_pa`` / ``vacuum_regulator_min_pa`` times the area; a
  smaller demand is vented by the regulator, so it never justifies a switch). A sawtooth's
  fast return asks -30 N of the reference: it switches at once. A channel on no line yet
  inside that band picks its line by the ``force`` rule;
* ``force``: pressure line when u > +deadband, vacuum line when u < -deadband;
* ``measurement`` (the paper, Fig. 5c): pressure line when the measured displacement is above
  neutral + deadband, vacuum line when below neutral - deadband; a channel on no line yet
  inside the band picks its line by the force rule, so a bellows resting at 6 mm can leave it.

Inside a rule's band the channel stays on the line it is on. **Minimum dwell** (every rule): a
channel leaves a line only after holding it ``min_dwell_s`` (default the rig's
``pneumatics.solenoid_min_dwell_s``, the valve's switching time over
``gastro_description.rig.MAX_SWITCHING_SHARE``: 1 s for a 20 ms valve), so no solenoid toggles
more than once a second whatever the rule and the noise. Taking a line from none (start, or back
from a fault) and dropping it (invalid channel) never wait; a clock that jumps back ends the
wait. The actuation's safety core keeps a dwell of its own as the last net.

On its line the command is the force's part that line can produce (a pull asked on the
pressure line commands 0 Pa), clamped at ``rig.limits`` (pressure_max_pa, vacuum_min_pa).
Invalid channels command 0 / 0 and lose their line. There is no integrator anywhere in the
laws, so saturation cannot wind anything up; the reported force is what the clamped command
produces (u = A p), which is what the plant receives.

One source: :func:`allocate_channel` is the arithmetic of one channel, compiled by numba when it
is there (``GASTRO_NUMBA=0`` turns it off); :class:`ForceAllocator` calls it per channel and the
controller's compiled tick (:func:`gastro_control.controllers.controller_tick_loops`) calls the
very same function inside its loop. Its interpreted form is ``allocate_channel.py_func``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gastro_control.config import SWITCHING_RULES
from gastro_description.kernels import load_numba, numpy_rounding_jit
from gastro_description.rig import Rig

__all__ = [
    'ALLOCATION_SETTINGS',
    'LINE_NONE',
    'LINE_PRESSURE',
    'LINE_VACUUM',
    'RULE_CODES',
    'Allocation',
    'ForceAllocator',
    'allocate_channel',
    'reference_force_n',
]

LINE_NONE = 0
LINE_PRESSURE = 1
LINE_VACUUM = -1

#: each rule's code in the settings array
RULE_CODES = {'measurement': 0.0, 'force': 1.0, 'feedforward': 2.0}
_RULE_MEASUREMENT, _RULE_FORCE, _RULE_FEEDFORWARD = 0.0, 1.0, 2.0
# the settings array (ForceAllocator.settings; the controller's compiled tick carries a copy)
(_A_RULE, _A_NEUTRAL, _A_FORCE_DEADBAND, _A_MEASUREMENT_DEADBAND, _A_PRESSURE_SWITCH_MIN,
 _A_VACUUM_SWITCH_MIN, _A_MIN_DWELL, _A_PRESSURE_MAX, _A_VACUUM_MIN) = range(9)
#: the length of the settings array
ALLOCATION_SETTINGS = 9


def _reference_force_n(mass, k_t, c_t, position_mm, velocity_mm_s, acceleration_mm_s2):
    """The force (N) that makes the nominal bellows follow the reference exactly: m a + c v +
    k x in the controllers' units (mm, N). Scalars (compiled) or arrays (``.py_func``)."""
    return mass * acceleration_mm_s2 + c_t * velocity_mm_s + k_t * position_mm


def _by_force(line: int, force_n: float, deadband_n: float) -> int:
    if force_n > deadband_n:
        return LINE_PRESSURE
    if force_n < -deadband_n:
        return LINE_VACUUM
    return line


def _allocate_channel(t_s, settings, area_m2, line, line_since_s, force_n, feedforward_n,
                      measured_m, valid):
    """One channel's line and commands at time ``t_s`` (s).

    ``settings``: see :attr:`ForceAllocator.settings`; ``line`` and ``line_since_s`` the
    channel's line and since when it holds it (NaN: not known); ``force_n`` the force asked,
    ``feedforward_n`` the reference's force (:func:`reference_force_n`; read by the
    feedforward rule only), ``measured_m`` the sensed displacement (the measurement rule).
    Returns (line, line_since_s, pressure_pa, vacuum_pa, saturated)."""
    valid = valid and math.isfinite(force_n)
    rule = settings[_A_RULE]
    force_deadband_n = settings[_A_FORCE_DEADBAND]
    wanted = line
    if rule == _RULE_FEEDFORWARD:
        if feedforward_n > settings[_A_PRESSURE_SWITCH_MIN] * area_m2:
            wanted = LINE_PRESSURE
        elif feedforward_n < settings[_A_VACUUM_SWITCH_MIN] * area_m2:
            wanted = LINE_VACUUM
        elif line == LINE_NONE:
            wanted = _by_force(line, force_n, force_deadband_n)
    elif rule == _RULE_MEASUREMENT:
        neutral_m, band_m = settings[_A_NEUTRAL], settings[_A_MEASUREMENT_DEADBAND]
        if measured_m > neutral_m + band_m:
            wanted = LINE_PRESSURE
        elif measured_m < neutral_m - band_m:
            wanted = LINE_VACUUM
        elif line == LINE_NONE:
            wanted = _by_force(line, force_n, force_deadband_n)
    else:
        wanted = _by_force(line, force_n, force_deadband_n)
    if not valid:
        wanted = LINE_NONE
    if wanted != line:
        held_s = t_s - line_since_s
        # (NaN since: never held; held_s < 0: the clock jumped back, the wait means nothing)
        if (line == LINE_NONE or wanted == LINE_NONE
                or not (0.0 <= held_s < settings[_A_MIN_DWELL])):
            if wanted != LINE_NONE:
                line_since_s = t_s
            line = wanted
    demand_pa = (force_n if valid else 0.0) / area_m2
    pressure_max_pa, vacuum_min_pa = settings[_A_PRESSURE_MAX], settings[_A_VACUUM_MIN]
    pressure = min(max(demand_pa, 0.0), pressure_max_pa) if line == LINE_PRESSURE else 0.0
    vacuum = min(max(demand_pa, vacuum_min_pa), 0.0) if line == LINE_VACUUM else 0.0
    saturated = valid and (demand_pa > pressure_max_pa and line == LINE_PRESSURE
                           or demand_pa < vacuum_min_pa and line == LINE_VACUUM)
    # +0.0 turns a -0.0 into 0.0 so the wire never carries a negative zero pressure.
    return line, line_since_s, pressure + 0.0, vacuum + 0.0, saturated


_NUMBA = load_numba()
if _NUMBA is not None:
    _jit = numpy_rounding_jit(_NUMBA)
    _by_force = _jit(_by_force)
    #: one channel's allocation (compiled; ``.py_func`` is the same arithmetic interpreted)
    allocate_channel = _jit(_allocate_channel)
    #: the reference's force (compiled for scalars; ``.py_func`` takes arrays too)
    reference_force_n = _jit(_reference_force_n)
else:
    allocate_channel = _allocate_channel
    reference_force_n = _reference_force_n
    allocate_channel.py_func = _allocate_channel
    reference_force_n.py_func = _reference_force_n


@dataclass(frozen=True)
class Allocation:
    """Commands of one tick, per channel."""

    pressure_cmd_pa: np.ndarray
    vacuum_cmd_pa: np.ndarray
    applied_force_n: np.ndarray
    line: np.ndarray
    saturated: np.ndarray


class ForceAllocator:
    """Turns per-channel forces into pressure / vacuum commands: line rule, hysteresis, dwell."""

    def __init__(self, rig: Rig, *, rule: str, force_deadband_n: float,
                 measurement_deadband_m: float, min_dwell_s: float | None = None) -> None:
        """``min_dwell_s``: how long a line is held at least (default the rig's
        ``pneumatics.solenoid_min_dwell_s``; 0 switches at every tick the rule asks)."""
        pneumatics = rig.pneumatics
        self.area_m2 = np.array([channel.effective_area_m2 for channel in rig.channels])
        #: the rule's settings, see :func:`allocate_channel` (the compiled tick takes a copy)
        self.settings = np.zeros(ALLOCATION_SETTINGS)
        self.settings[_A_NEUTRAL] = rig.course.neutral_m
        self.settings[_A_PRESSURE_SWITCH_MIN] = pneumatics.pressure_regulator_min_pa
        self.settings[_A_VACUUM_SWITCH_MIN] = pneumatics.vacuum_regulator_min_pa
        self.settings[_A_PRESSURE_MAX] = rig.limits.pressure_max_pa
        self.settings[_A_VACUUM_MIN] = rig.limits.vacuum_min_pa
        self.retune(rule=rule, force_deadband_n=force_deadband_n,
                    measurement_deadband_m=measurement_deadband_m,
                    min_dwell_s=(pneumatics.solenoid_min_dwell_s if min_dwell_s is None
                                 else min_dwell_s))
        self._line = np.full(len(rig.channels), LINE_NONE, dtype=np.int64)
        self._line_since_s = np.full(len(rig.channels), math.nan)

    def retune(self, *, rule: str, force_deadband_n: float, measurement_deadband_m: float,
               min_dwell_s: float | None = None) -> None:
        """New rule and deadbands (and dwell, when given) from the next tick on; the channels
        keep their lines and how long they have held them."""
        if rule not in SWITCHING_RULES:
            raise ValueError(f'switching rule must be one of {SWITCHING_RULES}, got {rule!r}')
        if force_deadband_n < 0.0 or measurement_deadband_m < 0.0:
            raise ValueError('deadbands must be >= 0')
        if min_dwell_s is not None and not (math.isfinite(min_dwell_s) and min_dwell_s >= 0.0):
            raise ValueError(f'min_dwell_s must be finite and >= 0, got {min_dwell_s!r}')
        self.rule = rule
        self.settings[_A_RULE] = RULE_CODES[rule]
        self.settings[_A_FORCE_DEADBAND] = float(force_deadband_n)
        self.settings[_A_MEASUREMENT_DEADBAND] = float(measurement_deadband_m)
        if min_dwell_s is not None:
            self.settings[_A_MIN_DWELL] = float(min_dwell_s)

    @property
    def force_deadband_n(self) -> float:
        return float(self.settings[_A_FORCE_DEADBAND])

    @property
    def measurement_deadband_m(self) -> float:
        return float(self.settings[_A_MEASUREMENT_DEADBAND])

    @property
    def min_dwell_s(self) -> float:
        return float(self.settings[_A_MIN_DWELL])

    @property
    def neutral_m(self) -> float:
        return float(self.settings[_A_NEUTRAL])

    @property
    def pressure_max_pa(self) -> float:
        return float(self.settings[_A_PRESSURE_MAX])

    @property
    def vacuum_min_pa(self) -> float:
        return float(self.settings[_A_VACUUM_MIN])

    @property
    def line(self) -> np.ndarray:
        return self._line.copy()

    @property
    def line_since_s(self) -> np.ndarray:
        """Since when (s) each channel holds its line (NaN: not known)."""
        return self._line_since_s.copy()

    def reset(self) -> None:
        self._line[:] = LINE_NONE
        self._line_since_s[:] = math.nan

    def restore_lines(self, line: np.ndarray, line_since_s: np.ndarray | None = None) -> None:
        """Take over another allocator's line state (a retune must not move the solenoids)."""
        line = np.asarray(line)
        if line.shape != self._line.shape or not np.all(np.isin(line, (-1, 0, 1))):
            raise ValueError(f'line state must be {self._line.shape} of -1/0/1, got {line}')
        since = (np.full(self._line.shape, math.nan) if line_since_s is None
                 else np.asarray(line_since_s, dtype=float))
        if since.shape != self._line.shape:
            raise ValueError(f'line_since_s must be {self._line.shape}, got {since.shape}')
        self._line = line.astype(np.int64)
        self._line_since_s = since.copy()

    def allocate(self, t_s: float, force_n: np.ndarray, measured_m: np.ndarray,
                 valid: np.ndarray, *, feedforward_n: np.ndarray | None = None) -> Allocation:
        """Commands at time ``t_s`` (s) for the forces asked (N), the sensed displacements
        (m) and validity per channel; ``feedforward_n``: the reference's force per channel
        (:func:`reference_force_n`), required by the feedforward rule."""
        channels = self._line.shape[0]
        force_n = np.asarray(force_n, dtype=float)
        measured_m = np.asarray(measured_m, dtype=float)
        valid = np.asarray(valid, dtype=bool)
        if feedforward_n is None:
            if self.rule == 'feedforward':
                raise ValueError('the feedforward rule needs feedforward_n (the reference\'s '
                                 'force per channel)')
            feedforward_n = np.zeros(channels)
        feedforward_n = np.asarray(feedforward_n, dtype=float)
        for name, values in (('force_n', force_n), ('measured_m', measured_m),
                             ('valid', valid), ('feedforward_n', feedforward_n)):
            if values.shape != (channels,):
                raise ValueError(f'{name} must have one value per channel ({channels}), got '
                                 f'{values.shape}')
        t = float(t_s)
        pressure, vacuum = np.empty(channels), np.empty(channels)
        saturated = np.empty(channels, dtype=bool)
        settings, area = self.settings, self.area_m2
        for i in range(channels):
            (self._line[i], self._line_since_s[i], pressure[i], vacuum[i],
             saturated[i]) = allocate_channel(
                t, settings, area[i], self._line[i], self._line_since_s[i], force_n[i],
                feedforward_n[i], measured_m[i], bool(valid[i]))
        return Allocation(pressure_cmd_pa=pressure, vacuum_cmd_pa=vacuum,
                          applied_force_n=(pressure + vacuum) * area,
                          line=self._line.copy(), saturated=saturated)
