#!/usr/bin/env python3
"""Footprint of each node in real time at 200 Hz: resident memory and CPU, beside the budget.

Two graphs, one after the other, each on a domain of its own, started by scripts/launch.sh as a
user starts them (every node its own process):

* the simulated graph in real time: sim (``mode:=realtime``, 5 ms steps), sequencer,
  controller (ticking on each measurement set), recorder (and, with ``--console``, the console);
* the rig's own nodes on the fake I2C buses (gastro_testing's register-level fakes): sensors at
  200 sweeps/s, actuation, with the sequencer and the controller (timer at 200 Hz) in the loop.

After a warm-up each node's resident set (VmRSS, the figure ``top`` shows) is read at the end of
the window and its CPU is its user + system time over the window (``/proc/PID/stat``), as a
share of one core. The budget of issue 28: sim + sequencer + controller + recorder at most
450 MB and 1.0 core. The reference, measured in the same run: a bare rclpy node (init, one node,
spinning, nothing else) beside them, the floor any Python node pays.

Prints one table; ``--json`` writes the figures. The machine may be shared: read the load
average printed with the table.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import rclpy
import yaml
from sensor_msgs.msg import FluidPressure

from gastro_description.rig import load_rig
from gastro_ros.bursts import wait_for_messages
from gastro_ros.qos import COMMAND_QOS
from gastro_ros.rclpy_private import take_message
from gastro_ros.topics import pressure_cmd_topic
from gastro_testing.processes import default_signals, isolated_ros_env, test_domains

ROOT = Path(__file__).resolve().parent.parent
BUDGET_RSS_MB = 450.0
BUDGET_CORES = 1.0
RATE_HZ = 200.0
BUDGET_NODES = ('sim', 'sequencer', 'controller', 'recorder')
CLOCK_TICKS = os.sysconf('SC_CLK_TCK')
PAGE_BYTES = os.sysconf('SC_PAGE_SIZE')
BARE_NODE = ('import rclpy, rclpy.node\nrclpy.init()\n'
             'node = rclpy.node.Node("bare_reference")\nrclpy.spin(node)\n')


def graph_domains() -> tuple[int, int]:
    """The run's domains: ``GASTRO_TEST_DOMAINS`` when set (a session's own range), else the
    benchmarks' 102..215."""
    return test_domains() if os.environ.get('GASTRO_TEST_DOMAINS') else (102, 215)


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of ``pid`` so far (s)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def rss_mb(pid: int) -> float:
    """Resident set of ``pid`` now (MB, 2**20 bytes)."""
    return int(Path(f'/proc/{pid}/statm').read_text().split()[1]) * PAGE_BYTES / 2 ** 20


class CommandProbe:
    """Counts the graph's control ticks: the first channel's pressure commands, as they arrive."""

    def __init__(self, env: dict[str, str]) -> None:
        # the probe joins the graph's domain (localhost discovery, as the graph)
        os.environ.update({key: env[key] for key in ('ROS_DOMAIN_ID',
                                                     'ROS_AUTOMATIC_DISCOVERY_RANGE')})
        self._context = rclpy.Context()
        rclpy.init(context=self._context)
        node = rclpy.create_node('footprint_probe', namespace='/gastro', context=self._context)
        self._subscription = node.create_subscription(
            FluidPressure, pressure_cmd_topic(load_rig().channel_names[0]), lambda _: None,
            COMMAND_QOS, raw=True)

    def count(self, seconds: float, *, until_first: bool = False) -> int:
        """Commands taken within ``seconds`` of wall time (the first one only: ``until_first``)."""
        taken = 0
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            wait_for_messages(self._context, [self._subscription], int(0.05e9))
            while take_message(self._subscription) is not None:
                taken += 1
            if until_first and taken:
                break
        return taken

    def close(self) -> None:
        rclpy.try_shutdown(context=self._context)


