"""The recorder executable over DDS: what it records, QoS, metadata, SIGINT/SIGTERM/SIGKILL,
sqlite3, startup errors, refused parameter changes and a full disk.

An in-process publisher graph (own rclpy Context, the recorder's random domain) plays sensors,
sequencer and diagnostics; the recorder runs as a user starts it (``ros2 run``).
"""

import json
import os
import signal
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from mcap.reader import make_reader
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import Range
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from gastro_bags.typesupport import jazzy_typestore
from gastro_description.diagnostics import Status
from gastro_ros.qos import REFERENCE_QOS, SENSOR_QOS
from gastro_testing.processes import NodeProcess, isolated_ros_env, run_to_completion, wait_for

pytestmark = pytest.mark.ros
DISPLACEMENT = '/gastro/pa1/displacement'
REFERENCE = '/gastro/reference'


class Graph:
    """Publishers standing in for sensors (best effort), sequencer (reliable), diagnostics."""

    def __init__(self, env, *, big_reference_after_s: float | None = None):
        self.context = Context()
        rclpy.init(context=self.context, domain_id=int(env['ROS_DOMAIN_ID']))
        self.node = rclpy.create_node('fake_graph', namespace='/gastro', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.displacement = self.node.create_publisher(Range, 'pa1/displacement', SENSOR_QOS)
        self.reference = self.node.create_publisher(JointTrajectory, 'reference', REFERENCE_QOS)
        self.diagnostics = self.node.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.outside = self.node.create_publisher(String, '/elsewhere/chatter', 10)
        self.published = 0
        self.published_at: list[float] = []
        self.references = 0
        self.big_references = 0
        self.big_after = big_reference_after_s
        self._big: JointTrajectory | None = None
        self.started = time.monotonic()
        self.timer = self.node.create_timer(0.005, self._tick)

    def _tick(self):
        message = Range()
        message.header.stamp = self.node.get_clock().now().to_msg()
        message.header.frame_id = 'pa1'
        message.range = float(self.published)
        self.displacement.publish(message)
        self.published += 1
        self.published_at.append(time.monotonic())
        if self.published % 5 == 0:
            big = self.big_after is not None and time.monotonic() - self.started > self.big_after
            trajectory = self._big_trajectory() if big else JointTrajectory(
                joint_names=['pa1'] * 7, points=[self._point()])
            self.big_references += big
            trajectory.header.stamp = message.header.stamp
            self.reference.publish(trajectory)
            self.references += 1
        if self.published % 100 == 0:
            array = DiagnosticArray()
            array.header.stamp = message.header.stamp
            array.status = [DiagnosticStatus(name='fake', message='ok')]
            self.diagnostics.publish(array)
            self.outside.publish(String(data='not recorded'))

    def arm_big_references(self, *, after_s: float) -> None:
        """Big references from ``after_s`` on: armed once the recorder is there, since its
        start-up can take longer than that at load and a big one would then be its first."""
        self.started = time.monotonic()
        self.big_after = after_s

    @staticmethod
    def _point() -> JointTrajectoryPoint:
        return JointTrajectoryPoint(positions=[0.006] * 7, velocities=[0.0] * 7,
                                    accelerations=[0.0] * 7)

    def _big_trajectory(self) -> JointTrajectory:
        # One message larger than the 1.5 MB file limit (10,000 points, ~1.75 MB): the first
        # one the recorder writes fills its "disk", whatever the publishing rate. Smaller ones
        # had to add up within one 1 s split, which a fake starved at load 28 never managed.
        if self._big is None:
            self._big = JointTrajectory(joint_names=['pa1'] * 7,
                                        points=[self._point() for _ in range(10_000)])
        return self._big

    def spin(self, seconds: float):
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.002)

    def wait_recorder(self, process: NodeProcess, timeout_s: float = 30.0) -> bool:
        """Until the recorder has matched both publishers, both ways: it subscribes the graph's
        topics before they are published, so this side may see its reader before the recorder
        has discovered this writer (until then the recorder's reader drops what it gets); its
        log says when it has (recording <topic>)."""
        return wait_for(lambda: self.displacement.get_subscription_count() > 0 and
                        self.reference.get_subscription_count() > 0 and
                        f'recording {DISPLACEMENT} ' in process.output() and
                        f'recording {REFERENCE} ' in process.output(),
                        timeout_s=timeout_s, spin=lambda t: self.executor.spin_once(
                            timeout_sec=t))

    def fill_until(self, predicate, *, big_references: int = 20,
                   timeout_s: float = 600.0) -> bool:
        """Spin until ``predicate()``, or until ``big_references`` more big references (each
        one past the 1.5 MB limit on its own) were sent without it: bounded by data, not by wall
        time, since on a loaded machine this node's 5 ms timer runs late (``timeout_s`` only
        stops a run that sends nothing at all)."""
        limit = self.big_references + big_references
        deadline = time.monotonic() + timeout_s
        while not predicate():
            if self.big_references > limit or time.monotonic() > deadline:
                return False
            self.spin(0.05)
        return True

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def env():
    return isolated_ros_env()


