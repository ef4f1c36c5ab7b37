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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gastro_control.allocation import Allocation, ForceAllocator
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
from gastro_description.rig import Rig
from gastro_description.signals import ChannelCommands, ReferenceSample

__all__ = [
    'CONTROLLER_NAMES',
    'Controller',
    'ControllerInputError',
    'Observation',
    'UnknownControllerError',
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
                 active: str = 'fh_sdre') -> None:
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
        array = np.asarray(values, dtype=float)
        if array.shape != (self._channels,):
            raise ControllerInputError(
                f'{name} must have one value per channel ({self._channels}), got {array.shape}')
        return array

    def observe(self, t_s: float, measured_position_m: np.ndarray, reference: ReferenceSample,
                *, sample_times_s: np.ndarray | None = None,
                velocity_m_s: np.ndarray | None = None) -> Observation:
        """Errors, rate (the estimator advances), validity: what every law reads."""
        measured = self._check('measured_position_m', measured_position_m)
        for label, values in (('reference position', reference.position_m),
                              ('reference velocity', reference.velocity_m_s),
                              ('reference acceleration', reference.acceleration_m_s2)):
            self._check(label, values)
        times = self._check('sample_times_s', sample_times_s)
        if times is None:
            times = np.full(self._channels, float(t_s))
        velocity = self._check('velocity_m_s', velocity_m_s)
        ref_mm = (reference.position_m - self._neutral_m) * MM_PER_M
        ref_vel = reference.velocity_m_s * MM_PER_M
        ref_acc = reference.acceleration_m_s2 * MM_PER_M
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
        """One control tick: commands for every channel."""
        demand, valid = self.compute_demand(
            t_s, dt_s, measured_position_m, reference, sample_times_s=sample_times_s,
            velocity_m_s=velocity_m_s)
        force = self.transfer.apply(float(t_s), demand, valid)
        allocation = self.allocator.allocate(force, measured_position_m, valid)
        self.last_allocation = allocation
        return ChannelCommands(t_s=float(t_s), force_n=allocation.applied_force_n,
                               pressure_cmd_pa=allocation.pressure_cmd_pa,
                               vacuum_cmd_pa=allocation.vacuum_cmd_pa, valid=valid.copy())


def make_controller(name: str, rig: Rig, config: ControllerConfig | None = None) -> Controller:
    """The controller core for ``rig`` with law ``name`` active (one of
    :data:`CONTROLLER_NAMES`)."""
    return Controller(rig, config, active=name)
