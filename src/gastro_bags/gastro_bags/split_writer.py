"""A rosbag2 bag written in short splits, so that a killed recorder loses at most the last one.

Pure module (no rclpy). rosbags' Writer keeps everything it has not closed in memory (MCAP) or in
an open transaction (sqlite3), and writes metadata.yaml only at close: killed with SIGKILL, it
leaves nothing readable. This writer bounds the loss instead.

Flush policy:

* Messages go to the *current split*, one storage file in ``<bag>/.recording/<name>_<i>/``,
  written by rosbags' MCAP or sqlite3 storage plugin (the layer under rosbags' ``Writer``; see
  :class:`_OpenSplit` for why not the ``Writer`` itself).
* :meth:`SplitBagWriter.rotate` (the recorder calls it every ``split_duration_s``, ~1 s) closes the
  current split (rosbags writes its summary / commits), fsyncs it, moves its storage file to
  ``<bag>/<name>_<i>.mcap`` (or ``.db3``) and rewrites ``<bag>/metadata.yaml`` atomically
  (temporary file, fsync, rename, fsync of the directory), listing every closed split.
* So at every instant ``<bag>`` is a complete, valid multi-file rosbag2 bag of the closed splits;
  a SIGKILL (or power loss, thanks to the fsyncs) loses only the split being written, i.e. at
  most ``split_duration_s`` of messages plus the time one rotation takes.
* :meth:`SplitBagWriter.close` (clean shutdown, SIGINT/SIGTERM) closes the last split too and
  removes the staging directory.

rosbags' reader (and rosbag2's) accepts such a bag: ``relative_file_paths`` lists the splits,
every split repeats every connection with the same QoS (the reader matches connections of the
files to the metadata by topic, type and QoS), ``files`` gives each split's time range and count.
"""

from __future__ import annotations

import errno
import functools
import os
import shutil
import sqlite3
import struct
from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path

import yaml
from rosbags.interfaces import (
    Connection,
    ConnectionExtRosbag2,
    MessageDefinition,
    MessageDefinitionFormat,
    Qos,
)
from rosbags.rosbag2 import CompressionMode, StoragePlugin
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.rosbag2.storage_mcap import McapWriter, PendingChunk, write_record, write_string
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer
from rosbags.typesys.store import Typestore

__all__ = [
    'BAG_VERSION',
    'STORAGE_FORMATS',
    'BagWriteError',
    'ClosedSplit',
    'SplitBagWriter',
    'TopicSpec',
]

#: rosbag2 metadata version written (Jazzy's).
BAG_VERSION = 9
#: storage name -> (rosbags plugin, file suffix)
STORAGE_FORMATS: Mapping[str, tuple[StoragePlugin, str]] = {
    'mcap': (StoragePlugin.MCAP, '.mcap'),
    'sqlite3': (StoragePlugin.SQLITE3, '.db3'),
}
STAGING_DIR = '.recording'


class BagWriteError(RuntimeError):
    """The bag cannot be created or written (bad path, disk full, unknown type): one line."""


@dataclass(frozen=True)
class TopicSpec:
    """One recorded topic: name, ROS 2 type (``pkg/msg/Name``), offered QoS, definition."""

    topic: str
    msgtype: str
    offered_qos: tuple[Qos, ...] = ()
    msgdef: str = ''
    rihs01: str = ''


@dataclass(frozen=True)
class ClosedSplit:
    """A split on disk: its file name, time range (ns) and message counts per topic."""

    path: str
    start_ns: int
    end_ns: int
    counts: Mapping[str, int] = field(default_factory=dict)

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())


