"""A recorded gastro run read into plain arrays: the input of :mod:`gastro_bags.analysis`.

Pure module (no rclpy). Reads any rosbag2 bag (MCAP or sqlite3, one or several files, or a bare
``.mcap`` / ``.db3``) through :mod:`gastro_bags.bag_reader`, messages decoded by
:mod:`gastro_ros.cdr` (the high-rate types) and the Jazzy typestore. Times are the messages'
header stamps (s), never the receive time, so the figures do not depend on transport delays.

Anything wrong with the input (missing path, not a bag, truncated file, no gastro topics) raises
:class:`BagReadError` with one line naming the bag and what is wrong.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from gastro_bags.bag_reader import BagFiles, BagReadError
from gastro_bags.run_info import CUSTOM_DATA_KEY, RunInfo, RunInfoError
from gastro_bags.typesupport import jazzy_typestore
from gastro_ros.cdr import (
    decode_fluid_pressure,
    decode_joint_state,
    decode_range,
    decode_trajectory,
)
from gastro_ros.stamps import stamp_to_seconds

__all__ = [
    'BagData',
    'BagReadError',
    'CommandSeries',
    'DiagnosticRecord',
    'ReferenceMessages',
    'Series',
    'StateSeries',
    'load_bag',
]

RANGE = 'sensor_msgs/msg/Range'
TRAJECTORY = 'trajectory_msgs/msg/JointTrajectory'
JOINT_STATE = 'sensor_msgs/msg/JointState'
FLUID_PRESSURE = 'sensor_msgs/msg/FluidPressure'
DIAGNOSTICS = 'diagnostic_msgs/msg/DiagnosticArray'
STRING = 'std_msgs/msg/String'
WRENCH = 'geometry_msgs/msg/WrenchStamped'


@dataclass(frozen=True)
class Series:
    """One scalar stream: header stamps (s, sorted) and values (SI)."""

    stamps_s: np.ndarray
    values: np.ndarray

    def __len__(self) -> int:
        return int(self.stamps_s.size)


@dataclass(frozen=True)
class ReferenceMessages:
    """Every /reference message: stamp (N,), point offsets (N, P) and values (N, P, C).

    Messages with fewer points are padded with +inf offsets and NaN values.
    """

    joint_names: tuple[str, ...]
    stamps_s: np.ndarray
    offsets_s: np.ndarray
    positions_m: np.ndarray
    velocities_m_s: np.ndarray
    #: (N, P, C); NaN where a point has none
    accelerations_m_s2: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.stamps_s.size)


@dataclass(frozen=True)
class StateSeries:
    """/control/state: stamps (N,), names, position / velocity / effort (N, C)."""

    names: tuple[str, ...]
    stamps_s: np.ndarray
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    effort_n: np.ndarray

    def __len__(self) -> int:
        return int(self.stamps_s.size)


@dataclass(frozen=True)
class CommandSeries:
    """A channel's pressure_cmd (Pa >= 0) and vacuum_cmd (Pa <= 0) streams."""

    pressure: Series
    vacuum: Series


@dataclass(frozen=True)
class DiagnosticRecord:
    """One DiagnosticStatus at its array's stamp."""

    stamp_s: float
    name: str
    level: int
    message: str
    values: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class BagData:
    """A run: its streams by channel (rig order), run info and bookkeeping."""

    path: str
    namespace: str
    run_info: RunInfo
    displacement: Mapping[str, Series]
    reference: ReferenceMessages
    state: StateSeries | None
    commands: Mapping[str, CommandSeries]
    diagnostics: tuple[DiagnosticRecord, ...]
    message_count: int
    topics: tuple[str, ...]
    #: per channel, where the bag has ``<ch>/contact_force``: the outward force (N)
    contact_force: Mapping[str, Series] = field(default_factory=dict)


def _stamp(header: object) -> float:
    stamp = header.stamp  # type: ignore[attr-defined]
    return stamp_to_seconds(stamp)


def _series(pairs: list[tuple[float, float]]) -> Series:
    if not pairs:
        return Series(np.zeros(0), np.zeros(0))
    array = np.array(pairs, dtype=float)
    order = np.argsort(array[:, 0], kind='stable')
    return Series(array[order, 0], array[order, 1])


