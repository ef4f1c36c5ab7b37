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
   pressure / vacuum commands (line rule on the reference's force, hysteresis, the rig's
   minimum dwell, clamps).

``measured_position_m``: the sensed displacement per channel (m, 0..0.018, rig channel order);
NaN marks a missing or stale channel: its outputs are zero and ``valid`` False, the others go
on. ``reference``: a :class:`ReferenceSample` evaluated at the measurements' instant. Options
(keyword-only): ``sample_times_s`` (per-channel measurement stamps; the rate estimate then uses
each channel's own sample spacing and holds when a channel brought no new sample) and
``velocity_m_s`` (a velocity from elsewhere, e.g. a simulator's true state, instead of the
estimate).

Two engines, one arithmetic. The tick above, on the parts' own objects, is the numpy path. The
same tick as one loop over channels (:func:`controller_tick_loops`, compiled by numba when it is
installed, pinned; ``GASTRO_NUMBA=0`` turns it off) runs instead whenever it can: one copy per
law class, which calls the law's own ``step`` (and ``prepare``) compiled, the functions the numpy
path calls in Python (:class:`gastro_control.laws.SteppedLaw`: the law's arithmetic is written
once, in its module), and it updates the estimator's, the transfer's, the allocator's and the
law's state in place. A law the compiled tick cannot run exactly runs its own update on the
numpy path, and ``compiled=True`` refuses it by name (never another law's arithmetic, never
open loop, in its place). The tick of a hand-over and a tick given ``velocity_m_s`` take the
numpy path. Both give the same numbers bit for bit (``test_composition.py``,
``test_fast_tick.py``). Why: on 7 channels the numpy tick is ~60 small numpy calls, 50-100 us;
the compiled one ~4.5 us (the kernel's arithmetic ~0.3 us; the rest is the call and the
results, kept small: the configuration packed once by :meth:`_pack`, input lengths checked
inside the kernel, results built without the dataclasses' ``__init__``), and the controller
node and the simulator's batch runs (an ensemble's wide rig of members x channels too) run the
same one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gastro_control.allocation import (
    Allocation,
    ForceAllocator,
    allocate_channel,
    reference_force_n,
)
from gastro_control.config import ControllerConfig
from gastro_control.estimation import ErrorRateEstimator, error_rate_channel
from gastro_control.laws import (
    Law,
    NominalPlant,
    ReferenceState,
    SteppedLaw,
    TrackingState,
    build_laws,
)
from gastro_control.model import MM_PER_M, ChannelModel, build_channel_models
from gastro_control.registry import LAW_NAMES, UnknownLawError, check_law_name
from gastro_control.switching import BumplessTransfer
from gastro_description.kernels import (
    drop_stale_cache,
    load_numba,
    numpy_rounding_jit,
    renamed,
    with_globals,
)
from gastro_description.rig import Rig
from gastro_description.signals import ChannelCommands, ReferenceSample

__all__ = [
    'CONTROLLER_NAMES',
    'Controller',
    'ControllerInputError',
    'Observation',
    'UnknownControllerError',
    'compiled',
    'compiled_tick',
    'controller_tick_loops',
    'make_controller',
]

#: the registry's law names (gastro_control.registry.LAWS)
CONTROLLER_NAMES = LAW_NAMES
#: a law name the registry does not have (the registry's error, under its older name here)
UnknownControllerError = UnknownLawError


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


_check_name = check_law_name


class Controller:
    """The control core: the active law among all four, one estimator, one allocator."""

    def __init__(self, rig: Rig, config: ControllerConfig | None = None, *,
                 active: str = 'fh_sdre', compiled: bool | None = None,
                 line_min_dwell_s: float | None = None) -> None:
        """``compiled``: the compiled tick (default: when numba is there) or always the numpy
        path (False; True without numba is an error). ``line_min_dwell_s``: how long a channel
        holds a pneumatic line at least (default the rig's ``pneumatics.solenoid_min_dwell_s``;
        0 only to measure what the dwell buys)."""
        if compiled and _NUMBA is None:
            raise ControllerInputError('compiled=True, but the compiled controller tick is off '
                                       '(numba missing or GASTRO_NUMBA=0)')
        self._compiled_demanded = bool(compiled)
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
            measurement_deadband_m=self.config.measurement_deadband_m,
            min_dwell_s=line_min_dwell_s)
        self.transfer = BumplessTransfer(
            self._channels, time_constant_s=self.config.bumpless_time_constant_s)
        #: whether update runs the compiled tick when the active law has one
        self._kernel = _NUMBA is not None and (compiled is None or compiled)
        self._build_laws()
        self._velocity_m_s = np.full(self._channels, np.nan)
        self.last_allocation: Allocation | None = None
        self._refuse_uncompiled(self._active)

    def _build_laws(self) -> None:
        self.plant = NominalPlant.from_rig(self.rig, u_unit=self.config.u_unit,
                                           models=self.models)
        self.laws: dict[str, Law] = build_laws(self.plant, self.config)
        self._pack()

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
        self._refuse_uncompiled(name)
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

    def compiled_refusal(self, name: str | None = None) -> str | None:
        """Why law ``name`` (default: the active one) cannot run in the compiled tick, naming
        the law; None when it can: the law is a :class:`SteppedLaw` whose ``update`` is
        SteppedLaw's (a class with an update of its own computes arithmetic its ``step`` does
        not, which the compiled tick would silently replace)."""
        name = self._active if name is None else _check_name(name)
        if not self._kernel:
            return (f'controller {name!r}: the compiled controller tick is off (numba missing, '
                    'GASTRO_NUMBA=0 or compiled=False)')
        return _law_refusal(name, self.laws[name])

    def _refuse_uncompiled(self, name: str) -> None:
        """compiled=True: a law the compiled tick cannot run is refused, before any tick."""
        if self._compiled_demanded and (reason := self.compiled_refusal(name)) is not None:
            raise ControllerInputError(f'compiled=True, but {reason}')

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

    def _pack(self) -> None:
        """The compiled tick's per-configuration arrays, made once (at start and at each
        reconfigure), so that a tick hands the kernel a few arrays, not thirty arguments."""
        allocator, plant = self.allocator, self.plant
        settings = np.empty(_S_ALLOCATION + len(allocator.settings))
        settings[_S_NEUTRAL] = self._neutral_m
        settings[_S_RATE_TIME_CONSTANT] = self.estimator.time_constant_s
        settings[_S_FEEDFORWARD] = 1.0 if self.config.feedforward else 0.0
        # the allocator's own settings, as allocate_channel reads them
        settings[_S_ALLOCATION:] = allocator.settings
        self._settings = settings
        params = np.empty((_PARAMS, self._channels))
        params[_P_MASS] = plant.mass
        params[_P_K_T] = plant.k_t
        params[_P_C_T] = plant.c_t
        params[_P_INPUT_GAIN] = plant.input_gain
        params[_P_AREA] = allocator.area_m2
        self._params = params
        #: each law's compiled tick (None: it runs its own update in numpy), got now (loaded
        #: from numba's cache), not at a switch
        self._ticks = {name: _tick_of(type(law)) if self._kernel
                       and _law_refusal(name, law) is None else None
                       for name, law in self.laws.items()}

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample, *, sample_times_s: np.ndarray | None = None,
               velocity_m_s: np.ndarray | None = None) -> ChannelCommands:
        """One control tick: commands for every channel (compiled when it can, see above)."""
        transfer = self.transfer
        law = self.laws[self._active]
        # (a law the compiled tick cannot run runs its own update, in numpy: never another's)
        tick = self._ticks[self._active]
        if tick is None or velocity_m_s is not None or transfer.pending:
            return self.update_numpy(t_s, dt_s, measured_position_m, reference,
                                     sample_times_s=sample_times_s, velocity_m_s=velocity_m_s)
        t = float(t_s)
        if not law.kernel_prepares:
            # the law's table is filled here, before the tick: refuse bad inputs first (a
            # refused tick changes nothing, the law's clock included)
            measured_position_m, reference, sample_times_s = self._checked(
                measured_position_m, reference, sample_times_s, copy=False)
            law.fill_table(t)
        fade = transfer.fade(t)
        channels = self._channels
        out = np.empty((5, channels))
        flags = np.empty((2, channels), dtype=bool)
        estimator, allocator = self.estimator, self.allocator
        arguments = [
            t, sample_times_s is not None, fade is not None, 0.0 if fade is None else fade,
            self._settings, self._params, law.kernel_vector, law.kernel_clock,
            law.kernel_table, law.kernel_index, law.kernel_params, law.kernel_state,
            estimator._last_error, estimator._last_time, estimator._rate, transfer._offset_n,
            allocator._line, allocator._line_since_s, measured_position_m, reference.position_m,
            reference.velocity_m_s, reference.acceleration_m_s2,
            sample_times_s if sample_times_s is not None else measured_position_m, out, flags]
        try:
            status = tick(*arguments)
        except TypeError:
            # not float64 / contiguous / writable, or not an array at all: checked (wrong
            # shapes raise ControllerInputError), converted and run again
            status = _REFUSED
        if status == _REFUSED:
            arguments[_A_MEASURED], checked_reference, times = self._checked(
                measured_position_m, reference, sample_times_s, copy=True)
            arguments[_A_MEASURED + 1:_A_MEASURED + 5] = (
                checked_reference.position_m, checked_reference.velocity_m_s,
                checked_reference.acceleration_m_s2,
                times if times is not None else arguments[_A_MEASURED])
            status = tick(*arguments)
        if status != _DONE:
            self.kernel_failed(t, status)
        transfer.ticked(out[4])
        self._velocity_m_s = out[3]
        pressure, vacuum, force = out[0], out[1], out[2]
        self.last_allocation = _allocation(pressure, vacuum, force, allocator._line.copy(),
                                           flags[1])
        return _commands(t, force, pressure, vacuum, flags[0])

    # -- for a caller that runs the compiled tick itself --------------------------------------
    def kernel_arguments(self, t_s: float) -> tuple | None:
        """The compiled tick's configuration and state, for a compiled caller that ticks this
        core itself from ``t_s`` on (the simulator's batch runs, ``gastro_sim.run_kernel``):
        the active law's compiled tick (:func:`compiled_tick`), then its arguments
        ``settings`` to ``line_since_s``, in order. None when :meth:`update` would not run that
        tick alone at ``t_s`` (:meth:`kernel_refusal` says why, naming the law): no compiled tick, a
        law the compiled tick cannot run, a law table filled in Python (FH-SDRE on channels
        of different models), a hand-over pending, a transfer offset still fading, or a
        subclass with an ``update`` of its own (a caller ticking the kernel would bypass it).
        The caller ticks with ``has_times`` and without an offset, then hands the last tick's
        results to :meth:`kernel_ticked`."""
        if self.kernel_refusal(t_s) is not None:
            return None
        transfer, law = self.transfer, self.laws[self._active]
        estimator, allocator = self.estimator, self.allocator
        return (_tick_of(type(law)), self._settings, self._params, law.kernel_vector,
                law.kernel_clock, law.kernel_table, law.kernel_index, law.kernel_params,
                law.kernel_state, estimator._last_error, estimator._last_time, estimator._rate,
                transfer._offset_n, allocator._line, allocator._line_since_s)

    def kernel_refusal(self, t_s: float) -> str | None:
        """Why :meth:`kernel_arguments` gives None at ``t_s`` (naming the law), or None."""
        if type(self).update is not Controller.update:
            return (f'{type(self).__name__} has an update of its own (a caller ticking the '
                    'compiled kernel would bypass it)')
        if (reason := self.compiled_refusal()) is not None:
            return reason
        transfer, law = self.transfer, self.laws[self._active]
        if transfer.pending:
            return f'controller {self._active!r}: a bumpless hand-over is pending'
        if transfer.fade(float(t_s)) is not None:
            return f'controller {self._active!r}: a bumpless transfer offset is still fading'
        if not law.kernel_prepares:
            return (f"controller {self._active!r}: its table is filled in Python before each "
                    "tick (FH-SDRE: the channels' models differ), not in the compiled tick")
        return None

    def kernel_ticked(self, out: np.ndarray, flags: np.ndarray) -> None:
        """What :meth:`update` keeps of its compiled tick, from the caller's last tick
        (``out``, ``flags`` as :func:`controller_tick_loops` wrote them; copied)."""
        self.transfer.ticked(out[4].copy())
        self._velocity_m_s = out[3].copy()
        self.last_allocation = _allocation(out[0].copy(), out[1].copy(), out[2].copy(),
                                           self.allocator._line.copy(), flags[1].copy())

    def kernel_failed(self, t_s: float, status: int) -> None:
        """Raise what :meth:`update` raises for a compiled tick at ``t_s`` that returned
        ``status`` (the Riccati solver's own error for a bad time to go)."""
        if status == _PREPARE_REFUSED:
            self.laws[self._active].kernel_gains(float(t_s))     # (the law's own error)
        reason = _STATUS_TEXT.get(status, 'an unknown status')
        raise RuntimeError(f'compiled controller tick of {self._active!r} failed at '
                           f't = {t_s!r} s: {reason} (status {status})')

    def _checked(self, measured_position_m: np.ndarray, reference: ReferenceSample,
                 sample_times_s: np.ndarray | None, *, copy: bool
                 ) -> tuple[np.ndarray, ReferenceSample, np.ndarray | None]:
        """The inputs checked (ControllerInputError for a wrong shape) and, with ``copy``,
        as fresh float64 arrays the compiled tick takes."""
        check = self._check_copy if copy else self._check
        measured = check('measured_position_m', measured_position_m)
        position = check('reference position', reference.position_m)
        velocity = check('reference velocity', reference.velocity_m_s)
        acceleration = check('reference acceleration', reference.acceleration_m_s2)
        times = check('sample_times_s', sample_times_s)
        if copy:
            reference = ReferenceSample(reference.t_s, position, velocity, acceleration)
        return measured, reference, times

    def _check_copy(self, name: str, values: np.ndarray | None) -> np.ndarray | None:
        if values is None:
            return None
        array = np.array(values, dtype=np.float64)
        if array.shape != (self._channels,):
            raise ControllerInputError(
                f'{name} must have one value per channel ({self._channels}), got {array.shape}')
        return array

    def update_numpy(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
                     reference: ReferenceSample, *, sample_times_s: np.ndarray | None = None,
                     velocity_m_s: np.ndarray | None = None) -> ChannelCommands:
        """:meth:`update` on the parts' objects, in numpy (the fallback; the same numbers)."""
        observation = self.observe(t_s, measured_position_m, reference,
                                   sample_times_s=sample_times_s, velocity_m_s=velocity_m_s)
        demand, valid = self.demand(t_s, dt_s, observation), observation.valid
        force = self.transfer.apply(float(t_s), demand, valid)
        plant, ref = self.plant, observation.reference
        feedforward_n = reference_force_n.py_func(
            plant.mass, plant.k_t, plant.c_t, ref.position_mm, ref.velocity_mm_s,
            ref.acceleration_mm_s2)
        allocation = self.allocator.allocate(float(t_s), force, measured_position_m, valid,
                                             feedforward_n=feedforward_n)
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

