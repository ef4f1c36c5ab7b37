#!/usr/bin/env python3
"""`make bench`: every benchmark of the project in one run -> bench/results.md and .json.

Each benchmark prints its figures beside their references (as ratios); this collects them, in
one run on one machine, with the machine's load beside them (the machines are shared: read the
ratios, not the absolute times). Figures:

* footprint: each node's RSS and CPU in the realtime graph at 200 Hz beside the budget, and the
  rig's nodes on the fake buses - scripts/bench_footprint.py
* closed loop through the real graph on wall time at 100, 200 and 500 Hz: measurement-to-command
  latency p50/p99/max and missed ticks (goal: 200 Hz with p99 under 2 ms), the nodes as
  processes, in one process, and a plain rclpy echo node as reference - scripts/bench_latency.py
* a node's executor cost: CPU per 200 Hz tick of a 7-topic node under rclpy's
  SingleThreadedExecutor and under its EventsExecutor (what gastro_ros.spin picks where it is
  right) - scripts/bench_executor.py
* controller cost per tick for all seven channels, and a naive DRE reference - gastro_control
* CPU per batch step of the controller core (each law, 7 and 448 channels) and of the
  sequencer's sample, beside the 50 us budget of a whole step at 100x real time -
  gastro_control/bench/tick_rate.py
* the simulator's real-time factor: batch (in-process); graph lockstep (the make demo runs) as
  processes and in one process (one events executor, one per node, single-threaded), beside
  the 5x goal, with the CPU per step - scripts/bench_lockstep.py
* the same batch run and ensemble of 64 beside the old code's, measured in the same run (a
  checkout of the reference commit built beside this one, run alternately) -
  scripts/bench_against.py
* a 64-run sweep (10 s simulated each) on the local process pool and on a dask LocalCluster:
  simulated seconds per wall second beside real time - gastro_sim/bench/sweep_rate.py
* analysis throughput on a 10-minute 200 Hz bag beside rosbags' raw read - gastro_bags
* the recorder's loss beside a 200 Hz graph with 0-20k msg/s of extra load, counted by the
  publisher and by the recorder itself, and its loss-free rate - gastro_bags
* sensor sweep time vs bus time and sample period - gastro_sensors; actuation tick cost -
  gastro_actuation; reference tick cost - gastro_sequencer
* the health checks' false alarms per channel-day over 24 simulated hours of the envelope
  beside each fault's detection time, and 10 minutes of the realtime graph under CPU load -
  gastro_control (docs/health.md)
* solenoid toggles per second and tracking RMSE without and with the line hysteresis, 0.1 mm
  of sensor noise (goal: at most 1 toggle per second per solenoid) - gastro_actuation
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from gastro_testing.processes import isolated_ros_env, test_domains

ROOT = Path(__file__).resolve().parent.parent
GRAPH_DOMAINS = (102, 215)  # tests use 1..101; GASTRO_TEST_DOMAINS (a session's range) wins

BENCHES = [
    ('Footprint: RSS and CPU of each node in real time at 200 Hz, beside the budget '
     '(sim + sequencer + controller + recorder <= 450 MB, 1 core), and of the rig nodes on the '
     'fake buses',
     [sys.executable, 'scripts/bench_footprint.py', '--console', '--json',
      '{tmp}/footprint.json']),
    ('Closed loop through the graph (latency, missed ticks), processes / one process (one '
     'executor, an executor per node) / the plain echo node',
     [sys.executable, 'scripts/bench_latency.py', '--duration', '10',
      '--json', '{tmp}/latency.json']),
    ('A node\'s executor cost, SingleThreadedExecutor against EventsExecutor (gastro_ros.spin)',
     [sys.executable, 'scripts/bench_executor.py', '--seconds', '10', '--json',
      '{tmp}/executor.json']),
    ('Lockstep real-time factor through the graph (the make demo runs), processes / one '
     'process (one events executor, one per node, single-threaded executors), beside the 5x '
     'goal, with the CPU per step',
     [sys.executable, 'scripts/bench_lockstep.py', '--seconds', '10', '--json',
      '{tmp}/lockstep.json']),
    ('Controller cost per tick (gastro_control)',
     [sys.executable, 'src/gastro_control/bench/bench_controllers.py']),
    ('Controller core and reference sample per batch step, 7 and 448 channels, beside the '
     '50 us step budget (gastro_control)',
     [sys.executable, 'src/gastro_control/bench/tick_rate.py']),
    ('Simulator: plant step, one run (all included) and its parts, ensemble of 64 and its '
     'parts, beside real time and the goals (gastro_sim)',
     [sys.executable, 'src/gastro_sim/bench/step_rate.py', '--seconds', '10']),
    ('Simulator beside the old code, measured in the same run: one batch run and the ensemble '
     'of 64, this tree and a built checkout of the reference commit alternately (gastro_sim, '
     'issue 26)',
     [sys.executable, 'scripts/bench_against.py', '--rounds', '2']),
    ('Sweep of 64 runs, process pool and dask LocalCluster (gastro_sim)',
     [sys.executable, 'src/gastro_sim/bench/sweep_rate.py', '--runs', '64', '--seconds', '10']),
    ('identify on plants drawn from the envelope: the truth inside the stated 95 % intervals '
     '(gastro_sim)',
     [sys.executable, 'src/gastro_sim/bench/identify_envelope.py', '--seeds', '6']),
    ('identify -> tune -> predict -> run on the rig-like plant: predicted against measured '
     'RMSE per segment (gastro_sim)',
     [sys.executable, 'src/gastro_sim/bench/tune_predict.py']),
    ('Analysis throughput (gastro_bags)',
     [sys.executable, 'src/gastro_bags/bench/bench_analysis.py']),
    ('Recorder loss under load (gastro_bags)',
     [sys.executable, 'src/gastro_bags/bench/bench_recorder_loss.py']),
    ('Sensor sweep (gastro_sensors)',
     [sys.executable, 'src/gastro_sensors/bench/bench_sweep.py']),
    ('Actuation tick (gastro_actuation)',
     [sys.executable, 'src/gastro_actuation/bench/bench_actuation.py']),
    ('Safety core per simulated step, 1 and 64 rigs (gastro_actuation)',
     [sys.executable, 'src/gastro_actuation/bench/bench_safety_kernel.py']),
    ('Solenoid chatter: toggles and tracking per law, before and after the line by the '
     "reference's force (gastro_sim)",
     [sys.executable, 'src/gastro_sim/bench/bench_chatter.py']),
    ('Motion check over the envelope: false vents at its corners beside the time to vent a '
     'dead line or a stuck sensor (gastro_actuation, docs/safety.md)',
     [sys.executable, 'src/gastro_sim/bench/motion_check_envelope.py']),
    ('Admittance on each sample preset fed the calibrated contact-force estimate (no force '
     'sensor), beside the goals and the anchor (gastro_sim, docs/contact.md)',
     [sys.executable, 'src/gastro_sim/bench/admittance_contact.py', '--identify',
      '{tmp}/identified_rig.yaml', '--calibrate']),
    ('Admittance on each sample preset, fed a force sensor (batch; the node graph: '
     '`scripts/contact_demo.sh --graph`): contact force and tracking against the same law '
     'alone, beside the goals and the anchor (gastro_sim, docs/contact.md)',
     [sys.executable, 'src/gastro_sim/bench/admittance_contact.py', '--force', 'sensor']),
    ('Reference tick (gastro_sequencer)',
     [sys.executable, 'src/gastro_sequencer/bench/bench_reference.py']),
    ('Health checks: false alarms per channel-day over the envelope (24 simulated hours) beside '
     'the detection time of each injected fault (gastro_control, docs/health.md)',
     [sys.executable, 'src/gastro_sim/bench/health_false_alarms.py', '--hours', '24']),
    ('Health checks: 10 minutes of the realtime simulated graph beside two busy processes, no '
     'false alarm (gastro_control)',
     ['env', 'GASTRO_HEALTH_LOAD_S=600', f'GASTRO_TEST_DOMAINS={GRAPH_DOMAINS[0]}-'
      f'{GRAPH_DOMAINS[1]}', sys.executable, '-m', 'pytest', '-q', '-s', '-p',
      'no:cacheprovider', 'src/gastro_control/test/test_health_realtime_load.py']),
]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'bench')
    options = parser.parse_args(argv)
    options.out.mkdir(parents=True, exist_ok=True)
    env = isolated_ros_env(domains=test_domains() if os.environ.get('GASTRO_TEST_DOMAINS')
                           else GRAPH_DOMAINS)
    started = datetime.datetime.now(datetime.timezone.utc)
    sections: list[dict] = []
    with tempfile.TemporaryDirectory(prefix='gastro-bench-') as tmp:
        for title, command in BENCHES:
            command = [part.format(tmp=tmp) for part in command]
            print(f'bench: {title} ...', flush=True)
            begin = time.monotonic()
            load_before = os.getloadavg()[0]
            result = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True,
                                    check=False, timeout=1800)
            output = (result.stdout + (result.stderr if result.returncode else '')).strip()
            print(output, flush=True)
            sections.append({'title': title, 'command': ' '.join(command),
                             'exit': result.returncode,
                             'seconds': round(time.monotonic() - begin, 1),
                             'load_before': round(load_before, 2), 'output': output})
            for part in command:
                if part.startswith(tmp) and part.endswith('.json') and Path(part).exists():
                    sections[-1]['figures'] = json.loads(Path(part).read_text())

    machine = (f'{platform.node()}: {os.cpu_count()} cores, {platform.machine()}, '
               f'Python {platform.python_version()}')
    report = ['# gastro benchmarks', '',
              f'Measured {started:%Y-%m-%d %H:%M} UTC on {machine} with `make bench` (one run; '
              'each figure beside its reference; the machine may be shared, so the load average '
              'before each benchmark is given).', '']
    for section in sections:
        report += [f'## {section["title"]}', '',
                   f'`{section["command"]}` (exit {section["exit"]}'
                   + (f', {section["seconds"]} s, load {section["load_before"]}'
                      if section['seconds'] is not None else '') + ')', '', '```',
                   section['output'], '```', '']
    (options.out / 'results.md').write_text('\n'.join(report))
    (options.out / 'results.json').write_text(json.dumps(
        {'measured_utc': started.isoformat(), 'machine': machine, 'benchmarks': sections},
        indent=2))
    print(f'bench: wrote {options.out / "results.md"} and {options.out / "results.json"}')
    return 0 if all(section['exit'] == 0 for section in sections) else 1


if __name__ == '__main__':
    sys.exit(main())
