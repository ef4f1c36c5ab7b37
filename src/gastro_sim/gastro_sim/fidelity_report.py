"""Which of the paper's findings the simulator reproduces, per profile and plant (no rclpy).

``python -m gastro_sim.fidelity_report [--seeds 3] [--duration 40] [--skip 5] [--out FILE]``
(``make demo FULL=1`` runs it after the graph runs.)

For each plant (``nominal``; ``rig_like`` with the shipped fit of config/rig_like_fit.yaml for
the newton reading, when there is one) and each controller profile (``engineered``; ``paper``
with u in N), every law runs the paper's sinusoid, the sawtooth and the sinusoid with 40, 60
and 80 ml of food (the established wave: every channel moving from the start), repeated over
seeds (each seed its own plant spread and noise), all members of one ensemble per cell
(``gastro_sim.ensemble_batch``). Each finding of the paper -- every ordering of RMSE and of
effort (control norm) in Table 4, per segment, the sawtooth's ordering, Fig. 10's effort
rising with food and tracking holding with food, PD's TA error -- is scored per seed as the
relative margin (b - a) / max(a, b) of "a < b", and called

* **reproduced**: mean margin > the threshold (5 %; 1 % for the food's effort) and mean - std > 0;
* **opposite**: mean margin < -threshold and mean + std < 0;
* **not reproduced**: otherwise (the two are indistinguishable at the seeds' spread).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial

import numpy as np

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_description.rig import Rig, load_rig
from gastro_sim.batch import sequencer_reference
from gastro_sim.config import SimConfig, load_sim_config
from gastro_sim.ensemble_batch import run_ensemble

__all__ = ['CASES', 'FINDINGS', 'Finding', 'classify', 'main', 'plant_config', 'run_cell']

LAWS = ('fh_sdre', 'fl_lqr', 'pd')
LABEL = {'fh_sdre': 'FH-SDRE', 'fl_lqr': 'FL', 'pd': 'PD'}
SEGMENTS = ('pa', 'ma', 'ta')
#: (case name, wave, food ml)
CASES = (('sine', '', 0.0), ('saw', 'sawtooth', 0.0), ('food40', '', 40.0),
         ('food60', '', 60.0), ('food80', '', 80.0))
CELLS = (('nominal', 'engineered'), ('nominal', 'paper'), ('rig_like', 'engineered'),
         ('rig_like', 'paper'))

Figures = dict  # {case: {law: {'rmse': {seg|mean}, 'norm': {seg|mean}}}} for one seed


@dataclass(frozen=True)
class Finding:
    """The paper says value ``a`` < value ``b`` (each a function of one seed's figures)."""

    group: str
    text: str
    a: Callable[[Figures], float]
    b: Callable[[Figures], float]
    threshold: float = 0.05


def _get(case: str, law: str, what: str, where: str = 'mean') -> Callable[[Figures], float]:
    return lambda f: f[case][law][what][where]


def _findings() -> tuple[Finding, ...]:
    out = []
    # Table 4, sinusoid RMSE: FH-SDRE 0.80 < FL 1.26 < PD 2.10; per segment (PA: FH 0.64 =
    # PD 0.64 < FL 0.69, a tie left out; MA 0.98 < 1.17 < 1.36; TA 0.77 < 1.94 < 4.49)
    pairs = (('fh_sdre', 'fl_lqr'), ('fl_lqr', 'pd'), ('fh_sdre', 'pd'))
    for where in ('mean', 'pa', 'ma', 'ta'):
        for a, b in pairs:
            if where == 'pa' and (a, b) == ('fh_sdre', 'pd'):
                continue
            if where == 'pa' and (a, b) == ('fl_lqr', 'pd'):
                a, b = 'pd', 'fl_lqr'
            out.append(Finding('sinusoid RMSE', f'{where.upper()}: {LABEL[a]} < {LABEL[b]}',
                               _get('sine', a, 'rmse', where), _get('sine', b, 'rmse', where)))
    # PD's error grows toward TA: PA 0.64 < MA 1.36 < TA 4.49
    out.append(Finding('sinusoid RMSE', 'PD: PA < MA', _get('sine', 'pd', 'rmse', 'pa'),
                       _get('sine', 'pd', 'rmse', 'ma')))
    out.append(Finding('sinusoid RMSE', 'PD: MA < TA', _get('sine', 'pd', 'rmse', 'ma'),
                       _get('sine', 'pd', 'rmse', 'ta')))
    # Table 4, effort: PD 257.7 < FH-SDRE 411.4 < FL 506.9, and so in every segment
    for where in ('mean', 'pa', 'ma', 'ta'):
        for a, b in (('pd', 'fh_sdre'), ('fh_sdre', 'fl_lqr')):
            out.append(Finding('sinusoid effort', f'{where.upper()}: {LABEL[a]} < {LABEL[b]}',
                               _get('sine', a, 'norm', where), _get('sine', b, 'norm', where)))
    # sawtooth: FH-SDRE 0.79 < FL 1.41 < PD 1.92
    for a, b in pairs:
        out.append(Finding('sawtooth RMSE', f'{LABEL[a]} < {LABEL[b]}',
                           _get('saw', a, 'rmse'), _get('saw', b, 'rmse')))
    # Fig. 10: the effort rises with food (0 < 40 < 60 < 80 ml); tracking holds
    for law in LAWS:
        for lo, hi in (('sine', 'food40'), ('food40', 'food60'), ('food60', 'food80')):
            ml = {'sine': '0', 'food40': '40', 'food60': '60', 'food80': '80'}
            out.append(Finding('food', f'{LABEL[law]} effort {ml[lo]} ml < {ml[hi]} ml',
                               _get(lo, law, 'norm'), _get(hi, law, 'norm'), threshold=0.01))
        out.append(Finding('food', f'{LABEL[law]} tracking holds: RMSE 80 ml < 1.25 x empty',
                           _get('food80', law, 'rmse'),
                           lambda f, law=law: 1.25 * f['sine'][law]['rmse']['mean'],
                           threshold=0.0))
    return tuple(out)


FINDINGS = _findings()


def classify(margins: Sequence[float], threshold: float) -> str:
    """reproduced / opposite / not reproduced from the per-seed margins (see the docstring)."""
    m = float(np.mean(margins))
    s = float(np.std(margins))
    if m > threshold and m - s > 0.0:
        return 'reproduced'
    if m < -threshold and m + s < 0.0:
        return 'opposite'
    return 'not reproduced'


def plant_config(plant: str, unit: str = 'newton') -> SimConfig:
    """The plant of a cell: nominal, or rig_like with the shipped fit for ``unit``."""
    if plant == 'nominal':
        return load_sim_config()
    base = load_sim_config(plant='rig_like')
    try:
        from gastro_sim.fit_paper import fitted_config, load_fit
        fit = load_fit()
        return fitted_config(base, fit['fits'][unit]['values'])
    except (OSError, KeyError, TypeError):
        return base


def _controller(name: str, profile: str, unit: str, rig: Rig):
    return make_controller(name, rig, ControllerConfig(profile=profile, u_unit=unit))


def run_cell(rig: Rig, plant: str, profile: str, seeds: Sequence[int], *, duration_s: float,
             skip_s: float, unit: str = 'newton') -> list[Figures]:
    """Every case x law x seed of one (plant, profile) as one ensemble; figures per seed."""
    base = plant_config(plant, unit)
    factories = {law: partial(_controller, law, profile, unit) for law in LAWS}
    references = {wave: sequencer_reference(rig, wave=wave, wave_established=True)
                  for _, wave, _ in CASES}
    configs, member_factories, member_references, keys = [], [], [], []
    for seed in seeds:
        for case, wave, food in CASES:
            config = base.with_seed(seed).with_food(food * 1e-6)
            for law in LAWS:
                configs.append(config)
                member_factories.append(factories[law])
                member_references.append(references[wave])
                keys.append((seed, case, law))
    results = run_ensemble(rig, configs, member_factories, member_references,
                           duration_s=duration_s)
    per_seed: dict[int, Figures] = {seed: {} for seed in seeds}
    for (seed, case, law), result in zip(keys, results):
        f = result.figures(skip_s=skip_s)
        per_seed[seed].setdefault(case, {})[law] = {
            'rmse': {'mean': float(f.mean_rmse_mm),
                     **{s: float(f.segment_rmse_mm[s]) for s in SEGMENTS}},
            'norm': {'mean': float(f.mean_control_norm),
                     **{s: float(f.segment_control_norm[s]) for s in SEGMENTS}}}
    return [per_seed[seed] for seed in seeds]


def _margin(finding: Finding, figures: Figures) -> float:
    a, b = finding.a(figures), finding.b(figures)
    return (b - a) / max(abs(a), abs(b), 1e-12)


def report(cells: dict[tuple[str, str], list[Figures]], seeds: Sequence[int],
           duration_s: float, skip_s: float) -> str:
    names = [f'{plant} / {profile}' for plant, profile in cells]
    lines = [f'Fidelity: the paper\'s findings on the simulator ({len(seeds)} seeds '
             f'{", ".join(map(str, seeds))}; {duration_s:g} s runs, figures after {skip_s:g} s; '
             'margin (b - a) / max(a, b) of "a < b", mean +- std over seeds)', '',
             '| finding (paper: a < b) | ' + ' | '.join(names) + ' |',
             '|---|' + '---|' * len(names)]
    tally = {name: {'reproduced': 0, 'not reproduced': 0, 'opposite': 0} for name in names}
    for finding in FINDINGS:
        row = [f'{finding.group}: {finding.text}']
        for name, runs in zip(names, cells.values()):
            margins = [_margin(finding, figures) for figures in runs]
            verdict = classify(margins, finding.threshold)
            tally[name][verdict] += 1
            row.append(f'{verdict} ({100 * np.mean(margins):+.0f} +- '
                       f'{100 * np.std(margins):.0f} %)')
        lines.append('| ' + ' | '.join(row) + ' |')
    lines.append('| **total** (reproduced / not / opposite) | ' + ' | '.join(
        f'**{t["reproduced"]} / {t["not reproduced"]} / {t["opposite"]}**'
        for t in tally.values()) + ' |')
    lines += ['', 'Figures (mean +- std over seeds): mean RMSE mm / mean control norm',
              '', '| law, case | ' + ' | '.join(names) + ' |', '|---|' + '---|' * len(names)]
    for case, _, _ in CASES:
        for law in LAWS:
            row = [f'{LABEL[law]}, {case}']
            for runs in cells.values():
                rmse = [r[case][law]['rmse']['mean'] for r in runs]
                norm = [r[case][law]['norm']['mean'] for r in runs]
                row.append(f'{np.mean(rmse):.2f} +- {np.std(rmse):.2f} / '
                           f'{np.mean(norm):.0f} +- {np.std(norm):.0f}')
            lines.append('| ' + ' | '.join(row) + ' |')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seeds', type=int, default=3, help='repeats (seeds 1..N)')
    parser.add_argument('--duration', type=float, default=40.0)
    parser.add_argument('--skip', type=float, default=5.0)
    parser.add_argument('--out', default=None, help='also write the Markdown here')
    args = parser.parse_args(argv)
    if args.seeds < 1 or not (math.isfinite(args.duration) and args.duration > args.skip >= 0):
        parser.error('--seeds >= 1 and --duration > --skip >= 0')
    seeds = list(range(1, args.seeds + 1))
    rig = load_rig()
    cells = {}
    for plant, profile in CELLS:
        print(f'fidelity: {plant} / {profile}: {len(CASES) * len(LAWS) * len(seeds)} runs of '
              f'{args.duration:g} s in one ensemble ...', file=sys.stderr, flush=True)
        cells[(plant, profile)] = run_cell(rig, plant, profile, seeds,
                                           duration_s=args.duration, skip_s=args.skip)
    text = report(cells, seeds, args.duration, args.skip)
    print(text)
    if args.out:
        with open(args.out, 'w', encoding='utf-8') as handle:
            handle.write(text + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
