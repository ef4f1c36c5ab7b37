"""What every gastro node shares on the ROS side: QoS, topic names, rig loading, diagnostics, main.

This is the one rclpy-importing module of gastro_description; the pure cores never import it.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from typing import TypeVar

import rclpy
from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from rclpy.subscription import Subscription
from rclpy.time import Time

from gastro_description.rig import Rig, RigDescriptionError, default_rig_file, load_rig

__all__ = [
    'COMMAND_QOS',
    'DIAGNOSTICS_QOS',
    'REFERENCE_QOS',
    'SENSOR_QOS',
    'STATE_QOS',
    'BurstSubscriptions',
    'DiagnosticItem',
    'DiagnosticsReporter',
    'NodeStartupError',
    'declare_rig',
    'displacement_topic',
    'parameter_files',
    'pressure_cmd_topic',
    'publisher_events',
    'raw_counts_topic',
    'seconds_to_stamp',
    'spin_node',
    'stamp_to_seconds',
    'subscription_events',
    'vacuum_cmd_topic',
    'wait_for_messages',
]

#: displacement and raw counts: best effort, keep the newest (sensor-data QoS).
SENSOR_QOS: QoSProfile = qos_profile_sensor_data
#: pressure/vacuum commands: reliable, shallow queue (an old command is worthless).
COMMAND_QOS = QoSProfile(
    depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
    durability=DurabilityPolicy.VOLATILE)
#: the reference: reliable.
REFERENCE_QOS = COMMAND_QOS
#: /gastro/control/state and other monitoring streams.
STATE_QOS = COMMAND_QOS
#: /diagnostics, as diagnostic_updater publishes it.
DIAGNOSTICS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)

NodeT = TypeVar('NodeT', bound=Node)


# rclpy gives every publisher and subscription default QoS-event handlers (incompatible QoS,
# incompatible type): two waitables each, which every executor round enters, counts, adds to its
# wait set and polls. A 200 Hz node with 14 per-channel topics spent ~15 % of its CPU there
# (py-spy). Every channel's topics are made by the same code with the same QoS, so a peer with an
# incompatible profile or type is incompatible on the first channel too: the first channel keeps
# rclpy's warnings, the others go without the handlers.
def subscription_events(channel_index: int) -> SubscriptionEventCallbacks | None:
    """rclpy's default event handlers for channel 0's subscription, none for the others."""
    return None if channel_index == 0 else SubscriptionEventCallbacks(use_default_callbacks=False)


def publisher_events(channel_index: int) -> PublisherEventCallbacks | None:
    """rclpy's default event handlers for channel 0's publisher, none for the others."""
    return None if channel_index == 0 else PublisherEventCallbacks(use_default_callbacks=False)


def displacement_topic(channel: str) -> str:
    """Relative topic of a channel's displacement (sensor_msgs/Range)."""
    return f'{channel}/displacement'


def raw_counts_topic(channel: str) -> str:
    """Relative topic of a channel's raw proximity counts (for calibration)."""
    return f'{channel}/raw_counts'


def pressure_cmd_topic(channel: str) -> str:
    """Relative topic of a channel's pressure command (sensor_msgs/FluidPressure, Pa >= 0)."""
    return f'{channel}/pressure_cmd'


def vacuum_cmd_topic(channel: str) -> str:
    """Relative topic of a channel's vacuum command (sensor_msgs/FluidPressure, Pa <= 0)."""
    return f'{channel}/vacuum_cmd'