# the compiled tick's status
_DONE, _REFUSED, _PREPARE_REFUSED = 0, 1, 2
_STATUS_TEXT = {
    _REFUSED: 'an input or state array without one value per channel',
    _PREPARE_REFUSED: "the law's prepare refused the tick (FH-SDRE: its time to go is not "
                      'finite and >= 0)',
}
#: the position of ``measured`` in the compiled tick's arguments (the inputs follow it)
_A_MEASURED = 18
# settings (scalars of the configuration; from _S_ALLOCATION on the allocator's settings)
(_S_NEUTRAL, _S_RATE_TIME_CONSTANT, _S_FEEDFORWARD, _S_ALLOCATION) = range(4)
# rows of params (per channel)
_P_MASS, _P_K_T, _P_C_T, _P_INPUT_GAIN, _P_AREA, _PARAMS = range(6)


def controller_tick_loops(t_s: float, has_times: bool, has_offset: bool, fade: float,
                          settings: np.ndarray, params: np.ndarray, vector: np.ndarray,
                          clock: np.ndarray, gains: np.ndarray, gain_index: np.ndarray,
                          law_params: np.ndarray, law_state: np.ndarray,
                          last_error: np.ndarray, last_time: np.ndarray,
                          rate_state: np.ndarray, offset_n: np.ndarray, line: np.ndarray,
                          line_since_s: np.ndarray, measured: np.ndarray,
                          ref_position_m: np.ndarray, ref_velocity_m_s: np.ndarray,
                          ref_acceleration_m_s2: np.ndarray,
                          sample_times_s: np.ndarray, out: np.ndarray, flags: np.ndarray) -> int:
    """:meth:`Controller.update_numpy` channel by channel, in place (for the compiler).

    One law's tick: the law's ``prepare`` and ``step`` (:class:`gastro_control.laws.SteppedLaw`)
    are the globals ``_law_prepare`` and ``_law_step``, compiled into a copy of this function
    per law class (:func:`compiled_tick`); in Python they are SteppedLaw's (which raise).

    Returns 0 when done; 1 (and changes nothing) when an input does not have one value per
    channel; the law's ``prepare`` status (and changes nothing) when it refuses the tick.

    ``settings`` and ``params`` (rows per channel) are the configuration, see
    :meth:`Controller._pack`. observe (units, validity, :class:`ErrorRateEstimator`; a channel's
    sample time is ``sample_times_s`` when ``has_times``, else ``t_s``), the law (first its
    ``prepare`` on ``vector``, ``clock`` and ``gains``, then its ``step`` per channel: channel
    i's gains on e and e_dot are ``gains[gain_index[i]]``, its parameters and state the
    columns i of ``law_params`` and ``law_state``),
    :class:`BumplessTransfer` without a pending hand-over (the offset faded by ``fade``) and
    the allocator's own :func:`~gastro_control.allocation.allocate_channel` on the reference's
    force (:func:`~gastro_control.allocation.reference_force_n`). Updates the
    estimator's, transfer's and allocator's state arrays; ``out`` rows: pressure, vacuum,
    applied force, velocity estimate (m/s), the transfer's output force; ``flags`` rows: valid,
    saturated.
    """
    channels = params.shape[1]
    if (measured.shape[0] != channels or ref_position_m.shape[0] != channels
            or ref_velocity_m_s.shape[0] != channels
            or ref_acceleration_m_s2.shape[0] != channels
            or (has_times and sample_times_s.shape[0] != channels)
            or last_error.shape[0] != channels or last_time.shape[0] != channels
            or rate_state.shape[0] != channels or offset_n.shape[0] != channels
            or line.shape[0] != channels or line_since_s.shape[0] != channels
            or gain_index.shape[0] != channels
            or out.shape[0] < 5 or out.shape[1] != channels
            or flags.shape[0] < 2 or flags.shape[1] != channels or gains.shape[1] != 2
            or law_params.shape[1] != channels or law_state.shape[1] != channels):
        return _REFUSED
    status = _law_prepare(t_s, vector, clock, gains)
    if status != _DONE:
        return status
    neutral_m = settings[_S_NEUTRAL]
    rate_time_constant_s = settings[_S_RATE_TIME_CONSTANT]
    feedforward = settings[_S_FEEDFORWARD] != 0.0
    allocation_settings = settings[_S_ALLOCATION:]
    # the channels nearly always share one sample spacing: one exponential per tick, not one
    # per channel (an ensemble's wide rig has hundreds)
    keep_spacing = math.nan
    keep_factor = 0.0
    for i in range(channels):
        mass, k_t, c_t = params[_P_MASS, i], params[_P_K_T, i], params[_P_C_T, i]
        input_gain, area_m2 = params[_P_INPUT_GAIN, i], params[_P_AREA, i]
        # -- observe
        ref_mm = (ref_position_m[i] - neutral_m) * MM_PER_M
        ref_vel = ref_velocity_m_s[i] * MM_PER_M
        ref_acc = ref_acceleration_m_s2[i] * MM_PER_M
        position_mm = (measured[i] - neutral_m) * MM_PER_M
        error_mm = position_mm - ref_mm
        valid = math.isfinite(error_mm + ref_vel + ref_acc)
        if not valid:
            error_mm = math.nan
        # the rate estimator (ErrorRateEstimator.update's one source)
        when = sample_times_s[i] if has_times else t_s
        last_error[i], last_time[i], rate_state[i], keep_spacing, keep_factor = \
            error_rate_channel(error_mm, when, rate_time_constant_s, last_error[i],
                               last_time[i], rate_state[i], keep_spacing, keep_factor)
        rate = rate_state[i]
        velocity_mm_s = ref_vel + rate
        velocity_estimate = velocity_mm_s / MM_PER_M
        if not valid:
            velocity_estimate = math.nan
            error_mm = rate = position_mm = velocity_mm_s = ref_mm = ref_vel = ref_acc = 0.0
        # -- the law
        row = gain_index[i]
        demand = _law_step(i, t_s, gains[row, 0], gains[row, 1], law_params, law_state,
                           error_mm, rate, position_mm, velocity_mm_s, ref_mm, ref_vel, ref_acc,
                           mass, k_t, c_t, input_gain, feedforward)
        if not valid:
            demand = 0.0
        # -- bumpless transfer (no hand-over pending)
        if valid:
            force = demand + (offset_n[i] * fade if has_offset else 0.0)
        else:
            force = 0.0
            offset_n[i] = 0.0
        # -- allocation (the allocator's own arithmetic)
        line[i], line_since_s[i], pressure, vacuum, saturated = allocate_channel(
            t_s, allocation_settings, area_m2, line[i], line_since_s[i], force,
            reference_force_n(mass, k_t, c_t, ref_mm, ref_vel, ref_acc), measured[i], valid)
        out[0, i] = pressure
        out[1, i] = vacuum
        out[2, i] = (pressure + vacuum) * area_m2
        out[3, i] = velocity_estimate
        out[4, i] = force
        flags[0, i] = valid
        flags[1, i] = saturated
    return _DONE


