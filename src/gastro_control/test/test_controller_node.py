"""The installed ``controller`` executable over DDS: contract topics, stamps, stale channels."""

import math
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.duration import Duration as ClockDuration
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import FluidPressure, JointState, Range
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from gastro_description.rig import load_rig
from gastro_ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, REFERENCE_QOS, SENSOR_QOS, STATE_QOS
from gastro_ros.stamps import seconds_to_stamp, stamp_to_seconds
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
CHANNELS = load_rig(RIG_FILE).channel_names
NS = '/gastro'


class Harness:
    """A test node in its own context: feeds the controller and records what it says."""

    def __init__(self, env: dict) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(env['ROS_DOMAIN_ID']))
        self.node = rclpy.create_node('controller_test', namespace=NS, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.displacement = {ch: self.node.create_publisher(Range, f'{ch}/displacement',
                                                            SENSOR_QOS) for ch in CHANNELS}
        self.reference = self.node.create_publisher(JointTrajectory, 'reference', REFERENCE_QOS)
        self.commands: list[tuple[str, str, float, float, int]] = []
        self.states: list[JointState] = []
        self.diagnostics: list[DiagnosticArray] = []
        self.subscriptions = []
        for ch in CHANNELS:
            for kind in ('pressure_cmd', 'vacuum_cmd'):
                self.subscriptions.append(self.node.create_subscription(
                    FluidPressure, f'{ch}/{kind}',
                    lambda msg, ch=ch, kind=kind: self.commands.append(
                        (ch, kind, stamp_to_seconds(msg.header.stamp), msg.fluid_pressure,
                         msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec)),
                    COMMAND_QOS))
        self.subscriptions.append(self.node.create_subscription(
            JointState, 'control/state', self.states.append, STATE_QOS))
        self.subscriptions.append(self.node.create_subscription(
            DiagnosticArray, '/diagnostics', self.diagnostics.append, DIAGNOSTICS_QOS))
        self.set_parameters = self.node.create_client(SetParameters,
                                                      f'{NS}/controller/set_parameters')

    def spin(self, timeout: float) -> None:
        self.executor.spin_once(timeout_sec=timeout)

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.spin(0.01)

    def connected(self) -> bool:
        """Every endpoint matched, both ways as far as this side can see: the controller's
        readers matched to this node's writers, this node's readers to the controller's
        writers (a command sent to a reader not yet matched is lost: reliable, volatile)."""
        return (all(p.get_subscription_count() > 0 for p in self.displacement.values())
                and self.reference.get_subscription_count() > 0
                and all(s.get_publisher_count() > 0 for s in self.subscriptions))

    def send_reference(self, stamp_s: float, *, timeout_s: float = 20.0) -> None:
        """Publish the reference until the controller reports it received one (its /diagnostics
        'controller: reference'), once a second; the same message again changes nothing.

        The first sample can reach the controller's reader before that reader has matched this
        writer (discovery is not simultaneous on both sides) and the controller would then
        answer the first measurements without a reference: commands 0, not what is tested.
        """
        def received() -> bool:
            status = self.diagnostic('controller: reference')
            return status is not None and status.message == 'reference received'
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.publish_reference(stamp_s)
            if wait_for(received, timeout_s=1.0, spin=self.spin):
                return
        raise AssertionError(f'the controller never reported the reference received in '
                             f'{timeout_s:.0f} s: {self.values("controller: reference")}')

    def publish_reference(self, stamp_s: float, *, points: int = 400, step_s: float = 0.05
                          ) -> None:
        omega = 2.0 * math.pi * 0.05
        msg = JointTrajectory()
        msg.header.stamp = seconds_to_stamp(stamp_s)
        msg.joint_names = list(CHANNELS)
        for k in range(points):
            t = stamp_s + k * step_s
            point = JointTrajectoryPoint()
            point.positions = [0.006 + 0.004 * math.sin(omega * t)] * len(CHANNELS)
            point.velocities = [0.004 * omega * math.cos(omega * t)] * len(CHANNELS)
            point.accelerations = [-0.004 * omega ** 2 * math.sin(omega * t)] * len(CHANNELS)
            offset = k * step_s
            point.time_from_start = Duration(sec=int(offset), nanosec=int(round(
                (offset - int(offset)) * 1e9)))
            msg.points.append(point)
        self.reference.publish(msg)

    def publish_displacement(self, channel: str, stamp_s: float, value_m: float,
                             stamp=None) -> None:
        msg = Range()
        msg.header.stamp = stamp if stamp is not None else seconds_to_stamp(stamp_s)
        msg.header.frame_id = channel
        msg.radiation_type = Range.INFRARED
        msg.min_range, msg.max_range = 0.0, 0.018
        msg.range = value_m
        self.displacement[channel].publish(msg)

    def commands_at(self, stamp_s: float) -> dict[tuple[str, str], float]:
        return {(ch, kind): value for ch, kind, stamp, value, _ in self.commands
                if abs(stamp - stamp_s) < 1e-9}

    def diagnostic(self, name: str):
        for array in reversed(self.diagnostics):
            for status in array.status:
                if status.name == name:
                    return status
        return None

    def values(self, name: str) -> dict[str, str]:
        status = self.diagnostic(name)
        return {} if status is None else {kv.key: kv.value for kv in status.values}

    def set(self, name: str, value) -> bool:
        parameter = ParameterMsg(name=name)
        if isinstance(value, str):
            parameter.value = ParameterValue(type=ParameterType.PARAMETER_STRING,
                                             string_value=value)
        else:
            parameter.value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                             double_value=float(value))
        assert self.set_parameters.wait_for_service(timeout_sec=10.0)
        future = self.set_parameters.call_async(SetParameters.Request(parameters=[parameter]))
        assert wait_for(future.done, timeout_s=10.0, spin=self.spin)
        return future.result().results[0].successful

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture()
def env():
    return isolated_ros_env()


