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
its branch there (the law hands it a gain table, ``kernel_table`` and ``kernel_index``; FH-SDRE's
K(tau) the kernel computes itself from ``kernel_riccati``, and advances its horizon clock) and it
updates the estimator's, the transfer's and the allocator's state in place. The tick of a
hand-over and a tick given ``velocity_m_s`` take the numpy path. Both give the same numbers bit
for bit (``test_composition.py``, ``test_fast_tick.py``). Why: on 7 channels the numpy tick is
~60 small numpy calls, 50-100 us; the compiled one ~4.5 us (the kernel's arithmetic ~0.3 us; the
rest is the call and the results, kept small: the configuration packed once by :meth:`_pack`,
input lengths checked inside the kernel, results built without the dataclasses' ``__init__``),
and the controller node and the simulator's batch runs (an ensemble's wide rig of members x
channels too) run the same one.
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
    FeedbackLinearizationLaw,
    FhSdreLaw,
    Law,
    NominalPlant,
    OpenLoopLaw,
    PdLaw,
    ReferenceState,
    TrackingState,
    build_laws,
)
from gastro_control.model import MM_PER_M, ChannelModel, build_channel_models
from gastro_control.registry import LAW_NAMES, UnknownLawError, check_law_name
from gastro_control.riccati import solution_2x2_entries
from gastro_control.switching import BumplessTransfer
from gastro_description.kernels import load_numba, numpy_rounding_jit, with_globals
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
                 active: str = 'fh_sdre', compiled: bool | None = None) -> None:
        """``compiled``: the compiled tick (default: when numba is there) or always the numpy
        path (False; True without numba is an error)."""
        if compiled and _KERNEL is None:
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
            measurement_deadband_m=self.config.measurement_deadband_m)
        self.transfer = BumplessTransfer(
            self._channels, time_constant_s=self.config.bumpless_time_constant_s)
        self._build_laws()
        self._velocity_m_s = np.full(self._channels, np.nan)
        self.last_allocation: Allocation | None = None
        self._kernel = _KERNEL if compiled is None or compiled else None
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
        the law; None when it can. A law has a branch there only if its class is exactly the
        one that branch was written for: a subclass or an unregistered class computes its own
        arithmetic, which the branch of another law (or open loop) would silently replace."""
        name = self._active if name is None else _check_name(name)
        if self._kernel is None:
            return (f'controller {name!r}: the compiled controller tick is off (numba missing, '
                    'GASTRO_NUMBA=0 or compiled=False)')
        law = self.laws[name]
        if _BRANCH_OF.get(type(law)) is None:
            return (f'controller {name!r} ({type(law).__name__}) has no branch in the compiled '
                    'controller tick')
        return None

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
        settings = np.empty(_SETTINGS)
        settings[_S_NEUTRAL] = self._neutral_m
        settings[_S_RATE_TIME_CONSTANT] = self.estimator.time_constant_s
        settings[_S_FORCE_DEADBAND] = allocator.force_deadband_n
        settings[_S_MEASUREMENT_DEADBAND] = allocator.measurement_deadband_m
        settings[_S_PRESSURE_MAX] = allocator.pressure_max_pa
        settings[_S_VACUUM_MIN] = allocator.vacuum_min_pa
        settings[_S_FEEDFORWARD] = 1.0 if self.config.feedforward else 0.0
        settings[_S_FORCE_RULE] = 1.0 if allocator.rule == 'force' else 0.0
        self._settings = settings
        params = np.empty((_PARAMS, self._channels))
        params[_P_MASS] = plant.mass
        params[_P_K_T] = plant.k_t
        params[_P_C_T] = plant.c_t
        params[_P_INPUT_GAIN] = plant.input_gain
        params[_P_AREA] = allocator.area_m2
        self._params = params
        self._riccati_law = self.laws['fh_sdre']

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample, *, sample_times_s: np.ndarray | None = None,
               velocity_m_s: np.ndarray | None = None) -> ChannelCommands:
        """One control tick: commands for every channel (compiled when it can, see above)."""
        transfer = self.transfer
        law = self.laws[self._active]
        # (a law whose class has no branch in the compiled tick runs its own update, in numpy)
        code = _BRANCH_OF.get(type(law)) if self._kernel is not None else None
        if (code is None or velocity_m_s is not None
                or transfer.pending):
            return self.update_numpy(t_s, dt_s, measured_position_m, reference,
                                     sample_times_s=sample_times_s, velocity_m_s=velocity_m_s)
        t = float(t_s)
        riccati = self._riccati_law
        if law is riccati and not riccati.kernel_computes_gain:
            # the gains are computed here, before the tick: refuse bad inputs first (a
            # refused tick changes nothing, the horizon clock included)
            measured_position_m, reference, sample_times_s = self._checked(
                measured_position_m, reference, sample_times_s, copy=False)
            law.fill_gain_table(t)
        fade = transfer.fade(t)
        channels = self._channels
        out = np.empty((5, channels))
        flags = np.empty((2, channels), dtype=bool)
        estimator, allocator = self.estimator, self.allocator
        arguments = [
            code, t, sample_times_s is not None, fade is not None,
            0.0 if fade is None else fade, self._settings, self._params,
            riccati.kernel_riccati, riccati._horizon, law.kernel_table, law.kernel_index,
            estimator._last_error, estimator._last_time, estimator._rate, transfer._offset_n,
            allocator._line, measured_position_m, reference.position_m, reference.velocity_m_s,
            reference.acceleration_m_s2,
            sample_times_s if sample_times_s is not None else measured_position_m, out, flags]
        try:
            status = self._kernel(*arguments)
        except TypeError:
            # not float64 / contiguous / writable, or not an array at all: checked (wrong
            # shapes raise ControllerInputError), converted and run again
            status = _REFUSED
        if status == _REFUSED:
            arguments[16], checked_reference, times = self._checked(
                measured_position_m, reference, sample_times_s, copy=True)
            arguments[17:21] = (checked_reference.position_m, checked_reference.velocity_m_s,
                                checked_reference.acceleration_m_s2,
                                times if times is not None else arguments[16])
            status = self._kernel(*arguments)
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
        :func:`controller_tick_loops`' ``law`` and its arguments ``settings`` to ``line``, in
        order. None when :meth:`update` would not run that tick alone at ``t_s``: no compiled
        tick, a law without one, FH-SDRE gains computed in Python, a hand-over pending, a
        transfer offset still fading, or a subclass with an ``update`` of its own (a caller
        ticking the kernel would bypass it). The caller ticks with ``has_times`` and without
        an offset, then hands the last tick's results to :meth:`kernel_ticked`."""
        if self.kernel_refusal(t_s) is not None:
            return None
        transfer, law, riccati = self.transfer, self.laws[self._active], self._riccati_law
        estimator, allocator = self.estimator, self.allocator
        return (_BRANCH_OF[type(law)], self._settings, self._params, riccati.kernel_riccati,
                riccati._horizon, law.kernel_table, law.kernel_index, estimator._last_error,
                estimator._last_time, estimator._rate, transfer._offset_n, allocator._line)

    def kernel_refusal(self, t_s: float) -> str | None:
        """Why :meth:`kernel_arguments` gives None at ``t_s`` (naming the law), or None."""
        if type(self).update is not Controller.update:
            return (f'{type(self).__name__} has an update of its own (a caller ticking the '
                    'compiled kernel would bypass it)')
        if (reason := self.compiled_refusal()) is not None:
            return reason
        transfer, law, riccati = self.transfer, self.laws[self._active], self._riccati_law
        if transfer.pending:
            return f'controller {self._active!r}: a bumpless hand-over is pending'
        if transfer.fade(float(t_s)) is not None:
            return f'controller {self._active!r}: a bumpless transfer offset is still fading'
        if law is riccati and not riccati.kernel_computes_gain:
            return (f"controller {self._active!r}: the channels' models differ, so the FH-SDRE "
                    'gains are computed in Python, not in the compiled tick')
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
        if status == _BAD_TIME_TO_GO:
            self.laws[self._active].kernel_gains(float(t_s))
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

