#!/usr/bin/env python3
"""`make demo`: the paper's experiments through the real node graph on the simulated rig.

Each run is the graph of scripts/sim_graph.sh (sim in lockstep, sequencer, controller, recorder,
in one process) with a small overlay parameter file; it ends when the simulator has simulated
its duration. Every run is recorded to ``bags/runs/<stamp>/<run>/`` and the set is analysed by
replay with ``gastro_bags analyze``: a Table 4-style table with the paper's figures beside ours,
CSV, JSON, Markdown and plots (Figs. 8-10).

Default: the paper's sinusoid with the four controllers in the ``engineered`` profile beside the
three closed-loop laws in the ``paper`` profile (the laws as printed, u in ``--u-unit``), one
graph run each, labelled ``<controller> [<profile>]``. ``--full`` adds the sawtooth, food volumes
40/60/80 ml with repeats (Fig. 10), open loop against closed loop under food content, and
pathologic presets (engineered profile), and the paper profile on the sinusoid in the other
reading of u.
"""

from __future__ import annotations

import argparse
import datetime
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

ROOT = Path(__file__).resolve().parent.parent
GRAPH_DOMAINS = (102, 215)  # tests use 1..101
CLOSED_LOOP = ('fh_sdre', 'fl_lqr', 'pd')
ALL_CONTROLLERS = CLOSED_LOOP + ('open_loop',)
UNIT_SYMBOLS = {'newton': 'N', 'kilopascal': 'kPa'}
PROFILES = ('engineered', 'paper')


@dataclass(frozen=True)
class Run:
    """One experiment: one graph run, one bag."""

    name: str
    controller: str
    preset: str
    wave: str
    food_ml: float
    seed: int
    experiment: str
    profile: str = 'engineered'
    u_unit: str = 'newton'

    @property
    def label(self) -> str:
        """The row label in the tables: controller and profile (and the paper's unit of u)."""
        if self.profile == 'engineered':
            return f'{self.controller} [engineered]'
        return f'{self.controller} [paper laws, u in {UNIT_SYMBOLS[self.u_unit]}]'


def plan(*, full: bool, repeats: int, u_unit: str = 'newton',
         profiles: tuple[str, ...] = PROFILES) -> list[Run]:
    """The runs of the default set, and of the full set."""
    paper = 'paper' in profiles
    runs = []
    for c in ALL_CONTROLLERS:
        runs.append(Run(f'sinusoid_{c}', c, 'paper', 'sinusoid', 0.0, 7, 'sinusoid'))
        if paper and c in CLOSED_LOOP:   # the paper profile beside it (it has no open loop)
            runs.append(Run(f'sinusoid_paper_{c}', c, 'paper', 'sinusoid', 0.0, 7, 'sinusoid',
                            profile='paper', u_unit=u_unit))
    if not full:
        return runs
    other_unit = next(unit for unit in UNIT_SYMBOLS if unit != u_unit)
    if paper:
        runs += [Run(f'sinusoid_paper_{other_unit}_{c}', c, 'paper', 'sinusoid', 0.0, 7,
                     'sinusoid', profile='paper', u_unit=other_unit) for c in CLOSED_LOOP]
    runs += [Run(f'sawtooth_{c}', c, 'paper', 'sawtooth', 0.0, 7, 'sawtooth')
             for c in ALL_CONTROLLERS]
    for volume in (40.0, 60.0, 80.0):
        for controller in ALL_CONTROLLERS:
            for repeat in range(repeats):
                runs.append(Run(f'food{volume:.0f}ml_{controller}_r{repeat + 1}', controller,
                                'paper', 'sinusoid', volume, 11 + repeat, 'food'))
    for preset in ('tachygastria', 'bradygastria'):
        runs.append(Run(f'{preset}_fh_sdre', 'fh_sdre', preset, '', 0.0, 7, 'pathologic'))
    return runs


