"""The simulated rig: truth plant + pneumatics + sensors + faults, stepped with explicit time.

Pure module (no rclpy). One :class:`Simulator` replaces gastro_sensors and gastro_actuation:

    sim = Simulator(rig, config)
    m = sim.measure()                      # what the sensors report at sim.t_s
    sim.command(sim.t_s, pressure_cmd_pa, vacuum_cmd_pa)   # what actuation is asked at t
    sim.advance(sim.t_s, dt_s)             # integrate to t + dt

The actuation rules the rig enforces are applied here too (clamps to the rig limits, the
displacement interlock, one line per channel), then the regulators (dead time, lag, vent below
their lower end, supply saturation, PWM resolution) and the 3/2 solenoid (switching delay). A
seed (``config.seed``) fixes the per-RiSPA spread and every noise sample: the same calls give the
same numbers bit for bit.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy import signal

from gastro_description.rig import Rig
from gastro_sim.config import SimConfig
from gastro_sim.faults import Faults
from gastro_sim.plant import (
    PlantInputs,
    PlantParameters,
    TruthPlant,
    build_plant_parameters,
    rosenbrock2_step,
)
from gastro_sim.sensor import SensorModel

__all__ = [
    'ActuationReport',
    'ChannelLowPass',
    'CommandError',
    'Measurement',
    'SimulationTimeError',
    'Simulator',
    'TrueState',
]

_TIME_TOLERANCE_S = 1e-9


class CommandError(ValueError):
    """Commands that actuation refuses (wrong length, NaN, wrong sign, both lines at once)."""


class SimulationTimeError(RuntimeError):
    """A call for a time other than the simulator's own (time must be explicit and consistent)."""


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


@dataclass(frozen=True)
class ActuationReport:
    """What actuation made of one set of commands (per channel)."""

    pressure_setpoint_pa: np.ndarray
    vacuum_setpoint_pa: np.ndarray
    clamped: np.ndarray
    interlocked: np.ndarray


class ChannelLowPass:
    """gastro_sensors' per-channel Butterworth low-pass, run for all channels at once.

    The same design (scipy ``butter`` as second-order sections) and the same start (the steady
    state of the first sample) as :class:`gastro_sensors.filters.LowPassFilter`, in transposed
    direct form II like ``sosfilt``; a non-finite sample gives NaN and restarts that channel, as
    the sensors node restarts a channel after a gap. The tests compare it with the original.
    """

    def __init__(self, *, cutoff_hz: float, sample_rate_hz: float, order: int,
                 channels: int) -> None:
        self.sos = signal.butter(order, cutoff_hz, btype='lowpass', fs=sample_rate_hz,
                                 output='sos')
        self._zi_unit = signal.sosfilt_zi(self.sos)          # (sections, 2)
        self._state = np.zeros((channels,) + self._zi_unit.shape)
        self._primed = np.zeros(channels, dtype=bool)

    def update(self, values: np.ndarray) -> np.ndarray:
        x = np.asarray(values, dtype=float)
        finite = np.isfinite(x)
        fresh = finite & ~self._primed
        self._state[fresh] = self._zi_unit[None, :, :] * x[fresh, None, None]
        self._primed = finite
        signal_in = np.where(finite, x, 0.0)
        for k, (b0, b1, b2, _a0, a1, a2) in enumerate(self.sos):
            z = self._state[:, k, :]
            y = b0 * signal_in + z[:, 0]
            z0 = b1 * signal_in - a1 * y + z[:, 1]
            z1 = b2 * signal_in - a2 * y
            self._state[:, k, 0] = np.where(finite, z0, 0.0)
            self._state[:, k, 1] = np.where(finite, z1, 0.0)
            signal_in = y
        return np.where(finite, signal_in, np.nan)


