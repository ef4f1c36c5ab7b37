#!/usr/bin/env python3
"""A node's executor cost: rclpy's SingleThreadedExecutor against its EventsExecutor.

One process, one node shaped like a gastro node at 200 Hz: a timer on the node clock publishes
one message on each of 7 topics (a sensor sweep), 7 subscriptions take them (one callback per
message), and the node carries what every gastro node carries beside them (a diagnostics
publisher, a parameter service, a second timer at 1 Hz). Each executor spins the same node for
``--seconds`` of wall time, in a process of its own (a fresh rclpy), spun as gastro spins it
(gastro_ros.spin.spin_executor). The figure is the process's CPU per tick (user + system, so
the middleware's own threads are in it), which a loaded machine stretches less than wall time;
the ratio is events / single-threaded. Prints one line per executor; ``--json`` writes them.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

from gastro_testing.processes import isolated_ros_env, test_domains

RATE_HZ = 200.0
CHANNELS = 7


def graph_domains() -> tuple[int, int]:
    return test_domains() if os.environ.get('GASTRO_TEST_DOMAINS') else (102, 215)


def one_executor(choice: str, seconds: float) -> dict[str, float]:
    """Spin the node under ``choice`` for ``seconds``; this process's CPU per tick."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import Range

    from gastro_ros.qos import SENSOR_QOS
    from gastro_ros.spin import make_executor, spin_executor

    rclpy.init()
    node = rclpy.create_node('executor_bench')
    publishers = [node.create_publisher(Range, f'ch{index}/displacement', SENSOR_QOS)
                  for index in range(CHANNELS)]
    received = [0]
    ticks = [0]

    def on_message(message: Range) -> None:
        received[0] += 1

    for index in range(CHANNELS):
        node.create_subscription(Range, f'ch{index}/displacement', on_message, SENSOR_QOS)
    diagnostics = node.create_publisher(DiagnosticArray, '/diagnostics', 10)
    message = Range()

    def on_tick() -> None:
        ticks[0] += 1
        message.header.stamp = node.get_clock().now().to_msg()
        for publisher in publishers:
            publisher.publish(message)
    node.create_timer(1.0 / RATE_HZ, on_tick)
    node.create_timer(1.0, lambda: diagnostics.publish(DiagnosticArray()))
    executor, line = make_executor([node], choice=choice)
    threading.Timer(seconds, rclpy.try_shutdown).start()
    begin_cpu, begin_wall = time.process_time(), time.monotonic()
    try:
        spin_executor(executor)
    except Exception:  # noqa: BLE001 - the shutdown that ends the window
        if rclpy.ok():
            raise
    cpu_s, wall_s = time.process_time() - begin_cpu, time.monotonic() - begin_wall
    executor.shutdown()
    return {'executor': line, 'choice': choice, 'ticks': ticks[0], 'received': received[0],
            'wall_s': wall_s, 'cpu_s': cpu_s, 'cpu_us_per_tick': cpu_s / max(ticks[0], 1) * 1e6,
            'ticks_per_s': ticks[0] / wall_s}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--json', type=Path, default=None)
    parser.add_argument('--one', choices=('single', 'events'), help=argparse.SUPPRESS)
    options = parser.parse_args(argv)
    if options.one:
        print(json.dumps(one_executor(options.one, options.seconds)))
        return 0
    results = []
    for choice in ('single', 'events'):
        load = os.getloadavg()[0]
        out = subprocess.run([sys.executable, __file__, '--one', choice, '--seconds',
                              str(options.seconds)], env=isolated_ros_env(domains=graph_domains()),
                             capture_output=True, text=True, check=True, timeout=600)
        figures = json.loads(out.stdout.strip().splitlines()[-1])
        figures['load'] = round(load, 1)
        results.append(figures)
    single = results[0]['cpu_us_per_tick']
    for figures in results:
        name = 'EventsExecutor' if figures['choice'] == 'events' else 'SingleThreadedExecutor'
        print(f'node at {RATE_HZ:g} Hz, {CHANNELS} topics, {name:<22}: '
              f'{figures["cpu_us_per_tick"]:.0f} us CPU per tick (reference single-threaded '
              f'{single:.0f} us: ratio {figures["cpu_us_per_tick"] / single:.2f}); '
              f'{figures["ticks_per_s"]:.0f} ticks/s served, {figures["received"]} of '
              f'{figures["ticks"] * CHANNELS} messages taken; load {figures["load"]}',
              flush=True)
    if options.json:
        options.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
