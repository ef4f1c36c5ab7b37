#!/usr/bin/env python3
"""Closed-loop latency through the real graph on wall time, at several control rates.

For each rate: the simulator in ``realtime`` mode (wall clock, like the rig, one measurement set
per step) at step 1/rate, the sequencer, and the controller with ``trigger:=measurements`` (it
answers each measurement set as it arrives, as it would answer a sensor sweep) run as separate
processes. A probe node here stands in for the actuation node: it subscribes to every command
(and, for the
list of ticks, to the first channel's displacement; the sim stamps a set alike), raw, and reads
for each sample the middleware's own receive time (``received_timestamp`` of the message info,
system clock), so the probe's Python work is not part of the figure. For every command

    latency = (middleware receive time of the command at the probe) - (stamp of the measurement
              it answers)

which covers the measurement leaving the sim, sim -> controller transport, the controller's work,
and controller -> probe transport (the same one hop the rig's actuation node sees).
A measurement set that no command answers is a missed tick.

Four graphs per rate, in the same run (``--variants``): ``processes`` (each node its own
process, scripts/launch.sh), ``one`` (``ros2 run gastro_sim graph``: the same node classes
composed in one process, gastro_sim.graph_node, on one events executor and thread),
``one-per-node`` (the same with an executor and a thread per node), and the reference ``echo``:
the sim with a plain rclpy node in place of the controller, default executor, one callback per
displacement that publishes that channel's two commands stamped with it (no control law, no
checks): the floor of a Python node's message path on this machine, at this load.

Prints one line per rate and graph and writes JSON (``--json``).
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
from pathlib import Path

import numpy as np
import rclpy
import yaml
from sensor_msgs.msg import FluidPressure, Range

from gastro_description.rig import load_rig
from gastro_ros.bursts import wait_for_messages
from gastro_ros.cdr import header_stamp_ns
from gastro_ros.qos import COMMAND_QOS, SENSOR_QOS
from gastro_ros.topics import displacement_topic, pressure_cmd_topic, vacuum_cmd_topic
from gastro_testing.processes import default_signals, isolated_ros_env, test_domains

ROOT = Path(__file__).resolve().parent.parent
GOAL_P99_MS = 2.0
LABELS = {'processes': 'processes', 'one': 'one process (graph)',
          'one-per-node': 'one process, executor per node',
          'echo': 'reference: plain echo node'}


def graph_domains() -> tuple[int, int]:
    """``GASTRO_TEST_DOMAINS`` when set (a session's own range), else the benchmarks' 102..215."""
    return test_domains() if os.environ.get('GASTRO_TEST_DOMAINS') else (102, 215)


VARIANTS = ('processes', 'one', 'one-per-node', 'echo')


def echo_node() -> int:
    """The reference: a plain rclpy node answering each displacement with its two commands."""
    from rclpy.executors import ExternalShutdownException

    rclpy.init()
    node = rclpy.create_node('controller', namespace='/gastro')
    for channel in load_rig().channel_names:
        pressure = node.create_publisher(FluidPressure, pressure_cmd_topic(channel), COMMAND_QOS)
        vacuum = node.create_publisher(FluidPressure, vacuum_cmd_topic(channel), COMMAND_QOS)

        def answer(message: Range, pressure=pressure, vacuum=vacuum) -> None:
            command = FluidPressure()
            command.header.stamp = message.header.stamp
            pressure.publish(command)
            vacuum.publish(command)
        node.create_subscription(Range, displacement_topic(channel), answer, SENSOR_QOS)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    rclpy.try_shutdown()
    return 0


def measure(rate_hz: float, duration_s: float, env: dict[str, str], work: Path, *,
            variant: str = 'processes') -> dict:
    """Run the graph at one rate and return its latency figures."""
    overlay = {
        '/**': {'ros__parameters': {'use_sim_time': False}},
        '/**/sim': {'ros__parameters': {'mode': 'realtime', 'step_s': 1.0 / rate_hz}},
        '/**/controller': {'ros__parameters': {'trigger': 'measurements',
                                               'rate_hz': rate_hz}},
        '/**/sequencer': {'ros__parameters': {'preset': 'paper'}},
    }
    params = work / f'bench_{rate_hz:g}_{variant}.yaml'
    params.write_text(yaml.safe_dump(overlay))
    logs = work / f'logs_{rate_hz:g}_{variant}'
    logs.mkdir(parents=True, exist_ok=True)
    if variant in ('one', 'one-per-node'):
        threads = ['--executor-threads', 'per-node'] if variant == 'one-per-node' else []
        command = ['ros2', 'run', 'gastro_sim', 'graph', '--nodes', 'sim,sequencer,controller',
                   *threads, '--ros-args', '-r', '__ns:=/gastro', '--params-file', str(params)]
    else:
        nodes = ['gastro_sim:sim', 'gastro_sequencer:sequencer']
        if variant == 'processes':
            nodes.append('gastro_control:controller')
        else:
            del overlay['/**/controller']
            params.write_text(yaml.safe_dump(overlay))
        command = [str(ROOT / 'scripts' / 'launch.sh'), '--params', str(params), '--log-dir',
                   str(logs), '--', *nodes]
    graph = subprocess.Popen(
        command, env=env, stdout=open(logs / 'graph.log', 'wb'), stderr=subprocess.STDOUT,
        start_new_session=True, preexec_fn=default_signals)
    echo = (subprocess.Popen([sys.executable, __file__, '--echo-node'], env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT,
                             start_new_session=True, preexec_fn=default_signals)
            if variant == 'echo' else None)
    rig = load_rig()
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('latency_probe', namespace='/gastro', context=context)
    clock = node.get_clock()
    measured_stamps: set[tuple[str, int]] = set()
    answered: dict[tuple[str, int], float] = {}
    # Never spun by an executor: the loop below waits on these subscriptions alone and takes
    # each sample with its message info.
    subscriptions = []
    first = rig.channel_names[0]
    subscriptions.append((first, False, node.create_subscription(
        Range, displacement_topic(first), _unused, SENSOR_QOS, raw=True)))
    for channel in rig.channel_names:
        for topic in (pressure_cmd_topic(channel), vacuum_cmd_topic(channel)):
            subscriptions.append((channel, True, node.create_subscription(
                FluidPressure, topic, _unused, COMMAND_QOS, raw=True)))

    def take_all(recording: bool) -> None:
        for channel, is_command, subscription in subscriptions:
            while True:
                with subscription.handle:
                    taken = subscription.handle.take_message(subscription.msg_type, True)
                if taken is None:
                    break
                if not recording:
                    continue
                data, info = taken
                key = (channel, header_stamp_ns(data))
                if not is_command:
                    measured_stamps.update((name, key[1]) for name in rig.channel_names)
                elif key not in answered:  # the first of the pair (pressure/vacuum) answers it
                    answered[key] = (info['received_timestamp'] - key[1]) * 1e-9

    def wait(timeout_s: float) -> None:
        wait_for_messages(context, [subscription for _, _, subscription in subscriptions],
                          int(timeout_s * 1e9))

    try:
        # warm-up: until commands flow (discovery, first reference), then measure
        # a bound on start-up (imports, discovery, the first reference): minutes under load
        warm_until = clock.now().nanoseconds + int(180e9)
        while not answered and clock.now().nanoseconds < warm_until:
            wait(0.05)
            take_all(True)
        if not answered:
            raise RuntimeError(f'no command within 180 s at {rate_hz:g} Hz (see {work})')
        measured_stamps.clear()
        answered.clear()
        end = clock.now().nanoseconds + int(duration_s * 1e9)
        while clock.now().nanoseconds < end:
            wait(0.01)
            take_all(True)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        for process in (graph, echo):
            if process is None:
                continue
            process.send_signal(signal.SIGINT if process is echo else signal.SIGTERM)
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        # the nodes run in their own process groups: make sure none outlives this graph (by
        # the ids launch.sh printed, and only while that id still runs this graph's command)
        for pid in map(int, re.findall(r', pid (\d+),', (logs / 'graph.log').read_text())):
            try:
                if str(params) in Path(f'/proc/{pid}/cmdline').read_text(errors='replace'):
                    os.killpg(pid, signal.SIGKILL)
            except (OSError, ProcessLookupError):
                pass
    # the last few sets may still be in flight when the window closes
    tail_ns = int(3e9 / rate_hz)
    last = max(stamp for _, stamp in measured_stamps)
    expected = {key for key in measured_stamps if key[1] < last - tail_ns}
    missed = len(expected - set(answered))
    latencies_ms = np.array(list(answered.values())) * 1e3
    sets = len({stamp for _, stamp in expected})
    return {
        'variant': variant, 'load': round(os.getloadavg()[0], 1),
        'rate_hz': rate_hz, 'duration_s': duration_s, 'measurement_sets': sets,
        'commands': int(latencies_ms.size), 'missed_ticks': missed,
        'missed_fraction': missed / max(len(expected), 1),
        'latency_p50_ms': float(np.percentile(latencies_ms, 50)),
        'latency_p99_ms': float(np.percentile(latencies_ms, 99)),
        'latency_max_ms': float(latencies_ms.max()),
        'goal_p99_ms': GOAL_P99_MS,
    }


def _unused(message: object) -> None:
    """Callback of the probe's subscriptions, which no executor runs."""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rates', type=float, nargs='+', default=[100.0, 200.0, 500.0])
    parser.add_argument('--duration', type=float, default=15.0, metavar='S')
    parser.add_argument('--json', type=Path, default=None)
    parser.add_argument('--variants', default=','.join(VARIANTS),
                        help=f'which graphs, of {",".join(VARIANTS)} (default all)')
    parser.add_argument('--echo-node', action='store_true', help=argparse.SUPPRESS)
    options = parser.parse_args(argv)
    if options.echo_node:
        return echo_node()
    variants = [name.strip() for name in options.variants.split(',') if name.strip()]
    results = []
    with tempfile.TemporaryDirectory(prefix='gastro-bench-') as tmp:
        for rate in options.rates:
            for variant in variants:
                # a domain of its own per graph: nothing of the previous one can be heard; the
                # probe (this process) joins it too
                env = isolated_ros_env(domains=graph_domains())
                os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID',
                                                       'ROS_AUTOMATIC_DISCOVERY_RANGE')})
                figures = measure(rate, options.duration, env, Path(tmp), variant=variant)
                results.append(figures)
                print(f'closed loop {rate:5.0f} Hz, {LABELS[variant]:<26}: latency p50 '
                      f'{figures["latency_p50_ms"]:.2f} ms, p99 {figures["latency_p99_ms"]:.2f} '
                      f'ms (goal {GOAL_P99_MS:g} ms: ratio '
                      f'{figures["latency_p99_ms"] / GOAL_P99_MS:.2f}), max '
                      f'{figures["latency_max_ms"]:.2f} ms, missed '
                      f'{figures["missed_fraction"] * 100:.2f} % ({figures["missed_ticks"]}'
                      f'/{figures["measurement_sets"] * 7} channel-sets, goal < 0.1 %); load '
                      f'{figures["load"]}', flush=True)
    if options.json:
        options.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
