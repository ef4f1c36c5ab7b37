"""The private rclpy APIs gastro relies on (gastro_ros.rclpy_private) exist in the pinned rclpy.

If one of these fails after an rclpy upgrade, the message names the API; the hot paths
(bursts, the recorder, the latency probe) need a replacement before anything else works.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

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


def _private_rclpy_uses(source: str) -> list[str]:
    """Where ``source`` uses a private rclpy API: an import from rclpy's C extension
    (``rclpy.impl``, ``rclpy._rclpy_pybind11``), an entity's ``handle.take_message``, or a
    name-mangled rclpy attribute (``_EventHandler__...``)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.module:
            modules = [node.module]
        elif isinstance(node, ast.Import):
            modules = [alias.name for alias in node.names]
        else:
            modules = []
        found += [f'line {node.lineno}: import {module}' for module in modules
                  if module.startswith(('rclpy.impl', 'rclpy._'))]
        if isinstance(node, ast.Attribute):
            if (node.attr == 'take_message' and isinstance(node.value, ast.Attribute)
                    and node.value.attr == 'handle'):
                found.append(f'line {node.lineno}: .handle.take_message')
            if node.attr.startswith('_EventHandler__'):
                found.append(f'line {node.lineno}: .{node.attr}')
    return found


def test_the_checker_finds_each_kind_of_private_use() -> None:
    source = ('from rclpy.impl.implementation_singleton import rclpy_implementation\n'
              'import rclpy._rclpy_pybind11\n'
              'x = subscription.handle.take_message(t, True)\n'
              'y = handler._EventHandler__event\n'
              'from rclpy.node import Node\n')
    assert len(_private_rclpy_uses(source)) == 4


def test_private_rclpy_apis_only_in_rclpy_private() -> None:
    """No package module outside gastro_ros/rclpy_private.py reaches into rclpy's privates
    (tests excepted: this one and the compatibility checks above name them on purpose)."""
    source_root = Path(__file__).resolve().parents[2]
    allowed = source_root / 'gastro_ros' / 'gastro_ros' / 'rclpy_private.py'
    offenders = {}
    for path in sorted(source_root.glob('*/*/*.py')):
        if path.parent.name == 'test' or path == allowed:
            continue
        if uses := _private_rclpy_uses(path.read_text()):
            offenders[str(path.relative_to(source_root))] = uses
    assert len(list(source_root.glob('*/*/*.py'))) > 50        # (the tree really was scanned)
    assert not offenders, offenders