@pytest.fixture
def graph(env):
    fake = Graph(env)
    yield fake
    fake.close()


def recorder(env, output: Path, *params: str, log: Path | None = None) -> NodeProcess:
    args = ['--ros-args', '-r', '__ns:=/gastro', '-p', f'output:={output}']
    for param in params:
        args += ['-p', param]
    return NodeProcess('gastro_bags', 'recorder', *args, env=env,
                       log_path=log or output.parent / 'recorder.log')


def read_bag(path: Path):
    with AnyReader([path], default_typestore=jazzy_typestore()) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        values = [reader.deserialize(raw, c.msgtype).range
                  for c, _, raw in reader.messages() if c.topic == DISPLACEMENT]
        references = [reader.deserialize(raw, c.msgtype)
                      for c, _, raw in reader.messages() if c.topic == REFERENCE]
    return topics, values, references


def assert_contiguous(values, bag: Path):
    """Every displacement from the first recorded to the last is in the bag, in order, or
    counted lost by the recorder (``gastro.lost_messages``): nothing is missing silently.

    A best-effort stream on a loaded machine may lose samples in the middleware before the
    recorder sees them (see the README, "The recorder at 20k msg/s"); each one is a gap in the
    publisher's sequence numbers, which the recorder counts independently of what it writes.
    """
    assert values, 'nothing recorded'
    assert values == sorted(set(values)), 'out of order or repeated'
    assert all(v == int(v) for v in values)
    missing = int(values[-1]) - int(values[0]) + 1 - len(values)
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    lost = json.loads(info['custom_data'].get('gastro.lost_messages', '{"topics": {}}'))
    counted = lost['topics'].get(DISPLACEMENT, 0)
    if missing:
        print(f'\nFIGURE {missing} of {missing + len(values)} displacements lost before the '
              f'recorder, {counted} counted')
    # the count in metadata.yaml is written with each split: it covers the splits on disk
    assert missing == counted, f'{missing} displacements missing, {counted} counted lost'
    assert missing <= 0.5 * len(values), f'{missing} of {len(values)} lost'


def test_records_namespace_diagnostics_with_matched_qos_and_run_info(env, graph, tmp_path):
    bag = tmp_path / 'bag'
    params_file = tmp_path / 'controller.yaml'
    params_file.write_text('controller:\n  ros__parameters:\n    kp_n_per_mm: 5.0\n')
    process = recorder(env, bag, 'controller:=pd', 'preset:=paper', 'seed:=7',
                       'reference:=sinusoid', f'parameters_file:={params_file}',
                       "run_info:=['food_volume_ml=40','note=repeat 1']",
                       log=tmp_path / 'recorder.log').start()
    try:
        assert graph.wait_recorder(process), process.output()
        # 2.2 s (two 1 s splits) and 440 displacements (2.2 s at 200 Hz): on a loaded machine
        # the fake's timer runs late, so the count is waited for, not assumed from the time
        first = graph.published
        graph.spin(2.2)
        assert wait_for(lambda: graph.published - first >= 440, timeout_s=120.0,
                        spin=lambda t: graph.spin(t))
    finally:
        code = process.stop(signal.SIGINT)
    assert code == 0, process.output()
    topics, values, references = read_bag(bag)
    assert {DISPLACEMENT: 'sensor_msgs/msg/Range',
            REFERENCE: 'trajectory_msgs/msg/JointTrajectory',
            '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
            '/gastro/run_info': 'std_msgs/msg/String'}.items() <= topics.items()
    assert '/elsewhere/chatter' not in topics
    assert_contiguous(values, bag)
    assert len(values) > 200
    assert all(len(r.joint_names) == 7 for r in references) and len(references) > 40
    assert not (bag / '.recording').exists()
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles'][0]
           for t in info['topics_with_message_count']
           if t['topic_metadata']['offered_qos_profiles']}
    assert qos[DISPLACEMENT]['reliability'] == 'best_effort'
    assert qos[REFERENCE]['reliability'] == 'reliable'
    assert len(info['relative_file_paths']) >= 2  # ~1 s splits
    run_info = json.loads(info['custom_data']['gastro.run_info'])
    assert run_info['controller'] == 'pd' and run_info['seed'] == 7
    assert run_info['extra'] == {'food_volume_ml': '40', 'note': 'repeat 1'}
    assert run_info['parameters'] == {'controller': {'ros__parameters': {'kp_n_per_mm': 5.0}}}
    assert run_info['git_revision']
    assert run_info['sensor_chain'] == {
        'source': 'not recorded', 'reason': 'no sensors node /gastro/sensors seen while recording'}
    # second reader: the mcap library on every split, decoded by rclpy
    mcap_values = []
    for name in info['relative_file_paths']:
        with open(bag / name, 'rb') as stream:
            for _, channel, message in make_reader(stream).iter_messages():
                if channel.topic == DISPLACEMENT:
                    mcap_values.append(deserialize_message(message.data, Range).range)
                if channel.topic == '/gastro/run_info':
                    assert json.loads(deserialize_message(message.data, String).data)[
                        'preset'] == 'paper'
    assert mcap_values == values


