#!/usr/bin/env python3
"""The simulator's speed beside the old code's, measured in the same run (``make bench``).

    python scripts/bench_against.py [--reference DIR] [--commit REV] [--rounds 2]

Runs ``src/gastro_sim/bench/step_rate.py`` in this checkout and in a reference checkout of an
older commit (``--commit``, default :data:`REFERENCE_COMMIT`: main just before issue 26 made the
estimator, filter, plant and conversion kernels one source each), alternately (this, reference,
this, reference, ...: the machine is shared, its load moves, alternating spreads it over both
alike), and prints for each figure both trees' values per round, their medians and the ratio
(this / reference; above 1 = faster now), beside the figures bench/results.md had before
(405x real time per run; 2,622-2,803 simulated s per wall s for 64 members on 2 threads). The
reference checkout is made with ``git worktree add`` and built (``make build``) when ``DIR``
has no build yet; it shares this checkout's venv (a symlink, never reinstalled).

Figures: one batch run (PD and FH-SDRE, compiled runs): x real time on CPU time; an ensemble of
64 (PD and FH-SDRE, 2 threads, compiled runs): simulated s per wall s and per CPU s.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: main before issue 26's one-source kernels landed (the old code path)
REFERENCE_COMMIT = '3dbcf07'
#: what bench/results.md recorded before (issue 26's bar)
OLD_FIGURES = {'run fh_sdre x real time (cpu)': '405', 'ensemble pd sim-s/wall-s': '2622',
               'ensemble fh_sdre sim-s/wall-s': '2803'}
_RUN = re.compile(r'one run \((\w+)\), all included: [\d.]+ us cpu per [\d.]+ ms step = '
                  r'([\d.]+)x real time')
_ENSEMBLE = re.compile(r'ensemble of \d+ \((\w+), 2 threads, compiled runs\): (\d+) simulated '
                       r's per wall s \((\d+) per cpu s\)')


def figures(text: str) -> dict[str, float]:
    """The figures of one step_rate.py output."""
    found = {}
    for law, factor in _RUN.findall(text):
        found[f'run {law} x real time (cpu)'] = float(factor)
    for law, wall, cpu in _ENSEMBLE.findall(text):
        found[f'ensemble {law} sim-s/wall-s'] = float(wall)
        found[f'ensemble {law} sim-s/cpu-s'] = float(cpu)
    return found


def prepare_reference(directory: Path, commit: str) -> None:
    """A built checkout of ``commit`` in ``directory`` (made and built when it is not there)."""
    if not (directory / 'install' / 'setup.bash').exists():
        if not directory.exists():
            subprocess.run(['git', '-C', str(ROOT), 'worktree', 'add', '--detach',
                            str(directory), commit], check=True)
        venv = directory / '.venv'
        if not venv.exists():
            venv.symlink_to(os.path.realpath(ROOT / '.venv'))
        # the venv is shared: make must never reinstall it from the reference checkout
        for name in ('requirements.txt', 'constraints.txt'):
            os.utime(directory / name, (946684800, 946684800))
        subprocess.run(['make', 'build'], cwd=directory, check=True, stdout=subprocess.DEVNULL)


def run_in(tree: Path, arguments: list[str]) -> str:
    """step_rate.py in ``tree``'s own environment (a clean one: nothing of this tree leaks)."""
    command = (f'cd {tree} && source scripts/env.sh && python src/gastro_sim/bench/step_rate.py '
               + ' '.join(arguments))
    environment = {key: os.environ[key] for key in ('HOME', 'PATH', 'LANG', 'TMPDIR')
                   if key in os.environ}
    result = subprocess.run(['bash', '-c', command], env=environment, capture_output=True,
                            text=True, check=False)
    if result.returncode != 0:
        raise SystemExit(f'step_rate.py failed in {tree}:\n{result.stderr[-2000:]}')
    return result.stdout


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--reference', type=Path, default=Path('/tmp/gastro_bench_reference'),
                        help='checkout of the reference commit (made and built if missing)')
    parser.add_argument('--commit', default=REFERENCE_COMMIT)
    parser.add_argument('--rounds', type=int, default=2)
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--ensemble-seconds', type=float, default=60.0)
    args = parser.parse_args()
    prepare_reference(args.reference, args.commit)
    head = subprocess.run(['git', '-C', str(ROOT), 'rev-parse', '--short', 'HEAD'],
                          capture_output=True, text=True).stdout.strip()
    arguments = ['--seconds', str(args.seconds), '--ensemble-seconds',
                 str(args.ensemble_seconds), '--members', '64', '--threads', '2']
    results: dict[str, list[dict[str, float]]] = {'this': [], 'reference': []}
    loads = []
    for _ in range(args.rounds):
        for label, tree in (('this', ROOT), ('reference', args.reference)):
            loads.append(os.getloadavg()[0])
            results[label].append(figures(run_in(tree, arguments)))
    loads.append(os.getloadavg()[0])
    print(f'this tree {head} against the reference {args.commit} ({args.reference}), '
          f'{args.rounds} rounds alternating; load average {min(loads):.1f}..{max(loads):.1f} '
          f'on {os.cpu_count()} cores during the runs')
    print(f'{"figure":<32} {"this (per round)":>22} {"reference (per round)":>22} '
          f'{"this":>8} {"ref":>8} {"ratio":>6}  before (results.md)')
    names = sorted({name for rows in results.values() for row in rows for name in row})
    worst = None
    for name in names:
        mine = [row[name] for row in results['this'] if name in row]
        theirs = [row[name] for row in results['reference'] if name in row]
        if not mine or not theirs:
            print(f'{name:<32} missing in {"this" if not mine else "reference"} tree')
            continue
        ratio = statistics.median(mine) / statistics.median(theirs)
        worst = ratio if worst is None else min(worst, ratio)
        print(f'{name:<32} {" ".join(f"{v:.0f}" for v in mine):>22} '
              f'{" ".join(f"{v:.0f}" for v in theirs):>22} {statistics.median(mine):>8.0f} '
              f'{statistics.median(theirs):>8.0f} {ratio:>6.2f}  {OLD_FIGURES.get(name, "")}')
    if worst is not None:
        print(f'slowest figure against the reference: ratio {worst:.2f} (1 = as fast; the '
              'rounds of one tree spread by the load, compare the ratio with that spread)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
