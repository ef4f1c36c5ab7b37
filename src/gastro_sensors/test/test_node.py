"""The installed ``sensors`` executable over DDS, on the fake bus (this machine has no I2C)."""

from __future__ import annotations

import json
import math
import os
import signal
import time
from collections import defaultdict
from pathlib import Path

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import Range
from std_msgs.msg import UInt16

from gastro_description.rig import load_rig
from gastro_ros.qos import DIAGNOSTICS_QOS, SENSOR_QOS
from gastro_ros.stamps import stamp_to_seconds
from gastro_testing.processes import NodeProcess, isolated_ros_env, run_to_completion, wait_for

pytestmark = pytest.mark.ros

RIG = load_rig(Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' /
               'rig.yaml')
CHANNELS = RIG.channel_names
PARAMS_FILE = Path(__file__).resolve().parents[1] / 'config' / 'sensors.yaml'
STALE = 3


class Listener:
    """An in-process node on its own context listening to everything the sensors node says."""

    def __init__(self, domain_id: int) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('sensors_test_listener', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.ranges: dict[str, list[Range]] = defaultdict(list)
        self.counts: dict[str, list[int]] = defaultdict(list)
        self.statuses: dict[str, tuple[int, str, dict[str, str]]] = {}
        self.subscriptions = []
        for name in CHANNELS:
            self.subscriptions.append(self.node.create_subscription(
                Range, f'/gastro/{name}/displacement',
                lambda message, name=name: self.ranges[name].append(message), SENSOR_QOS))
            self.subscriptions.append(self.node.create_subscription(
                UInt16, f'/gastro/{name}/raw_counts',
                lambda message, name=name: self.counts[name].append(message.data), SENSOR_QOS))
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                      DIAGNOSTICS_QOS)
        self.set_parameters = self.node.create_client(SetParameters,
                                                      '/gastro/sensors/set_parameters')

    def _on_diagnostics(self, array: DiagnosticArray) -> None:
        for status in array.status:
            self.statuses[status.name] = (status.level[0] if isinstance(status.level, bytes)
                                          else int(status.level), status.message,
                                          {kv.key: kv.value for kv in status.values})

    def spin(self, timeout_s: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def wait(self, predicate, timeout_s: float = 60.0) -> bool:
        # a condition wait returns as soon as it holds: the bound only ends a run that hangs
        # (at load 25-30, `ros2 run` took over 15 s to print its first line)
        return wait_for(predicate, timeout_s=timeout_s, spin=self.spin)

    def set(self, name: str, value) -> tuple[bool, str]:
        assert self.wait(lambda: self.set_parameters.service_is_ready())
        request = SetParameters.Request(parameters=[Parameter(name, value=value)
                                                    .to_parameter_msg()])
        future = self.set_parameters.call_async(request)
        assert self.wait(future.done)
        result = future.result().results[0]
        return result.successful, result.reason

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture()
def ros_env() -> dict[str, str]:
    return isolated_ros_env()


def test_fake_rig_publishes_and_a_dead_sensor_goes_stale_then_comes_back(
        ros_env: dict[str, str], tmp_path: Path) -> None:
    listener = Listener(int(ros_env['ROS_DOMAIN_ID']))
    # The shipped parameter file first (it must be valid for the node), then the fake rig
    # (gastro_testing's bus provider), whose dead sensors follow a control file.
    control_file = tmp_path / 'fake_bus.json'
    control_file.write_text(json.dumps({'dead': ['ta2']}))
    process = NodeProcess(
        'gastro_sensors', 'sensors', '--ros-args', '-r', '__ns:=/gastro', '--params-file',
        str(PARAMS_FILE), '-p', f'bus:=fake:period_s=4.0,control_file={control_file}',
        '-p', 'on_missing_device:=retry', '-p', 'rate_hz:=50.0',
        env=ros_env, log_path=tmp_path / 'sensors.log')
    try:
        process.start()
        alive = [name for name in CHANNELS if name != 'ta2']
        assert listener.wait(lambda: all(len(listener.ranges[n]) >= 20
                                         and len(listener.counts[n]) >= 20 for n in alive)), \
            process.output()
        assert listener.ranges['ta2'] == [] and listener.counts['ta2'] == []
        assert listener.wait(lambda: listener.statuses.get('sensors: ta2', (0,))[0] == STALE)
        level, message, values = listener.statuses['sensors: ta2']
        assert 'stale' in message and 'Errno 121' in values['last_error']
        for name in alive:
            assert listener.statuses[f'sensors: {name}'][0] == 0
            first = listener.ranges[name][0]
            assert first.radiation_type == Range.INFRARED
            assert (first.min_range, first.max_range) == pytest.approx((0.0, 0.018))
            assert first.header.frame_id == f'{name}_proximity'
            values_m = [message.range for message in listener.ranges[name]]
            assert all(0.0015 < value < 0.0105 for value in values_m)   # 6 +- 4 mm target
            stamps = [stamp_to_seconds(m.header.stamp) for m in listener.ranges[name]]
            assert all(b > a for a, b in zip(stamps, stamps[1:]))
            assert len(listener.counts[name]) >= 20
            # Raw counts are the register, displacement their calibrated value (filtered, so
            # compare with the unfiltered curve only loosely).
            calibration = RIG.channel(name).calibration
            last_counts_m = calibration.counts_to_displacement_m(listener.counts[name][-1])
            assert math.isfinite(last_counts_m) and 0.0015 < last_counts_m < 0.0105
        assert listener.wait(lambda: int(listener.statuses['sensors: sweep'][2]['sweeps']) > 0)
        sweep = listener.statuses['sensors: sweep'][2]
        assert float(sweep['last_ms']) > 0.0 and sweep['sensor_period_ms'] == '5.000'

        # A run-time value that cannot work is refused, the node keeps its state.
        successful, reason = listener.set('filter_cutoff_hz', 30.0)
        assert not successful and 'below half of rate_hz' in reason
        successful, reason = listener.set('rate_hz', 'fast')
        assert not successful
        # A valid one is taken: a slower sweep, the filter redesigned for it.
        successful, reason = listener.set('rate_hz', 25.0)
        assert successful, reason
        assert listener.wait(lambda: listener.statuses['sensors: sweep'][2]['rate_hz'] == '25')

        # The sensor answers again: it comes back by itself.
        control_file.write_text(json.dumps({'dead': []}))
        assert listener.wait(lambda: len(listener.ranges['ta2']) >= 5), process.output()
        assert listener.wait(lambda: listener.statuses['sensors: ta2'][0] == 0)
        assert int(listener.statuses['sensors: ta2'][2]['recoveries']) == 1
        assert process.stop(signal.SIGINT) == 0
    finally:
        process.stop()
        listener.close()


def test_missing_sensor_at_start_is_one_line_and_exit_2(ros_env: dict[str, str]) -> None:
    result = run_to_completion(
        ['ros2', 'run', 'gastro_sensors', 'sensors', '--ros-args', '-p', 'bus:=fake:dead=ma1'],
        env=ros_env, timeout_s=60.0)
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith('error: fake:dead=ma1: no sensor answers on ma1 (mux port 2)')


@pytest.mark.parametrize('arguments, message', [
    (('-p', 'rate_hz:=20.0', '-p', 'filter_cutoff_hz:=15.0'),
     'error: -p filter_cutoff_hz:=15.0: must be below half of rate_hz (10 Hz), got 15.0'),
    (('-p', 'rate_hz:=100',),
     'error: -p rate_hz:=100: must be a floating-point number (200.0, not 200), got 100 '
     '(integer)'),
])
def test_bad_parameter_at_start_names_it(ros_env: dict[str, str], arguments, message) -> None:
    result = run_to_completion(
        ['ros2', 'run', 'gastro_sensors', 'sensors', '--ros-args', '-p', 'bus:=fake',
         *arguments], env=ros_env, timeout_s=60.0)
    assert result.returncode == 2
    assert result.stderr.strip() == message


def test_a_value_the_sweep_refuses_names_its_file_and_key(ros_env: dict[str, str],
                                                          tmp_path: Path) -> None:
    bad = tmp_path / 'sensors.yaml'
    bad.write_text('/**/sensors:\n  ros__parameters:\n    filter_cutoff_hz: 150.0\n')
    result = run_to_completion(
        ['ros2', 'run', 'gastro_sensors', 'sensors', '--ros-args', '-p', 'bus:=fake',
         '--params-file', str(bad)], env=ros_env, timeout_s=60.0)
    assert result.returncode == 2
    assert result.stderr.strip() == (
        f'error: {bad}: /**/sensors.ros__parameters.filter_cutoff_hz: must be below half of '
        'rate_hz (50 Hz), got 150.0')


def test_at_start_up_no_channel_is_outside_the_calibration_and_answers_are_counted(
        ros_env: dict[str, str], tmp_path: Path) -> None:
    # Before the first sweep a channel has no reading: STALE 'not read yet', never WARN
    # 'counts outside the calibration' (what it said before the first read, issue 15); and the
    # start-up line says how many sensors answered, not '7 sensors on ...' when none did.
    from gastro_sensors.node import SensorsNode

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(ros_env['ROS_DOMAIN_ID']))
    try:
        for dead in ((), ('ma1', 'ta3')):
            node = SensorsNode(context=context, parameter_overrides=[
                Parameter('bus', value='fake' + (f':dead={"+".join(dead)}' if dead else '')),
                Parameter('on_missing_device', value='retry')])
            try:
                statuses = {health.channel: node._channel_status(health)  # noqa: SLF001
                            for health in node._sweep.health()}  # noqa: SLF001
            finally:
                node._sweep.close()  # noqa: SLF001
                node.destroy_node()
            assert set(statuses) == set(CHANNELS)
            for name, (level, message) in statuses.items():
                assert 'calibration' not in message, (name, message)
                assert level == STALE, (name, level, message)
                assert message == ('not read yet' if name not in dead else
                                   'stale: not answering, retried every sweep (last_error)')
    finally:
        rclpy.try_shutdown(context=context)
    everyone_dead = '+'.join(CHANNELS)
    process = NodeProcess('gastro_sensors', 'sensors', '--ros-args', '-p',
                          f'bus:=fake:dead={everyone_dead}', '-p', 'on_missing_device:=retry',
                          env=ros_env, log_path=tmp_path / 'sensors.log').start()
    try:
        assert wait_for(lambda: 'sensors answered' in process.output(), timeout_s=30.0), \
            process.output()
    finally:
        process.stop(signal.SIGINT)
    assert f'0 of {len(CHANNELS)} sensors answered on fake:dead={everyone_dead}' in \
        process.output(), process.output()


