"""``ros2 run gastro_bags play BAG``: play a recorded run back onto its topics with its timing.

Thin shell over :mod:`gastro_bags.playback`: reads the bag with rosbags (streamed, not loaded),
publishes each message's recorded CDR bytes on its topic with the recorded QoS when its log
time is due (steady clock x ``--rate``, from ``--start-offset``; ``--loop`` starts again), and
on a sim-time bag (one that holds /clock) publishes /clock from the playback position instead
of the recorded /clock, so the console, Foxglove and the analysis nodes see the past run as if
live.

Command topics (``*/pressure_cmd``, ``*/vacuum_cmd``) are only played after the graph has been
looked at: if an actuation node there runs a hardware backend (or does not say which), play
refuses (exit 2) unless ``--allow-commands-on-hardware``; ``--skip-commands`` plays the rest.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from rcl_interfaces.srv import GetParameters
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from rosbags.highlevel import AnyReader, AnyReaderError
from rosgraph_msgs.msg import Clock as ClockMsg

from gastro_bags.playback import PlaybackClock, PlaybackError, command_refusal, is_command_topic
from gastro_bags.typesupport import jazzy_typestore
from gastro_ros.cdr import encode_clock
from gastro_ros.spin import NodeStartupError, spin_node

__all__ = ['PlayerNode', 'build_parser', 'main']

CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
TICK_S = 0.002
PARAMETER_TIMEOUT_S = 3.0
#: after the last message: time for subscribers to take what is still on its way, then reliable
#: publishers wait for every acknowledgement (a node that exits at once loses its last samples)
LINGER_S = 0.5
ACK_TIMEOUT_S = 2.0
#: topics never played: /clock is generated from the playback position when on sim time; a
#: recorder on the graph writes its own run_info into its bag
NEVER_PLAYED = ('/clock', '/rosout', '/parameter_events')
NEVER_PLAYED_SUFFIXES = ('/run_info',)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='ros2 run gastro_bags play',
        description='Play a recorded gastro run back onto its topics with its timing.')
    parser.add_argument('bag', type=Path, metavar='BAG', help='bag directory (rosbag2)')
    parser.add_argument('--rate', type=float, default=1.0, help='bag seconds per second (1)')
    parser.add_argument('--start-offset', type=float, default=0.0, metavar='S',
                        help='start this many seconds into the bag (0)')
    parser.add_argument('--loop', action='store_true', help='start again at the end')
    parser.add_argument('--clock', choices=('auto', 'on', 'off'), default='auto',
                        help='publish /clock from the playback position (auto: when the bag '
                             'holds /clock, i.e. was recorded on sim time)')
    parser.add_argument('--clock-hz', type=float, default=100.0, help='/clock rate (100)')
    parser.add_argument('--topics', nargs='+', default=None, metavar='TOPIC',
                        help='play only these topics (default: all)')
    parser.add_argument('--skip-commands', action='store_true',
                        help='do not play pressure_cmd / vacuum_cmd')
    parser.add_argument('--allow-commands-on-hardware', action='store_true',
                        help='play commands even onto a graph whose actuation node drives '
                             'hardware (the rig will follow the recording)')
    parser.add_argument('--delay', type=float, default=1.0, metavar='S',
                        help='look at the graph this long before playing (discovery) (1)')
    parser.add_argument('--wait-for-subscribers', type=int, default=0, metavar='N',
                        help='then wait until every played topic has N subscribers (0)')
    parser.add_argument('--reliable', action='store_true',
                        help='publish every topic reliable, transient local, keep all (any '
                             'subscriber still matches): nothing lost on the way to a recorder')
    return parser


def _message_class(msgtype: str) -> type:
    package, _, name = msgtype.partition('/msg/')
    try:
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError) as exc:
        raise NodeStartupError(f'type {msgtype} is not installed here ({exc})') from None


def _qos(connection: Any, *, reliable: bool) -> QoSProfile:
    """The first recorded publisher's QoS (reliability, durability), a deep queue."""
    offered = list(getattr(getattr(connection, 'ext', None), 'offered_qos_profiles', []) or [])
    reliability, durability = ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE
    if offered:
        first = offered[0]   # rosbags' Qos enums (same numbering as rmw's)
        reliability = ReliabilityPolicy(int(getattr(first.reliability, 'value',
                                                    first.reliability)))
        durability = DurabilityPolicy(int(getattr(first.durability, 'value', first.durability)))
        if reliability not in (ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT):
            reliability = ReliabilityPolicy.RELIABLE
        if durability not in (DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL):
            durability = DurabilityPolicy.VOLATILE
    if reliable:
        # keep every sample until each reader acknowledged it (a burst after a late tick must
        # not overwrite what a slow reader has not taken yet), and hand a reader whose match
        # completed after the first samples went out what it missed (transient local; a
        # volatile or best-effort subscriber still matches)
        return QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1000,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100, reliability=reliability,
                      durability=durability)