class SplitBagWriter:
    """Write raw CDR messages into a rosbag2 bag made of short, individually closed splits."""

    def __init__(self, path: str | os.PathLike[str], *, typestore: Typestore,
                 storage: str = 'mcap', custom_data: Mapping[str, str] | None = None,
                 min_free_bytes: int = 0, compress: bool = False) -> None:
        if storage not in STORAGE_FORMATS:
            raise BagWriteError(
                f'storage must be one of {", ".join(STORAGE_FORMATS)}, got {storage!r}')
        if compress and storage != 'mcap':
            raise BagWriteError('compression (zstd chunks) needs the mcap storage')
        # zstd-compressed MCAP chunks: still one plain .mcap per split that rosbag2, Foxglove
        # and the mcap library read; metadata.yaml says no file/message compression.
        self._compress = compress
        self.path = Path(path)
        self.name = self.path.name
        self.storage = storage
        self._plugin, self._suffix = STORAGE_FORMATS[storage]
        self._typestore = typestore
        self._custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._min_free_bytes = int(min_free_bytes)
        self._topics: dict[str, TopicSpec] = {}
        self._closed: list[ClosedSplit] = []
        self._writer: _OpenSplit | None = None
        self._connections: dict[str, Connection] = {}
        self._split_counts: dict[str, int] = {}
        self._split_range = [2 ** 63 - 1, 0]
        self._failed: str | None = None
        self._closed_for_good = False
        # YAML text dumped once (see _bag_information_text)
        self._fragments: dict[object, object] = {}
        self._create_directory()
        self._write_metadata()

    # ----------------------------------------------------------------- public API
    def set_custom_data(self, key: str, value: str) -> None:
        """Set one custom_data entry of metadata.yaml (written at the next rotation and close;
        each split's own embedded metadata carries what was set when it closed)."""
        self._custom_data[str(key)] = str(value)

    @property
    def topics(self) -> tuple[TopicSpec, ...]:
        return tuple(self._topics.values())

    @property
    def topics_added(self) -> Mapping[str, TopicSpec]:
        """The topics added so far, by name."""
        return self._topics

    @property
    def closed_splits(self) -> tuple[ClosedSplit, ...]:
        return tuple(self._closed)

    @property
    def pending_messages(self) -> int:
        """Messages written to the open split (lost if the process is killed now)."""
        return sum(self._split_counts.values())

    @property
    def failure(self) -> str | None:
        """Why the writer stopped (disk full, ...), or None while healthy."""
        return self._failed

    def add_topic(self, spec: TopicSpec) -> TopicSpec:
        """Register a topic; its definition comes from the typestore unless given."""
        self._check_usable()
        if spec.topic in self._topics:
            known = self._topics[spec.topic]
            if known.msgtype != spec.msgtype:
                raise BagWriteError(
                    f'topic {spec.topic} already recorded as {known.msgtype}, not {spec.msgtype}')
            return known
        if not spec.msgdef or not spec.rihs01:
            try:
                msgdef, _ = self._typestore.generate_msgdef(spec.msgtype, ros_version=2)
                rihs01 = self._typestore.hash_rihs01(spec.msgtype)
            except Exception as exc:  # rosbags raises several kinds for unknown types
                raise BagWriteError(
                    f'no message definition for {spec.msgtype} (topic {spec.topic}): {exc}'
                ) from None
            spec = TopicSpec(spec.topic, spec.msgtype, tuple(spec.offered_qos), msgdef, rihs01)
        self._topics[spec.topic] = spec
        if self._writer is not None:
            self._add_connection(spec)
        return spec

    def write(self, topic: str, timestamp_ns: int, data: bytes | memoryview) -> None:
        """Append one serialized message (receive time ``timestamp_ns``) to the open split."""
        self._check_usable()
        if topic not in self._topics:
            raise BagWriteError(f'topic {topic} was not added before writing')
        try:
            if self._writer is None:
                self._open_split()
            self._writer.write(self._connections[topic], int(timestamp_ns), data)
        except OSError as exc:
            self._fail(exc)
        self._split_counts[topic] += 1
        self._split_range[0] = min(self._split_range[0], int(timestamp_ns))
        self._split_range[1] = max(self._split_range[1], int(timestamp_ns))

    def write_many(self, topic: str, messages: Iterable[tuple[int, bytes | memoryview]]) -> int:
        """Append serialized messages ``(timestamp_ns, data)`` of one topic, in order; returns
        how many. What :meth:`write` does for each, with the per-call checks done once (the
        recorder hands over every sample a topic had queued at once)."""
        self._check_usable()
        if topic not in self._topics:
            raise BagWriteError(f'topic {topic} was not added before writing')
        count = 0
        low, high = self._split_range
        try:
            if self._writer is None:
                self._open_split()
            connection = self._connections[topic]
            write = self._writer.write
            for timestamp_ns, data in messages:
                write(connection, timestamp_ns, data)
                count += 1
                if timestamp_ns < low:
                    low = timestamp_ns
                if timestamp_ns > high:
                    high = timestamp_ns
        except OSError as exc:
            self._fail(exc)
        finally:
            if self._writer is not None:
                self._split_counts[topic] += count
                self._split_range = [low, high]
        return count

    def rotate(self) -> ClosedSplit | None:
        """Close the open split and publish it in metadata.yaml (nothing to do if empty)."""
        self._check_usable()
        if self._writer is None:
            return None
        if not any(self._split_counts.values()):
            return None
        return self._close_split()

    def close(self) -> None:
        """Close the last split and remove the staging directory (clean shutdown)."""
        if self._closed_for_good:
            return
        try:
            if self._failed is None and self._writer is not None:
                if any(self._split_counts.values()):
                    self._close_split()
                else:
                    self._abort_split()
        finally:
            self._closed_for_good = True
            if self._writer is not None:
                self._abort_split()
            shutil.rmtree(self.path / STAGING_DIR, ignore_errors=True)

    # ----------------------------------------------------------------- internals
    def _check_usable(self) -> None:
        if self._failed is not None:
            raise BagWriteError(self._failed)
        if self._closed_for_good:
            raise BagWriteError(f'bag {self.path} is closed')

    def _fail(self, exc: OSError) -> None:
        reason = os.strerror(exc.errno) if exc.errno else str(exc)
        self._failed = (f'cannot write bag {self.path}: {reason}; the bag keeps the '
                        f'{len(self._closed)} closed split(s)')
        self._abort_split()
        raise BagWriteError(self._failed) from None

    def _create_directory(self) -> None:
        if self.path.exists() and (not self.path.is_dir() or any(self.path.iterdir())):
            raise BagWriteError(f'bag path {self.path} exists already, not overwriting')
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            (self.path / STAGING_DIR).mkdir(exist_ok=True)
            probe = self.path / '.write_probe'
            probe.write_bytes(b'gastro')
            probe.unlink()
        except OSError as exc:
            reason = os.strerror(exc.errno) if exc.errno else str(exc)
            raise BagWriteError(f'cannot create bag {self.path}: {reason}') from None
        self.check_free_space()

    def check_free_space(self) -> None:
        """Stop (keeping the closed splits) when the disk has less than ``min_free_bytes``."""
        if self._min_free_bytes <= 0:
            return
        free = shutil.disk_usage(self.path).free
        if free < self._min_free_bytes:
            message = (f'not enough free space for bag {self.path}: {free / 2**20:.1f} MiB '
                       f'free, {self._min_free_bytes / 2**20:.1f} MiB required '
                       '(min_free_space_mb)')
            if self._closed or self._writer is not None:
                self._failed = f'{message}; the bag keeps the {len(self._closed)} closed split(s)'
                self._abort_split()
                raise BagWriteError(self._failed)
            raise BagWriteError(message)

    def _split_name(self, index: int) -> str:
        return f'{self.name}_{index}'

    def _open_split(self) -> None:
        self.check_free_space()
        staging = self.path / STAGING_DIR / self._split_name(len(self._closed))
        if staging.exists():
            shutil.rmtree(staging)
        try:
            writer = _OpenSplit(staging, self._plugin, compress=self._compress)
        except (OSError, sqlite3.Error) as exc:
            raise BagWriteError(f'cannot open split {staging}: {exc}') from None
        self._writer = writer
        self._connections = {}
        self._split_counts = {}
        self._split_range = [2 ** 63 - 1, 0]
        for spec in self._topics.values():
            self._add_connection(spec)

    def _add_connection(self, spec: TopicSpec) -> None:
        assert self._writer is not None
        self._connections[spec.topic] = self._writer.add_connection(spec)
        self._split_counts.setdefault(spec.topic, 0)

    def _abort_split(self) -> None:
        writer, self._writer = self._writer, None
        if writer is not None:
            try:
                writer.abort()
            except Exception:  # noqa: BLE001 - best effort on an already failed split
                pass

    def _close_split(self) -> ClosedSplit:
        assert self._writer is not None
        writer, self._writer = self._writer, None
        staging = writer.path
        file_name = self._split_name(len(self._closed)) + self._suffix
        split = ClosedSplit(file_name, self._split_range[0], self._split_range[1],
                            dict(self._split_counts))
        try:
            # rosbag2 embeds the split's own bagfile information in every storage file
            writer.close(self._bag_information_text([split]).strip())
            staged_file = writer.storage_file
            _fsync_file(staged_file)
            os.replace(staged_file, self.path / file_name)
            shutil.rmtree(staging, ignore_errors=True)
            self._closed.append(split)
            self._write_metadata()
        except OSError as exc:
            self._fail(exc)
        self._split_counts = {}
        return split

    def _metadata(self) -> dict[str, object]:
        return {'rosbag2_bagfile_information': self._bag_information(self._closed)}

    def _bag_information(self, splits: list[ClosedSplit]) -> dict[str, object]:
        """rosbag2's bagfile information for a bag made of ``splits``."""
        totals = {topic: 0 for topic in self._topics}
        for split in splits:
            for topic, count in split.counts.items():
                totals[topic] = totals.get(topic, 0) + count
        if splits:
            start = min(split.start_ns for split in splits)
            end = max(split.end_ns for split in splits)
        else:
            start, end = 0, 0
        return {
            'version': BAG_VERSION,
            'storage_identifier': self.storage,
            'relative_file_paths': [split.path for split in splits],
            'duration': {'nanoseconds': max(0, end - start)},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': sum(totals.values()),
            'topics_with_message_count': [
                {'topic_metadata': _topic_metadata(spec),
                 'message_count': totals.get(spec.topic, 0)}
                for spec in self._topics.values()],
            'compression_format': '',
            'compression_mode': '',
            'files': [
                {'path': split.path,
                 'starting_time': {'nanoseconds_since_epoch': split.start_ns},
                 'duration': {'nanoseconds': max(0, split.end_ns - split.start_ns)},
                 'message_count': split.message_count}
                for split in splits],
            'custom_data': dict(self._custom_data) or None,
            'ros_distro': 'jazzy',
        }

    def _bag_information_text(self, splits: list[ClosedSplit]) -> str:
        """:meth:`_bag_information` as YAML text, assembled from fragments dumped once: each
        split's entries never change once it is closed, each topic's metadata neither. Dumping
        the whole document every rotation grew with the number of splits (45 ms at 300 splits,
        on the recorder's thread, every second)."""
        totals = {topic: 0 for topic in self._topics}
        for split in splits:
            for topic, count in split.counts.items():
                totals[topic] = totals.get(topic, 0) + count
        if splits:
            start = min(split.start_ns for split in splits)
            end = max(split.end_ns for split in splits)
        else:
            start, end = 0, 0
        head = {
            'version': BAG_VERSION,
            'storage_identifier': self.storage,
            'duration': {'nanoseconds': max(0, end - start)},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': sum(totals.values()),
        }
        tail = {'compression_format': '', 'compression_mode': '',
                'custom_data': dict(self._custom_data) or None, 'ros_distro': 'jazzy'}
        parts = ['rosbag2_bagfile_information:\n', _indented(_dump_yaml(head), 2)]
        parts.append(_yaml_list('relative_file_paths', [
            self._split_fragment(split)[0] for split in splits]))
        parts.append(_yaml_list('topics_with_message_count', [
            f'{self._topic_fragment(spec)}    message_count: {totals.get(spec.topic, 0)}\n'
            for spec in self._topics.values()]))
        parts.append(_yaml_list('files', [self._split_fragment(split)[1] for split in splits]))
        parts.append(_indented(_dump_yaml(tail), 2))
        return ''.join(parts)

    def _split_fragment(self, split: ClosedSplit) -> tuple[str, str]:
        """The split's ``relative_file_paths`` and ``files`` items (dumped once per split)."""
        key = (split.path, split.start_ns, split.end_ns, split.message_count)
        cached = self._fragments.get(key)
        if cached is None:
            entry = {'path': split.path,
                     'starting_time': {'nanoseconds_since_epoch': split.start_ns},
                     'duration': {'nanoseconds': max(0, split.end_ns - split.start_ns)},
                     'message_count': split.message_count}
            cached = (_indented(_dump_yaml([split.path]), 2), _indented(_dump_yaml([entry]), 2))
            self._fragments[key] = cached
        return cached

    def _topic_fragment(self, spec: TopicSpec) -> str:
        cached = self._fragments.get(spec)
        if cached is None:
            cached = _indented(_dump_yaml([{'topic_metadata': _topic_metadata(spec)}]), 2)
            self._fragments[spec] = cached
        return cached

    def _write_metadata(self) -> None:
        text = self._bag_information_text(self._closed)
        target = self.path / 'metadata.yaml'
        temporary = self.path / '.metadata.yaml.tmp'
        with open(temporary, 'w', encoding='utf-8') as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, target)
        _fsync_directory(self.path)