# The tick's results as the frozen dataclasses every caller gets. A frozen dataclass's own
# __init__ sets each field through object.__setattr__ (~0.2 us a field, ~1 us an instance, two
# instances a tick: a third of the compiled tick); these write the same fields straight into the
# instance's __dict__ (what object.__setattr__ ends in). The classes have no __post_init__ to
# skip; test_composition.py checks the instances equal the ones their __init__ makes.
_new = object.__new__


#: what controller_tick_loops calls for its law (its compiled copies: the law's, compiled)
_law_prepare = SteppedLaw.prepare
_law_step = SteppedLaw.step


def _commands(t_s: float, force_n: np.ndarray, pressure_cmd_pa: np.ndarray,
              vacuum_cmd_pa: np.ndarray, valid: np.ndarray) -> ChannelCommands:
    commands = _new(ChannelCommands)
    fields = commands.__dict__
    fields['t_s'] = t_s
    fields['force_n'] = force_n
    fields['pressure_cmd_pa'] = pressure_cmd_pa
    fields['vacuum_cmd_pa'] = vacuum_cmd_pa
    fields['valid'] = valid
    return commands


def _allocation(pressure_cmd_pa: np.ndarray, vacuum_cmd_pa: np.ndarray,
                applied_force_n: np.ndarray, line: np.ndarray,
                saturated: np.ndarray) -> Allocation:
    allocation = _new(Allocation)
    fields = allocation.__dict__
    fields['pressure_cmd_pa'] = pressure_cmd_pa
    fields['vacuum_cmd_pa'] = vacuum_cmd_pa
    fields['applied_force_n'] = applied_force_n
    fields['line'] = line
    fields['saturated'] = saturated
    return allocation


