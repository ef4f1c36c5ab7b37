"""Reading rosbag2 bags: the one module that opens bag files (analysis and calibration).

Pure module (no rclpy, no ROS installation: rosbags' metadata format, sqlite3, PyYAML).
:class:`BagFiles` gives a bag's topics and its raw messages ``(topic, log time ns, CDR bytes)``
in file order, for a bag directory (metadata.yaml, one or several splits) or a bare ``.mcap`` /
``.db3`` file.

MCAP is read by a linear scan (:func:`scan_messages`): every message is read once, in order,
so neither the summary nor the indexes are needed; this walks the records (MCAP spec: opcode u8,
length u64, body), opens chunks (none, zstd or lz4 compression) and yields the messages of the
wanted topics. The mcap library does the same with a general record model at about half the
speed; the tests check this scan against it message for message. A file that ends before its
Data End record is truncated. sqlite3 files are read with sqlite3 directly: rosbags' reader
parses every connection's QoS YAML again in every split (~3 ms each), which for a bag in 1 s
splits costs far more than reading the messages.
"""

from __future__ import annotations

import mmap
import sqlite3
import struct
from collections.abc import Iterator
from contextlib import closing
from pathlib import Path

import yaml

__all__ = ['BagFiles', 'BagReadError', 'McapScanError', 'scan_messages', 'scan_topics']

MAGIC = b'\x89MCAP0\r\n'
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x03, 0x04, 0x05, 0x06
OP_DATA_END, OP_FOOTER = 0x0F, 0x02
_RECORD = struct.Struct('<BQ')
_U16 = struct.Struct('<H')
_U32 = struct.Struct('<I')
_U64 = struct.Struct('<Q')
_CHUNK = struct.Struct('<QQQI')


class BagReadError(RuntimeError):
    """A bag that is missing, unreadable, truncated, foreign or lacks the needed topics."""


class McapScanError(ValueError):
    """Not an MCAP file, truncated, or a chunk that cannot be decompressed."""


def _decompress(kind: str, payload: bytes | memoryview, size: int) -> bytes | memoryview:
    if kind == '':
        return payload
    if kind == 'zstd':
        import zstandard
        return zstandard.ZstdDecompressor().decompress(bytes(payload), max_output_size=size)
    if kind == 'lz4':
        import lz4.frame
        return lz4.frame.decompress(bytes(payload))
    raise McapScanError(f'unsupported chunk compression {kind!r}')


def _records(buffer: bytes | memoryview | mmap.mmap, start: int, stop: int,
             topics: dict[int, str], wanted: set[str]) -> Iterator[tuple[int, object]]:
    """Walk records in buffer[start:stop]; channels update ``topics``; yields (op, value)."""
    position = start
    # slicing copies (mmap and bytes slices are bytes): no view of the map outlives a record,
    # so the map can always be closed, also after an error
    view = buffer
    while position < stop:
        if position + 9 > stop:
            raise McapScanError('record header cut off (truncated file)')
        op, length = _RECORD.unpack_from(buffer, position)
        body = position + 9
        end = body + length
        if end > stop:
            raise McapScanError('record runs past the end (truncated file)')
        if op == OP_MESSAGE:
            topic = topics.get(_U16.unpack_from(buffer, body)[0])
            if topic is not None and topic in wanted:
                log_time_ns = _U64.unpack_from(buffer, body + 6)[0]
                yield OP_MESSAGE, (topic, log_time_ns, bytes(view[body + 22:end]))
        elif op == OP_CHANNEL:
            channel_id = _U16.unpack_from(buffer, body)[0]
            size = _U32.unpack_from(buffer, body + 4)[0]
            topics[channel_id] = bytes(view[body + 8:body + 8 + size]).decode('utf-8')
        elif op == OP_CHUNK:
            _, _, uncompressed, _ = _CHUNK.unpack_from(buffer, body)
            name_size = _U32.unpack_from(buffer, body + 28)[0]
            kind = bytes(view[body + 32:body + 32 + name_size]).decode('ascii')
            records_at = body + 32 + name_size
            records_size = struct.unpack_from('<Q', buffer, records_at)[0]
            payload = view[records_at + 8:records_at + 8 + records_size]
            inner = _decompress(kind, payload, uncompressed)
            yield from _records(inner, 0, len(inner), topics, wanted)
        elif op in (OP_DATA_END, OP_FOOTER):
            yield op, None
            return
        position = end


def scan_messages(path: str | Path, wanted: set[str]) -> Iterator[tuple[str, int, bytes]]:
    """Every message of ``wanted`` topics in file order, as (topic, log time ns, CDR bytes)."""
    with open(path, 'rb') as stream:
        try:
            buffer = mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ)
        except ValueError:
            raise McapScanError(f'{path}: empty file') from None
        records = None
        try:
            if buffer[:8] != MAGIC:
                raise McapScanError(f'{path}: not an MCAP file')
            ended = False
            records = _records(buffer, 8, len(buffer), {}, wanted)
            for op, value in records:
                if op == OP_MESSAGE:
                    yield value  # type: ignore[misc]
                else:
                    ended = True
                    break
            if not ended:
                raise McapScanError(f'{path}: no Data End record (truncated file)')
        finally:
            if records is not None:
                records.close()  # releases its views of the map before the map is closed
            del records
            buffer.close()


