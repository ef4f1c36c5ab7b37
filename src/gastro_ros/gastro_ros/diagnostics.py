"""Publishing a node's statuses on /diagnostics."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from gastro_ros.qos import DIAGNOSTICS_QOS

__all__ = ['DiagnosticItem', 'DiagnosticsReporter']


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
