"""Relative topic names of the per-channel streams (the graph runs in namespace ``/gastro``).

Pure module (no rclpy): the bag analysis finds its topics with the same functions.
"""

from __future__ import annotations

__all__ = ['contact_force_estimated_topic', 'contact_force_topic', 'displacement_topic',
           'pressure_cmd_topic', 'raw_counts_topic', 'vacuum_cmd_topic']


def displacement_topic(channel: str) -> str:
    """Relative topic of a channel's displacement (sensor_msgs/Range)."""
    return f'{channel}/displacement'


def raw_counts_topic(channel: str) -> str:
    """Relative topic of a channel's raw proximity counts (for calibration)."""
    return f'{channel}/raw_counts'


def pressure_cmd_topic(channel: str) -> str:
    """Relative topic of a channel's pressure command (sensor_msgs/FluidPressure, Pa >= 0)."""
    return f'{channel}/pressure_cmd'


def vacuum_cmd_topic(channel: str) -> str:
    """Relative topic of a channel's vacuum command (sensor_msgs/FluidPressure, Pa <= 0)."""
    return f'{channel}/vacuum_cmd'


def contact_force_topic(channel: str) -> str:
    """Relative topic of a channel's contact force (geometry_msgs/WrenchStamped, force.x
    outward, N): one publisher per channel, the sensors node where the rig file gives the
    channel a ``force_sensor``, else the ``contact_force`` node's estimate (docs/contact.md)."""
    return f'{channel}/contact_force'


def contact_force_estimated_topic(channel: str) -> str:
    """Relative topic of a channel's estimated contact force (the ``contact_force`` node, every
    channel, measured or not: beside a force sensor it is what the estimate is checked by)."""
    return f'{channel}/contact_force/estimated'
