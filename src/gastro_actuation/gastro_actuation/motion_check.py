"""The motion check: a bellows must move the way the pressure it is given must move it (pure).

Independent of the controller: actuation knows what it applied to each channel and what the
channel's sensor reports, and the rig file says how a bellows answers a held pressure
(:mod:`gastro_description.bellows`). Two rules, per channel; either vents the channel and latches
it until :meth:`MotionCheck.release` (an operator's explicit call; never by itself):

* **No motion under pressure (or vacuum).** From what was applied, two bounds on where the
  bellows can be are run forward in time: ``lower_m`` rises toward the equilibrium of a bellows
  ``stiffness_margin`` stiffer than k_t, scaled by ``expected_fraction``, no faster than the
  slowest plausible bellows (time constant c_t (1 + margin) / (k_t (1 - margin)), slowed by the
  same fraction), and drops at once when the pressure falls; ``upper_m`` mirrors it for vacuum.
  A reading consistent with the physics stays between them; every valid reading pulls the bound
  it passes up (or down) to itself, so the bounds describe what must have happened since the
  last plausible reading. A reading more than ``tolerance_m`` below ``lower_m`` (above
  ``upper_m``) means the pressure did not move the bellows as it must: a stuck or wrong sensor
  (or a dead line). With a stuck sensor and the controller asking the pressure limit this
  latches within a fraction of a second, long before the limit's own equilibrium is reached.
* **Identical readings.** A live VCNL4040 never repeats the identical value for long (read noise
  of a few counts); a reading that stayed bit-identical for ``stuck_time_s`` over at least two
  fresh samples while the applied command spanned the pressure that must move the bellows by
  ``tolerance_m`` is a stuck sensor.

State is arrays of shape ``(..., channels)``: all channels at once, and all members of an
ensemble when a leading shape is given. Time is explicit (``t_s``, the node clock).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from gastro_description.bellows import BellowsStatics

__all__ = [
    'MotionCheck',
    'MotionCheckConfig',
    'MotionCheckError',
    'MotionFault',
]

#: fresh identical samples needed besides the time (one repeat can be a coincidence of the
#: quantised counts; a stale topic is the staleness check's business, not this one's)
_MIN_IDENTICAL_SAMPLES = 2


class MotionCheckError(ValueError):
    """A motion check set up with values that make no sense (names the field)."""


class MotionFault(enum.IntEnum):
    """Why a channel was latched (0: it was not)."""

    NONE = 0
    NO_MOTION_UNDER_PRESSURE = 1
    NO_MOTION_UNDER_VACUUM = 2
    IDENTICAL_READINGS = 3


@dataclass(frozen=True)
class MotionCheckConfig:
    """What the check expects of every channel's bellows (arrays per channel, SI)."""

    statics: BellowsStatics
    area_m2: tuple[float, ...]
    stiffness_margin: float
    expected_fraction: float
    tolerance_m: float
    stuck_time_s: float
    rise_time_constant_s: float

    def __post_init__(self) -> None:
        for name in ('stiffness_margin', 'expected_fraction', 'tolerance_m', 'stuck_time_s',
                     'rise_time_constant_s'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise MotionCheckError(f'{name} must be a finite number > 0, got {value!r}')
        if not self.stiffness_margin < 1.0 or not self.expected_fraction <= 1.0:
            raise MotionCheckError('stiffness_margin must be < 1 and expected_fraction <= 1')
        if not self.area_m2 or any(not area > 0.0 for area in self.area_m2):
            raise MotionCheckError(f'area_m2 must be > 0 per channel, got {self.area_m2!r}')

    @classmethod
    def from_rig(cls, rig) -> MotionCheckConfig:
        """Everything from the rig file: Table 3, the bellows model, the limits' margins."""
        limits = rig.limits
        margin = limits.stiffness_margin
        check = limits.motion_check
        # The slowest plausible bellows: damping `margin` above c_t on a spring `margin` below.
        slowest = (rig.rispa.c_t_ns_per_m * (1.0 + margin)
                   / (rig.rispa.k_t_n_per_m * (1.0 - margin)))
        return cls(statics=rig.bellows_statics(), area_m2=rig.effective_areas_m2,
                   stiffness_margin=margin, expected_fraction=check.expected_fraction,
                   tolerance_m=check.tolerance_m, stuck_time_s=check.stuck_time_s,
                   rise_time_constant_s=slowest / check.expected_fraction)

    @property
    def channels(self) -> int:
        return len(self.area_m2)

    def bounds_targets_m(self, applied_pa: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where the lower and upper bounds head under a held signed pressure (Pa, vacuum < 0).

        Toward the pressure's side: ``expected_fraction`` of a stiff bellows' equilibrium;
        away from it: a soft bellows' equilibrium over that fraction (at most the stops).
        """
        statics = self.statics
        area = np.asarray(self.area_m2)
        fraction = self.expected_fraction
        stiff = statics.displacement_from_neutral_m(applied_pa, area,
                                                    stiffness_scale=1.0 + self.stiffness_margin)
        soft = statics.displacement_from_neutral_m(applied_pa, area,
                                                   stiffness_scale=1.0 - self.stiffness_margin)
        low_d, high_d = statics.min_m - statics.neutral_m, statics.max_m - statics.neutral_m
        lower = np.where(applied_pa >= 0.0, fraction * stiff, np.clip(soft / fraction, low_d,
                                                                        high_d))
        upper = np.where(applied_pa <= 0.0, fraction * stiff, np.clip(soft / fraction, low_d,
                                                                        high_d))
        return statics.neutral_m + lower, statics.neutral_m + upper

    def stuck_span_pa(self) -> np.ndarray:
        """The command span that must move a bellows by tolerance_m (per channel, Pa)."""
        return self.statics.pressure_for_displacement_pa(
            self.tolerance_m / self.expected_fraction, np.asarray(self.area_m2),
            stiffness_scale=1.0 + self.stiffness_margin)


class MotionCheck:
    """Per-channel motion check state (arrays of ``shape``, last axis the channels)."""

    def __init__(self, config: MotionCheckConfig, *, shape: tuple[int, ...] | None = None,
                 enabled: bool = True) -> None:
        shape = (config.channels,) if shape is None else tuple(shape)
        if not shape or shape[-1] != config.channels:
            raise MotionCheckError(f'shape must end with the {config.channels} channels, '
                                   f'got {shape}')
        self.config = config
        self.shape = shape
        self.enabled = enabled
        self._span_needed = np.broadcast_to(config.stuck_span_pa(), shape)
        statics = config.statics
        self.lower_m = np.full(shape, statics.min_m)
        self.upper_m = np.full(shape, statics.max_m)
        self.latched = np.zeros(shape, dtype=bool)
        self.fault = np.zeros(shape, dtype=np.int8)
        self.trips = np.zeros(shape, dtype=np.int64)
        #: what the channel looked like when it latched (for the reason text)
        self.latched_at_s = np.full(shape, math.nan)
        self.latched_applied_pa = np.zeros(shape)
        self.latched_reading_m = np.full(shape, math.nan)
        self.latched_bound_m = np.full(shape, math.nan)
        self.latched_held_s = np.zeros(shape)
        self._last_value = np.full(shape, math.nan)
        self._changed_at_s = np.full(shape, math.nan)
        self._identical = np.zeros(shape, dtype=np.int64)
        self._span_low = np.zeros(shape)
        self._span_high = np.zeros(shape)
        self._applied = np.zeros(shape)
        self._plausible_at_s = np.full(shape, math.nan)
        self._last_t: float | None = None

    # ----------------------------------------------------------------------------- the tick
    def update(self, t_s: float, applied_pa: np.ndarray, displacement_m: np.ndarray,
               valid: np.ndarray, new_sample: np.ndarray) -> np.ndarray:
        """Advance to ``t_s`` and check; returns the channels that latched at this call.

        ``applied_pa``: the signed pressure the channel's line held since the previous call
        (pressure > 0, vacuum < 0, 0 vented or switching); ``displacement_m`` the latest reading,
        ``valid`` whether it is fresh and finite, ``new_sample`` whether it arrived since the
        previous call.
        """
        config = self.config
        applied = np.broadcast_to(np.asarray(applied_pa, dtype=float), self.shape)
        reading = np.broadcast_to(np.asarray(displacement_m, dtype=float), self.shape)
        valid = np.broadcast_to(np.asarray(valid, dtype=bool), self.shape) & np.isfinite(reading)
        new_sample = np.broadcast_to(np.asarray(new_sample, dtype=bool), self.shape) & valid
        dt = 0.0 if self._last_t is None else t_s - self._last_t
        if dt < 0.0:
            # The clock went back (sim restarted, bag looped): what the bounds say is void.
            self._restart_bounds()
            dt = 0.0
        self._last_t = t_s
        # The bounds move under what was applied over the elapsed interval.
        lower_target, upper_target = config.bounds_targets_m(self._applied)
        follow = 1.0 - math.exp(-dt / config.rise_time_constant_s) if dt > 0.0 else 0.0
        self.lower_m = np.where(lower_target < self.lower_m, lower_target,
                                self.lower_m + (lower_target - self.lower_m) * follow)
        self.upper_m = np.where(upper_target > self.upper_m, upper_target,
                                self.upper_m + (upper_target - self.upper_m) * follow)
        self._applied = applied.copy()

        tolerance = config.tolerance_m
        below = valid & (reading < self.lower_m - tolerance)
        above = valid & (reading > self.upper_m + tolerance)
        inside = valid & (reading >= self.lower_m) & (reading <= self.upper_m)
        self._plausible_at_s = np.where(inside | np.isnan(self._plausible_at_s), t_s,
                                        self._plausible_at_s)
        # Identical readings while the commands span what must move the bellows.
        same = new_sample & (reading == self._last_value)
        fresh_change = new_sample & ~same
        self._identical = np.where(same, self._identical + 1,
                                   np.where(fresh_change, 0, self._identical))
        self._changed_at_s = np.where(fresh_change | np.isnan(self._changed_at_s) & new_sample,
                                      t_s, self._changed_at_s)
        self._span_low = np.where(fresh_change, applied, np.minimum(self._span_low, applied))
        self._span_high = np.where(fresh_change, applied, np.maximum(self._span_high, applied))
        self._last_value = np.where(new_sample, reading, self._last_value)
        stuck = (valid & (self._identical >= _MIN_IDENTICAL_SAMPLES)
                 & (t_s - self._changed_at_s >= config.stuck_time_s - 1e-9)
                 & (self._span_high - self._span_low >= self._span_needed))

        fault = np.where(below, MotionFault.NO_MOTION_UNDER_PRESSURE,
                         np.where(above, MotionFault.NO_MOTION_UNDER_VACUUM,
                                  np.where(stuck, MotionFault.IDENTICAL_READINGS,
                                           MotionFault.NONE))).astype(np.int8)
        newly = (fault != 0) & ~self.latched & self.enabled
        if newly.any():
            self.latched = self.latched | newly
            self.fault = np.where(newly, fault, self.fault)
            self.trips = self.trips + newly
            self.latched_at_s = np.where(newly, t_s, self.latched_at_s)
            self.latched_applied_pa = np.where(newly, applied, self.latched_applied_pa)
            self.latched_reading_m = np.where(newly, reading, self.latched_reading_m)
            bound = np.where(fault == MotionFault.NO_MOTION_UNDER_VACUUM, self.upper_m,
                             self.lower_m)
            self.latched_bound_m = np.where(newly, bound, self.latched_bound_m)
            held = np.where(fault == MotionFault.IDENTICAL_READINGS, t_s - self._changed_at_s,
                            t_s - self._plausible_at_s)
            self.latched_held_s = np.where(newly, held, self.latched_held_s)
        # A plausible reading re-anchors the bounds: they describe what must happen from here.
        self.lower_m = np.where(valid, np.maximum(self.lower_m, reading), self.lower_m)
        self.upper_m = np.where(valid, np.minimum(self.upper_m, reading), self.upper_m)
        return newly

    # ----------------------------------------------------------------------------- release
    def release(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Release the latched channels in ``mask`` (default all); returns those released."""
        chosen = np.ones(self.shape, dtype=bool) if mask is None else np.broadcast_to(
            np.asarray(mask, dtype=bool), self.shape)
        released = chosen & self.latched
        self.latched = self.latched & ~chosen
        self.fault = np.where(chosen, MotionFault.NONE, self.fault).astype(np.int8)
        # Start over for the released channels: the next reading anchors both bounds again.
        statics = self.config.statics
        self.lower_m = np.where(chosen, statics.min_m, self.lower_m)
        self.upper_m = np.where(chosen, statics.max_m, self.upper_m)
        self._identical = np.where(chosen, 0, self._identical)
        self._changed_at_s = np.where(chosen, math.nan, self._changed_at_s)
        self._plausible_at_s = np.where(chosen, math.nan, self._plausible_at_s)
        return released

    def _restart_bounds(self) -> None:
        statics = self.config.statics
        self.lower_m = np.full(self.shape, statics.min_m)
        self.upper_m = np.full(self.shape, statics.max_m)
        self._identical = np.zeros(self.shape, dtype=np.int64)
        self._changed_at_s = np.full(self.shape, math.nan)
        self._plausible_at_s = np.full(self.shape, math.nan)

    # ----------------------------------------------------------------------------- reporting
    def reason(self, index: tuple[int, ...] | int) -> str:
        """One line saying why channel ``index`` is latched ('' when it is not)."""
        fault = MotionFault(int(self.fault[index]))
        if fault is MotionFault.NONE:
            return ''
        applied = float(self.latched_applied_pa[index])
        reading_mm = float(self.latched_reading_m[index]) * 1e3
        bound_mm = float(self.latched_bound_m[index]) * 1e3
        held = float(self.latched_held_s[index])
        margin = self.config.stiffness_margin
        if fault is MotionFault.IDENTICAL_READINGS:
            return (f'stuck sensor: reading {reading_mm:.3f} mm identical for {held:.2f} s '
                    f'while the command changed (now {applied / 1e3:.1f} kPa)')
        side = 'above' if fault is MotionFault.NO_MOTION_UNDER_VACUUM else 'below'
        what = 'vacuum' if fault is MotionFault.NO_MOTION_UNDER_VACUUM else 'pressure'
        return (f'no motion under {what}: {applied / 1e3:.1f} kPa, {held:.2f} s after the last '
                f'plausible reading; reading '
                f'{reading_mm:.2f} mm is {side} the {bound_mm:.2f} mm a bellows {margin:.0%} '
                f'stiffer must have reached')
