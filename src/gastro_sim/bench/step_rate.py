#!/usr/bin/env python3
"""How fast the simulated rig steps, against real time and the goals (``make bench`` runs it).

    python src/gastro_sim/bench/step_rate.py [--seconds 10] [--members 64] [--ensemble-seconds 60]
                                             [--threads N]

Prints, all measured in this one run, each beside the real-time budget (one 5 ms step per 5 ms)
and beside issue 13's goal as ratios (above 1 = faster than real time / better than the goal):

* the plant's ROS2 step alone: the dense reference (69x69 LU, gastro_sim.plant), the structured
  step in numpy and compiled (gastro_sim.fast_plant), and their ratio;
* one batch run (run_batch: plant + sensor model + actuation rules and motion check + controller
  core + reference, recording included; in compiled runs of steps, gastro_sim.run_kernel) with
  PD and FH-SDRE: CPU per step against real time and against the goal (50 us, 100x real time);
  FH-SDRE stepped from Python for comparison, where that loop's time goes per component, and
  how much of the compiled run is inside its compiled calls;
* an ensemble of N members (run_ensemble, PD and FH-SDRE, one seed each; in compiled runs of
  steps, gastro_sim.run_kernel), in one thread and in ``--threads`` shards at once (one per
  core by default), and FH-SDRE in one thread step by step from Python for comparison: the
  aggregate simulated seconds per wall second against the goal (2,000 simulated s per s) and
  per CPU second, and where an ensemble step goes. The ensemble runs last 60 s (the issue's
  studies are of 60 s runs), so the set-up of the rigs and cores (once per run) counts as much
  as it does in such a study.

The machine is shared (two cores, other sessions' load): the CPU time of this process
(process_time) is the figure that depends least on the others, and the one the single-run goal
is compared with; the ensemble goal is per wall second, which only an idle machine shows (the
load average is printed first).
"""

from __future__ import annotations

import argparse
import os
import time
from functools import partial

import numpy as np

from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_sim import fast_plant
from gastro_sim.batch import run_batch, sequencer_reference, wire_time_s
from gastro_sim.config import load_sim_config
from gastro_sim.ensemble_batch import compiled_runs, run_ensemble
from gastro_sim.fast_plant import PlantArrays
from gastro_sim.plant import PlantInputs, rosenbrock2_step
from gastro_sim.simulator import Simulator

#: issue 13's goals: one run <= 50 us CPU per 5 ms step (100x real time); an ensemble of 64
#: >= 2,000 simulated seconds per second
GOAL_STEP_S = 50e-6
GOAL_ENSEMBLE_RATE = 2000.0


class Clock:
    """Wall and CPU seconds since start."""

    def __init__(self) -> None:
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def read(self) -> tuple[float, float]:
        return time.perf_counter() - self.wall, time.process_time() - self.cpu


def line(label: str, wall_s: float, cpu_s: float, steps: int, dt: float, *,
         per: str = 'step') -> None:
    per_wall, per_cpu = wall_s / steps, cpu_s / steps
    print(f'{label:<34} {per_wall * 1e6:8.1f} us/{per} wall {per_cpu * 1e6:8.1f} us cpu   '
          f'budget {dt * 1e6:g} us   ratio {dt / per_wall:7.1f}x real time '
          f'({dt / per_cpu:.1f}x on cpu)')


