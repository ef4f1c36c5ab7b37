"""The ``graph`` executable: sim, sequencer, controller and recorder in one process.

A lockstep run of the composed process, recorded by its own recorder, is read back from the bag
and compared sample by sample with :func:`gastro_sim.batch.run_batch` on the same seed, the
sequencer's core started at the phase zero it reported, and the controller core (as
test_lockstep_graph does for the four processes): the same trajectories to 1e-9 m / 1e-6 N, so
the nodes in one process close the same loop over DDS. The per-channel topics of the contract are
all in the bag. A parameter file with a section that reaches no node stops it with exit 2,
naming the file and line. The sim, sequencer and controller share one events executor (the
log says so) where rclpy has it; the recorder, which polls, has its own.
"""

from __future__ import annotations

import os
import re

import numpy as np
import rclpy
import yaml
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState

from gastro_bags.typesupport import jazzy_typestore
from gastro_control.controllers import Controller
from gastro_description.rig import load_rig
from gastro_ros.polled import PolledGroup
from gastro_ros.spin import executor_choice
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.graph_node import executor_groups, without_node_remap, without_ros_arguments
from gastro_testing.processes import isolated_ros_env, run_to_completion

DURATION_S = 3.0
SEED = 11
LAGS = (0.0, 0.3, 0.6)
START_DELAY_S = 0.8   # every channel's wave has begun (see test_lockstep_graph)
try:
    from rclpy.experimental import EventsExecutor  # noqa: F401 (only whether it imports)
    SHARED = executor_choice(os.environ) != 'single'
except ImportError:
    SHARED = False


def _stamp_ns(message) -> int:
    return message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec


def _params(tmp_path, bag) -> str:
    overlay = {
        '/**': {'ros__parameters': {'use_sim_time': True}},
        '/**/sim': {'ros__parameters': {
            'use_sim_time': False, 'mode': 'lockstep', 'seed': SEED,
            'max_duration_s': DURATION_S, 'start_delay_s': START_DELAY_S,
            'min_displacement_subscribers': 2}},
        '/**/controller': {'ros__parameters': {'trigger': 'measurements', 'controller': 'pd'}},
        '/**/sequencer': {'ros__parameters': {'segment_lags_s': list(LAGS),
                                              'preview_points': 401, 'rate_hz': 10.0}},
        '/**/recorder': {'ros__parameters': {'output': str(bag), 'storage': 'mcap'}},
    }
    path = tmp_path / 'graph.yaml'
    path.write_text(yaml.safe_dump(overlay))
    return str(path)


def test_the_node_remap_is_dropped_and_nothing_else() -> None:
    argv = ['graph', '--nodes', 'sim', '--ros-args', '-r', '__ns:=/gastro', '-r',
            '__node:=graph', '--remap', '__name:=x', '-p', 'seed:=3']
    assert without_node_remap(argv) == ['graph', '--nodes', 'sim', '--ros-args', '-r',
                                        '__ns:=/gastro', '-p', 'seed:=3']


def test_own_arguments_are_those_outside_the_ros_argument_blocks() -> None:
    argv = ['graph', '--nodes', 'sim', '--ros-args', '-p', 'a:=1', '--', '--executor-threads',
            'per-node', '--ros-args', '--params-file', 'x.yaml']
    assert without_ros_arguments(argv) == ['graph', '--nodes', 'sim', '--executor-threads',
                                           'per-node']
    # the same split as rclpy's (which also parses them)
    assert without_ros_arguments(argv[:7]) == rclpy.utilities.remove_ros_args(argv[:7])


