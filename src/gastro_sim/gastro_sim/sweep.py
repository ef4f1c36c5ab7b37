"""Sweep runner: many batch runs -> one results table (pure, no rclpy).

The unit of work is one :class:`~gastro_sim.sweep_spec.RunSpec` done by :func:`run_member` (the
batch runner :func:`gastro_sim.batch.run_batch` with the member's controller, gains, reference,
food, seed and plant parameters, scored by :meth:`BatchResult.figures`); a backend hands chunks
of members to a *member runner* (``Sequence[RunSpec] -> list[SweepRow]``) and collects the rows.
Runners: :func:`gastro_sim.sweep_ensemble.run_members_ensemble` (the default: a chunk steps as
one ensemble, :func:`gastro_sim.ensemble_batch.run_ensemble`) and :func:`run_members` (each
member alone, ``run_batch``); they give the same rows, bit for bit.

Backends (same rows from each, bit for bit: every run is seeded, and a member never depends on
where or when it runs):

* :class:`SerialBackend` - in this process, in order;
* :class:`PoolBackend` - a local process pool, every core by default;
* :class:`DaskBackend` - a dask.distributed cluster (a scheduler address, or a ``Client``).

A member that raises is a row with ``status='failed'`` and the error, never a missing row; so is
a member whose worker died. API::

    from gastro_sim.sweep import PoolBackend, run_sweep
    from gastro_sim.sweep_spec import load_sweep_spec

    spec = load_sweep_spec('sweep.yaml')
    table = run_sweep(spec, backend=PoolBackend())
    table.write_csv('results.csv'); table.write_json('results.json')
    table.column('mean_rmse_mm')      # one value per run, in run order (None where it failed)

Figures per row (Table 4 of the paper): RMSE of measured vs reference (mm) and the control norm
(2-norm of the force over the analysed window, N), per segment (the mean of its channels) and
their mean over segments; :data:`DEFINITIONS` says exactly how.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Protocol

from gastro_sim.sweep_ensemble import run_members_ensemble
from gastro_sim.sweep_member import (
    DEFINITIONS,
    MemberRunner,
    MemberSetup,
    PlantSettingError,
    SweepRow,
    apply_plant,
    failed_row,
    member_setup,
    run_member,
    run_members,
    score,
)
from gastro_sim.sweep_progress import Progress
from gastro_sim.sweep_spec import RunSpec, SweepSpec, figure_names

__all__ = [
    'DEFINITIONS',
    'Backend',
    'DaskBackend',
    'MemberRunner',
    'MemberSetup',
    'MAX_AUTO_CHUNK',
    'PlantSettingError',
    'PoolBackend',
    'SerialBackend',
    'SweepInterrupted',
    'SweepRow',
    'SweepTable',
    'apply_plant',
    'auto_chunk_size',
    'failed_row',
    'member_setup',
    'run_member',
    'run_members',
    'run_sweep',
    'score',
]

# -- backends ------------------------------------------------------------------------------

class Backend(Protocol):
    """Runs members somewhere and yields their rows as they finish (any order, every member)."""

    def rows(self, members: Sequence[RunSpec], runner: MemberRunner) -> Iterator[SweepRow]: ...

    def describe(self) -> str: ...


def _chunks(members: Sequence[RunSpec], size: int) -> list[Sequence[RunSpec]]:
    return [members[i:i + size] for i in range(0, len(members), size)]


#: members per task when a backend is not told. An ensemble's cost per member falls with its
#: size (measured here, PD, CPU time: 20x real time for 4 members, 64x for 16, 119x for 32,
#: 195x for 64), so a task takes as many as it can: one per worker, up to this many.
MAX_AUTO_CHUNK = 64


def auto_chunk_size(members: int, workers: int) -> int:
    """One task per worker, at most :data:`MAX_AUTO_CHUNK` members each (the progress bar then
    moves once per finished task: pass a smaller ``chunk_size`` for a finer one)."""
    return max(1, min(MAX_AUTO_CHUNK, math.ceil(members / max(workers, 1))))


@dataclass(frozen=True)
class SerialBackend:
    """In this process, chunk after chunk, in order (``chunk_size`` default: 64)."""

    chunk_size: int | None = None

    def rows(self, members: Sequence[RunSpec], runner: MemberRunner) -> Iterator[SweepRow]:
        for chunk in _chunks(members, self.chunk_size or MAX_AUTO_CHUNK):
            yield from _checked_rows(chunk, runner(chunk))

    def describe(self) -> str:
        return 'serial (this process)'


# One BLAS thread per worker: the workers already fill the cores (and a thread pool per
# process would only fight over them).
_WORKER_ENV = {'OMP_NUM_THREADS': '1', 'OPENBLAS_NUM_THREADS': '1', 'MKL_NUM_THREADS': '1'}


#: what a pool's fork server imports once for all its workers.
_WORKER_PRELOAD = ('numpy', 'scipy.linalg', 'gastro_control.controllers', 'gastro_sim.batch',
                   'gastro_sim.ensemble_batch', 'gastro_sim.sweep_ensemble')


@contextmanager
def _worker_environment() -> Iterator[None]:
    saved = {key: os.environ.get(key) for key in _WORKER_ENV}
    for key, value in _WORKER_ENV.items():
        os.environ.setdefault(key, value)
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@dataclass(frozen=True)
class PoolBackend:
    """A local process pool: ``workers`` processes, default every core.

    ``chunk_size``: members per task (default :func:`auto_chunk_size`). ``start_method``:
    ``forkserver`` (default: the workers fork from one process that imported the simulator
    once; spawn would import it in each, fork would copy this process's threads) or ``spawn``
    (each worker takes this process's ``sys.path`` as it is now).
    """

    workers: int | None = None
    chunk_size: int | None = None
    start_method: str = 'forkserver'

    def worker_count(self) -> int:
        if self.workers:
            return self.workers
        try:  # the cores this process may use (a container or taskset may allow fewer)
            return len(os.sched_getaffinity(0)) or 1
        except AttributeError:
            return os.cpu_count() or 1

    def rows(self, members: Sequence[RunSpec], runner: MemberRunner) -> Iterator[SweepRow]:
        import multiprocessing

        chunks = _chunks(members, self.chunk_size
                         or auto_chunk_size(len(members), self.worker_count()))
        workers = min(self.worker_count(), max(len(chunks), 1))
        context = multiprocessing.get_context(self.start_method)
        if self.start_method == 'forkserver':
            context.set_forkserver_preload(list(_WORKER_PRELOAD))
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
        finished = False
        try:
            # The first submit starts the workers (and the fork server): they take the
            # environment as it is then.
            with _worker_environment():
                pending: dict[Future, Sequence[RunSpec]] = {
                    pool.submit(runner, chunk): chunk for chunk in chunks}
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    chunk = pending.pop(future)
                    yield from _future_rows(chunk, future)
            finished = True
        finally:
            if finished:
                pool.shutdown(wait=True)
            else:  # interrupted (Ctrl-C, the caller stopped): do not wait for running members
                pool.shutdown(wait=False, cancel_futures=True)
                # ProcessPoolExecutor has no public way to stop running workers (3.14 adds
                # terminate_workers); without this they would finish their chunk first.
                for process in list(getattr(pool, '_processes', {}).values()):
                    process.terminate()

    def describe(self) -> str:
        return f'process pool, {self.worker_count()} workers'


@dataclass(frozen=True)
class DaskBackend:
    """A dask.distributed cluster: ``address`` of its scheduler, or an existing ``client``.

    ``chunk_size``: members per task (default :func:`auto_chunk_size` over the cluster's
    threads).
    """

    address: str | None = None
    client: Any = None
    chunk_size: int | None = None

    def rows(self, members: Sequence[RunSpec], runner: MemberRunner) -> Iterator[SweepRow]:
        from distributed import Client, as_completed

        client = self.client
        own = client is None
        if own:
            client = Client(self.address)
        try:
            threads = sum(client.nthreads().values()) or 1
            chunks = _chunks(members, self.chunk_size or auto_chunk_size(len(members), threads))
            # pure=False: two equal members are still two runs (and two rows).
            futures = client.map(runner, chunks, pure=False)
            chunk_of = {future.key: chunk for future, chunk in zip(futures, chunks)}
            for future in as_completed(futures):
                yield from _future_rows(chunk_of[future.key], future)
        finally:
            if own:
                client.close()

    def describe(self) -> str:
        if self.client is not None:
            return f'dask cluster at {self.client.scheduler.address}'
        return f'dask cluster at {self.address}'


def _future_rows(chunk: Sequence[RunSpec], future: Any) -> list[SweepRow]:
    """The rows of a finished task, or failed rows for its members when the task itself died."""
    try:
        rows = future.result()
    except Exception as exc:  # noqa: BLE001 - a dead worker fails its members, loudly
        return [failed_row(member, f'worker failed: {type(exc).__name__}: {exc}')
                for member in chunk]
    return _checked_rows(chunk, rows)


def _checked_rows(chunk: Sequence[RunSpec], rows: Sequence[SweepRow]) -> list[SweepRow]:
    """A runner must give one row per member: a missing one becomes a failed row."""
    by_index = {row.index: row for row in rows}
    return [by_index.get(member.index) or failed_row(member, 'the member runner returned no row')
            for member in chunk]


# -- the table -----------------------------------------------------------------------------

@dataclass(frozen=True)
class SweepTable:
    """One row per member, in member order; columns: run, settings, status, error, figures."""

    name: str
    variables: tuple[str, ...]
    figures: tuple[str, ...]
    rows: tuple[SweepRow, ...]
    duration_s: float
    skip_s: float
    main_figure: str = 'mean_rmse_mm'
    plot_against: str | None = None

    @property
    def columns(self) -> tuple[str, ...]:
        return ('run', *self.variables, 'status', 'error', *self.figures, 'simulated_s')

    def records(self) -> list[dict[str, Any]]:
        return [row.record(self.variables, self.figures) for row in self.rows]

    def column(self, name: str) -> list[Any]:
        return [record[name] for record in self.records()]

    @property
    def failed(self) -> tuple[SweepRow, ...]:
        return tuple(row for row in self.rows if not row.ok)

    def write_csv(self, path: str | os.PathLike[str]) -> Path:
        """One row per run; floats as ``repr`` (they read back exactly); empty = none."""
        out = Path(path)
        with out.open('w', newline='', encoding='utf-8') as handle:
            writer = csv.writer(handle)
            writer.writerow(self.columns)
            for record in self.records():
                writer.writerow([_csv_cell(record[name]) for name in self.columns])
        return out

    def to_json(self) -> dict[str, Any]:
        return {'name': self.name, 'duration_s': self.duration_s, 'skip_s': self.skip_s,
                'main_figure': self.main_figure, 'plot_against': self.plot_against,
                'definitions': DEFINITIONS, 'columns': list(self.columns),
                'rows': self.records()}

    def write_json(self, path: str | os.PathLike[str]) -> Path:
        out = Path(path)
        out.write_text(json.dumps(self.to_json(), indent=1, allow_nan=False) + '\n',
                       encoding='utf-8')
        return out


def _csv_cell(value: Any) -> str:
    if value is None:
        return ''
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list):
        return ' '.join(repr(float(v)) for v in value)
    return str(value)


def run_sweep(spec: SweepSpec | Sequence[RunSpec], *, backend: Backend | None = None,
              runner: MemberRunner | None = None, progress: Progress | bool | None = None,
              stream: IO[str] | None = None) -> SweepTable:
    """Run every member of ``spec`` on ``backend`` (default: a pool on every core).

    ``runner``: how a task runs its chunk of members; default
    :func:`gastro_sim.sweep_ensemble.run_members_ensemble` (the chunk in ensembles),
    :func:`run_members` runs each member alone with ``run_batch``. Both give the same rows.

    ``spec``: a loaded :class:`SweepSpec`, or a plain list of members (the table then names
    its setting columns from the members). ``progress``: a :class:`Progress`, ``True`` for one
    on ``stream`` (default stderr), ``False``/``None`` for none.
    """
    backend = backend if backend is not None else PoolBackend()
    if runner is None:
        runner = run_members_ensemble
    if isinstance(spec, SweepSpec):
        members = spec.members
        info = {'name': spec.name, 'duration_s': spec.duration_s, 'skip_s': spec.skip_s,
                'main_figure': spec.main_figure, 'plot_against': spec.plot_against}
    else:
        members = tuple(spec)
        first = members[0] if members else None
        info = {'name': 'sweep', 'duration_s': first.duration_s if first else 0.0,
                'skip_s': first.skip_s if first else 0.0}
    indices = [member.index for member in members]
    if len(set(indices)) != len(indices):
        raise ValueError('sweep members must have distinct indices')
    if progress is True:
        progress = Progress(len(members), stream=stream or sys.stderr,
                            label=str(info['name']))
    rows: dict[int, SweepRow] = {}
    missing = 'the backend returned no row'
    stream_of_rows = backend.rows(members, runner)
    try:
        for row in stream_of_rows:
            rows[row.index] = row
            if progress:
                progress.update(len(rows), failed=sum(not r.ok for r in rows.values()))
    except KeyboardInterrupt:
        stream_of_rows.close()
        missing = 'the sweep was interrupted before this run finished'
        raise SweepInterrupted(_table(spec, members, rows, missing, info)) from None
    finally:
        if progress:
            progress.finish()
    return _table(spec, members, rows, missing, info)


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: ``table`` holds the rows done, the others failed as interrupted."""

    def __init__(self, table: SweepTable) -> None:
        super().__init__(f'sweep interrupted: {len(table.failed)} of {len(table.rows)} rows '
                         'not done')
        self.table = table


def _table(spec: SweepSpec | Sequence[RunSpec], members: Sequence[RunSpec],
           rows: dict[int, SweepRow], missing: str, info: dict[str, Any]) -> SweepTable:
    ordered = tuple(rows.get(member.index) or failed_row(member, missing) for member in members)
    variables = _table_variables(spec, ordered)
    segments = [segment.name for segment in members[0].rig.segments] if members else []
    return SweepTable(variables=variables, figures=figure_names(segments), rows=ordered, **info)


def _table_variables(spec: SweepSpec | Sequence[RunSpec],
                     rows: Sequence[SweepRow]) -> tuple[str, ...]:
    if isinstance(spec, SweepSpec):
        return spec.variables
    names: list[str] = []
    for row in rows:
        names += [name for name, _ in row.settings if name not in names]
    return tuple(names)