def measure_graph(nodes: list[str], overlays: list[dict], env: dict[str, str], work: Path,
                  *, tag: str, warmup_s: float, window_s: float, ready: str | None,
                  composed: bool = False) -> dict[str, dict[str, float]]:
    """Start ``nodes`` with launch.sh (``composed``: ``gastro_sim graph`` holding them), wait
    ``warmup_s`` after the first command, measure each over ``window_s``."""
    files = []
    for number, overlay in enumerate(overlays):
        path = work / f'{tag}_{number}.yaml'
        path.write_text(yaml.safe_dump(overlay))
        files.append(str(path))
    logs = work / f'logs_{tag}'
    logs.mkdir(parents=True, exist_ok=True)
    if composed:
        command = ['ros2', 'run', 'gastro_sim', 'graph', '--nodes',
                   ','.join(node.split(':')[1] for node in nodes), '--ros-args', '-r',
                   '__ns:=/gastro', *(part for path in files for part in ('--params-file', path))]
        launch = subprocess.Popen(command, env=env, stdout=open(logs / 'graph.log', 'wb'),
                                  stderr=subprocess.STDOUT, start_new_session=True,
                                  preexec_fn=default_signals)
    else:
        command = [str(ROOT / 'scripts' / 'launch.sh'),
                   *(part for path in files for part in ('--params', path)), '--log-dir',
                   str(logs)]
        if ready:
            command += ['--ready', ready]
        launch = subprocess.Popen(command + ['--', *nodes], env=env, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, start_new_session=True,
                                  preexec_fn=default_signals)
    bare = subprocess.Popen([sys.executable, '-c', BARE_NODE], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT,
                            start_new_session=True, preexec_fn=default_signals)
    pids: dict[str, int] = {}
    probe = CommandProbe(env)
    try:
        if composed:
            pids[f'one process: {" + ".join(node.split(":")[1] for node in nodes)}'] = launch.pid
        while len(pids) < len(nodes) and not composed:
            assert launch.stdout is not None
            line = launch.stdout.readline()
            if not line:
                raise RuntimeError(f'{tag}: the graph stopped while starting (see {logs})')
            match = re.match(r'launch: started (\S+) \(.*, pid (\d+),', line)
            if match:
                pids[match.group(1)] = int(match.group(2))
        pids['bare rclpy node (reference)'] = bare.pid
        if not probe.count(120.0, until_first=True):
            raise RuntimeError(f'{tag}: no command within 120 s (see {logs})')
        probe.count(warmup_s)
        begin = {name: cpu_seconds(pid) for name, pid in pids.items()}
        started = time.monotonic()
        ticks = probe.count(window_s)
        elapsed = time.monotonic() - started
        gone = [name for name, pid in pids.items() if not Path(f'/proc/{pid}').exists()]
        if gone:
            raise RuntimeError(f'{tag}: {", ".join(gone)} exited during the window (see {logs})')
        tick_hz = ticks / elapsed
        figures = {}
        for name, pid in pids.items():
            cpu_s = cpu_seconds(pid) - begin[name]
            figures[name] = {'rss_mb': rss_mb(pid), 'cores': cpu_s / elapsed,
                             'cpu_per_tick_us': cpu_s / max(ticks, 1) * 1e6,
                             'cores_at_rate': cpu_s / max(ticks, 1) * RATE_HZ,
                             'ticks_hz': tick_hz}
    finally:
        probe.close()
        bare.send_signal(signal.SIGINT)
        launch.send_signal(signal.SIGTERM)
        try:
            launch.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.communicate()
        try:
            bare.wait(timeout=10)
        except subprocess.TimeoutExpired:
            bare.kill()
            bare.wait()
    return figures


def simulated_graph(env: dict[str, str], work: Path, *, console: bool, warmup_s: float,
                    window_s: float, composed: bool = False) -> dict[str, dict[str, float]]:
    overlay = {
        '/**': {'ros__parameters': {'use_sim_time': False}},
        '/**/sim': {'ros__parameters': {'mode': 'realtime', 'step_s': 0.005,
                                        'max_duration_s': 0.0}},
        '/**/controller': {'ros__parameters': {'trigger': 'measurements', 'rate_hz': 200.0}},
        '/**/recorder': {'ros__parameters': {'output': str(work / f'bag_{time.time_ns()}')}},
    }
    nodes = ['gastro_bags:recorder', 'gastro_sim:sim', 'gastro_sequencer:sequencer',
             'gastro_control:controller']
    if console and not composed:
        nodes.append('gastro_console:console')
        overlay['/**/console'] = {'ros__parameters': {'port': 0}}
    return measure_graph(nodes, [yaml.safe_load((ROOT / 'config' / 'sim_graph.yaml').read_text()),
                                 overlay], env, work, tag='one' if composed else 'sim',
                         warmup_s=warmup_s, window_s=window_s, ready='recorder',
                         composed=composed)