def start_controller(env, tmp_path, *extra: str) -> NodeProcess:
    return NodeProcess('gastro_control', 'controller', '--ros-args', '-r', f'__ns:={NS}',
                       '-p', f'rig_file:={RIG_FILE}', *extra, env=env,
                       log_path=tmp_path / 'controller.log').start()


def test_lockstep_answers_every_measurement_with_its_stamp(env, tmp_path) -> None:
    process = start_controller(env, tmp_path, '-p', 'trigger:=measurements')
    harness = Harness(env)
    try:
        assert wait_for(harness.connected, timeout_s=20.0, spin=harness.spin), process.output()
        harness.send_reference(100.0)
        for k in range(30):
            stamp = 100.0 + 0.005 * k
            for channel in CHANNELS:
                harness.publish_displacement(channel, stamp, 0.0061)
            assert wait_for(lambda: len(harness.commands_at(stamp)) == 2 * len(CHANNELS),
                            timeout_s=5.0, spin=harness.spin), (k, process.output())
        answer = harness.commands_at(100.0 + 0.005 * 29)
        for channel in CHANNELS:
            pressure, vacuum = answer[(channel, 'pressure_cmd')], answer[(channel, 'vacuum_cmd')]
            assert pressure >= 0.0 and vacuum <= 0.0 and (pressure == 0.0 or vacuum == 0.0)
        # the reference at 100.145 s is above 6.1 mm and rising: the controllers push
        assert answer[('pa1', 'pressure_cmd')] > 0.0
        assert wait_for(lambda: any(abs(stamp_to_seconds(s.header.stamp) - 100.145) < 1e-9
                                    for s in harness.states), timeout_s=5.0, spin=harness.spin)
        state = next(s for s in harness.states
                     if abs(stamp_to_seconds(s.header.stamp) - 100.145) < 1e-9)
        assert list(state.name) == list(CHANNELS)
        np.testing.assert_allclose(state.position, 0.0061)
        assert all(math.isfinite(v) for v in state.velocity + state.effort)

        # ta2 goes silent and ma1 reports NaN: both zeroed, the others keep being answered
        for k in range(30, 60):
            stamp = 100.0 + 0.005 * k
            for channel in CHANNELS:
                if channel == 'ta2' and k >= 31:
                    continue
                harness.publish_displacement(channel, stamp,
                                             float('nan') if channel == 'ma1' else 0.0061)
            if k < 41:                     # awaiting ta2 until it is 0.05 s behind
                harness.spin_for(0.02)
                continue
            assert wait_for(lambda: len(harness.commands_at(stamp)) == 2 * len(CHANNELS),
                            timeout_s=5.0, spin=harness.spin), (k, process.output())
        answer = harness.commands_at(100.0 + 0.005 * 59)
        for channel in ('ta2', 'ma1'):
            assert answer[(channel, 'pressure_cmd')] == 0.0
            assert answer[(channel, 'vacuum_cmd')] == 0.0
        assert answer[('pa1', 'pressure_cmd')] > 0.0
        assert wait_for(lambda: harness.diagnostic('controller: ta2') is not None
                        and harness.values('controller: ta2').get('condition') == 'stale',
                        timeout_s=5.0, spin=harness.spin)
        # the stable message; how far behind is the age_s value
        assert harness.diagnostic('controller: ta2').message == \
            'commands zeroed: measurement stale'
        assert float(harness.values('controller: ta2')['age_s']) > 0.0
        # NaN refused at the door: reported with the count and the reason
        assert harness.values('controller: ma1').get('condition') == 'refused'
        assert harness.diagnostic('controller: ma1').message == 'commands zeroed: reading refused'
        assert harness.diagnostic('controller: ma1').level == bytes([1])
        # (the count as of the status change; refreshed at the reporter's period)
        assert int(harness.values('controller: ma1')['readings_refused']) >= 1
        assert harness.values('controller: ma1')['last_refused_reading'] == \
            'reading nan is not finite'

        # ta2 comes back: answered again by itself
        stamp = 100.0 + 0.005 * 60
        for channel in CHANNELS:
            harness.publish_displacement(channel, stamp, 0.0061)
        assert wait_for(lambda: len(harness.commands_at(stamp)) == 2 * len(CHANNELS),
                        timeout_s=5.0, spin=harness.spin)
        assert harness.commands_at(stamp)[('ta2', 'pressure_cmd')] > 0.0
        assert wait_for(lambda: harness.diagnostic('controller: ta2').message == 'controlling',
                        timeout_s=5.0, spin=harness.spin)
    finally:
        harness.close()
        process.stop()


