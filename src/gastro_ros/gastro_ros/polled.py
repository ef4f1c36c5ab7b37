"""A callback group the executor never runs, for subscriptions a node takes itself (pure rclpy).

rclpy's executor adds an entity to its wait set only when ``callback_group.can_execute`` says
so. A subscription in a :class:`PolledGroup` never wakes the executor: its node takes the queued
samples itself (:func:`gastro_ros.rclpy_private.take_messages`), e.g. at each tick of a timer,
which spares an executor cycle per message (~0.1-0.2 ms of CPU each in rclpy).
"""

from __future__ import annotations

from rclpy.callback_groups import CallbackGroup

__all__ = ['PolledGroup']


class PolledGroup(CallbackGroup):
    """A callback group whose entities stay out of every wait set (never executed)."""

    def can_execute(self, entity: object) -> bool:
        return False

    def beginning_execution(self, entity: object) -> bool:
        return False

    def ending_execution(self, entity: object) -> None:
        pass