def test_composed_lockstep_run_equals_batch_and_records_the_contract(tmp_path) -> None:
    bag = tmp_path / 'bag'
    result = run_to_completion(
        ['ros2', 'run', 'gastro_sim', 'graph', '--ros-args', '-r', '__ns:=/gastro',
         '-r', '__node:=graph', '--params-file', _params(tmp_path, bag)],
        env=isolated_ros_env(), timeout_s=300.0)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-3000:]
    assert 'run complete' in output and ' 0 timeouts' in output, output[-3000:]
    if SHARED:
        assert ('executor: events (rclpy.experimental.EventsExecutor), thread of sim, '
                'sequencer, controller') in output, output[-3000:]
        assert re.search(r'\[gastro\.recorder\]: executor: single-threaded .*polled', output)

    truth: dict[int, np.ndarray] = {}
    control: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    phase_zero: list[float] = []
    sim_start: list[float] = []
    topics: set[str] = set()
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        topics = {connection.topic for connection in reader.connections}
        wanted = [c for c in reader.connections if c.topic in (
            '/gastro/sim/true_state', '/gastro/control/state', '/diagnostics')]
        for connection, _, raw in reader.messages(connections=wanted):
            message = reader.deserialize(raw, connection.msgtype)
            if connection.topic == '/gastro/sim/true_state':
                truth[_stamp_ns(message)] = np.array(message.position[:7])
            elif connection.topic == '/gastro/control/state':
                control[_stamp_ns(message)] = (np.array(message.position),
                                               np.array(message.effort))
            else:
                for status in message.status:
                    for kv in status.values:
                        if re.fullmatch(r'[0-9.]+', kv.value):
                            if kv.key == 'phase_zero_s':
                                phase_zero.append(float(kv.value))
                            elif kv.key == 't_start_s':
                                sim_start.append(float(kv.value))
    rig = load_rig()
    for name in rig.channel_names:
        for kind in ('displacement', 'pressure_cmd', 'vacuum_cmd'):
            assert f'/gastro/{name}/{kind}' in topics, sorted(topics)
    assert phase_zero and sim_start, 'no phase zero / start time on /diagnostics in the bag'
    assert len(truth) > 0.9 * DURATION_S / 0.005, f'only {len(truth)} true states recorded'

    t_start_ns = int(round(sim_start[-1] * 1e9))
    reference = sequencer_reference(rig, segment_lags_s=LAGS, phase_zero_s=phase_zero[-1])
    batch = run_batch(rig, load_sim_config().with_seed(SEED), Controller(rig, active='pd'),
                      reference, duration_s=DURATION_S, t0_s=t_start_ns * 1e-9)
    index = {int(ns): k for k, ns in enumerate(np.round(batch.t_s * 1e9).astype(np.int64))}
    matched_truth = [(index[ns], value) for ns, value in truth.items() if ns in index]
    matched_control = [(index[ns], value) for ns, value in control.items() if ns in index]
    assert len(matched_truth) == len(truth), 'true states at stamps the batch never had'
    assert len(matched_control) > 0.9 * len(index)
    assert np.ptp(batch.true_m) > 1e-3   # the run moved: two resting plants prove nothing
    assert max(np.max(np.abs(batch.true_m[k] - v)) for k, v in matched_truth) < 1e-9
    assert max(np.max(np.abs(batch.measured_m[k] - position))
               for k, (position, _) in matched_control) < 1e-9
    assert max(np.max(np.abs(batch.force_n[k] - effort))
               for k, (_, effort) in matched_control) < 1e-6


def test_nodes_the_events_executor_can_run_share_one_and_a_polled_node_has_its_own() -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        first, second, polled = (rclpy.create_node(name, context=context)
                                 for name in ('first', 'second', 'polled'))
        polled.create_subscription(JointState, 'taken', lambda message: None, 10,
                                   callback_group=PolledGroup())
        assert executor_groups([first, polled, second], shared=True) == [[first, second],
                                                                          [polled]]
        assert executor_groups([first, polled, second], shared=False) == [[first], [polled],
                                                                           [second]]
        assert executor_groups([polled], shared=True) == [[polled]]
    finally:
        rclpy.try_shutdown(context=context)


def test_a_section_that_reaches_no_node_stops_it(tmp_path) -> None:
    params = tmp_path / 'typo.yaml'
    params.write_text('/**/sim:\n  ros__parameters:\n    mode: "lockstep"\n'
                      '/**/ctrller:\n  ros__parameters:\n    trigger: "measurements"\n')
    result = run_to_completion(
        ['ros2', 'run', 'gastro_sim', 'graph', '--nodes', 'sim,controller', '--ros-args',
         '-r', '__ns:=/gastro', '--params-file', str(params)],
        env=isolated_ros_env(), timeout_s=180.0)
    assert result.returncode == 2, result.stdout + result.stderr
    assert f"{params}:4: section '/**/ctrller' reaches no node" in result.stderr, result.stderr
    assert "did you mean '/**/controller'?" in result.stderr


def test_a_file_that_is_not_yaml_and_arguments_rcl_cannot_parse_are_one_line_each(
        tmp_path) -> None:
    """The start-up checks of every node (gastro_ros.spin.init_or_exit), here before any node
    is built: exit 2, one ``error:`` line, no traceback."""
    params = tmp_path / 'broken.yaml'
    params.write_text('/**/sim:\n  ros__parameters:\n    seed: [3\n')
    for args, expected in (
            (['--params-file', str(params)], f'error: {params}: not valid YAML at line 4'),
            (['-p', 'seed:=[1,'], 'error: cannot parse the ROS arguments (')):
        result = run_to_completion(
            ['ros2', 'run', 'gastro_sim', 'graph', '--nodes', 'sim', '--ros-args', *args],
            env=isolated_ros_env(), timeout_s=120.0)
        assert result.returncode == 2, result.stdout + result.stderr
        assert 'Traceback' not in result.stderr, result.stderr
        lines = [line for line in result.stderr.splitlines() if line.startswith('error: ')]
        assert len(lines) == 1 and lines[0].startswith(expected), result.stderr
