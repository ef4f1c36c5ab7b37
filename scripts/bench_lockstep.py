#!/usr/bin/env python3
"""The lockstep graph's real-time factor (the ``make demo`` runs), beside the 5x goal.

The graph of scripts/sim_graph.sh (sim in lockstep at 200 Hz, sequencer, controller ticking on
measurements, with or without the recorder) simulates ``--seconds`` and the sim's own log lines
(``lockstep run starts`` .. ``run complete``, its node clock on wall time) give the wall time of
the run, start-up excluded. Two ways of running the same node classes, in the same run:

* ``processes``: each node its own process (scripts/launch.sh), as before issue 28;
* ``one process``: ``ros2 run gastro_sim graph`` (gastro_sim.graph_node), the nodes composed in
  one process, every topic still over DDS: ``one`` (the default: sim, sequencer and controller
  on one events executor and thread, the recorder on its own), ``one-per-node`` (an events
  executor and a thread per node) and ``one-single`` (rclpy's SingleThreadedExecutor, a thread
  per node, as before issue 28 item 1).

Beside the wall time, the graph's CPU over the run (user + system of its processes, read from
/proc when the sim logs the start and the end): on a shared machine a lockstep step also waits
for the scheduler at every hand-over between nodes, and the CPU per step says what a step costs
when it is not kept waiting; ``factor at one core`` = step / CPU per step is what a machine
giving the graph one whole core would reach (an estimate, printed as such).
Also the wall time from start to exit of each (what a ``make demo`` run costs, start-up
included). Prints one line per run; ``--json`` writes the figures. The machine may be shared:
the load average is printed beside each figure.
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

import psutil
import yaml

from gastro_testing.processes import default_signals, isolated_ros_env, test_domains

ROOT = Path(__file__).resolve().parent.parent
GOAL_FACTOR = 5.0
STAMPS = re.compile(r'\[(\d+\.\d+)\] \[[^\]]*sim\]: (lockstep run starts|run complete)')
#: the graphs measured: name -> (the nodes in one process, GASTRO_EXECUTOR, graph arguments)
VARIANTS = {'processes': (False, 'auto', ()), 'one': (True, 'auto', ()),
            'one-per-node': (True, 'auto', ('--executor-threads', 'per-node')),
            'one-single': (True, 'single', ())}
LABELS = {'processes': 'processes', 'one': 'one process, one events executor',
          'one-per-node': 'one process, an events executor per node',
          'one-single': 'one process, single-threaded executors'}


def graph_domains() -> tuple[int, int]:
    return test_domains() if os.environ.get('GASTRO_TEST_DOMAINS') else (102, 215)


def tree_cpu_s(process: psutil.Process) -> float:
    """User + system CPU of ``process`` and its descendants so far (s)."""
    total = 0.0
    for member in [process, *process.children(recursive=True)]:
        try:
            times = member.cpu_times()
        except psutil.Error:
            continue
        total += times.user + times.system
    return total


def run(work: Path, *, variant: str, record: bool, simulated_s: float, step_s: float
        ) -> dict[str, object]:
    """One lockstep run; its real-time factor from the sim's log lines."""
    composed, executor, graph_arguments = VARIANTS[variant]
    tag = f'{variant}_{"rec" if record else "norec"}_{time.time_ns()}'
    overlay = {'/**/sim': {'ros__parameters': {
        'max_duration_s': simulated_s, 'step_s': step_s,
        'min_displacement_subscribers': 2 if record else 1}}}
    graph = yaml.safe_load((ROOT / 'config' / 'sim_graph.yaml').read_text())
    if record:
        overlay['/**/recorder'] = {'ros__parameters': {'output': str(work / f'bag_{tag}')}}
    else:
        del graph['/**/recorder']
    params = [work / f'graph_{tag}.yaml', work / f'overlay_{tag}.yaml']
    params[0].write_text(yaml.safe_dump(graph))
    params[1].write_text(yaml.safe_dump(overlay))
    logs = work / f'logs_{tag}'
    logs.mkdir()
    nodes = ['sim', 'sequencer', 'controller'] + (['recorder'] if record else [])
    if composed:
        command = ['ros2', 'run', 'gastro_sim', 'graph', '--nodes', ','.join(nodes),
                   *graph_arguments, '--ros-args', '-r', '__ns:=/gastro']
        for path in params:
            command += ['--params-file', str(path)]
        log = logs / 'launch.log'
    else:
        command = [str(ROOT / 'scripts' / 'launch.sh'), '--until', 'sim', '--log-dir', str(logs)]
        for path in params:
            command += ['--params', str(path)]
        packages = {'sim': 'gastro_sim', 'sequencer': 'gastro_sequencer',
                    'controller': 'gastro_control', 'recorder': 'gastro_bags'}
        command += ['--', *(f'{packages[name]}:{name}' for name in nodes)]
        log = logs / 'sim.log'
    load = os.getloadavg()[0]
    begin = time.monotonic()
    env = isolated_ros_env(domains=graph_domains())
    env['GASTRO_EXECUTOR'] = executor
    cpu_marks: list[float] = []
    with open(logs / 'launch.log', 'wb') as out:
        child = subprocess.Popen(command, env=env, stdout=out, stderr=subprocess.STDOUT,
                                 start_new_session=True, preexec_fn=default_signals)
        watched = psutil.Process(child.pid)
        try:
            # the CPU of the graph when the sim logs the start and the end of its run (read
            # every 20 ms: a few ms of CPU at most fall on the wrong side of a mark)
            while child.poll() is None and time.monotonic() - begin < 1800:
                if log.exists() and len(cpu_marks) < 2:
                    seen = len(STAMPS.findall(log.read_text(errors='replace')))
                    while len(cpu_marks) < seen:
                        cpu_marks.append(tree_cpu_s(watched))
                time.sleep(0.02)
        finally:
            if child.poll() is None:
                os.killpg(child.pid, signal.SIGKILL)
            code = child.wait()
    total_s = time.monotonic() - begin
    stamps = STAMPS.findall(log.read_text(errors='replace'))
    figures: dict[str, object] = {
        'how': LABELS[variant], 'variant': variant, 'executor': executor, 'recorder': record,
        'simulated_s': simulated_s, 'step_s': step_s, 'exit': code, 'load': round(load, 1),
        'total_wall_s': round(total_s, 1)}
    if code != 0 or len(stamps) != 2:
        figures['error'] = f'no complete run (exit {code}; see {logs})'
        return figures
    wall_s = float(stamps[1][0]) - float(stamps[0][0])
    steps = round(simulated_s / step_s)
    figures.update(run_wall_s=round(wall_s, 2), factor=simulated_s / wall_s,
                   ms_per_step=wall_s / steps * 1e3,
                   load_after=round(os.getloadavg()[0], 1))
    if len(cpu_marks) == 2:
        cpu_per_step_s = (cpu_marks[1] - cpu_marks[0]) / steps
        figures.update(cpu_ms_per_step=cpu_per_step_s * 1e3,
                       factor_at_one_core=step_s / cpu_per_step_s)
    return figures