class TimedListener(Listener):
    """A Listener that also keeps when (wall, monotonic) each message arrived."""

    def __init__(self, domain_id: int) -> None:
        super().__init__(domain_id)
        self.arrivals: dict[str, list[float]] = defaultdict(list)
        self.levels: list[tuple[float, str, int, str]] = []
        for name in CHANNELS:
            self.subscriptions.append(self.node.create_subscription(
                Range, f'/gastro/{name}/displacement',
                lambda _message, name=name: self.arrivals[name].append(time.monotonic()),
                SENSOR_QOS))
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_levels,
                                      DIAGNOSTICS_QOS)

    def _on_levels(self, array: DiagnosticArray) -> None:
        now = time.monotonic()
        for status in array.status:
            level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
            self.levels.append((now, status.name, level, status.message))

    def first_level(self, name: str, level: int, after: float) -> float | None:
        return next((t for t, n, lv, _ in self.levels if n == name and lv == level and t > after),
                    None)

    def first_arrival(self, name: str, after: float) -> float | None:
        return next((t for t in self.arrivals[name] if t > after), None)

    def rate_hz(self, name: str, start: float, end: float) -> float:
        return sum(1 for t in self.arrivals[name] if start < t <= end) / (end - start)


def test_fault_sensor_nack_and_mux_failure_figures(ros_env: dict[str, str],
                                                   tmp_path: Path) -> None:
    """Fault-injection suite: a sensor that NACKs, then a mux that stops answering, through the
    register-level fake while the node runs at 100 Hz. Requirement: the faulty channel (every
    channel for the mux) is flagged STALE and publishes nothing made up, the other channels go
    on publishing, and everything comes back by itself. Figures (printed, wall time from the
    fault being switched on or off at the fake, which looks at its control file every 50 ms):
    flag latency, others' rate during the fault, recovery time."""
    listener = TimedListener(int(ros_env['ROS_DOMAIN_ID']))
    control_file = tmp_path / 'fake_bus.json'
    control_file.write_text(json.dumps({'dead': []}))

    def switch(**control) -> float:
        temporary = tmp_path / 'fake_bus.json.tmp'
        temporary.write_text(json.dumps({'dead': [], **control}))
        os.replace(temporary, control_file)
        return time.monotonic()

    process = NodeProcess(
        'gastro_sensors', 'sensors', '--ros-args', '-r', '__ns:=/gastro', '--params-file',
        str(PARAMS_FILE), '-p', f'bus:=fake:period_s=4.0,control_file={control_file}',
        '-p', 'rate_hz:=100.0', env=ros_env, log_path=tmp_path / 'sensors.log')
    others = [name for name in CHANNELS if name != 'ta2']
    try:
        process.start()
        assert listener.wait(lambda: all(len(listener.arrivals[n]) >= 50 for n in CHANNELS),
                             30.0), process.output()
        # --- sensor NACK on ta2 ---------------------------------------------------------------
        fault_at = switch(dead=['ta2'])
        assert listener.wait(lambda: listener.first_level('sensors: ta2', STALE, fault_at)
                             is not None), process.output()
        flagged_at = listener.first_level('sensors: ta2', STALE, fault_at)
        listener.wait(lambda: False, 1.0)
        during = {name: listener.rate_hz(name, flagged_at, flagged_at + 1.0) for name in others}
        last_ta2 = max((t for t in listener.arrivals['ta2'] if t <= flagged_at + 1.0),
                       default=fault_at)
        assert listener.first_arrival('ta2', flagged_at + 0.2) is None, \
            'a dead sensor published readings'
        assert all(rate > 0.0 for rate in during.values()), during
        back_at = switch(dead=[])
        assert listener.wait(lambda: listener.first_arrival('ta2', back_at) is not None)
        recovered_at = listener.first_arrival('ta2', back_at)
        assert listener.wait(lambda: listener.first_level('sensors: ta2', 0, back_at)
                             is not None)
        print(f'\nFIGURE sensor NACK (ta2): STALE on /diagnostics '
              f'{1e3 * (flagged_at - fault_at):.0f} ms after the fault, last reading '
              f'{1e3 * (last_ta2 - fault_at):.0f} ms after it; '
              f'the other six at {min(during.values()):.0f}-{max(during.values()):.0f} Hz during '
              f'it (rate 100 Hz); readings again {1e3 * (recovered_at - back_at):.0f} ms after '
              'the sensor answers')
        # --- mux failure ----------------------------------------------------------------------
        listener.wait(lambda: False, 0.5)
        fault_at = switch(mux_dead=True)
        assert listener.wait(lambda: all(listener.first_level(f'sensors: {n}', STALE, fault_at)
                                         is not None for n in CHANNELS)), process.output()
        flagged_at = max(listener.first_level(f'sensors: {n}', STALE, fault_at) for n in CHANNELS)
        assert listener.wait(lambda: listener.first_level('sensors: mux', 2, fault_at)
                             is not None)
        mux_flag = listener.first_level('sensors: mux', 2, fault_at)
        listener.wait(lambda: False, 0.5)
        assert all(listener.first_arrival(n, flagged_at + 0.2) is None for n in CHANNELS), \
            'readings published through a dead mux'
        back_at = switch(mux_dead=False)
        assert listener.wait(lambda: all(listener.first_arrival(n, back_at) is not None
                                         for n in CHANNELS)), process.output()
        recovered_at = max(listener.first_arrival(n, back_at) for n in CHANNELS)
        assert listener.wait(lambda: all(listener.first_level(f'sensors: {n}', 0, back_at)
                                         is not None for n in CHANNELS))
        print(f'FIGURE mux failure: all seven STALE {1e3 * (flagged_at - fault_at):.0f} ms after '
              f'the fault, mux ERROR {1e3 * (mux_flag - fault_at):.0f} ms; all seven reading again '
              f'{1e3 * (recovered_at - back_at):.0f} ms after the mux answers')
        assert process.stop(signal.SIGINT) == 0
    finally:
        process.stop()
        listener.close()
