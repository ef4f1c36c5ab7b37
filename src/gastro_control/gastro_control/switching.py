"""Run-time switching between controllers and gains without a jump in the command (pure).

Bumpless transfer: the four controllers share one front end (error, rate filter, feedforward,
prepared once per tick), so the incoming law takes over with a warm rate estimate; the laws
themselves hold no state but the FH-SDRE's horizon, which is armed afresh when that controller
takes over. Only the active law runs each tick. At the first tick after a switch (or a
gain change, which rebuilds the controllers) the difference between the force the outgoing law
commanded last and the force the incoming one asks now is kept as an offset added to the
incoming law and fading as exp(-(t - t_switch) / tau_b), tau_b = ``bumpless_time_constant_s``.
The command is continuous at the switch and the new law is fully in charge after a few tau_b;
there is no integrator to initialize. The pneumatic line state (one allocator) is kept across
the switch, so the solenoids do not move because of it.
"""

from __future__ import annotations

import math

import numpy as np

from gastro_control.allocation import Allocation, ForceAllocator
from gastro_control.config import ControllerConfig
from gastro_control.controllers import (
    CONTROLLER_NAMES,
    Controller,
    UnknownControllerError,
    make_controller,
)
from gastro_description.rig import Rig
from gastro_description.signals import ChannelCommands, ReferenceSample

__all__ = ['BumplessSwitcher']


class BumplessSwitcher:
    """The active controller plus the others kept warm; switch and retune bumplessly."""

    def __init__(self, rig: Rig, config: ControllerConfig | None = None, *,
                 active: str = 'fh_sdre') -> None:
        if active not in CONTROLLER_NAMES:
            raise UnknownControllerError(
                f'unknown controller {active!r} (known: {", ".join(CONTROLLER_NAMES)})')
        self.rig = rig
        self.config = config if config is not None else ControllerConfig()
        self._active = active
        self._build()
        self._offset_n = np.zeros(len(rig.channels))
        self._offset_start_s: float | None = None
        self._pending_transfer = False
        self._last_output_n: np.ndarray | None = None
        self.last_allocation: Allocation | None = None

    def _build(self) -> None:
        self.controllers: dict[str, Controller] = {
            name: make_controller(name, self.rig, self.config) for name in CONTROLLER_NAMES}
        # whose rate filter is the shared one (all controllers have the same options)
        self._front = self.controllers[CONTROLLER_NAMES[0]]
        self.allocator = ForceAllocator(
            self.rig, rule=self.config.switching_rule,
            force_deadband_n=self.config.force_deadband_n,
            measurement_deadband_m=self.config.measurement_deadband_m)

    @property
    def active(self) -> str:
        return self._active

    @property
    def active_controller(self) -> Controller:
        return self.controllers[self._active]

    @property
    def velocity_estimate_m_s(self) -> np.ndarray:
        return self.active_controller.velocity_estimate_m_s

    def switch(self, name: str) -> None:
        """Make ``name`` the active controller from the next tick on."""
        if name not in CONTROLLER_NAMES:
            raise UnknownControllerError(
                f'unknown controller {name!r} (known: {", ".join(CONTROLLER_NAMES)})')
        if name != self._active:
            self._active = name
            self._pending_transfer = True

    def reconfigure(self, config: ControllerConfig) -> None:
        """New gains/options from the next tick on (controllers rebuilt, lines kept)."""
        line = self.allocator.line
        self.config = config
        self._build()
        self.allocator.restore_lines(line)
        self._pending_transfer = True

    def reset(self) -> None:
        for controller in self.controllers.values():
            controller.reset()
        self.allocator.reset()
        self._offset_n[:] = 0.0
        self._offset_start_s = None
        self._pending_transfer = False
        self._last_output_n = None

    def offset_n(self, t_s: float) -> np.ndarray:
        """The fading transfer offset at ``t_s``."""
        if self._offset_start_s is None:
            return np.zeros_like(self._offset_n)
        elapsed = max(0.0, t_s - self._offset_start_s)
        return self._offset_n * math.exp(-elapsed / self.config.bumpless_time_constant_s)

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample, *, sample_times_s: np.ndarray | None = None,
               velocity_m_s: np.ndarray | None = None) -> ChannelCommands:
        inputs = self._front.prepare(t_s, dt_s, measured_position_m, reference,
                                     sample_times_s=sample_times_s, velocity_m_s=velocity_m_s)
        valid = inputs.valid
        incoming = self.active_controller.demand(inputs)
        if self._pending_transfer and self._last_output_n is not None:
            self._offset_n = np.where(valid, self._last_output_n - incoming, 0.0)
            self._offset_start_s = float(t_s)
        self._pending_transfer = False
        force = np.where(valid, incoming + self.offset_n(t_s), 0.0)
        # A channel that dropped out starts clean when it returns.
        self._offset_n = np.where(valid, self._offset_n, 0.0)
        self._last_output_n = force.copy()
        allocation = self.allocator.allocate(force, measured_position_m, valid)
        self.last_allocation = allocation
        return ChannelCommands(t_s=float(t_s), force_n=allocation.applied_force_n,
                               pressure_cmd_pa=allocation.pressure_cmd_pa,
                               vacuum_cmd_pa=allocation.vacuum_cmd_pa, valid=valid.copy())
