"""The installed `sequencer` executable over DDS: stamps, rate, names, values, services,
parameters, sim time, and one-line startup errors."""

from __future__ import annotations

import copy
import re
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from gastro_description.rig import default_rig_file, load_rig
from gastro_ros.qos import DIAGNOSTICS_QOS, REFERENCE_QOS
from gastro_ros.stamps import seconds_to_stamp
from gastro_sequencer.sequencer import Sequencer
from gastro_sequencer.settings import SequencerSettings, build_source
from gastro_testing.processes import NodeProcess, isolated_ros_env, run_to_completion, wait_for

pytestmark = pytest.mark.ros

RIG = load_rig()
NODE = '/gastro/sequencer'
PHASE_ZERO = re.compile(r'phase zero at ([0-9.]+) s')


class Probe:
    """A test-side node in its own context: subscribes to the reference, calls the services."""

    def __init__(self, env: dict[str, str]) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(env['ROS_DOMAIN_ID']))
        self.node = rclpy.create_node('probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.messages: list[JointTrajectory] = []
        self.diagnostics: list[DiagnosticArray] = []
        self.node.create_subscription(JointTrajectory, '/gastro/reference',
                                      self.messages.append, REFERENCE_QOS)
        self.node.create_subscription(DiagnosticArray, '/diagnostics',
                                      self.diagnostics.append, DIAGNOSTICS_QOS)
        self.clock = self.node.create_publisher(Clock, '/clock', 10)
        self.clients = {name: self.node.create_client(Trigger, f'{NODE}/{name}')
                        for name in ('start', 'stop', 'restart')}
        self.parameters = self.node.create_client(SetParameters, f'{NODE}/set_parameters')

    def spin(self, timeout_s: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def spin_for(self, duration_s: float) -> None:
        deadline = time.monotonic() + duration_s
        while time.monotonic() < deadline:
            self.spin(0.01)

    def wait_connected(self) -> None:
        assert wait_for(lambda: self.node.count_publishers('/gastro/reference') > 0
                        and all(client.service_is_ready() for client in self.clients.values())
                        and self.parameters.service_is_ready(),
                        timeout_s=20.0, spin=self.spin), 'sequencer did not come up'
        # an empty request changes nothing: it may be repeated (see call)
        assert self.call(self.parameters, SetParameters.Request(), repeatable=True).results == []

    def call(self, client, request, *, repeatable: bool = False):
        """The service's reply to ``request``.

        service_is_ready() sees only this side's matches: the server may serve the first request
        before its reply writer has matched this client's reply reader, and then drops the
        reply (Fast DDS's rmw waits only briefly for that match; a loaded machine takes longer:
        one call in a suite run got no reply in 10 s although service_is_ready() held). So the
        first call on each client is one whose repeat changes nothing more than it did
        (``repeatable``), sent again while unanswered, as a real client retries a lost call.
        Once a reply came the path stays matched, and every later call is made once.
        """
        deadline = time.monotonic() + 30.0
        while True:
            future = client.call_async(request)
            if wait_for(future.done, timeout_s=2.0 if repeatable else 10.0, spin=self.spin):
                return future.result()
            client.remove_pending_request(future)  # a late reply to it is dropped
            assert repeatable and time.monotonic() < deadline, 'no service reply'

    def trigger(self, name: str, *, repeatable: bool = False) -> Trigger.Response:
        return self.call(self.clients[name], Trigger.Request(), repeatable=repeatable)

    def set_parameters(self, **values: object):
        request = SetParameters.Request()
        request.parameters = [Parameter(name, value=value).to_parameter_msg()
                              for name, value in values.items()]
        return self.call(self.parameters, request).results

    def now_s(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9

    def collect(self, duration_s: float, *, since_s: float) -> list[JointTrajectory]:
        """Messages stamped at or after ``since_s`` arriving within ``duration_s`` (a loaded
        machine may deliver older ones late: those are left out)."""
        self.messages.clear()
        self.spin_for(duration_s)
        return [m for m in self.messages if stamp_ns(m) * 1e-9 >= since_s]

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def stamp_ns(message: JointTrajectory) -> int:
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec


def expected_points(settings: SequencerSettings, phase_zero_s: float,
                    message: JointTrajectory):
    """What the core says for each point of ``message`` (independent of the node's state)."""
    sequencer = Sequencer(build_source(RIG, settings))
    sequencer.restart(phase_zero_s)
    offsets_ns = [p.time_from_start.sec * 1_000_000_000 + p.time_from_start.nanosec
                  for p in message.points]
    times = [(stamp_ns(message) + offset) * 1e-9 for offset in offsets_ns]
    return sequencer.evaluate(np.array(times))


def assert_matches_core(messages, settings: SequencerSettings, phase_zero_s: float) -> None:
    assert messages
    for message in messages:
        expected = expected_points(settings, phase_zero_s, message)
        positions = np.array([point.positions for point in message.points])
        velocities = np.array([point.velocities for point in message.points])
        accelerations = np.array([point.accelerations for point in message.points])
        np.testing.assert_allclose(positions, expected.position_m, rtol=0, atol=1e-9)
        np.testing.assert_allclose(velocities, expected.velocity_m_s, rtol=0, atol=1e-9)
        np.testing.assert_allclose(accelerations, expected.acceleration_m_s2, rtol=0,
                                   atol=1e-9)


@pytest.fixture(scope='module')
def wall_clock_node(tmp_path_factory):
    env = isolated_ros_env()
    log = tmp_path_factory.mktemp('sequencer') / 'sequencer.log'
    process = NodeProcess('gastro_sequencer', 'sequencer', '--ros-args', '-r', '__ns:=/gastro',
                          '-p', 'transition_s:=0.5', '-p', 'rate_hz:=50.0', env=env,
                          log_path=log)
    process.start()
    probe = Probe(env)
    try:
        probe.wait_connected()
        # each service's first reply (Probe.call), by calls whose repeat changes nothing more:
        # restart leaves the wave running (however often sent), so start is refused; stop
        # leaves it stopped, so start then succeeds
        assert probe.trigger('restart', repeatable=True).success
        assert not probe.trigger('start', repeatable=True).success
        probe.trigger('stop', repeatable=True)
        assert probe.trigger('start').success
        yield process, probe
    finally:
        probe.close()
        process.stop()


def test_reference_stamps_rate_names_and_values(wall_clock_node) -> None:
    process, probe = wall_clock_node
    before_ns = probe.node.get_clock().now().nanoseconds
    reply = probe.trigger('restart')
    after_ns = probe.node.get_clock().now().nanoseconds
    assert reply.success, reply.message
    phase_zero_s = float(PHASE_ZERO.search(reply.message).group(1))
    # phase zero is the instant the command was served
    assert before_ns * 1e-9 - 1e-6 <= phase_zero_s <= after_ns * 1e-9 + 1e-6
    messages = probe.collect(2.0, since_s=phase_zero_s)
    received_ns = probe.node.get_clock().now().nanoseconds
    # 50 Hz for 2 s: 100 messages; a loaded machine delays some, so a wide band
    assert 40 <= len(messages) <= 130, len(messages)
    stamps = [stamp_ns(m) for m in messages]
    assert all(b > a for a, b in zip(stamps, stamps[1:])), 'stamps must increase'
    assert max(stamps) <= received_ns and min(stamps) >= before_ns - 100_000_000
    period_s = np.median(np.diff(stamps)) * 1e-9
    assert period_s == pytest.approx(0.02, abs=0.005)
    for message in messages:
        assert tuple(message.joint_names) == RIG.channel_names
        assert len(message.points) == 21
        assert [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9
                for p in message.points] == pytest.approx([0.05 * k for k in range(21)])
    assert_matches_core(messages, SequencerSettings(), phase_zero_s)
    # right after phase zero only pa1 moves; ta3 (lag 52.5 s) still holds the offset
    first = messages[0].points[0]
    assert first.positions[0] > 0.006
    assert first.positions[-1] == 0.006 and first.velocities[-1] == 0.0
    # diagnostics say what is played
    statuses = [status for array in probe.diagnostics for status in array.status
                if status.name == 'sequencer']
    assert statuses
    values = {kv.key: kv.value for kv in statuses[-1].values}
    assert (values['state'], values['preset'], values['wave']) == ('running', 'paper',
                                                                   'sinusoid')


def test_refused_parameter_keeps_the_wave_and_a_good_one_takes_effect(wall_clock_node) -> None:
    process, probe = wall_clock_node
    reply = probe.trigger('restart')
    phase_zero_s = float(PHASE_ZERO.search(reply.message).group(1))
    result, = probe.set_parameters(amplitude_m=0.013)
    assert not result.successful
    assert 'beyond the bellows course max 18 mm' in result.reason
    assert 'amplitude_m' in result.reason
    result, = probe.set_parameters(preset='gastroparesis')
    assert not result.successful and 'unknown preset' in result.reason
    assert_matches_core(probe.collect(0.5, since_s=phase_zero_s), SequencerSettings(),
                        phase_zero_s)
    # a valid change is accepted and, after the 0.5 s fade, the sawtooth plays on the same clock
    result, = probe.set_parameters(wave='sawtooth')
    assert result.successful, result.reason
    faded_s = probe.now_s() + 0.5
    probe.spin_for(0.5)
    assert_matches_core(probe.collect(0.5, since_s=faded_s), SequencerSettings(wave='sawtooth'),
                        phase_zero_s)
    result, = probe.set_parameters(wave='sinusoid')
    assert result.successful, result.reason


def test_recorded_trajectory_by_parameter(wall_clock_node, tmp_path: Path) -> None:
    process, probe = wall_clock_node
    bad = tmp_path / 'bad.csv'
    bad.write_text('time_s,displacement_mm\n0,6\n1,19\n2,6\n')
    result, = probe.set_parameters(csv_file=str(bad))
    assert not result.successful
    assert f"{bad}:3: column 'displacement_mm'" in result.reason
    good = tmp_path / 'person.csv'
    good.write_text('time_s,displacement_mm\n0,6\n1,7.5\n2,9\n3,7\n4,6\n')
    # (the service applies parameters one by one: the file first, then the wave that plays it)
    results = probe.set_parameters(csv_end='loop', csv_file=str(good), wave='recorded')
    assert all(result.successful for result in results), results
    phase_zero_s = float(PHASE_ZERO.search(probe.trigger('restart').message).group(1))
    settings = SequencerSettings(csv_file=str(good), csv_end='loop')
    assert_matches_core(probe.collect(0.5, since_s=phase_zero_s), settings, phase_zero_s)
    results = probe.set_parameters(wave='', csv_file='')
    assert all(result.successful for result in results), results


def test_stop_holds_the_offset_and_start_begins_at_phase_zero(wall_clock_node) -> None:
    process, probe = wall_clock_node
    probe.trigger('restart')
    probe.spin_for(0.3)
    reply = probe.trigger('stop')
    assert reply.success, reply.message
    assert not probe.trigger('stop').success
    faded_s = probe.now_s() + 0.5
    probe.spin_for(0.5)
    held = probe.collect(0.5, since_s=faded_s)
    assert held
    for message in held:
        positions = np.array([point.positions for point in message.points])
        assert np.all(positions == 0.006)
    reply = probe.trigger('start')
    assert reply.success, reply.message
    assert not probe.trigger('start').success
    phase_zero_s = float(PHASE_ZERO.search(reply.message).group(1))
    assert_matches_core(probe.collect(0.5, since_s=phase_zero_s), SequencerSettings(),
                        phase_zero_s)


def test_sim_time_stamps_follow_clock(tmp_path: Path) -> None:
    env = isolated_ros_env()
    process = NodeProcess('gastro_sequencer', 'sequencer', '--ros-args', '-r', '__ns:=/gastro',
                          '-p', 'use_sim_time:=true', '-p', 'autostart:=false',
                          '-p', 'preset:=normal', env=env, log_path=tmp_path / 'sim.log')
    process.start()
    probe = Probe(env)
    try:
        probe.wait_connected()
        # before /clock runs, there is no time to call phase zero (refused, however often sent:
        # the first call on the client may be repeated, see Probe.call)
        assert not probe.trigger('start', repeatable=True).success
        clock = Clock()
        clock.clock = seconds_to_stamp(100.0)
        assert wait_for(lambda: probe.clock.get_subscription_count() > 0, timeout_s=20.0,
                        spin=probe.spin), 'the node does not subscribe to /clock'
        started = None
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline:
            probe.clock.publish(clock)
            probe.spin_for(0.05)
            reply = probe.trigger('start')
            if reply.success:
                started = reply
                break
        assert started is not None, 'the node never saw /clock'
        assert float(PHASE_ZERO.search(started.message).group(1)) == pytest.approx(100.0,
                                                                                    abs=1e-9)
        probe.messages.clear()
        published = set()
        for step in range(1, 101):
            stamp = seconds_to_stamp(100.0 + 0.01 * step)
            published.add(stamp.sec * 1_000_000_000 + stamp.nanosec)
            clock.clock = stamp
            probe.clock.publish(clock)
            probe.spin_for(0.01)
        probe.spin_for(0.2)
        messages = [m for m in probe.messages if stamp_ns(m) > 100_000_000_000]
        # one sim second at 50 Hz: ~50 messages, every stamp one of the published clock values
        assert 25 <= len(messages) <= 60, len(messages)
        assert {stamp_ns(m) for m in messages} <= published
        assert_matches_core(messages, SequencerSettings(preset='normal'), 100.0)
        # a new simulation run (the clock jumps back): the reference restarts at phase zero
        probe.messages.clear()
        published.clear()
        for step in range(0, 51):
            stamp = seconds_to_stamp(10.0 + 0.01 * step)
            published.add(stamp.sec * 1_000_000_000 + stamp.nanosec)
            clock.clock = stamp
            probe.clock.publish(clock)
            probe.spin_for(0.01)
        probe.spin_for(0.2)
        messages = [m for m in probe.messages if stamp_ns(m) < 100_000_000_000]
        assert len(messages) >= 10, len(messages)
        assert {stamp_ns(m) for m in messages} <= published
        # phase zero is the first tick on the new run
        assert_matches_core(messages, SequencerSettings(preset='normal'),
                            stamp_ns(messages[0]) * 1e-9)
    finally:
        probe.close()
        process.stop()


def test_broken_rig_file_is_one_line_naming_file_and_key(tmp_path: Path) -> None:
    document = yaml.safe_load(default_rig_file().read_text())
    broken = copy.deepcopy(document)
    del broken['/**']['ros__parameters']['rig']['course']['max_m']
    path = tmp_path / 'broken_rig.yaml'
    path.write_text(yaml.safe_dump(broken))
    result = run_to_completion(['ros2', 'run', 'gastro_sequencer', 'sequencer', '--ros-args',
                                '-p', f'rig_file:={path}'], env=isolated_ros_env())
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert str(path) in lines[0] and 'rig.course.max_m' in lines[0]
    assert 'Traceback' not in result.stdout + result.stderr


def test_bad_parameter_at_start_is_one_line_naming_it() -> None:
    result = run_to_completion(['ros2', 'run', 'gastro_sequencer', 'sequencer', '--ros-args',
                                '-p', 'offset_m:=0.016'], env=isolated_ros_env())
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith('error: -p offset_m:=0.016: ')
    assert 'beyond the bellows course max 18 mm' in lines[0]


def test_published_bytes_are_the_reference_message() -> None:
    """What the node publishes (reference_bytes) reads back, through rclpy's deserializer, as
    the message reference_message builds from the message classes."""
    from rclpy.serialization import deserialize_message
    from rclpy.time import Time

    from gastro_sequencer.sequencer_node import reference_bytes, reference_message

    sequencer = Sequencer(build_source(RIG, SequencerSettings()))
    sequencer.restart(3.0)
    now = Time(nanoseconds=7_250_000_001)
    offsets_ns = [k * 50_000_000 for k in range(21)]
    values = sequencer.evaluate(np.array([(now.nanoseconds + offset) * 1e-9
                                          for offset in offsets_ns]))
    assert np.ptp(values.position_m) > 0.0
    published = deserialize_message(
        reference_bytes(now, sequencer.channel_names, offsets_ns, values), JointTrajectory)
    assert published == reference_message(now, sequencer.channel_names, offsets_ns, values)
