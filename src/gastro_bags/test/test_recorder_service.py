"""The recorder's ``~/record`` service (std_srvs/SetBool): pause and resume into the same bag.

A real recorder (``ros2 run``) records an in-process publisher of numbered displacements; the bag
read back with rosbags must hold two contiguous runs of numbers with the paused stretch missing.
"""

import signal
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import Range
from std_srvs.srv import SetBool

from gastro_bags.typesupport import jazzy_typestore
from gastro_ros.qos import SENSOR_QOS
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros


def test_record_service_pauses_and_resumes_into_the_same_bag(tmp_path):
    env = isolated_ros_env()
    bag = tmp_path / 'bag'
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('numbered', namespace='/gastro', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    publisher = node.create_publisher(Range, 'pa1/displacement', SENSOR_QOS)
    counter = [0]

    def tick():
        message = Range()
        message.header.stamp = node.get_clock().now().to_msg()
        message.range = float(counter[0])
        publisher.publish(message)
        counter[0] += 1
    node.create_timer(0.005, tick)
    client = node.create_client(SetBool, '/gastro/recorder/record')

    def spin(seconds):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.002)

    def call(data):
        future = client.call_async(SetBool.Request(data=data))
        assert wait_for(future.done, timeout_s=10.0,
                        spin=lambda t: executor.spin_once(timeout_sec=t))
        return future.result()

    process = NodeProcess('gastro_bags', 'recorder', '--ros-args', '-r', '__ns:=/gastro',
                          '-p', f'output:={bag}', env=env, log_path=tmp_path / 'rec.log').start()
    try:
        assert wait_for(lambda: publisher.get_subscription_count() > 0 and
                        client.service_is_ready(), timeout_s=30.0,
                        spin=lambda t: executor.spin_once(timeout_sec=t)), process.output()
        spin(1.0)
        reply = call(False)
        assert reply.success and reply.message.startswith('paused'), reply.message
        paused_at = counter[0]
        again = call(False)
        assert not again.success and again.message == 'already paused'
        spin(1.0)
        resumed_at = counter[0]
        reply = call(True)
        assert reply.success and reply.message.startswith('recording to'), reply.message
        spin(1.0)
    finally:
        assert process.stop(signal.SIGINT) == 0, process.output()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)

    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        values = [int(reader.deserialize(raw, c.msgtype).range)
                  for c, _, raw in reader.messages() if c.topic == '/gastro/pa1/displacement']
    jumps = [(a, b) for a, b in zip(values, values[1:]) if b != a + 1]
    assert len(jumps) == 1, f'expected one paused stretch, got jumps {jumps[:5]}'
    last_before, first_after = jumps[0]
    # the stretch missing is the paused one (give or take what was in flight at each reply)
    assert last_before <= paused_at + 20
    assert first_after >= resumed_at - 20
    assert first_after - last_before > 0.5 * (resumed_at - paused_at)
    assert values[-1] > first_after + 50, 'nothing recorded after resuming'
