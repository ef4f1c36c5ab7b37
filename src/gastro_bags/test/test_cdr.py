"""The fast CDR decoders against rosbags' and rclpy's deserializers, on bytes made by rclpy and
by rosbags. (rclpy's serialize_message may append a few bytes after the message, which rosbags
refuses for some types, so the sequence types are checked against rclpy's own deserializer.)"""

import numpy as np
import pytest
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Vector3, Wrench, WrenchStamped
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from gastro_bags.typesupport import jazzy_typestore
from gastro_ros.cdr import (
    CdrError,
    decode_fluid_pressure,
    decode_joint_state,
    decode_range,
    decode_trajectory,
    decode_wrench_force_x,
)

STORE = jazzy_typestore()
# frame ids of every length mod 8, so each alignment case after the string is exercised
FRAMES = ['', 'a', 'ab', 'abc', 'pa1', 'frame', 'gastro', 'antrum_', 'ta3/displacement']


def _header(frame: str, sec: int = 12, nanosec: int = 345_678_901) -> Header:
    return Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=frame)


@pytest.mark.parametrize('frame', FRAMES)
def test_range_from_rclpy_bytes(frame):
    message = Range(header=_header(frame), radiation_type=1, field_of_view=0.25,
                    min_range=0.001, max_range=0.018, range=0.0123)
    raw = serialize_message(message)
    expected = STORE.deserialize_cdr(raw, 'sensor_msgs/msg/Range')
    stamp, value = decode_range(raw)
    assert stamp == pytest.approx(12.345678901, abs=1e-9)
    assert value == expected.range
    assert value == pytest.approx(0.0123, rel=1e-6)


@pytest.mark.parametrize('frame', FRAMES)
def test_fluid_pressure_from_rclpy_bytes(frame):
    message = FluidPressure(header=_header(frame), fluid_pressure=-41234.5, variance=2.0)
    stamp, value = decode_fluid_pressure(serialize_message(message))
    assert (stamp, value) == (pytest.approx(12.345678901, abs=1e-9), -41234.5)


@pytest.mark.parametrize('frame', FRAMES)
def test_contact_force_from_rclpy_bytes(frame):
    message = WrenchStamped(header=_header(frame), wrench=Wrench(
        force=Vector3(x=1.625, y=-2.0, z=3.0), torque=Vector3(x=4.0, y=5.0, z=6.0)))
    raw = serialize_message(message)
    expected = STORE.deserialize_cdr(raw, 'geometry_msgs/msg/WrenchStamped')
    stamp, value = decode_wrench_force_x(raw)
    assert (stamp, value) == (pytest.approx(12.345678901, abs=1e-9), expected.wrench.force.x)
    assert value == 1.625
    with pytest.raises(CdrError, match='truncated'):
        decode_wrench_force_x(raw[:len(raw) - 48 - 4])


@pytest.mark.parametrize('frame', FRAMES[:4])
def test_joint_state_from_rclpy_bytes(frame):
    names = ['pa1', 'pa2', 'ma1', 'ma2', 'ta1', 'ta2', 'ta3']
    message = JointState(header=_header(frame), name=names,
                         position=[0.001 * i for i in range(7)], velocity=[],
                         effort=[-1.5 + i for i in range(7)])
    raw = serialize_message(message)
    expected = deserialize_message(raw, JointState)
    stamp, decoded_names, position, velocity, effort = decode_joint_state(raw)
    assert decoded_names == tuple(expected.name) == tuple(names)
    np.testing.assert_array_equal(position, expected.position)
    assert velocity.size == 0
    np.testing.assert_array_equal(effort, expected.effort)


@pytest.mark.parametrize('frame', FRAMES[:5])
def test_trajectory_from_rclpy_bytes(frame):
    names = ['pa1', 'pa2', 'ma1']
    points = [JointTrajectoryPoint(
        positions=[0.006 + k * 1e-4 + j * 1e-5 for j in range(3)],
        velocities=[] if k == 2 else [1e-3 * k] * 3, accelerations=[0.0] * 3, effort=[],
        time_from_start=Duration(sec=k // 2, nanosec=(k % 2) * 500_000_000)) for k in range(5)]
    raw = serialize_message(JointTrajectory(header=_header(frame), joint_names=names,
                                            points=points))
    expected = deserialize_message(raw, JointTrajectory)
    stamp, decoded_names, offsets, positions, velocities, accelerations = decode_trajectory(raw)
    assert decoded_names == tuple(names)
    assert offsets == pytest.approx([0.0, 0.5, 1.0, 1.5, 2.0])
    for k, point in enumerate(expected.points):
        np.testing.assert_array_equal(positions[k], point.positions)
        np.testing.assert_array_equal(velocities[k], point.velocities)
        np.testing.assert_array_equal(accelerations[k], point.accelerations)


def test_rosbags_serialized_bytes_decode_the_same():
    types = STORE.types
    message = types['sensor_msgs/msg/Range'](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=3, nanosec=7), frame_id='xy'),
        radiation_type=1, field_of_view=0.1, min_range=0.0, max_range=0.02, range=0.5,
        variance=0.0)
    raw = STORE.serialize_cdr(message, 'sensor_msgs/msg/Range')
    assert decode_range(raw) == (pytest.approx(3.000000007), 0.5)


def test_truncated_and_foreign_bytes_are_errors():
    raw = serialize_message(Range(header=_header('pa1'), range=0.01))
    with pytest.raises(CdrError):
        decode_range(raw[:18])
    with pytest.raises(CdrError):
        decode_range(b'\x07\x07' + raw[2:])
    state = serialize_message(JointState(header=_header(''), name=['a'], position=[1.0, 2.0]))
    with pytest.raises(CdrError):
        decode_joint_state(state[:44])