def test_lockstep_step_waits_for_the_first_reference(env, tmp_path) -> None:
    """A lockstep step whose measurements came before any reference is answered once the
    reference arrives, with commands from that reference (the simulator starts on a reference
    of its own, and this node can discover the sequencer seconds later under load): never with
    the zeroed commands of a channel that has no reference."""
    process = start_controller(env, tmp_path, '-p', 'trigger:=measurements')
    harness = Harness(env)
    try:
        assert wait_for(harness.connected, timeout_s=20.0, spin=harness.spin), process.output()
        def waiting() -> bool:
            status = harness.diagnostic('controller: reference')
            return status is not None and status.message.startswith(
                'waiting for the first reference')
        # best effort: the first samples can reach the controller's readers before they matched
        # this writer, so the step's readings are sent again (the same stamp) until it waits
        deadline = time.monotonic() + 30.0
        while not waiting() and time.monotonic() < deadline:
            for channel in CHANNELS:
                harness.publish_displacement(channel, 100.0, 0.0055)
            wait_for(waiting, timeout_s=0.5, spin=harness.spin)
        assert waiting(), process.output()
        harness.spin_for(0.2)
        assert harness.commands_at(100.0) == {}, 'answered before any reference'
        harness.send_reference(100.0)
        assert wait_for(lambda: len(harness.commands_at(100.0)) == 2 * len(CHANNELS),
                        timeout_s=10.0, spin=harness.spin), process.output()
        answer = harness.commands_at(100.0)
        # 0.5 mm below a reference of 6 mm that rises: every channel pushes
        for channel in CHANNELS:
            assert answer[(channel, 'pressure_cmd')] > 0.0, (channel, answer)
        assert harness.diagnostic('controller: reference').message == 'reference received'
    finally:
        harness.close()
        process.stop()


