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

Two engines, one arithmetic: the tick is a loop over elements (:func:`motion_check_loops`) that
numba compiles when it is installed (pinned; ``GASTRO_NUMBA=0`` turns every compiled kernel off),
and the same expressions on arrays (the numpy fallback, :meth:`MotionCheck.update` with
``compiled=False``). They give the same numbers bit for bit (``test_motion_check.py``). Why: on
7-element arrays the numpy tick is ~60 calls of ~1-5 us each (~300 us, two 12-step Newton
solves of the bounds' targets); compiled it is a few microseconds, and it is the code the
actuation node (through :mod:`gastro_actuation.safety`) and the simulator both run.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from gastro_description.bellows import NEWTON_STEPS, BellowsStatics
from gastro_description.kernels import load_numba, numpy_rounding_jit

__all__ = [
    'MotionCheck',
    'MotionCheckConfig',
    'MotionCheckError',
    'MotionFault',
    'compiled',
    'compiled_kernel',
    'motion_check_loops',
]

#: fresh identical samples needed besides the time (one repeat can be a coincidence of the
#: quantised counts; a stale topic is the staleness check's business, not this one's)
_MIN_IDENTICAL_SAMPLES = 2
# MotionFault's values, as plain ints for the compiled kernel
_NO_MOTION_UNDER_PRESSURE, _NO_MOTION_UNDER_VACUUM, _IDENTICAL_READINGS = 1, 2, 3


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

    def kernel_constants(self) -> np.ndarray:
        """The scalars :func:`motion_check_loops` reads, in its order (stiff and soft k, ...)."""
        statics = self.statics
        return np.array([
            statics.stiffness_n_per_m * (1.0 + self.stiffness_margin),
            statics.stiffness_n_per_m * (1.0 - self.stiffness_margin),
            statics.stiffening, statics.area_slope, statics.span_m, statics.min_m,
            statics.neutral_m, statics.max_m, self.expected_fraction, self.tolerance_m,
            self.stuck_time_s])

    def stuck_span_pa(self) -> np.ndarray:
        """The command span that must move a bellows by tolerance_m (per channel, Pa)."""
        return self.statics.pressure_for_displacement_pa(
            self.tolerance_m / self.expected_fraction, np.asarray(self.area_m2),
            stiffness_scale=1.0 + self.stiffness_margin)


class MotionCheck:
    """Per-channel motion check state (arrays of ``shape``, last axis the channels)."""

    def __init__(self, config: MotionCheckConfig, *, shape: tuple[int, ...] | None = None,
                 enabled: bool = True, compiled: bool | None = None) -> None:
        """``compiled``: run the compiled kernel (default: when numba is there) or the numpy
        fallback (False; True without numba is an error)."""
        shape = (config.channels,) if shape is None else tuple(shape)
        if not shape or shape[-1] != config.channels:
            raise MotionCheckError(f'shape must end with the {config.channels} channels, '
                                   f'got {shape}')
        if compiled and _KERNEL is None:
            raise MotionCheckError('compiled=True, but the compiled kernel is off (numba '
                                   'missing or GASTRO_NUMBA=0)')
        self.config = config
        self.shape = shape
        self.enabled = enabled
        self._kernel = _KERNEL if compiled is None or compiled else None
        self._constants = config.kernel_constants()
        self._area = np.ascontiguousarray(config.area_m2, dtype=float)
        self._span_per_channel = np.ascontiguousarray(config.stuck_span_pa(), dtype=float)
        self._span_needed = np.broadcast_to(config.stuck_span_pa(), shape)
        statics = config.statics
        # The state lives in four blocks (the kernel's few arguments); every attribute below is
        # a view of its row (assigning to one copies into the block).
        self._floats = np.zeros((len(_FLOAT_STATE), *shape))
        self._integers = np.zeros((len(_INTEGER_STATE), *shape), dtype=np.int64)
        self._latched = np.zeros(shape, dtype=bool)
        self._fault = np.zeros(shape, dtype=np.int8)
        self.lower_m = np.full(shape, statics.min_m)
        self.upper_m = np.full(shape, statics.max_m)
        self._targets_for_pa = np.nan                # (NaN equals nothing: solve first)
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
        follow = self.advance_clock(t_s)
        shape = self.shape
        if self._kernel is not None:
            return self._update_compiled(float(t_s), follow, applied_pa, displacement_m, valid,
                                         new_sample)
        applied = np.broadcast_to(np.asarray(applied_pa, dtype=float), shape)
        reading = np.broadcast_to(np.asarray(displacement_m, dtype=float), shape)
        valid = np.broadcast_to(np.asarray(valid, dtype=bool), shape) & np.isfinite(reading)
        new_sample = np.broadcast_to(np.asarray(new_sample, dtype=bool), shape) & valid
        # The bounds move under what was applied over the elapsed interval.
        lower_target, upper_target = config.bounds_targets_m(self._applied)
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

    @property
    def compiled(self) -> bool:
        """Whether this check runs the compiled kernel."""
        return self._kernel is not None

    def advance_clock(self, t_s: float) -> float:
        """Move the check's clock to ``t_s``; how far the bounds follow their targets over the
        elapsed time (``follow`` of :func:`motion_check_loops`). :meth:`update` starts with it;
        a caller that runs the kernel itself (the simulator's fused step) calls it first."""
        dt = 0.0 if self._last_t is None else t_s - self._last_t
        if dt < 0.0:
            # The clock went back (sim restarted, bag looped): what the bounds say is void.
            self._restart_bounds()
            dt = 0.0
        self._last_t = t_s
        return 1.0 - math.exp(-dt / self.config.rise_time_constant_s) if dt > 0.0 else 0.0

    def kernel_arguments(self) -> tuple:
        """The constants and state blocks :func:`motion_check_loops` takes after ``enabled``,
        flat views of this check's own arrays (constants, area, span, floats, integers, latched,
        fault): for a caller that runs the kernel on this state itself."""
        rows = self._floats.shape[0]
        return (self._constants, self._area, self._span_per_channel,
                self._floats.reshape(rows, -1),
                self._integers.reshape(len(_INTEGER_STATE), -1), self._latched.reshape(-1),
                self._fault.reshape(-1))

    def _update_compiled(self, t_s: float, follow: float, applied_pa, displacement_m, valid,
                         new_sample) -> np.ndarray:
        """:meth:`update` by :func:`motion_check_loops`, on the state arrays in place."""
        shape = self.shape

        def flat(values, dtype) -> np.ndarray:
            if (type(values) is np.ndarray and values.dtype == dtype and values.shape == shape
                    and values.flags.c_contiguous):
                return values.reshape(-1)
            array = np.asarray(values, dtype=dtype)
            if array.shape != shape:
                array = np.broadcast_to(array, shape)
            return np.ascontiguousarray(array).reshape(-1)

        newly = np.empty(shape, dtype=bool)
        rows = self._floats.shape[0]
        self._kernel(
            t_s, follow, bool(self.enabled), self._constants, self._area,
            self._span_per_channel, flat(applied_pa, np.float64),
            flat(displacement_m, np.float64), flat(valid, np.bool_), flat(new_sample, np.bool_),
            self._floats.reshape(rows, -1), self._integers.reshape(len(_INTEGER_STATE), -1),
            self._latched.reshape(-1), self._fault.reshape(-1), newly.reshape(-1))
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


# ----------------------------------------------------------------------------- the kernels
def _displacements_m(pressure: float, area: float, k_first: float, k_second: float,
                     stiffening: float, area_slope: float, span: float, low: float,
                     high: float) -> tuple[float, float]:
    """:meth:`BellowsStatics.displacement_from_neutral_m` for one element and two springs (same
    arithmetic, each solve on its own). The two Newton solves run side by side: each step's
    division waits on the one before it, so one solve leaves the divider idle most of the
    time; two independent ones fill it (measured: the motion check's largest cost)."""
    d_first = area * pressure / (k_first + area * area_slope * pressure / span)
    d_second = area * pressure / (k_second + area * area_slope * pressure / span)
    if pressure > 0.0:
        cubic_first = k_first * stiffening / (3.0 * span * span)
        linear_first = k_first + area * area_slope * pressure / span
        cubic_second = k_second * stiffening / (3.0 * span * span)
        linear_second = k_second + area * area_slope * pressure / span
        first_done = second_done = False
        for _ in range(NEWTON_STEPS):
            if not first_done:
                residual = (linear_first * d_first + cubic_first * (d_first * d_first * d_first)
                            - area * pressure)
                slope = linear_first + 3.0 * cubic_first * d_first * d_first
                step = d_first - residual / slope
                # a fixed point: the remaining steps would return it unchanged
                first_done = step == d_first
                d_first = step
            if not second_done:
                residual = (linear_second * d_second
                            + cubic_second * (d_second * d_second * d_second)
                            - area * pressure)
                slope = linear_second + 3.0 * cubic_second * d_second * d_second
                step = d_second - residual / slope
                second_done = step == d_second
                d_second = step
            if first_done and second_done:
                break
    return min(max(d_first, low), high), min(max(d_second, low), high)


def _minimum(a: float, b: float) -> float:
    """np.minimum of two floats (NaN wins, as in numpy)."""
    return a if (a <= b or a != a) else b


def _maximum(a: float, b: float) -> float:
    """np.maximum of two floats (NaN wins, as in numpy)."""
    return a if (a >= b or a != a) else b


def motion_check_loops(t_s: float, follow: float, enabled: bool, constants: np.ndarray,
                       area_m2: np.ndarray, span_needed_pa: np.ndarray, applied: np.ndarray,
                       reading: np.ndarray, valid_in: np.ndarray, new_in: np.ndarray,
                       floats: np.ndarray, integers: np.ndarray, latched: np.ndarray,
                       fault_code: np.ndarray, newly: np.ndarray) -> None:
    """:meth:`MotionCheck.update` element by element, in place (for the compiler).

    Every array is flat (members x channels, channels last), the state blocks (rows of
    :data:`_FLOAT_STATE`, :data:`_INTEGER_STATE`) too; ``area_m2`` and ``span_needed_pa`` are
    per channel. ``constants``: stiff k, soft k, stiffening, area slope,
    span, min, neutral, max, expected fraction, tolerance, stuck time (see :data:`_CONSTANTS`).
    The same expressions in the same order as the numpy path: the same numbers, bit for bit
    (``test_motion_check.py``).
    """
    k_stiff, k_soft, stiffening, slope = constants[0], constants[1], constants[2], constants[3]
    span, min_m, neutral, max_m = constants[4], constants[5], constants[6], constants[7]
    fraction, tolerance, stuck_time = constants[8], constants[9], constants[10]
    low_d, high_d = min_m - neutral, max_m - neutral
    channels = area_m2.shape[0]
    lower, upper, previous_applied, plausible_at = floats[0], floats[1], floats[2], floats[3]
    last_value, changed_at, span_low, span_high = floats[4], floats[5], floats[6], floats[7]
    latched_at, latched_applied, latched_reading = floats[8], floats[9], floats[10]
    latched_bound, latched_held = floats[11], floats[12]
    targets_for, lower_targets, upper_targets = floats[13], floats[14], floats[15]
    identical, trips = integers[0], integers[1]
    for i in range(applied.shape[0]):
        area = area_m2[i % channels]
        before = previous_applied[i]
        if before == targets_for[i]:
            # the same held pressure as at the last solve (PWM steps): the same targets
            lower_target, upper_target = lower_targets[i], upper_targets[i]
        else:
            stiff, soft = _displacements_m(before, area, k_stiff, k_soft, stiffening, slope, span,
                                           low_d, high_d)
            away = min(max(soft / fraction, low_d), high_d)
            lower_target = neutral + (fraction * stiff if before >= 0.0 else away)
            upper_target = neutral + (fraction * stiff if before <= 0.0 else away)
            targets_for[i] = before
            lower_targets[i] = lower_target
            upper_targets[i] = upper_target
        low = lower[i]
        low = lower_target if lower_target < low else low + (lower_target - low) * follow
        high = upper[i]
        high = upper_target if upper_target > high else high + (upper_target - high) * follow
        now = applied[i]
        previous_applied[i] = now
        value = reading[i]
        valid = valid_in[i] and math.isfinite(value)
        new_sample = new_in[i] and valid
        below = valid and value < low - tolerance
        above = valid and value > high + tolerance
        inside = valid and value >= low and value <= high
        if inside or math.isnan(plausible_at[i]):
            plausible_at[i] = t_s
        same = new_sample and value == last_value[i]
        fresh_change = new_sample and not same
        if same:
            identical[i] += 1
        elif fresh_change:
            identical[i] = 0
        if fresh_change or (math.isnan(changed_at[i]) and new_sample):
            changed_at[i] = t_s
        if fresh_change:
            span_low[i] = now
            span_high[i] = now
        else:
            span_low[i] = _minimum(span_low[i], now)
            span_high[i] = _maximum(span_high[i], now)
        if new_sample:
            last_value[i] = value
        stuck = (valid and identical[i] >= _MIN_IDENTICAL_SAMPLES
                 and t_s - changed_at[i] >= stuck_time - 1e-9
                 and span_high[i] - span_low[i] >= span_needed_pa[i % channels])
        fault = (_NO_MOTION_UNDER_PRESSURE if below else _NO_MOTION_UNDER_VACUUM if above
                 else _IDENTICAL_READINGS if stuck else 0)
        fresh_latch = fault != 0 and not latched[i] and enabled
        newly[i] = fresh_latch
        if fresh_latch:
            latched[i] = True
            fault_code[i] = fault
            trips[i] += 1
            latched_at[i] = t_s
            latched_applied[i] = now
            latched_reading[i] = value
            latched_bound[i] = high if fault == _NO_MOTION_UNDER_VACUUM else low
            latched_held[i] = (t_s - changed_at[i] if fault == _IDENTICAL_READINGS
                               else t_s - plausible_at[i])
        if valid:
            low = _maximum(low, value)
            high = _minimum(high, value)
        lower[i] = low
        upper[i] = high


#: MotionCheck's state, in the rows of its blocks (the kernel's order)
_FLOAT_STATE = ('lower_m', 'upper_m', '_applied', '_plausible_at_s', '_last_value',
                '_changed_at_s', '_span_low', '_span_high', 'latched_at_s', 'latched_applied_pa',
                'latched_reading_m', 'latched_bound_m', 'latched_held_s',
                # the kernel's memo: the pressure its bounds' targets were last solved for
                '_targets_for_pa', '_lower_target_m', '_upper_target_m')
_INTEGER_STATE = ('_identical', 'trips')


def _row(block: str, index: int | None) -> property:
    """An attribute that is row ``index`` of a state block (the whole block for None)."""
    key = () if index is None else index

    def get(self):
        return getattr(self, block)[key]

    def put(self, value) -> None:
        getattr(self, block)[key] = value

    return property(get, put)


for _block, _names in (('_floats', _FLOAT_STATE), ('_integers', _INTEGER_STATE)):
    for _index, _name in enumerate(_names):
        setattr(MotionCheck, _name, _row(_block, _index))
MotionCheck.latched = _row('_latched', None)
MotionCheck.fault = _row('_fault', None)
del _block, _names, _index, _name


def _compile():
    numba = load_numba()
    if numba is None:
        return None
    global _displacements_m, _minimum, _maximum
    # The helpers are compiled first: the kernel calls them as compiled functions.
    jit = numpy_rounding_jit(numba)
    _displacements_m, _minimum, _maximum = (jit(f) for f in (_displacements_m, _minimum,
                                                             _maximum))
    kernel = jit(motion_check_loops)
    # loaded from numba's cache at import (compiled once per machine, in make build)
    kernel.compile('void(f8, f8, b1, f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], b1[::1], '
                   'b1[::1], f8[:, ::1], i8[:, ::1], b1[::1], i1[::1], b1[::1])')
    return kernel


_KERNEL = _compile()


def compiled() -> bool:
    """Whether :class:`MotionCheck` runs the compiled kernel by default."""
    return _KERNEL is not None


def compiled_kernel():
    """The compiled :func:`motion_check_loops` (None when off), for a compiled caller."""
    return _KERNEL
