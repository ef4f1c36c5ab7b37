"""Batch and graph-lockstep runs of the same seed give the same trajectories.

The graph: the installed ``sim`` (lockstep), ``controller`` (trigger:=measurements) and
``sequencer`` executables over DDS, each its own process. The test listens to what they publish
and compares every sample it heard, matched by stamp, with :func:`gastro_sim.batch.run_batch`
fed the same controller core (the node's :class:`Controller`), the sequencer's own core
started at the phase zero the sequencer reported, and the same seed.

Tolerance: 1e-9 m and 1e-6 N. The two runs do the same arithmetic in the same order (the batch
hands the controller float32 displacements and integer-ns times, as the wire does) except one:
the controller node evaluates the reference from the sequencer's preview points (quintic
Hermite over 50 ms spacing), the batch evaluates the wave itself. On the smooth wave that
differs by ~1e-12 m; near a kink (a wave starting from the hold) by far more, so the run starts
after every channel's wave began. What remains could only grow if it flipped the rounding of a
sensor count (~0.4 um) or of an ITV command step (122 Pa) and it does not in this run.

The run begins when the simulator has a reference; under load the controller can discover the
sequencer seconds later. Its first step then waits for the reference (the sequencer sends its
latest to each new subscriber) and the simulator waits up to ``lockstep_first_step_timeout_s``
for that step: before both, about 1 run in 4 began with zeroed commands and differed by 0.1-2 mm.
"""

from __future__ import annotations

import os
import re
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from gastro_control.controllers import Controller
from gastro_description.rig import load_rig
from gastro_ros.qos import STATE_QOS
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_testing.processes import NodeProcess, isolated_ros_env

DURATION_S = 4.0
SEED = 11
LAGS = (0.0, 0.3, 0.6)
# The first measurement comes this long after the first reference, so every channel's wave has
# begun before it: where a wave starts from the hold its velocity jumps, and the controller
# node's interpolation of the preview points (spaced 50 ms) cannot follow a kink exactly.
START_DELAY_S = 0.8
# The sequencer is not in the lockstep loop: on a loaded machine it can fall behind the sim (the
# faster the sim and controller step, the further), and a controller whose preview ran out
# holds the last point. A 20 s preview covers warm-up and run from any one message, and 10 Hz
# publishing (not 50) keeps the sequencer's share of a starved CPU small.
PREVIEW_POINTS = 401
SEQUENCER_RATE_HZ = 10.0


def _stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