def scan_topics(path: str | Path) -> dict[str, str]:
    """Every topic of an MCAP file with its message type (the schema name), by a linear scan.

    For a bare ``.mcap`` (a bag directory lists its topics in metadata.yaml): no summary or
    index needed, so a file cut off after its channels still names them.
    """
    topics: dict[str, str] = {}
    with open(path, 'rb') as stream:
        try:
            buffer = mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ)
        except ValueError:
            raise McapScanError(f'{path}: empty file') from None
        try:
            if buffer[:8] != MAGIC:
                raise McapScanError(f'{path}: not an MCAP file')
            _channel_types(buffer, 8, len(buffer), {}, topics)
        finally:
            buffer.close()
    return topics


def _channel_types(buffer: bytes | memoryview | mmap.mmap, start: int, stop: int,
                   schemas: dict[int, str], topics: dict[str, str]) -> bool:
    """Collect (topic -> schema name) from buffer[start:stop]; True at Data End / Footer."""
    position = start
    while position + 9 <= stop:
        op, length = _RECORD.unpack_from(buffer, position)
        body = position + 9
        end = body + length
        if end > stop:
            return False
        if op == OP_SCHEMA:
            schema_id = _U16.unpack_from(buffer, body)[0]
            size = _U32.unpack_from(buffer, body + 2)[0]
            schemas[schema_id] = bytes(buffer[body + 6:body + 6 + size]).decode('utf-8')
        elif op == OP_CHANNEL:
            schema_id = _U16.unpack_from(buffer, body + 2)[0]
            size = _U32.unpack_from(buffer, body + 4)[0]
            topic = bytes(buffer[body + 8:body + 8 + size]).decode('utf-8')
            topics[topic] = schemas.get(schema_id, '')
        elif op == OP_CHUNK:
            _, _, uncompressed, _ = _CHUNK.unpack_from(buffer, body)
            name_size = _U32.unpack_from(buffer, body + 28)[0]
            kind = bytes(buffer[body + 32:body + 32 + name_size]).decode('ascii')
            records_at = body + 32 + name_size
            records_size = struct.unpack_from('<Q', buffer, records_at)[0]
            inner = _decompress(kind, buffer[records_at + 8:records_at + 8 + records_size],
                                uncompressed)
            _channel_types(inner, 0, len(inner), schemas, topics)
        elif op in (OP_DATA_END, OP_FOOTER):
            return True
        position = end
    return False


class BagFiles:
    """A rosbag2 bag's files: its topics (name -> type) and raw messages in file order."""

    def __init__(self, bag: Path) -> None:
        self.bag = bag
        if bag.is_dir():
            metadata_file = bag / 'metadata.yaml'
            if not metadata_file.is_file():
                raise BagReadError(f'{bag}: not a rosbag2 bag (no metadata.yaml)')
            loader = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)
            document = yaml.load(metadata_file.read_text(encoding='utf-8'), Loader=loader)
            try:
                info = document['rosbag2_bagfile_information']
                self.storage = info['storage_identifier']
                self.files = [bag / Path(name).name for name in info['relative_file_paths']]
                self.topics = {t['topic_metadata']['name']: t['topic_metadata']['type']
                               for t in info['topics_with_message_count']}
                self._start_time_ns = (info.get('starting_time') or {}).get(
                    'nanoseconds_since_epoch')
                compressed = info.get('compression_mode') or ''
            except (KeyError, TypeError) as exc:
                raise BagReadError(f'{bag}: metadata.yaml is not rosbag2 metadata '
                                   f'(missing {exc})') from None
            if compressed and compressed.lower() != 'none':
                raise BagReadError(f'{bag}: file/message compression ({compressed}) is not '
                                   'supported; decompress the bag first')
            missing = [str(path) for path in self.files if not path.is_file()]
            if missing:
                raise BagReadError(f'{bag}: storage file(s) missing: {", ".join(missing)}')
        elif bag.suffix in ('.mcap', '.db3'):
            self._start_time_ns = None
            self.storage = 'mcap' if bag.suffix == '.mcap' else 'sqlite3'
            self.files = [bag]
            self.topics = self._file_topics(bag)
        else:
            raise BagReadError(f'{bag}: not a rosbag2 bag (a directory with metadata.yaml, '
                               'or a .mcap / .db3 file)')
        if self.storage not in ('mcap', 'sqlite3'):
            raise BagReadError(f'{bag}: storage {self.storage!r} is not supported')

    def _file_topics(self, path: Path) -> dict[str, str]:
        if self.storage == 'mcap':
            try:
                return scan_topics(path)
            except McapScanError as exc:
                detail = str(exc).removeprefix(f'{path}: ')
                raise BagReadError(f'{path}: not a readable rosbag2 bag ({detail})') from None
        with closing(sqlite3.connect(f'file:{path}?mode=ro', uri=True)) as connection:
            return dict(connection.execute('SELECT name, type FROM topics'))

    def messages(self, topics: set[str]) -> Iterator[tuple[str, int, bytes]]:
        """(topic, log time ns, CDR bytes) of every message of ``topics``, in file order."""
        for path in self.files:
            if self.storage == 'mcap':
                yield from scan_messages(path, topics)
            else:
                with closing(sqlite3.connect(f'file:{path}?mode=ro', uri=True)) as connection:
                    query = ('SELECT topics.name, messages.timestamp, messages.data FROM messages '
                             'JOIN topics ON messages.topic_id = topics.id '
                             'ORDER BY messages.timestamp')
                    for topic, timestamp_ns, data in connection.execute(query):
                        if topic in topics:
                            yield topic, timestamp_ns, data

    def start_time_ns(self) -> int:
        """The bag's first log time (metadata.yaml's starting_time, else the earliest message)."""
        if self._start_time_ns is not None:
            return int(self._start_time_ns)
        first = min((log_time_ns for _, log_time_ns, _ in self.messages(set(self.topics))),
                    default=0)
        self._start_time_ns = first
        return first
