"""The installed ``sim`` executable over DDS: messages, lockstep, faults, startup errors."""

from __future__ import annotations

import math
import os
import time
from contextlib import contextmanager

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Range
from std_msgs.msg import Header

from gastro_description.diagnostics import MISSING_KEY, Status
from gastro_description.rig import load_rig
from gastro_ros.qos import COMMAND_QOS, SENSOR_QOS
from gastro_ros.topics import displacement_topic, pressure_cmd_topic, vacuum_cmd_topic
from gastro_testing.processes import NodeProcess, isolated_ros_env, run_to_completion, wait_for

RIG = load_rig()
NAMES = RIG.channel_names

# /clock is published best effort (rclcpp's ClockQoS), as every TimeSource subscribes
CLOCK_SUBSCRIBER_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)


@contextmanager
def ros_context(env: dict):
    saved = dict(os.environ)
    os.environ.update(env)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = Node('sim_test', namespace='/gastro', context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        yield node, executor
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        os.environ.clear()
        os.environ.update(saved)


def _header(stamp) -> Header:
    return Header(stamp=stamp)


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


@pytest.mark.parametrize('arguments, message', [
    (['-p', 'mode:=fast'], '-p mode:=fast: must be one of realtime, lockstep'),
    (['-p', 'faults.leak:=pa1,xx9'], 'faults.*: leak: unknown channel(s) xx9'),
    (['-p', 'sim_file:=/nonexistent/sim.yaml'], '/nonexistent/sim.yaml: cannot read file'),
    (['-p', 'step_s:=0.5'], 'sim.step_s: must be in 0.0001..0.1 s'),
    (['-p', 'food_volume_m3:=0.0005'], 'food.volume_m3: 500 ml does not fit'),
])
def test_bad_parameters_stop_the_node_with_one_line(arguments, message) -> None:
    done = run_to_completion(['ros2', 'run', 'gastro_sim', 'sim', '--ros-args', *arguments],
                             env=isolated_ros_env(), timeout_s=60)
    assert done.returncode == 2
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], done.stderr


def test_a_wrong_type_in_a_parameter_file_names_the_key_and_the_file(tmp_path) -> None:
    params = tmp_path / 'graph.yaml'
    params.write_text('/**:\n  ros__parameters:\n    max_duration_s: 30\n')  # int, not double
    done = run_to_completion(['ros2', 'run', 'gastro_sim', 'sim', '--ros-args', '--params-file',
                              str(params)], env=isolated_ros_env(), timeout_s=60)
    assert done.returncode == 2
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, done.stderr
    assert lines[0] == (f'error: {params}: /**.ros__parameters.max_duration_s: must be a '
                        'floating-point number (200.0, not 200), got 30 (integer)'), lines[0]


def test_realtime_publishes_ranges_like_the_sensors_and_ends_by_itself(tmp_path) -> None:
    env = isolated_ros_env()
    ranges: list[Range] = []
    clocks: list[int] = []
    with ros_context(env) as (node, executor):
        node.create_subscription(Range, displacement_topic('ma2'), ranges.append, SENSOR_QOS)
        node.create_subscription(Clock, '/clock', lambda m: clocks.append(_ns(m.clock)),
                                 CLOCK_SUBSCRIBER_QOS)
        sim = NodeProcess('gastro_sim', 'sim', '--ros-args', '-r', '__ns:=/gastro',
                          '-p', 'mode:=realtime', '-p', 'max_duration_s:=3.0',
                          env=env, log_path=tmp_path / 'sim.log')
        with sim:
            assert wait_for(lambda: len(ranges) > 20, timeout_s=30,
                            spin=lambda t: executor.spin_once(timeout_sec=t)), sim.output()
            assert wait_for(lambda: not sim.running(), timeout_s=30,
                            spin=lambda t: executor.spin_once(timeout_sec=t)), sim.output()
            assert sim.process.returncode == 0, sim.output()
    message = ranges[-1]
    assert message.header.frame_id == 'ma2_proximity'
    assert message.radiation_type == Range.INFRARED
    assert message.min_range == pytest.approx(RIG.course.min_m)
    assert message.max_range == pytest.approx(RIG.course.max_m)
    assert message.field_of_view == pytest.approx(math.radians(30.0), rel=1e-4)
    assert abs(message.range - RIG.course.neutral_m) < 5e-4      # at rest, through the sensor
    stamps = [_ns(m.header.stamp) for m in ranges]
    assert stamps == sorted(stamps) and abs(stamps[-1] * 1e-9 - time.time()) < 30.0  # wall clock
    assert clocks and clocks == sorted(clocks)