def overlay(run: Run, *, bag_dir: Path, duration_s: float, git_revision: str) -> dict:
    """The run's parameters on top of config/sim_graph.yaml."""
    sequencer = {'preset': run.preset}
    if run.wave:
        sequencer['wave'] = run.wave
    return {
        '/**/sim': {'ros__parameters': {
            'max_duration_s': duration_s, 'food_volume_m3': run.food_ml * 1e-6,
            'seed': run.seed}},
        '/**/controller': {'ros__parameters': {
            'controller': run.controller, 'profile': run.profile, 'u_unit': run.u_unit}},
        '/**/sequencer': {'ros__parameters': sequencer},
        '/**/recorder': {'ros__parameters': {
            'output': str(bag_dir), 'controller': run.controller, 'preset': run.preset,
            'reference': run.wave or run.preset, 'seed': run.seed, 'git_revision': git_revision,
            'run_info': [f'experiment={run.experiment}', f'food_ml={run.food_ml:g}',
                         f'run={run.name}', f'duration_s={duration_s:g}',
                         f'profile={run.profile}', f'u_unit={run.u_unit}']}},
    }


def start_console(env: dict[str, str], port: int, log_dir: Path) -> NodeProcess | None:
    """The operator console on the demo's graph (sim time); port 8080 busy: a free one."""
    for attempt, chosen in enumerate((port, 0) if port else (0,)):
        console = NodeProcess('gastro_console', 'console', '--ros-args', '-r', '__ns:=/gastro',
                              '-p', 'use_sim_time:=true', '-p', f'port:={chosen}', env=env,
                              log_path=log_dir / f'console{attempt}.log').start()
        found: list[str] = []

        def bound(console: NodeProcess = console) -> bool:
            match = re.search(r'console: serving (http://\S+)', console.output())
            if match:
                found.append(match.group(1))
            return bool(match) or not console.running()
        wait_for(bound, timeout_s=30.0)
        if found:
            bound_port = found[0].rstrip('/').rsplit(':', 1)[-1]
            print(f'demo: watch the runs live in the operator console at {found[0]} (from '
                  f'another machine: ssh -L {bound_port}:127.0.0.1:{bound_port} <this host>)',
                  flush=True)
            return console
        console.stop()
    print(f'demo: the console did not start (see {log_dir}/console*.log); going on without',
          flush=True)
    return None


