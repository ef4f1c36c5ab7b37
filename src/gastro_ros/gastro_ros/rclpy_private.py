"""Every private (underscore or C-extension) rclpy API gastro uses, in one place.

rclpy's public API has no way to take the messages already queued on a subscription without
going through the executor, nor to wait on a handful of subscriptions alone; the hot paths
(bursts of 7-14 messages per 5 ms step) need both. They come from rclpy's C extension
(``rclpy.impl.implementation_singleton.rclpy_implementation``) and the ``handle`` attribute of
entities. ``test_rclpy_private.py`` checks each against the pinned rclpy and fails naming the
missing one, so an rclpy upgrade that drops one shows up there, not as an AttributeError in a
running node.
"""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import ExitStack

from rclpy.context import Context
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription

__all__ = ['PRIVATE_APIS', 'RCLError', 'take_message', 'take_messages', 'take_messages_lost',
           'wait_for_subscriptions']

#: rclpy's C-extension exception (raised e.g. by a publish on a context being shut down).
RCLError: type[Exception] = _rclpy.RCLError

#: (owner, attribute) of every private API used here, for the compatibility test.
PRIVATE_APIS: tuple[tuple[str, str], ...] = (
    ('rclpy_implementation', 'RCLError'),
    ('rclpy_implementation', 'WaitSet'),
    ('WaitSet', 'clear_entities'),
    ('WaitSet', 'add_subscription'),
    ('WaitSet', 'wait'),
    ('WaitSet', 'get_ready_entities'),
    ('Subscription.handle', 'take_message'),
    ('Context', 'handle'),
    ('EventHandler', '_EventHandler__event'),
)


def take_message(subscription: Subscription) -> tuple[object, dict] | None:
    """Take one queued message of ``subscription`` (what the executor calls), or None.

    Returns ``(message, message_info)``; the message is bytes for a ``raw`` subscription.
    ``message_info`` holds the middleware's ``source_timestamp`` and ``received_timestamp``
    (ns).
    """
    with subscription.handle:
        return subscription.handle.take_message(subscription.msg_type, subscription.raw)


def take_messages(subscription: Subscription, limit: int) -> list[tuple[object, dict]]:
    """Take up to ``limit`` queued messages of ``subscription``, oldest first (as
    :func:`take_message`, the handle entered once for the whole run)."""
    taken: list[tuple[object, dict]] = []
    with subscription.handle:
        take = subscription.handle.take_message
        msg_type, raw = subscription.msg_type, subscription.raw
        while len(taken) < limit:
            message = take(msg_type, raw)
            if message is None:
                break
            taken.append(message)
    return taken


def take_messages_lost(subscription: Subscription) -> int:
    """Messages the middleware reports lost on ``subscription`` since the last call.

    Reads its message-lost event handler (created with ``SubscriptionEventCallbacks(
    message_lost=...)``) without the executor: the handler's public API only runs inside it,
    and a polled subscription's group never runs. 0 when it has no such handler.
    """
    from rclpy.event_handler import QoSSubscriptionEventType

    lost = 0
    for handler in subscription.event_handlers:
        if handler.event_type != QoSSubscriptionEventType.RCL_SUBSCRIPTION_MESSAGE_LOST:
            continue
        event = handler._EventHandler__event  # noqa: SLF001 (no public take outside an executor)
        with event:
            status = event.take_event()
        if status is not None:
            lost += int(status.total_count_change)
    return lost


def wait_for_subscriptions(context: Context, subscriptions: Sequence[Subscription],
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
