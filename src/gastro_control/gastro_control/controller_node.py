"""The ``controller`` node: measurements + reference in, pressure / vacuum commands out.

Thin shell over :class:`gastro_control.controllers.Controller`. Topics (relative, the graph
runs in ``/gastro``): subscribes ``<ch>/displacement`` (sensor_msgs/Range, sensor QoS) and
``<ch>/contact_force`` (geometry_msgs/WrenchStamped, ``wrench.force.x`` N outward, measured or
estimated: what the admittance laws yield to; one older than ``measurement_max_age_s`` counts
as none) for every channel and ``reference`` (trajectory_msgs/JointTrajectory); publishes
``<ch>/pressure_cmd`` and ``<ch>/vacuum_cmd`` (sensor_msgs/FluidPressure, Pa; header.stamp = the
stamp of the measurement the command answers), ``control/state`` (sensor_msgs/JointState:
position = measured m, velocity = estimate m/s, effort = commanded force N) and
``/diagnostics``.

Parameters: :data:`PARAMETERS`, the node's own (``controller`` switchable at run time and
bumpless, ``trigger``: ``timer`` ticks at ``rate_hz`` on the node clock with the latest
measurements, ``measurements`` ticks as soon as every live channel has a measurement with one new
stamp, for the lockstep simulator; until the first reference arrives, that tick waits for it as
it waits for a measurement) and every field of
:class:`gastro_control.config.ControllerConfig` under its own name, declared from the field. A
bad value at start stops the node with one line naming the file and key (or ``-p``) it came
from; at run time it is refused with the reason and the running state is kept.

A channel whose measurement is missing, refused at the door (:mod:`gastro_control.readings`:
non-finite, outside the sensor's valid range or the course, stamped in the future) or older
than ``measurement_max_age_s`` commands 0 Pa / 0 Pa, /diagnostics says why (a refusal with its
count and last reason), the other channels go on, and it recovers by itself with the next good
measurement; a refused reading never becomes the channel's measurement or stamp. The
reference is evaluated at each measurement's stamp from the preview points (quintic Hermite,
:mod:`gastro_control.reference`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from gastro_control.adaptation import GainAdaptation, scaled_config
from gastro_control.config import (
    ControllerConfig,
    ControllerConfigError,
    option_choices,
    option_descriptions,
)
from gastro_control.controllers import CONTROLLER_NAMES, Controller
from gastro_control.health import FAULT_TEXT, REACTIONS, ChannelHealth, HealthMonitor
from gastro_control.law_admittance import feed_contact_force
from gastro_control.readings import ReadingDoor, ReadingLimits
from gastro_control.reference import ReferenceError, ReferencePreview
from gastro_description.diagnostics import (
    AGE_S_KEY,
    DETAIL_KEY,
    PUBLISH_PERIOD_S,
    Condition,
    Level,
    Status,
    controller_channel,
    controller_health,
)
from gastro_description.signals import ChannelCommands, ReferenceSample
from gastro_ros.bursts import BurstSubscriptions
from gastro_ros.cdr import (
    CdrError,
    decode_range_reading_ns,
    encode_fluid_pressure,
    encode_joint_state,
)
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.parameters import ParameterSpec, ParameterValueError, declare_parameters
from gastro_ros.qos import COMMAND_QOS, REFERENCE_QOS, SENSOR_QOS, STATE_QOS, publisher_events
from gastro_ros.spin import declare_rig, spin_node
from gastro_ros.stamps import ns_to_s, stamp_to_seconds
from gastro_ros.topics import (
    contact_force_topic,
    displacement_topic,
    pressure_cmd_topic,
    vacuum_cmd_topic,
)

__all__ = ['PARAMETERS', 'TRIGGERS', 'ControllerNode', 'main']

TRIGGERS = ('timer', 'measurements')
#: wall time a controller ticking on measurements keeps waiting for (and ticking on) them inside
#: one callback before the executor gets a turn (reference, /clock, timers, parameters)
MEASUREMENT_LINGER_S = 0.02
_DEFAULTS = ControllerConfig()
#: the node's own parameters; then one per ControllerConfig field, declared from the field
_NODE_PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('controller', 'fh_sdre', 'active controller (switchable at run time, '
                  'bumpless)', choices=CONTROLLER_NAMES),
    ParameterSpec('trigger', 'timer', 'timer (tick at rate_hz) or measurements (lockstep: tick '
                  'when all channels arrived)', choices=TRIGGERS),
    ParameterSpec('health_reaction', 'hold', 'what a health flag does: report only, hold the '
                  'channel at 0/0, stop every channel; setting it clears the latched flags',
                  choices=REACTIONS),
    ParameterSpec('rate_hz', 200.0, 'control rate in timer mode (Hz)', '0.1 .. 5000', low=0.1,
                  high=5000.0),
    ParameterSpec('measurement_max_age_s', 0.0, 'a measurement older than this makes its '
                  "channel stale (s); 0 = the rig's limits.measurement_max_age_s", '0 .. 10',
                  low=0.0, high=10.0),
)
#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = _NODE_PARAMETERS + tuple(
    ParameterSpec(name, getattr(_DEFAULTS, name), description, choices=option_choices(name))
    for name, description in option_descriptions().items())


class ControllerNode(Node):
    """Maps parameters, messages and timers onto the controller core."""

    def __init__(self, *, node_name: str = 'controller') -> None:
        super().__init__(node_name)
        self.rig = declare_rig(self)
        self.channel_names = self.rig.channel_names
        self._read_parameters()
        self.controller = Controller(self.rig, self._config, active=self._active_at_start)
        # health monitor (gastro_control.health): dangers latch until ~/reset_health (or a new
        # health_reaction) clears them; notices are reported while they last
        self.health = HealthMonitor(self.rig, reaction=self._reaction_at_start)
        if self.health.calibration_note:
            self.get_logger().warning(self.health.calibration_note)
        self._reported_findings: tuple[ChannelHealth, ...] = ()
        # a model-mismatch or chatter notice lowers the laws' gains (gastro_control.adaptation)
        self.adaptation = GainAdaptation()
        self.create_service(Trigger, '~/reset_health', self._on_reset_health)
        # every displacement is checked before it is used (refused ones never become state)
        self.door = ReadingDoor(self.channel_names, ReadingLimits.from_rig(self.rig))
        self._reset_inputs()
        self.diagnostics = DiagnosticsReporter(self)
        self._create_publishers()
        self._create_subscriptions()
        self._timer = None
        self._apply_trigger()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._report_controller()
        self.diagnostics.set(Status.CONTROLLER_REFERENCE, Level.WARN, 'no reference yet',
                             condition=Condition.WAITING)
        self._report_health()

    def _read_parameters(self) -> None:
        """Declare every parameter and read the start values (a bad one stops the node)."""
        values = declare_parameters(self, PARAMETERS)
        self._config = self._read_config(values)
        self._active_at_start = str(values['controller'])
        self._trigger = str(values['trigger'])
        self._reaction_at_start = str(values['health_reaction'])
        self._rate_hz = float(values['rate_hz'])
        self._max_age_s = self._effective_max_age(float(values['measurement_max_age_s']))

    def _effective_max_age(self, value_s: float) -> float:
        # 0: the rig's limit (the value lives in rig.yaml only)
        return value_s if value_s > 0.0 else self.rig.limits.measurement_max_age_s

    def _reset_inputs(self) -> None:
        """The latest measurement per channel, the reference and the tick bookkeeping."""
        count = len(self.channel_names)
        # float seconds for ages and the reference; the exact stamps (ns and message) for the
        # lockstep and for the commands' header (float seconds lose ~0.2 us at epoch times).
        self._stamps = np.full(count, np.nan)
        self._stamp_ns: list[int | None] = [None] * count
        self._values = np.full(count, np.nan)
        # the stamp of each channel's last refused reading (lockstep: refused, not awaited)
        self._refused_stamp_ns: list[int | None] = [None] * count
        self._first_stamp_ns: int | None = None
        self._last_tick_s: float | None = None
        self._last_lockstep_ns: int | None = None
        # a lockstep step whose measurements are all here, waiting for the first reference
        self._step_awaiting_reference_ns: int | None = None
        self._reference_heard = False
        self._preview: ReferencePreview | None = None
        self._channel_status: list[tuple[int, str, str]] = [(-1, '', '')] * count
        self._channel_values_t: float | None = None
        # the latest contact force per channel (N) and its stamp (s), for the admittance laws
        self._contact_force_n = np.full(count, np.nan)
        self._contact_stamps_s = np.full(count, np.nan)

    def _create_publishers(self) -> None:
        """Per channel pressure_cmd and vacuum_cmd, and control/state."""
        self._pressure_pubs = [
            self.create_publisher(FluidPressure, pressure_cmd_topic(name), COMMAND_QOS,
                                  event_callbacks=publisher_events(index))
            for index, name in enumerate(self.channel_names)]
        self._vacuum_pubs = [
            self.create_publisher(FluidPressure, vacuum_cmd_topic(name), COMMAND_QOS,
                                  event_callbacks=publisher_events(index))
            for index, name in enumerate(self.channel_names)]
        self._state_pub = self.create_publisher(JointState, 'control/state', STATE_QOS)

    def _create_subscriptions(self) -> None:
        """Per channel displacement (one burst per sweep), and the reference."""
        # A sweep (or a lockstep step) delivers 7 displacements at once: take them as one burst,
        # and when ticking on measurements wait for the next ones right there.
        self._measurements = BurstSubscriptions(
            self, awaiting=self._awaiting_measurements, linger_s=MEASUREMENT_LINGER_S)
        for index, name in enumerate(self.channel_names):
            self._measurements.create(
                Range, displacement_topic(name),
                lambda data, index=index: self._on_displacement(index, data), SENSOR_QOS,
                channel_index=index, raw=True)
        self.create_subscription(JointTrajectory, 'reference', self._on_reference, REFERENCE_QOS)
        for index, name in enumerate(self.channel_names):
            self.create_subscription(
                WrenchStamped, contact_force_topic(name),
                lambda msg, index=index: self._on_contact_force(index, msg), SENSOR_QOS)

    # -- parameters ---------------------------------------------------------------------------
    def _read_config(self, values: dict[str, object]) -> ControllerConfig:
        try:
            return ControllerConfig().with_changes(**{name: values[name]
                                                      for name in ControllerConfig.field_names()})
        except ControllerConfigError as exc:
            # names the file and key (or -p) the value came from, as a type error does
            raise ParameterValueError(exc.field, exc.problem,
                                      node_fqn=self.get_fully_qualified_name()) from None

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        # Check everything first, then apply: a refused set changes nothing.
        try:
            changes = self._checked_changes(parameters)
        except _Refusal as refusal:
            return SetParametersResult(successful=False, reason=str(refusal))
        self._apply_changes(changes)
        return SetParametersResult(successful=True)

    def _checked_changes(self, parameters: list[Parameter]) -> _Changes:
        """The requested changes, validated; :class:`_Refusal` names the first bad one."""
        changes = _Changes(config=self._config)
        options: dict[str, object] = {}
        config_names = set(ControllerConfig.field_names())
        for parameter in parameters:
            name, value = parameter.name, parameter.value
            if name == 'rig_file':
                raise _Refusal('rig_file is read at start only')
            if name in _SPECS and _SPECS[name].problem(value):
                raise _Refusal(f'{name}: {_SPECS[name].problem(value)}')
            if name == 'controller':
                changes.controller = str(value)
            elif name == 'trigger':
                changes.trigger = str(value)
            elif name == 'health_reaction':
                changes.health_reaction = str(value)
            elif name == 'rate_hz':
                changes.rate_hz = float(value)
            elif name == 'measurement_max_age_s':
                changes.max_age_s = self._effective_max_age(float(value))
            elif name in config_names:
                options[name] = value
        if options:
            try:
                changes.config = self._config.with_changes(**options)
            except ControllerConfigError as exc:
                raise _Refusal(_reason(exc.field, exc.problem, options.get(exc.field))) from None
            changes.option_names = tuple(sorted(options))
        return changes

    def _apply_changes(self, changes: _Changes) -> None:
        if changes.config != self._config:
            self._config = changes.config
            self.controller.reconfigure(scaled_config(changes.config, self.adaptation.scale))
            self.get_logger().info(f'controller options changed: {list(changes.option_names)}')
        if changes.controller is not None and changes.controller != self.controller.active:
            self.controller.switch(changes.controller)
            self.get_logger().info(f'switching to {changes.controller} (bumpless)')
        if changes.max_age_s is not None:
            self._max_age_s = changes.max_age_s
        if changes.health_reaction is not None:
            self.health.set_reaction(changes.health_reaction)
            self.health.reset()
            self._report_health()
        if changes.trigger is not None or changes.rate_hz is not None:
            self._trigger = changes.trigger or self._trigger
            self._rate_hz = changes.rate_hz or self._rate_hz
            self._apply_trigger()
        self._report_controller()

    def _apply_trigger(self) -> None:
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
        if self._trigger == 'timer':
            self._timer = self.create_timer(1.0 / self._rate_hz, self._on_timer)

    def _report_controller(self) -> None:
        self.diagnostics.set(Status.CONTROLLER, Level.OK,
                             f'{self.controller.active} ({self._trigger})', [
                                 ('controller', self.controller.active),
                                 ('profile', self._config.profile),
                                 ('u_unit', self._config.u_unit),
                                 ('trigger', self._trigger), ('rate_hz', self._rate_hz),
                                 ('measurement_max_age_s', self._max_age_s)])

    # -- inputs -------------------------------------------------------------------------------
    def _report_health(self) -> None:
        held = self.health.held()
        findings = tuple(self.health.findings())
        self._reported_findings = findings
        noise_mm = self.health.noise_sd_m * 1e3
        for index, name in enumerate(self.channel_names):
            verdict = findings[index]
            if verdict.danger:
                level = Level.ERROR
            elif verdict.fault:
                level = Level.WARN
            else:
                level = Level.OK
            # stable: the finding's name, whether it holds the channel and what to do about it
            # (the console shows this text); the figures at detection are the detail
            to_clear = verdict.clear_text
            if verdict.danger:
                to_clear += (' (service ~/reset_health of this node, or "reset health" in the '
                             'console)')
            text = (FAULT_TEXT[verdict.fault] if verdict.fault else 'ok') + (
                ' (channel held at 0 Pa / 0 Pa)' if held[index] else '') + (
                f': {verdict.clear_text}' if verdict.fault else '')
            self.diagnostics.set(controller_health(name), level, text, [
                ('fault', verdict.fault or 'none'),
                ('kind', 'danger' if verdict.danger else ('notice' if verdict.fault else 'none')),
                ('reaction', self.health.reaction),
                ('since_s', f'{verdict.since_s:.9f}'), (DETAIL_KEY, verdict.detail),
                ('to_clear', to_clear),
                ('noise_sd_mm', f'{noise_mm[index]:.4f}'),
                ('noise_source', 'rig file (identify)' if self.health.noise_measured[index]
                 else 'measured on line (the rig file has none)'),
                ('gain_scale', f'{self.adaptation.scale:.3f}'),
                ('adapted_because', self.adaptation.reason or 'none')],
                condition=Condition.HEALTH if verdict.fault else None)

    def _on_reset_health(self, _request: Trigger.Request,
                         response: Trigger.Response) -> Trigger.Response:
        cleared = self.health.reset()
        self._report_health()
        response.success = True
        response.message = (f'cleared {", ".join(cleared)}' if cleared
                            else 'no channel was held')
        self.get_logger().info(f'health reset: {response.message}')
        return response

    def _now_s(self) -> float:
        return ns_to_s(self.get_clock().now().nanoseconds)

    def _on_displacement(self, index: int, data: bytes) -> None:
        # Serialized bytes (raw subscription, see gastro_ros.cdr): 7 per tick.
        try:
            stamp_ns, value, min_range, max_range = decode_range_reading_ns(data)
        except CdrError as exc:
            self.get_logger().warning(
                f'{self.channel_names[index]}: malformed displacement ignored ({exc})',
                throttle_duration_sec=1.0)
            return
        refusal = self.door.check(index, now_s=self._now_s(), stamp_s=ns_to_s(stamp_ns),
                                  value_m=value, min_range_m=min_range, max_range_m=max_range)
        if refusal is not None:
            self.get_logger().warning(f'{self.channel_names[index]}: displacement refused: '
                                      f'{refusal.reason}', throttle_duration_sec=1.0)
            if refusal.kind != 'future':
                # a lockstep step's reading, refused: that step need not wait for it
                self._refused_stamp_ns[index] = stamp_ns
                if self._trigger == 'measurements':
                    self._try_lockstep_tick(stamp_ns)
            return
        self._stamps[index] = ns_to_s(stamp_ns)  # as stamp_to_seconds rounds it
        self._stamp_ns[index] = stamp_ns
        self._values[index] = value
        if self._first_stamp_ns is None:
            self._first_stamp_ns = stamp_ns
        if self._trigger == 'measurements':
            self._try_lockstep_tick(stamp_ns)

    def _on_contact_force(self, index: int, msg: WrenchStamped) -> None:
        force = float(msg.wrench.force.x)
        # a NaN (an estimate that has none) is kept as none known
        self._contact_force_n[index] = force if np.isfinite(force) else np.nan
        self._contact_stamps_s[index] = stamp_to_seconds(msg.header.stamp)

    def _on_reference(self, msg: JointTrajectory) -> None:
        self._reference_heard = True
        try:
            preview = ReferencePreview.from_points(
                stamp_s=stamp_to_seconds(msg.header.stamp), joint_names=list(msg.joint_names),
                channel_names=self.channel_names,
                offsets_s=[stamp_to_seconds(p.time_from_start) for p in msg.points],
                positions=[list(p.positions) for p in msg.points],
                velocities=[list(p.velocities) for p in msg.points],
                accelerations=[list(p.accelerations) for p in msg.points])
        except ReferenceError as exc:
            self.diagnostics.set(Status.CONTROLLER_REFERENCE, Level.WARN,
                                 'reference refused, keeping the previous one',
                                 [(DETAIL_KEY, str(exc))], condition=Condition.REFUSED)
            self._release_step_awaiting_reference()
            return
        self._preview = preview
        self.diagnostics.set(Status.CONTROLLER_REFERENCE, Level.OK, 'reference received', [
            ('points', len(preview.times_s)),
            ('ahead_s', f'{preview.end_s - preview.times_s[0]:.3f}')])
        self._release_step_awaiting_reference()

    def _release_step_awaiting_reference(self) -> None:
        waiting, self._step_awaiting_reference_ns = self._step_awaiting_reference_ns, None
        if waiting is not None and self._trigger == 'measurements':
            self._try_lockstep_tick(waiting)

    # -- ticks --------------------------------------------------------------------------------
    def _on_timer(self) -> None:
        now = self._now_s()
        age = now - self._stamps
        reasons = []
        for index in range(len(self.channel_names)):
            if self.door.refused_now[index]:
                reasons.append(_READING_REFUSED)
            elif not np.isfinite(self._stamps[index]):
                reasons.append(_NO_MEASUREMENT)
            elif age[index] > self._max_age_s:
                reasons.append(_MEASUREMENT_STALE)
            else:
                reasons.append('')
        self._tick(now, reasons, self.get_clock().now().nanoseconds, ages_s=age)

    def _awaiting_measurements(self) -> bool:
        return self._trigger == 'measurements'

    def _try_lockstep_tick(self, stamp_ns: int) -> None:
        if self._last_lockstep_ns is not None and stamp_ns <= self._last_lockstep_ns:
            return
        max_age_ns = self._max_age_s * 1e9
        reasons = []
        ages_s = np.zeros(len(self.channel_names))
        for index in range(len(self.channel_names)):
            seen = self._stamp_ns[index]
            if seen == stamp_ns:
                reasons.append('')
                continue
            if self._refused_stamp_ns[index] == stamp_ns:
                reasons.append(_READING_REFUSED)
                continue
            # A channel counts as missing (instead of awaited) once it is older than the age
            # limit, so a dead channel does not stall the lockstep of the others.
            first = self._first_stamp_ns if self._first_stamp_ns is not None else stamp_ns
            if seen is None and stamp_ns - first > max_age_ns:
                reasons.append(_NO_MEASUREMENT)
            elif seen is not None and stamp_ns - seen > max_age_ns:
                reasons.append(_MEASUREMENT_STALE)      # behind the others by age_s
                ages_s[index] = (stamp_ns - seen) * 1e-9
            else:
                return
        if not self._reference_heard:
            # The simulator starts once it has a reference; this node can discover the sequencer
            # later than the simulator did (seconds, under load). Ticking now would begin the
            # run with zeroed commands, so the step waits for the first reference (reliable, and
            # the sequencer sends its latest to each new subscriber) as it waits for a
            # measurement. One that is heard and refused releases it: the step then runs zeroed,
            # saying why. Without any reference the simulator's step timeout moves the run on.
            if self._step_awaiting_reference_ns is None:
                self.diagnostics.set(Status.CONTROLLER_REFERENCE, Level.WARN,
                                     'waiting for the first reference (a lockstep step waits '
                                     'for it)', [], condition=Condition.WAITING)
            self._step_awaiting_reference_ns = stamp_ns
            return
        self._last_lockstep_ns = stamp_ns
        self._tick(stamp_ns * 1e-9, reasons, stamp_ns, ages_s=ages_s)

    def _tick(self, t_s: float, reasons: list[str], tick_stamp_ns: int, *,
              ages_s: np.ndarray) -> None:
        count = len(self.channel_names)
        live = np.array([not reason for reason in reasons])
        measured = np.where(live, self._values, np.nan)
        sample_times = np.where(live, self._stamps, np.nan)
        if self._preview is None:
            reasons = [reason or _NO_REFERENCE for reason in reasons]
            live[:] = False
            reference_times = np.full(count, t_s)
        else:
            reference_times = np.where(live, sample_times, t_s)
        preview = self._preview
        if preview is None:
            nan = np.full(count, np.nan)
            reference = ReferenceSample(t_s, nan, nan.copy(), nan.copy())
            exhausted = np.zeros(count, dtype=bool)
        else:
            reference, exhausted = preview.sample(reference_times)
        measured = np.where(live, measured, np.nan)
        dt = 0.0 if self._last_tick_s is None else max(0.0, t_s - self._last_tick_s)
        self._last_tick_s = t_s
        fresh = t_s - self._contact_stamps_s <= self._max_age_s
        feed_contact_force(self.controller, np.where(fresh, self._contact_force_n, np.nan))
        commands = self.health.gate(self.controller.update(t_s, dt, measured, reference,
                                                           sample_times_s=sample_times))
        raised = self.health.observe(t_s, measured, commands.pressure_cmd_pa,
                                     commands.vacuum_cmd_pa, sample_times_s=sample_times)
        for name, verdict in raised:
            log = self.get_logger().error if verdict.danger else self.get_logger().warning
            log(f'{name}: {verdict.text} ({self.health.reaction if verdict.danger else "notice"}'
                f'; {verdict.clear_text})')
        change = self.adaptation.update(t_s, raised)
        if change is not None:
            self.controller.reconfigure(scaled_config(self._config, change.scale))
            self.get_logger().warning(f'health adaptation: gains scaled to {change.scale:.2f} '
                                      f'({change.reason or "back to the configured gains"})')
            self._report_health()
        if raised or tuple(self.health.findings()) != self._reported_findings:
            self._report_health()
        self._publish(tick_stamp_ns, commands, measured, live)
        self._report_channels(t_s, reasons, exhausted & live, ages_s)

    def _publish(self, tick_stamp_ns: int, commands: ChannelCommands, measured: np.ndarray,
                 live: np.ndarray) -> None:
        # Serialized here (see gastro_ros.cdr): 15 messages per tick.
        for index, name in enumerate(self.channel_names):
            # A live channel answers its measurement; a zeroed one answers the tick.
            stamp_ns = self._stamp_ns[index] if live[index] else tick_stamp_ns
            self._pressure_pubs[index].publish(encode_fluid_pressure(
                stamp_ns, name, float(commands.pressure_cmd_pa[index])))
            self._vacuum_pubs[index].publish(encode_fluid_pressure(
                stamp_ns, name, float(commands.vacuum_cmd_pa[index])))
        self._state_pub.publish(encode_joint_state(
            tick_stamp_ns, '', self.channel_names, measured,
            self.controller.velocity_estimate_m_s, commands.force_n))

    def _report_channels(self, t_s: float, reasons: list[str], exhausted: np.ndarray,
                         ages_s: np.ndarray) -> None:
        # A status is set when it changes; a stale channel's age (a live value) is refreshed
        # at the reporter's period, never in the message.
        refresh = (self._channel_values_t is None or
                   not 0.0 <= t_s - self._channel_values_t < PUBLISH_PERIOD_S)
        if refresh:
            self._channel_values_t = t_s
        allocation = self.controller.last_allocation
        for index, name in enumerate(self.channel_names):
            reason = reasons[index]
            values: list[tuple[str, object]] = []
            if reason:
                status = (Level.WARN, f'commands zeroed: {reason}', _REASON_CONDITION[reason])
                if reason == _MEASUREMENT_STALE:
                    values = [(AGE_S_KEY, f'{ages_s[index]:.3f}'),
                              ('max_age_s', f'{self._max_age_s:.3f}')]
            elif exhausted[index]:
                status = (Level.WARN, 'reference preview exhausted: holding last point',
                          Condition.WAITING)
            elif allocation is not None and allocation.saturated[index]:
                status = (Level.WARN, 'command saturated at the rig limit',
                          Condition.OUT_OF_RANGE)
            else:
                status = (Level.OK, 'controlling', Condition.OK)
            if self.door.refusals[index]:
                values += [('readings_refused', self.door.refusals[index]),
                           ('last_refused_reading', self.door.last_reason[index])]
            if status != self._channel_status[index] or (values and refresh):
                self._channel_status[index] = status
                self.diagnostics.set(controller_channel(name), status[0], status[1], values,
                                     condition=status[2])


_SPECS = {spec.name: spec for spec in PARAMETERS}
# why a channel's commands are zeroed: stable words (the age of a stale one is a value)
_NO_MEASUREMENT = 'no measurement yet'
_READING_REFUSED = 'reading refused'
_MEASUREMENT_STALE = 'measurement stale'
_NO_REFERENCE = 'no reference yet'
_REASON_CONDITION = {_NO_MEASUREMENT: Condition.WAITING, _READING_REFUSED: Condition.REFUSED,
                     _MEASUREMENT_STALE: Condition.STALE, _NO_REFERENCE: Condition.WAITING}


class _Refusal(ValueError):
    """A run-time parameter change refused; the message is the reason given back."""


@dataclass
class _Changes:
    """What one set-parameters request changes (None: unchanged)."""

    config: ControllerConfig
    option_names: tuple[str, ...] = ()
    controller: str | None = None
    trigger: str | None = None
    rate_hz: float | None = None
    max_age_s: float | None = None
    health_reaction: str | None = None


def _reason(name: str, problem: str, value: object) -> str:
    return f'{name}: {problem} (got {value!r})'


def main(args: list[str] | None = None) -> int:
    return spin_node(ControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