def git_revision() -> str:
    try:
        result = subprocess.run(['git', '-C', str(ROOT), 'describe', '--always', '--dirty'],
                                capture_output=True, text=True, check=False, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return 'unknown'
    return result.stdout.strip() or 'unknown'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--full', action='store_true', help='also sawtooth, food, pathologic')
    parser.add_argument('--duration', type=float, default=60.0, metavar='S',
                        help='simulated seconds per run (default 60: one wave-period set)')
    parser.add_argument('--repeats', type=int, default=2, help='repeats per food volume (--full)')
    parser.add_argument('--transient', type=float, default=5.0, metavar='S',
                        help='seconds skipped at the start of each run in the figures')
    parser.add_argument('--out', type=Path, default=None, help='default bags/runs/<stamp>')
    parser.add_argument('--console-port', type=int, default=8080, metavar='PORT',
                        help='serve the operator console here during the runs (0: any free '
                             'port, -1: no console)')
    parser.add_argument('--only', default='', metavar='TEXT',
                        help='run only the runs whose name contains TEXT (e.g. food60ml)')
    parser.add_argument('--u-unit', choices=tuple(UNIT_SYMBOLS), default='newton',
                        help="the paper profile's unit of u (default newton; --full adds the "
                        'other)')
    parser.add_argument('--profiles', default=','.join(PROFILES), metavar='LIST',
                        help='engineered,paper (default) or engineered: skip the paper '
                        "profile's runs (the shorter demo)")
    options = parser.parse_args(argv)
    profiles = tuple(name.strip() for name in options.profiles.split(',') if name.strip())
    if 'engineered' not in profiles or not set(profiles) <= set(PROFILES):
        parser.error(f'--profiles: engineered or engineered,paper, got {options.profiles!r}')

    stamp = datetime.datetime.now().strftime('%Y%m%d-%H%M%S')
    out_dir = (options.out or ROOT / 'bags' / 'runs' / stamp).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    runs = [run for run in plan(full=options.full, repeats=options.repeats,
                                u_unit=options.u_unit, profiles=profiles)
            if options.only in run.name]
    if not runs:
        print(f'demo: no run matches --only {options.only!r}', file=sys.stderr)
        return 2
    # A demo must not hear another graph on this machine (nor be heard).
    env = isolated_ros_env(domains=GRAPH_DOMAINS)
    revision = git_revision()
    print(f'demo: {len(runs)} runs of {options.duration:g} s simulated each, through the node '
          f'graph (sim in lockstep, sequencer, controller, recorder); output in {out_dir}',
          flush=True)

    console = (start_console(env, options.console_port, out_dir)
               if options.console_port >= 0 else None)
    try:
        return _run_all(runs, options, out_dir, env, revision)
    finally:
        if console is not None:
            console.stop()


def _run_all(runs: list[Run], options: argparse.Namespace, out_dir: Path,
             env: dict[str, str], revision: str) -> int:
    bags: list[Path] = []
    labels: list[str] = []
    started = time.monotonic()
    for number, run in enumerate(runs, start=1):
        run_dir = out_dir / run.name
        run_dir.mkdir(parents=True, exist_ok=True)
        bag_dir = run_dir / 'bag'
        params = run_dir / 'params.yaml'
        params.write_text(yaml.safe_dump(
            overlay(run, bag_dir=bag_dir, duration_s=options.duration, git_revision=revision),
            sort_keys=False))
        label = (f'[{number}/{len(runs)}] {run.name}: {run.label}, {run.wave or run.preset}'
                 f'{f", {run.food_ml:g} ml food" if run.food_ml else ""}')
        print(f'{label} ...', end='', flush=True)
        begin = time.monotonic()
        result = subprocess.run(
            [str(ROOT / 'scripts' / 'sim_graph.sh'), '--params', str(params),
             '--log-dir', str(run_dir / 'logs')],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, check=False)
        (run_dir / 'launch.log').write_text(result.stdout)
        wall_s = time.monotonic() - begin
        if result.returncode != 0 or not (bag_dir / 'metadata.yaml').exists():
            print(f' FAILED (exit {result.returncode}, see {run_dir / "launch.log"})')
            print(result.stdout[-2000:], file=sys.stderr)
            graph_log = run_dir / 'logs' / 'graph.log'   # the nodes' output (one process)
            if graph_log.exists():
                print(graph_log.read_text(errors='replace')[-2000:], file=sys.stderr)
            return 1
        print(f' done in {wall_s:.0f} s wall ({options.duration / wall_s:.2f}x real time)',
              flush=True)
        bags.append(bag_dir)
        labels.append(run.label)

    print(f'demo: {len(runs)} runs recorded in {time.monotonic() - started:.0f} s; '
          'analysing the bags by replay', flush=True)
    analyze = ['ros2', 'run', 'gastro_bags', 'analyze', *map(str, bags),
               '--transient', f'{options.transient:g}',
               '--csv', str(out_dir / 'summary.csv'), '--json', str(out_dir / 'summary.json'),
               '--markdown', str(out_dir / 'summary.md'), '--plots', str(out_dir / 'plots')]
    analyze += [option for label in labels for option in ('--label', label)]
    result = subprocess.run(analyze, env=env, check=False)
    if result.returncode != 0:
        print(f'demo: analysis failed (exit {result.returncode})', file=sys.stderr)
        return result.returncode
    print(f'\ndemo: bags in {out_dir}/<run>/bag, node logs in {out_dir}/<run>/logs')
    print(f'demo: tables in {out_dir}/summary.md (.csv, .json), plots in {out_dir}/plots/')
    print(f'demo: replay any run with: ros2 run gastro_bags analyze {bags[0]}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