# the compiled tick's branches (its own codes, not positions in the registry)
_FH_SDRE, _FL_LQR, _PD, _OPEN_LOOP = range(4)
#: the branch of each law class the compiled tick was written for, by exact class
_BRANCH_OF: dict[type, int] = {FhSdreLaw: _FH_SDRE, FeedbackLinearizationLaw: _FL_LQR,
                               PdLaw: _PD, OpenLoopLaw: _OPEN_LOOP}

# the compiled tick's status
_DONE, _REFUSED, _BAD_TIME_TO_GO, _UNKNOWN_LAW = 0, 1, 2, 3
_STATUS_TEXT = {
    _REFUSED: 'an input or state array without one value per channel',
    _BAD_TIME_TO_GO: "the FH-SDRE's time to go is not finite and >= 0",
    _UNKNOWN_LAW: 'a law code with no branch in the compiled tick',
}
# settings (scalars of the configuration)
(_S_NEUTRAL, _S_RATE_TIME_CONSTANT, _S_FORCE_DEADBAND, _S_MEASUREMENT_DEADBAND, _S_PRESSURE_MAX,
 _S_VACUUM_MIN, _S_FEEDFORWARD, _S_FORCE_RULE, _SETTINGS) = range(9)
# rows of params (per channel)
_P_MASS, _P_K_T, _P_C_T, _P_INPUT_GAIN, _P_AREA, _PARAMS = range(6)


