"""The executor choice (gastro_ros.spin): events executor where it is right, and what it serves."""

from __future__ import annotations

import threading

import pytest
import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Int32
from std_srvs.srv import Trigger

from gastro_ros.polled import PolledGroup
from gastro_ros.rclpy_private import take_messages
from gastro_ros.spin import (
    EXECUTOR_ENV,
    ExecutorChoiceError,
    executor_choice,
    make_executor,
    never_run_entities,
    spin_executor,
)
from gastro_testing.processes import wait_for

try:
    from rclpy.experimental import EventsExecutor  # noqa: F401 (only whether it imports)
    HAVE_EVENTS = True
except ImportError:
    HAVE_EVENTS = False


@pytest.fixture
def context():
    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)


def test_executor_choice_reads_the_environment_and_refuses_an_unknown_value() -> None:
    assert executor_choice({}) == 'auto'
    assert executor_choice({EXECUTOR_ENV: ''}) == 'auto'
    assert executor_choice({EXECUTOR_ENV: ' Single '}) == 'single'
    assert executor_choice({EXECUTOR_ENV: 'events'}) == 'events'
    with pytest.raises(ExecutorChoiceError, match=f'{EXECUTOR_ENV}=.multi.*auto, events'):
        executor_choice({EXECUTOR_ENV: 'multi'})


def test_a_node_with_polled_subscriptions_gets_the_single_threaded_executor(context) -> None:
    plain = rclpy.create_node('plain', context=context)
    polled = rclpy.create_node('polled', context=context)
    plain.create_subscription(Int32, 'open', lambda message: None, 10)
    polled.create_subscription(Int32, 'taken_by_the_node', lambda message: None, 10,
                               callback_group=PolledGroup())
    assert never_run_entities(plain) == []
    assert never_run_entities(polled) == ['subscription /taken_by_the_node']
    executor, line = make_executor([polled], context=context, choice='auto')
    assert isinstance(executor, SingleThreadedExecutor)
    assert 'single-threaded' in line and '/taken_by_the_node' in line
    executor.shutdown()
    executor, line = make_executor([plain], context=context, choice='single')
    assert isinstance(executor, SingleThreadedExecutor) and f'{EXECUTOR_ENV}=single' in line
    executor.shutdown()
    with pytest.raises(ExecutorChoiceError):
        make_executor([plain], context=context, choice='fastest')
    if HAVE_EVENTS:
        executor, line = make_executor([plain], context=context, choice='auto')
        assert not isinstance(executor, Executor)     # the C++ one
        assert line == 'executor: events (rclpy.experimental.EventsExecutor)'
        executor.shutdown()


def test_the_events_executor_would_run_a_polled_subscription(context) -> None:
    """Why a polled node never gets it: its samples would go to the callback, not the node."""
    if not HAVE_EVENTS:
        pytest.skip('this rclpy has no rclpy.experimental.EventsExecutor')
    from rclpy.experimental import EventsExecutor
    node = rclpy.create_node('polled_under_events', context=context)
    publisher = node.create_publisher(Int32, 'polled_topic', 10)
    called: list[int] = []
    subscription = node.create_subscription(
        Int32, 'polled_topic', lambda message: called.append(message.data), 10,
        callback_group=PolledGroup())
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    assert wait_for(lambda: publisher.get_subscription_count() > 0, timeout_s=10.0)
    publisher.publish(Int32(data=7))
    assert wait_for(lambda: called, timeout_s=10.0, spin=lambda t: executor.spin_once(t))
    assert called == [7] and take_messages(subscription, 10) == []
    executor.shutdown()


@pytest.mark.parametrize('choice', ['events', 'single'])
def test_spun_executor_serves_sim_time_timers_and_services_and_ends_at_shutdown(
        context, choice: str) -> None:
    if choice == 'events' and not HAVE_EVENTS:
        pytest.skip('this rclpy has no rclpy.experimental.EventsExecutor')
    node = rclpy.create_node('timed', context=context,
                             parameter_overrides=[Parameter('use_sim_time', value=True)])
    driver = rclpy.create_node('driver', context=context)
    clock_publisher = driver.create_publisher(Clock, '/clock', 10)
    fired_ns: list[int] = []
    node.create_timer(0.1, lambda: fired_ns.append(node.get_clock().now().nanoseconds))

    def answer(request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success, response.message = True, f'at {node.get_clock().now().nanoseconds}'
        return response
    node.create_service(Trigger, 'ask', answer)
    client = driver.create_client(Trigger, 'ask')
    executor, line = make_executor([node, driver], context=context, choice=choice)
    assert ('events' in line) == (choice == 'events')
    ended: list[BaseException] = []

    def spin() -> None:
        try:
            spin_executor(executor, context)
        except BaseException as exc:  # noqa: BLE001 - what ended the spin is the result
            ended.append(exc)
    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    try:
        assert wait_for(lambda: clock_publisher.get_subscription_count() > 0, timeout_s=10.0)
        published_ns = []
        for step in range(1, 101):      # 1.0 s of sim time in 10 ms steps, each one seen
            stamp_ns = step * 10_000_000
            published_ns.append(stamp_ns)
            clock_publisher.publish(Clock(clock=rclpy.time.Time(nanoseconds=stamp_ns).to_msg()))
            assert wait_for(lambda stamp_ns=stamp_ns:
                            node.get_clock().now().nanoseconds == stamp_ns, timeout_s=10.0)
        assert wait_for(lambda: len(fired_ns) >= 10, timeout_s=10.0)
        # a timer on sim time: one call per 0.1 s of the published clock, at a published time
        assert len(fired_ns) == 10
        for index, stamp_ns in enumerate(fired_ns):
            assert stamp_ns in published_ns
            assert (index + 1) * 100_000_000 <= stamp_ns < (index + 2) * 100_000_000
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(Trigger.Request())
        assert wait_for(future.done, timeout_s=10.0)
        assert future.result().success and future.result().message == 'at 1000000000'
    finally:
        rclpy.try_shutdown(context=context)
        spinner.join(timeout=30.0)
    assert not spinner.is_alive()
    assert len(ended) == 1 and isinstance(ended[0], ExternalShutdownException)
    executor.shutdown()
