"""The simulated rig: truth plant + pneumatics + sensors + faults, stepped with explicit time.

Pure module (no rclpy). One :class:`Simulator` replaces gastro_sensors and gastro_actuation:

    sim = Simulator(rig, config)
    m = sim.measure()                      # what the sensors report at sim.t_s
    sim.command(sim.t_s, pressure_cmd_pa, vacuum_cmd_pa)   # what actuation is asked at t
    sim.advance(sim.t_s, dt_s)             # integrate to t + dt

The actuation rules the rig enforces are the rig's own code here (gastro_actuation's safety
core: refusals, clamps, watchdog, interlock with hysteresis, line switching order, motion
check), then the regulators (dead time, lag, vent below
their lower end, supply saturation, PWM resolution) and the 3/2 solenoid (switching delay). A
seed (``config.seed``) fixes the per-RiSPA spread and every noise sample: the same calls give the
same numbers bit for bit.

A Simulator is an ensemble of one: the arithmetic lives in :mod:`gastro_sim.ensemble` (vectorised
across members, the plant on its block structure in :mod:`gastro_sim.fast_plant`), so a run done
alone and the same run inside an ensemble are the same code. This class keeps the one-rig API and
its per-channel error messages.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gastro_actuation.safety import refusal_reason
from gastro_actuation.safety_kernel import MODE_NAMES
from gastro_description.rig import Rig
from gastro_sim.config import SimConfig
from gastro_sim.ensemble import CommandError, SimulationTimeError, SimulatorEnsemble
from gastro_sim.faults import Faults
from gastro_sim.plant import PlantParameters, TruthPlant
from gastro_sim.sensor import SensorModel

__all__ = [
    'ActuationReport',
    'CommandError',
    'Measurement',
    'SimulationTimeError',
    'Simulator',
    'TrueState',
]



@dataclass(frozen=True)
class Measurement:
    """What the sensors report at ``t_s``, per channel (rig order)."""

    t_s: float
    position_m: np.ndarray
    counts: np.ndarray
    available: np.ndarray
    sample_time_s: np.ndarray


@dataclass(frozen=True)
class TrueState:
    """The plant's true state at ``t_s``: per RiSPA (12) and per channel (7)."""

    t_s: float
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    pneumatic_force_n: np.ndarray
    chamber_pressure_pa: np.ndarray
    pressure_regulator_pa: np.ndarray
    vacuum_regulator_pa: np.ndarray
    line_is_pressure: np.ndarray
    sensed_position_m: np.ndarray
    #: per RiSPA: the contact sample's push over the last step (N, outward; 0 without one)
    contact_force_n: np.ndarray | None = None


@dataclass(frozen=True)
class ActuationReport:
    """What actuation made of one set of commands (per channel)."""

    pressure_setpoint_pa: np.ndarray
    vacuum_setpoint_pa: np.ndarray
    clamped: np.ndarray
    interlocked: np.ndarray
    #: vented and latched by gastro_actuation's motion check (see :mod:`~.motion_check`)
    motion_latched: np.ndarray
    #: refused by the safety core (the previous commands stay), with the reason ('' if not)
    refused: np.ndarray
    refusal_reasons: tuple[str, ...]
    #: the safety core's mode per channel ('active', 'watchdog', 'interlock', ...)
    mode: tuple[str, ...]


