"""gastro's ROS 2 plumbing, shared by every node: QoS, topic names, start-up and spinning,
/diagnostics publishing, burst subscriptions, the CDR fast path.

Every private rclpy API gastro relies on is in :mod:`gastro_ros.rclpy_private` (and tested
there against the pinned rclpy). :mod:`gastro_ros.cdr` and :mod:`gastro_ros.stamps` never
import rclpy: the bag analysis uses them without ROS. This ``__init__`` imports nothing.
"""
