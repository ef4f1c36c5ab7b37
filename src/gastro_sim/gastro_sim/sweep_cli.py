"""``ros2 run gastro_sim sweep SPEC.yaml``: run a sweep, write its table and plot.

Writes ``<out>/results.csv``, ``<out>/results.json`` (one row per run, failed runs included with
their error) and ``<out>/<main_figure>.png``; prints a short table and the figure definitions on
stdout and the progress bar on stderr. Exit status: 0 every run ok, 1 some run failed (its row
says why), 2 the spec or an option is wrong (nothing run), 130 interrupted (Ctrl-C: the files
hold the runs that finished, the others as failed rows).

    sweep SPEC.yaml [--out DIR] [--workers N | --serial | --scheduler ADDRESS] [--chunk N]
          [--alone] [--no-plot] [--quiet]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from gastro_sim.sweep import (
    DEFINITIONS,
    DaskBackend,
    PoolBackend,
    SerialBackend,
    SweepInterrupted,
    run_members,
    run_sweep,
)
from gastro_sim.sweep_spec import SweepSpecError, load_sweep_spec

__all__ = ['main']


def _summary(table, *, limit: int = 40) -> str:
    varied = [name for name in table.variables
              if len({str(value) for value in table.column(name)}) > 1]
    shown = varied or ['controller']
    headers = ['run', *shown, 'status', 'mean_rmse_mm', 'mean_control_norm']
    rows = []
    for record in table.records()[:limit]:
        rows.append([str(record['run']), *(_cell(record[name]) for name in shown),
                     record['status'], _cell(record['mean_rmse_mm'], '.3f'),
                     _cell(record['mean_control_norm'], '.2f')])
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(headers)]
    lines = ['  '.join(h.ljust(w) for h, w in zip(headers, widths)),
             '  '.join('-' * w for w in widths)]
    lines += ['  '.join(c.ljust(w) for c, w in zip(row, widths)) for row in rows]
    if len(table.rows) > limit:
        lines.append(f'... {len(table.rows) - limit} more rows in results.csv')
    return '\n'.join(lines)


def _cell(value, spec: str = 'g') -> str:
    if value is None:
        return '-'
    if isinstance(value, float):
        return format(value, spec)
    return str(value)


def main(args: Sequence[str] | None = None) -> int:
    """``sweep``: run a grid or list of batch runs and write one results table."""
    parser = argparse.ArgumentParser(prog='sweep', description=main.__doc__)
    parser.add_argument('spec', help='sweep file (YAML; see config/sweep_example.yaml)')
    parser.add_argument('--out', default=None,
                        help='output directory (default: sweep_<name> in the current one)')
    where = parser.add_mutually_exclusive_group()
    where.add_argument('--workers', type=int, default=None,
                       help='local worker processes (default: every core)')
    where.add_argument('--serial', action='store_true', help='run in this process, in order')
    where.add_argument('--scheduler', default=None, metavar='ADDRESS',
                       help='run on the dask.distributed cluster at ADDRESS (tcp://host:8786)')
    parser.add_argument('--chunk', type=int, default=None, metavar='N',
                        help='members per task (default: one task per worker, at most 64; '
                        'smaller moves the progress bar more often, larger ensembles run faster)')
    parser.add_argument('--alone', action='store_true',
                        help='run each member by itself (run_batch), not chunks as ensembles')
    parser.add_argument('--no-plot', action='store_true', help='write no plot')
    parser.add_argument('--quiet', action='store_true', help='no progress bar')
    options = parser.parse_args(args)
    for name in ('workers', 'chunk'):
        if getattr(options, name) is not None and getattr(options, name) < 1:
            print(f'error: --{name} must be >= 1', file=sys.stderr)
            return 2
    try:
        spec = load_sweep_spec(options.spec)
    except SweepSpecError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    if options.serial:
        backend = SerialBackend(chunk_size=options.chunk)
    elif options.scheduler:
        backend = DaskBackend(address=options.scheduler, chunk_size=options.chunk)
    else:
        backend = PoolBackend(workers=options.workers, chunk_size=options.chunk)
    out = Path(options.out or f'sweep_{spec.name}')
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f'error: --out {out}: {exc.strerror}', file=sys.stderr)
        return 2
    print(f'sweep {spec.name}: {len(spec.members)} runs of {spec.duration_s:g} s on '
          f'{backend.describe()}', file=sys.stderr)
    started = time.monotonic()
    interrupted = False
    try:
        table = run_sweep(spec, backend=backend, progress=not options.quiet,
                          runner=run_members if options.alone else None)
    except SweepInterrupted as exc:  # Ctrl-C: keep what is done, say what is not
        table, interrupted = exc.table, True
    except OSError as exc:  # e.g. no scheduler at that address
        print(f'error: {backend.describe()}: {exc}', file=sys.stderr)
        return 2
    wall_s = time.monotonic() - started
    table.write_csv(out / 'results.csv')
    table.write_json(out / 'results.json')
    written = [out / 'results.csv', out / 'results.json']
    if not options.no_plot and table.plot_against and len(table.failed) < len(table.rows):
        from gastro_sim.sweep_plot import plot_sweep
        written.append(plot_sweep(table, out / f'{table.main_figure}.png'))
    simulated = sum(row.simulated_s for row in table.rows)
    print(f'{spec.name}: {len(table.rows)} runs, {spec.duration_s:g} s simulated each, figures '
          f'over {spec.skip_s:g}..{spec.duration_s:g} s')
    print(_summary(table))
    print(f'rmse_mm: {DEFINITIONS["rmse_mm"]}')
    print(f'control_norm: {DEFINITIONS["control_norm"]}')
    print(f'wrote {", ".join(str(path) for path in written)}')
    print(f'{simulated:g} s simulated in {wall_s:.1f} s wall = {simulated / wall_s:.1f}x real '
          f'time ({backend.describe()})', file=sys.stderr)
    for row in table.failed:
        print(f'run {row.index} failed: {row.error}', file=sys.stderr)
    if interrupted:
        print('interrupted: the table holds the runs that finished', file=sys.stderr)
        return 130
    return 1 if table.failed else 0


if __name__ == '__main__':
    raise SystemExit(main())