def test_a_reading_no_bellows_can_have_is_refused_and_its_channel_zeroed(env, tmp_path) -> None:
    """-1 m (the Range says 0 .. 0.018 m, the course too) is refused at the door: pa1 answers
    0 Pa / 0 Pa for it, /diagnostics says why, and the next good reading is used at once."""
    process = start_controller(env, tmp_path, '-p', 'trigger:=measurements')
    harness = Harness(env)

    def step(k: int, values: dict[str, float]) -> dict[tuple[str, str], float]:
        stamp = 100.0 + 0.005 * k
        for channel in CHANNELS:
            harness.publish_displacement(channel, stamp, values.get(channel, 0.0061))
        assert wait_for(lambda: len(harness.commands_at(stamp)) == 2 * len(CHANNELS),
                        timeout_s=5.0, spin=harness.spin), (k, process.output())
        return harness.commands_at(stamp)
    try:
        assert wait_for(harness.connected, timeout_s=20.0, spin=harness.spin), process.output()
        harness.send_reference(100.0)
        for k in range(20):
            answer = step(k, {})
        assert answer[('pa1', 'pressure_cmd')] > 0.0
        answer = step(20, {'pa1': -1.0})
        assert answer[('pa1', 'pressure_cmd')] == 0.0 and answer[('pa1', 'vacuum_cmd')] == 0.0
        assert answer[('pa2', 'pressure_cmd')] > 0.0          # the others go on
        assert wait_for(lambda: harness.values('controller: pa1').get('condition') == 'refused',
                        timeout_s=5.0, spin=harness.spin)
        reported = harness.values('controller: pa1')
        assert harness.diagnostic('controller: pa1').message == 'commands zeroed: reading refused'
        assert reported['readings_refused'] == '1'
        assert reported['last_refused_reading'].startswith(
            'reading -1000.000 mm outside the message range 0.000 .. 18.000 mm'), reported
        answer = step(21, {})
        assert answer[('pa1', 'pressure_cmd')] > 0.0          # the next good reading is used
        assert wait_for(lambda: harness.diagnostic('controller: pa1').message == 'controlling',
                        timeout_s=5.0, spin=harness.spin)
        # the state answering the refused step shows no -1 m: pa1's position there is NaN
        state = next(s for s in harness.states
                     if abs(stamp_to_seconds(s.header.stamp) - 100.1) < 1e-9)
        assert math.isnan(state.position[0]) and state.position[1] == pytest.approx(0.0061)
    finally:
        harness.close()
        process.stop()


def test_readings_stamped_in_the_future_do_not_poison_the_channel(env, tmp_path) -> None:
    """Half a second of pa1 readings stamped 10 s ahead (a sensor clock running ahead), then
    good ones: refused while they last (pa1 zeroed), and from the good readings on pa1 is
    answered like ma2, which saw the same readings throughout (issue 25: ~12 s of commands
    down to -80 kPa after such a burst)."""
    # (the line by the force's sign: a channel back from refused readings takes its line at
    # once, one that held its line holds it the rig's minimum dwell (under every rule), so the
    # two may differ for up to 1 s where the reference's force crosses zero: a property of the
    # lines, not of the timing tested here)
    process = start_controller(env, tmp_path, '-p', 'rate_hz:=100.0', '-p',
                               'measurement_max_age_s:=0.5',  # a loaded test machine
                               '-p', 'health_reaction:=report', '-p', 'switching_rule:=force')
    harness = Harness(env)
    clock = harness.node.get_clock()
    omega = 2.0 * math.pi * 0.05

    def publish_for(seconds: float, pa1_ahead_s: float) -> list[int]:
        # every channel reads 0.2 mm below the reference: a moderate push, not a saturated one
        stamps = []
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            now = clock.now()
            value = 0.006 + 0.004 * math.sin(omega * now.nanoseconds * 1e-9) - 0.0002
            ahead = now + ClockDuration(seconds=pa1_ahead_s)
            for channel in CHANNELS:
                harness.publish_displacement(
                    channel, 0.0, value, stamp=(ahead if channel == 'pa1' else now).to_msg())
            stamps.append(now.nanoseconds)
            harness.spin_for(0.01)
        return stamps

    def net_commands(channel: str, stamps: list[int]) -> dict[int, float]:
        """pressure + vacuum (Pa, one of them is 0) answering each of ``stamps`` (both seen)."""
        wanted = set(stamps)
        halves: dict[int, list[float]] = {}
        for ch, _, _, value, stamp_ns in harness.commands:
            if ch == channel and stamp_ns in wanted:
                halves.setdefault(stamp_ns, []).append(value)
        return {stamp: sum(values) for stamp, values in halves.items() if len(values) == 2}
    try:
        assert wait_for(harness.connected, timeout_s=20.0, spin=harness.spin), process.output()
        harness.send_reference(clock.now().nanoseconds * 1e-9)
        publish_for(0.5, 0.0)
        burst = publish_for(0.5, 10.0)
        assert wait_for(lambda: harness.values('controller: pa1').get('condition') == 'refused',
                        timeout_s=5.0, spin=harness.spin), process.output()
        assert 'ahead of the node clock (tolerance 0.25 s)' in \
            harness.values('controller: pa1')['last_refused_reading']
        after = publish_for(1.0, 0.0)
        harness.spin_for(0.2)
        # no command ever answered a stamp from the future; pa1 was zeroed meanwhile
        assert all(stamp_ns <= after[-1] for ch, *_, stamp_ns in harness.commands if ch == 'pa1')
        during = [c for c in harness.commands if c[0] == 'pa1' and
                  burst[0] + 0.1e9 < c[4] <= burst[-1]]
        assert during and all(value == 0.0 for *_, value, _ in during)
        # from the good readings on pa1 answers them (their stamps) as ma2 does, and alike
        pa1, ma2 = net_commands('pa1', after), net_commands('ma2', after)
        # (a timer tick may fall between two channels' messages of one stamp: compared where
        # both answered the same measurement)
        both = sorted(set(pa1) & set(ma2))
        assert sum(1 for stamp in both if ma2[stamp] != 0.0) >= 3
        # Where the reference's force crosses zero in this window (the wave's phase follows the
        # wall clock: about 1 run in 10), one channel can still hold its line for the minimum
        # dwell while the other has switched, and then exactly one of the two commands 0 (seen
        # in a clone run: 6 of 27). Compared everywhere else, and that must be most of it: a
        # pa1 left zeroed by the burst would be apart throughout.
        apart = {stamp for stamp in both if (pa1[stamp] == 0.0) != (ma2[stamp] == 0.0)}
        compared = [stamp for stamp in both if stamp not in apart]
        assert len(compared) >= 0.6 * len(both), (len(compared), len(both))
        assert [pa1[stamp] for stamp in compared] == pytest.approx(
            [ma2[stamp] for stamp in compared], abs=1.0)
        assert wait_for(lambda: harness.diagnostic('controller: pa1').message == 'controlling',
                        timeout_s=5.0, spin=harness.spin)
    finally:
        harness.close()
        process.stop()