class _OpenSplit:
    """The split being written: one rosbags storage plugin (MCAP or sqlite3) driven directly.

    rosbags' ``Writer`` on top of these plugins dumps YAML with ruamel's pure-Python emitter for
    every connection it adds and twice more at close: with 25 topics that was ~0.25 s of the
    recorder's CPU per split, every second, measured with py-spy. The plugins take the QoS and
    metadata text ready-made; it is dumped here with libyaml, the QoS once per topic. The bytes
    on disk are what the ``Writer`` writes (same records, same ``rosbag2`` metadata record).
    """

    def __init__(self, directory: Path, plugin: StoragePlugin, *, compress: bool) -> None:
        directory.mkdir(parents=True)
        mode = CompressionMode.STORAGE if compress else CompressionMode.NONE
        storage_class = FastMcapWriter if plugin == StoragePlugin.MCAP else Sqlite3Writer
        self.path = directory
        self._storage: McapWriter | Sqlite3Writer | None = storage_class(directory, mode)
        self.storage_file: Path = self._storage.path
        self._connections: list[Connection] = []
        self._types: set[str] = set()

    def add_connection(self, spec: TopicSpec) -> Connection:
        assert self._storage is not None
        connection = Connection(
            id=len(self._connections) + 1, topic=spec.topic, msgtype=spec.msgtype,
            msgdef=MessageDefinition(MessageDefinitionFormat.MSG, spec.msgdef),
            digest=spec.rihs01, msgcount=0,
            ext=ConnectionExtRosbag2(serialization_format='cdr',
                                     offered_qos_profiles=list(spec.offered_qos)),
            owner=self)
        if spec.msgtype not in self._types:
            self._storage.add_msgtype(connection)
            self._types.add(spec.msgtype)
        self._storage.add_connection(connection, _qos_text(spec.offered_qos))
        self._connections.append(connection)
        return connection

    def write(self, connection: Connection, timestamp_ns: int, data: bytes | memoryview) -> None:
        assert self._storage is not None
        self._storage.write(connection, timestamp_ns, data)

    def close(self, metadata_text: str) -> None:
        storage, self._storage = self._storage, None
        if storage is not None:
            storage.close(BAG_VERSION, metadata_text)

    def abort(self) -> None:
        storage, self._storage = self._storage, None
        if storage is not None:
            storage.abort()


