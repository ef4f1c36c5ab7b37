"""Batch runs of N rigs at once: :func:`run_batch` for an ensemble, vectorised across members.

Pure module (no rclpy). Every member does exactly what :func:`gastro_sim.batch.run_batch` does
for it alone, in the same order, and gets the same numbers (``test_ensemble.py``: to 1e-12):

* the rigs step together in one :class:`gastro_sim.ensemble.SimulatorEnsemble` (or, with
  ``threads=N``, in N such ensembles of contiguous members, one per thread);
* members that share a controller factory share one controller core built for a *wide* rig: the
  rig's channels repeated once per member (``pa1@0 .. ta3@0, pa1@1, ...``). Every controller
  core works channel by channel (errors, rate filter, law, allocation, line hysteresis), so a
  wide core is G cores side by side in one set of arrays, and the controllers' own code runs
  unchanged (no copy of any law here);
* members that share a reference function share one call per step.

API::

    configs = [config.with_seed(seed) for seed in range(64)]
    results = run_ensemble(rig, configs, partial(make_controller, 'fh_sdre'), reference,
                           duration_s=60.0)          # one BatchResult per member

``controllers`` / ``references``: one callable for every member, or one per member; members
whose callables are the same object are grouped. A controller factory takes a rig and returns a
core (``make_controller(name, rig, config)`` with name and config bound); it is called once per
group with the wide rig.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections.abc import Callable, Sequence

import numpy as np

from gastro_description.rig import Rig
from gastro_description.signals import ReferenceSample
from gastro_sim.batch import BatchError, BatchResult, ControllerCore, wire_time_s
from gastro_sim.config import SimConfig
from gastro_sim.ensemble import SimulatorEnsemble
from gastro_sim.faults import Faults

__all__ = ['ControllerFactory', 'run_ensemble', 'wide_rig']

ControllerFactory = Callable[[Rig], ControllerCore]
Reference = Callable[[float], ReferenceSample]


def wide_rig(rig: Rig, members: int) -> Rig:
    """``rig`` with its channels repeated ``members`` times (names ``<channel>@<member>``)."""
    channels = tuple(dataclasses.replace(channel, name=f'{channel.name}@{m}')
                     for m in range(members) for channel in rig.channels)
    return dataclasses.replace(rig, channels=channels)


def _groups(items: Sequence[object]) -> list[tuple[object, np.ndarray | slice]]:
    """(item, member rows) for each distinct object, in order of first use.

    Rows that are one contiguous range come as a slice: indexing with it makes views, not
    copies (the common case: one controller and one reference for the whole ensemble).
    """
    order: list[object] = []
    members: dict[int, list[int]] = {}
    for m, item in enumerate(items):
        if id(item) not in members:
            order.append(item)
            members[id(item)] = []
        members[id(item)].append(m)
    groups: list[tuple[object, np.ndarray | slice]] = []
    for item in order:
        rows = members[id(item)]
        contiguous = rows == list(range(rows[0], rows[0] + len(rows)))
        groups.append((item, slice(rows[0], rows[0] + len(rows)) if contiguous
                       else np.array(rows)))
    return groups


def _blocks(members: int, shards: int) -> list[tuple[int, int]]:
    """``members`` in at most ``shards`` contiguous blocks of nearly equal size."""
    shards = min(shards, members)
    edges = [members * k // shards for k in range(shards + 1)]
    return list(zip(edges[:-1], edges[1:]))


def _count(rows: np.ndarray | slice) -> int:
    return rows.stop - rows.start if isinstance(rows, slice) else len(rows)


def _per_member(value, members: int, what: str) -> list:
    if callable(value):
        return [value] * members
    values = list(value)
    if len(values) != members:
        raise BatchError(f'{what}: {len(values)} given for {members} members')
    return values


def run_ensemble(rig: Rig, sim_configs: Sequence[SimConfig],
                 controllers: ControllerFactory | Sequence[ControllerFactory],
                 references: Reference | Sequence[Reference], *, duration_s: float,
                 t0_s: float = 0.0, faults: Faults | None = None,
                 metadata: Sequence[dict[str, str]] | dict[str, str] | None = None,
                 threads: int = 1) -> list[BatchResult]:
    """Run every member for ``duration_s`` of simulated time (see the module docstring).

    ``threads``: split the members into this many contiguous blocks, each run as an ensemble of
    its own in a thread of its own (the compiled rig step and controller tick release the GIL,
    so the blocks' arithmetic overlaps; no step waits for another block). Members are
    independent, so the numbers do not depend on it. With threads > 1 the reference functions
    are called from several threads: they must not keep state between calls (the sequencer's
    do not), and each block builds its own controller cores from the factories.
    """
    if not (isinstance(threads, int) and threads >= 1):
        raise BatchError(f'threads must be an integer >= 1, got {threads!r}')
    members = len(sim_configs)
    if threads == 1 or members < 2:
        return _run_block(rig, sim_configs, controllers, references, duration_s=duration_s,
                          t0_s=t0_s, faults=faults, metadata=metadata)
    blocks = _blocks(members, threads)
    results: list[list[BatchResult] | None] = [None] * len(blocks)
    errors: list[BaseException | None] = [None] * len(blocks)

    def part(values, start: int, stop: int):
        return values if callable(values) or isinstance(values, dict) or values is None \
            else list(values)[start:stop]

    def run(index: int) -> None:
        start, stop = blocks[index]
        try:
            results[index] = _run_block(
                rig, list(sim_configs)[start:stop], part(controllers, start, stop),
                part(references, start, stop), duration_s=duration_s, t0_s=t0_s,
                faults=faults, metadata=part(metadata, start, stop))
        except BaseException as exc:     # raised in the caller's thread below
            errors[index] = exc

    workers = [threading.Thread(target=run, args=(index,), name=f'ensemble-shard-{index}',
                                daemon=True) for index in range(1, len(blocks))]
    for worker in workers:
        worker.start()
    run(0)
    for worker in workers:
        worker.join()
    for error in errors:
        if error is not None:
            raise error
    return [result for block in results for result in block]


def _run_block(rig: Rig, sim_configs: Sequence[SimConfig],
               controllers: ControllerFactory | Sequence[ControllerFactory],
               references: Reference | Sequence[Reference], *, duration_s: float,
               t0_s: float, faults: Faults | None,
               metadata: Sequence[dict[str, str]] | dict[str, str] | None
               ) -> list[BatchResult]:
    """:func:`run_ensemble` in the calling thread: every member in one ensemble."""
    members = len(sim_configs)
    if members == 0:
        raise BatchError('run_ensemble needs at least one member')
    dt = sim_configs[0].step_s
    if not (math.isfinite(duration_s) and duration_s >= dt):
        raise BatchError(f'duration_s must be at least one step ({dt} s), got {duration_s!r}')
    steps = int(round(duration_s / dt))
    factories = _per_member(controllers, members, 'controllers')
    reference_of = _per_member(references, members, 'references')
    ensemble = SimulatorEnsemble(rig, sim_configs, faults=faults, t0_s=t0_s)
    channels = len(rig.channels)
    controller_groups = []
    for factory, rows in _groups(factories):
        core = factory(wide_rig(rig, _count(rows)))
        controller_groups.append((core, rows))
    reference_groups = _groups(reference_of)
    shape = (steps, members, channels)
    t = np.empty(steps)
    arrays = {name: np.empty(shape) for name in (
        'reference', 'measured', 'true', 'force', 'pressure', 'vacuum', 'chamber')}
    ref_pos = np.empty((members, channels))
    ref_vel = np.empty((members, channels))
    ref_acc = np.empty((members, channels))
    force = np.empty((members, channels))
    pressure = np.empty((members, channels))
    vacuum = np.empty((members, channels))
    previous_stamp_s: float | None = None
    for k in range(steps):
        t_k = ensemble.t_s
        stamp_s = wire_time_s(t_k)
        # On the wire the displacement is sensor_msgs/Range.range, a float32.
        measured, available = ensemble.wire_positions()
        for reference, rows in reference_groups:
            sample = reference(stamp_s)
            ref_pos[rows] = sample.position_m
            ref_vel[rows] = sample.velocity_m_s
            ref_acc[rows] = sample.acceleration_m_s2
        tick_dt = 0.0 if previous_stamp_s is None else stamp_s - previous_stamp_s
        previous_stamp_s = stamp_s
        sample_times = np.where(available, stamp_s, np.nan)
        for core, rows in controller_groups:
            group_ref = ReferenceSample(stamp_s, ref_pos[rows].reshape(-1),
                                        ref_vel[rows].reshape(-1), ref_acc[rows].reshape(-1))
            out = core.update(stamp_s, tick_dt, measured[rows].reshape(-1), group_ref,
                              sample_times_s=sample_times[rows].reshape(-1))
            width = _count(rows) * channels
            for what, values, target in (('force_n', out.force_n, force),
                                         ('pressure_cmd_pa', out.pressure_cmd_pa, pressure),
                                         ('vacuum_cmd_pa', out.vacuum_cmd_pa, vacuum)):
                if np.shape(values) != (width,):
                    raise BatchError(f'controller returned {what} of shape {np.shape(values)}, '
                                     f'expected ({width},)')
                target[rows] = np.reshape(values, (_count(rows), channels))
        true_position, chamber = ensemble.true_positions()
        t[k] = t_k
        arrays['reference'][k] = ref_pos
        arrays['measured'][k] = measured
        arrays['true'][k] = true_position
        arrays['force'][k] = force
        arrays['pressure'][k] = pressure
        arrays['vacuum'][k] = vacuum
        arrays['chamber'][k] = chamber
        ensemble.step(t_k, dt, pressure, vacuum)
    extra = _per_member(metadata, members, 'metadata') if isinstance(metadata, (list, tuple)) \
        else [metadata or {}] * members
    results = []
    for m, config in enumerate(sim_configs):
        info = {'seed': str(config.seed), 'step_s': repr(dt),
                'food_volume_m3': repr(config.food.volume_m3), 'sim_file': config.source}
        info.update(extra[m])
        results.append(BatchResult(
            channel_names=rig.channel_names,
            channel_segments=tuple(c.segment for c in rig.channels),
            t_s=t.copy(), **{f'{name}': arrays[key][:, m].copy() for name, key in (
                ('reference_m', 'reference'), ('measured_m', 'measured'), ('true_m', 'true'),
                ('force_n', 'force'), ('pressure_cmd_pa', 'pressure'),
                ('vacuum_cmd_pa', 'vacuum'), ('chamber_pressure_pa', 'chamber'))},
            metadata=info))
    return results
