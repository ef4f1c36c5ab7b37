"""SplitBagWriter: a valid multi-file rosbag2 bag after every rotation, read by two readers."""

import os
import resource
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from sensor_msgs.msg import Range

from gastro_bags.bag_reader import McapScanError, scan_messages, scan_topics
from gastro_bags.split_writer import BagWriteError, SplitBagWriter, TopicSpec
from gastro_bags.typesupport import jazzy_typestore

BEST_EFFORT = Qos(QosHistory.KEEP_LAST, 5, QosReliability.BEST_EFFORT, QosDurability.VOLATILE,
                  QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)
TOPIC = '/gastro/pa1/displacement'


def _range_bytes(index: int) -> bytes:
    message = Range()
    message.header.stamp.sec = index
    message.header.frame_id = 'pa1'
    message.range = float(index)
    return serialize_message(message)


def _read_all(path: Path) -> list[tuple[str, int, float]]:
    with AnyReader([path], default_typestore=jazzy_typestore()) as reader:
        return [(c.topic, t, reader.deserialize(raw, c.msgtype).range)
                for c, t, raw in reader.messages()]


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_every_rotation_leaves_a_complete_bag(tmp_path, storage):
    bag = tmp_path / 'run'
    writer = SplitBagWriter(bag, typestore=jazzy_typestore(), storage=storage,
                            custom_data={'gastro.run_info': '{"controller": "pd"}'})
    writer.add_topic(TopicSpec(TOPIC, 'sensor_msgs/msg/Range', (BEST_EFFORT,)))
    written = 0
    for split in range(3):
        for _ in range(50):
            writer.write(TOPIC, 1_000_000_000 + written * 5_000_000, _range_bytes(written))
            written += 1
        # the open split is not in the bag yet; everything before it is, readable right now
        assert [value for _, _, value in _read_all(bag)] == [float(i) for i in
                                                             range(split * 50)]
        writer.rotate()
        assert [value for _, _, value in _read_all(bag)] == [float(i) for i in
                                                             range(written)]
    writer.write(TOPIC, 2_000_000_000, _range_bytes(written))
    writer.close()
    values = [value for _, _, value in _read_all(bag)]
    assert values == [float(i) for i in range(written + 1)]
    suffix = '.mcap' if storage == 'mcap' else '.db3'
    assert sorted(p.name for p in bag.iterdir()) == sorted(
        [f'run_{i}{suffix}' for i in range(4)] + ['metadata.yaml'])
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == written + 1
    assert info['custom_data'] == {'gastro.run_info': '{"controller": "pd"}'}
    assert [f['message_count'] for f in info['files']] == [50, 50, 50, 1]
    qos = info['topics_with_message_count'][0]['topic_metadata']['offered_qos_profiles']
    assert qos[0]['reliability'] == 'best_effort'