def test_wall_time_receive_stamps_are_the_middlewares_not_the_poll(env, graph, tmp_path):
    # The recorder takes queued samples every poll_period_s; on wall time each sample still gets
    # its own receive time (rosbag2's), not the time of the poll that took it.
    bag = tmp_path / 'bag'
    process = recorder(env, bag, 'poll_period_s:=0.05', log=tmp_path / 'recorder.log').start()
    try:
        assert graph.wait_recorder(process), process.output()
        # 300 displacements (1.5 s at 200 Hz), counted: at load the fake's timer runs late
        first = graph.published
        assert wait_for(lambda: graph.published - first >= 300, timeout_s=120.0,
                        spin=lambda t: graph.spin(t))
    finally:
        code = process.stop(signal.SIGINT)
    assert code == 0, process.output()
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        rows = [(timestamp, reader.deserialize(raw, c.msgtype).header.stamp)
                for c, timestamp, raw in reader.messages() if c.topic == DISPLACEMENT]
    assert len(rows) > 100
    received = [timestamp for timestamp, _ in rows]
    # published every 5 ms, polled every 50 ms: poll-time stamps would come ~10 to a value
    assert len(set(received)) > 0.9 * len(received)
    for timestamp, stamp in rows:
        age_s = (timestamp - (stamp.sec * 1_000_000_000 + stamp.nanosec)) * 1e-9
        assert 0.0 <= age_s < 0.5, age_s


def test_sim_time_nothing_stamped_before_the_first_clock(env, graph, tmp_path):
    # On sim time the recorder stamps with its node clock, which reads 0 until a non-zero
    # /clock arrives (gastro's simulator publishes /clock = 0 first). What it takes before that
    # is held and written at the first clock time: read back with rosbags, no log_time is 0,
    # none is before the first non-zero /clock in the bag, and nothing published is missing.
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock as ClockMessage

    bag = tmp_path / 'bag'
    clock = graph.node.create_publisher(ClockMessage, '/clock', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))  # as the simulator's
    process = recorder(env, bag, 'use_sim_time:=true', log=tmp_path / 'recorder.log').start()
    start_ns = 1_000 * 10 ** 9  # a run's clock far from 0: a 0 stamp cannot pass for it
    sim_ns = [0]

    def tick_clock() -> None:
        message = ClockMessage()
        message.clock.sec, message.clock.nanosec = divmod(sim_ns[0], 10 ** 9)
        clock.publish(message)
        if sim_ns[0]:
            sim_ns[0] += 5_000_000
    graph.node.create_timer(0.005, tick_clock)
    try:
        assert graph.wait_recorder(process), process.output()
        # matched both ways with /clock = 0 on the wire: all of this must be held
        assert wait_for(lambda: 'recording /clock ' in process.output(), timeout_s=30.0,
                        spin=lambda t: graph.executor.spin_once(timeout_sec=t))
        # 150 displacements on /clock = 0 (bounded by data: at load 37 this fake's 5 ms timer
        # sent fewer than 100 in 1 s)
        matched = graph.published
        assert wait_for(lambda: graph.published >= matched + 150, timeout_s=120.0,
                        spin=lambda t: graph.executor.spin_once(timeout_sec=t))
        held_before = graph.published
        sim_ns[0] = start_ns
        assert wait_for(lambda: 'clock started at' in process.output(), timeout_s=30.0,
                        spin=lambda t: graph.executor.spin_once(timeout_sec=t)), \
            process.output()
        graph.spin(1.5)
    finally:
        code = process.stop(signal.SIGINT)
    assert code == 0, process.output()
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        rows = [(c.topic, timestamp, raw) for c, timestamp, raw in reader.messages()]
        clocks = [reader.deserialize(raw, 'rosgraph_msgs/msg/Clock').clock
                  for topic, _, raw in rows if topic == '/clock']
        values = [reader.deserialize(raw, 'sensor_msgs/msg/Range').range
                  for topic, _, raw in rows if topic == DISPLACEMENT]
        run_infos = [json.loads(reader.deserialize(raw, 'std_msgs/msg/String').data)
                     for topic, _, raw in rows if topic == '/gastro/run_info']
    log_times = [timestamp for _, timestamp, _ in rows]
    first_clock_ns = min(c.sec * 10 ** 9 + c.nanosec for c in clocks
                         if c.sec * 10 ** 9 + c.nanosec > 0)
    assert first_clock_ns >= start_ns
    assert 0 not in log_times
    assert min(log_times) >= first_clock_ns, (min(log_times), first_clock_ns)
    # every displacement sent before the clock started, from the first recorded, is in the bag
    # (held); after it, a best-effort stream on a loaded machine may lose some on the wire
    assert values[0] < held_before - 100, 'the displacements sent before the clock are missing'
    assert set(range(int(values[0]), held_before)) <= set(values)
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    bag_time = json.loads(info['custom_data']['gastro.run_info'])['bag_time']
    assert bag_time['clock'] == 'sim' and bag_time['dropped_before_first_clock'] == 0
    assert bag_time['first_clock_ns'] >= first_clock_ns
    held = bag_time['held_before_first_clock']
    assert held >= held_before - values[0]
    assert min(log_times) == bag_time['first_clock_ns']
    assert sum(1 for t in log_times if t == bag_time['first_clock_ns']) >= held
    assert run_infos and run_infos[-1]['bag_time'] == bag_time
    print(f'\nFIGURE sim time: {held} message(s) taken before the first /clock, written at '
          f'{bag_time["first_clock_ns"] * 1e-9:.3f} s (first /clock {first_clock_ns * 1e-9:.3f} '
          's), none dropped, no log_time 0')