def controller_tick_loops(law: int, t_s: float, has_times: bool, has_offset: bool, fade: float,
                          settings: np.ndarray, params: np.ndarray, riccati: np.ndarray,
                          horizon: np.ndarray, gains: np.ndarray, gain_index: np.ndarray,
                          last_error: np.ndarray, last_time: np.ndarray,
                          rate_state: np.ndarray, offset_n: np.ndarray, line: np.ndarray,
                          measured: np.ndarray, ref_position_m: np.ndarray,
                          ref_velocity_m_s: np.ndarray, ref_acceleration_m_s2: np.ndarray,
                          sample_times_s: np.ndarray, out: np.ndarray, flags: np.ndarray) -> int:
    """:meth:`Controller.update_numpy` channel by channel, in place (for the compiler).

    Returns 0 when done; 1 (and changes nothing) when an input does not have one value per
    channel; 2 (and changes nothing) when the FH-SDRE's time to go is not finite and >= 0;
    3 (and changes nothing) when ``law`` is not one of its branches (never another law's or
    open loop's arithmetic in its place).

    ``settings`` and ``params`` (rows per channel) are the configuration, see
    :meth:`Controller._pack`. observe (units, validity, :class:`ErrorRateEstimator`; a channel's
    sample time is ``sample_times_s`` when ``has_times``, else ``t_s``), the law ``law`` (its branch
    code, :data:`_BRANCH_OF`; channel i's gains on e and e_dot are ``gains[gain_index[i]]``;
    for FH-SDRE with ``riccati[0]`` set, the tick first advances the horizon clock ``horizon``
    ([armed, end]) as :meth:`FhSdreLaw.time_to_go` does and writes K(tau) into ``gains[0]`` by
    :meth:`FiniteHorizonRiccati.gain_row`'s formula, from the terms in ``riccati``),
    :class:`BumplessTransfer` without a pending hand-over (the offset faded by ``fade``) and
    :class:`ForceAllocator`, with the same expressions in the same order. Updates the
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
            or line.shape[0] != channels or gain_index.shape[0] != channels
            or out.shape[0] < 5 or out.shape[1] != channels
            or flags.shape[0] < 2 or flags.shape[1] != channels or gains.shape[1] != 2):
        return _REFUSED
    if law != _FH_SDRE and law != _FL_LQR and law != _PD and law != _OPEN_LOOP:
        return _UNKNOWN_LAW
    if law == _FH_SDRE and riccati[0] != 0.0:
        # FhSdreLaw.time_to_go
        horizon_s, rearm_s = riccati[1], riccati[2]
        armed, end = horizon[0] != 0.0, horizon[1]
        if not armed or end - t_s < rearm_s:
            end = t_s + horizon_s
        tau = end - t_s
        if tau < 0.0 or not math.isfinite(tau):
            return _BAD_TIME_TO_GO
        # FiniteHorizonRiccati.gain_row: the same solution_2x2_entries, compiled
        r0, r1 = riccati[3], riccati[4]
        p00, p01, p11 = _riccati_entries(
            tau, riccati[5], riccati[6], riccati[7], riccati[8], riccati[9], riccati[10],
            riccati[11], riccati[12], riccati[13], riccati[14], riccati[15], riccati[16],
            riccati[18], riccati[19], riccati[20], riccati[22], riccati[23], riccati[24],
            riccati[26])
        horizon[0] = 1.0
        horizon[1] = end
        gains[0, 0] = r0 * p00 + r1 * p01
        gains[0, 1] = r0 * p01 + r1 * p11
    neutral_m = settings[_S_NEUTRAL]
    rate_time_constant_s = settings[_S_RATE_TIME_CONSTANT]
    force_deadband_n = settings[_S_FORCE_DEADBAND]
    measurement_deadband_m = settings[_S_MEASUREMENT_DEADBAND]
    pressure_max_pa = settings[_S_PRESSURE_MAX]
    vacuum_min_pa = settings[_S_VACUUM_MIN]
    feedforward = settings[_S_FEEDFORWARD] != 0.0
    force_rule = settings[_S_FORCE_RULE] != 0.0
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
        # the rate estimator (ErrorRateEstimator.update)
        when = sample_times_s[i] if has_times else t_s
        estimator_valid = math.isfinite(error_mm) and math.isfinite(when)
        started = estimator_valid and math.isfinite(last_error[i])
        spacing = when - last_time[i] if started else 0.0
        advancing = started and spacing > 0.0
        if advancing:
            if rate_time_constant_s > 0.0:
                if spacing != keep_spacing:
                    keep_factor = math.exp(-spacing / rate_time_constant_s)
                    keep_spacing = spacing
                keep = keep_factor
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
        row = gain_index[i]
        e_part = gains[row, 0] * error_mm + gains[row, 1] * rate
        ff = mass * ref_acc + c_t * ref_vel + k_t * ref_mm
        if law == _FH_SDRE:
            feedback_n = e_part * input_gain
            demand = ff - feedback_n if feedforward else -feedback_n
        elif law == _FL_LQR:
            outer = -e_part
            if feedforward:
                demand = ff + mass * outer + k_t * error_mm + c_t * rate
            else:
                demand = mass * outer + k_t * position_mm + c_t * velocity_mm_s
        elif law == _PD:
            demand = -e_part * input_gain
        else:                                   # _OPEN_LOOP (checked above: nothing else)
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
        demand_pa = (force if allocation_valid else 0.0) / area_m2
        pressure = min(max(demand_pa, 0.0), pressure_max_pa) if chosen == LINE_PRESSURE else 0.0
        vacuum = min(max(demand_pa, vacuum_min_pa), 0.0) if chosen == LINE_VACUUM else 0.0
        saturated = allocation_valid and (
            demand_pa > pressure_max_pa and chosen == LINE_PRESSURE
            or demand_pa < vacuum_min_pa and chosen == LINE_VACUUM)
        out[0, i] = pressure + 0.0
        out[1, i] = vacuum + 0.0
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


#: what controller_tick_loops calls for FH-SDRE's gain (its compiled copy: the compiled one)
_riccati_entries = solution_2x2_entries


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


def _compile():
    numba = load_numba()
    if numba is None:
        return None
    # nogil: run_ensemble's blocks tick their controllers in threads at once
    jit = numpy_rounding_jit(numba)
    kernel = numpy_rounding_jit(numba, nogil=True)(with_globals(
        controller_tick_loops, _riccati_entries=jit(solution_2x2_entries)))
    # loaded from numba's cache at import (compiled once per machine, in make build); only
    # this signature: other argument types raise TypeError (Controller.update converts them)
    # instead of compiling another version
    kernel.compile('i8(i8, f8, b1, b1, f8, f8[::1], f8[:, ::1], f8[::1], f8[::1], f8[:, ::1], '
                   'i8[::1], f8[::1], f8[::1], f8[::1], f8[::1], i8[::1], f8[::1], f8[::1], '
                   'f8[::1], f8[::1], f8[::1], f8[:, ::1], b1[:, ::1])')
    kernel.disable_compile()
    return kernel


_KERNEL = _compile()


def compiled() -> bool:
    """Whether :class:`Controller` runs the compiled tick by default."""
    return _KERNEL is not None


def compiled_tick():
    """The compiled :func:`controller_tick_loops` (None when off), for a compiled caller that
    ticks a core itself (the simulator's batch runs, ``gastro_sim.run_kernel``)."""
    return _KERNEL
