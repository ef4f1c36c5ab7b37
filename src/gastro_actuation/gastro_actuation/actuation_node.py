"""The ``actuation`` node: commands in, safety core, regulators and solenoids out.

Thin shell: parameters, subscriptions, the timer and the service are mapped onto
:class:`~gastro_actuation.safety.SafetyCore` and an output backend
(:mod:`gastro_actuation.outputs`). Time comes from the node clock (``use_sim_time`` aware).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_srvs.srv import SetBool, Trigger

from gastro_actuation.i2c import open_bus, parse_bus_spec
from gastro_actuation.outputs import ActuationBackend, DryRunBackend, I2cBackend
from gastro_actuation.pca9685 import Pca9685, PwmFrequencyError
from gastro_actuation.safety import (
    ChannelStatus,
    SafetyConfig,
    SafetyConfigError,
    SafetyCore,
    SafetyFrame,
    Verdict,
)
from gastro_description.bus_providers import (
    BusProviderError,
    open_provided_bus,
    split_provider_spec,
)
from gastro_description.diagnostics import (
    DETAIL_KEY,
    Condition,
    Level,
    Status,
    actuation_channel,
)
from gastro_ros.cdr import CdrError, decode_fluid_pressure, decode_range
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.parameters import ParameterSpec, ParameterValueError, declare_parameters
from gastro_ros.polled import PolledGroup
from gastro_ros.qos import COMMAND_QOS, SENSOR_QOS, STATE_QOS
from gastro_ros.rclpy_private import RCLError, take_messages
from gastro_ros.spin import NodeStartupError, declare_rig, spin_node
from gastro_ros.stamps import ns_to_s
from gastro_ros.topics import displacement_topic, pressure_cmd_topic, vacuum_cmd_topic

__all__ = ['BACKENDS', 'BUS_PROVIDER_GROUP', 'PARAMETERS', 'ActuationNode', 'main']

BACKENDS = ('pca9685', 'mcp4728', 'dry_run')
#: entry-point group of the ``<provider>:<options>`` buses (gastro_testing provides ``fake``)
BUS_PROVIDER_GROUP = 'gastro_actuation.buses'
#: how long a refused command stays the channel's diagnostics message
REFUSAL_DISPLAY_S = 1.0
#: ~/outputs is published when the outputs change, and at least this often
OUTPUTS_KEEPALIVE_S = 0.1
#: diagnostics values (not level/message, which are checked every tick) are refreshed this often
DIAGNOSTICS_VALUES_PERIOD_S = 0.5
#: runtime-tunable parameters -> SafetyConfig fields
_TUNABLE = ('command_timeout_s', 'interlock_hysteresis_m', 'displacement_timeout_s',
            'require_displacement')


#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('backend', 'pca9685', 'output chips: pca9685 or mcp4728 on the real I2C bus '
                  '(must match the rig hardware.regulator_output); dry_run records only',
                  choices=BACKENDS,
                  read_only=True),
    ParameterSpec('bus', '', "I2C adapter: '/dev/i2c-1' or '1'; '' = the rig's "
                  "hardware.i2c_bus; '<provider>:<options>' = a bus from an installed provider "
                  "(gastro_testing's 'fake:' = register-level fakes)", read_only=True),
    ParameterSpec('rate_hz', 200.0, 'safety/output update rate (Hz)', '1 .. 1000', low=1.0,
                  high=1000.0, read_only=True),
    ParameterSpec('release_latch', '', "set to a channel name, a comma-separated list or 'all' "
                  'to release the motion check latch of those channels (every set releases)'),
    ParameterSpec('command_timeout_s', 0.0, "watchdog: no fresh command for this long -> "
                  "channel safe (s, node clock); 0 = the rig's limits.command_timeout_s",
                  '0 or >= 2 ticks'),
    ParameterSpec('interlock_hysteresis_m', 0.0005,
                  'interlock releases this far below displacement_interlock_m (m)', '>= 0'),
    ParameterSpec('displacement_timeout_s', 0.2,
                  'a displacement older than this cuts pressure (s)', '> 0'),
    ParameterSpec('require_displacement', True,
                  'cut pressure when no fresh displacement (disable only without air)'),
    ParameterSpec('line_hysteresis', False,
                  "line hysteresis against solenoid chatter from a noisy sensor (the rig's: "
                  'at most 1 switch per second; costs a sawtooth tracking, docs/safety.md)',
                  read_only=True),
)


#: most messages taken from one subscription per tick (a backlog is taken over several ticks)
_TAKE_LIMIT = 64


def _never_called(message: object) -> None:
    """The callback of a polled subscription (its group never runs; the tick takes them)."""


class ActuationNode(Node):
    """Subscribes to every channel's pressure_cmd / vacuum_cmd / displacement; drives outputs."""

    def __init__(self, *, node_name: str = 'actuation', **kwargs) -> None:
        super().__init__(node_name, **kwargs)
        self._safe_done = False
        self.backend: ActuationBackend | None = None
        self.rig = declare_rig(self)
        values = declare_parameters(self, PARAMETERS)
        self._rate_hz = float(values['rate_hz'])
        self._line_hysteresis = values['line_hysteresis'] is True
        try:
            self.core = SafetyCore(self.rig.channel_names,
                                   self._config({name: values[name] for name in _TUNABLE}))
        except SafetyConfigError as exc:
            if exc.field in _TUNABLE:
                # names the file and key (or -p) the value came from, as a type error does
                raise ParameterValueError(exc.field, exc.problem,
                                          node_fqn=self.get_fully_qualified_name()) from None
            raise NodeStartupError(f'parameter {exc}') from None
        self.backend = self._start_backend(str(values['backend']), str(values['bus']))
        self._reset_progress()
        self.diagnostics = DiagnosticsReporter(self)
        self.outputs_publisher = self.create_publisher(JointState, '~/outputs', STATE_QOS)
        self._output_names = [f'{c.name}/{part}' for c in self.rig.channels
                              for part in ('pressure_regulator_v', 'vacuum_regulator_v',
                                           'solenoid_energized')]
        self._create_subscriptions()
        self.create_service(SetBool, '~/emergency_stop', self._on_emergency_stop)
        self.create_service(Trigger, '~/release_latch', self._on_release_latch)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.timer = self.create_timer(1.0 / self._rate_hz, self._on_timer)
        self._set_backend_status()
        self._report_safety_limits()
        self.diagnostics.set(Status.ACTUATION_EMERGENCY_STOP, Level.OK, 'released')
        self.get_logger().info(
            f'actuation: backend {self.backend.name}, {len(self.rig.channels)} channels at '
            f'{self._rate_hz:g} Hz, watchdog {self.core.config.command_timeout_s:g} s')

    def _start_backend(self, backend_name: str, bus_spec: str) -> ActuationBackend:
        """The output backend, started (outputs safe); a device that does not answer stops."""
        backend = self._make_backend(backend_name, bus_spec)
        try:
            backend.start()
        except OSError as exc:
            bus = getattr(backend, 'bus', None)
            if bus is not None:
                bus.close()
            raise NodeStartupError(f'backend {backend_name}: {exc}') from None
        return backend

    def _reset_progress(self) -> None:
        """Refusal display times, the observable counters and the change-only bookkeeping."""
        self._refused_at: dict[str, float] = {}
        #: observable progress (diagnostics and tests): node-clock time of the last tick, counts
        self.last_tick_s: float | None = None
        self.commands_received = 0
        self.displacements_received = 0
        self._last_outputs: tuple | None = None
        self._last_outputs_t: float | None = None
        self._summaries: dict[str, tuple[tuple[int, str, str], tuple[int, ...]]] = {}
        self._values_t: float | None = None
        self._hardware_fault = ''

    def _create_subscriptions(self) -> None:
        """Per channel pressure_cmd, vacuum_cmd and displacement, taken by the tick itself."""
        # The tick takes every command and displacement the middleware holds (raw CDR, decoded
        # here) and then runs the safety core: the subscriptions sit in a group the executor
        # never runs, so a message does not wake it (an executor cycle per message, 21 topics
        # at 100-200 Hz, was most of this node's CPU; a starved node vents late). The watchdog
        # measures a command's age from when the middleware received it (the message info's
        # received_timestamp), so taking it at the tick does not age it. rclpy's default
        # QoS-event handlers are off (they add waitables the executor rebuilds on every spin);
        # a QoS mismatch still shows: commands stop arriving and the watchdog reports it.
        quiet = SubscriptionEventCallbacks(use_default_callbacks=False)
        polled = PolledGroup()
        self._wall_clock = Clock(clock_type=ClockType.SYSTEM_TIME)
        self._command_subscriptions: list[tuple[object, str, bool]] = []
        self._displacement_subscriptions: list[tuple[object, str]] = []
        for channel in self.rig.channel_names:
            for pressure, topic in ((True, pressure_cmd_topic(channel)),
                                    (False, vacuum_cmd_topic(channel))):
                subscription = self.create_subscription(
                    FluidPressure, topic, _never_called, COMMAND_QOS, raw=True,
                    callback_group=polled, event_callbacks=quiet)
                self._command_subscriptions.append((subscription, channel, pressure))
        for channel in self.rig.channel_names:
            subscription = self.create_subscription(
                Range, displacement_topic(channel), _never_called, SENSOR_QOS, raw=True,
                callback_group=polled, event_callbacks=quiet)
            self._displacement_subscriptions.append((subscription, channel))

    # ------------------------------------------------------------------ parameters
    def _config(self, values: dict) -> SafetyConfig:
        if not isinstance(values['require_displacement'], bool):
            raise SafetyConfigError(f"require_displacement must be true or false, "
                                    f"got {values['require_displacement']!r}",
                                    field='require_displacement')
        # 0: the rig's watchdog (the value lives in rig.yaml only)
        timeout = values['command_timeout_s'] or self.rig.limits.command_timeout_s
        if isinstance(timeout, float) and 0.0 < timeout < 2.0 / self._rate_hz:
            # The watchdog is checked once per tick: it needs at least two ticks to mean anything.
            raise SafetyConfigError(f'command_timeout_s {timeout:g} s is shorter than two ticks '
                                    f'at rate_hz {self._rate_hz:g} ({2.0 / self._rate_hz:g} s)',
                                    field='command_timeout_s')
        return SafetyConfig.from_rig(
            self.rig, interlock_hysteresis_m=values['interlock_hysteresis_m'],
            displacement_timeout_s=values['displacement_timeout_s'],
            command_timeout_s=timeout, require_displacement=values['require_displacement'],
            line_hysteresis=self._line_hysteresis)

    def _on_set_parameters(self, parameters) -> SetParametersResult:
        values = {name: getattr(self.core.config, name) for name in _TUNABLE}
        release: list[str] | None = None
        for parameter in parameters:
            if parameter.name in _TUNABLE:
                values[parameter.name] = parameter.value
            if parameter.name == 'release_latch':
                if not isinstance(parameter.value, str):
                    return SetParametersResult(successful=False,
                                               reason='release_latch must be a string')
                names = [part.strip() for part in parameter.value.split(',') if part.strip()]
                if names == ['all']:
                    names = list(self.rig.channel_names)
                unknown = [name for name in names if name not in self.rig.channel_names]
                if unknown:
                    return SetParametersResult(
                        successful=False, reason=f'release_latch: unknown channel(s) '
                        f'{", ".join(unknown)} (known: {", ".join(self.rig.channel_names)}, all)')
                release = names
        try:
            config = self._config(values)
        except (SafetyConfigError, TypeError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.core.reconfigure(config)
        self._report_safety_limits()
        if release:
            self._release_latch(release)
        return SetParametersResult(successful=True)

    def _make_backend(self, name: str, bus_spec: str) -> ActuationBackend:
        hardware = self.rig.hardware
        if name == 'dry_run':
            return DryRunBackend(self.rig)
        if name != hardware.regulator_output:
            raise NodeStartupError(
                f"parameter 'backend': {name!r} but the rig ({self.rig.source}) drives the "
                f'regulators with hardware.regulator_output {hardware.regulator_output!r}')
        if split_provider_spec(bus_spec) is not None:
            try:
                bus = open_provided_bus(BUS_PROVIDER_GROUP, bus_spec, rig=self.rig)
            except BusProviderError as exc:
                raise NodeStartupError(f"parameter 'bus': {exc}") from None
            return I2cBackend(self.rig, bus, name=name)
        try:
            number = parse_bus_spec(bus_spec) if bus_spec else hardware.i2c_bus
        except ValueError as exc:
            raise NodeStartupError(f"parameter 'bus': {exc}") from None
        try:
            bus = open_bus(number)
        except OSError as exc:
            raise NodeStartupError(
                f'backend pca9685: cannot open /dev/i2c-{number} ({exc.strerror or exc}); '
                "without hardware use backend:=dry_run") from None
        try:
            return I2cBackend(self.rig, bus, name=name)
        except PwmFrequencyError as exc:
            bus.close()
            raise NodeStartupError(f'rig hardware.pwm_frequency_hz: {exc}') from None

    # ------------------------------------------------------------------ callbacks
    def _now_s(self) -> float:
        return ns_to_s(self.get_clock().now().nanoseconds)

    def _receive_clock(self) -> tuple[float, int | None]:
        """(node-clock now, wall now in ns or None on sim time), read once per take."""
        now = self._now_s()
        if self.get_clock().ros_time_is_active:
            return now, None
        return now, self._wall_clock.now().nanoseconds

    @staticmethod
    def _received_s(info: object, now_s: float, wall_now_ns: int | None) -> float:
        """When the middleware received a message, on the node clock (sim time aware).

        The receive stamp is wall time (rmw's system clock). On wall time its age, taken off
        the node clock's now, places it on the node clock. On sim time the clock stands still or
        jumps with /clock, so wall seconds mean nothing there: the message counts at the sim
        time it is taken (the tick takes every queued message first). No stamp (an rmw that
        does not fill it) or one from the future counts as now.
        """
        received_ns = info.get('received_timestamp', 0) if isinstance(info, dict) else 0
        if not received_ns or wall_now_ns is None:
            return now_s
        age_s = (wall_now_ns - received_ns) * 1e-9
        return now_s - age_s if age_s > 0.0 else now_s

    def _take_queued(self) -> int:
        """Hand every displacement and command the middleware holds to the core (the tick's
        first step); returns how many messages were taken."""
        now_s, wall_now_ns = self._receive_clock()
        taken = 0
        core = self.core
        for subscription, channel in self._displacement_subscriptions:
            for data, info in take_messages(subscription, _TAKE_LIMIT):
                taken += 1
                try:
                    _, displacement_m = decode_range(data)
                except CdrError as exc:
                    self.get_logger().warning(f'{channel}: a malformed displacement ({exc})',
                                              throttle_duration_sec=1.0)
                    continue
                core.submit_displacement(channel, self._received_s(info, now_s, wall_now_ns),
                                         displacement_m)
                self.displacements_received += 1
        for subscription, channel, pressure in self._command_subscriptions:
            for data, info in take_messages(subscription, _TAKE_LIMIT):
                taken += 1
                self._on_command(channel, data, pressure=pressure,
                                 received_s=self._received_s(info, now_s, wall_now_ns))
        return taken

    def _on_command(self, channel: str, data: bytes, *, pressure: bool,
                    received_s: float) -> None:
        self.commands_received += 1
        topic = 'pressure_cmd' if pressure else 'vacuum_cmd'
        try:
            stamp_s, value = decode_fluid_pressure(data)
        except CdrError as exc:
            # cannot be paired or trusted: refused like a NaN (its stamp is unknown)
            value, stamp_s = math.nan, 0.0
            self.get_logger().warning(f'{channel}: a malformed {topic} ({exc})',
                                      throttle_duration_sec=1.0)
        submit = self.core.submit_pressure if pressure else self.core.submit_vacuum
        verdict = submit(channel, received_s, stamp_s, value)
        if verdict.verdict is Verdict.REFUSED and not self.core.emergency_stopped:
            self._refused_at[channel] = received_s
            self.get_logger().warning(f'{channel}: refused: {verdict.reason}',
                                      throttle_duration_sec=1.0)

    def _on_release_latch(self, request: Trigger.Request,
                          response: Trigger.Response) -> Trigger.Response:
        response.success, response.message = self._release_latch(None)
        return response

    def _release_latch(self, channels: Sequence[str] | None) -> tuple[bool, str]:
        latched = self.core.motion_latched
        released = self.core.release_motion_latch(channels)
        if not released:
            message = (f'nothing released: latched {", ".join(latched)}' if latched
                       else 'nothing was latched')
            return True, message
        message = (f'motion latch released on {", ".join(released)}: they resume with the next '
                   'fresh command')
        self.get_logger().warning(message)
        self._apply(self.core.update(self._now_s()))
        return True, message

    def _on_emergency_stop(self, request: SetBool.Request,
                           response: SetBool.Response) -> SetBool.Response:
        if request.data:
            self.core.emergency_stop('emergency stop service')
            self._apply(self.core.update(self._now_s()))
            response.success, response.message = True, 'emergency stop latched'
        else:
            if self._hardware_fault:
                try:
                    self.backend.start()
                except OSError as exc:
                    response.success = False
                    response.message = f'still latched: hardware does not answer ({exc})'
                    return response
                self._hardware_fault = ''
                self._set_backend_status()
            self.core.release()
            response.success = True
            response.message = 'released: channels resume with the next fresh command'
        self.get_logger().warning(response.message)
        return response

    def _on_timer(self) -> None:
        self._take_queued()
        now = self._now_s()
        try:
            self._apply(self.core.update(now))
        except RCLError:
            # A signal shut the context down between the hardware write and the publish: the
            # outputs are put safe by make_safe() on the way out, nothing to publish any more.
            if self.context.ok():
                raise
        self.last_tick_s = now

    def _apply(self, frame: SafetyFrame) -> None:
        try:
            self.backend.write(frame.t_s, frame.outputs)
        except OSError as exc:
            self._hardware_fault = str(exc)
            self.core.emergency_stop(f'hardware fault: {exc}')
            try:
                self.backend.write_safe()
            except OSError:
                pass
            self._set_backend_status()
            self.get_logger().error(f'hardware fault, emergency stop latched: {exc}',
                                    throttle_duration_sec=1.0)
            frame = self.core.update(frame.t_s)
        self._publish_outputs(frame)
        self._report(frame)

    def _publish_outputs(self, frame: SafetyFrame) -> None:
        # Only on change (plus a keep-alive): at 200 Hz an unchanged message is pure load.
        fresh = (self._last_outputs_t is not None and
                 0.0 <= frame.t_s - self._last_outputs_t < OUTPUTS_KEEPALIVE_S)
        if frame.outputs == self._last_outputs and fresh:
            return
        self._last_outputs = frame.outputs
        self._last_outputs_t = frame.t_s
        msg = JointState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.name = self._output_names
        energized = self.rig.pneumatics.solenoid_energized_line
        positions: list[float] = []
        for output in frame.outputs:
            pressure_v, vacuum_v = self.backend.map.volts(output)
            positions += [pressure_v, vacuum_v, 1.0 if output.solenoid_line.value == energized
                          else 0.0]
        msg.position = positions
        self.outputs_publisher.publish(msg)

    # ------------------------------------------------------------------ diagnostics
    def _report(self, frame: SafetyFrame) -> None:
        if frame.emergency_stop:
            self.diagnostics.set(Status.ACTUATION_EMERGENCY_STOP, Level.ERROR, 'latched',
                                 [(DETAIL_KEY, frame.emergency_reason)],
                                 condition=Condition.EMERGENCY_STOP, publish_now=None)
        else:
            self.diagnostics.set(Status.ACTUATION_EMERGENCY_STOP, Level.OK, 'released',
                                 publish_now=None)
        # Level and message every tick (a change is published at once); the values, which change
        # all the time, only every DIAGNOSTICS_VALUES_PERIOD_S: the reporter sends them at 1 Hz.
        refresh_values = (self._values_t is None or
                          not 0.0 <= frame.t_s - self._values_t < DIAGNOSTICS_VALUES_PERIOD_S)
        if refresh_values:
            self._values_t = frame.t_s
        for status in frame.statuses:
            summary = self._channel_summary(status, frame.t_s)
            # the messages are stable sentences: a new refusal or trip changes the values only
            events = (status.refusals, status.watchdog_trips, status.interlock_trips)
            if (summary, events) != self._summaries.get(status.channel) or refresh_values:
                self._summaries[status.channel] = (summary, events)
                level, message, condition = summary
                self.diagnostics.set(actuation_channel(status.channel), level, message,
                                     self._channel_values(status), condition=condition)

    def _channel_summary(self, status: ChannelStatus, t_s: float) -> tuple[int, str, str]:
        """(level, stable message, condition); the live detail (the refusal's reason, the
        displacement above the interlock) is in the values (``last_refusal``,
        ``pressure_inhibit``)."""
        refused_at = self._refused_at.get(status.channel)
        if status.mode == 'emergency_stop':
            return (Level.ERROR, 'emergency stop: regulators 0, safe line',
                    Condition.EMERGENCY_STOP)
        if status.mode == 'motion_latch':
            return (Level.ERROR, 'vented and latched (release: ~/release_latch)',
                    Condition.HEALTH)
        if refused_at is not None and 0.0 <= t_s - refused_at <= REFUSAL_DISPLAY_S:
            return Level.WARN, 'command refused (last_refusal)', Condition.REFUSED
        if status.mode == 'watchdog':
            return (Level.WARN, 'watchdog: no fresh command, regulators 0, safe line',
                    Condition.WATCHDOG)
        if status.mode == 'interlock':
            return (Level.WARN, 'pressure cut: displacement interlock (pressure_inhibit)',
                    Condition.INTERLOCK)
        if status.mode == 'pressure_inhibited':
            # 'no displacement', 'displacement stale' or 'displacement invalid': stable words
            return Level.WARN, f'pressure cut: {status.pressure_inhibit}', Condition.INTERLOCK
        if status.mode == 'idle':
            return Level.OK, 'idle: no command yet', Condition.WAITING
        return Level.OK, f'{status.mode} on {status.output.solenoid_line.value} line', Condition.OK

    def _channel_values(self, status: ChannelStatus) -> list[tuple[str, object]]:
        output = status.output
        pressure_v, vacuum_v = self.backend.map.volts(output)
        return [
            ('mode', status.mode),
            ('line', output.solenoid_line.value),
            ('switching', output.switching),
            ('pressure_setpoint_pa', f'{output.pressure_pa:.0f}'),
            ('vacuum_setpoint_pa', f'{output.vacuum_pa:.0f}'),
            ('pressure_regulator_v', f'{pressure_v:.3f}'),
            ('vacuum_regulator_v', f'{vacuum_v:.3f}'),
            ('displacement_m', f'{status.displacement_m:.5f}'),
            ('pressure_inhibit', status.pressure_inhibit or 'none'),
            ('watchdog_trips', status.watchdog_trips),
            ('interlock_trips', status.interlock_trips),
            ('limits_hit', status.clamps),
            ('refusals', status.refusals),
            ('last_refusal', status.last_refusal or 'none'),
            ('line_switches', status.line_switches),
            ('motion_latch', status.motion_latch or 'none'),
            ('motion_trips', status.motion_trips),
            ('pressure_max_pa', f'{self.core.config.pressure_max_pa:.0f}'),
            ('vacuum_min_pa', f'{self.core.config.vacuum_min_pa:.0f}'),
            ('displacement_interlock_m', f'{self.core.config.displacement_interlock_m:.4f}'),
        ]

    def _report_safety_limits(self) -> None:
        """The limits and timings in force, SI, with the rig file they came from: a unit slip
        that passed the rig's plausible ranges is still seen by whoever reads them."""
        config = self.core.config
        values = [(name, f'{getattr(config, name):g}') for name in (
            'pressure_max_pa', 'vacuum_min_pa', 'command_timeout_s', 'displacement_interlock_m',
            'interlock_hysteresis_m', 'displacement_timeout_s', 'solenoid_switch_time_s',
            'solenoid_min_dwell_s', 'line_decision_time_s', 'pressure_switch_min_pa',
            'vacuum_switch_min_pa')]
        values += [('safe_line', config.safe_line.value),
                   ('require_displacement', config.require_displacement),
                   # the motion check's bounds and what they derive from (rig file)
                   ('motion_check', config.motion_check.describe()
                    if config.motion_check is not None else 'off'),
                   ('rig_file', self.rig.source)]
        self.diagnostics.set(
            Status.ACTUATION_SAFETY_LIMITS, Level.OK,
            f'pressure <= {config.pressure_max_pa / 1e3:g} kPa, vacuum >= '
            f'{config.vacuum_min_pa / 1e3:g} kPa, watchdog {config.command_timeout_s:g} s, '
            f'interlock {config.displacement_interlock_m * 1e3:g} mm', values)

    def _set_backend_status(self) -> None:
        values: list[tuple[str, object]] = [('backend', self.backend.name)]
        regulators = getattr(self.backend, 'regulators', None)
        if isinstance(regulators, Pca9685):
            values += [('pwm_address', f'0x{regulators.address:02X}'),
                       ('pwm_prescale', regulators.prescale),
                       ('pwm_frequency_hz', f'{regulators.frequency_hz:.1f}')]
        elif regulators is not None:
            values += [('dac_addresses', ' '.join(f'0x{a:02X}' for a in regulators.addresses))]
        gpio = getattr(self.backend, 'gpio', None)
        if gpio is not None:
            values += [('gpio_address', f'0x{gpio.address:02X}')]
        if self._hardware_fault:
            self.diagnostics.set(Status.ACTUATION_BACKEND, Level.ERROR, 'hardware fault',
                                 [*values, (DETAIL_KEY, self._hardware_fault)],
                                 condition=Condition.HARDWARE_FAULT)
        else:
            self.diagnostics.set(Status.ACTUATION_BACKEND, Level.OK,
                                 f'{self.backend.name} ready', values)

    # ------------------------------------------------------------------ shutdown
    def make_safe(self) -> None:
        """Every output safe and the bus released; idempotent (SIGINT, SIGTERM, destruction)."""
        if self._safe_done or self.backend is None:
            return
        self._safe_done = True
        try:
            self.core.emergency_stop('shutdown')
        except AttributeError:
            pass
        try:
            self.backend.close()
        except OSError as exc:
            self.get_logger().error(f'could not put outputs safe at shutdown: {exc}')

    def destroy_node(self) -> None:
        self.make_safe()
        super().destroy_node()


def main(args: Sequence[str] | None = None) -> int:
    return spin_node(ActuationNode, args, on_shutdown=lambda node: node.make_safe())


if __name__ == '__main__':
    raise SystemExit(main())