def _metadata(bag: Path) -> dict:
    try:
        return yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return {}  # not written yet (or being replaced: the rename is atomic, the read is not)


def _closed_splits(bag: Path) -> list[str]:
    return list(_metadata(bag).get('relative_file_paths', []))


def _closed_count(bag: Path, topic: str) -> int:
    """Messages of ``topic`` in the closed splits, as metadata.yaml lists them."""
    return sum(t['message_count'] for t in _metadata(bag).get('topics_with_message_count', [])
               if t['topic_metadata']['name'] == topic)


def test_sigkill_loses_at_most_the_open_split(env, graph, tmp_path):
    # What a SIGKILL may lose is the split being written, and only that: every closed split is
    # on disk, listed, and whole. Not a time bound: a recorder starved of CPU rotates late and
    # receives late, so how many seconds its open split held says nothing about the writer.
    bag = tmp_path / 'bag'
    process = recorder(env, bag, 'split_duration_s:=1.0').start()
    try:
        assert graph.wait_recorder(process), process.output()
        # Two splits closed after the recorder took displacements: splits holding only what
        # came before the match (diagnostics, run info) would leave nothing to check. A
        # loaded machine can close two of those before discovery ends (seen: 2.5 s).
        matched_at = len(_closed_splits(bag))
        assert wait_for(lambda: len(_closed_splits(bag)) >= matched_at + 2
                        and _closed_count(bag, DISPLACEMENT) > 0, timeout_s=60.0,
                        spin=lambda t: graph.executor.spin_once(timeout_sec=t)), \
            process.output()
        os.killpg(process.process.pid, signal.SIGKILL)
        killed_at = time.monotonic()
        process.process.wait(timeout=10)
    finally:
        process.stop()
    assert process.process.returncode == -signal.SIGKILL
    topics, values, _ = read_bag(bag)
    assert_contiguous(values, bag)
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    listed = info['relative_file_paths']
    assert len(listed) >= 2
    assert sorted(listed) == sorted(path.name for path in bag.glob('*.mcap'))
    counted = {t['topic_metadata']['name']: t['message_count']
               for t in info['topics_with_message_count']}
    assert counted[DISPLACEMENT] == len(values)  # every message of a closed split is there
    staging = bag / '.recording'
    open_splits = list(staging.iterdir()) if staging.exists() else []
    assert len(open_splits) <= 1, open_splits  # the one split being written, no other
    for name in listed:
        with open(bag / name, 'rb') as stream:
            assert make_reader(stream).get_summary() is not None
    last = int(values[-1])
    published_before_kill = sum(1 for t in graph.published_at if t <= killed_at)
    print(f'\nFIGURE recorder SIGKILL: {len(values)} displacement messages kept in '
          f'{len(listed)} closed splits, {published_before_kill - last - 1} lost = '
          f'{killed_at - graph.published_at[last]:.2f} s before the kill (split 1.0 s)')


def test_sigterm_closes_a_sqlite3_bag(env, graph, tmp_path):
    bag = tmp_path / 'bag'
    process = recorder(env, bag, 'storage:=sqlite3').start()
    try:
        assert graph.wait_recorder(process)
        graph.spin(1.0)
    finally:
        code = process.stop(signal.SIGTERM)
    assert code == 0
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['storage_identifier'] == 'sqlite3'
    assert all(name.endswith('.db3') for name in info['relative_file_paths'])
    _, values, _ = read_bag(bag)
    assert_contiguous(values, bag)


