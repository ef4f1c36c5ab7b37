#!/usr/bin/env python3
"""A 64-run sweep on the local process pool and on a dask LocalCluster, against real time.

    python src/gastro_sim/bench/sweep_rate.py [--runs 64] [--seconds 10] [--workers N]

The sweep: the four controllers x 16 seeds, ``--seconds`` simulated each (10 s by default, so
the benchmark stays short; a run's cost per simulated second does not depend on its length).
Prints, per backend, the simulated seconds of all runs per wall second (the aggregate
real-time factor; reference 1.0 = real time) with the wall time including the workers' start,
beside one run done alone in this process, and whether the two tables are equal row for row.
Each backend runs its chunk of members as one ensemble (the default runner).
"""

from __future__ import annotations

import argparse
import os
import time

from gastro_sim.sweep import DaskBackend, PoolBackend, run_member, run_sweep
from gastro_sim.sweep_spec import parse_sweep_spec

CONTROLLERS = ('pd', 'fh_sdre', 'fl_lqr', 'open_loop')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=64, help='members (multiple of 4)')
    parser.add_argument('--seconds', type=float, default=10.0, help='simulated seconds per run')
    parser.add_argument('--workers', type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    seeds = list(range(1, args.runs // len(CONTROLLERS) + 1))
    spec = parse_sweep_spec({'name': 'bench', 'duration_s': args.seconds,
                             'skip_s': min(2.0, args.seconds / 2),
                             'grid': {'controller': list(CONTROLLERS), 'seed': seeds}})
    members = len(spec.members)
    simulated_s = members * args.seconds
    print(f'sweep of {members} runs x {args.seconds:g} s simulated ({simulated_s:g} s), '
          f'{args.workers} workers on {os.cpu_count()} cores')

    run_member(spec.members[0])  # warm: imports, compiled plant step
    started = time.perf_counter()
    run_member(spec.members[0])
    alone_wall = time.perf_counter() - started
    print(f'{"one run alone in this process (reference)":<44} {alone_wall:7.1f} s wall  '
          f'{args.seconds / alone_wall:6.2f}x real time')

    started = time.perf_counter()
    pool_table = run_sweep(spec, backend=PoolBackend(workers=args.workers))
    pool_wall = time.perf_counter() - started

    from distributed import Client, LocalCluster
    started = time.perf_counter()
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        cluster_up = time.perf_counter() - started
        dask_table = run_sweep(spec, backend=DaskBackend(client=client))
        dask_wall = time.perf_counter() - started

    for label, wall, table in (
            (f'process pool ({args.workers} workers)', pool_wall, pool_table),
            (f'dask LocalCluster ({args.workers} workers, start {cluster_up:.1f} s)',
             dask_wall, dask_table)):
        failed = len(table.failed)
        print(f'{label:<44} {wall:7.1f} s wall  {simulated_s / wall:6.2f}x real time '
              f'(reference 1.0x)  {wall / members:5.2f} s per run'
              + f'  = {simulated_s / wall / (args.seconds / alone_wall):4.1f}x one run alone'
              + (f'  {failed} FAILED' if failed else ''))
    same = pool_table.records() == dask_table.records()
    print(f'tables equal row for row (pool vs dask): {"yes" if same else "NO"}')
    return 0 if same and not pool_table.failed else 1


if __name__ == '__main__':
    raise SystemExit(main())
