"""Subscriptions whose messages arrive in bursts, taken together (the hot paths' receive side)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

from rclpy.context import Context
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

from gastro_ros.qos import subscription_events
from gastro_ros.rclpy_private import take_message, wait_for_subscriptions

__all__ = ['BurstSubscriptions', 'lingering_allowed', 'set_lingering_allowed',
           'wait_for_messages']

#: whether a group may linger (see :class:`BurstSubscriptions`); one switch for the process
_lingering = [True]


def set_lingering_allowed(allowed: bool) -> None:
    """Allow or forbid every group of this process to linger for more messages.

    Forbidden where the nodes that exchange the bursts share one executor thread (the
    one-process graph): a linger in one node's callback would wait for messages that only that
    same thread, busy lingering, could produce.
    """
    _lingering[0] = bool(allowed)


def lingering_allowed() -> bool:
    """See :func:`set_lingering_allowed` (allowed unless forbidden)."""
    return _lingering[0]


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
        :mod:`gastro_ros.cdr`).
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
                if (self._awaiting is None or not _lingering[0] or not self._awaiting()):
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
                taken_message = take_message(subscription)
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

    False on timeout or when the context is shut down (see
    :func:`gastro_ros.rclpy_private.wait_for_subscriptions`).
    """
    return wait_for_subscriptions(context, subscriptions, timeout_ns)
