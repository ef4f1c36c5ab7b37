"""Batch runs of N rigs at once: :func:`run_batch` for an ensemble, vectorised across members.

Pure module (no rclpy). Every member does exactly what :func:`gastro_sim.batch.run_batch` does
for it alone, in the same order, and gets the same numbers (``test_ensemble.py``: to 1e-12):

* the rigs step together in :class:`gastro_sim.ensemble.SimulatorEnsemble` objects: with compiled
  runs of steps (:mod:`gastro_sim.run_kernel`: the controller tick, the fused rig step and the
  recording in one compiled loop), one ensemble per (controller factory, reference) pair, as
  a compiled run serves one core and one reference; stepped from Python, one ensemble of all
  (``threads=N``: N blocks of contiguous members). The ensembles run in turn or on ``threads``
  threads at once;
* members of one ensemble that share a controller factory share one controller core built for
  a *wide* rig: the rig's channels repeated once per member (``pa1@0 .. ta3@0, pa1@1, ...``).
  Every controller core works channel by channel (errors, rate filter, law, allocation, line
  hysteresis), so a wide core is G cores side by side in one set of arrays, and the
  controllers' own code runs unchanged (no copy of any law here);
* members that share a reference function share one call per step.

API::

    configs = [config.with_seed(seed) for seed in range(64)]
    results = run_ensemble(rig, configs, partial(make_controller, 'fh_sdre'), reference,
                           duration_s=60.0)          # one BatchResult per member

``controllers`` / ``references``: one callable for every member, or one per member; members
whose callables are the same object are grouped. A controller factory takes a rig and returns a
core (``make_controller(name, rig, config)`` with name and config bound); it is called once per
ensemble and group, with the wide rig.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections.abc import Callable, Sequence
from functools import partial

import numpy as np

from gastro_description.rig import Rig
from gastro_description.signals import ReferenceSample
from gastro_sim import run_kernel, step_kernel
from gastro_sim.batch_result import BatchError, BatchResult, ControllerCore, wire_time_s
from gastro_sim.config import SimConfig, load_sim_config
from gastro_sim.ensemble import (
    SimulatorEnsemble,
    check_shared_schedule,
    fused_possible,
    fused_step,
)
from gastro_sim.faults import Faults

__all__ = ['ControllerFactory', 'compiled_runs', 'run_ensemble', 'warm_up', 'wide_rig']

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
                 threads: int = 1, compiled: bool | None = None) -> list[BatchResult]:
    """Run every member for ``duration_s`` of simulated time (see the module docstring).

    ``threads``: run the ensembles below on this many threads at once (the compiled runs, the
    fused rig step and the controller tick release the GIL, so their arithmetic overlaps; no
    step waits for another ensemble). Members are independent, so the numbers do not depend on
    how they are split. With threads > 1 the reference functions are called from several
    threads: they must not keep state between calls (the sequencer's do not), and each
    ensemble builds its own controller cores from the factories.

    ``compiled``: run the steps in compiled runs of steps (:mod:`gastro_sim.run_kernel`;
    default: whenever it can: the fused rig step is there and the cores tick compiled, see
    :meth:`gastro_control.controllers.Controller.kernel_arguments`), or step by step from
    Python (False; the same numbers). The reference must be a function of time alone: compiled
    runs sample it up to 256 steps ahead. A compiled run serves one controller core and one
    reference, so the members that share a factory and a reference run as an ensemble of their
    own (one per pair, in turn or on the threads); without compiled runs all members are one
    ensemble, split into ``threads`` contiguous blocks. True when a run cannot be compiled is
    a :class:`BatchError`.
    """
    if not (isinstance(threads, int) and threads >= 1):
        raise BatchError(f'threads must be an integer >= 1, got {threads!r}')
    configs = list(sim_configs)
    members = len(configs)
    if members == 0:
        raise BatchError('run_ensemble needs at least one member')
    factories = _per_member(controllers, members, 'controllers')
    reference_of = _per_member(references, members, 'references')
    extra = (_per_member(metadata, members, 'metadata') if isinstance(metadata, (list, tuple))
             else [metadata or {}] * members)
    jobs = _jobs(rig, configs, factories, reference_of, threads=threads, compiled=compiled)
    results: list[BatchResult | None] = [None] * members

    def run(job: list[int]) -> None:
        done = _run_block(rig, [configs[m] for m in job], [factories[m] for m in job],
                          [reference_of[m] for m in job], duration_s=duration_s, t0_s=t0_s,
                          faults=faults, metadata=[extra[m] for m in job], compiled=compiled)
        for m, result in zip(job, done):
            results[m] = result

    workers = min(threads, len(jobs))
    if workers == 1:
        for job in jobs:
            run(job)
        return results
    # each thread takes the next job until none is left; the first error is raised here
    pending = list(reversed(jobs))
    lock = threading.Lock()
    errors: list[BaseException] = []

    def worker() -> None:
        while True:
            with lock:
                if errors or not pending:
                    return
                job = pending.pop()
            try:
                run(job)
            except BaseException as exc:     # raised in the caller's thread below
                with lock:
                    errors.append(exc)

    shards = [threading.Thread(target=worker, name=f'ensemble-shard-{index}', daemon=True)
              for index in range(1, workers)]
    for shard in shards:
        shard.start()
    worker()
    for shard in shards:
        shard.join()
    if errors:
        raise errors[0]
    return results


def _jobs(rig: Rig, configs: list[SimConfig], factories: list, reference_of: list, *,
          threads: int, compiled: bool | None) -> list[list[int]]:
    """The members in the ensembles they run in (member indices, in order).

    With compiled runs, members that share a controller factory and a reference are an
    ensemble of their own (a compiled run serves one core and one reference): as many
    ensembles as pairs (members are independent; each member's numbers do not change). One
    such ensemble, or all members when runs are stepped from Python (numba off, the rig-like
    effects on: then one ensemble of all steps every core at once, which costs less than one
    Python step per pair), is split into ``threads`` contiguous blocks instead.
    """
    members = len(configs)
    pairs: dict[tuple[int, int], list[int]] = {}
    if compiled_runs() and compiled is not False and fused_possible(rig, configs):
        for m in range(members):
            pairs.setdefault((id(factories[m]), id(reference_of[m])), []).append(m)
    if len(pairs) > 1:
        check_shared_schedule(configs)      # what one ensemble of them all would refuse
        return list(pairs.values())
    return [list(range(start, stop)) for start, stop in _blocks(members, threads)]


def _run_block(rig: Rig, sim_configs: list[SimConfig], factories: list[ControllerFactory],
               reference_of: list[Reference], *, duration_s: float, t0_s: float,
               faults: Faults | None, metadata: list[dict[str, str]],
               compiled: bool | None) -> list[BatchResult]:
    """:func:`run_ensemble`'s members of one ensemble (each given its factory, reference and
    metadata), in the calling thread."""
    members = len(sim_configs)
    dt = sim_configs[0].step_s
    if not (math.isfinite(duration_s) and duration_s >= dt):
        raise BatchError(f'duration_s must be at least one step ({dt} s), got {duration_s!r}')
    steps = int(round(duration_s / dt))
    ensemble = SimulatorEnsemble(rig, sim_configs, faults=faults, t0_s=t0_s)
    channels = len(rig.channels)
    controller_groups = []
    for factory, rows in _groups(factories):
        core = factory(wide_rig(rig, _count(rows)))
        controller_groups.append((core, rows))
    reference_groups = _groups(reference_of)
    # member by member: each member's series is one contiguous block (its result's arrays are
    # views of it, no copy)
    shape = (members, steps, channels)
    t = np.empty(steps)
    arrays = {name: np.empty(shape) for name in (
        'reference', 'measured', 'true', 'force', 'pressure', 'vacuum', 'chamber')}
    plan, refusal = _compiled_plan(ensemble, controller_groups, reference_groups, members)
    if compiled and plan is None:
        raise BatchError(f'compiled=True, but this run cannot be compiled: {refusal}')
    if plan is not None and compiled is not False:
        _run_compiled(ensemble, plan, reference_groups[0][0], steps, dt, t, arrays)
    else:
        _run_stepwise(ensemble, controller_groups, reference_groups, steps, dt, t, arrays)
    results = []
    for m, config in enumerate(sim_configs):
        info = {'seed': str(config.seed), 'step_s': repr(dt),
                'food_volume_m3': repr(config.food.volume_m3), 'sim_file': config.source}
        info.update(metadata[m])
        results.append(BatchResult(
            channel_names=rig.channel_names,
            channel_segments=tuple(c.segment for c in rig.channels),
            t_s=t.copy(), **{f'{name}': arrays[key][m] for name, key in (
                ('reference_m', 'reference'), ('measured_m', 'measured'), ('true_m', 'true'),
                ('force_n', 'force'), ('pressure_cmd_pa', 'pressure'),
                ('vacuum_cmd_pa', 'vacuum'), ('chamber_pressure_pa', 'chamber'))},
            metadata=info))
    return results


def _run_stepwise(ensemble: SimulatorEnsemble, controller_groups, reference_groups,
                  steps: int, dt: float, t: np.ndarray, arrays: dict[str, np.ndarray], *,
                  schedule: list[tuple[float, Faults]] | None = None) -> None:
    """The run step by step from Python: what :func:`_run_compiled` does in compiled runs, and
    the one per-step loop of both runners (run_batch runs its rig's one-member ensemble here).
    ``schedule``: (time, faults) pairs, sorted, applied (and popped) when the run reaches
    each time."""
    members, channels = ensemble.members, len(ensemble.channel_names)
    ref_pos = np.empty((members, channels))
    ref_vel = np.empty((members, channels))
    ref_acc = np.empty((members, channels))
    force = np.empty((members, channels))
    pressure = np.empty((members, channels))
    vacuum = np.empty((members, channels))
    sample_rows = np.empty((3, channels))
    previous_stamp_s: float | None = None
    # arrays['contact'] (when there): each channel's sample push on its sensed RiSPA, and what
    # a core with a force sensor (``sense_contact_force``) reads before its tick
    contact = arrays.get('contact')
    if contact is not None:
        sensed = np.array([channel.sensed_rispa - 1 for channel in ensemble.rig.channels])
        true_contact = np.zeros((members, channels))
    for k in range(steps):
        t_k = ensemble.t_s
        stamp_s = wire_time_s(t_k)
        while schedule and schedule[0][0] <= t_k + 1e-9:
            ensemble.set_faults(schedule.pop(0)[1])
        # On the wire the displacement is sensor_msgs/Range.range, a float32.
        measured, available = ensemble.wire_positions()
        for reference, rows in reference_groups:
            _reference_rows(reference(stamp_s), channels, sample_rows)
            ref_pos[rows] = sample_rows[0]
            ref_vel[rows] = sample_rows[1]
            ref_acc[rows] = sample_rows[2]
        tick_dt = 0.0 if previous_stamp_s is None else stamp_s - previous_stamp_s
        previous_stamp_s = stamp_s
        sample_times = np.where(available, stamp_s, np.nan)
        for core, rows in controller_groups:
            group_ref = ReferenceSample(stamp_s, ref_pos[rows].reshape(-1),
                                        ref_vel[rows].reshape(-1), ref_acc[rows].reshape(-1))
            sense = getattr(core, 'sense_contact_force', None) if contact is not None else None
            if sense is not None:
                sense(true_contact[rows].reshape(-1))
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
        arrays['reference'][:, k] = ref_pos
        arrays['measured'][:, k] = measured
        arrays['true'][:, k] = true_position
        arrays['force'][:, k] = force
        arrays['pressure'][:, k] = pressure
        arrays['vacuum'][:, k] = vacuum
        arrays['chamber'][:, k] = chamber
        ensemble.step(t_k, dt, pressure, vacuum)
        if contact is not None:
            true_contact = ensemble.true_state().contact_force_n[:, sensed]
            contact[:, k] = true_contact


#: steps per compiled call: the reference and the clocks are made ahead for this many
_CHUNK_STEPS = 256


def _compiled_plan(ensemble: SimulatorEnsemble, controller_groups, reference_groups,
                   members: int) -> tuple[tuple | None, str]:
    """((core, its kernel arguments), '') when :func:`_run_compiled` can run this block, else
    (None, why not: the law named when the controller core is the reason)."""
    if not compiled_runs():
        return None, 'the compiled run loop is off (numba missing or GASTRO_NUMBA=0)'
    if not ensemble.fused:
        return None, 'it needs the fused rig step'
    if len(controller_groups) != 1 or len(reference_groups) != 1:
        return None, 'it needs one controller core and one reference for every member'
    core, rows = controller_groups[0]
    if _count(rows) != members:
        return None, 'it needs one controller core for every member'
    if not callable(getattr(core, 'kernel_arguments', None)):
        return None, f'the controller core {type(core).__name__} has no compiled tick'
    t_s = wire_time_s(ensemble.t_s)
    arguments = core.kernel_arguments(t_s)
    if arguments is None:
        refusal = getattr(core, 'kernel_refusal', None)
        return None, (refusal(t_s) if callable(refusal) else None) or \
            f'the controller core {type(core).__name__} cannot tick compiled now'
    return (core, arguments), ''


def _run_compiled(ensemble: SimulatorEnsemble, plan: tuple, reference: Reference, steps: int,
                  dt: float, t: np.ndarray, arrays: dict[str, np.ndarray]) -> None:
    """:func:`_run_stepwise` in compiled runs of :data:`_CHUNK_STEPS` steps (run_kernel)."""
    core, (tick, *controller_arguments) = plan
    run = _run_of(tick)
    members, channels = ensemble.members, len(ensemble.channel_names)
    size = members * channels
    out = np.zeros((5, size))
    flags = np.zeros((2, size), dtype=bool)
    controller = (*controller_arguments, out, flags, *(np.empty(size) for _ in range(4)))
    record = (t, *(arrays[name] for name in (
        'reference', 'measured', 'true', 'force', 'pressure', 'vacuum', 'chamber')))
    substeps, reads = ensemble.fused_plan(dt)
    safety = ensemble.safety
    motion = safety.motion_check
    enabled = motion is not None and bool(motion.enabled)
    result = np.zeros(3, dtype=np.int64)
    t_next = ensemble.t_s
    ticked = False
    failure: Exception | None = None
    for first in range(0, steps, _CHUNK_STEPS):
        count = min(_CHUNK_STEPS, steps - first)
        t_s, stamp_s, follow = np.empty(count), np.empty(count), np.zeros(count)
        ref = np.empty((3, count, channels))
        # what the per-step loop does before each step's compiled calls, ahead
        for j in range(count):
            t_s[j] = t_next
            stamp = wire_time_s(t_next)
            stamp_s[j] = stamp
            try:
                _reference_rows(reference(stamp), channels, ref[:, j])
            except Exception as exc:      # raised after the steps before it, as the loop does
                failure, count = exc, j
                break
            safety.advance_clock(t_next)
            if motion is not None:
                follow[j] = motion.advance_clock(t_next)
            t_next = t_next + dt
        start = 0
        while start < count:
            ensemble.fused_make_room(reads, command=True)
            head, middle, tail = ensemble.fused_run_arguments()
            y = run(start, count, first, dt, substeps, reads, enabled, t_s, stamp_s, follow,
                     ref[0], ref[1], ref[2], controller, head, middle,
                     ensemble.fused_plant_state, tail, record, result)
            stopped, code = int(result[run_kernel.R_STOPPED_AT]), int(result[run_kernel.R_CODE])
            ticked = ticked or stopped > start or code == run_kernel.STOP_BAD_STATE
            if code == run_kernel.STOP_BAD_STATE:
                # (the clock then stands where the per-step loop stands when that step raises)
                ensemble.fused_done(y, float(t_s[stopped]), dt, substeps)   # raises
            if stopped > start:
                ensemble.fused_done(y, float(t_s[stopped - 1]), dt, substeps)
            if code == run_kernel.STOP_CONTROLLER:
                core.kernel_failed(float(stamp_s[stopped]),
                                   int(result[run_kernel.R_CONTROLLER_STATUS]))
            if stopped == start and code != run_kernel.STOP_DONE:
                # (room was made just before: a call that cannot take one step is a bug)
                raise RuntimeError(f'compiled run stuck at step {first + start}: '
                                   f'{run_kernel.STOP_NAMES[code]}')
            start = stopped
        if failure is not None:
            break
    if ticked:
        core.kernel_ticked(out, flags)
    if failure is not None:
        raise failure


def _reference_rows(sample: ReferenceSample, channels: int, rows: np.ndarray) -> None:
    """A reference sample's position, velocity and acceleration into ``rows`` (3, channels);
    a field without one value per channel is refused as the controller core refuses it.

    Called once a step (ahead, for the compiled runs): the common case, three float arrays of
    the right shape, costs three shape reads and three row copies (measured: ~5 us a step
    less than ``np.shape`` on each and the error's import on every call)."""
    shape = (channels,)
    fields = (sample.position_m, sample.velocity_m_s, sample.acceleration_m_s2)
    for row, values in enumerate(fields):
        if not (type(values) is np.ndarray and values.shape == shape) and \
                np.shape(values) != shape:
            from gastro_control.controllers import ControllerInputError

            name = ('reference position', 'reference velocity', 'reference acceleration')[row]
            raise ControllerInputError(f'{name} must have one value per channel ({channels}), '
                                       f'got {np.shape(values)}')
        rows[row] = values


#: the compiled run loop of each law's compiled controller tick, made on first use
_RUNS: dict[object, object] = {}


def _run_of(tick):
    """:func:`gastro_sim.run_kernel.run_loops` over the controller tick ``tick`` (one law's,
    :func:`gastro_control.controllers.compiled_tick`) and the fused rig step, compiled under
    its own name (its own disk cache), or loaded from that cache."""
    run = _RUNS.get(tick)
    if run is not None:
        return run
    from gastro_description.kernels import (
        drop_stale_cache,
        load_numba,
        numpy_rounding_jit,
        renamed,
        with_globals,
    )

    name = tick.py_func.__qualname__.removeprefix('controller_tick_loops__')
    # nogil: run_ensemble's blocks run in threads at once
    run = numpy_rounding_jit(load_numba(), nogil=True)(renamed(with_globals(
        run_kernel.run_loops, _tick=tick, _step=fused_step()), f'run_loops__{name}'))
    # its cache must go when any part it compiles in changed (numba looks at one file only):
    # the rig step's parts, the controller tick's and the law's
    import inspect
    parts = [*step_kernel.PARTS, 'gastro_control.controllers', 'gastro_control.estimation',
             'gastro_control.allocation', run_kernel.__name__]
    law_files = {inspect.getsourcefile(function) for function in (
        tick.py_func.__globals__['_law_prepare'].py_func,
        tick.py_func.__globals__['_law_step'].py_func)}
    drop_stale_cache(run, sources=[*step_kernel.part_sources(parts), *sorted(law_files)])
    _RUNS[tick] = run
    return run


def compiled_runs() -> bool:
    """Whether run_ensemble can run compiled runs of steps (numba there and wanted)."""
    from gastro_control import controllers

    return controllers.compiled() and fused_step() is not None


def warm_up(*, laws: Sequence[str] | None = None) -> bool:
    """Compile (or load from numba's cache) the simulator's kernels now: one step of one rig,
    and a batch run of two steps.

    ``make build`` calls it, so the first simulated step of a test, a node or a sweep does not
    pay the compile (~6 s of CPU for the plant and the fused step, ~4 s for the batch runners'
    compiled runs; the motion check, filter and controller tick compile at their modules'
    import, ~1-3 s each). ``laws``: the registry laws whose compiled run loops to compile (every
    law when None; ``()`` for the shared kernels only: ``scripts/build.sh`` compiles the laws'
    loops in several processes at once). Returns whether the compiled kernels are in use.
    """
    # (importing the controllers compiles or loads the rig's own kernels the simulator runs)
    from gastro_control.controllers import make_controller
    from gastro_description.rig import load_rig
    from gastro_sim.fast_plant import compiled

    rig = load_rig()
    config = load_sim_config()
    ensemble = SimulatorEnsemble(rig, [config])
    channels = len(rig.channels)
    ensemble.command(0.0, np.full((1, channels), 5e4), np.zeros((1, channels)))
    ensemble.advance(0.0, ensemble.configs[0].step_s)
    # and the compiled runs of steps of the batch runners (gastro_sim.run_kernel, ~4 s)
    hold, rest = np.full(channels, rig.course.neutral_m), np.zeros(channels)
    # (one compiled run loop per law: every law of the registry)
    from gastro_control.registry import LAW_NAMES

    for name in LAW_NAMES if laws is None else laws:
        run_ensemble(rig, [config], partial(make_controller, name),
                     lambda t_s: ReferenceSample(t_s, hold, rest, rest),
                     duration_s=2 * config.step_s)
    return compiled()
