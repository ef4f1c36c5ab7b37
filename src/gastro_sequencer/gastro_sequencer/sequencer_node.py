"""The sequencer node: publishes the ACW reference (trajectory_msgs/JointTrajectory).

Thin shell over :mod:`gastro_sequencer.sequencer`: maps parameters, the timer, the services and
the message onto the core. Time is the node's clock (``use_sim_time`` aware).

Topic ``reference`` (relative; ``/gastro/reference`` in the gastro namespace): header.stamp =
now, joint_names = rig channels in order, ``preview_points`` points at time_from_start
``k * preview_dt_s`` (point 0 = now) with positions (m), velocities (m/s), accelerations (m/s^2).
A subscriber that matches after a message was published gets the latest one at once (as a
transient-local topic would give it, but open to volatile subscribers, which the contract
allows): on sim time the next tick may be far off in wall time, since only the simulator moves
the clock, and a lockstep controller waits for its first reference.
Services ``~/start``, ``~/stop``, ``~/restart`` (std_srvs/Trigger); the reply's message says the
phase-zero time. With ``autostart`` the wave starts at the first timer tick (on sim time that is
the first tick after /clock runs, not the meaningless time 0 before it). If the clock jumps
back (a new simulation run), a running reference restarts at phase zero at the new time.
Parameters are in ``config/sequencer.yaml`` (with comments); wave changes are validated as a
whole in the set-parameters callback, so a refused change keeps the running wave.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from builtin_interfaces.msg import Duration as DurationMsg
from rcl_interfaces.msg import SetParametersResult
from rclpy.event_handler import PublisherEventCallbacks, QoSPublisherMatchedInfo
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.time import Time
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from gastro_description.diagnostics import Level, Status
from gastro_ros.cdr import encode_joint_trajectory
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.parameters import ParameterSpec, ParameterValueError, declare_parameters
from gastro_ros.qos import REFERENCE_QOS
from gastro_ros.spin import declare_rig, spin_node
from gastro_ros.stamps import ns_to_s, ns_to_sec_nanosec, s_to_ns
from gastro_sequencer.presets import PRESETS
from gastro_sequencer.sequencer import Sequencer, SequencerState
from gastro_sequencer.settings import FROM_PRESET, SequencerSettings, SettingsError, build_source
from gastro_sequencer.waves import TrajectoryArrays

__all__ = ['PARAMETERS', 'SequencerNode', 'main', 'reference_bytes', 'reference_message']

_WAVE_PARAMETERS = ('preset', 'wave', 'frequency_hz', 'amplitude_m', 'offset_m',
                    'wave_speed_m_s', 'segment_lags_s', 'sawtooth_edge_s', 'csv_file', 'csv_end',
                    'wave_established')
_MAX_RATE_HZ = 1000.0
_MAX_PREVIEW_POINTS = 1000


_DEFAULTS = SequencerSettings()
_PRESET_NOTE = "negative: the preset's value"
#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('preset', _DEFAULTS.preset, 'named wave', ', '.join(PRESETS)),
    ParameterSpec('wave', _DEFAULTS.wave, "'' (preset's / csv), sinusoid, sawtooth, recorded"),
    ParameterSpec('frequency_hz', FROM_PRESET, 'wave frequency (Hz)', _PRESET_NOTE),
    ParameterSpec('amplitude_m', FROM_PRESET, 'wave amplitude (m)', _PRESET_NOTE),
    ParameterSpec('offset_m', FROM_PRESET, 'wave offset (m), 0.006 = neutral', _PRESET_NOTE),
    ParameterSpec('wave_speed_m_s', FROM_PRESET,
                  'propagation speed PA -> TA (m/s) giving each channel its lag', _PRESET_NOTE),
    ParameterSpec('segment_lags_s', [], 'explicit lag per segment (s), rig order; empty: from '
                  'wave_speed_m_s', array_type=Parameter.Type.DOUBLE_ARRAY),
    ParameterSpec('sawtooth_edge_s', _DEFAULTS.sawtooth_edge_s,
                  'duration of the sawtooth fall (s); 0 = ideal jump', '0 .. period/2'),
    ParameterSpec('csv_file', _DEFAULTS.csv_file, 'recorded trajectory CSV (wave recorded)'),
    ParameterSpec('csv_end', _DEFAULTS.csv_end, 'after the recording: hold or loop'),
    ParameterSpec('wave_established', _DEFAULTS.wave_established,
                  'false: each channel holds the offset until the wave reaches it; true: the '
                  'wave is already travelling at phase zero (every channel at its phase)'),
    ParameterSpec('transition_s', 2.0,
                  'fade time of stop and of run-time wave changes (s); 0 = at once', '>= 0'),
    ParameterSpec('rate_hz', 50.0, 'publishing rate on the node clock (Hz)',
                  f'0 < rate <= {_MAX_RATE_HZ:g}'),
    ParameterSpec('preview_points', 21, 'points per message, point 0 = now',
                  f'1 .. {_MAX_PREVIEW_POINTS}'),
    ParameterSpec('preview_dt_s', 0.05, 'time between preview points (s)', '> 0'),
    ParameterSpec('autostart', True, 'start the wave at the first tick'),
)


class SequencerNode(Node):
    """Publishes the reference on its timer; see the module notes."""

    def __init__(self, *, node_name: str = 'sequencer', **kwargs: object) -> None:
        super().__init__(node_name, **kwargs)
        self._rig = declare_rig(self)
        declare_parameters(self, PARAMETERS)

        try:
            self._settings = self._settings_with({})
            source = build_source(self._rig, self._settings)
            transition_s = self._checked_transition(self.get_parameter('transition_s').value)
            self._rate_hz = self._checked_rate(self.get_parameter('rate_hz').value)
            self._preview_points = self._checked_points(self.get_parameter('preview_points').value)
            self._preview_dt_s = self._checked_dt(self.get_parameter('preview_dt_s').value)
        except SettingsError as exc:
            # names the file and key (or -p) the value came from
            raise ParameterValueError(exc.parameter, exc.problem,
                                      node_fqn=self.get_fully_qualified_name()) from None
        self._sequencer = Sequencer(source, transition_s=transition_s)
        self._pending_autostart = bool(self.get_parameter('autostart').value)
        self._last_tick: Time | None = None

        self._last_message: bytes | None = None   # serialized (reference_bytes)
        self._publisher = self.create_publisher(
            JointTrajectory, 'reference', REFERENCE_QOS,
            event_callbacks=PublisherEventCallbacks(matched=self._on_subscriber_matched))
        self._diagnostics = DiagnosticsReporter(self)
        self.create_service(Trigger, '~/start', self._on_start)
        self.create_service(Trigger, '~/stop', self._on_stop)
        self.create_service(Trigger, '~/restart', self._on_restart)
        self._timer = self.create_timer(1.0 / self._rate_hz, self._on_tick)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._report()
        self.get_logger().info(f'reference: {source.describe()}; {self._rate_hz:g} Hz, '
                               f'{self._preview_points} points every {self._preview_dt_s:g} s')

    # -- parameters ------------------------------------------------------------------------
    def _settings_with(self, changes: dict[str, object]) -> SequencerSettings:
        values = {}
        for name in _WAVE_PARAMETERS:
            value = changes[name] if name in changes else self.get_parameter(name).value
            if name == 'segment_lags_s':
                value = tuple(float(lag) for lag in (value or ()))
            values[name] = value
        return SequencerSettings(**values)

    @staticmethod
    def _checked_transition(value: float) -> float:
        if not math.isfinite(value) or value < 0.0:
            raise SettingsError('transition_s', f'must be finite and >= 0, got {value!r}')
        return float(value)

    @staticmethod
    def _checked_rate(value: float) -> float:
        if not math.isfinite(value) or not 0.0 < value <= _MAX_RATE_HZ:
            raise SettingsError('rate_hz', f'must be in (0, {_MAX_RATE_HZ:g}], got {value!r}')
        return float(value)

    @staticmethod
    def _checked_points(value: int) -> int:
        if not 1 <= value <= _MAX_PREVIEW_POINTS:
            raise SettingsError('preview_points',
                                f'must be in 1..{_MAX_PREVIEW_POINTS}, got {value}')
        return int(value)

    @staticmethod
    def _checked_dt(value: float) -> float:
        if not math.isfinite(value) or value <= 0.0:
            raise SettingsError('preview_dt_s', f'must be > 0, got {value!r}')
        return float(value)

    def _on_set_parameters(self, parameters: Sequence[Parameter]) -> SetParametersResult:
        """Validate the whole change first; apply it only if every part is good."""
        changes = {parameter.name: parameter.value for parameter in parameters}
        try:
            if 'rig_file' in changes:
                raise SettingsError('rig_file', 'read-only at run time: restart the node')
            transition_s = (self._checked_transition(changes['transition_s'])
                            if 'transition_s' in changes else None)
            rate_hz = self._checked_rate(changes['rate_hz']) if 'rate_hz' in changes else None
            points = (self._checked_points(changes['preview_points'])
                      if 'preview_points' in changes else None)
            step_s = (self._checked_dt(changes['preview_dt_s'])
                      if 'preview_dt_s' in changes else None)
            source = None
            if any(name in changes for name in _WAVE_PARAMETERS):
                settings = self._settings_with(changes)
                source = build_source(self._rig, settings)
        except (SettingsError, TypeError, ValueError) as exc:
            reason = str(exc)
            self.get_logger().warning(f'refused parameter change: {reason}')
            return SetParametersResult(successful=False, reason=reason)
        now_s = self._now_s()
        if transition_s is not None:
            self._sequencer.transition_s = transition_s
        if source is not None:
            self._sequencer.set_source(now_s, source)
            self._settings = settings
            self.get_logger().info(f'reference now: {source.describe()}')
        if points is not None:
            self._preview_points = points
        if step_s is not None:
            self._preview_dt_s = step_s
        if rate_hz is not None and rate_hz != self._rate_hz:
            self._rate_hz = rate_hz
            self._timer.cancel()
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(1.0 / rate_hz, self._on_tick)
        self._report()
        return SetParametersResult(successful=True)

    # -- services --------------------------------------------------------------------------
    def _clock_running(self) -> bool:
        return self.get_clock().now().nanoseconds > 0

    def _on_start(self, request: Trigger.Request, response: Trigger.Response
                  ) -> Trigger.Response:
        if not self._clock_running():
            response.success, response.message = False, 'clock not running yet (no /clock?)'
            return response
        self._pending_autostart = False
        if self._sequencer.start(self._now_s()):
            response.success = True
            response.message = self._phase_zero_text()
        else:
            response.success = False
            response.message = f'already {self._phase_zero_text()}; use restart'
        self._report()
        return response

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response
                 ) -> Trigger.Response:
        self._pending_autostart = False
        response.success = self._sequencer.stop(self._now_s())
        response.message = ('stopped: fading to the hold reference over '
                            f'{self._sequencer.transition_s:g} s' if response.success
                            else 'already stopped')
        self._report()
        return response

    def _on_restart(self, request: Trigger.Request, response: Trigger.Response
                    ) -> Trigger.Response:
        if not self._clock_running():
            response.success, response.message = False, 'clock not running yet (no /clock?)'
            return response
        self._pending_autostart = False
        self._sequencer.restart(self._now_s())
        response.success, response.message = True, self._phase_zero_text()
        self._report()
        return response

    def _phase_zero_text(self) -> str:
        return f'running, phase zero at {self._sequencer.phase_zero_s:.9f} s'

    # -- publishing ------------------------------------------------------------------------
    def _now_s(self) -> float:
        return ns_to_s(self.get_clock().now().nanoseconds)

    def _on_tick(self) -> None:
        now = self.get_clock().now()
        if self._last_tick is not None and now < self._last_tick:
            # Sim time went backwards (a new simulation run): begin that run at phase zero.
            self.get_logger().warning('clock jumped back; restarting the reference')
            if self._sequencer.state is SequencerState.RUNNING:
                self._sequencer.restart(ns_to_s(now.nanoseconds))
                self._report()
        self._last_tick = now
        if self._pending_autostart and now.nanoseconds > 0:
            self._pending_autostart = False
            self._sequencer.start(ns_to_s(now.nanoseconds))
            self._report()
        self._last_message = self._message(now)
        self._publisher.publish(self._last_message)

    def _on_subscriber_matched(self, info: QoSPublisherMatchedInfo) -> None:
        if info.current_count_change > 0 and self._last_message is not None:
            self._publisher.publish(self._last_message)

    def _message(self, now: Time) -> bytes:
        step_ns = s_to_ns(self._preview_dt_s)
        offsets_ns = [k * step_ns for k in range(self._preview_points)]
        times_s = [(now.nanoseconds + offset) * 1e-9 for offset in offsets_ns]
        values = self._sequencer.evaluate(times_s)
        return reference_bytes(now, self._sequencer.channel_names, offsets_ns, values)

    def _report(self) -> None:
        sequencer = self._sequencer
        state = sequencer.state.value
        if self._pending_autostart and sequencer.state is SequencerState.STOPPED:
            state = 'waiting for the clock to autostart'
        phase_zero = sequencer.phase_zero_s
        self._diagnostics.set(
            Status.SEQUENCER, Level.OK, state,
            [('state', sequencer.state.value),
             ('preset', self._settings.preset),
             ('wave', self._settings.effective_wave()),
             ('reference', sequencer.source.describe()),
             ('phase_zero_s', f'{phase_zero:.9f}' if phase_zero is not None else ''),
             ('rate_hz', f'{self._rate_hz:g}'),
             ('preview', f'{self._preview_points} x {self._preview_dt_s:g} s')])


def reference_message(now: Time, channel_names: Sequence[str], offsets_ns: Sequence[int],
                      values: TrajectoryArrays) -> JointTrajectory:
    """The contract's reference message: stamp = now, one point per preview offset."""
    message = JointTrajectory()
    message.header.stamp = now.to_msg()
    message.joint_names = list(channel_names)
    positions = values.position_m.tolist()
    velocities = values.velocity_m_s.tolist()
    accelerations = values.acceleration_m_s2.tolist()
    for index, offset_ns in enumerate(offsets_ns):
        point = JointTrajectoryPoint()
        point.positions = positions[index]
        point.velocities = velocities[index]
        point.accelerations = accelerations[index]
        sec, nanosec = ns_to_sec_nanosec(offset_ns)
        point.time_from_start = DurationMsg(sec=sec, nanosec=nanosec)
        message.points.append(point)
    return message


def reference_bytes(now: Time, channel_names: Sequence[str], offsets_ns: Sequence[int],
                    values: TrajectoryArrays) -> bytes:
    """:func:`reference_message` serialized, what the node publishes: the same fields, encoded
    directly (gastro_ros.cdr) instead of built from the message classes (~3x less CPU)."""
    return encode_joint_trajectory(now.nanoseconds, '', channel_names, offsets_ns,
                                   values.position_m, values.velocity_m_s,
                                   values.acceleration_m_s2)


def main(args: list[str] | None = None) -> int:
    """``ros2 run gastro_sequencer sequencer``."""
    return spin_node(SequencerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
