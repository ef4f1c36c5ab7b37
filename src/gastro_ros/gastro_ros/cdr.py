"""Direct CDR encoding and decoding of gastro's high-rate message types (plain values, no objects).

Pure module (no rclpy). Two users:

* the bag analysis reads millions of messages: rosbags' generic deserializer costs 30-500 us per
  message here, these decoders a few us;
* the lockstep hot path (sim and controller exchange 7 displacements and 14 commands per 5 ms
  step) publishes and takes serialized bytes (rclpy's ``raw=True`` subscriptions, ``publish``
  of ``bytes``): rclpy's Python message classes cost ~20 us per message each way (setters with
  type checks, then conversion to C), measured against ~8 us for the same publish or take of
  bytes.

They follow the XCDR1 layout ROS 2 uses (4-byte encapsulation header, then every primitive
aligned to its size relative to the end of that header; strings are uint32 length incl. the NUL,
then the bytes). Tests check the decoders field by field against rosbags' deserializer on bytes
produced by rclpy and by rosbags, and the encoders byte for byte against rclpy's
``serialize_message``.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

from gastro_ros.stamps import ns_to_sec_nanosec, sec_nanosec_to_s

__all__ = ['CdrError', 'decode_fluid_pressure', 'decode_fluid_pressure_ns', 'decode_joint_state',
           'decode_range', 'decode_range_ns', 'decode_range_reading_ns', 'decode_trajectory',
           'decode_uint16', 'decode_wrench_force_x', 'encode_clock', 'encode_fluid_pressure',
           'encode_joint_state', 'encode_joint_trajectory', 'encode_range', 'header_stamp_ns']


class CdrError(ValueError):
    """Bytes that are not a valid CDR encoding of the expected type."""


class _Cursor:
    __slots__ = ('data', 'position', 'endian')

    def __init__(self, data: bytes | memoryview) -> None:
        if len(data) < 4:
            raise CdrError('shorter than the CDR encapsulation header')
        kind = data[1]
        if data[0] != 0 or kind not in (0, 1):
            raise CdrError(f'unsupported CDR encapsulation {bytes(data[:2]).hex()}')
        self.data = data
        self.endian = '<' if kind == 1 else '>'
        self.position = 4

    def align(self, size: int) -> None:
        offset = (self.position - 4) % size
        if offset:
            self.position += size - offset

    def unpack(self, fmt: str, size: int, align: int) -> tuple:
        self.align(align)
        values = struct.unpack_from(self.endian + fmt, self.data, self.position)
        self.position += size
        return values

    def u16(self) -> int:
        return self.unpack('H', 2, 2)[0]

    def u32(self) -> int:
        return self.unpack('I', 4, 4)[0]

    def stamp(self) -> float:
        sec, nanosec = self.unpack('iI', 8, 4)
        return sec_nanosec_to_s(sec, nanosec)

    def string(self) -> str:
        length = self.u32()
        start = self.position
        self.position += length
        if self.position > len(self.data):
            raise CdrError('string runs past the end of the message')
        return bytes(self.data[start:start + max(length - 1, 0)]).decode('utf-8')

    def skip_string(self) -> None:
        length = self.u32()
        self.position += length

    def f64_array(self) -> np.ndarray:
        count = self.u32()
        if count == 0:
            return np.zeros(0)
        self.align(8)
        end = self.position + 8 * count
        if end > len(self.data):
            raise CdrError('float64 sequence runs past the end of the message')
        values = np.frombuffer(self.data, dtype=self.endian + 'f8', count=count,
                               offset=self.position)
        self.position = end
        return values


_STAMP = {'<': struct.Struct('<iII'), '>': struct.Struct('>iII')}
_FLOAT = {'<': struct.Struct('<f'), '>': struct.Struct('>f')}
_FLOATS4 = {'<': struct.Struct('<4f'), '>': struct.Struct('>4f')}
_DOUBLE = {'<': struct.Struct('<d'), '>': struct.Struct('>d')}
_U32 = {'<': struct.Struct('<I'), '>': struct.Struct('>I')}
_DURATION = {'<': struct.Struct('<iI'), '>': struct.Struct('>iI')}


def _header(data: bytes | memoryview) -> tuple[str, int, int, int]:
    """Endianness, header stamp (sec, nanosec) and the offset just past header.frame_id."""
    if len(data) < 16 or data[0] != 0 or data[1] not in (0, 1):
        raise CdrError('not a CDR message with a std_msgs/Header')
    endian = '<' if data[1] == 1 else '>'
    sec, nanosec, length = _STAMP[endian].unpack_from(data, 4)
    return endian, sec, nanosec, 16 + length


def header_stamp_ns(data: bytes | memoryview) -> int:
    """The header stamp (integer ns) of a message whose first field is a std_msgs/Header."""
    _, sec, nanosec, _ = _header(data)
    return sec * 1_000_000_000 + nanosec


def _range(data: bytes | memoryview) -> tuple[int, int, float]:
    endian, sec, nanosec, position = _header(data)
    position += 1  # radiation_type (uint8)
    position += -(position - 4) % 4  # float32 alignment
    try:
        # field_of_view, min_range, max_range, then range
        return sec, nanosec, _FLOAT[endian].unpack_from(data, position + 12)[0]
    except struct.error:
        raise CdrError('sensor_msgs/Range truncated') from None


def _fluid_pressure(data: bytes | memoryview) -> tuple[int, int, float]:
    endian, sec, nanosec, position = _header(data)
    position += -(position - 4) % 8  # float64 alignment
    try:
        return sec, nanosec, _DOUBLE[endian].unpack_from(data, position)[0]
    except struct.error:
        raise CdrError('sensor_msgs/FluidPressure truncated') from None


def decode_range(data: bytes | memoryview) -> tuple[float, float]:
    """sensor_msgs/Range -> (header stamp s, range m)."""
    sec, nanosec, value = _range(data)
    return sec_nanosec_to_s(sec, nanosec), value


def decode_range_ns(data: bytes | memoryview) -> tuple[int, float]:
    """sensor_msgs/Range -> (header stamp ns, range m)."""
    sec, nanosec, value = _range(data)
    return sec * 1_000_000_000 + nanosec, value


def decode_range_reading_ns(data: bytes | memoryview) -> tuple[int, float, float, float]:
    """sensor_msgs/Range -> (header stamp ns, range m, min_range m, max_range m)."""
    endian, sec, nanosec, position = _header(data)
    position += 1  # radiation_type (uint8)
    position += -(position - 4) % 4  # float32 alignment
    try:
        # field_of_view, min_range, max_range, range
        _, low, high, value = _FLOATS4[endian].unpack_from(data, position)
    except struct.error:
        raise CdrError('sensor_msgs/Range truncated') from None
    return sec * 1_000_000_000 + nanosec, value, low, high


def decode_fluid_pressure(data: bytes | memoryview) -> tuple[float, float]:
    """sensor_msgs/FluidPressure -> (header stamp s, fluid_pressure Pa)."""
    sec, nanosec, value = _fluid_pressure(data)
    return sec_nanosec_to_s(sec, nanosec), value


def decode_fluid_pressure_ns(data: bytes | memoryview) -> tuple[int, float]:
    """sensor_msgs/FluidPressure -> (header stamp ns, fluid_pressure Pa)."""
    sec, nanosec, value = _fluid_pressure(data)
    return sec * 1_000_000_000 + nanosec, value


def decode_wrench_force_x(data: bytes | memoryview) -> tuple[float, float]:
    """geometry_msgs/WrenchStamped -> (header stamp s, wrench.force.x N): a channel's contact
    force (its first float64 after the header, as FluidPressure's)."""
    endian, sec, nanosec, position = _header(data)
    position += -(position - 4) % 8  # float64 alignment
    try:
        return sec_nanosec_to_s(sec, nanosec), _DOUBLE[endian].unpack_from(data, position)[0]
    except struct.error:
        raise CdrError('geometry_msgs/WrenchStamped truncated') from None


def decode_joint_state(data: bytes | memoryview
                       ) -> tuple[float, tuple[str, ...], np.ndarray, np.ndarray, np.ndarray]:
    """sensor_msgs/JointState -> (stamp, names, position, velocity, effort)."""
    cursor = _Cursor(data)
    stamp = cursor.stamp()
    cursor.skip_string()
    names = tuple(cursor.string() for _ in range(cursor.u32()))
    return stamp, names, cursor.f64_array(), cursor.f64_array(), cursor.f64_array()


def decode_trajectory(data: bytes | memoryview
                      ) -> tuple[float, tuple[str, ...], list[float], list[np.ndarray],
                                 list[np.ndarray], list[np.ndarray]]:
    """trajectory_msgs/JointTrajectory -> (stamp, joint names, point offsets s, positions,
    velocities, accelerations); a point without velocities or accelerations has empty arrays."""
    cursor = _Cursor(data)
    stamp = cursor.stamp()
    cursor.skip_string()
    names = tuple(cursor.string() for _ in range(cursor.u32()))
    point_count = cursor.u32()
    # The points are the bulk of the bytes (4 float64 sequences and a Duration each): walked
    # with local variables instead of cursor calls.
    endian = cursor.endian
    u32 = _U32[endian].unpack_from
    duration = _DURATION[endian].unpack_from
    dtype = np.dtype(endian + 'f8')
    size = len(data)
    position = cursor.position
    offsets: list[float] = []
    positions: list[np.ndarray] = []
    velocities: list[np.ndarray] = []
    accelerations: list[np.ndarray] = []
    empty = np.zeros(0)
    for _ in range(point_count):
        arrays = []
        for _ in range(4):
            position += -(position - 4) % 4
            count = u32(data, position)[0]
            position += 4
            if count:
                position += -(position - 4) % 8
                end = position + 8 * count
                if end > size:
                    raise CdrError('float64 sequence runs past the end of the message')
                arrays.append(np.frombuffer(data, dtype=dtype, count=count, offset=position))
                position = end
            else:
                arrays.append(empty)
        position += -(position - 4) % 4
        if position + 8 > size:
            raise CdrError('trajectory point runs past the end of the message')
        sec, nanosec = duration(data, position)
        position += 8
        offsets.append(sec_nanosec_to_s(sec, nanosec))
        positions.append(arrays[0])
        velocities.append(arrays[1])
        accelerations.append(arrays[2])
    return stamp, names, offsets, positions, velocities, accelerations


# ------------------------------------------------------------------------------- encoding
# Little-endian XCDR1 (encapsulation 00 01 00 00), what rclpy and rosbags write on x86 and ARM.
def decode_uint16(data: bytes | memoryview) -> int:
    """std_msgs/UInt16 -> its value (the sensors' raw_counts)."""
    try:
        return _Cursor(data).u16()
    except struct.error:
        raise CdrError('std_msgs/UInt16 cut off') from None


_ENCAPSULATION = b'\x00\x01\x00\x00'


def _split_ns(stamp_ns: int) -> tuple[int, int]:
    if stamp_ns < 0:
        raise CdrError(f'negative stamp {stamp_ns} ns')
    return ns_to_sec_nanosec(int(stamp_ns))


def _header_bytes(stamp_ns: int, frame_id: str) -> bytes:
    sec, nanosec = _split_ns(stamp_ns)
    frame = frame_id.encode('utf-8') + b'\x00'
    return _ENCAPSULATION + struct.pack('<iII', sec, nanosec, len(frame)) + frame


def _pad(buffer: bytes, alignment: int) -> bytes:
    """Zero bytes that align the next primitive (offsets count from after the encapsulation)."""
    return b'\x00' * (-(len(buffer) - 4) % alignment)


def encode_clock(stamp_ns: int) -> bytes:
    """rosgraph_msgs/Clock."""
    sec, nanosec = _split_ns(stamp_ns)
    return _ENCAPSULATION + struct.pack('<iI', sec, nanosec)


def encode_range(stamp_ns: int, frame_id: str, *, radiation_type: int, field_of_view: float,
                 min_range: float, max_range: float, range_m: float,
                 variance: float = 0.0) -> bytes:
    """sensor_msgs/Range (float32 fields, as on the wire)."""
    buffer = _header_bytes(stamp_ns, frame_id) + struct.pack('<B', radiation_type)
    buffer += _pad(buffer, 4)
    return buffer + struct.pack('<fffff', field_of_view, min_range, max_range, range_m, variance)


def encode_fluid_pressure(stamp_ns: int, frame_id: str, fluid_pressure: float,
                          variance: float = 0.0) -> bytes:
    """sensor_msgs/FluidPressure."""
    buffer = _header_bytes(stamp_ns, frame_id)
    buffer += _pad(buffer, 8)
    return buffer + struct.pack('<dd', fluid_pressure, variance)


def encode_joint_trajectory(stamp_ns: int, frame_id: str, joint_names: Sequence[str],
                            offsets_ns: Sequence[int], positions: np.ndarray,
                            velocities: np.ndarray, accelerations: np.ndarray) -> bytes:
    """trajectory_msgs/JointTrajectory: one point per offset (``time_from_start``), row k of
    ``positions`` / ``velocities`` / ``accelerations`` (points, joints) its values, no effort.

    What the sequencer publishes at 50 Hz (21 points): building the message classes cost ~1 ms
    per message on a loaded machine, most of the sequencer's CPU."""
    parts = bytearray(_header_bytes(stamp_ns, frame_id))
    parts += _pad(parts, 4) + struct.pack('<I', len(joint_names))
    for name in joint_names:
        encoded = name.encode('utf-8') + b'\x00'
        parts += _pad(parts, 4) + struct.pack('<I', len(encoded)) + encoded
    rows = [np.ascontiguousarray(values, dtype='<f8') for values in
            (positions, velocities, accelerations)]
    parts += _pad(parts, 4) + struct.pack('<I', len(offsets_ns))
    for index, offset_ns in enumerate(offsets_ns):
        for values in rows:
            row = values[index]
            parts += _pad(parts, 4) + struct.pack('<I', row.size)
            if row.size:
                parts += _pad(parts, 8) + row.tobytes()
        parts += _pad(parts, 4) + struct.pack('<I', 0)           # effort: empty
        parts += struct.pack('<iI', *_split_ns(offset_ns))
    return bytes(parts)


def encode_joint_state(stamp_ns: int, frame_id: str, names: Sequence[str],
                       position: Sequence[float], velocity: Sequence[float],
                       effort: Sequence[float]) -> bytes:
    """sensor_msgs/JointState."""
    parts = bytearray(_header_bytes(stamp_ns, frame_id))
    parts += _pad(parts, 4) + struct.pack('<I', len(names))
    for name in names:
        encoded = name.encode('utf-8') + b'\x00'
        parts += _pad(parts, 4) + struct.pack('<I', len(encoded)) + encoded
    for values in (position, velocity, effort):
        parts += _pad(parts, 4) + struct.pack('<I', len(values))
        if len(values):
            parts += _pad(parts, 8)
            parts += np.asarray(values, dtype='<f8').tobytes()
    return bytes(parts)