# pd, and pid: the worked example of docs/adding-a-law.md, added as one module and one registry
# line, runs in the node graph as in the batch
@pytest.mark.parametrize('law', ['pd', 'pid'])
def test_graph_lockstep_equals_batch(tmp_path, law: str) -> None:
    env = isolated_ros_env()
    ns = ['-r', '__ns:=/gastro']
    sim = NodeProcess('gastro_sim', 'sim', '--ros-args', *ns, '-p', 'mode:=lockstep',
                      '-p', f'seed:={SEED}', '-p', f'max_duration_s:={DURATION_S}',
                      '-p', f'start_delay_s:={START_DELAY_S}',
                      env=env, log_path=tmp_path / 'sim.log')
    controller = NodeProcess('gastro_control', 'controller', '--ros-args', *ns,
                             '-p', 'use_sim_time:=true', '-p', 'trigger:=measurements',
                             '-p', f'controller:={law}', env=env,
                             log_path=tmp_path / 'ctl.log')
    sequencer = NodeProcess('gastro_sequencer', 'sequencer', '--ros-args', *ns,
                            '-p', 'use_sim_time:=true', '-p', f'segment_lags_s:={list(LAGS)}',
                            '-p', f'preview_points:={PREVIEW_POINTS}',
                            '-p', f'rate_hz:={SEQUENCER_RATE_HZ}',
                            env=env, log_path=tmp_path / 'seq.log')
    truth: dict[int, np.ndarray] = {}
    control: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    phase_zero: list[float] = []
    sim_start: list[float] = []
    exhausted: list[str] = []

    old_env = dict(os.environ)
    os.environ.update(env)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = Node('lockstep_listener', namespace='/gastro', context=context)
        node.create_subscription(
            JointState, 'sim/true_state',
            lambda m: truth.__setitem__(_stamp_ns(m), np.array(m.position[:7])), STATE_QOS)
        node.create_subscription(
            JointState, 'control/state',
            lambda m: control.__setitem__(_stamp_ns(m), (np.array(m.position),
                                                         np.array(m.effort))), STATE_QOS)

        def on_diagnostics(msg: DiagnosticArray) -> None:
            for status in msg.status:
                if 'exhausted' in status.message:
                    exhausted.append(f'{status.name}: {status.message}')
                for kv in status.values:
                    if re.fullmatch(r'[0-9.]+', kv.value):
                        if kv.key == 'phase_zero_s':
                            phase_zero.append(float(kv.value))
                        elif kv.key == 't_start_s':
                            sim_start.append(float(kv.value))
        node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 50)

        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        with sim, controller:
            # The lockstep run starts once a reference came (plus start_delay_s), and takes ~2 s
            # of wall time: the sequencer starts only when this listener hears of the sim's and
            # the controller's state publishers, or it could miss the run's first part.
            deadline = time.monotonic() + 60.0
            while time.monotonic() < deadline and not (
                    node.count_publishers('/gastro/sim/true_state') > 0
                    and node.count_publishers('/gastro/control/state') > 0):
                executor.spin_once(timeout_sec=0.05)
            settle = time.monotonic() + 0.5          # (the writers' side of the match)
            while time.monotonic() < settle:
                executor.spin_once(timeout_sec=0.05)
            with sequencer:
                deadline = time.monotonic() + 150.0
                while sim.running() and time.monotonic() < deadline:
                    executor.spin_once(timeout_sec=0.01)
                for _ in range(50):   # drain what is still queued
                    executor.spin_once(timeout_sec=0.01)
            assert not sim.running(), 'the sim did not finish its max_duration_s run:\n' + \
                sim.output()[-2000:]
            assert sim.process.returncode == 0, sim.output()[-2000:]
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        os.environ.clear()
        os.environ.update(old_env)

    log = sim.output()
    assert 'run complete' in log and ' 0 timeouts' in log, log[-2000:]
    assert not exhausted, f'the controller ran out of reference preview: {exhausted[:3]}'
    assert phase_zero, 'the sequencer never reported its phase zero'
    assert sim_start, 'the sim never reported its start time'
    assert len(truth) > 0.5 * DURATION_S / 0.005, f'heard only {len(truth)} true states'
    assert len(control) > 0.5 * DURATION_S / 0.005, f'heard only {len(control)} control states'

    rig = load_rig()
    config = load_sim_config().with_seed(SEED)
    t_start_ns = int(round(sim_start[-1] * 1e9))
    assert min(truth) >= t_start_ns
    reference = sequencer_reference(rig, segment_lags_s=LAGS,
                                    phase_zero_s=phase_zero[-1])
    result = run_batch(rig, config, Controller(rig, active=law), reference,
                       duration_s=DURATION_S, t0_s=t_start_ns * 1e-9)
    batch_ns = np.round(result.t_s * 1e9).astype(np.int64)
    index = {int(ns): k for k, ns in enumerate(batch_ns)}
    matched_truth = [(index[ns], value) for ns, value in truth.items() if ns in index]
    matched_control = [(index[ns], value) for ns, value in control.items() if ns in index]
    assert len(matched_truth) == len(truth), 'true states at stamps the batch never had'
    assert len(matched_control) > 0.5 * len(batch_ns)
    true_error = max(np.max(np.abs(result.true_m[k] - v)) for k, v in matched_truth)
    measured_error = max(np.max(np.abs(result.measured_m[k] - pos)) for k, (pos, _) in
                         matched_control)
    force_error = max(np.max(np.abs(result.force_n[k] - eff)) for k, (_, eff) in
                      matched_control)
    print(f'graph vs batch over {len(matched_control)} ticks: true {true_error:.3g} m, '
          f'measured {measured_error:.3g} m, force {force_error:.3g} N')
    # The run must have moved: a comparison of two resting plants would prove nothing.
    assert np.ptp(result.true_m) > 1e-3
    assert true_error < 1e-9
    assert measured_error < 1e-9
    assert force_error < 1e-6