def test_parameter_changes_are_refused_while_recording(env, graph, tmp_path):
    bag = tmp_path / 'bag'
    process = recorder(env, bag).start()
    try:
        assert graph.wait_recorder(process)
        client = AsyncParameterClient(graph.node, '/gastro/recorder')
        assert client.wait_for_services(timeout_sec=20.0)
        future = client.set_parameters([Parameter('split_duration_s', value=5.0)])
        assert wait_for(future.done, timeout_s=10.0,
                        spin=lambda t: graph.executor.spin_once(timeout_sec=t))
        result = future.result().results[0]
        # declared read-only (rclpy refuses it before the node's callback)
        assert not result.successful and 'read-only' in result.reason, result.reason
        graph.spin(1.0)
    finally:
        assert process.stop(signal.SIGINT) == 0
    _, values, _ = read_bag(bag)
    assert_contiguous(values, bag)


@pytest.mark.parametrize('params, fragment', [
    (['storage:=rosbag1'], '-p storage:=rosbag1: must be one of mcap, sqlite3'),
    (['split_duration_s:=0.0'], '-p split_duration_s:=0.0: must be in 0.05 .. 60'),
    (["run_info:=['no_equals_sign']"], "parameter 'run_info': expected key=value"),
    (['min_free_space_mb:=900000000.0'], 'not enough free space'),
])
def test_bad_parameters_are_one_line_at_startup(env, tmp_path, params, fragment):
    args = ['ros2', 'run', 'gastro_bags', 'recorder', '--ros-args',
            '-p', f'output:={tmp_path / "bag"}']
    for param in params:
        args += ['-p', param]
    result = run_to_completion(args, env=env, timeout_s=60)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines()[-1].startswith('error: ')
    assert fragment in result.stderr and 'Traceback' not in result.stderr


