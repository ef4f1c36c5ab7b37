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
  the asked rate may not be reached; the achieved one is printed);
* where the lost ones went: sequence gaps beyond the middleware's message-lost events were
  pushed out of the recorder's queue (it fell behind), message-lost events never reached it
  (shared-memory transport full);
* the recorder's CPU seconds and resident memory.

Every participant (this process's and the recorder) runs with ``config/fastdds_recording.xml``
(bigger shared-memory segments and ports); then, unless ``--transports`` says otherwise, 0 and
20k msg/s again with Fast DDS's default transports, for comparison.

Reference: 0 lost at 20k msg/s of extra load (the issue's goal); the loss-free rate is the
highest run with 0 lost.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import rclpy
import yaml
from rclpy.context import Context
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_msgs.msg import UInt32
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from gastro_ros.qos import COMMAND_QOS, REFERENCE_QOS, SENSOR_QOS, STATE_QOS
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

CHANNELS = ('pa1', 'pa2', 'ma1', 'ma2', 'ta1', 'ta2', 'ta3')
LOAD_TOPICS = 10
GRAPH_HZ = 200.0


def _cpu_and_memory(pid: int) -> tuple[float, float]:
    """CPU seconds (user + system) the process has used so far and its resident memory (MB)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    ticks = os.sysconf('SC_CLK_TCK')
    cpu_s = (int(fields[11]) + int(fields[12])) / ticks
    rss_kb = next(int(line.split()[1]) for line in
                  Path(f'/proc/{pid}/status').read_text().splitlines()
                  if line.startswith('VmRSS:'))
    return cpu_s, rss_kb / 1024


def run_once(extra_per_s: float, duration_s: float, work: Path, env: dict[str, str]) -> dict:
    bag = Path(tempfile.mkdtemp(prefix=f'bag_{int(extra_per_s)}_', dir=work)) / 'bag'
    recorder = NodeProcess('gastro_bags', 'recorder', '--ros-args', '-r', '__ns:=/gastro',
                           '-p', f'output:={bag}', env=env,
                           log_path=bag.parent / 'recorder.log')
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
    # published as CDR bytes serialized once: the bench's own CPU goes to publishing, so that
    # the asked load is reached on a loaded machine (the recorder gets bytes either way)
    range_msg = serialize_message(Range(range=0.006))
    pressure_msg = serialize_message(FluidPressure(fluid_pressure=1000.0))
    load_msg = serialize_message(UInt32(data=7))
    state_msg = JointState(name=list(CHANNELS), position=[0.006] * 7, velocity=[0.0] * 7,
                           effort=[0.0] * 7)
    reference_msg = JointTrajectory(joint_names=list(CHANNELS), points=[JointTrajectoryPoint(
        positions=[0.006] * 7, velocities=[0.0] * 7, accelerations=[0.0] * 7)] * 21)
    recorder.start()
    try:
        # matched both ways: this side sees the recorder's readers, and the recorder has seen
        # each writer (it subscribes the graph's topics before they are published)
        subscribed = wait_for(lambda: all(p.get_subscription_count() > 0
                                          for p in publishers.values()) and
                              all(f'recording {name} ' in recorder.output()
                                  for name in publishers), timeout_s=60.0)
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
                publishers[topic].publish(load_msg)
                published[topic] += 1
                load_sent += 1
        elapsed = time.monotonic() - start
        time.sleep(1.0)
        cpu_s, rss_mb = _cpu_and_memory(recorder.process.pid)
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
            'recorder_exit': code, 'seconds': elapsed, 'recorder_cpu_s': cpu_s,
            'recorder_rss_mb': rss_mb,
            'lost_by_topic': {name: count - recorded.get(name, 0)
                              for name, count in published.items()
                              if count != recorded.get(name, 0)},
            'sequence_gaps': counted.get('sequence_gaps'),
            'lost_events': counted.get('lost_events')}


PROFILE = Path(__file__).resolve().parents[1] / 'config' / 'fastdds_recording.xml'
PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'


def run_rates(rates: list[float], duration_s: float, env: dict[str, str], label: str) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory(prefix='gastro-recorder-bench-') as tmp:
        for rate in rates:
            row = run_once(rate, duration_s, Path(tmp), env)
            rows.append(row)
            share = row['lost'] / row['published'] if row['published'] else 0.0
            print(f'[{label}] extra load {row["extra_asked_per_s"]:>6.0f} msg/s (achieved '
                  f'{row["extra_achieved_per_s"]:>6.0f}) + 200 Hz graph, {row["seconds"]:.1f} s: '
                  f'published {row["published"]}, recorded {row["recorded"]}, lost '
                  f'{row["lost"]} ({share:.2%}; reference 0), recorder counted '
                  f'{row["counted_lost"]} lost (exit {row["recorder_exit"]})', flush=True)
            per_message_us = row['recorder_cpu_s'] / max(row['recorded'], 1) * 1e6
            print(f'  recorder CPU {row["recorder_cpu_s"]:.1f} s in all ({per_message_us:.0f} us '
                  f'per recorded message, start-up included), {row["recorder_rss_mb"]:.0f} MB '
                  f'resident; lost in the queue (sequence gaps beyond message-lost events) '
                  f'{row["sequence_gaps"] - row["lost_events"]}, lost in the middleware '
                  f'(message-lost events) {row["lost_events"]}', flush=True)
            if row['lost_by_topic']:
                print(f'  lost per topic: {row["lost_by_topic"]}', flush=True)
    loss_free = [row['extra_achieved_per_s'] for row in rows if row['lost'] == 0]
    best = max(loss_free) if loss_free else 0.0
    print(f'[{label}] loss-free extra load: {best:.0f} msg/s achieved (reference 20000 msg/s: '
          f'ratio {best / 20000:.2f}); load average {os.getloadavg()[0]:.1f} on '
          f'{os.cpu_count()} cores', flush=True)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rates', default='0,5000,10000,20000',
                        help='extra loads in msg/s, comma-separated')
    parser.add_argument('--duration', type=float, default=8.0, help='seconds per run')
    parser.add_argument('--transports', choices=('both', 'recording', 'default'),
                        default='both',
                        help="'recording': every participant with config/fastdds_recording.xml; "
                             "'default': Fast DDS's default transports; 'both': the rates with "
                             'the profile, then 0 and 20k msg/s without it (another process: '
                             'Fast DDS reads its profile once per process)')
    options = parser.parse_args(argv)
    rates = [float(part) for part in options.rates.split(',') if part.strip()]
    env = dict(os.environ) if 'ROS_DOMAIN_ID' in os.environ else isolated_ros_env(
        domains=(102, 215))
    if options.transports == 'default':
        env.pop(PROFILE_VARIABLE, None)
        os.environ.pop(PROFILE_VARIABLE, None)
        rows = run_rates(rates, options.duration, env, 'default transports')
        return 0 if all(row['recorder_exit'] == 0 for row in rows) else 1
    # before this process's first participant: the load publisher uses the profile too
    os.environ[PROFILE_VARIABLE] = env[PROFILE_VARIABLE] = str(PROFILE)
    rows = run_rates(rates, options.duration, env, 'recording profile')
    code = 0 if all(row['recorder_exit'] == 0 for row in rows) else 1
    if options.transports == 'both':
        comparison = subprocess.run(
            [sys.executable, __file__, '--transports', 'default', '--rates', '0,20000',
             '--duration', str(options.duration)],
            env={key: value for key, value in env.items() if key != PROFILE_VARIABLE},
            check=False)
        code = code or comparison.returncode
    return code


if __name__ == '__main__':
    sys.exit(main())