def line(figures: dict[str, object]) -> str:
    what = (f'lockstep {1 / figures["step_s"]:g} Hz, {figures["how"]:<38}, '
            f'{"with" if figures["recorder"] else "without"} recorder')
    if 'error' in figures:
        return f'{what}: {figures["error"]}'
    cpu = (f'; CPU {figures["cpu_ms_per_step"]:.2f} ms per step = '
           f'{figures["factor_at_one_core"]:.1f}x at one whole core (estimate)'
           if 'cpu_ms_per_step' in figures else '')
    return (f'{what}: {figures["simulated_s"]:g} s simulated in {figures["run_wall_s"]:.1f} s '
            f'wall = {figures["factor"]:.2f}x real time (goal {GOAL_FACTOR:g}x: ratio '
            f'{figures["factor"] / GOAL_FACTOR:.2f}); {figures["ms_per_step"]:.2f} ms per step'
            f'{cpu}; start to exit {figures["total_wall_s"]:.0f} s; load {figures["load"]}'
            f'..{figures["load_after"]}')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=10.0, help='simulated per run')
    parser.add_argument('--step', type=float, default=0.005, help='sim step (s)')
    parser.add_argument('--variants', default=','.join(VARIANTS),
                        help=f'which graphs, of {",".join(VARIANTS)} (default all)')
    parser.add_argument('--recorder', choices=('both', 'with', 'without'), default='both')
    parser.add_argument('--json', type=Path, default=None)
    options = parser.parse_args(argv)
    variants = [name.strip() for name in options.variants.split(',') if name.strip()]
    unknown = sorted(set(variants) - set(VARIANTS))
    if unknown:
        parser.error(f'--variants: unknown {", ".join(unknown)} (of {", ".join(VARIANTS)})')
    records = {'both': (False, True), 'with': (True,), 'without': (False,)}[options.recorder]
    results = []
    with tempfile.TemporaryDirectory(prefix='gastro-lockstep-') as tmp:
        for record in records:
            for variant in variants:
                figures = run(Path(tmp), variant=variant, record=record,
                              simulated_s=options.seconds, step_s=options.step)
                print(line(figures), flush=True)
                results.append(figures)
    if options.json:
        options.json.write_text(json.dumps(results, indent=2))
    return 0 if all('error' not in figures for figures in results) else 1


if __name__ == '__main__':
    sys.exit(main())
