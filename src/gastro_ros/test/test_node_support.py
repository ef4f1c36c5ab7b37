"""Shared node support: diagnostics levels, stamps, the one-line startup error."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from std_msgs.msg import Int32

from gastro_description.diagnostics import CONDITION_KEY, Condition, Level
from gastro_ros.bursts import BurstSubscriptions
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.qos import COMMAND_QOS
from gastro_ros.stamps import seconds_to_stamp, stamp_to_seconds
from gastro_testing.processes import wait_for


def test_stamp_round_trip() -> None:
    stamp = seconds_to_stamp(12.345678901)
    assert (stamp.sec, stamp.nanosec) == (12, 345678901)
    assert stamp_to_seconds(stamp) == 12.345678901


def test_diagnostics_accepts_int_and_message_levels() -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('diag_probe', context=context)
        listener = rclpy.create_node('diag_listener', context=context)
        received: list[DiagnosticArray] = []
        listener.create_subscription(DiagnosticArray, '/diagnostics', received.append, 10)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        executor.add_node(listener)
        reporter = DiagnosticsReporter(node, period_s=10.0)
        assert wait_for(lambda: node.count_subscribers('/diagnostics') > 0, timeout_s=5.0)
        reporter.set('a', Level.WARN, 'int level', [('k', 1)])
        reporter.set('b', DiagnosticStatus.ERROR, 'bytes level')
        assert wait_for(lambda: any(len(a.status) == 2 for a in received), timeout_s=5.0,
                        spin=lambda t: executor.spin_once(timeout_sec=t))
        statuses = {s.name: s for s in [a for a in received if len(a.status) == 2][0].status}
        assert statuses['a'].level == DiagnosticStatus.WARN
        assert statuses['b'].level == DiagnosticStatus.ERROR
        assert [(v.key, v.value) for v in statuses['a'].values] == [('k', '1')]
        assert [(v.key, v.value) for v in statuses['b'].values] == []
        executor.shutdown()
    finally:
        rclpy.try_shutdown(context=context)


def test_diagnostics_publish_on_a_level_change_not_on_every_new_value() -> None:
    """diagnostic_updater's convention: a moving value waits for the 1 Hz publication."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('diag_rate_probe', context=context)
        reporter = DiagnosticsReporter(node, period_s=3600.0)   # no periodic one in this test
        reporter.set('x', Level.OK, 'tracking', [('age_s', 0.0)])
        assert reporter.published_arrays == 1                  # a new status: at once
        for tick in range(1, 500):                            # 500 ticks of moving values
            reporter.set('x', Level.OK, f'tracking {tick}', [('age_s', tick)])
        assert reporter.published_arrays == 1
        reporter.set('x', Level.WARN, 'stale', [('age_s', 0.3)],
                     condition=Condition.STALE)
        assert reporter.published_arrays == 2                  # the level changed: at once
        reporter.set('x', Level.WARN, 'stale', [('age_s', 0.4)],
                     condition=Condition.STALE)
        assert reporter.published_arrays == 2
        reporter.set('x', Level.WARN, 'refused', condition=Condition.REFUSED)
        assert reporter.published_arrays == 3                  # the condition changed
        item = reporter._items['x']
        assert item.values[0] == (CONDITION_KEY, Condition.REFUSED)
        reporter.set('y', Level.OK, 'fine')
        assert reporter._items['y'].values == ((CONDITION_KEY, Condition.OK),)
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


@contextmanager
def _sender_and_receiver(name: str) -> Iterator[tuple[Node, Node, SingleThreadedExecutor]]:
    """Two nodes in a context of their own; the executor spins the receiver only."""
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        sender = rclpy.create_node(f'{name}_sender', context=context)
        receiver = rclpy.create_node(f'{name}_receiver', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(receiver)
        yield sender, receiver, executor
        executor.shutdown()
    finally:
        rclpy.try_shutdown(context=context)


def _publishers_matched(sender: Node, topics: Iterable[str]) -> list[Publisher]:
    publishers = [sender.create_publisher(Int32, topic, COMMAND_QOS) for topic in topics]
    assert wait_for(lambda: all(p.get_subscription_count() == 1 for p in publishers),
                    timeout_s=5.0)
    return publishers


def test_burst_subscriptions_deliver_every_message_in_order_per_topic() -> None:
    with _sender_and_receiver('burst') as (sender, receiver, executor):
        group = BurstSubscriptions(receiver)
        received: dict[str, list[int]] = {'a': [], 'b': [], 'c': []}
        for topic in received:
            group.create(Int32, f'burst/{topic}', lambda m, t=topic: received[t].append(m.data),
                         COMMAND_QOS)
        publishers = _publishers_matched(sender, [f'burst/{t}' for t in received])
        for value in range(8):  # within the depth-10 history, so nothing may be dropped
            for publisher in publishers:
                publisher.publish(Int32(data=value))
        rounds = [0]

        def spin(timeout: float) -> None:
            rounds[0] += 1
            executor.spin_once(timeout_sec=timeout)
        assert wait_for(lambda: all(len(v) == 8 for v in received.values()), timeout_s=5.0,
                        spin=spin)
        assert all(values == list(range(8)) for values in received.values()), received
        # 24 messages in far fewer executor rounds than one per message
        assert rounds[0] < 24, rounds[0]


def test_burst_subscriptions_linger_for_the_rest_of_a_burst_within_one_callback() -> None:
    with _sender_and_receiver('linger') as (sender, receiver, executor):
        received: list[int] = []
        group = BurstSubscriptions(receiver, awaiting=lambda: len(received) < 6, linger_s=5.0)
        group.create(Int32, 'linger/a', lambda m: received.append(m.data), COMMAND_QOS)
        group.create(Int32, 'linger/b', lambda m: received.append(m.data), COMMAND_QOS,
                     channel_index=1)
        publishers = _publishers_matched(sender, ['linger/a', 'linger/b'])

        def rest_of_burst() -> None:
            for value in range(1, 6):
                time.sleep(0.02)
                publishers[value % 2].publish(Int32(data=value))
        publishers[0].publish(Int32(data=0))
        later = threading.Thread(target=rest_of_burst)
        later.start()
        # One executor round: the first message's callback waits for the five that follow.
        executor.spin_once(timeout_sec=5.0)
        later.join()
        assert sorted(received) == list(range(6)), received
        # Not awaiting any more: the next round returns at once with nothing to take.
        started = time.monotonic()
        executor.spin_once(timeout_sec=0.0)
        assert time.monotonic() - started < 1.0
