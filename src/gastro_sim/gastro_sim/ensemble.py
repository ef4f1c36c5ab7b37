"""N simulated rigs stepped at once: the simulator's engine, vectorised across members (pure).

:class:`SimulatorEnsemble` is what :class:`gastro_sim.simulator.Simulator` runs (a simulator is
an ensemble of one), so a member of an ensemble and the same run done alone go through the same
code: every array here is (members, channels) or (members, state), and no operation mixes
members, so member m gets the numbers it gets alone (``test_ensemble.py`` checks it to 1e-12).

Members may differ in everything that is a number in their :class:`SimConfig` (seed, plant
mismatch and spread, mechanics, food, pneumatics' levels and lags, sensor curve and noise); they
share what sets the event schedule: the step, the substeps, the regulators' dead time, the
sensor's sample period and the filter's design, and the faults (one :class:`Faults` for all).

Each step is split into the pieces the rig has, as replaceable functions:

* gastro_actuation's safety core (:class:`gastro_actuation.safety.SafetyCore`, the rig's
  code on arrays (members, channels): refusals, clamps, watchdog, interlock with hysteresis,
  line switching order, motion check), then :func:`regulator_setpoints` (PWM resolution, the
  regulators' range and supply) and the solenoids' switching time;
* the measurement filter (gastro_sensors' ``LowPassBank``, one over members x channels)
  and calibration (gastro_description's ``counts_to_displacement_m``): the rig's code;
* the plant (:func:`gastro_sim.fast_plant.ros2_step_members`) and the sensor model.

Two engines run those pieces on the same state arrays: numpy, call by call (``fused=False``,
the reference, and what runs without numba or with the rig-like effects on), and the fused step
(:mod:`gastro_sim.step_kernel`), one compiled call per ``command``, ``advance`` or ``step``
that composes the very kernels above. They leave every state array the same, bit for bit
(``test_step_kernel.py``). :meth:`SimulatorEnsemble.step` is ``command`` then ``advance``
without the report: what a batch run calls.

API::

    ensemble = SimulatorEnsemble(rig, [config.with_seed(s) for s in range(64)])
    m = ensemble.measure()                        # EnsembleMeasurement, arrays (64, 7)
    done = ensemble.command(ensemble.t_s, pressure_pa, vacuum_pa)   # (64, 7) each
    done.refused, done.mode                       # what the safety core made of them
    ensemble.advance(ensemble.t_s, dt_s)          # (the core ticks here if no command came)
    ensemble.step(ensemble.t_s, dt_s, pressure_pa, vacuum_pa)   # both, one compiled call
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from gastro_actuation import safety_kernel
from gastro_actuation.motion_check import MotionCheck
from gastro_actuation.safety import SafetyConfig, SafetyCore
from gastro_description.calibration import counts_to_displacement_m
from gastro_description.rig import Rig
from gastro_sensors.filters import LowPassBank
from gastro_sim import step_kernel
from gastro_sim.config import SimConfig
from gastro_sim.contact import ContactForcing
from gastro_sim.fast_plant import ROW_REST_FORCE, ROW_STIFFNESS, PlantArrays, ros2_step_members
from gastro_sim.faults import Faults
from gastro_sim.plant import PlantParameters, TruthPlant, build_plant_parameters
from gastro_sim.rig_effects import CommandPath, SlowMechanics, switch_transient

__all__ = [
    'CommandError',
    'EnsembleActuation',
    'EnsembleError',
    'EnsembleMeasurement',
    'EnsembleTruth',
    'RegulatorModel',
    'SimulationTimeError',
    'SimulatorEnsemble',
    'check_shared_schedule',
    'convert_loops',
    'fused_possible',
    'fused_step',
    'regulator_setpoints',
]

TIME_TOLERANCE_S = 1e-9
# Normal draws fetched per member at once (the stream is the same as drawing 7 at a time).
_NOISE_BLOCK_READS = 256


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


def _column(configs: Sequence[SimConfig], getter) -> np.ndarray:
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


class SimulatorEnsemble:
    """N simulated rigs in lockstep (see the module docstring)."""

    def __init__(self, rig: Rig, configs: Sequence[SimConfig], *, faults: Faults | None = None,
                 t0_s: float = 0.0,
                 params: Sequence[PlantParameters] | None = None,
                 fused: bool | None = None) -> None:
        """``fused``: run each step as one compiled call (:mod:`gastro_sim.step_kernel`;
        default: whenever it can, i.e. numba is there and the rig-like effects are off), or
        piece by piece in numpy (False: the reference; the same numbers)."""
        if not configs:
            raise EnsembleError('an ensemble needs at least one member')
        configs = [config.check_against(rig.lumen_volume_m3) for config in configs]
        check_shared_schedule(configs)
        first = configs[0]
        self.rig = rig
        self.configs = tuple(configs)
        self.channel_names = rig.channel_names
        members, channels = len(configs), len(rig.channels)
        self.members = members
        # children 0, 1 are what spawn(2) gives (the nominal streams); 2 feeds the rig effects
        seeds = [np.random.SeedSequence(config.seed).spawn(3) for config in configs]
        if params is None:
            params = [build_plant_parameters(rig, config, np.random.default_rng(plant_seed))
                      for config, (plant_seed, _, _) in zip(configs, seeds)]
        self.params = tuple(params)
        self.plants = tuple(TruthPlant(p) for p in self.params)
        self._arrays = PlantArrays.stack(self.params)
        lay = self._arrays.layout
        self.layout = lay
        n = lay.rispas
        self._x = slice(0, n)
        self._pc = lay.block('p_chamber')
        self._noise_rngs = [np.random.default_rng(noise_seed) for _, noise_seed, _ in seeds]
        self._noise = np.empty((members, 0))
        self._noise_used = 0
        self._sensed = np.array([c.sensed_rispa - 1 for c in rig.channels])
        self._faults = (faults or Faults()).validate(self.channel_names)
        self._masks = self._fault_masks(self._faults)
        self._y = np.ascontiguousarray(np.stack([plant.rest_state() for plant in self.plants]))
        self._t = float(t0_s)
        self._step_s = first.step_s
        self._h_nominal = first.step_s / first.substeps
        # the control loop's own timing (mux sweep, compute, transport) delays a command too
        self._dead_time_s = first.pneumatics.regulator_dead_time_s + first.effects.loop_delay_s
        self._init_effects(configs, [np.random.default_rng(s) for _, _, s in seeds], channels)
        self._switch_time_s = rig.pneumatics.solenoid_switch_time_s
        self.regulators = RegulatorModel(
            command_resolution_pa=_column(configs, lambda c: c.pneumatics.command_resolution_pa),
            pressure_regulator_min_pa=_column(
                configs, lambda c: c.pneumatics.pressure_regulator_min_pa),
            vacuum_regulator_min_pa=_column(
                configs, lambda c: c.pneumatics.vacuum_regulator_min_pa),
            pressure_supply_pa=_column(configs, lambda c: c.pneumatics.pressure_supply_pa),
            vacuum_supply_pa=_column(configs, lambda c: c.pneumatics.vacuum_supply_pa))
        self._regulator_rate = np.broadcast_to(
            1.0 / _column(configs, lambda c: c.pneumatics.regulator_time_constant_s),
            (members, channels)).copy()
        sensor = [config.sensor for config in configs]
        self._sensor_offset = _column(sensor, lambda s: s.offset_m)
        self._sensor_gain = _column(sensor, lambda s: s.gain)
        self._sensor_exponent = _column(sensor, lambda s: s.exponent)
        self._sensor_ambient = _column(sensor, lambda s: s.ambient_counts)
        self._sensor_noise = _column(sensor, lambda s: s.noise_counts)
        self._sensor_noise_fraction = _column(sensor, lambda s: s.noise_fraction)
        self._sensor_counts_max = _column(sensor, lambda s: s.counts_max)
        self._sensor_rows = np.ascontiguousarray(np.concatenate([
            self._sensor_offset, self._sensor_gain, self._sensor_exponent, self._sensor_ambient,
            self._sensor_noise, self._sensor_noise_fraction, self._sensor_counts_max],
            axis=1).T)                      # (7, members), for the compiled conversion
        calibrations = tuple(c.calibration for c in rig.channels)
        self._calibration = lambda counts: counts_to_displacement_m(calibrations, counts)
        # The compiled conversion evaluates the inverse_sqrt curve itself (the same arithmetic
        # as counts_to_displacement_m; tested bit-equal): only when every channel has one.
        self._inverse_sqrt_rows = None
        if all(cal.model == 'inverse_sqrt' for cal in calibrations):
            self._inverse_sqrt_rows = tuple(
                np.array(column, dtype=float) for column in zip(
                    *(cal.coefficients for cal in calibrations)))
        # Regulator setpoints act after the dead time; the solenoid after its switching time.
        # The queue of set-points waiting out the dead time: a ring (due times, (pressure,
        # vacuum) per member and channel) that both engines share.
        capacity = max(8, 2 * math.ceil(self._dead_time_s / first.step_s) + 4)
        self._ring_t = np.zeros(capacity)
        self._ring_pv = np.zeros((capacity, 2, members, channels))
        self._ring = np.zeros(2, dtype=np.int64)          # head, count
        self._setpoints = np.zeros((2, members, channels))  # what the regulators are set to
        de_energized_is_pressure = rig.pneumatics.solenoid_energized_line == 'vacuum'
        self._line = np.full((members, channels), de_energized_is_pressure)
        self._line_wanted = self._line.copy()
        self._line_switch_at = np.full((members, channels), math.inf)
        # the earliest of _line_switch_at, the earliest next conversion
        self._schedule = np.array([math.inf, math.inf])
        self._inputs = np.zeros((6, members, channels))
        self._inputs_dirty = True
        self._setpoints_dirty = False
        # The sensors convert in turn (one mux sweep per period): channel j at phase j/C.
        self._period_s = first.sensor.sample_period_s
        self._next_conversion = self._t + self._period_s * (1.0 + np.arange(channels) / channels)
        self._next_conversion_min_s = float(self._next_conversion.min())
        self._sample_time = np.full(channels, self._t)
        self._counts = self._read(self._y[:, self._sensed])
        self._last_measured = self._calibration(self._counts)
        # gastro_sensors low-passes what it publishes; the simulated rig does the same, once per
        # step (the publishing rate), one filter over members x channels.
        self._lowpass = None
        if first.sensor.filter_cutoff_hz > 0.0:
            self._lowpass = LowPassBank(cutoff_hz=first.sensor.filter_cutoff_hz,
                                        sample_rate_hz=1.0 / first.step_s,
                                        order=first.sensor.filter_order,
                                        shape=(members * channels,))
        self._published = self._filtered(self._last_measured)
        self._wire = np.empty((members, channels))
        self._wire_available = np.empty((members, channels), dtype=bool)
        self._refresh_wire()
        # gastro_actuation's safety core (the rig's code: refusals, clamps, watchdog, interlock
        # with hysteresis, line switching order, motion check), one member per rig, on what
        # the actuation node would see: the published displacement as Range carries it
        # (float32). It ticks at every command, and at a step no command came for.
        self.safety = SafetyCore(rig.channel_names, SafetyConfig.from_rig(rig), members=members)
        self._ticked_at_s = math.nan
        self._init_fused(fused, members, channels)

    def _init_effects(self, configs, rngs, channels: int) -> None:
        """The rig-like effects on the signal paths (gastro_sim.rig_effects; all off in the
        nominal plant, which then runs exactly the code it ran without them)."""
        self.effects_on = any(config.effects.active for config in configs)
        self._command_path = self._slow = None
        self._drift = self._switch_fraction = None
        self._t0 = self._t
        samples = [config.contact.selected() for config in configs]
        self._contact = None
        if any(sample is not None for sample in samples):
            self._contact = ContactForcing(samples, neutral_m=self.rig.course.neutral_m,
                                           rest_force_n=self._arrays.rispa[ROW_REST_FORCE])
        if not self.effects_on:
            return
        command_path = CommandPath(configs, rngs, channels, configs[0].step_s,
                                   pwm_frequency_hz=self.rig.hardware.pwm_frequency_hz)
        self._command_path = command_path if command_path.active else None
        slow = SlowMechanics(configs, rngs, self._arrays.rispa[ROW_STIFFNESS],
                             self._arrays.rispa[ROW_REST_FORCE])
        self._slow = slow if slow.active else None
        drift = _column(configs, lambda c: c.effects.sensor_drift_m_per_s)
        self._drift = drift if (drift != 0.0).any() else None
        fraction = _column(configs, lambda c: c.effects.switch_transient_fraction)
        self._switch_fraction = fraction if (fraction > 0.0).any() else None

    # -- the fused step -------------------------------------------------------------------------

    def _init_fused(self, fused: bool | None, members: int, channels: int) -> None:
        """Whether steps run as one compiled call (:mod:`gastro_sim.step_kernel`), and its
        constant arguments and scratch arrays."""
        motion = self.safety.motion_check
        lowpass = self._lowpass
        possible = (fused_possible(self.rig, self.configs)
                    and (lowpass is None or lowpass.compiled)
                    and (motion is None or motion.compiled))
        if fused and not possible:
            raise EnsembleError(
                'fused=True, but the fused step cannot run here: it needs the compiled kernels '
                '(numba installed, GASTRO_NUMBA not 0), every calibration inverse_sqrt and the '
                'rig-like effects off and no contact sample')
        self.fused = possible if fused is None else bool(fused)
        if not self.fused:
            return
        shape = (members, channels)
        regulators = self.regulators
        self._fused_members = np.ascontiguousarray(np.concatenate([
            regulators.command_resolution_pa, regulators.pressure_regulator_min_pa,
            regulators.vacuum_regulator_min_pa, regulators.pressure_supply_pa,
            regulators.vacuum_supply_pa], axis=1).T)
        self._fused_calibration = np.ascontiguousarray(np.stack(self._inverse_sqrt_rows))
        self._fused_scratch = tuple(np.zeros(shape, dtype=dtype) for dtype in (
            bool, bool, bool, float, float))
        self._fused_status = np.zeros(3, dtype=np.int64)
        self._no_commands = np.zeros(shape)
        self._fused_dt_s = math.nan
        if motion is None:
            self._fused_motion = (np.zeros(0), np.zeros(0), np.zeros(0), np.zeros((0, 0)),
                                  np.zeros((0, 0), dtype=np.int64), np.zeros(0, dtype=bool),
                                  np.zeros(0, dtype=np.int8), np.zeros(0, dtype=bool))
        else:
            self._fused_motion = (*motion.kernel_arguments(),
                                  np.zeros(members * channels, dtype=bool))
        if lowpass is None:
            self._fused_sos = np.zeros((0, 6))
            self._fused_zi = np.zeros((0, 2))
            # the filter's state arguments when there is none (the kernel does not touch them)
            self._fused_no_filter = (np.zeros((0, 0, 2)), np.zeros(0, dtype=bool))
        else:
            self._fused_sos = np.ascontiguousarray(lowpass.sos)
            self._fused_zi = np.ascontiguousarray(lowpass.zi_unit)
        self._fused_faults()

    def _fused_faults(self) -> None:
        """The constants that depend on the faults (set again by :meth:`set_faults`)."""
        masks = self._masks
        self._fused_constants = np.array([
            TIME_TOLERANCE_S, self._dead_time_s, self._switch_time_s, self._period_s,
            float(step_kernel.FAILURE_MODES.index(self._faults.regulator_failure_mode)),
            0.0 if self.safety.motion_check is None else 1.0,
            0.0 if self._lowpass is None else 1.0])
        self._fused_masks = tuple(np.ascontiguousarray(masks[name], dtype=dtype) for name, dtype
                                  in (('available', bool), ('stuck', bool),
                                      ('extra_noise', float), ('regulator_failure', bool),
                                      ('leak_rate', float)))

    def fused_plan(self, dt_s: float) -> tuple[int, int]:
        """(substeps, normals a step may use at most per member) of a fused step of ``dt_s``."""
        if dt_s != self._fused_dt_s:
            self._fused_dt_s = dt_s
            substeps = max(1, math.ceil(dt_s / self._h_nominal - 1e-9))
            # at most this many normals per step: span / period + 2 conversions per substep
            self._fused_reads = (substeps, len(self.channel_names) * substeps * (
                int(dt_s / substeps / self._period_s) + 3))
        return self._fused_reads

    def fused_make_room(self, reads: int, *, command: bool) -> None:
        """Before a fused call: room in the dead-time queue for one more command (when it
        takes one), and ``reads`` normals fetched (every conversion of the step draws from the
        normals fetched now; the stream is the same as fetched conversion by conversion)."""
        if command and self._ring[1] == self._ring_t.shape[0]:
            self._grow_ring()
        if self._noise_used + reads > self._noise.shape[1]:
            self._normal(reads)
            self._noise_used -= reads

    @property
    def fused_plant_state(self) -> np.ndarray:
        """The plant state array (members, state) :func:`gastro_sim.step_kernel.step_loops`
        takes after the middle arguments of :meth:`fused_run_arguments` (not a copy: for a
        compiled caller, which hands the array the step returns to :meth:`fused_done`)."""
        return self._y

    def fused_run_arguments(self) -> tuple[tuple, tuple, tuple]:
        """:func:`gastro_sim.step_kernel.step_loops`' state arguments as :meth:`step` passes
        them: those between ``motion_enabled`` and the commands, those between the commands and
        the plant state, and those after it. For a compiled caller that steps the ensemble
        itself (:mod:`gastro_sim.run_kernel`); valid until the next step from Python (the
        dead-time queue and the normals may be replaced then)."""
        f, i, params, estop, verdicts, samples_seen, _ = self.safety.kernel_arguments()
        lowpass = self._lowpass
        filter_state, primed = (self._fused_no_filter if lowpass is None
                                else lowpass.kernel_state())
        valid, new_sample, not_latched, x0, x1 = self._fused_scratch
        available, stuck, extra_noise, failed, leak_rate = self._fused_masks
        arrays = self._arrays
        self._fused_status[step_kernel.S_NOISE_USED] = self._noise_used
        return ((self._fused_constants, self._fused_members, f, i, params, estop, verdicts),
                (samples_seen, valid, new_sample, not_latched, *self._fused_motion,
                 self._ring_t, self._ring_pv, self._ring, self._setpoints, self._line,
                 self._line_wanted, self._line_switch_at, self._schedule,
                 self._regulator_rate, available, stuck, extra_noise, failed, leak_rate),
                (arrays.rispa, arrays.scalar, arrays.fill_rate_per_s,
                 arrays.orifice_gain_per_s, arrays.channel_of_rispa, self._inputs,
                 self._sensed, self._next_conversion, self._sample_time, self._counts,
                 self._sensor_rows, self._fused_calibration, self._noise, x0, x1,
                 self._last_measured, self._fused_sos, self._fused_zi, filter_state, primed,
                 self._published, self._wire, self._wire_available, self._fused_status))

    def fused_done(self, y: np.ndarray, t_s: float, dt_s: float, substeps: int, *,
                    actuated: bool = True) -> None:
        """After fused steps up to the one at ``t_s``: the state, the normals used, the clock
        (or the error of a state that became non-finite in that step)."""
        status = self._fused_status
        self._y = y
        self._noise_used = int(status[step_kernel.S_NOISE_USED])
        if actuated:
            self._ticked_at_s = t_s
        bad = int(status[step_kernel.S_BAD_MEMBER])
        if bad >= 0:
            # the clock stands where a step-by-step run stands when that step raises: at its
            # start (a compiled caller's run of steps may have begun earlier)
            self._t = t_s
            t_start = t_s + int(status[step_kernel.S_BAD_SUBSTEP]) * (dt_s / substeps)
            raise FloatingPointError(
                f'the plant state became non-finite at t={t_start} s (member {bad})')
        self._t = t_s + dt_s

    def _fused_call(self, submit: bool, actuate: bool, t_s: float, dt_s: float,
                    pressure: np.ndarray, vacuum: np.ndarray) -> None:
        """``command`` (``dt_s`` 0) and/or ``advance`` (``dt_s`` > 0) as one compiled call."""
        safety = self.safety
        motion = safety.motion_check
        follow, enabled = 0.0, False
        substeps, reads = self.fused_plan(dt_s) if dt_s > 0.0 else (0, 0)
        if actuate:
            safety.advance_clock(t_s)
            if motion is not None:
                follow, enabled = motion.advance_clock(t_s), bool(motion.enabled)
        self.fused_make_room(reads, command=actuate)
        head, middle, tail = self.fused_run_arguments()
        y = _STEP(submit, actuate, substeps > 0, float(t_s), float(dt_s), substeps, follow,
                  enabled, *head, pressure, vacuum, *middle, self._y, *tail)
        if substeps:
            self.fused_done(y, t_s, dt_s, substeps, actuated=actuate)
            return
        self._y = y
        self._noise_used = int(self._fused_status[step_kernel.S_NOISE_USED])
        if actuate:
            self._ticked_at_s = t_s

    # -- state shared by both engines ----------------------------------------------------------

    @property
    def _setpoint_pa(self) -> np.ndarray:
        return self._setpoints[0]

    @property
    def _setpoint_vac_pa(self) -> np.ndarray:
        return self._setpoints[1]

    @property
    def _next_switch_s(self) -> float:
        return float(self._schedule[0])

    @_next_switch_s.setter
    def _next_switch_s(self, value: float) -> None:
        self._schedule[0] = value

    @property
    def _next_conversion_min_s(self) -> float:
        return float(self._schedule[1])

    @_next_conversion_min_s.setter
    def _next_conversion_min_s(self, value: float) -> None:
        self._schedule[1] = value

    def _push_pending(self, due_s: float, setpoint: np.ndarray, setpoint_vac: np.ndarray
                      ) -> None:
        head, count = int(self._ring[0]), int(self._ring[1])
        if count == self._ring_t.shape[0]:
            self._grow_ring()
            head = 0
        slot = (head + count) % self._ring_t.shape[0]
        self._ring_t[slot] = due_s
        self._ring_pv[slot, 0] = setpoint
        self._ring_pv[slot, 1] = setpoint_vac
        self._ring[1] = count + 1

    def _grow_ring(self) -> None:
        """Twice the room, the queue in order from slot 0 (commands came faster than steps)."""
        head, count = int(self._ring[0]), int(self._ring[1])
        capacity = self._ring_t.shape[0]
        order = (head + np.arange(count)) % capacity
        ring_t = np.zeros(2 * capacity)
        ring_pv = np.zeros((2 * capacity, *self._ring_pv.shape[1:]))
        ring_t[:count] = self._ring_t[order]
        ring_pv[:count] = self._ring_pv[order]
        self._ring_t, self._ring_pv = ring_t, ring_pv
        self._ring[0] = 0

    # -- time and faults --------------------------------------------------------------------

    @property
    def t_s(self) -> float:
        return self._t

    def check_time(self, t_s: float, what: str) -> None:
        if not math.isfinite(t_s) or abs(t_s - self._t) > TIME_TOLERANCE_S:
            raise SimulationTimeError(
                f'{what} at t={t_s!r} s, but the simulator is at t={self._t!r} s')

    @property
    def faults(self) -> Faults:
        return self._faults

    def set_faults(self, faults: Faults) -> None:
        """Change the active faults of every member (validated; the old ones stay on error)."""
        faults.validate(self.channel_names)
        self._faults = faults
        self._masks = self._fault_masks(faults)
        self._inputs_dirty = True
        self._refresh_wire()
        if self.fused:
            self._fused_faults()

    def _fault_masks(self, faults: Faults) -> dict[str, np.ndarray]:
        def mask(names: frozenset[str]) -> np.ndarray:
            return np.array([name in names for name in self.channel_names])
        masks = {name: mask(getattr(faults, name))
                 for name in ('dropout', 'stuck', 'noise_burst', 'regulator_failure', 'leak')}
        masks['extra_noise'] = masks['noise_burst'] * faults.noise_burst_counts
        masks['regulator_failure_any'] = bool(masks['regulator_failure'].any())
        masks['available'] = ~masks['dropout']
        masks['leak_rate'] = masks['leak'] / faults.leak_time_constant_s
        return masks

    # -- actuation --------------------------------------------------------------------------

    @property
    def motion_check(self) -> MotionCheck:
        """gastro_actuation's motion check as these rigs run it (arrays (members, channels))."""
        return self.safety.motion_check

    def command(self, t_s: float, pressure_cmd_pa: np.ndarray, vacuum_cmd_pa: np.ndarray
                ) -> EnsembleActuation:
        """One set of commands (members, channels) at ``t_s``, through the rig's safety core
        (a command it refuses leaves the previous one, as on the rig; see the report)."""
        self.check_time(t_s, 'command')
        shape = (self.members, len(self.channel_names))
        pressure = np.asarray(pressure_cmd_pa, dtype=float)
        vacuum = np.asarray(vacuum_cmd_pa, dtype=float)
        for what, values in (('pressure_cmd_pa', pressure), ('vacuum_cmd_pa', vacuum)):
            if values.shape != shape:
                raise CommandError(f'{what} must have shape {shape} (members, channels), got '
                                   f'{values.shape}')
        if self.fused:
            self._fused_call(True, True, t_s, 0.0, np.ascontiguousarray(pressure),
                             np.ascontiguousarray(vacuum))
            verdicts = self.safety.kernel_arguments()[4]
            last = (self._ring[0] + self._ring[1] - 1) % self._ring_t.shape[0]
            setpoint, setpoint_vac = self._ring_pv[last, 0].copy(), self._ring_pv[last, 1].copy()
        else:
            verdicts = self.safety.submit_commands(t_s, pressure, vacuum)
            setpoint, setpoint_vac = self._actuate(t_s)
        safety = self.safety
        refused = (verdicts == safety_kernel.V_REFUSED).any(axis=0)
        return EnsembleActuation(
            pressure_setpoint_pa=setpoint, vacuum_setpoint_pa=setpoint_vac,
            clamped=(verdicts == safety_kernel.V_CLAMPED).any(axis=0),
            interlocked=safety.interlocked, refused=refused,
            refusal=np.where(refused, safety.last_refusal_codes, safety_kernel.R_NONE),
            mode=safety.modes.copy(), motion_latched=self.motion_check.latched.copy())

    def _actuate(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The safety core's tick at ``t_s`` and the regulators and solenoids it sets."""
        seen = self.measure()
        safety = self.safety
        safety.submit_displacements(t_s, seen.position_m.astype(np.float32).astype(np.float64),
                                    seen.available)
        safety.tick(t_s)
        self._ticked_at_s = t_s
        pressure, vacuum, line_is_pressure, _ = safety.output_arrays()
        setpoint, setpoint_vac = regulator_setpoints(self.regulators, pressure, vacuum)
        if self._command_path is not None:
            # the rig-like command path (RC, ripple, ITV linearity and hysteresis)
            setpoint, setpoint_vac = self._command_path.update(setpoint, setpoint_vac)
        self._push_pending(t_s + self._dead_time_s, setpoint, setpoint_vac)
        # The solenoid is commanded at once and moves after its switching time (the core
        # holds both regulators at zero meanwhile).
        changed = line_is_pressure != self._line_wanted
        if changed.any():
            self._line_switch_at = np.where(changed, t_s + self._switch_time_s,
                                            self._line_switch_at)
            self._next_switch_s = float(self._line_switch_at.min())
            self._line_wanted = line_is_pressure.copy()
        return setpoint, setpoint_vac

    def _plant_inputs(self) -> np.ndarray:
        if not self._inputs_dirty:
            if self._setpoints_dirty:
                # only the setpoints moved (the common step): two rows, unless a failed
                # regulator overrides them
                self._inputs[0] = self._setpoint_pa
                self._inputs[1] = self._setpoint_vac_pa
                self._setpoints_dirty = False
            return self._inputs
        masks = self._masks
        failed = masks['regulator_failure']
        setpoint, setpoint_vac = self._setpoint_pa, self._setpoint_vac_pa
        rate_p = rate_v = self._regulator_rate
        if masks['regulator_failure_any']:
            mode = self._faults.regulator_failure_mode
            if mode == 'stuck':
                rate_p = rate_v = np.where(failed, 0.0, self._regulator_rate)
            elif mode == 'vent':
                setpoint = np.where(failed, 0.0, setpoint)
                setpoint_vac = np.where(failed, 0.0, setpoint_vac)
            else:
                supply = self.regulators
                setpoint = np.where(failed, supply.pressure_supply_pa, setpoint)
                setpoint_vac = np.where(failed, supply.vacuum_supply_pa, setpoint_vac)
        inputs = self._inputs
        inputs[0] = setpoint
        inputs[1] = setpoint_vac
        inputs[2] = rate_p
        inputs[3] = rate_v
        inputs[4] = self._line
        inputs[5] = masks['leak_rate']
        self._inputs_dirty = False
        self._setpoints_dirty = False
        return inputs

    def _apply_due_events(self, t_s: float) -> None:
        due = t_s + TIME_TOLERANCE_S
        ring = self._ring
        while ring[1] > 0 and self._ring_t[ring[0]] <= due:
            self._setpoints[...] = self._ring_pv[ring[0]]
            ring[0] = (ring[0] + 1) % self._ring_t.shape[0]
            ring[1] -= 1
            if self._masks['regulator_failure_any']:
                self._inputs_dirty = True
            else:
                self._setpoints_dirty = True
        if due < self._next_switch_s:
            return
        switching = self._line_switch_at <= due
        if self._switch_fraction is not None:
            lay = self.layout
            new_line = np.where(self._line_wanted, self._y[:, lay.block('p_pressure')],
                                self._y[:, lay.block('p_vacuum')])
            self._y[:, self._pc] = switch_transient(
                self._y[:, self._pc], new_line, self._switch_fraction,
                switching & (self._line_wanted != self._line))
        self._line = np.where(switching, self._line_wanted, self._line)
        self._line_switch_at = np.where(switching, math.inf, self._line_switch_at)
        self._next_switch_s = float(self._line_switch_at.min())
        self._inputs_dirty = True

    # -- integration ------------------------------------------------------------------------

    def step(self, t_s: float, dt_s: float, pressure_cmd_pa: np.ndarray,
             vacuum_cmd_pa: np.ndarray) -> None:
        """:meth:`command` then :meth:`advance` (one compiled call when :attr:`fused`), without
        the report: what the safety core made of the commands stays in :attr:`safety`."""
        if not self.fused:
            self.command(t_s, pressure_cmd_pa, vacuum_cmd_pa)
            self.advance(t_s, dt_s)
            return
        self.check_time(t_s, 'step')
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise SimulationTimeError(f'advance needs a finite dt > 0, got {dt_s!r}')
        shape = self._no_commands.shape
        pressure = np.ascontiguousarray(pressure_cmd_pa, dtype=float)
        vacuum = np.ascontiguousarray(vacuum_cmd_pa, dtype=float)
        if pressure.shape != shape or vacuum.shape != shape:
            bad, what = (pressure, 'pressure_cmd_pa') if pressure.shape != shape else \
                (vacuum, 'vacuum_cmd_pa')
            raise CommandError(f'{what} must have shape {shape} (members, channels), got '
                               f'{bad.shape}')
        self._fused_call(True, True, t_s, dt_s, pressure, vacuum)

    def advance(self, t_s: float, dt_s: float) -> None:
        """Integrate every member from ``t_s`` (the current time) to ``t_s + dt_s``."""
        self.check_time(t_s, 'advance')
        if not (math.isfinite(dt_s) and dt_s > 0.0):
            raise SimulationTimeError(f'advance needs a finite dt > 0, got {dt_s!r}')
        if self.fused:
            self._fused_call(False, not abs(self._ticked_at_s - t_s) <= TIME_TOLERANCE_S,
                             t_s, dt_s, self._no_commands, self._no_commands)
            return
        if not abs(self._ticked_at_s - t_s) <= TIME_TOLERANCE_S:
            # No command at this step: the safety core ticks all the same (its watchdog).
            self._actuate(t_s)
        substeps = max(1, math.ceil(dt_s / self._h_nominal - 1e-9))
        h = dt_s / substeps
        for k in range(substeps):
            t_start = t_s + k * h
            self._apply_due_events(t_start)
            y_start = self._y
            if self._slow is not None:
                self._slow.before_step(self._arrays.rispa, (ROW_STIFFNESS, ROW_REST_FORCE), h)
            if self._contact is not None:
                self._contact.before_step(
                    self._arrays.rispa, ROW_REST_FORCE, y_start[:, self._x],
                    y_start[:, self.layout.block('v')],
                    base_rewritten=self._slow is not None and self._slow.writes_rest_force)
            self._y = ros2_step_members(y_start, h, self._arrays, self._plant_inputs())
            if self._slow is not None:
                self._slow.after_step(y_start[:, self._x], self._y[:, self._x])
            if self._contact is not None:
                self._contact.after_step(self._y[:, self._x], h)
            if not np.isfinite(self._y).all():
                bad = int(np.argwhere(~np.isfinite(self._y).all(axis=1))[0, 0])
                raise FloatingPointError(
                    f'the plant state became non-finite at t={t_start} s (member {bad})')
            self._convert(t_start, t_start + h, y_start)
        self._t = t_s + dt_s
        self._apply_due_events(self._t)
        self._published = self._filtered(self._last_measured)
        self._refresh_wire()

    def _filtered(self, values: np.ndarray) -> np.ndarray:
        if self._lowpass is None:
            return values.copy()
        return self._lowpass.update(values.reshape(-1)).reshape(values.shape)

    def _read(self, displacement_m: np.ndarray) -> np.ndarray:
        """Integer counts as the chip reports them: :meth:`gastro_sim.sensor.SensorModel.read`
        with each member's own sensor constants (tested equal to it)."""
        distance = np.maximum(displacement_m - self._sensor_offset, 1e-6)
        ideal = self._sensor_ambient + (self._sensor_gain / distance) ** self._sensor_exponent
        sd = self._sensor_noise + self._sensor_noise_fraction * ideal + self._masks['extra_noise']
        noisy = ideal + sd * self._normal(ideal.shape[1])
        return np.clip(np.rint(noisy), 0.0, self._sensor_counts_max)

    def _normal(self, count: int) -> np.ndarray:
        # Each member's own stream, fetched in blocks: the same numbers as `count` at a time.
        if self._noise_used + count > self._noise.shape[1]:
            block = count * _NOISE_BLOCK_READS
            rest = self._noise[:, self._noise_used:]
            fresh = np.stack([rng.standard_normal(block) for rng in self._noise_rngs])
            self._noise = np.concatenate([rest, fresh], axis=1)
            self._noise_used = 0
        out = self._noise[:, self._noise_used:self._noise_used + count]
        self._noise_used += count
        return out

    def _convert(self, t_start: float, t_end: float, y_start: np.ndarray) -> None:
        """Sensor conversions completing inside (t_start, t_end]: linear in time between."""
        if self._next_conversion_min_s > t_end + TIME_TOLERANCE_S:
            return
        x0 = y_start[:, self._sensed]
        x1 = self._y[:, self._sensed]
        if self._drift is not None:
            # sensor drift: a displacement-equivalent offset growing from the start
            x0 = x0 + self._drift * (t_start - self._t0)
            x1 = x1 + self._drift * (t_end - self._t0)
        self._convert_kernel(t_start, t_end, x0, x1)

    def _convert_kernel(self, t_start: float, t_end: float, x0: np.ndarray,
                        x1: np.ndarray) -> None:
        """The conversions through :func:`convert_loops` (compiled when numba is there, else
        interpreted: one source); the calibration inside it when every channel's curve is
        inverse_sqrt, else gastro_description's counts_to_displacement_m afterwards."""
        channels = x0.shape[1]
        # at most span / period + 1 conversions per channel: draw that many normals ahead
        reads = int((t_end - t_start) / self._period_s) + 2
        self._normal(channels * reads)
        self._noise_used -= channels * reads
        counts = np.ascontiguousarray(self._counts)
        sample_time = np.ascontiguousarray(self._sample_time)
        next_conversion = np.ascontiguousarray(self._next_conversion)
        measured = np.empty_like(counts)
        calibrate = self._inverse_sqrt_rows is not None
        cal_offset, cal_gain, cal_ambient = (self._inverse_sqrt_rows if calibrate
                                             else (np.zeros(channels),) * 3)
        convert = _CONVERT if _CONVERT is not None else convert_loops
        used = convert(t_start, t_end, TIME_TOLERANCE_S, self._period_s,
                       np.ascontiguousarray(x0), np.ascontiguousarray(x1), next_conversion,
                       sample_time, counts, self._sensor_rows, self._masks['extra_noise'],
                       self._masks['stuck'], cal_offset, cal_gain, cal_ambient,
                       self._noise, self._noise_used, calibrate, measured)
        self._noise_used = used
        self._counts, self._sample_time = counts, sample_time
        self._next_conversion = next_conversion
        self._next_conversion_min_s = float(next_conversion.min())
        self._last_measured = measured if calibrate else self._calibration(counts)

    # -- outputs ----------------------------------------------------------------------------

    def measure(self) -> EnsembleMeasurement:
        """Every member's latest conversions, through the rig's calibration and filter."""
        available = self._masks['available'] & np.isfinite(self._published)
        position = np.where(available, self._published, np.nan)
        sample_time = np.empty(position.shape)
        sample_time[...] = self._sample_time        # (cheaper than broadcast_to + copy)
        return EnsembleMeasurement(self._t, position, self._counts.copy(), available,
                                   sample_time)

    def wire_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """(:meth:`measure`'s positions as ``sensor_msgs/Range`` carries them: float32 values,
        as float64, NaN where none; whether each is there): what a batch run hands the
        controller every step, without the rest of a measurement (kept up to date by each
        advance and fault change)."""
        return self._wire.copy(), self._wire_available.copy()

    def _refresh_wire(self) -> None:
        available = self._masks['available'] & np.isfinite(self._published)
        position = np.where(available, self._published, np.nan)
        self._wire[...] = position.astype(np.float32).astype(np.float64)
        self._wire_available[...] = available

    def true_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """(sensed RiSPA's true position, chamber pressure), both (members, channels)."""
        return self._y[:, self._sensed], self._y[:, self._pc]

    def true_state(self) -> EnsembleTruth:
        lay = self.layout
        y = self._y
        position = y[:, lay.block('x')].copy()
        return EnsembleTruth(
            t_s=self._t, position_m=position, velocity_m_s=y[:, lay.block('v')].copy(),
            chamber_pressure_pa=y[:, self._pc].copy(),
            pressure_regulator_pa=y[:, lay.block('p_pressure')].copy(),
            vacuum_regulator_pa=y[:, lay.block('p_vacuum')].copy(),
            line_is_pressure=self._line.copy(), sensed_position_m=position[:, self._sensed],
            contact_force_n=None if self._contact is None else self._contact.force_n.copy())

    @property
    def state_vectors(self) -> np.ndarray:
        """A copy of every member's ODE state (members, state)."""
        return self._y.copy()


def convert_loops(t_start: float, t_end: float, tolerance_s: float, period_s: float,
                  x0: np.ndarray, x1: np.ndarray, next_conversion: np.ndarray,
                  sample_time: np.ndarray, counts: np.ndarray, sensor: np.ndarray,
                  extra_noise: np.ndarray, stuck: np.ndarray, cal_offset: np.ndarray,
                  cal_gain: np.ndarray, cal_ambient: np.ndarray, normals: np.ndarray,
                  used: int, calibrate: bool, measured: np.ndarray) -> int:
    """The sensor conversions of one integration step, element by element: the one source of
    what the ensemble and the fused step convert (``_read``'s arithmetic, and the
    ``inverse_sqrt`` calibration when ``calibrate``).

    Updates ``next_conversion``, ``sample_time`` and ``counts`` in place, writes the calibrated
    ``measured`` (when ``calibrate``) and returns how many normals of ``normals``
    (members, ...) are used up. ``sensor`` rows: offset, gain, exponent, ambient, noise, noise
    fraction, counts max (each per member).
    """
    members, channels = x0.shape
    span = t_end - t_start
    limit = t_end + tolerance_s
    due = np.zeros(channels, dtype=np.bool_)
    when = np.empty(channels)
    while next_conversion.min() <= limit:
        for j in range(channels):
            due[j] = next_conversion[j] <= limit
            when[j] = next_conversion[j] if due[j] else t_end
        for m in range(members):
            offset, gain, exponent = sensor[0, m], sensor[1, m], sensor[2, m]
            ambient, noise, fraction, top = sensor[3, m], sensor[4, m], sensor[5, m], sensor[6, m]
            for j in range(channels):
                if not due[j] or stuck[j]:
                    continue            # its normal is used up all the same (the stream)
                x = x0[m, j] + (x1[m, j] - x0[m, j]) * (when[j] - t_start) / span
                distance = max(x - offset, 1e-6)
                ideal = ambient + (gain / distance) ** exponent
                sd = noise + fraction * ideal + extra_noise[j]
                noisy = ideal + sd * normals[m, used + j]
                counts[m, j] = min(max(np.rint(noisy), 0.0), top)
        used += channels
        for j in range(channels):
            if due[j]:
                sample_time[j] = when[j]
                next_conversion[j] = next_conversion[j] + period_s
    if not calibrate:
        return used
    for m in range(members):
        for j in range(channels):
            signal = counts[m, j] - cal_ambient[j]
            if signal > 0.0:
                measured[m, j] = cal_offset[j] + cal_gain[j] / np.sqrt(signal)
            else:
                measured[m, j] = np.nan
    return used


def _compile_convert():
    from gastro_sim.fast_plant import compiled
    if not compiled():                   # numba off or not installed: the numpy path
        return None
    import numba
    convert = numba.njit(cache=True, fastmath=False, error_model='numpy')(convert_loops)
    # loaded at import, as the plant step (gastro_sim.fast_plant)
    convert.compile('i8(f8, f8, f8, f8, f8[:, ::1], f8[:, ::1], f8[::1], f8[::1], f8[:, ::1], '
                    'f8[:, ::1], f8[::1], b1[::1], f8[::1], f8[::1], f8[::1], f8[:, ::1], i8, '
                    'b1, f8[:, ::1])')
    return convert


_CONVERT = _compile_convert()


def _compile_step():
    """The fused step over the compiled kernels (:mod:`gastro_sim.step_kernel`), or None."""
    from gastro_actuation import motion_check
    from gastro_sensors import filters
    from gastro_sim import fast_plant

    rules = safety_kernel.compiled_kernels()
    parts = (motion_check.compiled_kernel(), fast_plant.compiled_step(), _CONVERT,
             filters.compiled_kernel())
    if rules is None or any(part is None for part in parts):
        return None
    from gastro_description.kernels import load_numba, numpy_rounding_jit, with_globals
    submit_pairs, submit_displacements, tick = rules
    motion, plant, convert, lowpass = parts
    jit = numpy_rounding_jit(load_numba())
    # nogil: run_ensemble's shards step in threads at once
    step = numpy_rounding_jit(load_numba(), nogil=True)(with_globals(
        step_kernel.step_loops, _submit_pairs=submit_pairs,
        _submit_displacements=submit_displacements, _motion_check=motion, _tick=tick,
        _plant_step=plant, _convert=convert, _lowpass=lowpass,
        _apply_due_events=jit(step_kernel.apply_due_events_loops)))
    step_kernel.drop_stale_cache(step)
    return step


_STEP = _compile_step()


def fused_possible(rig: Rig, configs: Sequence[SimConfig]) -> bool:
    """Whether an ensemble of ``configs`` on ``rig`` steps fused by default (the compiled
    kernels there, every calibration ``inverse_sqrt``, the rig-like effects off, no contact
    sample in the lumen)."""
    return (_STEP is not None and not any(config.effects.active for config in configs)
            and all(config.contact.selected() is None for config in configs)
            and all(channel.calibration.model == 'inverse_sqrt' for channel in rig.channels))


def fused_step():
    """The compiled fused step (:func:`gastro_sim.step_kernel.step_loops` bound to its kernels;
    None when off), for a compiled caller (:mod:`gastro_sim.run_kernel`)."""
    return _STEP