#: MCAP message record header: opcode 0x05, record length, channel id, sequence 0, log and
#: publish time (rosbags writes the receive time in both)
_MESSAGE_HEADER = struct.Struct('<BQHIQQ')
_MESSAGE_HEADER_LENGTH = _MESSAGE_HEADER.size - 9  # after opcode and record length
_CHUNK_LIMIT = 2 ** 20


@functools.lru_cache(maxsize=1)
def _rosbags_library() -> str:
    from importlib.metadata import version
    return f'rosbags-{version("rosbags")}'


class FastMcapWriter(McapWriter):
    """rosbags' MCAP storage writer, writing the same bytes with fewer Python calls.

    rosbags writes each message through a BytesIO of its own and four integer writes, each
    message index entry through two more, and looks its own version up in the installed
    package metadata for every file it opens: ~6 us per message and ~5 ms per split, on the
    recorder's one thread. Here a message is one ``struct`` pack and two writes, a chunk's
    message index one pack per channel, and the version is looked up once per process.
    ``test_split_writer.py`` checks the files are byte for byte rosbags' own.
    """

    def __init__(self, path: Path, compression: CompressionMode) -> None:
        # McapWriter.__init__ with the library string cached (its only change)
        self.path = path / f'{path.name}.mcap'
        self.bio = self.path.open('xb')
        self.bio.write(b'\x89MCAP\x30\r\n')
        rec = BytesIO()
        write_string(rec, 'ros2')
        write_string(rec, _rosbags_library())
        write_record(self.bio, 0x01, rec)
        self.schemas = []
        self.channels = []
        self.chunks = []
        self.chunk = self._new_chunk()
        if compression == CompressionMode.STORAGE:
            from rosbags.rosbag2.storage_mcap import zstd
            self.compression = 'zstd'
            self.compressor = zstd.compress
        else:
            self.compression = ''
            self.compressor = _uncompressed
        self.message_start_time = 2 ** 63 - 1
        self.message_end_time = 0
        self.channel_stats = {}

    @staticmethod
    def _new_chunk() -> PendingChunk:
        # msgs: channel id -> flat [timestamp, offset, timestamp, offset, ...]
        return PendingChunk(2 ** 63 - 1, 0, BytesIO(), defaultdict(list))

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        chunk = self.chunk
        if timestamp < chunk.message_start_time:
            chunk.message_start_time = timestamp
        if timestamp > chunk.message_end_time:
            chunk.message_end_time = timestamp
        bio = chunk.bio
        offset = bio.tell()
        chunk.msgs[connection.id] += (timestamp, offset)
        bio.write(_MESSAGE_HEADER.pack(0x05, _MESSAGE_HEADER_LENGTH + len(data), connection.id,
                                       0, timestamp, timestamp))
        bio.write(data)
        if bio.tell() > _CHUNK_LIMIT:
            self.close_chunk()

    def close_chunk(self) -> None:
        chunk = self.chunk
        self.message_start_time = min(self.message_start_time, chunk.message_start_time)
        self.message_end_time = max(self.message_end_time, chunk.message_end_time)
        uncompressed = chunk.bio.getvalue()
        compressed = self.compressor(uncompressed)
        compression = self.compression.encode()
        rec = b''.join((
            struct.pack('<QQQI', chunk.message_start_time, chunk.message_end_time,
                        len(uncompressed), 0),
            struct.pack('<I', len(compression)), compression,
            struct.pack('<Q', len(compressed)), compressed))
        bio = self.bio
        chunk_start = bio.tell()
        bio.write(struct.pack('<BQ', 0x06, len(rec)))
        bio.write(rec)
        chunk_end = bio.tell()
        offsets: list[tuple[int, int]] = []
        for cid, flat in chunk.msgs.items():
            self.channel_stats[cid] += len(flat) // 2
            offsets.append((cid, bio.tell()))
            body = 6 + 8 * len(flat)
            bio.write(struct.pack(f'<BQHI{len(flat)}Q', 0x07, body, cid, 8 * len(flat), *flat))
        index = BytesIO()
        index.write(struct.pack('<QQQQI', chunk.message_start_time, chunk.message_end_time,
                                chunk_start, chunk_end - chunk_start, len(offsets) * 10))
        index.write(b''.join(struct.pack('<HQ', cid, offset) for cid, offset in offsets))
        index.write(struct.pack('<Q', bio.tell() - chunk_end))
        index.write(struct.pack('<I', len(compression)) + compression)
        index.write(struct.pack('<QQ', len(compressed), len(uncompressed)))
        self.chunks.append(index)
        self.chunk = self._new_chunk()