def _set(node: Node, executor, name: str, value: str) -> tuple[bool, str]:
    client = node.create_client(SetParameters, '/gastro/sim/set_parameters')
    assert client.wait_for_service(timeout_sec=20)
    request = SetParameters.Request(parameters=[ParameterMsg(
        name=name, value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value))])
    future = client.call_async(request)
    executor.spin_until_future_complete(future, timeout_sec=20)
    result = future.result().results[0]
    return result.successful, result.reason


def test_lockstep_waits_for_every_command_reports_timeouts_and_takes_faults(tmp_path) -> None:
    env = isolated_ros_env()
    step_ns = 5_000_000
    seen: dict[str, list[int]] = {name: [] for name in NAMES}
    clocks: list[int] = []
    statuses: list[tuple[str, dict[str, str]]] = []
    answer = {'skip_ta3_vacuum': False}
    with ros_context(env) as (node, executor):
        pressure_pubs = [node.create_publisher(FluidPressure, pressure_cmd_topic(n), COMMAND_QOS)
                         for n in NAMES]
        vacuum_pubs = [node.create_publisher(FluidPressure, vacuum_cmd_topic(n), COMMAND_QOS)
                       for n in NAMES]

        def respond(stamp) -> None:
            for index, name in enumerate(NAMES):
                pressure_pubs[index].publish(FluidPressure(header=_header(stamp),
                                                           fluid_pressure=3e4))
                if not (answer['skip_ta3_vacuum'] and name == 'ta3'):
                    vacuum_pubs[index].publish(FluidPressure(header=_header(stamp),
                                                             fluid_pressure=0.0))

        def on_range(name: str, msg: Range) -> None:
            seen[name].append(_ns(msg.header.stamp))
            if name == 'pa1':
                respond(msg.header.stamp)
        for name in NAMES:
            node.create_subscription(Range, displacement_topic(name),
                                     lambda m, n=name: on_range(n, m), SENSOR_QOS)
        node.create_subscription(Clock, '/clock', lambda m: clocks.append(_ns(m.clock)),
                                 CLOCK_SUBSCRIBER_QOS)
        node.create_subscription(
            DiagnosticArray, '/diagnostics',
            lambda m: statuses.extend((s.name, {kv.key: kv.value for kv in s.values})
                                      for s in m.status), 50)
        sim = NodeProcess('gastro_sim', 'sim', '--ros-args', '-r', '__ns:=/gastro',
                          '-p', 'mode:=lockstep', '-p', 'start_after_reference:=false',
                          '-p', 'lockstep_timeout_s:=0.3', env=env,
                          log_path=tmp_path / 'sim.log')
        spin = lambda t: executor.spin_once(timeout_sec=t)   # noqa: E731
        with sim:
            assert wait_for(lambda: len(seen['pa1']) > 100, timeout_s=60, spin=spin), \
                sim.output()
            # Every step: measurements stamped with /clock, one step apart, none skipped.
            run = seen['pa1'][:100]
            assert all(b - a == step_ns for a, b in zip(run, run[1:]))
            assert set(run) <= set(clocks)
            timeouts_before = sum(name == Status.SIM_LOCKSTEP for name, _ in statuses)
            assert timeouts_before == 0

            answer['skip_ta3_vacuum'] = True
            assert wait_for(lambda: any(name == Status.SIM_LOCKSTEP and
                                        values.get(MISSING_KEY) == 'ta3'
                                        for name, values in statuses),
                            timeout_s=20, spin=spin), statuses[-5:]
            count = len(seen['pa1'])
            wait_for(lambda: False, timeout_s=1.0, spin=spin)
            # Held back by the missing command: at most one step per 0.3 s timeout.
            assert len(seen['pa1']) - count <= 6
            answer['skip_ta3_vacuum'] = False

            ok, reason = _set(node, executor, 'faults.dropout', 'ta3,zz')
            assert not ok and 'zz' in reason
            ok, _ = _set(node, executor, 'faults.dropout', 'ta3')
            assert ok
            mark = len(seen['ta3'])
            count = len(seen['pa1'])
            assert wait_for(lambda: len(seen['pa1']) > count + 50, timeout_s=30, spin=spin)
            assert len(seen['ta3']) - mark <= 2                  # ta3 went silent
            assert any(name == Status.SIM and values.get('faults') == 'dropout=ta3'
                       for name, values in statuses)
