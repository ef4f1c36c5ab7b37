#!/usr/bin/env python3
"""Recorder under load: what it loses beside a 200 Hz graph, counted two independent ways.

One run per extra load (msg/s, default 0, 5k, 10k, 20k): the installed ``recorder`` (its own
process, as a user starts it) records a 200 Hz graph's topics (7 displacements, best effort; 14
commands and the control state, reliable; the reference at 20 Hz) published by this process,
plus the extra load on 10 topics (std_msgs/UInt32, best effort, like a sensor stream). The
publishers start once the recorder has subscribed to every topic and stop 1 s before it is
stopped with SIGINT. Figures per run:

* published: what this process published (the reference);
* recorded: what the bag's metadata.yaml counts per topic (the bag read back);
* lost = published - recorded (the truth) beside the recorder's own count
  (``gastro.lost_messages``: sequence gaps + message-lost events);
* the extra load actually achieved (Python publishes ~30-50 us per message: on a loaded machine
  the asked rate may not be reached; the achieved one is printed).

Reference: 0 lost at 20k msg/s of extra load (the issue's goal); the loss-free rate is the
highest run with 0 lost.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import tempfile
import time
from pathlib import Path

import rclpy
import yaml
from rclpy.context import Context
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_msgs.msg import UInt32
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from gastro_ros.qos import COMMAND_QOS, REFERENCE_QOS, SENSOR_QOS, STATE_QOS
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

CHANNELS = ('pa1', 'pa2', 'ma1', 'ma2', 'ta1', 'ta2', 'ta3')
LOAD_TOPICS = 10
GRAPH_HZ = 200.0


def run_once(extra_per_s: float, duration_s: float, work: Path, env: dict[str, str]) -> dict:
    bag = work / f'bag_{int(extra_per_s)}'
    recorder = NodeProcess('gastro_bags', 'recorder', '--ros-args', '-r', '__ns:=/gastro',
                           '-p', f'output:={bag}', env=env,
                           log_path=work / f'rec_{int(extra_per_s)}.log')
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('load', namespace='/gastro', context=context)
    publishers = {}
    for name in CHANNELS:
        publishers[f'/gastro/{name}/displacement'] = node.create_publisher(
            Range, f'{name}/displacement', SENSOR_QOS)
        publishers[f'/gastro/{name}/pressure_cmd'] = node.create_publisher(
            FluidPressure, f'{name}/pressure_cmd', COMMAND_QOS)
        publishers[f'/gastro/{name}/vacuum_cmd'] = node.create_publisher(
            FluidPressure, f'{name}/vacuum_cmd', COMMAND_QOS)
    publishers['/gastro/control/state'] = node.create_publisher(
        JointState, 'control/state', STATE_QOS)
    publishers['/gastro/reference'] = node.create_publisher(
        JointTrajectory, 'reference', REFERENCE_QOS)
    load_qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
    load_names = [f'/gastro/load/t{k}' for k in range(LOAD_TOPICS)] if extra_per_s > 0 else []
    for name in load_names:
        publishers[name] = node.create_publisher(UInt32, name.removeprefix('/gastro/'), load_qos)
    published = {name: 0 for name in publishers}
    range_msg = Range(range=0.006)
    pressure_msg = FluidPressure(fluid_pressure=1000.0)
    state_msg = JointState(name=list(CHANNELS), position=[0.006] * 7, velocity=[0.0] * 7,
                           effort=[0.0] * 7)
    reference_msg = JointTrajectory(joint_names=list(CHANNELS), points=[JointTrajectoryPoint(
        positions=[0.006] * 7, velocities=[0.0] * 7, accelerations=[0.0] * 7)] * 21)
    recorder.start()
    try:
        subscribed = wait_for(lambda: all(p.get_subscription_count() > 0
                                          for p in publishers.values()), timeout_s=60.0)
        if not subscribed:
            raise RuntimeError('the recorder did not subscribe to every topic:\n'
                               + recorder.output()[-2000:])
        time.sleep(1.0)  # every subscription matched both ways
        start = time.monotonic()
        ticks = 0
        load_sent = 0
        while (now := time.monotonic()) - start < duration_s:
            due_ticks = int((now - start) * GRAPH_HZ)
            while ticks < due_ticks:
                ticks += 1
                for name in CHANNELS:
                    for suffix, message in (('displacement', range_msg),
                                            ('pressure_cmd', pressure_msg),
                                            ('vacuum_cmd', pressure_msg)):
                        topic = f'/gastro/{name}/{suffix}'
                        publishers[topic].publish(message)
                        published[topic] += 1
                publishers['/gastro/control/state'].publish(state_msg)
                published['/gastro/control/state'] += 1
                if ticks % 10 == 0:
                    publishers['/gastro/reference'].publish(reference_msg)
                    published['/gastro/reference'] += 1
            due_load = int((now - start) * extra_per_s)
            while load_sent < due_load and time.monotonic() - now < 0.002:
                topic = load_names[load_sent % LOAD_TOPICS]
                publishers[topic].publish(UInt32(data=published[topic]))
                published[topic] += 1
                load_sent += 1
        elapsed = time.monotonic() - start
        time.sleep(1.0)
    finally:
        code = recorder.stop(signal.SIGINT)
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    recorded = {t['topic_metadata']['name']: t['message_count']
                for t in info['topics_with_message_count']}
    counted = json.loads(info['custom_data'].get('gastro.lost_messages', '{"total": 0}'))
    total_published = sum(published.values())
    total_recorded = sum(recorded.get(name, 0) for name in published)
    return {'extra_asked_per_s': extra_per_s, 'extra_achieved_per_s': load_sent / elapsed,
            'published': total_published, 'recorded': total_recorded,
            'lost': total_published - total_recorded, 'counted_lost': counted['total'],
            'recorder_exit': code, 'seconds': elapsed}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rates', default='0,5000,10000,20000',
                        help='extra loads in msg/s, comma-separated')
    parser.add_argument('--duration', type=float, default=8.0, help='seconds per run')
    options = parser.parse_args(argv)
    env = dict(os.environ) if 'ROS_DOMAIN_ID' in os.environ else isolated_ros_env(
        domains=(102, 215))
    rows = []
    with tempfile.TemporaryDirectory(prefix='gastro-recorder-bench-') as tmp:
        for rate in [float(part) for part in options.rates.split(',') if part.strip()]:
            row = run_once(rate, options.duration, Path(tmp), env)
            rows.append(row)
            share = row['lost'] / row['published'] if row['published'] else 0.0
            print(f'extra load {row["extra_asked_per_s"]:>6.0f} msg/s (achieved '
                  f'{row["extra_achieved_per_s"]:>6.0f}) + 200 Hz graph, {row["seconds"]:.1f} s: '
                  f'published {row["published"]}, recorded {row["recorded"]}, lost '
                  f'{row["lost"]} ({share:.2%}; reference 0), recorder counted '
                  f'{row["counted_lost"]} lost (exit {row["recorder_exit"]})', flush=True)
    loss_free = [row['extra_achieved_per_s'] for row in rows if row['lost'] == 0]
    best = max(loss_free) if loss_free else 0.0
    print(f'loss-free extra load: {best:.0f} msg/s achieved (reference 20000 msg/s: '
          f'ratio {best / 20000:.2f}); load average {os.getloadavg()[0]:.1f} on '
          f'{os.cpu_count()} cores')
    return 0 if all(row['recorder_exit'] == 0 for row in rows) else 1


if __name__ == '__main__':
    sys.exit(main())