def _detect_namespace(topics: Mapping[str, str], namespace: str | None) -> str:
    if namespace is not None:
        return namespace.rstrip('/')
    candidates = sorted(topic[:-len('/reference')] for topic, msgtype in topics.items()
                        if topic.endswith('/reference') and msgtype == TRAJECTORY)
    return candidates[0] if candidates else '/gastro'


def load_bag(path: str | Path, *, channels: Sequence[str],
             namespace: str | None = None) -> BagData:
    """Read a gastro run; ``channels`` in rig order; namespace found from the reference topic."""
    bag = Path(path)
    if not bag.exists():
        raise BagReadError(f'{bag}: no such bag')
    try:
        return _load(bag, tuple(channels), namespace)
    except BagReadError:
        raise
    except (struct.error, EOFError, UnicodeDecodeError, IndexError, KeyError, ValueError,
            AssertionError, OSError, Exception) as exc:  # noqa: B014 rosbags raises many kinds
        kind = type(exc).__name__
        detail = str(exc).splitlines()[0] if str(exc) else kind
        raise BagReadError(f'{bag}: not a readable rosbag2 bag, or truncated ({kind}: '
                           f'{detail})') from None


def _load(bag: Path, channels: tuple[str, ...], namespace: str | None) -> BagData:
    typestore = jazzy_typestore()
    storage = BagFiles(bag)
    topics = dict(storage.topics)
    ns = _detect_namespace(topics, namespace)
    displacement_topics = {f'{ns}/{name}/displacement': name for name in channels}
    pressure_topics = {f'{ns}/{name}/pressure_cmd': name for name in channels}
    vacuum_topics = {f'{ns}/{name}/vacuum_cmd': name for name in channels}
    contact_topics = {f'{ns}/{name}/contact_force': name for name in channels}
    reference_topic = f'{ns}/reference'
    state_topic = f'{ns}/control/state'
    run_info_topic = f'{ns}/run_info'
    if topics.get(reference_topic) != TRAJECTORY:
        raise BagReadError(f'{bag}: no {reference_topic} ({TRAJECTORY}) in the bag; '
                           f'not a gastro run? topics: {", ".join(sorted(topics)) or "none"}')
    missing = [topic for topic in displacement_topics if topics.get(topic) != RANGE]
    if len(missing) == len(displacement_topics):
        raise BagReadError(f'{bag}: no displacement topics ({ns}/<channel>/displacement, '
                           f'{RANGE}) in the bag')
    wanted = {reference_topic, state_topic, run_info_topic, '/diagnostics',
              *displacement_topics, *pressure_topics, *vacuum_topics}
    wanted = {topic for topic in wanted if topic in topics}
    contact_topics = {topic: name for topic, name in contact_topics.items()
                      if topics.get(topic) == WRENCH}
    wanted |= set(contact_topics)

    displacement: dict[str, list[tuple[float, float]]] = {name: [] for name in channels}
    pressure: dict[str, list[tuple[float, float]]] = {name: [] for name in channels}
    vacuum: dict[str, list[tuple[float, float]]] = {name: [] for name in channels}
    contact: dict[str, list[tuple[float, float]]] = {name: [] for name in contact_topics.values()}
    reference: list[tuple[float, tuple[str, ...], list[float], list, list, list]] = []
    state: list[tuple[float, tuple[str, ...], list, list, list]] = []
    diagnostics: list[DiagnosticRecord] = []
    run_info_texts: list[str] = []
    count = 0
    deserialize = typestore.deserialize_cdr
    for topic, _log_time_ns, raw in storage.messages(wanted):
        count += 1
        if topic in displacement_topics:
            displacement[displacement_topics[topic]].append(decode_range(raw))
        elif topic == reference_topic:
            reference.append(decode_trajectory(raw))
        elif topic == state_topic:
            state.append(decode_joint_state(raw))
        elif topic in pressure_topics:
            pressure[pressure_topics[topic]].append(decode_fluid_pressure(raw))
        elif topic in vacuum_topics:
            vacuum[vacuum_topics[topic]].append(decode_fluid_pressure(raw))
        elif topic in contact_topics:
            msg = deserialize(raw, WRENCH)
            contact[contact_topics[topic]].append((_stamp(msg.header), msg.wrench.force.x))
        elif topic == '/diagnostics':
            msg = deserialize(raw, DIAGNOSTICS)
            stamp = _stamp(msg.header)
            for status in msg.status:
                level = status.level
                diagnostics.append(DiagnosticRecord(
                    stamp, status.name, int(level[0] if isinstance(level, bytes) else level),
                    status.message, {kv.key: kv.value for kv in status.values}))
        elif topic == run_info_topic:
            run_info_texts.append(deserialize(raw, STRING).data)
    custom = _custom_data(bag)
    if not reference:
        raise BagReadError(f'{bag}: {reference_topic} has no messages')
    if not any(displacement.values()):
        raise BagReadError(f'{bag}: the displacement topics have no messages')
    run_info = _run_info(bag, custom, run_info_texts)
    return BagData(
        path=str(bag), namespace=ns, run_info=run_info,
        displacement={name: _series(pairs) for name, pairs in displacement.items()},
        reference=_reference(bag, reference, channels),
        state=_state(state),
        commands={name: CommandSeries(_series(pressure[name]), _series(vacuum[name]))
                  for name in channels},
        diagnostics=tuple(sorted(diagnostics, key=lambda record: record.stamp_s)),
        message_count=count, topics=tuple(sorted(topics)),
        contact_force={name: _series(pairs) for name, pairs in contact.items()})


