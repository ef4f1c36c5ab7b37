"""The controller core, composed once: one estimator, the laws, bumpless transfer, one allocator.

Pure module (no rclpy). The controller node and the simulator's batch runner both drive this
one class, so a batch run computes what the node graph computes::

    from gastro_control.controllers import Controller, make_controller
    from gastro_control.config import ControllerConfig
    controller = Controller(rig, ControllerConfig(), active='fh_sdre')  # or make_controller(...)
    commands = controller.update(t_s, dt_s, measured_position_m, reference)
    # -> ChannelCommands(t_s, force_n, pressure_cmd_pa, vacuum_cmd_pa, valid)
    controller.switch('pd')                  # bumpless, from the next tick on
    controller.reconfigure(new_config)       # new gains / profile, bumpless, lines kept
    controller.velocity_estimate_m_s         # per channel, after update
    controller.reset()

One tick (:meth:`Controller.update`):

1. *observe*: measurements and reference in controller units (mm from the 6 mm neutral, mm/s,
   mm/s^2), validity per channel, the error's rate from the one
   :class:`~gastro_control.estimation.ErrorRateEstimator` (the reference's own rate is known);
2. *law*: the active law of :mod:`gastro_control.laws` turns the state and the reference into a
   force per bellows (N); only the active law runs;
3. *transfer*: :class:`~gastro_control.switching.BumplessTransfer` bridges a switch or retune;
4. *allocate*: the one :class:`~gastro_control.allocation.ForceAllocator` turns the force into
   pressure / vacuum commands (line rule, clamps).

``measured_position_m``: the sensed displacement per channel (m, 0..0.018, rig channel order);
NaN marks a missing or stale channel: its outputs are zero and ``valid`` False, the others go
on. ``reference``: a :class:`ReferenceSample` evaluated at the measurements' instant. Options
(keyword-only): ``sample_times_s`` (per-channel measurement stamps; the rate estimate then uses
each channel's own sample spacing and holds when a channel brought no new sample) and
``velocity_m_s`` (a velocity from elsewhere, e.g. a simulator's true state, instead of the
estimate).

Two engines, one arithmetic. The tick above, on the parts' own objects, is the numpy path. The
same tick as one loop over channels (:func:`controller_tick_loops`, compiled by numba when it is
installed, pinned; ``GASTRO_NUMBA=0`` turns it off) runs instead whenever it can: every law has
its branch there (the law hands it its gains, :meth:`~gastro_control.laws.FhSdreLaw.kernel_gains`)
and it updates the estimator's, the transfer's and the allocator's state in place. The tick of a
hand-over and a tick given ``velocity_m_s`` take the numpy path. Both give the same numbers bit
for bit (``test_composition.py``). Why: on 7 channels the numpy tick is ~60 small numpy calls,
~100 us; the compiled one a few microseconds, and the controller node and the simulator's batch
runs (an ensemble's wide rig of members x channels too) run the same one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gastro_control.allocation import (
    LINE_NONE,
    LINE_PRESSURE,
    LINE_VACUUM,
    Allocation,
    ForceAllocator,
)
from gastro_control.config import ControllerConfig
from gastro_control.estimation import ErrorRateEstimator
from gastro_control.laws import (
    LAW_NAMES,
    Law,
    NominalPlant,
    ReferenceState,
    TrackingState,
    build_laws,
)
from gastro_control.model import MM_PER_M, ChannelModel, build_channel_models
from gastro_control.switching import BumplessTransfer
from gastro_description.kernels import load_numba, numpy_rounding_jit
from gastro_description.rig import Rig
from gastro_description.signals import ChannelCommands, ReferenceSample

__all__ = [
    'CONTROLLER_NAMES',
    'Controller',
    'ControllerInputError',
    'Observation',
    'UnknownControllerError',
    'compiled',
    'controller_tick_loops',
    'make_controller',
]

CONTROLLER_NAMES = LAW_NAMES


class UnknownControllerError(ValueError):
    """A controller name that is not one of :data:`CONTROLLER_NAMES`."""


class ControllerInputError(ValueError):
    """Inputs of the wrong shape for this rig."""


@dataclass(frozen=True)
class Observation:
    """One tick's observed signals: what every law reads, and which channels are valid."""

    state: TrackingState
    reference: ReferenceState
    valid: np.ndarray
    #: the velocity estimate in m/s (NaN for an invalid channel), for control/state
    velocity_m_s: np.ndarray


