"""The motion check: a bellows must move the way the pressure it is given must move it (pure).

Independent of the controller: actuation knows what it applied to each channel and what the
channel's sensor reports, and the rig file says how a bellows answers a held pressure
(:mod:`gastro_description.bellows`). Two rules, per channel; either vents the channel and latches
it until :meth:`MotionCheck.release` (an operator's explicit call; never by itself):

* **No motion under pressure (or vacuum).** The command reaches the chamber through the
  regulator's lag and dead time, so two envelopes of the chamber pressure are run from what was
  applied: the least it can be (a rise followed no faster than the slowest plausible pneumatic
  path, ``pressure_time_constant_s``, a fall at once) and the most (mirrored). From them two
  bounds on where the bellows can be are run forward in time: ``lower_m`` rises toward the
  equilibrium of the stiffest plausible bellows under the least pressure (less the force the
  model leaves out, ``unmodelled_force_n``), scaled by ``expected_fraction``, no faster than the
  slowest plausible bellows (``rise_time_constant_s``), and drops at once when that pressure
  falls; ``upper_m`` mirrors it for vacuum. Away from a pressure's side a bound is the softest
  plausible bellows' equilibrium under the most pressure (plus that force): the bellows is
  overdamped, nothing overshoots it, so a regulator passing its supply is caught early. A
  reading consistent with the physics stays between them; every valid reading pulls the bound
  it passes to within ``ratchet_m`` of itself (the noise a reading may carry), so the bounds
  describe what must have happened since the last plausible reading. A reading more than
  ``tolerance_m`` below ``lower_m`` (above ``upper_m``) means the pressure did not move the
  bellows as it must (a stuck or wrong sensor, a dead line) or moved it further than it can (a
  regulator past its command).
* **Identical readings.** A live VCNL4040 never repeats the identical value for long (read noise
  of a few counts); a reading that stayed bit-identical for ``stuck_time_s`` over at least two
  fresh samples while the applied command spanned the pressure that must move the bellows by
  ``tolerance_m`` is a stuck sensor.

**Bounds from the rig, a stated false-alarm rate** (:meth:`MotionCheckConfig.from_rig`): the
stiffness and damping range, the pneumatic delay and the sensor's noise are the rig file's
identified and measured figures with their intervals (``channels.<ch>.identified``: k_t and c_t
+- twice the 95 % half-width, dead time + lag + their half-widths, the noise sd and the
quantization step), the widest over the channels; a rig file without them gets the envelope
every default must survive (DESIGN.md section 9: stiffness and damping
+-``unidentified_spread`` of Table 3, ``unidentified_delay_s``, the health section's
``unmeasured_noise_m``: wide and safe). ``ratchet_m`` and the noise part of ``tolerance_m`` are
z noise sd, z set so that at ``readings_per_s`` a reading z sd off (the one event that can make
a false vent with the bounds above: a bound pulled past the truth by one reading, or a reading
past its bound) happens ``false_vents_per_day`` per channel and day (Gaussian tails; at most);
the delay part covers what a bound can move while the pneumatics are still dead; the rig's
``tolerance_m`` adds what neither explains (calibration). ``bench/results.md`` ("Motion check
over the envelope") measures it on the envelope's corners.

State is arrays of shape ``(..., channels)``: all channels at once, and all members of an
ensemble when a leading shape is given. Time is explicit (``t_s``, the node clock).

One source: the tick is a loop over elements (:func:`motion_check_loops`) that numba compiles
when it is installed (``GASTRO_NUMBA=0`` turns every compiled kernel off); without numba, or
with ``compiled=False``, the very same function runs interpreted (``.py_func``). It is the code
the actuation node (through :mod:`gastro_actuation.safety`) and the simulator's fused step both
run.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from statistics import NormalDist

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
_SECONDS_PER_DAY = 86400.0
#: how close a chamber-pressure envelope comes to a held command before it is taken as there
_PRESSURE_SNAP_PA = 1.0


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
    """What the check expects of every channel's bellows (SI; see the module docstring)."""

    statics: BellowsStatics
    area_m2: tuple[float, ...]
    #: the stiffest and the softest plausible bellows, as multiples of Table 3's k_t
    stiff_scale: float
    soft_scale: float
    expected_fraction: float
    #: how far past a bound a reading must be to latch (noise, pneumatic delay, calibration)
    tolerance_m: float
    stuck_time_s: float
    #: the bounds' time constant: the slowest plausible bellows' over expected_fraction
    rise_time_constant_s: float
    #: a reading pulls its bound to within this of itself (the noise it may carry)
    ratchet_m: float = 0.0
    #: the slowest plausible path from command to chamber (lag + dead time; 0: at once)
    pressure_time_constant_s: float = 0.0
    #: the force the model leaves out, against the motion (N per bellows)
    unmodelled_force_n: float = 0.0
    #: what the bounds were derived from, for the reason texts and the start-up report
    noise_sd_m: float = math.nan
    false_vents_per_day: float = math.nan
    basis: str = ''

    def __post_init__(self) -> None:
        for name in ('stiff_scale', 'soft_scale', 'expected_fraction', 'tolerance_m',
                     'stuck_time_s', 'rise_time_constant_s'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise MotionCheckError(f'{name} must be a finite number > 0, got {value!r}')
        for name in ('ratchet_m', 'pressure_time_constant_s', 'unmodelled_force_n'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise MotionCheckError(f'{name} must be a finite number >= 0, got {value!r}')
        if not self.soft_scale <= self.stiff_scale:
            raise MotionCheckError(f'soft_scale ({self.soft_scale}) must not exceed stiff_scale '
                                   f'({self.stiff_scale})')
        if not self.expected_fraction <= 1.0:
            raise MotionCheckError('expected_fraction must be <= 1')
        if not self.area_m2 or any(not area > 0.0 for area in self.area_m2):
            raise MotionCheckError(f'area_m2 must be > 0 per channel, got {self.area_m2!r}')

    @classmethod
    def from_rig(cls, rig) -> MotionCheckConfig:
        """Everything from the rig file (the module docstring says how)."""
        limits = rig.limits
        check = limits.motion_check
        rispa = rig.rispa
        models = [channel.identified for channel in rig.channels]
        if all(model is not None for model in models):
            k_low = min((m.k_t_n_per_m - 2.0 * m.half_width('k_t_n_per_m')) for m in models)
            k_high = max((m.k_t_n_per_m + 2.0 * m.half_width('k_t_n_per_m')) for m in models)
            c_high = max((m.c_t_ns_per_m + 2.0 * m.half_width('c_t_ns_per_m')) for m in models)
            delay_s = max(m.dead_time_s + m.half_width('dead_time_s') + m.lag_s
                          + m.half_width('lag_s') for m in models)
            soft, stiff = k_low / rispa.k_t_n_per_m, k_high / rispa.k_t_n_per_m
            slowest = c_high / k_low
            basis = 'identified k_t, c_t (+-2 x ci95), dead time + lag'
            if not (soft > 0.0 and math.isfinite(stiff) and slowest > 0.0):
                raise MotionCheckError(f'{rig.source}: the identified stiffness and damping '
                                       'leave no plausible bellows (k_t - 2 ci95 <= 0)')
        else:
            spread = check.unidentified_spread
            soft, stiff = 1.0 - spread, 1.0 + spread
            slowest = (rispa.c_t_ns_per_m * (1.0 + spread)
                       / (rispa.k_t_n_per_m * (1.0 - spread)))
            delay_s = check.unidentified_delay_s
            basis = (f'not identified: the envelope, stiffness and damping +-{spread:.0%}, '
                     f'delay {delay_s * 1e3:.0f} ms')
        noises = [m.noise_sd_m for m in models if m is not None]
        if models and len(noises) == len(models) and all(math.isfinite(n) for n in noises):
            steps = [m.quantization_m for m in models]
            noise_sd = max(math.hypot(m.noise_sd_m, (m.quantization_m if math.isfinite(
                m.quantization_m) else 0.0) / math.sqrt(12.0)) for m in models)
            basis += ', measured noise' + (' and quantization' if any(
                math.isfinite(q) and q > 0.0 for q in steps) else '')
        else:
            noise_sd = rig.health.unmeasured_noise_m
            basis += ', noise not measured (health.unmeasured_noise_m)'
        # a reading z sd off happens false_vents_per_day per channel and day (two such events
        # can make a false vent: a bound pulled past the truth, a reading past its bound)
        per_reading = check.false_vents_per_day / (2.0 * check.readings_per_s * _SECONDS_PER_DAY)
        z = NormalDist().inv_cdf(1.0 - per_reading)
        rise = slowest / check.expected_fraction
        statics = rig.bellows_statics()
        config = cls(statics=statics, area_m2=rig.effective_areas_m2, stiff_scale=stiff,
                     soft_scale=soft, expected_fraction=check.expected_fraction,
                     tolerance_m=1.0, stuck_time_s=check.stuck_time_s,
                     rise_time_constant_s=rise, ratchet_m=z * noise_sd,
                     pressure_time_constant_s=delay_s,
                     unmodelled_force_n=rig.health.unmodelled_force_n, noise_sd_m=noise_sd,
                     false_vents_per_day=check.false_vents_per_day, basis=basis)
        # what a bound can move while the pneumatics are still dead: its largest excursion
        # (from the lowest stop to the pressure limit's target) over the delay
        area = min(rig.effective_areas_m2)
        top = config.lower_target_m(limits.pressure_max_pa, area)
        delay_m = (top - statics.min_m) * (1.0 - math.exp(-delay_s / rise))
        return cls(**{**config.__dict__,
                      'tolerance_m': z * noise_sd + delay_m + check.tolerance_m})

    @property
    def channels(self) -> int:
        return len(self.area_m2)

    def describe(self) -> str:
        """One line: the bounds and what they were derived from."""
        return (f'k x{self.soft_scale:.2f}..x{self.stiff_scale:.2f}, bounds time constant '
                f'{self.rise_time_constant_s:.2f} s, pneumatics {self.pressure_time_constant_s:.3f}'
                f' s, ratchet {self.ratchet_m * 1e3:.3f} mm, tolerance '
                f'{self.tolerance_m * 1e3:.3f} mm (noise sd {self.noise_sd_m * 1e3:.3f} mm, '
                f'{self.false_vents_per_day:g} false vents per channel-day at most); {self.basis}')

    def lower_target_m(self, pressure_pa: float, area_m2: float) -> float:
        """Where the lower bound heads under a held chamber pressure (one channel; the kernel's
        own arithmetic, interpreted)."""
        targets = getattr(_targets_m, 'py_func', _targets_m)
        return targets(float(pressure_pa), float(pressure_pa), float(area_m2),
                       self.kernel_constants())[0]

    def kernel_constants(self) -> np.ndarray:
        """The scalars :func:`motion_check_loops` reads, in its order (see ``_C_*``)."""
        statics = self.statics
        return np.array([
            statics.stiffness_n_per_m * self.stiff_scale,
            statics.stiffness_n_per_m * self.soft_scale,
            statics.stiffening, statics.area_slope, statics.span_m, statics.min_m,
            statics.neutral_m, statics.max_m, self.expected_fraction, self.tolerance_m,
            self.stuck_time_s, self.ratchet_m, self.unmodelled_force_n,
            self.rise_time_constant_s, self.pressure_time_constant_s])

    def stuck_span_pa(self) -> np.ndarray:
        """The command span that must move a bellows by tolerance_m (per channel, Pa)."""
        return self.statics.pressure_for_displacement_pa(
            self.tolerance_m / self.expected_fraction, np.asarray(self.area_m2),
            stiffness_scale=self.stiff_scale)


class MotionCheck:
    """Per-channel motion check state (arrays of ``shape``, last axis the channels)."""

    def __init__(self, config: MotionCheckConfig, *, shape: tuple[int, ...] | None = None,
                 enabled: bool = True, compiled: bool | None = None) -> None:
        """``compiled``: run the compiled kernel (default: when numba is there) or the same
        function interpreted (False; True without numba is an error)."""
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
        self._compiled = _KERNEL is not None and (compiled is None or compiled)
        self._kernel = _KERNEL if self._compiled else _interpreted(motion_check_loops)
        self._constants = config.kernel_constants()
        self._area = np.ascontiguousarray(config.area_m2, dtype=float)
        self._span_per_channel = np.ascontiguousarray(config.stuck_span_pa(), dtype=float)
        statics = config.statics
        # The state lives in four blocks (the kernel's few arguments); every attribute below is
        # a view of its row (assigning to one copies into the block).
        self._floats = np.zeros((len(_FLOAT_STATE), *shape))
        self._integers = np.zeros((len(_INTEGER_STATE), *shape), dtype=np.int64)
        self._latched = np.zeros(shape, dtype=bool)
        self._fault = np.zeros(shape, dtype=np.int8)
        self.lower_m = np.full(shape, statics.min_m)
        self.upper_m = np.full(shape, statics.max_m)
        # (NaN equals nothing: the first call solves)
        self._lower_for_pa = np.nan
        self._upper_for_pa = np.nan
        self.latched_at_s = np.full(shape, math.nan)
        self.latched_reading_m = np.full(shape, math.nan)
        self.latched_bound_m = np.full(shape, math.nan)
        self._last_value = np.full(shape, math.nan)
        self._changed_at_s = np.full(shape, math.nan)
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
        follow = self.advance_clock(t_s)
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
            float(t_s), follow, bool(self.enabled), self._constants, self._area,
            self._span_per_channel, flat(applied_pa, np.float64),
            flat(displacement_m, np.float64), flat(valid, np.bool_), flat(new_sample, np.bool_),
            self._floats.reshape(rows, -1), self._integers.reshape(len(_INTEGER_STATE), -1),
            self._latched.reshape(-1), self._fault.reshape(-1), newly.reshape(-1))
        return newly

    @property
    def compiled(self) -> bool:
        """Whether this check runs the compiled kernel (else the same function interpreted)."""
        return self._compiled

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
        if fault is MotionFault.IDENTICAL_READINGS:
            return (f'stuck sensor: reading {reading_mm:.3f} mm identical for {held:.2f} s '
                    f'while the command changed (now {applied / 1e3:.1f} kPa)')
        above = fault is MotionFault.NO_MOTION_UNDER_VACUUM
        side = 'above' if above else 'below'
        when = f'{applied / 1e3:.1f} kPa, {held:.2f} s after the last plausible reading'
        if (applied > 0.0) == above and applied != 0.0:
            # past the bound away from the pressure's side: more than any plausible bellows
            what = 'pressure' if above else 'vacuum'
            return (f'too much motion under {what}: {when}; reading {reading_mm:.2f} mm is '
                    f'{side} the {bound_mm:.2f} mm the softest plausible bellows (k_t '
                    f'x{self.config.soft_scale:.2f}) can reach (a regulator past its command?)')
        what = 'vacuum' if above else 'pressure'
        return (f'no motion under {what}: {when}; reading {reading_mm:.2f} mm is {side} the '
                f'{bound_mm:.2f} mm the stiffest plausible bellows (k_t '
                f'x{self.config.stiff_scale:.2f}) must have reached')



# ----------------------------------------------------------------------------- the kernels
# the constants' order (MotionCheckConfig.kernel_constants)
(_C_K_STIFF, _C_K_SOFT, _C_STIFFENING, _C_SLOPE, _C_SPAN, _C_MIN, _C_NEUTRAL, _C_MAX,
 _C_FRACTION, _C_TOLERANCE, _C_STUCK_TIME, _C_RATCHET, _C_UNMODELLED, _C_RISE,
 _C_PRESSURE_TIME) = range(15)


def _displacement_m(pressure: float, area: float, k: float, stiffening: float,
                    area_slope: float, span: float, low: float, high: float) -> float:
    """:meth:`BellowsStatics.displacement_from_neutral_m` for one element (the same
    arithmetic): the linear part exactly, then Newton on the stiffening above neutral."""
    linear = k + area * area_slope * pressure / span
    d = area * pressure / linear
    if pressure > 0.0:
        cubic = k * stiffening / (3.0 * span * span)
        for _ in range(NEWTON_STEPS):
            residual = linear * d + cubic * (d * d * d) - area * pressure
            slope = linear + 3.0 * cubic * d * d
            step = d - residual / slope
            if step == d:            # a fixed point: the remaining steps would return it
                break
            d = step
    return min(max(d, low), high)


def _targets_m(lower_pa: float, upper_pa: float, area: float,
               constants: np.ndarray) -> tuple[float, float]:
    """Where the lower and upper bounds head under the least (``lower_pa``) and the most
    (``upper_pa``) chamber pressure, the force the model leaves out counted against the bound
    (less push for the lower, more for the upper): toward the pressure's side at least
    ``expected_fraction`` of the stiffest bellows' equilibrium, away from it at most the softest
    one's (the bellows is overdamped: nothing overshoots its equilibrium; the stops bound
    both)."""
    k_stiff, k_soft = constants[_C_K_STIFF], constants[_C_K_SOFT]
    stiffening, slope, span = constants[_C_STIFFENING], constants[_C_SLOPE], constants[_C_SPAN]
    neutral = constants[_C_NEUTRAL]
    low_d, high_d = constants[_C_MIN] - neutral, constants[_C_MAX] - neutral
    fraction = constants[_C_FRACTION]
    adverse = constants[_C_UNMODELLED] / area
    least = lower_pa - adverse
    most = upper_pa + adverse
    if least >= 0.0:
        lower = fraction * _displacement_m(least, area, k_stiff, stiffening, slope, span,
                                           low_d, high_d)
    else:
        lower = _displacement_m(least, area, k_soft, stiffening, slope, span, low_d, high_d)
    if most <= 0.0:
        upper = fraction * _displacement_m(most, area, k_stiff, stiffening, slope, span,
                                           low_d, high_d)
    else:
        upper = _displacement_m(most, area, k_soft, stiffening, slope, span, low_d, high_d)
    return neutral + lower, neutral + upper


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
    """:meth:`MotionCheck.update` element by element, in place (compiled, or interpreted as
    ``.py_func``: one source).

    Every array is flat (members x channels, channels last), the state blocks (rows of
    :data:`_FLOAT_STATE`, :data:`_INTEGER_STATE`) too; ``area_m2`` and ``span_needed_pa`` are
    per channel. ``constants``: see ``_C_*`` (:meth:`MotionCheckConfig.kernel_constants`).
    ``follow``: how far the bounds follow their targets over the elapsed time
    (:meth:`MotionCheck.advance_clock`); the pressure envelopes follow by the same elapsed time
    over their own time constant.
    """
    tolerance, stuck_time = constants[_C_TOLERANCE], constants[_C_STUCK_TIME]
    ratchet = constants[_C_RATCHET]
    rise, pressure_time = constants[_C_RISE], constants[_C_PRESSURE_TIME]
    # 1 - exp(-dt / pressure_time) from follow = 1 - exp(-dt / rise)
    if pressure_time > 0.0:
        pressure_follow = 1.0 - (1.0 - follow) ** (rise / pressure_time)
    else:
        pressure_follow = 1.0
    channels = area_m2.shape[0]
    lower, upper, previous_applied, plausible_at = floats[0], floats[1], floats[2], floats[3]
    last_value, changed_at, span_low, span_high = floats[4], floats[5], floats[6], floats[7]
    latched_at, latched_applied, latched_reading = floats[8], floats[9], floats[10]
    latched_bound, latched_held = floats[11], floats[12]
    pressure_low, pressure_high = floats[13], floats[14]
    lower_for, upper_for, lower_targets, upper_targets = (floats[15], floats[16], floats[17],
                                                          floats[18])
    identical, trips = integers[0], integers[1]
    for i in range(applied.shape[0]):
        area = area_m2[i % channels]
        before = previous_applied[i]
        # the chamber pressure's envelopes over the elapsed interval: a command reaches the
        # chamber no faster than the slowest plausible pneumatics, and may fall at once
        least = pressure_low[i]
        least = before if before < least else least + (before - least) * pressure_follow
        most = pressure_high[i]
        most = before if before > most else most + (before - most) * pressure_follow
        # within a pascal of a held command: there (far below any regulator's resolution), so
        # a held command's targets are solved once, not at every step of the approach
        if abs(before - least) <= _PRESSURE_SNAP_PA:
            least = before
        if abs(before - most) <= _PRESSURE_SNAP_PA:
            most = before
        pressure_low[i] = least
        pressure_high[i] = most
        if least == lower_for[i] and most == upper_for[i]:
            # the same pressures as at the last solve (a held command): the same targets
            lower_target, upper_target = lower_targets[i], upper_targets[i]
        else:
            lower_target, upper_target = _targets_m(least, most, area, constants)
            lower_for[i] = least
            upper_for[i] = most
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
            # a reading re-anchors the bound it passes (to within the noise it may carry):
            # the bounds describe what must happen from here
            low = _maximum(low, value - ratchet)
            high = _minimum(high, value + ratchet)
        lower[i] = low
        upper[i] = high


#: MotionCheck's state, in the rows of its blocks (the kernel's order)
_FLOAT_STATE = ('lower_m', 'upper_m', '_applied', '_plausible_at_s', '_last_value',
                '_changed_at_s', '_span_low', '_span_high', 'latched_at_s', 'latched_applied_pa',
                'latched_reading_m', 'latched_bound_m', 'latched_held_s',
                # the least and the most the chamber pressure can be (Pa)
                'pressure_low_pa', 'pressure_high_pa',
                # the kernel's memo: the pressures its bounds' targets were last solved for
                '_lower_for_pa', '_upper_for_pa', '_lower_target_m', '_upper_target_m')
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


def _interpreted(function):
    """The interpreted form of a kernel (its ``.py_func`` once compiled)."""
    return getattr(function, 'py_func', function)


def _compile():
    numba = load_numba()
    if numba is None:
        return None
    global _displacement_m, _targets_m, _minimum, _maximum
    # The helpers are compiled first: the kernel calls them as compiled functions.
    jit = numpy_rounding_jit(numba)
    _displacement_m, _minimum, _maximum = (jit(f) for f in (_displacement_m, _minimum,
                                                            _maximum))
    _targets_m = jit(_targets_m)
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