#: the compiled tick's one signature (only this one: other argument types raise TypeError,
#: which Controller.update converts, instead of compiling another version)
_SIGNATURE = ('i8(f8, b1, b1, f8, f8[::1], f8[:, ::1], f8[::1], f8[::1], f8[:, ::1], i8[::1], '
              'f8[:, ::1], f8[:, ::1], f8[::1], f8[::1], f8[::1], f8[::1], i8[::1], f8[::1], '
              'f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], f8[:, ::1], b1[:, ::1])')
_NUMBA = load_numba()
#: each law class's compiled tick, made on first use
_TICKS: dict[type, object] = {}


def _law_refusal(name: str, law: Law) -> str | None:
    """Why the compiled tick cannot run law ``name`` exactly (naming it), or None."""
    kind = type(law)
    if not isinstance(law, SteppedLaw) or kind.step is SteppedLaw.step:
        return (f'controller {name!r} ({kind.__name__}) has no step the compiled controller '
                'tick can run (see gastro_control.laws.SteppedLaw)')
    if kind.update is not SteppedLaw.update:
        return (f'controller {name!r} ({kind.__name__}) has an update of its own, which its '
                'step in the compiled controller tick would not compute')
    return None


def _tick_of(law_class: type):
    """The compiled tick of ``law_class`` (a :class:`SteppedLaw`): a copy of
    :func:`controller_tick_loops` that calls the class's ``prepare`` and ``step`` compiled,
    under its own name (its own numba disk cache), loaded from that cache when its sources
    did not change."""
    tick = _TICKS.get(law_class)
    if tick is not None:
        return tick
    import inspect
    import sys

    jit = numpy_rounding_jit(_NUMBA)
    calls = {name: jit(function) for name, function in law_class.kernel_calls.items()}
    prepare = jit(with_globals(law_class.prepare, **calls))
    step = jit(with_globals(law_class.step, **calls))
    key = f'{law_class.__module__}.{law_class.__qualname__}'.replace('.', '_')
    # nogil: run_ensemble's blocks tick their controllers in threads at once
    tick = numpy_rounding_jit(_NUMBA, nogil=True)(renamed(with_globals(
        controller_tick_loops, _law_prepare=prepare, _law_step=step),
        f'controller_tick_loops__{key}'))
    # numba's cache looks at this file only: the law's (and its calls') files count too
    sources = {inspect.getsourcefile(function) for function in (
        law_class.prepare, law_class.step, *law_class.kernel_calls.values(),
        allocate_channel.py_func)}
    sources.add(sys.modules['gastro_control.estimation'].__file__)
    drop_stale_cache(tick, sources=sorted({*sources, sys.modules[__name__].__file__}))
    tick.compile(_SIGNATURE)
    tick.disable_compile()
    _TICKS[law_class] = tick
    return tick


def compiled() -> bool:
    """Whether :class:`Controller` runs the compiled tick by default."""
    return _NUMBA is not None


def compiled_tick(law: str | type | None = None):
    """The compiled tick of a law (a registry name or a :class:`SteppedLaw` class; default
    ``pd``), None when the compiled tick is off, for a compiled caller that ticks a core itself
    (the simulator's batch runs, ``gastro_sim.run_kernel``; :meth:`Controller.kernel_arguments`
    hands the active law's)."""
    if _NUMBA is None:
        return None
    from gastro_control.registry import law_class

    law = 'pd' if law is None else law
    return _tick_of(law_class(law) if isinstance(law, str) else law)
