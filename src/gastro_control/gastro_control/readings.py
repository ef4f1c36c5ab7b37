"""Readings checked at the door: a displacement no bellows can have is refused before it is used.

Pure module (no rclpy), time passed in. The controller node hands every incoming displacement
(sensor_msgs/Range: value, min_range, max_range, header stamp) to :class:`ReadingDoor` with
its node clock's time. Refused, with the reason, is a reading that is

* **not finite** (NaN, inf);
* **outside the sensor's valid range**, the Range message's own ``[min_range, max_range]``,
  or the rig's course ``[course.min_m, course.max_m]``, by more than ``limits.reading_margin_m``
  (1 mm: 50x one reading's noise at the far end, so noise alone never gets there; a calibration
  up to 1 mm off at the course ends is still used). A message whose min_range..max_range is no
  interval (NaN, or max <= min: the fields left unset) is refused too: its sender says nothing
  about what a valid reading is, and nothing from outside is trusted;
* **stamped in the future** by more than :data:`FUTURE_TOLERANCE_S` on the node clock: a
  sensor's clock that runs ahead. Used, such a stamp poisons the channel's timing (every later,
  correct sample looks older than it, for as long as the clock was ahead: 12 s of commands down
  to -80 kPa after 2 s of readings stamped 10 s ahead, issue 25).

A refused reading never reaches the channel's state (value, stamp, estimator): the node keeps
the last accepted one and zeroes the channel's commands as for a stale reading, until the next
accepted reading, which is used at once. Counts and the last reason per channel are kept for
/diagnostics.

False-alarm rates: the range check, none for a bellows that is inside its course (the margin is
50 noise sd); the future check, none while the sensor's clock is within the tolerance of the
node's (see :data:`FUTURE_TOLERANCE_S`). Before the node clock has started (sim time before the
first /clock: time 0) stamps cannot be judged and the future check is skipped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ['FUTURE_TOLERANCE_S', 'REFUSAL_KINDS', 'ReadingDoor', 'ReadingLimits',
           'ReadingLimitsError', 'Refusal', 'reading_refusal']

#: how far (s) a stamp may lead the node clock. On the rig, the sensors and controller clocks
#: agree within NTP's few milliseconds (one host: exactly). In lockstep on sim time the
#: controller's clock follows /clock only between lingers (gastro_ros.bursts: at most 20 ms of
#: wall time), while the simulator steps on: measured 2.5x real time, i.e. up to 50 ms of sim
#: time behind; 0.25 s covers a simulator up to 12x real time. Any lead is bounded by it: a
#: stamp accepted at most 0.25 s ahead cannot hold the channel's timing for longer.
FUTURE_TOLERANCE_S = 0.25


#: what a refusal is about (Refusal.kind)
REFUSAL_KINDS = ('not_finite', 'no_valid_range', 'outside_range', 'outside_course', 'future')


@dataclass(frozen=True)
class Refusal:
    """Why a reading was refused: ``kind`` (one of :data:`REFUSAL_KINDS`) and one line with the
    figures."""

    kind: str
    reason: str


class ReadingLimitsError(ValueError):
    """Reading limits that make no sense."""


@dataclass(frozen=True)
class ReadingLimits:
    """What a displacement reading must satisfy, SI."""

    course_min_m: float
    course_max_m: float
    margin_m: float
    future_tolerance_s: float = FUTURE_TOLERANCE_S

    def __post_init__(self) -> None:
        for name in ('course_min_m', 'course_max_m', 'margin_m', 'future_tolerance_s'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                    not math.isfinite(value):
                raise ReadingLimitsError(f'{name} must be a finite number, got {value!r}')
        if not self.course_min_m < self.course_max_m:
            raise ReadingLimitsError(f'course_min_m {self.course_min_m} must be below '
                                     f'course_max_m {self.course_max_m}')
        if self.margin_m < 0.0 or self.future_tolerance_s < 0.0:
            raise ReadingLimitsError('margin_m and future_tolerance_s must be >= 0')

    @classmethod
    def from_rig(cls, rig, *, future_tolerance_s: float = FUTURE_TOLERANCE_S) -> ReadingLimits:
        """The course and margin from the rig description."""
        return cls(course_min_m=rig.course.min_m, course_max_m=rig.course.max_m,
                   margin_m=rig.limits.reading_margin_m, future_tolerance_s=future_tolerance_s)


def reading_refusal(limits: ReadingLimits, *, value_m: float, min_range_m: float,
                    max_range_m: float, stamp_s: float, now_s: float) -> Refusal | None:
    """None for a reading to use, else why it is refused."""
    if not math.isfinite(value_m):
        return Refusal('not_finite', f'reading {value_m} is not finite')
    margin = limits.margin_m
    if not (math.isfinite(min_range_m) and math.isfinite(max_range_m)
            and min_range_m < max_range_m):
        return Refusal('no_valid_range', f'the message gives no valid range (min_range '
                       f'{min_range_m}, max_range {max_range_m})')
    if not min_range_m - margin <= value_m <= max_range_m + margin:
        return Refusal('outside_range', f'reading {value_m * 1e3:.3f} mm outside the message '
                       f'range {min_range_m * 1e3:.3f} .. {max_range_m * 1e3:.3f} mm '
                       f'(margin {margin * 1e3:g} mm)')
    if not limits.course_min_m - margin <= value_m <= limits.course_max_m + margin:
        return Refusal('outside_course', f'reading {value_m * 1e3:.3f} mm outside the course '
                       f'{limits.course_min_m * 1e3:.3f} .. {limits.course_max_m * 1e3:.3f} mm '
                       f'(margin {margin * 1e3:g} mm)')
    if now_s > 0.0 and stamp_s - now_s > limits.future_tolerance_s:
        return Refusal('future', f'stamped {stamp_s - now_s:.3f} s ahead of the node clock '
                       f'(tolerance {limits.future_tolerance_s:g} s)')
    return None


class ReadingDoor:
    """Every channel's door: checks readings, counts refusals, remembers the last reason.

    ``refused_now[i]`` is true from a refused reading of channel ``i`` until its next accepted
    one: the node zeroes that channel meanwhile.
    """

    def __init__(self, channel_names: Sequence[str], limits: ReadingLimits) -> None:
        self.channel_names = tuple(channel_names)
        self.limits = limits
        count = len(self.channel_names)
        self.refusals = [0] * count
        self.last_reason = [''] * count
        self.last_refused_t_s = [math.nan] * count
        self.refused_now = [False] * count

    def check(self, index: int, *, now_s: float, stamp_s: float, value_m: float,
              min_range_m: float, max_range_m: float) -> Refusal | None:
        """None when channel ``index``'s reading may be used, else why it is refused."""
        refusal = reading_refusal(self.limits, value_m=value_m, min_range_m=min_range_m,
                                  max_range_m=max_range_m, stamp_s=stamp_s, now_s=now_s)
        if refusal is not None:
            self.refusals[index] += 1
            self.last_reason[index] = refusal.reason
            self.last_refused_t_s[index] = now_s
            self.refused_now[index] = True
        else:
            self.refused_now[index] = False
        return refusal