class Simulator:
    """The whole simulated rig, stepped by explicit calls (see the module docstring)."""

    def __init__(self, rig: Rig, config: SimConfig, *, faults: Faults | None = None,
                 t0_s: float = 0.0) -> None:
        self.rig = rig
        self.config = config.check_against(rig.lumen_volume_m3)
        self.channel_names = rig.channel_names
        channels = len(rig.channels)
        plant_seed, noise_seed = np.random.SeedSequence(config.seed).spawn(2)
        self.params: PlantParameters = build_plant_parameters(
            rig, config, np.random.default_rng(plant_seed))
        self._noise_rng = np.random.default_rng(noise_seed)
        self.plant = TruthPlant(self.params)
        self.sensor = SensorModel(config.sensor, tuple(c.calibration for c in rig.channels))
        self._sensed = np.array([c.sensed_rispa - 1 for c in rig.channels])
        self._faults = (faults or Faults()).validate(self.channel_names)
        self._y = self.plant.rest_state()
        self._t = float(t0_s)
        self._h_nominal = config.step_s / config.substeps
        # Regulator setpoints act after the dead time; the solenoid after its switching time.
        self._pending_setpoints: deque[tuple[float, np.ndarray, np.ndarray]] = deque()
        self._setpoint_pa = np.zeros(channels)
        self._setpoint_vac_pa = np.zeros(channels)
        self._regulator_held = np.zeros(channels, dtype=bool)
        de_energized_is_pressure = rig.pneumatics.solenoid_energized_line == 'vacuum'
        self._line = np.full(channels, de_energized_is_pressure)
        self._line_wanted = self._line.copy()
        self._line_switch_at = np.full(channels, math.inf)
        self._inputs_cache: tuple[tuple, PlantInputs, np.ndarray] | None = None
        # The sensors convert in turn (one mux sweep per period): channel j at phase j/C.
        period = config.sensor.sample_period_s
        self._next_conversion = self._t + period * (1.0 + np.arange(channels) / channels)
        self._sample_time = np.full(channels, self._t)
        self._counts = self.sensor.read(self._y[self._sensed], self._noise_rng,
                                        self._extra_noise())
        self._last_measured = self.sensor.to_displacement_m(self._counts)
        # gastro_sensors low-passes what it publishes; the simulated rig does the same, once per
        # step (the publishing rate), with the same Butterworth design and initialisation.
        self._lowpass: ChannelLowPass | None = None
        if config.sensor.filter_cutoff_hz > 0.0:
            self._lowpass = ChannelLowPass(cutoff_hz=config.sensor.filter_cutoff_hz,
                                           sample_rate_hz=1.0 / config.step_s,
                                           order=config.sensor.filter_order, channels=channels)
        self._published = self._filtered(self._last_measured)

    def _filtered(self, values: np.ndarray) -> np.ndarray:
        if self._lowpass is None:
            return values.copy()
        return self._lowpass.update(values)

    # -- time -------------------------------------------------------------------------------

    @property
    def t_s(self) -> float:
        return self._t

    def _check_time(self, t_s: float, what: str) -> None:
        if not math.isfinite(t_s) or abs(t_s - self._t) > _TIME_TOLERANCE_S:
            raise SimulationTimeError(
                f'{what} at t={t_s!r} s, but the simulator is at t={self._t!r} s')

    # -- faults -----------------------------------------------------------------------------

    @property
    def faults(self) -> Faults:
        return self._faults

    def set_faults(self, faults: Faults) -> None:
        """Change the active faults (validated; the old ones stay on error)."""
        faults.validate(self.channel_names)
        newly_failed = self._mask(faults.regulator_failure) & ~self._mask(
            self._faults.regulator_failure)
        self._regulator_held |= newly_failed
        self._regulator_held &= self._mask(faults.regulator_failure)
        self._faults = faults

    def _mask(self, names: frozenset[str]) -> np.ndarray:
        return np.array([name in names for name in self.channel_names])

    def _extra_noise(self) -> np.ndarray:
        return self._mask(self._faults.noise_burst) * self._faults.noise_burst_counts

    # -- actuation --------------------------------------------------------------------------

    def command(self, t_s: float, pressure_cmd_pa: np.ndarray,
                vacuum_cmd_pa: np.ndarray) -> ActuationReport:
        """Apply one set of commands at ``t_s`` (the simulator's current time)."""
        self._check_time(t_s, 'command')
        pressure = self._checked(pressure_cmd_pa, 'pressure_cmd_pa')
        vacuum = self._checked(vacuum_cmd_pa, 'vacuum_cmd_pa')
        for name, p, v in zip(self.channel_names, pressure, vacuum):
            if p < 0.0:
                raise CommandError(f'{name}: pressure command {p} Pa is negative')
            if v > 0.0:
                raise CommandError(f'{name}: vacuum command {v} Pa is positive')
            if p != 0.0 and v != 0.0:
                raise CommandError(f'{name}: pressure ({p} Pa) and vacuum ({v} Pa) both '
                                   'non-zero')
        limits = self.rig.limits
        pneu = self.config.pneumatics
        clamped = (pressure > limits.pressure_max_pa) | (vacuum < limits.vacuum_min_pa)
        pressure = np.minimum(pressure, limits.pressure_max_pa)
        vacuum = np.maximum(vacuum, limits.vacuum_min_pa)
        interlocked = self._last_measured > limits.displacement_interlock_m
        pressure = np.where(interlocked, 0.0, pressure)
        if pneu.command_resolution_pa > 0.0:
            pressure = np.round(pressure / pneu.command_resolution_pa) * pneu.command_resolution_pa
            vacuum = np.round(vacuum / pneu.command_resolution_pa) * pneu.command_resolution_pa
        setpoint = np.where(pressure < pneu.pressure_regulator_min_pa, 0.0,
                            np.minimum(pressure, pneu.pressure_supply_pa))
        setpoint_vac = np.where(vacuum > pneu.vacuum_regulator_min_pa, 0.0,
                                np.maximum(vacuum, pneu.vacuum_supply_pa))
        self._pending_setpoints.append(
            (t_s + pneu.regulator_dead_time_s, setpoint, setpoint_vac))
        wanted = np.where(pressure > pneu.switching_deadband_pa, True,
                          np.where(vacuum < -pneu.switching_deadband_pa, False,
                                   self._line_wanted))
        changed = wanted != self._line_wanted
        self._line_switch_at = np.where(
            changed, t_s + self.rig.pneumatics.solenoid_switch_time_s, self._line_switch_at)
        self._line_wanted = wanted
        return ActuationReport(setpoint, setpoint_vac, clamped, interlocked)

    def _checked(self, values: np.ndarray, what: str) -> np.ndarray:
        array = np.asarray(values, dtype=float)
        if array.shape != (len(self.channel_names),):
            raise CommandError(f'{what} must have {len(self.channel_names)} entries (one per '
                               f'channel), got shape {array.shape}')
        bad = [name for name, value in zip(self.channel_names, array) if not math.isfinite(value)]
        if bad:
            raise CommandError(f'{what} is not finite for {", ".join(bad)}')
        return array

    def _plant_inputs(self) -> tuple[PlantInputs, np.ndarray]:
        faults = self._faults
        pneu = self.config.pneumatics
        failed = self._mask(faults.regulator_failure)
        setpoint, setpoint_vac = self._setpoint_pa, self._setpoint_vac_pa
        rate = np.full(len(setpoint), 1.0 / pneu.regulator_time_constant_s)
        rate_p, rate_v = rate, rate
        if failed.any():
            mode = faults.regulator_failure_mode
            if mode == 'stuck':
                rate_p = rate_v = np.where(failed, 0.0, rate)
            elif mode == 'vent':
                setpoint = np.where(failed, 0.0, setpoint)
                setpoint_vac = np.where(failed, 0.0, setpoint_vac)
            else:
                setpoint = np.where(failed, pneu.pressure_supply_pa, setpoint)
                setpoint_vac = np.where(failed, pneu.vacuum_supply_pa, setpoint_vac)
        leak = self._mask(faults.leak) / faults.leak_time_constant_s
        inputs = PlantInputs(setpoint.copy(), setpoint_vac.copy(), rate_p, rate_v,
                             self._line.copy(), leak)
        # The state-independent Jacobian does not see the setpoints: rebuild it only when a
        # rate, a line or a leak changed.
        key = (rate_p.tobytes(), rate_v.tobytes(), self._line.tobytes(), leak.tobytes())
        if self._inputs_cache is None or self._inputs_cache[0] != key:
            self._inputs_cache = (key, inputs, self.plant.linear_jacobian(inputs))
        return inputs, self._inputs_cache[2]

    def _apply_due_events(self, t_s: float) -> None:
        due = t_s + _TIME_TOLERANCE_S
        while self._pending_setpoints and self._pending_setpoints[0][0] <= due:
            _, self._setpoint_pa, self._setpoint_vac_pa = self._pending_setpoints.popleft()
        switching = self._line_switch_at <= due
        if switching.any():
            self._line = np.where(switching, self._line_wanted, self._line)
            self._line_switch_at = np.where(switching, math.inf, self._line_switch_at)

    # -- integration ------------------------------------------------------------------------

    def advance(self, t_s: float, dt_s: float) -> None:
        """Integrate from ``t_s`` (the current time) to ``t_s + dt_s``."""
        self._check_time(t_s, 'advance')
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise SimulationTimeError(f'advance needs a finite dt > 0, got {dt_s!r}')
        substeps = max(1, math.ceil(dt_s / self._h_nominal - 1e-9))
        h = dt_s / substeps
        for k in range(substeps):
            t_start = t_s + k * h
            self._apply_due_events(t_start)
            inputs, linear_part = self._plant_inputs()
            y_start = self._y
            self._y = rosenbrock2_step(self.plant, y_start, inputs, h, linear_part=linear_part)
            if not np.all(np.isfinite(self._y)):
                raise FloatingPointError(f'the plant state became non-finite at t={t_start} s')
            self._convert(t_start, t_start + h, y_start)
        self._t = t_s + dt_s
        self._apply_due_events(self._t)
        self._published = self._filtered(self._last_measured)

    def _convert(self, t_start: float, t_end: float, y_start: np.ndarray) -> None:
        """Sensor conversions completing inside (t_start, t_end]: linear in time between."""
        period = self.config.sensor.sample_period_s
        span = t_end - t_start
        x0 = y_start[self._sensed]
        x1 = self._y[self._sensed]
        stuck = self._mask(self._faults.stuck)
        while True:
            due = self._next_conversion <= t_end + _TIME_TOLERANCE_S
            if not due.any():
                return
            when = np.where(due, self._next_conversion, t_end)
            x = x0 + (x1 - x0) * (when - t_start) / span
            counts = self.sensor.read(x, self._noise_rng, self._extra_noise())
            update = due & ~stuck
            self._counts = np.where(update, counts, self._counts)
            self._sample_time = np.where(due, when, self._sample_time)
            self._next_conversion = np.where(due, self._next_conversion + period,
                                             self._next_conversion)
            self._last_measured = self.sensor.to_displacement_m(self._counts)

    # -- outputs ----------------------------------------------------------------------------

    def measure(self) -> Measurement:
        """The latest conversion of every sensor, through the rig's calibration and filter."""
        available = ~self._mask(self._faults.dropout) & np.isfinite(self._published)
        position = np.where(available, self._published, np.nan)
        return Measurement(self._t, position, self._counts.copy(), available,
                           self._sample_time.copy())

    def true_state(self) -> TrueState:
        """The plant's true state now."""
        lay = self.plant.layout
        y = self._y
        position = y[lay.block('x')].copy()
        chamber = y[lay.block('p_chamber')].copy()
        return TrueState(
            t_s=self._t,
            position_m=position,
            velocity_m_s=y[lay.block('v')].copy(),
            pneumatic_force_n=self.plant.pneumatic_force_n(y),
            chamber_pressure_pa=chamber,
            pressure_regulator_pa=y[lay.block('p_pressure')].copy(),
            vacuum_regulator_pa=y[lay.block('p_vacuum')].copy(),
            line_is_pressure=self._line.copy(),
            sensed_position_m=position[self._sensed],
        )

    @property
    def state_vector(self) -> np.ndarray:
        """A copy of the full ODE state (for tests and reproducibility checks)."""
        return self._y.copy()