def test_timer_mode_stamps_stale_channels_and_parameters(env, tmp_path) -> None:
    process = start_controller(env, tmp_path, '-p', 'rate_hz:=100.0', '-p',
                               'measurement_max_age_s:=0.5')  # a loaded test machine
    harness = Harness(env)
    clock = harness.node.get_clock()
    try:
        assert wait_for(harness.connected, timeout_s=20.0, spin=harness.spin), process.output()
        now = clock.now().nanoseconds * 1e-9
        harness.send_reference(now)
        stamps = set()
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            now = clock.now()
            for channel in CHANNELS:
                if channel != 'pa2':                      # pa2 never reports
                    harness.publish_displacement(channel, 0.0, 0.0058, stamp=now.to_msg())
            stamps.add(now.nanoseconds)
            harness.spin_for(0.01)
        # live ma2 commands (non-zero: 5.8 mm is off the reference) each carry the stamp of a
        # measurement that was published (zeroed ones answer the tick instead)
        live = [c for c in harness.commands if c[0] == 'ma2' and c[3] != 0.0]
        assert len(live) >= 3, process.output()
        assert all(stamp_ns in stamps for *_, stamp_ns in live)        # to the nanosecond
        assert all(value == 0.0 for ch, _, _, value, _ in harness.commands if ch == 'pa2')
        assert wait_for(lambda: harness.diagnostic('controller: pa2') is not None
                        and 'no measurement' in harness.diagnostic('controller: pa2').message,
                        timeout_s=3.0, spin=harness.spin)

        # run-time parameters: a bad value is refused and changes nothing, a good one applies
        assert not harness.set('controller', 'mpc')
        assert not harness.set('q_weight', -5.0)
        assert not harness.set('rate_hz', 0.0)
        assert harness.set('controller', 'pd')
        assert wait_for(lambda: harness.diagnostic('controller') is not None
                        and harness.diagnostic('controller').message.startswith('pd'),
                        timeout_s=5.0, spin=harness.spin)
        assert harness.set('kp_n_per_mm', 8.0)
        # the profile and the unit of u switch at run time too, and /diagnostics says which
        assert not harness.set('profile', 'textbook')
        assert not harness.set('u_unit', 'psi')
        assert harness.set('profile', 'paper')
        assert harness.set('u_unit', 'kilopascal')

        def reported(key: str, value: str) -> bool:
            status = harness.diagnostic('controller')
            return status is not None and any(kv.key == key and kv.value == value
                                              for kv in status.values)
        assert wait_for(lambda: reported('profile', 'paper') and reported('u_unit', 'kilopascal'),
                        timeout_s=5.0, spin=harness.spin)
        assert process.running()
    finally:
        harness.close()
        process.stop()


