"""What a simulator ensemble takes and gives: its errors, results and the regulators' model (pure).

The data side of :class:`gastro_sim.ensemble.SimulatorEnsemble` (which re-exports every name
here): the measurement, truth and actuation records (arrays (members, channels)), the
regulators' hardware and :func:`regulator_setpoints`, and what the members of one ensemble must
share (:func:`check_shared_schedule`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from gastro_sim.config import SimConfig

__all__ = [
    'CommandError',
    'EnsembleActuation',
    'EnsembleError',
    'EnsembleMeasurement',
    'EnsembleTruth',
    'RegulatorModel',
    'SimulationTimeError',
    'TIME_TOLERANCE_S',
    'check_shared_schedule',
    'member_column',
    'regulator_setpoints',
]

#: how far apart two times may be and still be one instant (s)
TIME_TOLERANCE_S = 1e-9


class EnsembleError(ValueError):
    """Members that cannot share one ensemble (schedule differs), or inputs of the wrong shape."""


class CommandError(ValueError):
    """Commands of the wrong shape (what the safety core refuses is reported, not raised)."""


class SimulationTimeError(RuntimeError):
    """A call for a time other than the simulator's own (time must be explicit and consistent)."""


@dataclass(frozen=True)
class EnsembleMeasurement:
    """What the sensors report at ``t_s``: arrays (members, channels)."""

    t_s: float
    position_m: np.ndarray
    counts: np.ndarray
    available: np.ndarray
    sample_time_s: np.ndarray


@dataclass(frozen=True)
class EnsembleTruth:
    """The plants' true state at ``t_s``: (members, rispas) and (members, channels)."""

    t_s: float
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    chamber_pressure_pa: np.ndarray
    pressure_regulator_pa: np.ndarray
    vacuum_regulator_pa: np.ndarray
    line_is_pressure: np.ndarray
    sensed_position_m: np.ndarray
    #: (members, rispas): the sample's push on each RiSPA over the last step (N, outward)
    contact_force_n: np.ndarray | None = None


@dataclass(frozen=True)
class EnsembleActuation:
    """What actuation made of one set of commands: arrays (members, channels)."""

    pressure_setpoint_pa: np.ndarray
    vacuum_setpoint_pa: np.ndarray
    clamped: np.ndarray
    interlocked: np.ndarray
    #: refused by the safety core (NaN, inf, wrong sign, contradictory): the previous stamp's
    #: commands stay, as on the rig; the reason code in ``refusal`` (``safety_kernel.R_*``)
    refused: np.ndarray
    refusal: np.ndarray
    #: the safety core's mode (``safety_kernel.MODE_NAMES``)
    mode: np.ndarray
    motion_latched: np.ndarray


@dataclass(frozen=True)
class RegulatorModel:
    """The regulators' hardware, per member (arrays (members, 1)): PWM resolution, their lower
    end (a smaller setpoint vents) and the supply. The rules before them are the safety core's."""

    command_resolution_pa: np.ndarray
    pressure_regulator_min_pa: np.ndarray
    vacuum_regulator_min_pa: np.ndarray
    pressure_supply_pa: np.ndarray
    vacuum_supply_pa: np.ndarray

    @cached_property
    def rounding(self) -> str:
        """PWM resolution applies to 'all' members, 'some' or 'none' (resolution 0 = off)."""
        on = self.command_resolution_pa > 0.0
        return 'all' if on.all() else 'some' if on.any() else 'none'


def regulator_setpoints(model: RegulatorModel, pressure_pa: np.ndarray, vacuum_pa: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """What the regulators are set to for the safety core's outputs (all members at once):
    PWM resolution, the regulators' lower end (a smaller command vents) and the supply."""
    pressure, vacuum = pressure_pa, vacuum_pa
    resolution = model.command_resolution_pa
    if model.rounding == 'all':
        pressure = np.round(pressure / resolution) * resolution
        vacuum = np.round(vacuum / resolution) * resolution
    elif model.rounding == 'some':
        on = resolution > 0.0
        step = np.where(on, resolution, 1.0)
        pressure = np.where(on, np.round(pressure / step) * step, pressure)
        vacuum = np.where(on, np.round(vacuum / step) * step, vacuum)
    setpoint = np.where(pressure < model.pressure_regulator_min_pa, 0.0,
                        np.minimum(pressure, model.pressure_supply_pa))
    setpoint_vac = np.where(vacuum > model.vacuum_regulator_min_pa, 0.0,
                            np.maximum(vacuum, model.vacuum_supply_pa))
    return setpoint, setpoint_vac


def member_column(configs: Sequence[SimConfig], getter) -> np.ndarray:
    """``getter`` of each member's config as a column (members, 1)."""
    return np.array([[float(getter(config))] for config in configs])


def check_shared_schedule(configs: Sequence[SimConfig]) -> None:
    """Raise :class:`EnsembleError` naming the first member whose step or event schedule differs
    from member 0's (what the members of one ensemble must share)."""
    first = configs[0]
    for index, config in enumerate(configs[1:], start=1):
        for what, get in (('step_s', lambda c: c.step_s), ('substeps', lambda c: c.substeps),
                          ('pneumatics.regulator_dead_time_s',
                           lambda c: c.pneumatics.regulator_dead_time_s),
                          ('effects.loop_delay_s', lambda c: c.effects.loop_delay_s),
                          ('sensor.sample_period_s', lambda c: c.sensor.sample_period_s),
                          ('sensor.filter_cutoff_hz', lambda c: c.sensor.filter_cutoff_hz),
                          ('sensor.filter_order', lambda c: c.sensor.filter_order)):
            if get(config) != get(first):
                raise EnsembleError(
                    f'member {index}: {what} = {get(config)!r} differs from member 0\'s '
                    f'{get(first)!r} (members share the step and event schedule)')