def _uncompressed(data: bytes) -> bytes:
    return data


def _indented(text: str, spaces: int) -> str:
    pad = ' ' * spaces
    return ''.join(pad + line + '\n' for line in text.splitlines())


def _yaml_list(key: str, items: list[str]) -> str:
    """``key`` (under the top mapping) holding the block-sequence items, or ``[]``."""
    if not items:
        return f'  {key}: []\n'
    return f'  {key}:\n' + ''.join(items)


def _topic_metadata(spec: TopicSpec) -> dict[str, object]:
    return {'name': spec.topic, 'type': spec.msgtype, 'serialization_format': 'cdr',
            'offered_qos_profiles': dump_qos_v9(list(spec.offered_qos)),
            'type_description_hash': spec.rihs01}


@functools.lru_cache(maxsize=256)
def _qos_text(offered_qos: tuple[Qos, ...]) -> str:
    return _dump_yaml(dump_qos_v9(list(offered_qos))).strip()


_SAFE_DUMPER = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)


def _dump_yaml(data: object) -> str:
    # libyaml's emitter when present: this runs for every split, on the recorder's thread
    return yaml.dump(data, Dumper=_SAFE_DUMPER, default_flow_style=False, sort_keys=False)


def _fsync_file(path: Path) -> None:
    with open(path, 'rb') as stream:
        os.fsync(stream.fileno())


def _fsync_directory(path: Path) -> None:
    try:
        descriptor = os.open(path, os.O_RDONLY)
    except OSError as exc:
        if exc.errno in (errno.EACCES, errno.EPERM):
            return
        raise
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)

