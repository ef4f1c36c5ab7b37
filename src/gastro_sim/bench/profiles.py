#!/usr/bin/env python3
"""The controller profiles on the paper's sinusoid (batch), printed beside the paper's Table 4.

Run by hand (minutes):  python src/gastro_sim/bench/profiles.py [--duration 60] [--skip 5]
                        [--seed 7] [--jobs 1]

The runs of ``make demo`` (60 s of the established wave, figures after 5 s), in-process: the
``engineered`` profile, and the ``paper`` profile (the laws as printed) in both readings of u
(``newton``, ``kilopascal``), each with its own line rule (Fig. 5c: by the measurement) and with
the force rule instead, to show what the line rule alone does on this plant. The batch runner
drives the same controller core as the node (gastro_sim's lockstep test checks batch == graph).
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.metrics import CONTROL_NORM_DEFINITION, RMSE_DEFINITION
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config

CLOSED_LOOP = ('fh_sdre', 'fl_lqr', 'pd')
# Table 4: mean RMSE (mm), mean control norm
PAPER = {'fh_sdre': (0.80, 411.39), 'fl_lqr': (1.26, 506.86), 'pd': (2.10, 257.73)}
CASES = (('engineered', 'newton', 'profile'),
         ('paper', 'newton', 'profile'), ('paper', 'newton', 'force'),
         ('paper', 'kilopascal', 'profile'), ('paper', 'kilopascal', 'force'))


def _run(job: tuple[str, str, str, str, float, float, int | None]) -> tuple:
    profile, unit, rule, name, duration_s, skip_s, seed = job
    rig = load_rig()
    sim = load_sim_config()
    if seed is not None:
        sim = sim.with_seed(seed)
    config = ControllerConfig(profile=profile, u_unit=unit, switching_rule=rule)
    result = run_batch(rig, sim, make_controller(name, rig, config),
                       sequencer_reference(rig, wave_established=True), duration_s=duration_s)
    figures = result.figures(skip_s=skip_s)
    return (profile, unit, config.line_rule, name, figures.mean_rmse_mm,
            figures.mean_control_norm, dict(figures.segment_rmse_mm))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=60.0)
    parser.add_argument('--skip', type=float, default=5.0)
    parser.add_argument('--seed', type=int, default=None)
    parser.add_argument('--jobs', type=int, default=1, help='parallel processes')
    args = parser.parse_args(argv)
    jobs = [(*case, name, args.duration, args.skip, args.seed)
            for case in CASES for name in CLOSED_LOOP]
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        rows = list(pool.map(_run, jobs))
    print(f'sinusoid (established wave), {args.duration:g} s, figures after {args.skip:g} s')
    header = (f'{"profile":<11} {"u":<10} {"lines":<11} {"law":<8} {"RMSE":>6} {"PA":>5} '
              f'{"MA":>5} {"TA":>5} {"norm":>7} {"paper RMSE":>10} {"paper norm":>10}')
    print(header)
    print('-' * len(header))
    for profile, unit, rule, name, error, norm, segments in rows:
        paper_error, paper_norm = PAPER[name]
        print(f'{profile:<11} {unit:<10} {rule:<11} {name:<8} {error:6.2f} '
              + ' '.join(f'{segments[s]:5.2f}' for s in ('pa', 'ma', 'ta'))
              + f' {norm:7.1f} {paper_error:10.2f} {paper_norm:10.2f}')
    print(f'RMSE in mm: {RMSE_DEFINITION}')
    print(f'norm: {CONTROL_NORM_DEFINITION} (N, 200 Hz)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
