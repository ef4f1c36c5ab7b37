"""The hot-path CDR encoders against rclpy: its deserializer reads our bytes back to the same
message, and our bytes equal its serialize_message output wherever that is not padding (rclpy
leaves alignment padding uninitialised, so those bytes are not compared)."""

import math

import numpy as np
import pytest
from builtin_interfaces.msg import Duration, Time
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from gastro_ros.cdr import (
    CdrError,
    decode_fluid_pressure,
    decode_fluid_pressure_ns,
    decode_range,
    decode_range_ns,
    decode_range_reading_ns,
    encode_clock,
    encode_fluid_pressure,
    encode_joint_state,
    encode_joint_trajectory,
    encode_range,
    header_stamp_ns,
)

# frame ids of every length mod 8, so each alignment case after the string is exercised
FRAMES = ['', 'a', 'ab', 'abc', 'pa1', 'frame', 'gastro', 'antrum_', 'ta3_proximity']
STAMP_NS = 12_345_678_901


def _header(frame: str) -> Header:
    return Header(stamp=Time(sec=12, nanosec=345_678_901), frame_id=frame)


def _same_bytes(ours: bytes, message: object) -> None:
    theirs = serialize_message(message)
    # rclpy's buffer may run on past the last field (its allocation, not message bytes)
    assert len(ours) <= len(theirs)
    differing = [i for i, (a, b) in enumerate(zip(ours, theirs)) if a != b]
    # a difference may only be padding, which we write as zero
    assert all(ours[i] == 0 for i in differing), differing


@pytest.mark.parametrize('frame', FRAMES)
def test_range_is_rclpy_bytes(frame):
    message = Range(header=_header(frame), radiation_type=Range.INFRARED, field_of_view=0.25,
                    min_range=0.0, max_range=0.018, range=0.0123, variance=1e-8)
    ours = encode_range(STAMP_NS, frame, radiation_type=Range.INFRARED, field_of_view=0.25,
                        min_range=0.0, max_range=0.018, range_m=0.0123, variance=1e-8)
    _same_bytes(ours, message)
    # float32 fields: compare with rclpy's own round trip (which rounds them the same way)
    assert deserialize_message(ours, Range) == deserialize_message(
        serialize_message(message), Range)
    assert header_stamp_ns(ours) == STAMP_NS
    assert decode_range(ours)[1] == pytest.approx(0.0123, rel=1e-7)
    assert decode_range_ns(ours) == (STAMP_NS, decode_range(ours)[1])
    # the reading with its valid range, against rclpy's own deserializer of rclpy's bytes
    theirs = deserialize_message(serialize_message(message), Range)
    assert decode_range_reading_ns(serialize_message(message)) == (
        STAMP_NS, theirs.range, theirs.min_range, theirs.max_range)


@pytest.mark.parametrize('frame', FRAMES)
def test_fluid_pressure_is_rclpy_bytes(frame):
    message = FluidPressure(header=_header(frame), fluid_pressure=-41234.5, variance=2.0)
    ours = encode_fluid_pressure(STAMP_NS, frame, -41234.5, 2.0)
    _same_bytes(ours, message)
    assert deserialize_message(ours, FluidPressure) == message
    assert decode_fluid_pressure(ours) == (pytest.approx(12.345678901, abs=1e-9), -41234.5)
    assert decode_fluid_pressure_ns(ours) == (STAMP_NS, -41234.5)


@pytest.mark.parametrize('frame', FRAMES)
@pytest.mark.parametrize('names', [[], ['pa1'], ['pa1', 'pa2', 'ma1', 'ma2', 'ta1', 'ta2', 'ta3'],
                                   ['a', 'bb', 'ccc', 'dddd', 'eeeee']])
def test_joint_state_is_rclpy_bytes(frame, names):
    count = len(names)
    position = [0.001 * (i + 1) for i in range(count)]
    velocity = [-0.5 * i for i in range(count)]
    effort = [math.pi * i for i in range(count)] if count != 1 else []  # an empty one too
    message = JointState(header=_header(frame), name=names, position=position,
                         velocity=velocity, effort=effort)
    ours = encode_joint_state(STAMP_NS, frame, names, position, velocity, effort)
    _same_bytes(ours, message)
    assert deserialize_message(ours, JointState) == message


@pytest.mark.parametrize('frame', ['', 'abc', 'antrum_'])
@pytest.mark.parametrize('names', [[], ['pa1'], ['pa1', 'pa2', 'ma1', 'ma2', 'ta1', 'ta2', 'ta3']])
@pytest.mark.parametrize('points', [0, 1, 21])
def test_joint_trajectory_is_rclpy_bytes(frame, names, points):
    rng = np.random.default_rng(points + len(names))
    values = [rng.normal(size=(points, len(names))) for _ in range(3)]
    offsets_ns = [k * 50_000_000 + 7 * k for k in range(points)]
    if points:
        offsets_ns[-1] += 3_000_000_000          # a whole second in time_from_start too
    message = JointTrajectory(header=_header(frame), joint_names=names)
    for index, offset_ns in enumerate(offsets_ns):
        message.points.append(JointTrajectoryPoint(
            positions=values[0][index].tolist(), velocities=values[1][index].tolist(),
            accelerations=values[2][index].tolist(),
            time_from_start=Duration(sec=offset_ns // 10 ** 9, nanosec=offset_ns % 10 ** 9)))
    ours = encode_joint_trajectory(STAMP_NS, frame, names, offsets_ns, *values)
    _same_bytes(ours, message)
    assert deserialize_message(ours, JointTrajectory) == message


def test_clock_is_rclpy_bytes():
    ours = encode_clock(STAMP_NS)
    _same_bytes(ours, Clock(clock=Time(sec=12, nanosec=345_678_901)))
    assert deserialize_message(ours, Clock).clock == Time(sec=12, nanosec=345_678_901)


def test_bad_stamps_and_bytes_are_errors():
    with pytest.raises(CdrError, match='negative'):
        encode_clock(-1)
    with pytest.raises(CdrError, match='Header'):
        header_stamp_ns(b'\x00\x01\x00\x00')
    with pytest.raises(CdrError, match='Header'):
        header_stamp_ns(b'\x07\x07' + bytes(20))