class PlayerNode(Node):
    """Plays one bag; ``outcome`` receives a refusal or failure reason."""

    def __init__(self, options: argparse.Namespace, *, outcome: list[str]) -> None:
        super().__init__('player')
        self._options = options
        self._outcome = outcome
        try:
            self._reader = AnyReader([options.bag], default_typestore=jazzy_typestore())
            self._reader.open()
        except (AnyReaderError, OSError, ValueError) as exc:
            raise NodeStartupError(f'{options.bag}: cannot read the bag ({exc})') from None
        connections = self._reader.connections
        has_clock = any(c.topic == '/clock' for c in connections)
        self._clock_on = options.clock == 'on' or (options.clock == 'auto' and has_clock)
        wanted = set(options.topics) if options.topics else None
        self._connections = [
            c for c in connections
            if c.topic not in NEVER_PLAYED and not c.topic.endswith(NEVER_PLAYED_SUFFIXES)
            and (wanted is None or c.topic in wanted)
            and not (options.skip_commands and is_command_topic(c.topic))]
        if wanted is not None and not wanted <= {c.topic for c in connections}:
            missing = sorted(wanted - {c.topic for c in connections})
            raise NodeStartupError(f'--topics: not in {options.bag}: {", ".join(missing)}')
        if not self._connections:
            raise NodeStartupError(f'{options.bag}: nothing to play')
        try:
            self._schedule = PlaybackClock(self._reader.start_time, self._reader.end_time,
                                           rate=options.rate,
                                           start_offset_s=options.start_offset)
        except PlaybackError as exc:
            raise NodeStartupError(str(exc)) from None
        if not (options.clock_hz > 0 and options.delay >= 0):
            raise NodeStartupError('--clock-hz must be > 0 and --delay >= 0')
        self._topic_publishers: dict[int, Any] = {}
        by_topic: dict[str, Any] = {}
        for connection in self._connections:
            if connection.topic not in by_topic:
                by_topic[connection.topic] = self.create_publisher(
                    _message_class(connection.msgtype), connection.topic,
                    _qos(connection, reliable=options.reliable))
            self._topic_publishers[connection.id] = by_topic[connection.topic]
        self._clock_pub = (self.create_publisher(ClockMsg, '/clock', CLOCK_QOS)
                           if self._clock_on else None)
        self._commands = any(is_command_topic(c.topic) for c in self._connections)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._created_ns = self._steady.now().nanoseconds
        self._pass_origin_ns: int | None = None
        self._messages: Iterator[tuple[Any, int, bytes]] | None = None
        self._pending: tuple[Any, int, bytes] | None = None
        self._asked: dict[str, Any] = {}
        self._asked_at_ns: int | None = None
        self._last_clock_ns: int | None = None
        self.played = 0
        self.passes = 0
        self._ended_at_ns: int | None = None
        self._timer = self.create_timer(TICK_S, self._tick, clock=self._steady)
        self.get_logger().info(
            f'play {options.bag}: {len(by_topic)} topics, '
            f'{(self._schedule.bag_end_ns - self._schedule.first_ns) * 1e-9:.2f} s at rate '
            f'{options.rate:g}{", loop" if options.loop else ""}'
            f'{", /clock" if self._clock_on else ""}')

    # -- the graph check (commands only) ------------------------------------------------------
    def _actuation_nodes(self) -> list[str]:
        return sorted(f'{ns.rstrip("/")}/{name}' for name, ns in
                      self.get_node_names_and_namespaces() if 'actuation' in name)

    def _ask_backends(self) -> None:
        for node in self._actuation_nodes():
            client = self.create_client(GetParameters, f'{node}/get_parameters')
            future = (client.call_async(GetParameters.Request(names=['backend']))
                      if client.wait_for_service(timeout_sec=0.5) else None)
            self._asked[node] = future
        self._asked_at_ns = self._steady.now().nanoseconds

    def _backends_known(self) -> dict[str, str | None] | None:
        """None while answers are still due; else every actuation node -> its backend."""
        waited_s = (self._steady.now().nanoseconds - (self._asked_at_ns or 0)) * 1e-9
        pending = [f for f in self._asked.values() if f is not None and not f.done()]
        if pending and waited_s < PARAMETER_TIMEOUT_S:
            return None
        backends: dict[str, str | None] = {}
        for node, future in self._asked.items():
            value = None
            if future is not None and future.done() and future.result() is not None:
                values = future.result().values
                if values and values[0].string_value:
                    value = values[0].string_value
            backends[node] = value
        return backends

    # -- playing ------------------------------------------------------------------------------
    def _tick(self) -> None:
        now_ns = self._steady.now().nanoseconds
        if self._ended_at_ns is not None:
            if (now_ns - self._ended_at_ns) * 1e-9 >= LINGER_S:
                self._finish('')
            return
        if self._pass_origin_ns is None:
            if (now_ns - self._created_ns) * 1e-9 < self._options.delay:
                return
            wanted = self._options.wait_for_subscribers
            if wanted > 0 and any(p.get_subscription_count() < wanted
                                  for p in set(self._topic_publishers.values())):
                return
            if self._commands:
                if self._asked_at_ns is None:
                    self._ask_backends()
                backends = self._backends_known()
                if backends is None:
                    return
                reason = command_refusal(
                    backends, allow_hardware=self._options.allow_commands_on_hardware)
                if reason:
                    self._finish(reason)
                    return
            self._begin_pass(now_ns)
        position_ns = self._schedule.position(now_ns - self._pass_origin_ns)
        while True:
            if self._pending is None:
                self._pending = next(self._messages, None)
                if self._pending is None:
                    self._end_of_bag(now_ns)
                    return
            connection, timestamp_ns, data = self._pending
            if timestamp_ns > position_ns:
                break
            self._topic_publishers[connection.id].publish(bytes(data))
            self.played += 1
            self._pending = None
        self._publish_clock(position_ns)

    def _begin_pass(self, now_ns: int) -> None:
        self._pass_origin_ns = now_ns
        self._messages = iter(self._reader.messages(
            connections=self._connections, start=self._schedule.first_ns))
        self._pending = None
        self._last_clock_ns = None
        self.passes += 1

    def _publish_clock(self, position_ns: int) -> None:
        if self._clock_pub is None:
            return
        period_ns = int(1e9 / self._options.clock_hz)
        if self._last_clock_ns is None or position_ns - self._last_clock_ns >= period_ns:
            self._clock_pub.publish(encode_clock(position_ns))
            self._last_clock_ns = position_ns

    def _end_of_bag(self, now_ns: int) -> None:
        self._publish_clock(self._schedule.bag_end_ns)
        if self._options.loop:
            self._begin_pass(now_ns)
            return
        self.get_logger().info(f'played {self.played} messages')
        print(f'play: {self.played} messages from {self._options.bag} in {self.passes} '
              f'pass(es)', flush=True)
        self._ended_at_ns = now_ns

    def _finish(self, reason: str) -> None:
        if reason:
            self._outcome.append(reason)
            self.get_logger().error(reason)
        else:
            for publisher in set(self._topic_publishers.values()):
                if publisher.qos_profile.reliability == ReliabilityPolicy.RELIABLE:
                    publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))
        self.destroy_timer(self._timer)
        self._reader.close()
        self.context.try_shutdown()


def main(args: list[str] | None = None) -> int:
    argv = sys.argv if args is None else args
    options = build_parser().parse_args(remove_ros_args(argv)[1:])
    outcome: list[str] = []
    code = spin_node(lambda: PlayerNode(options, outcome=outcome), argv)
    if outcome:
        print(f'error: {outcome[0]}', file=sys.stderr)
        return 2
    return code


if __name__ == '__main__':
    sys.exit(main())
