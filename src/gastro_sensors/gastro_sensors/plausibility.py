"""Plausibility of each sensor's readings on their own (pure, no rclpy).

Two checks a reading fails without any model of the commands:

* **stuck counts**: a live VCNL4040 shows its read noise (a few counts sd), so identical raw
  counts for ``rig.health.stuck_sweeps`` sweeps in a row mean a frozen sensor (or a bus that
  returns a stale buffer);
* **implausible jump**: the bellows cannot move faster than the most force the regulators can
  make against its spring and damper allows, ``v_max = (A p_max + k_t (max_m - min_m)) / c_t``
  (Table 3, the rig's effective area and pressure limit; ~20 mm/s), so a calibrated (unfiltered)
  step larger than ``v_max dt + z sqrt(2) raw_noise_m`` between two readings is not the bellows.

Verdicts are per channel; a stuck verdict holds until the counts change, a jump is reported
for the reading that made it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gastro_description.rig import Rig

__all__ = ['PlausibilityCheck', 'PlausibilityVerdict', 'max_bellows_speed_m_s']


def max_bellows_speed_m_s(rig: Rig) -> float:
    """The fastest the bellows can move (m/s): all of the pressure force and the spring's
    force at the end of the course acting on the damper alone (the mass is a 1 us pole)."""
    area = max(channel.effective_area_m2 for channel in rig.channels)
    force = (area * max(rig.limits.pressure_max_pa, -rig.limits.vacuum_min_pa)
             + rig.rispa.k_t_n_per_m * (rig.course.max_m - rig.course.min_m))
    return force / rig.rispa.c_t_ns_per_m


@dataclass(frozen=True)
class PlausibilityVerdict:
    """'' while plausible, else 'stuck counts' or 'implausible jump' with its figures."""

    problem: str = ''
    detail: str = ''


class PlausibilityCheck:
    """Feed every reading of every channel; ask :meth:`verdict` per channel."""

    def __init__(self, rig: Rig) -> None:
        self._stuck_sweeps = rig.health.stuck_sweeps
        self._noise_m = rig.health.raw_noise_m
        self._sigma = rig.health.threshold_sigma
        self.max_speed_m_s = max_bellows_speed_m_s(rig)
        self._last: dict[str, tuple[int, float, float]] = {}
        self._repeats: dict[str, int] = {}
        self._verdicts: dict[str, PlausibilityVerdict] = {}

    def update(self, channel: str, stamp_s: float, counts: int,
               displacement_m: float) -> PlausibilityVerdict:
        last = self._last.get(channel)
        self._last[channel] = (counts, stamp_s, displacement_m)
        verdict = PlausibilityVerdict()
        if last is not None:
            last_counts, last_stamp, last_m = last
            repeats = self._repeats.get(channel, 0) + 1 if counts == last_counts else 0
            self._repeats[channel] = repeats
            dt = stamp_s - last_stamp
            if repeats + 1 >= self._stuck_sweeps:
                verdict = PlausibilityVerdict(
                    'stuck counts', f'raw counts {counts} identical for {repeats + 1} sweeps')
            elif (dt > 0.0 and math.isfinite(displacement_m) and math.isfinite(last_m)
                  and abs(displacement_m - last_m)
                  > self.max_speed_m_s * dt + self._sigma * math.sqrt(2.0) * self._noise_m):
                verdict = PlausibilityVerdict(
                    'implausible jump',
                    f'{abs(displacement_m - last_m) * 1e3:.2f} mm in {dt * 1e3:.1f} ms; the '
                    f'bellows moves at most {self.max_speed_m_s * 1e3:.1f} mm/s')
        self._verdicts[channel] = verdict
        return verdict

    def verdict(self, channel: str) -> PlausibilityVerdict:
        return self._verdicts.get(channel, PlausibilityVerdict())