def test_bad_start_parameter_is_one_line(env, tmp_path) -> None:
    process = start_controller(env, tmp_path, '-p', 'trigger:=sometimes')
    assert wait_for(lambda: not process.running(), timeout_s=20.0)
    assert process.stop() == 2
    lines = [line for line in process.output().splitlines() if line.strip()]
    assert lines[-1].startswith('error: -p trigger:=sometimes: must be one of timer, '
                                'measurements')


def test_bad_start_profile_is_one_line(env, tmp_path) -> None:
    process = start_controller(env, tmp_path, '-p', 'profile:=textbook')
    assert wait_for(lambda: not process.running(), timeout_s=20.0)
    assert process.stop() == 2
    lines = [line for line in process.output().splitlines() if line.strip()]
    assert lines[-1].startswith('error: -p profile:=textbook: must be one of engineered, paper')


def test_an_inconsistent_gain_in_a_file_names_the_file_and_key(env, tmp_path) -> None:
    params = tmp_path / 'gains.yaml'
    params.write_text('/**/controller:\n  ros__parameters:\n    sdre_rearm_s: 30.0\n')
    process = start_controller(env, tmp_path, '--params-file', str(params))
    assert wait_for(lambda: not process.running(), timeout_s=20.0)
    assert process.stop() == 2
    lines = [line for line in process.output().splitlines() if line.strip()]
    assert lines[-1] == (f'error: {params}: /**/controller.ros__parameters.sdre_rearm_s: must '
                         'be shorter than sdre_horizon_s (20.0), got 30.0')


def test_a_channel_fed_a_contact_force_asks_less_than_its_twin(env, tmp_path) -> None:
    # admittance_pd: every channel sees the same displacement and reference; ma1 alone is
    # told it presses on something with 2 N (ta1 with a force too old to count): ma1's
    # reference yields, so it asks less pressure than pa1, and ta1 asks what pa1 asks
    # (health report only: a bellows that never moves under pressure is a no-response fault)
    process = start_controller(env, tmp_path, '-p', 'trigger:=measurements',
                               '-p', 'controller:=admittance_pd', '-p', 'health_reaction:=report')
    harness = Harness(env)
    forces = {ch: harness.node.create_publisher(WrenchStamped, f'{ch}/contact_force',
                                                SENSOR_QOS) for ch in ('ma1', 'ta1')}
    try:
        assert wait_for(lambda: harness.connected() and all(
            p.get_subscription_count() > 0 for p in forces.values()),
            timeout_s=20.0, spin=harness.spin), process.output()
        harness.send_reference(100.0)
        for k in range(200):
            stamp = 100.0 + 0.005 * k
            for channel, age in (('ma1', 0.0), ('ta1', 5.0)):
                msg = WrenchStamped()
                msg.header.stamp = seconds_to_stamp(stamp - age)
                msg.header.frame_id = channel
                msg.wrench.force.x = 2.0
                forces[channel].publish(msg)
            harness.spin(0.0)
            for channel in CHANNELS:
                harness.publish_displacement(channel, stamp, 0.0061)
            assert wait_for(lambda: len(harness.commands_at(stamp)) == 2 * len(CHANNELS),
                            timeout_s=5.0, spin=harness.spin), (k, process.output())
        answer = harness.commands_at(100.0 + 0.005 * 199)
        pa1, ma1, ta1 = (answer[(ch, 'pressure_cmd')] for ch in ('pa1', 'ma1', 'ta1'))
        assert pa1 > 0.0, answer
        # 1 s of a 1.75 N excess through B = 1000 N.s/m: ~1.5 mm of yield, x kp 5 N/mm
        assert ma1 < pa1 - 1000.0, (pa1, ma1)
        assert ta1 == pa1
    finally:
        harness.close()
        process.stop()
