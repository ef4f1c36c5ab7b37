"""The console's ROS side: listens to the contract topics, feeds :class:`ConsoleModel`, calls the
allow-listed services (thin shell over :mod:`gastro_console.view` and
:mod:`gastro_console.actions`).

It is never in the control loop and never slows it: every subscription is best effort (a
reliable writer never waits for the console), the high-rate topics are taken as CDR bytes on a
display-rate timer instead of waking per message (their queues are short: what the console does
not take in time is dropped, not waited for), and the web side only ever reads the model.
It publishes nothing but its own /diagnostics-free existence: no publisher at all.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import threading
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.callback_groups import CallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import FluidPressure, Range
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import JointTrajectory

from gastro_console.actions import (
    ALLOW_LIST,
    ActionRefused,
    ActionReply,
    ParameterSet,
    ServiceCall,
    resolve,
)
from gastro_console.alarms import DiagnosticSample
from gastro_console.view import ClientCursor, ConsoleModel, RigView
from gastro_description.rig import Rig
from gastro_ros.cdr import (
    CdrError,
    decode_fluid_pressure,
    decode_range,
    decode_trajectory,
    decode_wrench_force_x,
)
from gastro_ros.rclpy_private import take_messages
from gastro_ros.topics import (
    contact_force_topic,
    displacement_topic,
    pressure_cmd_topic,
    vacuum_cmd_topic,
)

__all__ = ['ConsoleBridge', 'PolledGroup', 'rig_view']

#: best effort: the writer never waits for the console; short: what is not taken is dropped
DISPLAY_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=16,
                         reliability=ReliabilityPolicy.BEST_EFFORT)
DIAGNOSTICS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=50,
                             reliability=ReliabilityPolicy.BEST_EFFORT)
SERVICE_TYPES = {'std_srvs/srv/Trigger': Trigger, 'std_srvs/srv/SetBool': SetBool}


class PolledGroup(CallbackGroup):
    """A callback group the executor never runs: the console takes these samples itself."""

    def can_execute(self, entity: object) -> bool:
        return False

    def beginning_execution(self, entity: object) -> bool:
        return False

    def ending_execution(self, entity: object) -> None:
        pass


def rig_view(rig: Rig) -> RigView:
    return RigView(channel_names=tuple(rig.channel_names),
                   segment_of={c.name: c.segment for c in rig.channels},
                   pressure_max_pa=rig.limits.pressure_max_pa,
                   vacuum_min_pa=rig.limits.vacuum_min_pa,
                   displacement_max_m=rig.course.max_m)


def _never_called(message: object) -> None:
    """The callback of a polled subscription (its group never runs)."""


class ConsoleBridge:
    """Owns the model and its lock; lives on ``node`` (the console or the foxglove node)."""

    def __init__(self, node: Node, rig: Rig, *, window_s: float = 60.0,
                 display_hz: float = 30.0, service_timeout_s: float = 5.0) -> None:
        self.node = node
        self.rig = rig
        self.service_timeout_s = service_timeout_s
        self._lock = threading.Lock()
        self.model = ConsoleModel(rig_view(rig), window_s=window_s, display_hz=display_hz)
        self._polled = PolledGroup()
        self._takes: list[tuple[Any, Any]] = []
        for channel in rig.channel_names:
            self._poll(Range, displacement_topic(channel),
                       lambda data, ch=channel: self._on_displacement(ch, data))
            self._poll(FluidPressure, pressure_cmd_topic(channel),
                       lambda data, ch=channel: self._on_command(ch, data, True))
            self._poll(FluidPressure, vacuum_cmd_topic(channel),
                       lambda data, ch=channel: self._on_command(ch, data, False))
            self._poll(WrenchStamped, contact_force_topic(channel),
                       lambda data, ch=channel: self._on_contact_force(ch, data))
        self._poll(JointTrajectory, 'reference', self._on_reference)
        node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                 DIAGNOSTICS_QOS)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        node.create_timer(1.0 / display_hz, self._take_all, clock=steady)
        node.create_timer(1.0, self._look_at_graph, clock=steady)
        self._clients: dict[str, Any] = {}
        for action in ALLOW_LIST:
            name = self._service_name(action)
            if name not in self._clients:
                srv_type = (SetParameters if isinstance(action, ParameterSet)
                            else SERVICE_TYPES[action.service_type])
                self._clients[name] = node.create_client(srv_type, name)
        self._availability: dict[str, dict[str, object]] = {
            action.action_id: {'available': False, 'reason': 'graph not looked at yet'}
            for action in ALLOW_LIST}
        self._look_at_graph()

    # -- ROS inputs ---------------------------------------------------------------------------
    def _poll(self, msg_type: type, topic: str, handler: Any) -> None:
        subscription = self.node.create_subscription(
            msg_type, topic, _never_called, DISPLAY_QOS, raw=True, callback_group=self._polled)
        self._takes.append((subscription, handler))

    def _take_all(self) -> None:
        clock = self.node.get_clock()
        now_s = clock.now().nanoseconds * 1e-9
        with self._lock:
            self.model.on_time(now_s, sim_time=clock.ros_time_is_active)
            for subscription, handler in self._takes:
                for data, _ in take_messages(subscription, subscription.qos_profile.depth):
                    try:
                        handler(data)
                    except CdrError:
                        continue  # a malformed sample is not worth a display
            self.model.display_tick(now_s)

    def _on_displacement(self, channel: str, data: bytes) -> None:
        t_s, range_m = decode_range(data)
        self.model.on_displacement(channel, t_s, range_m, self.model.now_s or t_s)

    def _on_contact_force(self, channel: str, data: bytes) -> None:
        t_s, force_n = decode_wrench_force_x(data)
        self.model.on_contact_force(channel, t_s, force_n)

    def _on_command(self, channel: str, data: bytes, pressure: bool) -> None:
        _, value = decode_fluid_pressure(data)
        self.model.on_command(channel, value, pressure=pressure)

    def _on_reference(self, data: bytes) -> None:
        stamp, names, offsets, positions, _, _ = decode_trajectory(data)
        if positions:
            self.model.on_reference(stamp + offsets[0], list(names), positions[0].tolist())

    def _on_diagnostics(self, message: DiagnosticArray) -> None:
        samples = [DiagnosticSample(
            name=status.name,
            level=status.level[0] if isinstance(status.level, bytes) else int(status.level),
            message=status.message,
            values=tuple((kv.key, kv.value) for kv in status.values))
            for status in message.status]
        now_s = self.node.get_clock().now().nanoseconds * 1e-9
        with self._lock:
            self.model.on_diagnostics(now_s, samples)

    # -- graph presence -----------------------------------------------------------------------
    def _service_name(self, action: ServiceCall | ParameterSet) -> str:
        namespace = self.node.get_namespace().rstrip('/')
        if isinstance(action, ParameterSet):
            return f'{namespace}/{action.node}/set_parameters'
        return f'{namespace}/{action.node}/{action.service}'

    def _look_at_graph(self) -> None:
        namespace = self.node.get_namespace().rstrip('/') or '/'
        present = {name for name, ns in self.node.get_node_names_and_namespaces()
                   if (ns.rstrip('/') or '/') == namespace}
        availability: dict[str, dict[str, object]] = {}
        for action in ALLOW_LIST:
            name = self._service_name(action)
            full_node = f'{namespace.rstrip("/")}/{action.node}'
            if action.node not in present:
                availability[action.action_id] = {
                    'available': False, 'reason': f'node {full_node} is not running'}
            elif not self._clients[name].service_is_ready():
                availability[action.action_id] = {
                    'available': False,
                    'reason': f'{full_node} runs but does not offer {name}'}
            else:
                availability[action.action_id] = {'available': True, 'reason': ''}
        with self._lock:
            self._availability = availability

    # -- what the web side reads --------------------------------------------------------------
    def layout(self) -> dict[str, object]:
        with self._lock:
            layout = self.model.layout()
        layout['actions'] = [{'id': a.action_id, 'label': a.label, 'target': a.target,
                              'choices': list(getattr(a, 'choices', ()))} for a in ALLOW_LIST]
        return layout

    def frame(self, cursor: ClientCursor) -> dict[str, object]:
        with self._lock:
            frame = self.model.frame(cursor)
            frame['availability'] = dict(self._availability)
        return frame

    def availability(self) -> dict[str, dict[str, object]]:
        with self._lock:
            return dict(self._availability)

    # -- actions ------------------------------------------------------------------------------
    def request(self, action_id: object, value: object = None
                ) -> concurrent.futures.Future[ActionReply]:
        """Start the one call an allowed action maps to; the future holds the reply."""
        result: concurrent.futures.Future[ActionReply] = concurrent.futures.Future()
        try:
            action = resolve(action_id, value)
        except ActionRefused as exc:
            result.set_result(ActionReply(str(action_id), 'rejected', str(exc)))
            return result
        name = self._service_name(action)
        client = self._clients[name]
        state = self.availability().get(action.action_id, {})
        if not client.service_is_ready():
            reason = state.get('reason') or f'{name} is not offered'
            result.set_result(ActionReply(action.action_id, 'absent', str(reason), name))
            return result
        if isinstance(action, ParameterSet):
            request = SetParameters.Request()
            request.parameters = [ParameterMsg(
                name=action.parameter,
                value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                     string_value=action.value))]
        elif action.service_type == 'std_srvs/srv/SetBool':
            request = SetBool.Request(data=bool(action.data))
        else:
            request = Trigger.Request()
        future = client.call_async(request)

        def done(rclpy_future: Any) -> None:
            try:
                response = rclpy_future.result()
            except Exception as exc:  # noqa: BLE001 - the reply says what went wrong
                reply = ActionReply(action.action_id, 'refused', f'call failed: {exc}', name)
            else:
                if isinstance(action, ParameterSet):
                    outcome = response.results[0] if response.results else None
                    ok = bool(outcome and outcome.successful)
                    message = (f'{action.parameter} := {action.value}' if ok
                               else (outcome.reason if outcome else 'no result'))
                else:
                    ok, message = bool(response.success), str(response.message)
                reply = ActionReply(action.action_id, 'done' if ok else 'refused', message, name)
            if not result.done():
                result.set_result(reply)
        future.add_done_callback(done)
        return result

    async def perform(self, action_id: object, value: object = None) -> ActionReply:
        """:meth:`request` awaited on an asyncio loop, with the service timeout."""
        future = self.request(action_id, value)
        try:
            return await asyncio.wait_for(asyncio.wrap_future(future), self.service_timeout_s)
        except asyncio.TimeoutError:
            return ActionReply(str(action_id), 'timeout',
                               f'no reply within {self.service_timeout_s:g} s')

    def perform_blocking(self, action_id: object, value: object = None) -> ActionReply:
        """:meth:`request` waited for on a plain thread (the Foxglove server's handlers)."""
        try:
            return self.request(action_id, value).result(timeout=self.service_timeout_s)
        except concurrent.futures.TimeoutError:
            return ActionReply(str(action_id), 'timeout',
                               f'no reply within {self.service_timeout_s:g} s')