def stamp_to_seconds(stamp: TimeMsg) -> float:
    """A message stamp as float seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def seconds_to_stamp(seconds: float) -> TimeMsg:
    """Float seconds as a message stamp."""
    return Time(nanoseconds=int(round(seconds * 1e9))).to_msg()


class BurstSubscriptions:
    """Subscriptions whose messages arrive in bursts (one per channel per step), taken together.

    The executor dispatches one message per round and rebuilds its wait set over every entity
    each round (~0.1-0.3 ms in rclpy): at 7 displacements or 14 commands per 5 ms step that is
    most of a node's time. Here the first callback of a burst also takes every message already
    queued on the group's subscriptions, through ``Subscription.handle.take_message`` (what the
    executor itself calls), and hands each to its handler in arrival order per subscription.

    The rest of a burst is usually still on its way (a peer publishes 14 commands over ~1 ms),
    and in a closed loop the next burst follows within a step. With ``awaiting`` (true while the
    node expects more of the group's messages: a lockstep loop, a controller ticking on
    measurements) the group then waits for them on a wait set of its own subscriptions only, for
    at most ``linger_s`` of wall time per callback, instead of going back to the executor for
    every message. The hot path then costs one small wait per burst; the node's other entities
    (timers, services, /clock, the reference) are served between lingers, at most ``linger_s``
    late.
    """

    def __init__(self, node: Node, *, limit: int = 1000,
                 awaiting: Callable[[], bool] | None = None, linger_s: float = 0.0) -> None:
        self._node = node
        self._limit = limit
        self._awaiting = awaiting
        self._linger_ns = int(linger_s * 1e9)
        self._members: list[tuple[object, Callable[[object], None]]] = []
        self._draining = False

    def create(self, msg_type: type, topic: str, handler: Callable[[object], None],
               qos: QoSProfile, *, channel_index: int = 0, raw: bool = False) -> object:
        """Create a subscription of the group; ``handler`` gets every message of ``topic``.

        ``channel_index`` > 0 drops rclpy's default QoS-event handlers (see
        :func:`subscription_events`); ``raw`` hands the handler CDR bytes (see
        :mod:`gastro_description.cdr`).
        """
        def callback(message: object) -> None:
            handler(message)
            self.drain()
        subscription = self._node.create_subscription(
            msg_type, topic, callback, qos, event_callbacks=subscription_events(channel_index),
            raw=raw)
        self._members.append((subscription, handler))
        return subscription

    def drain(self) -> int:
        """Handle every message waiting on the group now; returns how many were taken."""
        if self._draining:
            return 0
        self._draining = True
        taken = 0
        try:
            deadline_ns = time.monotonic_ns() + self._linger_ns
            while taken < self._limit:
                taken_now = self._take_all(self._limit - taken)
                taken += taken_now
                if taken_now:
                    continue
                if self._awaiting is None or not self._awaiting():
                    break
                remaining_ns = deadline_ns - time.monotonic_ns()
                if remaining_ns <= 0 or not self._wait(remaining_ns):
                    break
        finally:
            self._draining = False
        return taken

    def _take_all(self, limit: int) -> int:
        taken = 0
        busy = True
        while busy and taken < limit:
            busy = False
            for subscription, handler in self._members:
                with subscription.handle:
                    taken_message = subscription.handle.take_message(
                        subscription.msg_type, subscription.raw)
                if taken_message is not None:
                    busy = True
                    taken += 1
                    handler(taken_message[0])
        return taken

    def _wait(self, timeout_ns: int) -> bool:
        return wait_for_messages(self._node.context,
                                 [subscription for subscription, _ in self._members], timeout_ns)


def wait_for_messages(context: Context, subscriptions: Sequence[Subscription],
                      timeout_ns: int) -> bool:
    """Block until one of ``subscriptions`` has a message, on a wait set of those alone.

    False on timeout or when the context is shut down. The executor's wait set holds every
    entity of every node and is rebuilt each round; this one costs a few microseconds.
    """
    if not context.ok():
        return False
    with ExitStack() as handles:
        handles.enter_context(context.handle)
        for subscription in subscriptions:
            handles.enter_context(subscription.handle)
        wait_set = _rclpy.WaitSet(len(subscriptions), 0, 0, 0, 0, 0, context.handle)
        wait_set.clear_entities()
        for subscription in subscriptions:
            wait_set.add_subscription(subscription.handle)
        wait_set.wait(timeout_ns)
        return bool(wait_set.get_ready_entities('subscription'))


class NodeStartupError(RuntimeError):
    """A node cannot start (bad parameter, bad rig file, no device): one line, no traceback."""


def declare_rig(node: Node) -> Rig:
    """Declare ``rig_file`` and load the rig, or raise :class:`NodeStartupError`."""
    path = node.declare_parameter('rig_file', str(default_rig_file())).value
    try:
        return load_rig(path or None)
    except RigDescriptionError as exc:
        raise NodeStartupError(str(exc)) from None


@dataclass(frozen=True)
class DiagnosticItem:
    """One status a node reports (one DiagnosticStatus)."""

    name: str
    level: int
    message: str
    values: tuple[tuple[str, str], ...] = ()


class DiagnosticsReporter:
    """Publishes a node's statuses on /diagnostics, periodically and at once when one changes."""

    # DiagnosticStatus.OK etc. are one-byte ``bytes`` in rclpy; these are their int values.
    OK = DiagnosticStatus.OK[0]
    WARN = DiagnosticStatus.WARN[0]
    ERROR = DiagnosticStatus.ERROR[0]
    STALE = DiagnosticStatus.STALE[0]

    def __init__(self, node: Node, *, period_s: float = 1.0) -> None:
        self._node = node
        self._publisher = node.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self._items: dict[str, DiagnosticItem] = {}
        self._timer = node.create_timer(period_s, self.publish)

    def set(self, name: str, level: int | bytes, message: str,
            values: Iterable[tuple[str, object]] = (), *, publish_now: bool | None = None) -> None:
        """Set a status; published immediately when its level or message changed."""
        level_value = level[0] if isinstance(level, (bytes, bytearray)) else int(level)
        item = DiagnosticItem(name, level_value, message,
                              tuple((str(k), str(v)) for k, v in values))
        previous = self._items.get(name)
        self._items[name] = item
        changed = previous is None or (previous.level, previous.message) != (item.level,
                                                                              item.message)
        if publish_now if publish_now is not None else changed:
            self.publish()

    def publish(self) -> None:
        """Publish every status now."""
        array = DiagnosticArray()
        array.header.stamp = self._node.get_clock().now().to_msg()
        for item in self._items.values():
            status = DiagnosticStatus()
            status.level = bytes([item.level])
            status.name = item.name
            status.message = item.message
            status.hardware_id = self._node.get_fully_qualified_name()
            status.values = [KeyValue(key=k, value=v) for k, v in item.values]
            array.status.append(status)
        self._publisher.publish(array)


