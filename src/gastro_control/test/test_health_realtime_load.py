"""The health monitor in the realtime simulated graph under CPU load raises no false alarm.

The graph: the installed ``sim`` (realtime: a wall-clock timer, like the rig), ``sequencer`` and
``controller`` (timer trigger, default reaction ``hold``) over DDS, with two busy-loop processes
beside it on this 2-core machine, so ticks come late and measurements are read twice (issue 24:
the monitor then held every channel as "noise burst" within 2-5 s). No fault is injected: every
channel's health status must stay ok for the whole run, and the channels must have been
controlled (commands above 0 Pa) so a silent monitor cannot pass, and the controller must have
logged its one calibration WARN (the default rig file has no measured noise). A run of
DURATION_S: 20 s, four times the 2-5 s in which the monitor of issue 24 held every channel (it
was 60 s; minutes-long drifts are the 10-minute run's, the benchmark's: scripts/bench.py).
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import time

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure

from gastro_description.rig import load_rig
from gastro_ros.qos import COMMAND_QOS
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros

RIG = load_rig()
#: GASTRO_HEALTH_LOAD_S: the benchmark runs it for 600 s (scripts/bench.py)
DURATION_S = float(os.environ.get('GASTRO_HEALTH_LOAD_S', '20'))
BUSY_PROCESSES = 2


def test_the_realtime_graph_under_cpu_load_raises_no_health_finding(tmp_path) -> None:
    env = isolated_ros_env()
    ns = ['--ros-args', '-r', '__ns:=/gastro']
    sim = NodeProcess('gastro_sim', 'sim', *ns, '-p', 'mode:=realtime',
                      '-p', f'max_duration_s:={DURATION_S}', env=env,
                      log_path=tmp_path / 'sim.log')
    sequencer = NodeProcess('gastro_sequencer', 'sequencer', *ns, '-p',
                            'wave_established:=true', env=env, log_path=tmp_path / 'seq.log')
    controller = NodeProcess('gastro_control', 'controller', *ns, '-p', 'controller:=fh_sdre',
                             env=env, log_path=tmp_path / 'ctl.log')
    findings: dict[str, list[str]] = {}
    health_seen: set[str] = set()
    driven: set[str] = set()
    old_env = dict(os.environ)
    os.environ.update(env)
    context = rclpy.Context()
    rclpy.init(context=context)
    busy = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
            for _ in range(BUSY_PROCESSES)]
    try:
        node = Node('health_load_listener', namespace='/gastro', context=context)

        def on_diagnostics(msg: DiagnosticArray) -> None:
            for status in msg.status:
                if status.name.endswith(' health'):
                    health_seen.add(status.name)
                    if status.level[0] != 0:
                        findings.setdefault(status.name, []).append(
                            status.message + ' | ' + '; '.join(
                                f'{kv.key}={kv.value}' for kv in status.values))

        node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 50)
        for name in RIG.channel_names:
            node.create_subscription(
                FluidPressure, f'{name}/pressure_cmd',
                lambda msg, name=name: driven.add(name) if msg.fluid_pressure > 0.0 else None,
                COMMAND_QOS)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        with controller, sequencer, contextlib.ExitStack() as later:
            later.enter_context(sim)
            deadline = time.monotonic() + DURATION_S + 90.0
            while sim.running() and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
            assert wait_for(lambda: not sim.running(), timeout_s=1.0), sim.output()[-2000:]
            ctl_log = controller.output()
        executor.shutdown()
        node.destroy_node()
    finally:
        for process in busy:
            process.kill()
            process.wait()
        rclpy.try_shutdown(context=context)
        os.environ.clear()
        os.environ.update(old_env)
    print(f'\nFIGURE realtime graph, {DURATION_S:g} s beside {BUSY_PROCESSES} busy processes: '
          f'{sum(len(v) for v in findings.values())} health findings on {len(findings)} '
          f'channels; channels driven: {len(driven)} of {len(RIG.channel_names)}')
    assert len(health_seen) == len(RIG.channel_names), (health_seen, ctl_log[-2000:])
    assert driven == set(RIG.channel_names), (driven, ctl_log[-2000:])
    assert findings == {}, (findings, ctl_log[-3000:])
    # a rig file without measured noise: one WARN at start saying how to calibrate
    assert ctl_log.count('no measured sensor noise') == 1, ctl_log[-3000:]
