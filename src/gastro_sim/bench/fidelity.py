#!/usr/bin/env python3
"""The paper's experiments on the simulated rig (batch), printed beside the paper's figures.

Run by hand (minutes):  python src/gastro_sim/bench/fidelity.py [--duration 120] [--skip 60]
                        [--seed 7] [--jobs 2] [--out results.md] [--json runs.json]
                        [--sim-file other_sim.yaml]

Sinusoid and sawtooth (the ``paper`` preset: 0.05 Hz, 4 mm, 6 mm offset, PA -> TA in 60 s) with
FH-SDRE, FL-LQR and PD at the controllers' default gains and options (``ControllerConfig()``:
the paper's Q, S, R, Kp, Kd) plus open loop as the baseline, then the sinusoid with 40, 60,
80 ml of food for the three closed-loop laws. The figures are taken after ``--skip`` seconds,
once the wave runs in every channel (TA starts ~50 s after PA). Nothing here is tuned: the
plant is config/sim.yaml as shipped. Runs are independent and go to ``--jobs`` processes (keep
it at or below the free cores; set OPENBLAS_NUM_THREADS=1, scripts/env.sh does).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.metrics import CONTROL_NORM_DEFINITION, RMSE_DEFINITION
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config

CONTROLLERS = ('fh_sdre', 'fl_lqr', 'pd', 'open_loop')
CLOSED_LOOP = ('fh_sdre', 'fl_lqr', 'pd')
SEGMENTS = ('pa', 'ma', 'ta')
# Table 4 and the sawtooth text: (mean RMSE mm, mean norm, PA, MA, TA RMSE mm).
PAPER_SINE = {'fl_lqr': (1.26, 506.86, 0.69, 1.17, 1.94),
              'fh_sdre': (0.80, 411.39, 0.64, 0.98, 0.77),
              'pd': (2.10, 257.73, 0.64, 1.36, 4.49)}
PAPER_SAW = {'fh_sdre': 0.79, 'fl_lqr': 1.41, 'pd': 1.92}


def _run(job: tuple[str, str, float, float, float, str | None, int | None, str]) -> dict:
    """One batch run -> its figures as plain numbers (picklable, JSON-able)."""
    name, wave, food_ml, duration_s, skip_s, sim_file, seed, plant = job
    rig = load_rig()
    config = load_sim_config(sim_file, plant=plant)
    if seed is not None:
        config = config.with_seed(seed)
    config = config.with_food(food_ml * 1e-6)
    started = time.perf_counter()
    result = run_batch(rig, config, make_controller(name, rig, ControllerConfig()),
                       sequencer_reference(rig, wave=wave), duration_s=duration_s)
    figures = result.figures(skip_s=skip_s)
    wall_s = time.perf_counter() - started
    print(f'  ({name}, {wave}, {food_ml:g} ml: {wall_s:.0f} s wall)', file=sys.stderr,
          flush=True)
    return {'controller': name, 'wave': wave, 'food_ml': food_ml, 'seed': config.seed,
            'mean_rmse_mm': figures.mean_rmse_mm, 'mean_control_norm': figures.mean_control_norm,
            'segment_rmse_mm': dict(figures.segment_rmse_mm),
            'segment_control_norm': dict(figures.segment_control_norm),
            'rmse_mm': dict(figures.rmse_mm), 'control_rms_n': dict(figures.control_rms_n),
            'samples': figures.samples, 'rate_hz': figures.rate_hz, 'wall_s': wall_s}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=120.0)
    parser.add_argument('--skip', type=float, default=60.0)
    parser.add_argument('--seed', type=int, default=None)
    parser.add_argument('--foods-ml', default='0,40,60,80')
    parser.add_argument('--jobs', type=int, default=1, help='parallel processes')
    parser.add_argument('--out', default=None, help='also write the tables here')
    parser.add_argument('--json', default=None, help='write every run\'s figures here')
    parser.add_argument('--sim-file', default=None, help='another plant (default: the shipped)')
    parser.add_argument('--plant', default='nominal', choices=('nominal', 'rig_like'),
                        help='rig_like: config/rig_like.yaml laid over the file')
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error('--jobs must be >= 1')
    foods = [float(v) for v in args.foods_ml.split(',')]
    common = (args.duration, args.skip, args.sim_file, args.seed, args.plant)
    jobs = [(name, wave, 0.0, *common) for wave in ('sinusoid', 'sawtooth')
            for name in CONTROLLERS]
    jobs += [(name, 'sinusoid', food, *common) for name in CLOSED_LOOP
             for food in foods if food != 0.0]
    if args.jobs == 1:
        runs = [_run(job) for job in jobs]
    else:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            runs = list(pool.map(_run, jobs))
    by_key = {(r['controller'], r['wave'], r['food_ml']): r for r in runs}
    seed = runs[0]['seed']

    lines: list[str] = []

    def emit(text: str = '') -> None:
        print(text, flush=True)
        lines.append(text)

    emit(f'seed {seed}, {args.duration:g} s simulated, figures over the last '
         f'{args.duration - args.skip:g} s ({runs[0]["rate_hz"]:g} Hz, '
         f'{runs[0]["samples"]} ticks)')
    emit(f'RMSE: {RMSE_DEFINITION}; norm: {CONTROL_NORM_DEFINITION}; '
         'mean = mean of the three segment means')
    emit()
    emit('Sinusoid (sim | paper)')
    emit('| controller | mean RMSE mm | PA | MA | TA | mean norm | PA norm | MA norm | TA norm '
         '| mean RMS force N |')
    emit('|---|---|---|---|---|---|---|---|---|---|')
    for name in CONTROLLERS:
        r = by_key[(name, 'sinusoid', 0.0)]
        paper = PAPER_SINE.get(name)
        seg, norm = r['segment_rmse_mm'], r['segment_control_norm']

        def beside(value: float, index: int, digits: int = 3) -> str:
            ref = f' \\| {paper[index]:.2f}' if paper else ''
            return f'{value:.{digits}f}{ref}'

        rms = sum(r['control_rms_n'].values()) / len(r['control_rms_n'])
        emit(f'| {name} | {beside(r["mean_rmse_mm"], 0)} | {beside(seg["pa"], 2)} | '
             f'{beside(seg["ma"], 3)} | {beside(seg["ta"], 4)} | '
             f'{beside(r["mean_control_norm"], 1, 1)} | '
             + ' | '.join(f'{norm[s]:.1f}' for s in SEGMENTS) + f' | {rms:.2f} |')
    emit()
    emit('Sawtooth (sim | paper)')
    emit('| controller | mean RMSE mm | PA | MA | TA | mean norm |')
    emit('|---|---|---|---|---|---|')
    for name in CONTROLLERS:
        r = by_key[(name, 'sawtooth', 0.0)]
        ref = f' \\| {PAPER_SAW[name]:.2f}' if name in PAPER_SAW else ''
        seg = r['segment_rmse_mm']
        emit(f'| {name} | {r["mean_rmse_mm"]:.3f}{ref} | '
             + ' | '.join(f'{seg[s]:.3f}' for s in SEGMENTS)
             + f' | {r["mean_control_norm"]:.1f} |')
    emit()
    emit('Food (sinusoid): mean RMSE mm / mean norm per volume')
    emit('| controller | ' + ' | '.join(f'{v:g} ml' for v in foods) + ' |')
    emit('|---|' + '---|' * len(foods))
    for name in CLOSED_LOOP:
        cells = [f'{by_key[(name, "sinusoid", f)]["mean_rmse_mm"]:.3f} / '
                 f'{by_key[(name, "sinusoid", f)]["mean_control_norm"]:.1f}' for f in foods]
        emit(f'| {name} | ' + ' | '.join(cells) + ' |')
    if args.out:
        with open(args.out, 'w', encoding='utf-8') as handle:
            handle.write('\n'.join(lines) + '\n')
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as handle:
            json.dump(runs, handle, indent=1)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
