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
* the plant (:func:`gastro_sim.fast_plant.ros2_step_members`) and the sensor model
  (:func:`gastro_sim.sensor_conversion.convert_loops`).

By role, in modules of their own: what an ensemble takes and gives
(:mod:`gastro_sim.ensemble_types`, re-exported here), the sensors' conversions
(:mod:`gastro_sim.sensor_conversion`), the fused step (:mod:`gastro_sim.ensemble_fused`,
:class:`~gastro_sim.ensemble_fused.FusedStep`); here the state and the step piece by piece.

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

import numpy as np

from gastro_actuation import safety_kernel
from gastro_actuation.motion_check import MotionCheck
from gastro_actuation.safety import SafetyConfig, SafetyCore
from gastro_description.calibration import counts_to_displacement_m
from gastro_description.rig import Rig
from gastro_sensors.filters import LowPassBank
from gastro_sim.config import SimConfig
from gastro_sim.contact import ContactForcing
from gastro_sim.ensemble_fused import FusedStep, fused_possible, fused_step
from gastro_sim.ensemble_types import (
    TIME_TOLERANCE_S,
    CommandError,
    EnsembleActuation,
    EnsembleError,
    EnsembleMeasurement,
    EnsembleTruth,
    RegulatorModel,
    SimulationTimeError,
    check_shared_schedule,
    member_column,
    regulator_setpoints,
)
from gastro_sim.fast_plant import ROW_REST_FORCE, ROW_STIFFNESS, PlantArrays, ros2_step_members
from gastro_sim.faults import Faults
from gastro_sim.plant import PlantParameters, TruthPlant, build_plant_parameters
from gastro_sim.rig_effects import CommandPath, SlowMechanics, switch_transient
from gastro_sim.sensor_conversion import compiled_convert, convert_loops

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

# Normal draws fetched per member at once (the stream is the same as drawing 7 at a time).
_NOISE_BLOCK_READS = 256
#: the compiled conversion (None when the kernels are off: convert_loops runs interpreted)
_CONVERT = compiled_convert()

class SimulatorEnsemble(FusedStep):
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
            command_resolution_pa=member_column(
                configs, lambda c: c.pneumatics.command_resolution_pa),
            pressure_regulator_min_pa=member_column(
                configs, lambda c: c.pneumatics.pressure_regulator_min_pa),
            vacuum_regulator_min_pa=member_column(
                configs, lambda c: c.pneumatics.vacuum_regulator_min_pa),
            pressure_supply_pa=member_column(configs, lambda c: c.pneumatics.pressure_supply_pa),
            vacuum_supply_pa=member_column(configs, lambda c: c.pneumatics.vacuum_supply_pa))
        self._regulator_rate = np.broadcast_to(
            1.0 / member_column(configs, lambda c: c.pneumatics.regulator_time_constant_s),
            (members, channels)).copy()
        sensor = [config.sensor for config in configs]
        self._sensor_offset = member_column(sensor, lambda s: s.offset_m)
        self._sensor_gain = member_column(sensor, lambda s: s.gain)
        self._sensor_exponent = member_column(sensor, lambda s: s.exponent)
        self._sensor_ambient = member_column(sensor, lambda s: s.ambient_counts)
        self._sensor_noise = member_column(sensor, lambda s: s.noise_counts)
        self._sensor_noise_fraction = member_column(sensor, lambda s: s.noise_fraction)
        self._sensor_counts_max = member_column(sensor, lambda s: s.counts_max)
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
        drift = member_column(configs, lambda c: c.effects.sensor_drift_m_per_s)
        self._drift = drift if (drift != 0.0).any() else None
        fraction = member_column(configs, lambda c: c.effects.switch_transient_fraction)
        self._switch_fraction = fraction if (fraction > 0.0).any() else None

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
