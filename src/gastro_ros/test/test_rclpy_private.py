"""The private rclpy APIs gastro relies on (gastro_ros.rclpy_private) exist in the pinned rclpy.

If one of these fails after an rclpy upgrade, the message names the API; the hot paths
(bursts, the recorder, the latency probe) need a replacement before anything else works.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
import rclpy
from rclpy.context import Context
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.subscription import Subscription
from std_msgs.msg import Int32

from gastro_ros.qos import COMMAND_QOS
from gastro_ros.rclpy_private import (
    PRIVATE_APIS,
    take_message,
    take_messages_lost,
    wait_for_subscriptions,
)
from gastro_testing.processes import wait_for

OWNERS = {
    'rclpy_implementation': rclpy_implementation,
    'WaitSet': getattr(rclpy_implementation, 'WaitSet', None),
    'Context': Context,
}


# Subscription.handle and EventHandler's event exist only on live entities: checked below.
@pytest.mark.parametrize('owner, attribute',
                         [api for api in PRIVATE_APIS if api[0] in OWNERS], ids=str)
def test_pinned_rclpy_offers_the_private_api(owner: str, attribute: str) -> None:
    holder = OWNERS[owner]
    assert holder is not None and hasattr(holder, attribute), (
        f'rclpy {rclpy_version()} no longer offers {owner}.{attribute}, which '
        'gastro_ros.rclpy_private relies on: replace it there')


def rclpy_version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version('ros-jazzy-rclpy')
    except PackageNotFoundError:
        return '(unknown version)'


def test_take_and_wait_work_on_a_live_subscription() -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('rclpy_private_test', context=context)
        received: list[int] = []
        subscription: Subscription = node.create_subscription(
            Int32, 'private_api_probe', received.append, COMMAND_QOS)
        assert hasattr(subscription.handle, 'take_message'), (
            'rclpy no longer offers Subscription.handle.take_message, which '
            'gastro_ros.rclpy_private relies on: replace it there')
        publisher = node.create_publisher(Int32, 'private_api_probe', COMMAND_QOS)
        assert wait_for(lambda: publisher.get_subscription_count() > 0, timeout_s=10.0)
        assert not wait_for_subscriptions(context, [subscription], 1_000_000)
        assert take_message(subscription) is None
        publisher.publish(Int32(data=7))
        assert wait_for_subscriptions(context, [subscription], 5_000_000_000)
        taken = take_message(subscription)
        assert taken is not None
        message, info = taken
        assert message.data == 7
        assert info['received_timestamp'] > 0 and info['source_timestamp'] > 0
        assert info['publication_sequence_number'] == 1  # the recorder's gap counting
        lossy = node.create_subscription(
            Int32, 'private_api_probe', received.append, COMMAND_QOS,
            event_callbacks=SubscriptionEventCallbacks(message_lost=received.append))
        assert any(hasattr(handler, '_EventHandler__event') for handler in lossy.event_handlers)
        assert take_messages_lost(lossy) == 0
        assert take_messages_lost(subscription) == 0  # no message-lost handler: 0
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    assert not wait_for_subscriptions(context, [], 0)   # a shut-down context: False at once


def test_cdr_and_stamps_import_without_rclpy() -> None:
    """The analysis uses these without ROS: they must not pull rclpy in."""
    code = ('import sys\n'
            'import gastro_ros, gastro_ros.cdr, gastro_ros.stamps, gastro_ros.topics\n'
            'bad = sorted(m for m in sys.modules if m.split(".")[0] in '
            '("rclpy", "builtin_interfaces", "rcl_interfaces"))\n'
            'assert not bad, bad\n')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