def parameter_files(args: Sequence[str]) -> list[str]:
    """The ``--params-file`` arguments of a ROS command line, in order."""
    return [args[i + 1] for i, arg in enumerate(args[:-1]) if arg == '--params-file']


def spin_node(node_factory: Callable[[], NodeT], args: Sequence[str] | None = None,
              *, on_shutdown: Callable[[NodeT], None] | None = None) -> int:
    """Init, build the node, spin until Ctrl-C / shutdown, clean up; the body of every main().

    A :class:`NodeStartupError` while building the node prints one line to stderr and returns 2.
    ``on_shutdown`` runs before the node is destroyed (actuation puts outputs safe there).
    """
    rclpy.init(args=args)
    node = None
    try:
        node = node_factory()
        rclpy.spin(node)
    except (NodeStartupError, InvalidParameterTypeException,
            InvalidParameterValueException) as exc:
        # rclpy's own exceptions come from declare_parameter (a value of the wrong type, say
        # 30 for a double, in a parameter file): name the file too, not only the key.
        message = str(exc) if isinstance(exc, NodeStartupError) else f'parameter: {exc}'
        files = parameter_files(sys.argv if args is None else args)
        if files and 'parameter' in message:
            message += f' (parameter files given: {", ".join(files)})'
        print(f'error: {message}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        # A signal that lands while rclpy prepares its next wait surfaces as an RCLError
        # ("context is not valid") instead of ExternalShutdownException: that is a shutdown too.
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            if on_shutdown is not None:
                on_shutdown(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