def plant_steps(rig, config, steps: int) -> None:
    sim = Simulator(rig, config)
    plant = sim.plant
    c = len(rig.channels)
    u = PlantInputs(np.full(c, 6e4), np.zeros(c), np.full(c, 20.0), np.full(c, 20.0),
                    np.ones(c, dtype=bool), np.zeros(c))
    stacked = np.ascontiguousarray(np.stack([
        u.pressure_setpoint_pa, u.vacuum_setpoint_pa, u.pressure_rate_per_s,
        u.vacuum_rate_per_s, u.line_is_pressure.astype(float), u.leak_rate_per_s])[:, None, :])
    arrays = PlantArrays.stack([plant.params])
    dt = config.step_s
    linear = plant.linear_jacobian(u)
    cases = {
        'plant step, dense LU (reference)': lambda y: rosenbrock2_step(plant, y, u, dt,
                                                                        linear_part=linear),
        'plant step, structured': lambda y: fast_plant.ros2_step_members(
            y[None, :], dt, arrays, stacked)[0],
    }
    per = {}
    for label, step in cases.items():
        y = plant.rest_state()
        step(y)                                      # compile / warm up outside the clock
        clock = Clock()
        for _ in range(steps):
            y = step(y)
        wall, cpu = clock.read()
        per[label] = cpu / steps
        line(label, wall, cpu, steps, dt)
    reference = per['plant step, dense LU (reference)']
    for label, cost in per.items():
        if 'reference' not in label:
            print(f'  {label}: {reference / cost:.1f}x faster than the dense step (cpu)')


def components(rig, config, reference, steps: int) -> None:
    """run_batch's loop stepped from Python (``compiled=False``) with a clock around each part
    (FH-SDRE)."""
    sim = Simulator(rig, config)
    controller = make_controller('fh_sdre', rig)
    label = ('rig step (fused: safety core, regulators, plant, sensors)'
             if sim.ensemble.fused else 'rig step (numpy engine)')
    parts = dict.fromkeys(('measure (wire positions)', 'reference', 'controller core', label),
                          0.0)
    dt = config.step_s
    previous = None
    total = time.process_time()
    for _ in range(steps):
        t_k = sim.t_s
        stamp = wire_time_s(t_k)
        c0 = time.process_time()
        measured, available = sim.wire_positions()
        c1 = time.process_time()
        ref = reference(stamp)
        c2 = time.process_time()
        out = controller.update(stamp, 0.0 if previous is None else stamp - previous, measured,
                                ref, sample_times_s=np.where(available, stamp, np.nan))
        previous = stamp
        c3 = time.process_time()
        sim.step(t_k, dt, out.pressure_cmd_pa, out.vacuum_cmd_pa)
        c4 = time.process_time()
        for key, value in zip(parts, (c1 - c0, c2 - c1, c3 - c2, c4 - c3)):
            parts[key] += value
    total = time.process_time() - total
    print(f'where one FH-SDRE batch step stepped from Python goes (cpu, {steps} steps; '
          'process_time resolution blurs single parts, their sum is exact):')
    for key, value in parts.items():
        print(f'  {key:<58} {value / steps * 1e6:8.1f} us')
    print(f'  {"(loop)":<58} {(total - sum(parts.values())) / steps * 1e6:8.1f} us')