def _check_name(name: str) -> str:
    if name not in CONTROLLER_NAMES:
        raise UnknownControllerError(
            f'unknown controller {name!r} (known: {", ".join(CONTROLLER_NAMES)})')
    return name


class Controller:
    """The control core: the active law among all four, one estimator, one allocator."""

    def __init__(self, rig: Rig, config: ControllerConfig | None = None, *,
                 active: str = 'fh_sdre', compiled: bool | None = None) -> None:
        """``compiled``: the compiled tick (default: when numba is there) or always the numpy
        path (False; True without numba is an error)."""
        if compiled and _KERNEL is None:
            raise ControllerInputError('compiled=True, but the compiled controller tick is off '
                                       '(numba missing or GASTRO_NUMBA=0)')
        self.rig = rig
        self.config = config if config is not None else ControllerConfig()
        self._active = _check_name(active)
        self._channels = len(rig.channels)
        self._neutral_m = rig.course.neutral_m
        self.models: tuple[ChannelModel, ...] = build_channel_models(rig)
        self.estimator = ErrorRateEstimator(
            self._channels, time_constant_s=self.config.velocity_filter_s)
        self.allocator = ForceAllocator(
            rig, rule=self.config.line_rule, force_deadband_n=self.config.force_deadband_n,
            measurement_deadband_m=self.config.measurement_deadband_m)
        self.transfer = BumplessTransfer(
            self._channels, time_constant_s=self.config.bumpless_time_constant_s)
        self._build_laws()
        self._velocity_m_s = np.full(self._channels, np.nan)
        self.last_allocation: Allocation | None = None
        self._kernel = _KERNEL if compiled is None or compiled else None

    def _build_laws(self) -> None:
        self.plant = NominalPlant.from_rig(self.rig, u_unit=self.config.u_unit,
                                           models=self.models)
        self.laws: dict[str, Law] = build_laws(self.plant, self.config)

    # -- what runs ----------------------------------------------------------------------------
    @property
    def channels(self) -> int:
        return self._channels

    @property
    def active(self) -> str:
        return self._active

    @property
    def active_law(self) -> Law:
        return self.laws[self._active]

    def law(self, name: str) -> Law:
        return self.laws[_check_name(name)]

    @property
    def velocity_estimate_m_s(self) -> np.ndarray:
        """Velocity per channel (m/s) after the last update; NaN for an invalid channel."""
        return self._velocity_m_s.copy()

    def switch(self, name: str) -> None:
        """Make ``name`` the active law from the next tick on (bumpless)."""
        _check_name(name)
        if name != self._active:
            self._active = name
            # the incoming law starts afresh (the FH-SDRE arms a new horizon)
            self.laws[name].reset()
            self.transfer.hand_over()

    def reconfigure(self, config: ControllerConfig) -> None:
        """New gains, profile or options from the next tick on (bumpless; lines and the rate
        estimate kept)."""
        self.config = config
        self.estimator.retune(time_constant_s=config.velocity_filter_s)
        self.allocator.retune(rule=config.line_rule, force_deadband_n=config.force_deadband_n,
                              measurement_deadband_m=config.measurement_deadband_m)
        self.transfer.retune(time_constant_s=config.bumpless_time_constant_s)
        self._build_laws()
        self.transfer.hand_over()

    def reset(self) -> None:
        """Forget every state (rate filter, horizon, transfer offset, pneumatic lines)."""
        self.estimator.reset()
        self.allocator.reset()
        self.transfer.reset()
        for law in self.laws.values():
            law.reset()
        self._velocity_m_s[:] = np.nan
        self.last_allocation = None

    # -- one tick -----------------------------------------------------------------------------
    def _check(self, name: str, values: np.ndarray | None) -> np.ndarray | None:
        if values is None:
            return None
        if (type(values) is np.ndarray and values.dtype == np.float64
                and values.shape == (self._channels,) and values.flags.c_contiguous):
            return values                                    # (the common case, cheaply)
        # contiguous: the compiled tick takes contiguous arrays only
        array = np.ascontiguousarray(values, dtype=float)
        if array.shape != (self._channels,):
            raise ControllerInputError(
                f'{name} must have one value per channel ({self._channels}), got {array.shape}')
        return array

    def observe(self, t_s: float, measured_position_m: np.ndarray, reference: ReferenceSample,
                *, sample_times_s: np.ndarray | None = None,
                velocity_m_s: np.ndarray | None = None) -> Observation:
        """Errors, rate (the estimator advances), validity: what every law reads."""
        measured = self._check('measured_position_m', measured_position_m)
        # the checked (float64) arrays: a float32 reference is computed in float64, as the
        # compiled tick does
        ref_position = self._check('reference position', reference.position_m)
        ref_velocity = self._check('reference velocity', reference.velocity_m_s)
        ref_acceleration = self._check('reference acceleration', reference.acceleration_m_s2)
        times = self._check('sample_times_s', sample_times_s)
        if times is None:
            times = np.full(self._channels, float(t_s))
        velocity = self._check('velocity_m_s', velocity_m_s)
        ref_mm = (ref_position - self._neutral_m) * MM_PER_M
        ref_vel = ref_velocity * MM_PER_M
        ref_acc = ref_acceleration * MM_PER_M
        position_mm = (measured - self._neutral_m) * MM_PER_M
        # NaN anywhere in a channel's inputs propagates into this sum: one test finds them all.
        error_mm = position_mm - ref_mm
        valid = np.isfinite(error_mm + ref_vel + ref_acc)
        if not valid.all():
            error_mm = np.where(valid, error_mm, np.nan)
        rate = self.estimator.update(error_mm, times)
        if velocity is not None:
            rate = np.where(np.isfinite(velocity), velocity * MM_PER_M - ref_vel, rate)
            valid &= np.isfinite(velocity)
        velocity_mm_s = ref_vel + rate
        velocity_estimate = velocity_mm_s / MM_PER_M
        if not valid.all():
            # invalid channels read zeros (their command is zeroed after the law anyway)
            velocity_estimate[~valid] = np.nan
            error_mm, rate, position_mm, velocity_mm_s, ref_mm, ref_vel, ref_acc = (
                np.where(valid, values, 0.0) for values in (
                    error_mm, rate, position_mm, velocity_mm_s, ref_mm, ref_vel, ref_acc))
        return Observation(
            state=TrackingState(error_mm=error_mm, error_rate_mm_s=rate,
                                position_mm=position_mm, velocity_mm_s=velocity_mm_s),
            reference=ReferenceState(position_mm=ref_mm, velocity_mm_s=ref_vel,
                                     acceleration_mm_s2=ref_acc),
            valid=valid, velocity_m_s=velocity_estimate)

    def demand(self, t_s: float, dt_s: float, observation: Observation) -> np.ndarray:
        """The active law's force (N) on an observation; 0 for invalid channels."""
        force = self.active_law.update(float(t_s), float(dt_s), observation.state,
                                       observation.reference)
        if not observation.valid.all():
            force = np.where(observation.valid, force, 0.0)
        self._velocity_m_s = observation.velocity_m_s
        return force

    def compute_demand(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
                       reference: ReferenceSample, *, sample_times_s: np.ndarray | None = None,
                       velocity_m_s: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Force the active law asks for (N), before transfer and pneumatics, and validity."""
        observation = self.observe(t_s, measured_position_m, reference,
                                   sample_times_s=sample_times_s, velocity_m_s=velocity_m_s)
        return self.demand(t_s, dt_s, observation), observation.valid

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample, *, sample_times_s: np.ndarray | None = None,
               velocity_m_s: np.ndarray | None = None) -> ChannelCommands:
        """One control tick: commands for every channel (compiled when it can, see above)."""
        law = self.active_law
        if (self._kernel is None or velocity_m_s is not None or self.transfer.pending
                or not hasattr(law, 'kernel_gains')):
            return self.update_numpy(t_s, dt_s, measured_position_m, reference,
                                     sample_times_s=sample_times_s, velocity_m_s=velocity_m_s)
        channels = self._channels
        measured = self._check('measured_position_m', measured_position_m)
        ref_pos = self._check('reference position', reference.position_m)
        ref_vel = self._check('reference velocity', reference.velocity_m_s)
        ref_acc = self._check('reference acceleration', reference.acceleration_m_s2)
        times = self._check('sample_times_s', sample_times_s)
        if times is None:
            times = np.full(channels, float(t_s))
        gain_e, gain_r = law.kernel_gains(float(t_s))
        estimator, transfer, allocator = self.estimator, self.transfer, self.allocator
        fade = transfer.fade(float(t_s))
        plant = self.plant
        out = np.empty((5, channels))
        flags = np.empty((2, channels), dtype=bool)
        self._kernel(
            law.kernel_code, self.config.feedforward, self._neutral_m,
            measured, ref_pos, ref_vel, ref_acc, times, estimator.time_constant_s,
            estimator._last_error, estimator._last_time, estimator._rate, gain_e, gain_r,
            plant.mass, plant.k_t, plant.c_t, plant.input_gain, fade is not None,
            0.0 if fade is None else fade, transfer._offset_n, allocator.rule == 'force',
            allocator.force_deadband_n, allocator.measurement_deadband_m, allocator.area_m2,
            allocator.pressure_max_pa, allocator.vacuum_min_pa, allocator._line, out, flags)
        transfer._pending = False
        transfer._last_output_n = out[4]
        self._velocity_m_s = out[3]
        valid = flags[0]
        self.last_allocation = Allocation(pressure_cmd_pa=out[0], vacuum_cmd_pa=out[1],
                                          applied_force_n=out[2], line=allocator._line.copy(),
                                          saturated=flags[1])
        return ChannelCommands(t_s=float(t_s), force_n=out[2], pressure_cmd_pa=out[0],
                               vacuum_cmd_pa=out[1], valid=valid)

    def update_numpy(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
                     reference: ReferenceSample, *, sample_times_s: np.ndarray | None = None,
                     velocity_m_s: np.ndarray | None = None) -> ChannelCommands:
        """:meth:`update` on the parts' objects, in numpy (the fallback; the same numbers)."""
        demand, valid = self.compute_demand(
            t_s, dt_s, measured_position_m, reference, sample_times_s=sample_times_s,
            velocity_m_s=velocity_m_s)
        force = self.transfer.apply(float(t_s), demand, valid)
        allocation = self.allocator.allocate(force, measured_position_m, valid)
        self.last_allocation = allocation
        return ChannelCommands(t_s=float(t_s), force_n=allocation.applied_force_n,
                               pressure_cmd_pa=allocation.pressure_cmd_pa,
                               vacuum_cmd_pa=allocation.vacuum_cmd_pa, valid=valid.copy())


def make_controller(name: str, rig: Rig, config: ControllerConfig | None = None, *,
                    compiled: bool | None = None) -> Controller:
    """The controller core for ``rig`` with law ``name`` active (one of
    :data:`CONTROLLER_NAMES`)."""
    return Controller(rig, config, active=name, compiled=compiled)


# -- the compiled tick ----------------------------------------------------------------------

_FH_SDRE, _FL_LQR, _PD, _OPEN_LOOP = (CONTROLLER_NAMES.index(name) for name in (
    'fh_sdre', 'fl_lqr', 'pd', 'open_loop'))


def controller_tick_loops(law: int, feedforward: bool, neutral_m: float, measured: np.ndarray,
                          ref_position_m: np.ndarray, ref_velocity_m_s: np.ndarray,
                          ref_acceleration_m_s2: np.ndarray, sample_times_s: np.ndarray,
                          rate_time_constant_s: float, last_error: np.ndarray,
                          last_time: np.ndarray, rate_state: np.ndarray, gain_e: np.ndarray,
                          gain_r: np.ndarray, mass: np.ndarray, k_t: np.ndarray,
                          c_t: np.ndarray, input_gain: np.ndarray, has_offset: bool,
                          fade: float, offset_n: np.ndarray, force_rule: bool,
                          force_deadband_n: float, measurement_deadband_m: float,
                          area_m2: np.ndarray, pressure_max_pa: float, vacuum_min_pa: float,
                          line: np.ndarray, out: np.ndarray, flags: np.ndarray) -> None:
    """:meth:`Controller.update_numpy` channel by channel, in place (for the compiler).

    observe (units, validity, :class:`ErrorRateEstimator`), the law ``law`` (index in
    :data:`CONTROLLER_NAMES`, gains ``gain_e``/``gain_r``), :class:`BumplessTransfer` without a
    pending hand-over (the offset faded by ``fade``) and :class:`ForceAllocator`, with the same
    expressions in the same order. Updates the estimator's, transfer's and allocator's state
    arrays; ``out`` rows: pressure, vacuum, applied force, velocity estimate (m/s), the
    transfer's output force; ``flags`` rows: valid, saturated.
    """
    for i in range(measured.shape[0]):
        # -- observe
        ref_mm = (ref_position_m[i] - neutral_m) * MM_PER_M
        ref_vel = ref_velocity_m_s[i] * MM_PER_M
        ref_acc = ref_acceleration_m_s2[i] * MM_PER_M
        position_mm = (measured[i] - neutral_m) * MM_PER_M
        error_mm = position_mm - ref_mm
        valid = math.isfinite(error_mm + ref_vel + ref_acc)
        if not valid:
            error_mm = math.nan
        # the rate estimator (ErrorRateEstimator.update)
        when = sample_times_s[i]
        estimator_valid = math.isfinite(error_mm) and math.isfinite(when)
        started = estimator_valid and math.isfinite(last_error[i])
        spacing = when - last_time[i] if started else 0.0
        advancing = started and spacing > 0.0
        if advancing:
            if rate_time_constant_s > 0.0:
                keep = math.exp(-spacing / rate_time_constant_s)
            else:
                keep = 0.0
            difference = (error_mm - last_error[i]) / spacing
            rate_state[i] = keep * rate_state[i] + (1.0 - keep) * difference
        if not estimator_valid or not started:
            rate_state[i] = 0.0
        if estimator_valid and (advancing or not started):
            last_error[i] = error_mm
            last_time[i] = when
        if not estimator_valid:
            last_error[i] = math.nan
            last_time[i] = math.nan
        rate = rate_state[i]
        velocity_mm_s = ref_vel + rate
        velocity_estimate = velocity_mm_s / MM_PER_M
        if not valid:
            velocity_estimate = math.nan
            error_mm = rate = position_mm = velocity_mm_s = ref_mm = ref_vel = ref_acc = 0.0
        # -- the law
        e_part = gain_e[i] * error_mm + gain_r[i] * rate
        ff = mass[i] * ref_acc + c_t[i] * ref_vel + k_t[i] * ref_mm
        if law == _FH_SDRE:
            feedback_n = e_part * input_gain[i]
            demand = ff - feedback_n if feedforward else -feedback_n
        elif law == _FL_LQR:
            outer = -e_part
            if feedforward:
                demand = ff + mass[i] * outer + k_t[i] * error_mm + c_t[i] * rate
            else:
                demand = mass[i] * outer + k_t[i] * position_mm + c_t[i] * velocity_mm_s
        elif law == _PD:
            demand = -e_part * input_gain[i]
        else:
            demand = ff
        if not valid:
            demand = 0.0
        # -- bumpless transfer (no hand-over pending)
        if valid:
            force = demand + (offset_n[i] * fade if has_offset else 0.0)
        else:
            force = 0.0
            offset_n[i] = 0.0
        # -- allocation
        allocation_valid = valid and math.isfinite(force)
        chosen = line[i]
        if force_rule:
            if force > force_deadband_n:
                chosen = LINE_PRESSURE
            if force < -force_deadband_n:
                chosen = LINE_VACUUM
        else:
            above = measured[i] > neutral_m + measurement_deadband_m
            below = measured[i] < neutral_m - measurement_deadband_m
            if above:
                chosen = LINE_PRESSURE
            if below:
                chosen = LINE_VACUUM
            if not above and not below and chosen == LINE_NONE:
                if force > force_deadband_n:
                    chosen = LINE_PRESSURE
                if force < -force_deadband_n:
                    chosen = LINE_VACUUM
        if not allocation_valid:
            chosen = LINE_NONE
        line[i] = chosen
        demand_pa = (force if allocation_valid else 0.0) / area_m2[i]
        pressure = min(max(demand_pa, 0.0), pressure_max_pa) if chosen == LINE_PRESSURE else 0.0
        vacuum = min(max(demand_pa, vacuum_min_pa), 0.0) if chosen == LINE_VACUUM else 0.0
        saturated = allocation_valid and (
            demand_pa > pressure_max_pa and chosen == LINE_PRESSURE
            or demand_pa < vacuum_min_pa and chosen == LINE_VACUUM)
        out[0, i] = pressure + 0.0
        out[1, i] = vacuum + 0.0
        out[2, i] = (pressure + vacuum) * area_m2[i]
        out[3, i] = velocity_estimate
        out[4, i] = force
        flags[0, i] = valid
        flags[1, i] = saturated


def _compile():
    numba = load_numba()
    if numba is None:
        return None
    kernel = numpy_rounding_jit(numba)(controller_tick_loops)
    # loaded from numba's cache at import (compiled once per machine, in make build)
    kernel.compile('void(i8, b1, f8, f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8, f8[::1], '
                   'f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], b1, '
                   'f8, f8[::1], b1, f8, f8, f8[::1], f8, f8, i8[::1], f8[:, ::1], b1[:, ::1])')
    return kernel


_KERNEL = _compile()


def compiled() -> bool:
    """Whether :class:`Controller` runs the compiled tick by default."""
    return _KERNEL is not None
