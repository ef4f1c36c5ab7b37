"""The QoS of every gastro topic, and the per-channel QoS-event handler choice."""

from __future__ import annotations

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

__all__ = [
    'COMMAND_QOS',
    'DIAGNOSTICS_QOS',
    'REFERENCE_QOS',
    'SENSOR_QOS',
    'STATE_QOS',
    'publisher_events',
    'subscription_events',
]

#: displacement and raw counts: best effort, keep the newest (sensor-data QoS).
SENSOR_QOS: QoSProfile = qos_profile_sensor_data
#: pressure/vacuum commands: reliable, shallow queue (an old command is worthless).
COMMAND_QOS = QoSProfile(
    depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
    durability=DurabilityPolicy.VOLATILE)
#: the reference: reliable.
REFERENCE_QOS = COMMAND_QOS
#: /gastro/control/state and other monitoring streams.
STATE_QOS = COMMAND_QOS
#: /diagnostics, as diagnostic_updater publishes it.
DIAGNOSTICS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


# rclpy gives every publisher and subscription default QoS-event handlers (incompatible QoS,
# incompatible type): two waitables each, which every executor round enters, counts, adds to its
# wait set and polls. A 200 Hz node with 14 per-channel topics spent ~15 % of its CPU there
# (py-spy). Every channel's topics are made by the same code with the same QoS, so a peer with an
# incompatible profile or type is incompatible on the first channel too: the first channel keeps
# rclpy's warnings, the others go without the handlers.
def subscription_events(channel_index: int) -> SubscriptionEventCallbacks | None:
    """rclpy's default event handlers for channel 0's subscription, none for the others."""
    return None if channel_index == 0 else SubscriptionEventCallbacks(use_default_callbacks=False)


def publisher_events(channel_index: int) -> PublisherEventCallbacks | None:
    """rclpy's default event handlers for channel 0's publisher, none for the others."""
    return None if channel_index == 0 else PublisherEventCallbacks(use_default_callbacks=False)