def _custom_data(bag: Path) -> Mapping[str, str]:
    """metadata.yaml's custom_data (a bare storage file has none: the run_info topic tells)."""
    metadata = bag / 'metadata.yaml'
    if not metadata.is_file():
        return {}
    document = yaml.safe_load(metadata.read_text(encoding='utf-8')) or {}
    info = document.get('rosbag2_bagfile_information', {}) if isinstance(document, dict) else {}
    custom = info.get('custom_data') if isinstance(info, dict) else None
    return custom if isinstance(custom, dict) else {}


def _run_info(bag: Path, custom: Mapping[str, str] | None,
              texts: list[str]) -> RunInfo:
    text = (custom or {}).get(CUSTOM_DATA_KEY) or (texts[0] if texts else '')
    if not text:
        return RunInfo()
    try:
        return RunInfo.from_json(text)
    except RunInfoError as exc:
        raise BagReadError(f'{bag}: {exc}') from None


def _reference(bag: Path, messages: list, channels: tuple[str, ...]) -> ReferenceMessages:
    names = messages[0][1]
    unknown = [name for name in channels if name not in names]
    if unknown:
        raise BagReadError(f'{bag}: the reference has no joint(s) {", ".join(unknown)} '
                           f'(joint_names: {", ".join(names)})')
    column = [names.index(name) for name in channels]
    messages = sorted(messages, key=lambda item: item[0])
    points = max(len(item[2]) for item in messages)
    count = len(messages)
    offsets = np.full((count, points), np.inf)
    positions = np.full((count, points, len(channels)), np.nan)
    velocities = np.full((count, points, len(channels)), np.nan)
    accelerations = np.full((count, points, len(channels)), np.nan)
    for row, (_, joint_names, times, pos, vel, acc) in enumerate(messages):
        if joint_names != names:
            raise BagReadError(f'{bag}: reference joint_names change within the run')
        offsets[row, :len(times)] = times
        for point, (p, v, a) in enumerate(zip(pos, vel, acc)):
            if len(p):
                positions[row, point] = np.asarray(p, dtype=float)[column]
            if len(v):
                velocities[row, point] = np.asarray(v, dtype=float)[column]
            if len(a):
                accelerations[row, point] = np.asarray(a, dtype=float)[column]
    return ReferenceMessages(tuple(channels), np.array([item[0] for item in messages]),
                             offsets, positions, velocities, accelerations)


def _state(messages: list) -> StateSeries | None:
    if not messages:
        return None
    messages = sorted(messages, key=lambda item: item[0])
    names = messages[0][1]
    rows = [item for item in messages if item[1] == names]

    def matrix(index: int) -> np.ndarray:
        width = len(names)
        return np.array([np.asarray(item[index], dtype=float) if len(item[index]) == width
                         else np.full(width, np.nan) for item in rows])
    return StateSeries(tuple(names), np.array([item[0] for item in rows]), matrix(2),
                       matrix(3), matrix(4))