class Simulator:
    """The whole simulated rig, stepped by explicit calls (see the module docstring)."""

    def __init__(self, rig: Rig, config: SimConfig, *, faults: Faults | None = None,
                 t0_s: float = 0.0) -> None:
        self.rig = rig
        self.config = config.check_against(rig.lumen_volume_m3)
        self.channel_names = rig.channel_names
        self._ensemble = SimulatorEnsemble(rig, [self.config], faults=faults, t0_s=t0_s)
        self.params: PlantParameters = self._ensemble.params[0]
        self.plant: TruthPlant = self._ensemble.plants[0]
        self.sensor = SensorModel(config.sensor, tuple(c.calibration for c in rig.channels))
        self._sensed = np.array([c.sensed_rispa - 1 for c in rig.channels])
        self._shape = (len(self.channel_names),)

    @property
    def ensemble(self):
        """The one-member :class:`gastro_sim.ensemble.SimulatorEnsemble` this rig runs on."""
        return self._ensemble

    # -- time -------------------------------------------------------------------------------

    @property
    def t_s(self) -> float:
        return self._ensemble.t_s

    # -- faults -----------------------------------------------------------------------------

    @property
    def faults(self) -> Faults:
        return self._ensemble.faults

    def set_faults(self, faults: Faults) -> None:
        """Change the active faults (validated; the old ones stay on error)."""
        self._ensemble.set_faults(faults)

    # -- actuation --------------------------------------------------------------------------

    def command(self, t_s: float, pressure_cmd_pa: np.ndarray,
                vacuum_cmd_pa: np.ndarray) -> ActuationReport:
        """Apply one set of commands at ``t_s`` (the simulator's current time).

        Through gastro_actuation's safety core, as on the rig: a NaN, infinite, wrong-sign or
        contradictory command is refused with its reason (the previous commands stay), a
        command beyond the limits is clamped, and so on. Only a wrong shape raises
        :class:`CommandError`.
        """
        self._ensemble.check_time(t_s, 'command')
        pressure = self._checked(pressure_cmd_pa, 'pressure_cmd_pa')
        vacuum = self._checked(vacuum_cmd_pa, 'vacuum_cmd_pa')
        done = self._ensemble.command(t_s, pressure[None, :], vacuum[None, :])
        reasons = tuple(refusal_reason(code) for code in done.refusal[0])
        return ActuationReport(done.pressure_setpoint_pa[0], done.vacuum_setpoint_pa[0],
                               done.clamped[0], done.interlocked[0], done.motion_latched[0],
                               refused=done.refused[0], refusal_reasons=reasons,
                               mode=tuple(MODE_NAMES[code] for code in done.mode[0]))

    @property
    def motion_check(self):
        """gastro_actuation's motion check as this rig runs it (arrays (1, channels))."""
        return self._ensemble.motion_check

    @property
    def safety(self):
        """gastro_actuation's safety core as this rig runs it (one member)."""
        return self._ensemble.safety

    def _checked(self, values: np.ndarray, what: str) -> np.ndarray:
        array = np.asarray(values, dtype=float)
        if array.shape != self._shape:
            raise CommandError(f'{what} must have {len(self.channel_names)} entries (one per '
                               f'channel), got shape {array.shape}')
        return array

    # -- integration ------------------------------------------------------------------------

    def step(self, t_s: float, dt_s: float, pressure_cmd_pa: np.ndarray,
             vacuum_cmd_pa: np.ndarray) -> None:
        """:meth:`command` then :meth:`advance` in one call (one compiled call when the
        ensemble is fused), without the report; the safety core keeps what it made of them."""
        pressure = self._checked(pressure_cmd_pa, 'pressure_cmd_pa')
        vacuum = self._checked(vacuum_cmd_pa, 'vacuum_cmd_pa')
        self._ensemble.step(t_s, dt_s, pressure[None, :], vacuum[None, :])

    def advance(self, t_s: float, dt_s: float) -> None:
        """Integrate from ``t_s`` (the current time) to ``t_s + dt_s``."""
        self._ensemble.advance(t_s, dt_s)

    # -- outputs ----------------------------------------------------------------------------

    def measure(self) -> Measurement:
        """The latest conversion of every sensor, through the rig's calibration and filter."""
        m = self._ensemble.measure()
        return Measurement(m.t_s, m.position_m[0], m.counts[0], m.available[0],
                           m.sample_time_s[0])

    def wire_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions as Range carries them, float32 values as float64 and NaN where none;
        whether each is there), per channel: :meth:`measure` without the rest."""
        position, available = self._ensemble.wire_positions()
        return position[0], available[0]

    def true_state(self) -> TrueState:
        """The plant's true state now."""
        truth = self._ensemble.true_state()
        return TrueState(
            t_s=truth.t_s,
            position_m=truth.position_m[0],
            velocity_m_s=truth.velocity_m_s[0],
            pneumatic_force_n=self.plant.pneumatic_force_n(self._ensemble.state_vectors[0]),
            chamber_pressure_pa=truth.chamber_pressure_pa[0],
            pressure_regulator_pa=truth.pressure_regulator_pa[0],
            vacuum_regulator_pa=truth.vacuum_regulator_pa[0],
            line_is_pressure=truth.line_is_pressure[0],
            sensed_position_m=truth.sensed_position_m[0],
            contact_force_n=(np.zeros_like(truth.position_m[0]) if truth.contact_force_n is None
                             else truth.contact_force_n[0]),
        )

    def true_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """(true position of each channel's sensed RiSPA, chamber pressure): what the batch
        runner records every step, without building a whole :class:`TrueState`."""
        sensed, chamber = self._ensemble.true_positions()
        return sensed[0], chamber[0]

    @property
    def state_vector(self) -> np.ndarray:
        """A copy of the full ODE state (for tests and reproducibility checks)."""
        return self._ensemble.state_vectors[0]
