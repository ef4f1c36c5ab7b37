"""Force -> pressure / vacuum commands per channel (pure, no rclpy).

The control force u (N, per bellows) acts through the bellows' effective area A (per channel,
``rig.channels[i].effective_area_m2``): the gauge pressure asked of the channel is u / A. The
pressure line can only push (>= 0 Pa), the vacuum line only pull (<= 0 Pa), and the 3/2 solenoid
connects one of them, so each channel is on one *line* at a time:

* ``force`` rule: pressure line when u > +deadband, vacuum line when u < -deadband;
* ``measurement`` rule (the paper, Fig. 5c): pressure line when the measured displacement is above
  neutral + deadband, vacuum line when below neutral - deadband.

Inside the deadband the channel stays on the line it is on (hysteresis: no chatter); a channel
on no line yet (start, or back from a fault) inside the measurement rule's band picks its line by
the force rule, so a bellows resting exactly at 6 mm can leave it. On its line the command is the
force's part that line can produce (a pull asked on the pressure line commands 0 Pa), clamped at
``rig.limits`` (pressure_max_pa, vacuum_min_pa). Invalid channels command 0 / 0 and lose their
line. There is no integrator anywhere in the laws, so saturation cannot wind anything up; the
reported force is what the clamped command produces (u = A p), which is what the plant receives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gastro_control.config import SWITCHING_RULES
from gastro_description.rig import Rig

__all__ = ['LINE_NONE', 'LINE_PRESSURE', 'LINE_VACUUM', 'Allocation', 'ForceAllocator']

LINE_NONE = 0
LINE_PRESSURE = 1
LINE_VACUUM = -1


@dataclass(frozen=True)
class Allocation:
    """Commands of one tick, per channel."""

    pressure_cmd_pa: np.ndarray
    vacuum_cmd_pa: np.ndarray
    applied_force_n: np.ndarray
    line: np.ndarray
    saturated: np.ndarray


class ForceAllocator:
    """Turns per-channel forces into pressure / vacuum commands with line hysteresis."""

    def __init__(self, rig: Rig, *, rule: str, force_deadband_n: float,
                 measurement_deadband_m: float) -> None:
        self.retune(rule=rule, force_deadband_n=force_deadband_n,
                    measurement_deadband_m=measurement_deadband_m)
        self.area_m2 = np.array([channel.effective_area_m2 for channel in rig.channels])
        self.neutral_m = rig.course.neutral_m
        self.pressure_max_pa = rig.limits.pressure_max_pa
        self.vacuum_min_pa = rig.limits.vacuum_min_pa
        self._line = np.full(len(rig.channels), LINE_NONE, dtype=int)

    def retune(self, *, rule: str, force_deadband_n: float,
               measurement_deadband_m: float) -> None:
        """New rule and deadbands from the next tick on; the channels keep their lines."""
        if rule not in SWITCHING_RULES:
            raise ValueError(f'switching rule must be one of {SWITCHING_RULES}, got {rule!r}')
        if force_deadband_n < 0.0 or measurement_deadband_m < 0.0:
            raise ValueError('deadbands must be >= 0')
        self.rule = rule
        self.force_deadband_n = float(force_deadband_n)
        self.measurement_deadband_m = float(measurement_deadband_m)

    @property
    def line(self) -> np.ndarray:
        return self._line.copy()

    def reset(self) -> None:
        self._line[:] = LINE_NONE

    def restore_lines(self, line: np.ndarray) -> None:
        """Take over another allocator's line state (a retune must not move the solenoids)."""
        line = np.asarray(line, dtype=int)
        if line.shape != self._line.shape or not np.all(np.isin(line, (-1, 0, 1))):
            raise ValueError(f'line state must be {self._line.shape} of -1/0/1, got {line}')
        self._line = line.copy()

    def _force_rule(self, force_n: np.ndarray, line: np.ndarray) -> np.ndarray:
        chosen = line.copy()
        chosen[force_n > self.force_deadband_n] = LINE_PRESSURE
        chosen[force_n < -self.force_deadband_n] = LINE_VACUUM
        return chosen

    def allocate(self, force_n: np.ndarray, measured_m: np.ndarray,
                 valid: np.ndarray) -> Allocation:
        force_n = np.asarray(force_n, dtype=float)
        measured_m = np.asarray(measured_m, dtype=float)
        valid = np.asarray(valid, dtype=bool) & np.isfinite(force_n)
        line = self._line.copy()
        if self.rule == 'force':
            line = self._force_rule(force_n, line)
        else:
            band = self.measurement_deadband_m
            with np.errstate(invalid='ignore'):
                above = measured_m > self.neutral_m + band
                below = measured_m < self.neutral_m - band
            line[above] = LINE_PRESSURE
            line[below] = LINE_VACUUM
            undecided = ~above & ~below & (line == LINE_NONE)
            line[undecided] = self._force_rule(force_n, line)[undecided]
        line[~valid] = LINE_NONE
        self._line = line
        safe_force = np.where(valid, force_n, 0.0)
        demand_pa = safe_force / self.area_m2
        pressure = np.where(line == LINE_PRESSURE,
                            np.clip(demand_pa, 0.0, self.pressure_max_pa), 0.0)
        vacuum = np.where(line == LINE_VACUUM, np.clip(demand_pa, self.vacuum_min_pa, 0.0), 0.0)
        saturated = valid & ((demand_pa > self.pressure_max_pa) & (line == LINE_PRESSURE)
                             | (demand_pa < self.vacuum_min_pa) & (line == LINE_VACUUM))
        # +0.0 turns a -0.0 into 0.0 so the wire never carries a negative zero pressure.
        return Allocation(pressure_cmd_pa=pressure + 0.0, vacuum_cmd_pa=vacuum + 0.0,
                          applied_force_n=(pressure + vacuum) * self.area_m2,
                          line=line.copy(), saturated=saturated)