def fake_rig_graph(env: dict[str, str], work: Path, *, warmup_s: float, window_s: float
                   ) -> dict[str, dict[str, float]]:
    overlay = {
        '/**/sensors': {'ros__parameters': {'bus': 'fake:'}},
        '/**/actuation': {'ros__parameters': {'bus': 'fake:'}},
    }
    nodes = ['gastro_actuation:actuation', 'gastro_sensors:sensors',
             'gastro_sequencer:sequencer', 'gastro_control:controller']
    graph = yaml.safe_load((ROOT / 'config' / 'rig_graph.yaml').read_text())
    del graph['/**/recorder']  # not in this graph: the parameter check refuses a section for it
    return measure_graph(nodes, [graph, overlay], env, work, tag='rig', warmup_s=warmup_s,
                         window_s=window_s, ready=None)


def table(title: str, figures: dict[str, dict[str, float]], *, budget: bool) -> list[str]:
    tick_hz = next(iter(figures.values()))['ticks_hz']
    lines = [f'{title}: {tick_hz:.0f} control ticks/s served of {RATE_HZ:g}',
             f'  {"node":<28} {"RSS MB":>7} {"CPU share":>9} {"CPU/tick us":>11} '
             f'{"cores at 200 Hz":>15}']
    for name, values in figures.items():
        lines.append(f'  {name:<28} {values["rss_mb"]:>7.1f} {values["cores"]:>9.3f} '
                     f'{values["cpu_per_tick_us"]:>11.0f} {values["cores_at_rate"]:>15.3f}')
    if budget:
        held = [name for name in figures if name in BUDGET_NODES or name.startswith('one ')]
        rss = sum(figures[name]['rss_mb'] for name in held)
        cores = sum(figures[name]['cores_at_rate'] for name in held)
        bare = figures['bare rclpy node (reference)']
        lines.append(f'  {"the four (budget nodes)":<28} {rss:>7.1f} {"":>9} {"":>11} '
                     f'{cores:>15.3f}')
        verdict = 'within' if rss <= BUDGET_RSS_MB and cores <= BUDGET_CORES else 'OVER'
        lines.append(f'  budget {BUDGET_RSS_MB:g} MB / {BUDGET_CORES:g} core for '
                     f'{" + ".join(BUDGET_NODES)}: ratio {rss / BUDGET_RSS_MB:.2f} / '
                     f'{cores / BUDGET_CORES:.2f} ({verdict}); memory = '
                     f'{rss / bare["rss_mb"]:.1f} bare rclpy nodes')
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--warmup', type=float, default=5.0, metavar='S',
                        help='after the first command (s)')
    parser.add_argument('--window', type=float, default=20.0, metavar='S')
    parser.add_argument('--console', action='store_true', help='add the console to the graph')
    parser.add_argument('--no-rig', action='store_true',
                        help='skip the fake-bus graph (sensors, actuation)')
    parser.add_argument('--json', type=Path, default=None)
    parser.add_argument('--work', type=Path, default=None,
                        help='keep the logs here (default: a temporary directory)')
    options = parser.parse_args(argv)
    results = {}
    with tempfile.TemporaryDirectory(prefix='gastro-footprint-') as tmp:
        if options.work is not None:
            options.work.mkdir(parents=True, exist_ok=True)
            tmp = str(options.work)
        load = os.getloadavg()[0]
        results['simulated'] = simulated_graph(
            isolated_ros_env(domains=graph_domains()), Path(tmp), console=options.console,
            warmup_s=options.warmup, window_s=options.window)
        lines = table(f'simulated graph, real time, 200 Hz, each node its own process (load '
                      f'average {load:.1f} on {os.cpu_count()} cores)', results['simulated'],
                      budget=True)
        load = os.getloadavg()[0]
        results['one_process'] = simulated_graph(
            isolated_ros_env(domains=graph_domains()), Path(tmp), console=False,
            warmup_s=options.warmup, window_s=options.window, composed=True)
        lines += table(f'the same nodes in one process (gastro_sim graph; load average '
                       f'{load:.1f})', results['one_process'], budget=True)
        if not options.no_rig:
            load = os.getloadavg()[0]
            results['fake_rig'] = fake_rig_graph(
                isolated_ros_env(domains=graph_domains()), Path(tmp), warmup_s=options.warmup,
                window_s=options.window)
            lines += table(f'rig nodes on the fake I2C buses, 200 Hz (load average {load:.1f})',
                           results['fake_rig'], budget=False)
    print('\n'.join(lines), flush=True)
    if options.json:
        options.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
