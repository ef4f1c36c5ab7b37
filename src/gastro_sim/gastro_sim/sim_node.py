"""The `sim` node: the simulated rig on the wire, in place of the sensors and actuation nodes.

Thin shell over :class:`gastro_sim.simulator.Simulator`. Topics (relative, run in /gastro):

* subscribes ``<ch>/pressure_cmd``, ``<ch>/vacuum_cmd`` (FluidPressure, reliable); ``reference``
  (only to know, in lockstep, when the experiment can begin)
* publishes ``<ch>/displacement`` (Range, sensor QoS, metres, stamped at the measurement, the
  same fields as gastro_sensors), ``/clock``, ``sim/true_state`` (JointState: the channels'
  sensed RiSPAs first, then the unsensed RiSPAs as ``rispa<i>``; position m, velocity m/s,
  effort = the true pneumatic force N) and ``/diagnostics``; with a sample in the lumen
  ``sim/contact_force`` (JointState effort: its true push on each channel's sensed RiSPA, N);
  where the rig file gives a channel a ``force_sensor``, ``<ch>/contact_force``
  (WrenchStamped, as the sensors node publishes it: the true push read through the sensor's
  calibration and its ADS1115's 16-bit code, :mod:`gastro_sim.force_sensor`).

Modes (parameter ``mode``):

* ``realtime``: a timer on the node's own (wall) clock steps the plant by the elapsed time and
  publishes each measurement stamped now; commands are applied as they arrive. Like the rig.
* ``lockstep``: the simulator owns time. It publishes /clock = t_k, then every displacement
  stamped t_k, then waits until every channel's pressure_cmd AND vacuum_cmd stamped t_k arrived
  (or ``lockstep_timeout_s`` of wall time passed: counted and reported on /diagnostics, the held
  commands are used) and steps the plant to t_k+1. The first step waits up to
  ``lockstep_first_step_timeout_s`` instead: a controller that came up with the graph may still
  be discovering the sequencer (seconds under load), and waits for its first reference. A
  wall-clock (steady) timer is the watchdog; a node-clock timer would never fire on a clock that
  only this node moves. Before the first
  measurement it runs a warm-up: /clock advances one step per ``warmup_period_s`` of wall time,
  the plant waits at rest, until the command publishers and displacement subscribers exist and
  (``start_after_reference``) a reference arrived plus ``start_delay_s`` of sim time.

A run ends by itself after ``max_duration_s`` of simulated time (0 = never): the node exits 0.
Faults (``faults.*`` parameters) can be changed at run time; a bad value is refused with a
reason and the running faults stay.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import rclpy
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from gastro_actuation.safety import Verdict
from gastro_description.diagnostics import (
    FOOD_VOLUME_KEY,
    LOCKSTEP_TIMEOUTS_KEY,
    MISSING_KEY,
    SEED_KEY,
    Condition,
    Level,
    Status,
)
from gastro_ros.bursts import BurstSubscriptions
from gastro_ros.cdr import (
    CdrError,
    decode_fluid_pressure_ns,
    encode_clock,
    encode_joint_state,
    encode_range,
)
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.parameters import ParameterSpec, declare_parameters
from gastro_ros.qos import COMMAND_QOS, REFERENCE_QOS, SENSOR_QOS, STATE_QOS, publisher_events
from gastro_ros.spin import NodeStartupError, declare_rig, spin_node
from gastro_ros.stamps import ns_to_s, s_to_ns
from gastro_ros.topics import (
    contact_force_topic,
    displacement_topic,
    pressure_cmd_topic,
    vacuum_cmd_topic,
)
from gastro_sim.config import PLANTS, SimConfig, SimConfigError, load_sim_config
from gastro_sim.faults import REGULATOR_FAILURE_MODES, FaultError, Faults, parse_channel_list
from gastro_sim.force_sensor import measured_force_n
from gastro_sim.simulator import CommandError, Simulator

__all__ = ['MODES', 'PARAMETERS', 'SimNode', 'main']

MODES = ('realtime', 'lockstep')
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
#: wall time the lockstep loop keeps waiting for commands (and stepping) inside one callback
#: before the executor gets a turn (watchdog, diagnostics, parameters, the reference)
LOCKSTEP_LINGER_S = 0.02
_FAULT_LISTS = ('dropout', 'stuck', 'noise_burst', 'regulator_failure', 'leak')


_FAULTS = Faults()
#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('sim_file', '', "simulator parameter file (plant, pneumatics, sensor, food); "
                  "'' = the installed config/sim.yaml", read_only=True),
    ParameterSpec('plant', 'nominal', 'nominal (sim_file as it is) or rig_like '
                  '(config/rig_like.yaml over it)', choices=PLANTS, read_only=True),
    ParameterSpec('mode', 'lockstep', 'realtime (a wall-clock timer, like the rig) or lockstep '
                  '(the simulator owns time)', choices=MODES, read_only=True),
    ParameterSpec('seed', -1, "noise and plant-spread seed; -1: the file's", '>= -1', low=-1,
                  high=2 ** 62, read_only=True),
    ParameterSpec('food_volume_m3', -1.0, "food balloon volume (m^3, 4.0e-5 = 40 ml); negative: "
                  "the file's", read_only=True),
    ParameterSpec('step_s', -1.0, "step (s); negative: the file's", read_only=True),
    ParameterSpec('lockstep_timeout_s', 1.0, 'lockstep: wall time to wait for the commands of a '
                  'step (s)', '0.001 .. 3600', low=1e-3, high=3600.0, read_only=True),
    ParameterSpec('lockstep_first_step_timeout_s', 30.0, 'lockstep: wall time to wait for the '
                  "commands of the run's first step (s; the graph may still be discovering "
                  'itself)', '0.001 .. 3600', low=1e-3, high=3600.0, read_only=True),
    ParameterSpec('warmup_period_s', 0.005, 'lockstep warm-up: wall time between /clock steps '
                  'before the run starts (s)', '0.0001 .. 10', low=1e-4, high=10.0,
                  read_only=True),
    ParameterSpec('start_after_reference', True, 'lockstep: begin measuring only once a '
                  'reference arrived', read_only=True),
    ParameterSpec('start_delay_s', 0.1, 'lockstep: sim time between the first reference and the '
                  'first measurement (s)', '0 .. 3600', low=0.0, high=3600.0, read_only=True),
    ParameterSpec('min_displacement_subscribers', 1, 'lockstep: begin only when every '
                  'displacement topic has this many subscribers (2 = controller and recorder, '
                  'so a recording starts with the run)', '1 .. 100', low=1, high=100,
                  read_only=True),
    ParameterSpec('max_duration_s', 0.0, 'simulated seconds after which the node exits 0 (0 = '
                  'run until stopped)', '0 .. 1e9', low=0.0, high=1e9, read_only=True),
) + tuple(
    ParameterSpec(f'faults.{name}', '', f'channels with fault {name}, comma-separated')
    for name in _FAULT_LISTS) + (
    ParameterSpec('faults.noise_burst_counts', _FAULTS.noise_burst_counts,
                  'noise burst: extra read noise sd (counts)', '>= 0'),
    ParameterSpec('faults.regulator_failure_mode', _FAULTS.regulator_failure_mode,
                  'regulator failure: what the failed regulator does',
                  choices=REGULATOR_FAILURE_MODES),
    ParameterSpec('faults.leak_time_constant_s', _FAULTS.leak_time_constant_s,
                  'leak: chamber decay time constant to atmosphere (s)', '> 0'),
)


class SimNode(Node):
    """The simulated rig as a node (see the module docstring)."""

    def __init__(self, *, node_name: str = 'sim', **kwargs: object) -> None:
        super().__init__(node_name, **kwargs)
        self._rig = declare_rig(self)
        self._names = self._rig.channel_names
        values = declare_parameters(self, PARAMETERS)
        self._config = self._load_config(values)
        self._dt = self._config.step_s
        self._mode = str(values['mode'])
        self._timeout_s = float(values['lockstep_timeout_s'])
        self._first_step_timeout_s = float(values['lockstep_first_step_timeout_s'])
        self._max_duration_s = float(values['max_duration_s'])
        self._min_subscribers = int(values['min_displacement_subscribers'])
        try:
            self._initial_faults = self._faults_from({})
        except FaultError as exc:
            raise NodeStartupError(f'parameter faults.*: {exc}') from None
        self._reset_run_state()
        self._create_interfaces()
        if self._mode == 'realtime':
            self._start_realtime()
        else:
            self._start_lockstep(values)
        self._report()
        self.get_logger().info(
            f'simulated rig, {self._mode}, step {self._dt * 1e3:g} ms, seed {self._config.seed}, '
            f'food {self._config.food.volume_m3 * 1e6:g} ml, from {self._config.source}')

    def _load_config(self, values: dict[str, object]) -> SimConfig:
        """The sim file with the seed, food and step overrides, checked against the rig."""
        try:
            config = load_sim_config(str(values['sim_file']) or None,
                                     plant=str(values['plant']))
            if int(values['seed']) >= 0:
                config = config.with_seed(int(values['seed']))
            if float(values['food_volume_m3']) >= 0.0:
                config = config.with_food(float(values['food_volume_m3']))
            if float(values['step_s']) >= 0.0:
                config = config.with_step(float(values['step_s']))
            config.check_against(self._rig.lumen_volume_m3)
        except SimConfigError as exc:
            raise NodeStartupError(f'{exc} (parameters seed/food_volume_m3/step_s)') from None
        return config

    def _reset_run_state(self) -> None:
        """The run's clock, counters and the latest commands (nothing simulated yet)."""
        self._sim: Simulator | None = None
        self._t_start: float | None = None
        self._t = 0.0
        self._steps = 0
        self._timeouts = 0
        self._late_commands = 0
        self._refused_commands = 0
        self._interlock_steps = 0
        self._reference_seen_at: float | None = None
        self._done = False
        channels = len(self._names)
        self._pressure_cmd = np.zeros(channels)
        self._vacuum_cmd = np.zeros(channels)
        self._have_pressure = np.zeros(channels, dtype=bool)
        self._have_vacuum = np.zeros(channels, dtype=bool)
        self._wait_started = 0.0
        # gastro_actuation's motion check runs inside the simulator (as on the rig's actuation
        # node): its latch is reported here and released only by an explicit call.
        self._latched_reported: tuple[str, ...] | None = None

    def _create_interfaces(self) -> None:
        """/clock, displacements, the true state, the command bursts, services, diagnostics."""
        # rclcpp's ClockQoS: every TimeSource subscribes best effort, depth 1 (a newer tick
        # supersedes a lost one), and a reliable writer only adds acknowledgements to each step.
        self._clock_pub = self.create_publisher(ClockMsg, '/clock', CLOCK_QOS)
        self._range_pubs = [self.create_publisher(Range, displacement_topic(name), SENSOR_QOS,
                                                  event_callbacks=publisher_events(index))
                            for index, name in enumerate(self._names)]
        self._true_pub = self.create_publisher(JointState, 'sim/true_state', STATE_QOS)
        # a sample in the lumen: its true push on each channel's sensed RiSPA (effort, N), the
        # simulator's truth the contact figures are measured with (the controller is fed
        # <ch>/contact_force, measured or estimated, never this)
        self._contact_pub = (self.create_publisher(JointState, 'sim/contact_force', STATE_QOS)
                             if self._config.contact.sample != 'none' else None)
        # the rig file's force sensors, read as the sensors node reads them (in its place)
        self._force_sensors = [(j, channel.force_sensor, self.create_publisher(
            WrenchStamped, contact_force_topic(channel.name), SENSOR_QOS))
            for j, channel in enumerate(self._rig.channels) if channel.force_sensor is not None]
        self._range_templates = [self._range_template(name) for name in self._names]
        # 14 commands arrive per step: take them as one burst (see BurstSubscriptions), and in
        # lockstep wait for the rest of the step's commands right there.
        self._commands = BurstSubscriptions(
            self, awaiting=self._awaiting_commands, linger_s=LOCKSTEP_LINGER_S)
        for index, name in enumerate(self._names):
            self._commands.create(
                FluidPressure, pressure_cmd_topic(name),
                lambda data, j=index: self._on_command(j, data, pressure=True), COMMAND_QOS,
                channel_index=index, raw=True)
            self._commands.create(
                FluidPressure, vacuum_cmd_topic(name),
                lambda data, j=index: self._on_command(j, data, pressure=False), COMMAND_QOS,
                channel_index=index, raw=True)
        self.create_subscription(JointTrajectory, 'reference', self._on_reference, REFERENCE_QOS)
        self._diagnostics = DiagnosticsReporter(self)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_service(Trigger, '~/release_latch', self._on_release_latch)

    def _start_realtime(self) -> None:
        # The plant keeps its own time from 0 (float resolution stays fine); the messages
        # carry the node clock.
        self._start(0.0)
        now_s = ns_to_s(self.get_clock().now().nanoseconds)
        self._plant_wall_s = now_s
        self._advance_realtime(now_s)
        self._timer = self.create_timer(self._dt, self._on_realtime_tick)

    def _start_lockstep(self, values: dict[str, object]) -> None:
        # The watchdog and the warm-up tick on the steady clock: sim time is ours to move.
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        period = min(float(values['warmup_period_s']), self._timeout_s / 4.0)
        self._timer = self.create_timer(period, self._on_watchdog, clock=self._steady)
        self._start_after_reference = bool(values['start_after_reference'])
        self._start_delay_s = float(values['start_delay_s'])
        self._publish_clock(self._t)

    # -- parameters -------------------------------------------------------------------------

    def _value(self, name: str) -> object:
        return self.get_parameter(name).value

    def _faults_from(self, changes: dict[str, object]) -> Faults:
        def pick(name: str) -> object:
            key = f'faults.{name}'
            return changes[key] if key in changes else self._value(key)
        try:
            faults = Faults(
                **{name: parse_channel_list(str(pick(name))) for name in _FAULT_LISTS},
                noise_burst_counts=float(pick('noise_burst_counts')),
                regulator_failure_mode=str(pick('regulator_failure_mode')),
                leak_time_constant_s=float(pick('leak_time_constant_s')))
        except (TypeError, ValueError) as exc:
            raise FaultError(str(exc)) from None
        return faults.validate(self._names)

    def _on_set_parameters(self, parameters: Sequence[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in parameters if p.name.startswith('faults.')}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            faults = self._faults_from(changes)
        except FaultError as exc:
            return SetParametersResult(successful=False, reason=f'faults: {exc}')
        if self._sim is not None:
            self._sim.set_faults(faults)
        else:
            self._initial_faults = faults
        self.get_logger().warning(f'faults now: {_describe_faults(faults)}')
        self._report(faults)
        return SetParametersResult(successful=True)

    # -- start ------------------------------------------------------------------------------

    def _start(self, t_s: float) -> None:
        self._t_start = t_s
        self._t = t_s
        self._sim = Simulator(self._rig, self._config, faults=self._initial_faults, t0_s=t_s)

    def _graph_ready(self) -> bool:
        subscribed = all(self.count_subscribers(pub.topic_name) >= self._min_subscribers
                         for pub in self._range_pubs)
        commanding = all(
            self.count_publishers(topic(name)) > 0
            for name in self._names for topic in (pressure_cmd_topic, vacuum_cmd_topic))
        return subscribed and commanding

    def _on_reference(self, message: JointTrajectory) -> None:
        if self._reference_seen_at is None:
            self._reference_seen_at = self._t

    # -- commands ---------------------------------------------------------------------------

    def _on_command(self, index: int, data: bytes, *, pressure: bool) -> None:
        # Serialized bytes (raw subscription): this runs 14 times per lockstep step.
        name = self._names[index]
        try:
            stamp_ns, value = decode_fluid_pressure_ns(data)
        except CdrError as exc:
            self._refused_commands += 1
            self.get_logger().warning(f'{name}: refused a malformed command ({exc})',
                                      throttle_duration_sec=1.0)
            return
        # The value goes to the simulated rig's safety core as it is: it refuses NaN, inf,
        # wrong signs and contradictions as the actuation node does (counted, reported).
        if pressure:
            self._pressure_cmd[index] = value
        else:
            self._vacuum_cmd[index] = value
        if self._mode == 'realtime' and self._sim is not None and not self._done:
            # Like the actuation node: each message to the core as it arrives, with its stamp
            # (the core pairs the two lines by stamp); the core ticks with the plant's step.
            safety = self._sim.safety
            submit = safety.submit_pressure if pressure else safety.submit_vacuum
            verdict = submit(name, self._sim.t_s, ns_to_s(stamp_ns), value)
            if verdict.verdict is Verdict.REFUSED and not safety.emergency_stopped:
                self._refused_commands += 1
                self.get_logger().warning(f'{name}: refused: {verdict.reason}',
                                          throttle_duration_sec=1.0)
        if self._mode != 'lockstep' or self._sim is None or self._done:
            return
        step_ns = s_to_ns(self._t)
        if stamp_ns != step_ns:
            if stamp_ns < step_ns:
                self._late_commands += 1
            return
        (self._have_pressure if pressure else self._have_vacuum)[index] = True
        if self._have_pressure.all() and self._have_vacuum.all():
            self._lockstep_step()

    def _awaiting_commands(self) -> bool:
        return self._mode == 'lockstep' and self._sim is not None and not self._done

    def _apply_commands(self) -> None:
        assert self._sim is not None
        if self._mode == 'realtime':
            # Each command went to the safety core as it arrived; the core ticks with the
            # plant (advance): when none arrive (a cut cable, a dead controller) its watchdog
            # vents the simulated channels as the actuation node's vents the rig's.
            self._report_motion_latch()
            return
        try:
            report = self._sim.command(self._t, self._pressure_cmd, self._vacuum_cmd)
        except CommandError as exc:  # cannot happen (the shapes are the rig's); say so loudly
            self.get_logger().error(f'commands refused: {exc}')
            return
        if report.refused.any():
            self._refused_commands += int(report.refused.sum())
            first = int(np.flatnonzero(report.refused)[0])
            names = [name for name, refused in zip(self._names, report.refused) if refused]
            self.get_logger().warning(
                f'{", ".join(names)}: refused: {report.refusal_reasons[first]}; keeping the '
                'last commands', throttle_duration_sec=1.0)
        self._interlock_steps += int(report.interlocked.any())
        self._report_motion_latch()

    def _report_motion_latch(self) -> None:
        if self._sim is None:
            return
        check = self._sim.motion_check
        latched = tuple(name for name, flag in zip(self._names, check.latched[0]) if flag)
        if latched == self._latched_reported:
            return
        self._latched_reported = latched
        if latched:
            # stable message; each latched channel's reason (with its figures) is its value
            reasons = [(name, check.reason((0, self._names.index(name)))) for name in latched]
            self._diagnostics.set(Status.SIM_MOTION_CHECK, Level.ERROR,
                                  'vented and latched (release: ~/release_latch)',
                                  [('latched', ' '.join(latched)), *reasons],
                                  condition=Condition.HEALTH, publish_now=True)
        else:
            self._diagnostics.set(Status.SIM_MOTION_CHECK, Level.OK, 'no channel latched',
                                  [('latched', 'none')], publish_now=True)

    def _on_release_latch(self, request: Trigger.Request,
                          response: Trigger.Response) -> Trigger.Response:
        if self._sim is None:
            response.success, response.message = True, 'nothing was latched'
            return response
        released = [name for name, flag in zip(self._names, self._sim.safety.release_latches()[0])
                    if flag]
        response.success = True
        response.message = (f'motion latch released on {", ".join(released)}' if released
                            else 'nothing was latched')
        self._report_motion_latch()
        return response

    # -- lockstep ---------------------------------------------------------------------------

    def _on_watchdog(self) -> None:
        if self._done:
            return
        if self._sim is None:
            self._warmup_tick()
            return
        waited = self._steady_s() - self._wait_started
        if waited > (self._timeout_s if self._steps else self._first_step_timeout_s):
            self._timeouts += 1
            missing = [name for name, p, v in zip(self._names, self._have_pressure,
                                                  self._have_vacuum) if not (p and v)]
            self._diagnostics.set(
                Status.SIM_LOCKSTEP, Level.WARN, 'timeout waiting for the commands of a step',
                [(LOCKSTEP_TIMEOUTS_KEY, self._timeouts), ('t_s', f'{self._t:.3f}'),
                 (MISSING_KEY, ' '.join(missing))], condition=Condition.WAITING)
            self._lockstep_step()

    def _steady_s(self) -> float:
        return ns_to_s(self._steady.now().nanoseconds)

    def _warmup_tick(self) -> None:
        ready = self._graph_ready()
        if self._start_after_reference:
            ready = ready and self._reference_seen_at is not None and (
                self._t - self._reference_seen_at >= self._start_delay_s - 1e-9)
        if ready:
            self._start(self._t)
            self.get_logger().info(f'lockstep run starts at t={self._t:.3f} s')
            self._publish_step()
            return
        self._t = self._t + self._dt
        self._publish_clock(self._t)

    def _lockstep_step(self) -> None:
        assert self._sim is not None
        self._apply_commands()
        self._sim.advance(self._t, self._dt)
        self._t = self._sim.t_s
        self._steps += 1
        if self._finished():
            return
        self._publish_step()

    def _publish_step(self) -> None:
        self._have_pressure[:] = False
        self._have_vacuum[:] = False
        self._publish_clock(self._t)
        self._publish_measurements(self._t)
        self._wait_started = self._steady_s()
        if self._steps % 200 == 0:
            self._report()

    # -- realtime ---------------------------------------------------------------------------

    def _on_realtime_tick(self) -> None:
        if self._done or self._sim is None:
            return
        now_s = ns_to_s(self.get_clock().now().nanoseconds)
        # The state for this tick was integrated during the previous one: the measurement
        # leaves at the tick, not one plant step (~1 ms of CPU) after it, as a sensor's would.
        self._publish_measurements(now_s)
        self._publish_clock(now_s)
        if self._steps % 200 == 0:
            self._report()
        # Commands act from now on (zero-order hold, causal): the plant integrates up to the
        # next tick with what has arrived by this one.
        self._apply_commands()
        self._advance_realtime(now_s)
        self._finished()

    def _advance_realtime(self, now_s: float) -> None:
        """Integrate the plant up to the next tick (``now_s`` + one step) on the wall clock.

        A late tick makes a longer step, bounded to 5 steps so that a stall does not become one
        huge step; the plant then catches up with the wall clock over the following ticks.
        """
        assert self._sim is not None
        dt = min(max(now_s + self._dt - self._plant_wall_s, 0.2 * self._dt), 5.0 * self._dt)
        self._sim.advance(self._t, dt)
        self._t = self._sim.t_s
        self._plant_wall_s += dt
        self._steps += 1

    # -- outputs ----------------------------------------------------------------------------

    def _finished(self) -> bool:
        if (self._max_duration_s > 0.0 and self._t_start is not None
                and self._t - self._t_start >= self._max_duration_s - 1e-9):
            self._done = True
            self._report()
            self.get_logger().info(
                f'run complete: {self._t - self._t_start:.3f} s simulated, {self._steps} steps, '
                f'{self._timeouts} timeouts')
            rclpy.try_shutdown(context=self.context)
            return True
        return False

    def _publish_clock(self, t_s: float) -> None:
        self._clock_pub.publish(encode_clock(_stamp_ns(t_s)))

    def _range_template(self, name: str) -> dict[str, object]:
        return {'frame_id': f'{name}_proximity', 'radiation_type': Range.INFRARED,
                'field_of_view': self._rig.hardware.vcnl4040.field_of_view_rad,
                'min_range': self._rig.course.min_m, 'max_range': self._rig.course.max_m}

    def _publish_measurements(self, stamp_s: float) -> None:
        assert self._sim is not None
        measurement = self._sim.measure()
        stamp_ns = _stamp_ns(stamp_s)
        truth = self._sim.true_state()
        sensed = [c.sensed_rispa - 1 for c in self._rig.channels]
        # the force sensors before the displacements: a controller that ticks on a measurement
        # set has its step's force then (the sensors node's sweep reads both alike)
        if self._force_sensors:
            stamp = WrenchStamped().header.stamp
            stamp.sec, stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
            for j, sensor, publisher in self._force_sensors:
                message = WrenchStamped()
                message.header.stamp = stamp
                message.header.frame_id = f'{self._names[j]}_force'
                message.wrench.force.x = measured_force_n(
                    sensor, float(truth.contact_force_n[sensed[j]]))
                publisher.publish(message)
        # Serialized here (see gastro_ros.cdr): 8 messages per lockstep step.
        for j, publisher in enumerate(self._range_pubs):
            if not measurement.available[j]:
                continue
            publisher.publish(encode_range(
                stamp_ns, range_m=float(measurement.position_m[j]), **self._range_templates[j]))
        others = [i for i in range(len(truth.position_m)) if i not in sensed]
        order = sensed + others
        self._true_pub.publish(encode_joint_state(
            stamp_ns, '', list(self._names) + [f'rispa{i + 1}' for i in others],
            truth.position_m[order], truth.velocity_m_s[order], truth.pneumatic_force_n[order]))
        if self._contact_pub is not None:
            force = truth.contact_force_n[sensed]
            self._contact_pub.publish(encode_joint_state(
                stamp_ns, '', list(self._names), np.zeros(len(sensed)), np.zeros(len(sensed)),
                force))

    def _report(self, faults: Faults | None = None) -> None:
        faults = faults or (self._sim.faults if self._sim is not None else self._initial_faults)
        level = Level.OK
        message = 'running' if self._sim is not None else 'warming up (waiting for the graph)'
        if self._done:
            message = 'run complete'
        if faults.active:
            level, message = Level.WARN, f'{message} with faults (faults)'
        self._diagnostics.set(Status.SIM, level, message, [
            ('faults', _describe_faults(faults)),
            ('mode', self._mode), ('t_s', f'{self._t:.6f}'),
            ('t_start_s', '' if self._t_start is None else f'{self._t_start:.9f}'),
            ('steps', self._steps), ('lockstep_timeouts', self._timeouts),
            ('late_commands', self._late_commands), ('refused_commands', self._refused_commands),
            ('interlock_steps', self._interlock_steps),
            (SEED_KEY, self._config.seed), (FOOD_VOLUME_KEY, self._config.food.volume_m3)],
            publish_now=True)


def _describe_faults(faults: Faults) -> str:
    parts = [f'{name}={",".join(sorted(getattr(faults, name)))}' for name in _FAULT_LISTS
             if getattr(faults, name)]
    return ' '.join(parts) or 'none'


def _stamp_ns(seconds: float) -> int:
    """Float seconds as integer stamp nanoseconds, rounded as ``seconds_to_stamp`` does."""
    return s_to_ns(seconds)


def main(args: list[str] | None = None) -> int:
    """``ros2 run gastro_sim sim``."""
    return spin_node(SimNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