@pytest.mark.parametrize('compress', [False, True])
def test_mcap_splits_read_by_the_mcap_library_and_rclpy(tmp_path, compress):
    bag = tmp_path / 'run'
    writer = SplitBagWriter(bag, typestore=jazzy_typestore(), compress=compress)
    writer.add_topic(TopicSpec(TOPIC, 'sensor_msgs/msg/Range', (BEST_EFFORT,)))
    for index in range(30):
        writer.write(TOPIC, 10 + index, _range_bytes(index))
        if index % 10 == 9:
            writer.rotate()
    writer.close()
    values, log_times = [], []
    for split in sorted(bag.glob('*.mcap')):
        with open(split, 'rb') as stream:
            reader = make_reader(stream)
            summary = reader.get_summary()
            assert reader.get_header().profile == 'ros2'
            assert {c.compression for c in summary.chunk_indexes} == {'zstd' if compress
                                                                       else ''}
            assert {s.name for s in summary.schemas.values()} == {'sensor_msgs/msg/Range'}
            for _, channel, message in reader.iter_messages():
                assert channel.topic == TOPIC and channel.message_encoding == 'cdr'
                values.append(deserialize_message(message.data, Range).range)
                log_times.append(message.log_time)
    assert values == [float(i) for i in range(30)]
    assert [value for _, _, value in _read_all(bag)] == values
    # the analysis' own linear scan finds the same messages, and refuses a cut file
    scanned = [(log_time_ns, deserialize_message(data, Range).range)
               for split in sorted(bag.glob('*.mcap')) for topic, log_time_ns, data in
               scan_messages(split, {TOPIC})]
    assert scanned == list(zip(log_times, values))
    # and the topics of a bare file, with their types, from its channel and schema records
    assert scan_topics(sorted(bag.glob('*.mcap'))[0]) == {TOPIC: 'sensor_msgs/msg/Range'}
    assert list(scan_messages(sorted(bag.glob('*.mcap'))[0], {'/other'})) == []
    cut = tmp_path / 'cut.mcap'
    whole = sorted(bag.glob('*.mcap'))[0].read_bytes()
    cut.write_bytes(whole[:len(whole) // 2])
    with pytest.raises(McapScanError):
        list(scan_messages(cut, {TOPIC}))
    cut.write_bytes(b'not mcap' * 10)
    with pytest.raises(McapScanError, match='not an MCAP file'):
        list(scan_messages(cut, {TOPIC}))


def test_existing_bag_and_unwritable_path_are_clear_errors(tmp_path):
    occupied = tmp_path / 'occupied'
    occupied.mkdir()
    (occupied / 'something').write_text('x')
    with pytest.raises(BagWriteError, match='exists already'):
        SplitBagWriter(occupied, typestore=jazzy_typestore())
    a_file = tmp_path / 'file'
    a_file.write_text('x')
    with pytest.raises(BagWriteError, match='cannot create bag .*Not a directory'):
        SplitBagWriter(a_file / 'bag', typestore=jazzy_typestore())
    with pytest.raises(BagWriteError, match='storage must be one of'):
        SplitBagWriter(tmp_path / 'x', typestore=jazzy_typestore(), storage='rosbag1')
    with pytest.raises(BagWriteError, match='not enough free space'):
        SplitBagWriter(tmp_path / 'y', typestore=jazzy_typestore(), min_free_bytes=2 ** 62)


def test_unknown_type_and_unknown_topic_are_refused(tmp_path):
    writer = SplitBagWriter(tmp_path / 'bag', typestore=jazzy_typestore())
    with pytest.raises(BagWriteError, match='no message definition'):
        writer.add_topic(TopicSpec('/x', 'nonexistent_msgs/msg/Thing'))
    with pytest.raises(BagWriteError, match='not added'):
        writer.write('/y', 0, b'\x00\x01\x00\x00')
    writer.close()


def test_full_disk_keeps_the_closed_splits(tmp_path):
    """A file-size limit makes the disk 'full' for this process: writes fail with EFBIG."""
    bag = tmp_path / 'bag'
    script = textwrap.dedent(f'''
        import resource, sys
        from rclpy.serialization import serialize_message
        from sensor_msgs.msg import Range
        from gastro_bags.split_writer import BagWriteError, SplitBagWriter, TopicSpec
        from gastro_bags.typesupport import jazzy_typestore
        writer = SplitBagWriter({str(bag)!r}, typestore=jazzy_typestore())
        writer.add_topic(TopicSpec({TOPIC!r}, 'sensor_msgs/msg/Range'))
        resource.setrlimit(resource.RLIMIT_FSIZE, (300_000, 300_000))
        payload = serialize_message(Range(range=1.0))
        try:
            for index in range(40_000):
                writer.write({TOPIC!r}, index, payload)
                # a small first split fits, the second one (~1.6 MB) cannot
                if index in (999, 20999):
                    writer.rotate()
        except BagWriteError as exc:
            print(exc)
            print(len(writer.closed_splits), sum(s.message_count for s in writer.closed_splits))
            sys.exit(3)
    ''')
    completed = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                               timeout=120, env=dict(os.environ))
    assert completed.returncode == 3, completed.stderr
    message, counts = completed.stdout.strip().splitlines()
    assert 'File too large' in message and 'closed split' in message
    splits, messages = (int(x) for x in counts.split())
    assert (splits, messages) == (1, 1000)
    assert len(_read_all(bag)) == messages
    assert resource.getrlimit(resource.RLIMIT_FSIZE)[0] == resource.RLIM_INFINITY


@pytest.mark.parametrize('compression', ['none', 'zstd'])
def test_fast_mcap_writer_writes_rosbags_bytes(tmp_path, compression):
    # the recorder's MCAP writer against rosbags' own, same input: byte for byte the same file
    # (messages of two channels across several chunks, timestamps out of order)
    from rosbags.interfaces import (
        Connection,
        ConnectionExtRosbag2,
        MessageDefinition,
        MessageDefinitionFormat,
    )
    from rosbags.rosbag2 import CompressionMode
    from rosbags.rosbag2.storage_mcap import McapWriter

    from gastro_bags.split_writer import FastMcapWriter

    store = jazzy_typestore()
    msgdef, _ = store.generate_msgdef('sensor_msgs/msg/Range', ros_version=2)
    mode = CompressionMode.STORAGE if compression == 'zstd' else CompressionMode.NONE
    files = []
    for name, writer_class in (('rosbags', McapWriter), ('fast', FastMcapWriter)):
        directory = tmp_path / name
        directory.mkdir()
        writer = writer_class(directory, mode)
        connections = []
        for index, topic in enumerate((TOPIC, '/gastro/pa2/displacement')):
            connection = Connection(
                id=index + 1, topic=topic, msgtype='sensor_msgs/msg/Range',
                msgdef=MessageDefinition(MessageDefinitionFormat.MSG, msgdef), digest='',
                msgcount=0, ext=ConnectionExtRosbag2('cdr', []), owner=None)
            if index == 0:
                writer.add_msgtype(connection)
            writer.add_connection(connection, '')
            connections.append(connection)
        payload = bytes(range(256)) * 40  # ~10 kB: a chunk closes every ~100 messages
        for number in range(700):
            timestamp = 1_000_000_000 + number * 1_000_000 + (number % 3) * 5_000_000
            writer.write(connections[number % 2], timestamp, payload[:number % 997 + 1])
        writer.close(9, 'rosbag2_bagfile_information: {}')
        files.append(writer.path.read_bytes())
    assert files[0] == files[1]
    with open(tmp_path / 'fast' / 'fast.mcap', 'rb') as stream:
        messages = list(make_reader(stream).iter_messages())
    assert len(messages) == 700


def test_metadata_text_is_the_bag_information(tmp_path):
    # metadata.yaml is assembled from fragments dumped once; read back it is the whole
    # document rosbag2 describes, after many rotations (custom_data changing on the way)
    bag = tmp_path / 'run'
    writer = SplitBagWriter(bag, typestore=jazzy_typestore(), custom_data={'k': 'v: "quoted"'})
    writer.add_topic(TopicSpec(TOPIC, 'sensor_msgs/msg/Range', (BEST_EFFORT,)))
    writer.add_topic(TopicSpec('/gastro/empty', 'sensor_msgs/msg/Range', ()))
    for split in range(5):
        written = writer.write_many(TOPIC, [(1_000 + split * 100 + k, _range_bytes(k))
                                            for k in range(split + 1)])
        assert written == split + 1
        writer.set_custom_data('gastro.lost_messages', f'{{"total": {split}}}')
        writer.rotate()
        on_disk = yaml.safe_load((bag / 'metadata.yaml').read_text())
        assert on_disk == writer._metadata()  # noqa: SLF001 (the dict form is the reference)
    info = on_disk['rosbag2_bagfile_information']
    assert info['message_count'] == 15 and len(info['files']) == 5
    assert [t['message_count'] for t in info['topics_with_message_count']] == [15, 0]
    writer.close()
    assert [value for _, _, value in _read_all(bag)] == [
        float(k) for split in range(5) for k in range(split + 1)]