def compiled_parts(label: str, run, steps: int) -> None:
    """Where ``run()``'s CPU goes: inside the compiled runs of steps, and the rest."""
    from gastro_sim import ensemble_batch

    if not ensemble_batch.compiled_runs():
        print(f'{label}: no compiled runs (numba off)')
        return
    inside = [0.0]
    real_run_of = ensemble_batch._run_of

    def timed_run_of(tick):
        real = real_run_of(tick)

        def timed(*arguments):
            start = time.process_time()
            y = real(*arguments)
            inside[0] += time.process_time() - start
            return y
        return timed

    ensemble_batch._run_of = timed_run_of
    try:
        total = time.process_time()
        run()
        total = time.process_time() - total
    finally:
        ensemble_batch._run_of = real_run_of
    print(f'where {label} goes (cpu, {steps} steps):')
    print(f'  {"compiled runs (controller tick, rig step, recording)":<70} '
          f'{inside[0] / steps * 1e6:8.1f} us')
    print(f'  {"the rest (rigs and cores built, reference and clocks ahead, results)":<70} '
          f'{(total - inside[0]) / steps * 1e6:8.1f} us')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=10.0, help='simulated seconds per case')
    parser.add_argument('--members', type=int, default=64, help='ensemble size')
    parser.add_argument('--ensemble-seconds', type=float, default=60.0,
                        help='simulated seconds of the ensemble run')
    parser.add_argument('--threads', type=int, default=os.cpu_count() or 1,
                        help='also run the ensemble in this many shards at once (default: one '
                             'per core; run_ensemble(threads=...))')
    args = parser.parse_args()
    rig = load_rig()
    config = load_sim_config()
    dt = config.step_s
    steps = int(round(args.seconds / dt))
    print(f'numba compiled step: {fast_plant.compiled()} '
          f'(GASTRO_NUMBA={os.environ.get("GASTRO_NUMBA", "unset")}); '
          f'load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores')
    plant_steps(rig, config, min(steps, 1000))
    reference = sequencer_reference(rig)
    for name in ('pd', 'fh_sdre'):
        run_batch(rig, config, make_controller(name, rig), reference, duration_s=0.1)  # warm
        clock = Clock()
        run_batch(rig, config, make_controller(name, rig), reference, duration_s=args.seconds)
        wall, cpu = clock.read()
        line(f'batch run with {name} ({"compiled runs" if compiled_runs() else "per step"})',
             wall, cpu, steps, dt)
        per_cpu = cpu / steps
        print(f'one run ({name}), all included: {per_cpu * 1e6:.1f} us cpu per {dt * 1e3:g} ms '
              f'step = {dt / per_cpu:.1f}x real time; goal {GOAL_STEP_S * 1e6:g} us '
              f'({dt / GOAL_STEP_S:g}x): ratio {GOAL_STEP_S / per_cpu:.2f} of the goal')
    clock = Clock()
    run_batch(rig, config, make_controller('fh_sdre', rig), reference, duration_s=args.seconds,
              compiled=False)
    wall, cpu = clock.read()
    line('batch run with fh_sdre, step by step from Python', wall, cpu, steps, dt)
    components(rig, config, reference, steps)
    compiled_parts('one FH-SDRE batch step in compiled runs', lambda: run_batch(
        rig, config, make_controller('fh_sdre', rig), reference, duration_s=args.seconds),
        steps)
    members = args.members
    configs = [config.with_seed(seed) for seed in range(members)]
    ensemble_steps = int(round(args.ensemble_seconds / dt))
    simulated = members * args.ensemble_seconds
    threads = sorted({1, args.threads})
    cases = [(name, count, None) for name in ('pd', 'fh_sdre') for count in threads]
    cases.append(('fh_sdre', 1, False))           # the per-step loop, for comparison
    for name, count, compiled in cases:
        factory = partial(make_controller, name)
        options = {'threads': count, 'compiled': compiled}
        run_ensemble(rig, configs, factory, reference, duration_s=0.1, **options)  # warm up
        clock = Clock()
        run_ensemble(rig, configs, factory, reference, duration_s=dt, **options)
        setup_wall, setup_cpu = clock.read()          # building the rigs and the cores
        clock = Clock()
        run_ensemble(rig, configs, factory, reference, duration_s=args.ensemble_seconds,
                     **options)
        wall, cpu = clock.read()
        how = 'step by step from Python' if compiled is False else (
            'compiled runs' if compiled_runs() else 'step by step: no compiled runs')
        label = f'ensemble of {members} ({name}, {count} thread{"s" * (count > 1)}, {how})'
        line(f'{label}, per step', wall, cpu, ensemble_steps, dt)
        print(f'{label}: {simulated / wall:.0f} simulated s per wall s '
              f'({simulated / cpu:.0f} per cpu s); goal {GOAL_ENSEMBLE_RATE:g} per wall s: '
              f'ratio {simulated / wall / GOAL_ENSEMBLE_RATE:.2f} of the goal '
              f'({simulated / cpu / GOAL_ENSEMBLE_RATE:.2f} on cpu time); '
              f'{cpu / ensemble_steps / members * 1e6:.1f} us cpu per member-step; '
              f'setting up the {members} rigs and their controllers (once, included): '
              f'{setup_cpu * 1e3:.0f} ms cpu')
    compiled_parts(f'an FH-SDRE ensemble step of {members}', lambda: run_ensemble(
        rig, configs, partial(make_controller, 'fh_sdre'), reference,
        duration_s=args.ensemble_seconds), ensemble_steps)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
