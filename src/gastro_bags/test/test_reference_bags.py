"""The reference bags in bags/reference/ (made by bags/make_reference_bags.sh from the real graph).

Each bag is read a second time without rosbags and without gastro_bags' decoders (the mcap
library, rclpy's deserializer), and its figures are recomputed from those raw messages by a
plain method (linear interpolation of the reference preview, a direct sum for the control
norm), to be compared with the analysis.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState, Range
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from gastro_bags.analysis import analyze_run
from gastro_bags.bagdata import load_bag
from gastro_bags.typesupport import jazzy_typestore
from gastro_description.rig import load_rig

REFERENCE_DIR = Path(__file__).resolve().parents[3] / 'bags' / 'reference'
BAGS = sorted(path for path in REFERENCE_DIR.glob('*') if (path / 'metadata.yaml').is_file())
RIG = load_rig()
TRANSIENT_S = 5.0
EXPECTED = {'sinusoid_fh_sdre', 'sinusoid_fl_lqr', 'sinusoid_pd', 'sawtooth_fh_sdre',
            'food60ml_pd'}


def test_the_reference_bags_are_there_and_small():
    assert {bag.name for bag in BAGS} == EXPECTED
    total = sum(f.stat().st_size for bag in BAGS for f in bag.iterdir() if f.is_file())
    assert total < 20 * 2 ** 20


def _raw(bag: Path):
    """Every message of the bag through the mcap library, decoded by rclpy."""
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    displacement = {name: [] for name in RIG.channel_names}
    references, efforts, run_info, count = [], [], [], 0
    for name in info['relative_file_paths']:
        with open(bag / name, 'rb') as stream:
            for _, channel, message in make_reader(stream).iter_messages():
                count += 1
                topic = channel.topic
                if topic.endswith('/displacement'):
                    msg = deserialize_message(message.data, Range)
                    stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                    displacement[topic.split('/')[2]].append((stamp, msg.range))
                elif topic == '/gastro/reference':
                    references.append(deserialize_message(message.data, JointTrajectory))
                elif topic == '/gastro/control/state':
                    msg = deserialize_message(message.data, JointState)
                    stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                    efforts.append((stamp, dict(zip(msg.name, msg.effort))))
                elif topic == '/gastro/run_info':
                    run_info.append(json.loads(deserialize_message(message.data, String).data))
    return info, displacement, references, efforts, run_info, count


class _Preview:
    """The reference messages sorted by stamp; evaluated by plain linear interpolation."""

    def __init__(self, references):
        stamped = sorted(((r.header.stamp.sec + r.header.stamp.nanosec * 1e-9, r)
                          for r in references), key=lambda item: item[0])
        self.stamps = np.array([stamp for stamp, _ in stamped])
        self.messages = [(list(r.joint_names),
                          [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9
                           for p in r.points],
                          np.array([list(p.positions) for p in r.points]))
                         for _, r in stamped]

    def at(self, t, channel):
        """Latest message stamped at or before t, linear interpolation between its points."""
        index = int(np.searchsorted(self.stamps, t, side='right')) - 1
        if index < 0:
            return None
        names, offsets, positions = self.messages[index]
        local = t - self.stamps[index]
        if local > offsets[-1]:
            return None
        return float(np.interp(local, offsets, positions[:, names.index(channel)]))


@pytest.mark.parametrize('bag', BAGS, ids=[bag.name for bag in BAGS])
def test_figures_recomputed_from_the_raw_messages(bag):
    info, displacement, references, efforts, run_info, count = _raw(bag)
    assert count == info['message_count']
    figures = analyze_run(load_bag(bag, channels=RIG.channel_names), RIG,
                          transient_s=TRANSIENT_S).figures
    first_reference = min(r.header.stamp.sec + r.header.stamp.nanosec * 1e-9
                          for r in references)
    first_measurement = min(series[0][0] for series in map(sorted, displacement.values()))
    t0 = max(first_reference, first_measurement) + TRANSIENT_S
    t1 = max(series[-1][0] for series in map(sorted, displacement.values()))
    assert figures.window_s == pytest.approx((t0, t1), abs=1e-9)
    preview = _Preview(references)
    start = t0 - TRANSIENT_S
    for channel in figures.channels:
        # its wave's onset: where the raw preview (linear between its points) leaves the
        # value it held at the run's start, to within the preview's spacing (50 ms)
        held = [(stamp, preview.at(stamp, channel.channel))
                for stamp, _ in sorted(displacement[channel.channel]) if start <= stamp <= t1]
        held = [(stamp, r) for stamp, r in held if r is not None]
        left = [stamp for stamp, r in held if abs(r - held[0][1]) > 1e-6]
        if not left:
            assert channel.window_s is None
            continue
        assert channel.wave_onset_s == pytest.approx(max(left[0], start), abs=0.06)
        if channel.window_s is None:  # its wave began after the run's last transient
            assert left[0] + TRANSIENT_S > t1 - 0.06
            continue
        w0, w1 = channel.window_s
        assert w1 == t1 and w0 >= t0 - 1e-9
        errors = []
        for stamp, value in sorted(displacement[channel.channel]):
            if not w0 <= stamp <= w1:
                continue
            reference = preview.at(stamp, channel.channel)
            if reference is not None:
                errors.append(value - reference)
        assert len(errors) == channel.samples
        assert channel.rmse_mm == pytest.approx(math.sqrt(np.mean(np.square(errors))) * 1e3,
                                                abs=2e-3)
        forces = [e[channel.channel] for s, e in efforts if w0 <= s <= w1]
        assert channel.control_norm == pytest.approx(math.sqrt(sum(f * f for f in forces)),
                                                     rel=1e-9)
    assert run_info and run_info[0]['controller'] == figures.controller


@pytest.mark.parametrize('bag', BAGS, ids=[bag.name for bag in BAGS])
def test_run_metadata(bag):
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    run_info = json.loads(info['custom_data']['gastro.run_info'])
    controller, wave = bag.name.split('_', 1)[1], bag.name.split('_', 1)[0]
    if wave.startswith('food'):
        assert run_info['extra']['food_volume_ml'] == wave[4:-2]
    else:
        assert run_info['reference'] == wave
    assert run_info['controller'] == controller
    assert run_info['preset'] == 'paper' and run_info['git_revision'] not in ('', 'unknown')
    assert run_info['extra']['experiment'] == 'reference_bag'
    assert info['storage_identifier'] == 'mcap' and info['version'] == 9


def test_every_message_deserializes_with_rosbags():
    """rosbags (the third reader) opens a bag of the real graph and decodes every message."""
    bag = REFERENCE_DIR / 'sinusoid_fh_sdre'
    store = jazzy_typestore()
    topics = set()
    with AnyReader([bag], default_typestore=store) as reader:
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            topics.add(connection.topic)
    assert {'/clock', '/diagnostics', '/gastro/reference', '/gastro/control/state',
            *(f'/gastro/{c}/displacement' for c in RIG.channel_names),
            *(f'/gastro/{c}/pressure_cmd' for c in RIG.channel_names)} <= topics
