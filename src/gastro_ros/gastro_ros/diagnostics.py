"""Publishing a node's statuses on /diagnostics, at diagnostic_updater's rate.

The vocabulary (levels, conditions, keys) is :mod:`gastro_description.diagnostics`. A node sets
each of its statuses as often as it likes; the reporter publishes all of them every
``PUBLISH_PERIOD_S`` (1 s) and at once when a status appears or its level or condition changes.
A new message text alone, or new values, wait for the next periodic publication, so a status
whose values move every tick costs one array per second, not one per tick.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from gastro_description.diagnostics import CONDITION_KEY, PUBLISH_PERIOD_S, Condition, Level
from gastro_ros.qos import DIAGNOSTICS_QOS

__all__ = ['DiagnosticItem', 'DiagnosticsReporter']


@dataclass(frozen=True)
class DiagnosticItem:
    """One status a node reports (one DiagnosticStatus)."""

    name: str
    level: int
    message: str
    values: tuple[tuple[str, str], ...] = ()
    condition: str | None = None


class DiagnosticsReporter:
    """Publishes a node's statuses on /diagnostics: on a level change, and at 1 Hz."""

    def __init__(self, node: Node, *, period_s: float = PUBLISH_PERIOD_S) -> None:
        self._node = node
        self._publisher = node.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        self._items: dict[str, DiagnosticItem] = {}
        self.published_arrays = 0
        self._timer = node.create_timer(period_s, self.publish)

    def set(self, name: str, level: int | bytes, message: str,
            values: Iterable[tuple[str, object]] = (), *, condition: str | None = None,
            publish_now: bool | None = None) -> None:
        """Set a status. ``condition`` (see :class:`gastro_description.diagnostics.Condition`)
        goes into the values under ``condition``; an OK status without one is ``ok``.

        Published at once when the status is new or its level or condition changed (or when
        ``publish_now`` is true; never at once when it is false).
        """
        level_value = level[0] if isinstance(level, (bytes, bytearray)) else int(level)
        if condition is None and level_value == Level.OK:
            condition = Condition.OK
        pairs = tuple((str(k), str(v)) for k, v in values)
        if condition is not None:
            pairs = ((CONDITION_KEY, condition), *pairs)
        item = DiagnosticItem(name, level_value, message, pairs, condition)
        previous = self._items.get(name)
        self._items[name] = item
        changed = previous is None or (previous.level, previous.condition) != (item.level,
                                                                              item.condition)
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
        self.published_arrays += 1