def test_unwritable_output_is_one_line(env, tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('x')
    result = run_to_completion(['ros2', 'run', 'gastro_bags', 'recorder', '--ros-args', '-p',
                                f'output:={blocker / "bag"}'], env=env, timeout_s=60)
    assert result.returncode == 2
    assert result.stderr.strip() == (f'error: cannot create bag {blocker / "bag"}: '
                                     'Not a directory')


def _recorder_statuses(fake: Graph) -> list[tuple[str, int, str, dict[str, str]]]:
    """Every recorder status the fake graph hears on /diagnostics: name, level, message, values."""
    statuses: list[tuple[str, int, str, dict[str, str]]] = []
    fake.node.create_subscription(
        DiagnosticArray, '/diagnostics', lambda array: statuses.extend(
            (s.name, s.level[0], s.message, {kv.key: kv.value for kv in s.values})
            for s in array.status if s.name.startswith('recorder')), 50)
    return statuses


def _prlimit_recorder(env, bag: Path, log: Path, *params: str) -> NodeProcess:
    """RLIMIT_FSIZE (prlimit) makes every file beyond 1.5 MB fail with EFBIG, as a full disk."""
    process = NodeProcess('prlimit', '', env=env, log_path=log)
    process.command = ['prlimit', '--fsize=1500000', 'ros2', 'run', 'gastro_bags', 'recorder',
                       '--ros-args', '-r', '__ns:=/gastro', '-p', f'output:={bag}']
    for param in params:
        process.command += ['-p', param]
    return process


def _call(fake: Graph, client, request):
    assert client.wait_for_service(timeout_sec=20.0)
    future = client.call_async(request)
    assert wait_for(future.done, timeout_s=20.0,
                    spin=lambda t: fake.executor.spin_once(timeout_sec=t))
    return future.result()


def test_disk_full_without_restart_stops_cleanly_keeping_closed_splits(env, tmp_path):
    fake = Graph(env)
    bag = tmp_path / 'bag'
    process = _prlimit_recorder(env, bag, tmp_path / 'log', 'restart_on_failure:=false')
    try:
        process.start()
        assert fake.wait_recorder(process)
        fake.arm_big_references(after_s=3.0)
        assert fake.fill_until(lambda: not process.running()), \
            f'the recorder did not stop after {fake.big_references} big references'
    finally:
        code = process.stop(signal.SIGINT)
        fake.close()
    assert code == 1, process.output()
    assert 'error: cannot write bag' in process.output() and 'File too large' in process.output()
    assert not (tmp_path / 'bag-2').exists()
    _, values, _ = read_bag(bag)
    assert_contiguous(values, bag)
    assert len(values) > 100


def test_restarted_without_restart_on_failure_reports_until_acknowledged(env, graph, tmp_path):
    # what scripts/launch.sh starts after a recorder died, restart_on_failure false: no bag,
    # "not recording" on /diagnostics (the interruption an ERROR until acknowledged, the state
    # an ERROR until recording again); ~/record true starts a new bag next to the old one
    from std_srvs.srv import SetBool, Trigger

    statuses = _recorder_statuses(graph)
    acknowledge = graph.node.create_client(Trigger, '/gastro/recorder/acknowledge')
    record = graph.node.create_client(SetBool, '/gastro/recorder/record')
    bag = tmp_path / 'bag'
    bag.mkdir()  # the bag of the recorder that died
    process = recorder(env, bag, 'restart_on_failure:=false',
                       'interrupted:=exit code 137 (SIGKILL)', f'previous_bag:={bag}',
                       log=tmp_path / 'recorder.log').start()
    try:
        assert wait_for(lambda: {Status.RECORDER_INTERRUPTION, Status.RECORDER} <= {
            name for name, level, _, _ in statuses if level == 2}, timeout_s=30.0,
                        spin=lambda t: graph.spin(t)), process.output()
        interruption = [values for name, level, _, values in statuses
                        if name == Status.RECORDER_INTERRUPTION][-1]
        assert interruption['detail'] == 'exit code 137 (SIGKILL)'
        assert interruption['previous_bag'] == str(bag)
        state = [(level, message, values) for name, level, message, values in statuses
                 if name == Status.RECORDER][-1]
        assert state[:2] == (2, 'not recording (detail)') and 'restart_on_failure' in state[2][
            'detail']
        assert not (tmp_path / 'bag-2').exists()
        reply = _call(graph, acknowledge, Trigger.Request())
        assert reply.success and 'SIGKILL' in reply.message, reply.message
        count = len(statuses)
        assert wait_for(lambda: any(name == Status.RECORDER_INTERRUPTION and level == 0
                                    for name, level, _, _ in statuses[count:]), timeout_s=10.0,
                        spin=lambda t: graph.spin(t))
        # acknowledged, and still not recording: the state stays an error
        assert [level for name, level, _, _ in statuses[count:] if name == Status.RECORDER][
            -1] == 2
        assert not _call(graph, acknowledge, Trigger.Request()).success
        reply = _call(graph, record, SetBool.Request(data=True))
        assert reply.success and reply.message.endswith('bag-2'), reply.message
        count = len(statuses)
        assert wait_for(lambda: any(name == Status.RECORDER and level == 0
                                    for name, level, _, _ in statuses[count:]), timeout_s=10.0,
                        spin=lambda t: graph.spin(t))
        graph.spin(1.5)
    finally:
        code = process.stop(signal.SIGINT)
    assert code == 0, process.output()
    _, values, _ = read_bag(tmp_path / 'bag-2')
    assert_contiguous(values, tmp_path / 'bag-2')
    info = yaml.safe_load((tmp_path / 'bag-2' / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']
    continues = json.loads(info['custom_data']['gastro.run_info'])['continues_from']
    assert continues['previous_bag'] == str(bag) and continues['messages_not_recorded'] is None


def test_disk_full_records_again_into_a_new_bag(env, tmp_path):
    # restart_on_failure (default): after the failure the recorder opens bag-2 (after 1 s),
    # which records once the big messages stop; the interruption stays an error on
    # /diagnostics until acknowledged, and bag-2's run info says what it continues
    from std_srvs.srv import Trigger

    fake = Graph(env)
    statuses = _recorder_statuses(fake)
    acknowledge = fake.node.create_client(Trigger, '/gastro/recorder/acknowledge')
    bag = tmp_path / 'bag'
    process = _prlimit_recorder(env, bag, tmp_path / 'log')
    try:
        process.start()
        assert fake.wait_recorder(process)
        fake.arm_big_references(after_s=3.0)
        assert fake.fill_until(lambda: any(name == Status.RECORDER and level == 2 for
                                           name, level, _, _ in statuses)), \
            process.output()[-2000:]
        fake.big_after = None  # the disk has room again (small messages only)
        assert wait_for(lambda: 'recording again to' in process.output(), timeout_s=40.0,
                        spin=lambda t: fake.spin(t)), process.output()[-2000:]
        count = len(statuses)
        assert wait_for(lambda: any(name == Status.RECORDER and level == 0
                                    for name, level, _, _ in statuses[count:]), timeout_s=10.0,
                        spin=lambda t: fake.spin(t))
        # splits closed in the new bag, holding what the checks below count on (bounded by
        # data: at load 30 this fake's 5 ms timer published 22 displacements in 2.5 s)
        assert wait_for(lambda: any(_closed_count(b, DISPLACEMENT) > 50
                                    for b in tmp_path.glob('bag-*')), timeout_s=120.0,
                        spin=lambda t: fake.spin(t)), process.output()[-2000:]
        after = [(name, level, message) for name, level, message, _ in statuses[count:]]
        # recording again, and the interruption an ERROR until someone acknowledges it
        assert (Status.RECORDER_INTERRUPTION, 2,
                'recording was interrupted: acknowledge to clear') in after
        reply = _call(fake, acknowledge, Trigger.Request())
        assert reply.success and 'File too large' in reply.message, reply.message
        count = len(statuses)
        assert wait_for(lambda: any(name == Status.RECORDER_INTERRUPTION and level == 0
                                    for name, level, _, _ in statuses[count:]), timeout_s=10.0,
                        spin=lambda t: fake.spin(t))
    finally:
        code = process.stop(signal.SIGINT)
        fake.close()
    assert code == 1, process.output()  # the run had a failure to record: said at exit
    _, first, _ = read_bag(bag)
    assert_contiguous(first, bag)
    new_bags = sorted(tmp_path.glob('bag-*'))
    assert new_bags, list(tmp_path.iterdir())
    _, values, _ = read_bag(new_bags[-1])
    assert_contiguous(values, new_bags[-1])
    assert len(values) > 50 and values[0] > first[-1]
    info = yaml.safe_load((new_bags[-1] / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']
    continues = json.loads(info['custom_data']['gastro.run_info'])['continues_from']
    assert continues['previous_bag'] in {str(bag), *map(str, new_bags[:-1])}
    assert 'File too large' in continues['reason']
    assert continues['messages_not_recorded'] >= 0
    print(f'\nFIGURE disk full: {len(first)} displacements in {bag.name}, '
          f'{len(new_bags)} new bag(s), {len(values)} in {new_bags[-1].name} '
          f'({values[0] - first[-1] - 1:.0f} in neither: the failed open split and the wait; '
          f'{continues["messages_not_recorded"]} messages of all topics taken and dropped '
          'while waiting)')


def test_lost_messages_are_counted_per_topic_in_the_bag_and_on_diagnostics(env, graph, tmp_path):
    # The recorder is stopped (SIGSTOP: not scheduled at all, as on a machine far too loaded)
    # while 30000 best-effort samples are sent, more than its transport and its queue
    # (SUBSCRIPTION_DEPTH) hold. What it never got must be counted exactly: recorded + lost =
    # sent, whatever the machine's load decided about how many got through.
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import UInt32

    burst_count = 30000
    bag = tmp_path / 'bag'
    burst = graph.node.create_publisher(UInt32, 'burst', QoSProfile(
        depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    process = recorder(env, bag, log=tmp_path / 'recorder.log').start()
    statuses: list[tuple[str, dict[str, str]]] = []
    graph.node.create_subscription(
        DiagnosticArray, '/diagnostics', lambda array: statuses.extend(
            (s.name, {kv.key: kv.value for kv in s.values}) for s in array.status), 50)
    sent = 0

    def send() -> None:
        nonlocal sent
        burst.publish(UInt32(data=sent))
        sent += 1
    try:
        assert graph.wait_recorder(process), process.output()
        assert wait_for(lambda: burst.get_subscription_count() > 0, timeout_s=30.0,
                        spin=lambda t: graph.executor.spin_once(timeout_sec=t)), \
            process.output()
        graph.spin(1.0)  # matched both ways
        # the first samples set where the publisher's numbering stands (what a publisher sent
        # before the recorder's first take of it is not the recorder's loss)
        for _ in range(20):
            send()
            graph.spin(0.02)
        graph.spin(1.0)
        os.killpg(process.process.pid, signal.SIGSTOP)
        try:
            for _ in range(burst_count):
                send()
        finally:
            os.killpg(process.process.pid, signal.SIGCONT)
        graph.spin(2.0)
        for _ in range(20):  # after the burst: the last ones close the count
            send()
            graph.spin(0.05)
        graph.spin(2.5)  # a split rotation after the burst
    finally:
        code = process.stop(signal.SIGINT)
    assert code == 0, process.output()
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        recorded = [reader.deserialize(raw, c.msgtype).data
                    for c, _, raw in reader.messages() if c.topic == '/gastro/burst']
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    lost = json.loads(info['custom_data']['gastro.lost_messages'])
    counted = lost['topics'].get('/gastro/burst', 0)
    print(f'\nFIGURE recorder stopped during a burst of {burst_count}: recorded '
          f'{len(recorded)} of {sent} sent, counted lost {counted} (sequence gaps '
          f'{lost["sequence_gaps"]}, message-lost events {lost["lost_events"]})')
    assert recorded == sorted(recorded)
    assert recorded[0] == 0 and recorded[-1] == sent - 1, (recorded[:3], recorded[-3:])
    assert counted > 0
    assert len(recorded) + counted == sent
    assert any(name == Status.RECORDER_LOST_MESSAGES and '/gastro/burst' in values
               for name, values in statuses), statuses[-5:]
    assert 'message(s) lost so far' in process.output()


def test_start_up_loss_of_a_graph_topic_and_of_a_discovered_one(env, tmp_path):
    # The recorder subscribes the graph's topics before it says 'ready' (what scripts/launch.sh
    # --ready waits for); a node started after that loses to the recorder only what it sends
    # before the two have discovered each other. A topic outside the graph's is subscribed once
    # discovered (every discovery_period_s). Figures: samples (5 ms apart) missing at the start.
    bag = tmp_path / 'bag'
    process = recorder(env, bag).start()
    context = None
    try:
        assert wait_for(lambda: ']: ready: subscribed to' in process.output(), timeout_s=60.0), \
            process.output()
        context = Context()
        rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
        node = rclpy.create_node('late_graph', namespace='/gastro', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        graph_topic = node.create_publisher(Range, 'pa1/displacement', SENSOR_QOS)
        other_topic = node.create_publisher(Range, 'probe/range', SENSOR_QOS)
        sent = [0]

        def tick():
            for publisher in (graph_topic, other_topic):
                publisher.publish(Range(range=float(sent[0])))
            sent[0] += 1
        node.create_timer(0.005, tick)
        deadline = time.monotonic() + 4.0
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.002)
    finally:
        code = process.stop(signal.SIGINT)
        if context is not None:
            rclpy.try_shutdown(context=context)
    assert code == 0, process.output()
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        values = {topic: [reader.deserialize(raw, c.msgtype).range
                          for c, _, raw in reader.messages() if c.topic == topic]
                  for topic in (DISPLACEMENT, '/gastro/probe/range')}
    assert_contiguous(values[DISPLACEMENT], bag)
    assert values['/gastro/probe/range'], 'the discovered topic was not recorded'
    missing = {topic: int(v[0]) for topic, v in values.items()}
    print(f'\nFIGURE recorder start-up, publisher started after ready: graph topic (subscribed '
          f'ahead) first {missing[DISPLACEMENT]} samples missing '
          f'({missing[DISPLACEMENT] * 5} ms), discovered topic first '
          f'{missing["/gastro/probe/range"]} ({missing["/gastro/probe/range"] * 5} ms) of '
          f'{sent[0]} sent')


def test_sensor_chain_from_the_sensors_node_parameters_into_the_run_info(env, tmp_path):
    # The sensors node (on the fake rig's bus) with a chain that is not its default; the
    # recorder reads it over its parameter service, and a change while recording is appended
    # with its time. Read back from the bag: metadata.yaml and the last run_info message.
    bag = tmp_path / 'bag'
    process = recorder(env, bag, log=tmp_path / 'recorder.log').start()
    sensors = NodeProcess(
        'gastro_sensors', 'sensors', '--ros-args', '-r', '__ns:=/gastro', '-p',
        'bus:=fake:period_s=4.0', '-p', 'rate_hz:=50.0', '-p', 'filter_cutoff_hz:=7.5', '-p',
        'filter_order:=3',
        env=env, log_path=tmp_path / 'sensors.log')
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('chain_test', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def spin(t: float) -> None:
        executor.spin_once(timeout_sec=t)
    try:
        assert wait_for(lambda: ']: ready' in process.output(), timeout_s=60.0), process.output()
        sensors.start()
        assert wait_for(lambda: 'sensor chain from /gastro/sensors' in process.output(),
                        timeout_s=90.0, spin=spin), process.output() + sensors.output()
        client = AsyncParameterClient(node, '/gastro/sensors')
        assert client.wait_for_services(timeout_sec=20.0)
        future = client.set_parameters([Parameter('filter_cutoff_hz', value=5.0)])
        assert wait_for(future.done, timeout_s=20.0, spin=spin)
        assert future.result().results[0].successful, future.result()
        assert wait_for(lambda: 'sensor chain changed while recording' in process.output(),
                        timeout_s=20.0, spin=spin), process.output()
        spin(1.2)  # the next split closes with the metadata
    finally:
        sensors.stop(signal.SIGINT)
        code = process.stop(signal.SIGINT)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert code == 0, process.output()
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    chain = json.loads(info['custom_data']['gastro.run_info'])['sensor_chain']
    assert (chain['filter_cutoff_hz'], chain['filter_order'], chain['rate_hz']) == (7.5, 3, 50.0)
    assert chain['source'] == 'sensors node parameters' and chain['node'] == '/gastro/sensors'
    assert [(c['name'], c['value']) for c in chain['changes']] == [('filter_cutoff_hz', 5.0)]
    assert chain['changes'][0]['stamp_ns'] > 0
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        texts = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()
                 if c.topic == '/gastro/run_info']
    assert len(texts) >= 3  # at start, when the chain was read, when it changed
    assert json.loads(texts[0])['sensor_chain']['source'] == 'not recorded'
    assert json.loads(texts[-1])['sensor_chain'] == chain
