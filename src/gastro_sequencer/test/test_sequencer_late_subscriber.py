"""A subscriber that matches after the last tick gets the latest reference at once.

On sim time only the simulator moves the clock: in a lockstep run that waits for its controller,
the sequencer's next tick may never come. A controller that discovered the sequencer late must
still get a reference, as a transient-local topic would give it (the contract keeps the topic
volatile, so any subscriber can connect).
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import JointTrajectory

from gastro_description.rig import load_rig
from gastro_ros.qos import REFERENCE_QOS
from gastro_ros.stamps import seconds_to_stamp
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros


def _stamp_ns(msg: JointTrajectory) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def test_a_late_subscriber_gets_the_latest_reference_on_a_stalled_clock(tmp_path: Path) -> None:
    env = isolated_ros_env()
    process = NodeProcess('gastro_sequencer', 'sequencer', '--ros-args', '-r', '__ns:=/gastro',
                          '-p', 'use_sim_time:=true', '-p', 'autostart:=true',
                          env=env, log_path=tmp_path / 'sequencer.log').start()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('late_subscriber_probe', namespace='/gastro', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spin = lambda t: executor.spin_once(timeout_sec=t)   # noqa: E731
    try:
        clock_pub = node.create_publisher(Clock, '/clock', 10)
        early: list[JointTrajectory] = []
        node.create_subscription(JointTrajectory, 'reference', early.append, REFERENCE_QOS)
        assert wait_for(lambda: clock_pub.get_subscription_count() > 0, timeout_s=20.0,
                        spin=spin), process.output()
        # the clock runs to 5 s (the sequencer ticks on it), then stops
        t_ns = 4_000_000_000
        while t_ns <= 5_000_000_000:
            clock_pub.publish(Clock(clock=seconds_to_stamp(t_ns * 1e-9)))
            spin(0.005)
            t_ns += 5_000_000
        assert wait_for(lambda: any(_stamp_ns(m) > 4_500_000_000 for m in early),
                        timeout_s=20.0, spin=spin), 'the sequencer never ticked on /clock'
        settle = time.monotonic() + 0.5      # what was still on its way
        while time.monotonic() < settle:
            spin(0.05)
        latest = max(_stamp_ns(m) for m in early)
        assert latest <= 5_000_000_000

        # the clock stands still: no tick can publish; a new subscriber still gets the latest
        late: list[JointTrajectory] = []
        node.create_subscription(JointTrajectory, 'reference', late.append, REFERENCE_QOS)
        assert wait_for(lambda: len(late) > 0, timeout_s=20.0, spin=spin), process.output()
        assert _stamp_ns(late[0]) == latest
        assert list(late[0].joint_names) == list(load_rig().channel_names)
        assert late[0].points == next(m for m in early if _stamp_ns(m) == latest).points
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        process.stop()
