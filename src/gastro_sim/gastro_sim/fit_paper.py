"""Fit the rig_like plant to the paper's Table 4, then predict its held-out figures (no rclpy).

``ros2 run gastro_sim fit_paper [--units newton,kilopascal] [--out FILE] [--max-nfev N]``

A few free parameters of the rig_like plant (:data:`FREE`), each bounded by its plausible range
(gastro_sim's README, "Rig-like effects"), are fitted with ``scipy.optimize.least_squares``
so that the ``paper`` controller profile reproduces the sinusoid results of Table 4: the
per-segment RMSE of FH-SDRE, FL-LQR and PD (9 figures) and the control-norm ratios FL / FH-SDRE
and PD / FH-SDRE (the norms themselves depend on a rate and window the paper does not give).
Residuals are log ratios (simulated / paper), so a 10 % miss counts the same on 0.64 mm as on
4.49 mm. Every evaluation is one ensemble (``gastro_sim.ensemble_batch.run_ensemble``): the
three controllers at one parameter point, or, for a Jacobian, at the point and at every
finite-difference perturbation at once. Then, without refitting, the fitted plant predicts
the held-out figures: the sawtooth mean RMSE (paper FH-SDRE 0.79, FL 1.41, PD 1.92 mm) and
Fig. 10's trend of the effort with 0 / 40 / 60 / 80 ml of food. Both readings of the paper's
unit of u are fitted (``newton``, ``kilopascal``).

Reproducible: one seed, the common random numbers of that seed at every point, a fixed start
and a fixed evaluation budget; the command rewrites ``config/rig_like_fit.yaml`` as shipped
(``test_fit_paper.py`` re-evaluates the shipped parameters and finds the shipped residuals).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

import numpy as np
import yaml

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_description.rig import Rig, load_rig
from gastro_sim.batch import sequencer_reference
from gastro_sim.config import SimConfig, default_sim_file, load_sim_config
from gastro_sim.ensemble_batch import run_ensemble

__all__ = [
    'CLOSED_LOOP',
    'FREE',
    'PAPER_NORM',
    'PAPER_SAWTOOTH_RMSE',
    'PAPER_SEGMENT_RMSE',
    'FitSettings',
    'FreeParameter',
    'evaluate',
    'fit_unit',
    'fitted_config',
    'load_fit',
    'main',
    'predict',
    'residuals',
]

CLOSED_LOOP = ('fh_sdre', 'fl_lqr', 'pd')
SEGMENTS = ('pa', 'ma', 'ta')
#: Table 4 (sinusoid): RMSE per segment (mm) and mean control norm.
PAPER_SEGMENT_RMSE = {'fh_sdre': {'pa': 0.64, 'ma': 0.98, 'ta': 0.77},
                      'fl_lqr': {'pa': 0.69, 'ma': 1.17, 'ta': 1.94},
                      'pd': {'pa': 0.64, 'ma': 1.36, 'ta': 4.49}}
PAPER_NORM = {'fh_sdre': 411.39, 'fl_lqr': 506.86, 'pd': 257.73}
#: The sawtooth results (held out: predicted, never fitted).
PAPER_SAWTOOTH_RMSE = {'fh_sdre': 0.79, 'fl_lqr': 1.41, 'pd': 1.92}
FOODS_ML = (0.0, 40.0, 60.0, 80.0)


@dataclass(frozen=True)
class FreeParameter:
    """One fitted effect, its plausible range and whether it is fitted on a log scale."""

    name: str
    low: float
    high: float
    log: bool
    why: str

    def value(self, z: float) -> float:
        """The parameter at the normalised coordinate z in [0, 1]."""
        if self.log:
            return math.exp(math.log(self.low) + z * (math.log(self.high) - math.log(self.low)))
        return self.low + z * (self.high - self.low)

    def coordinate(self, value: float) -> float:
        if self.log:
            return (math.log(value) - math.log(self.low)) / (math.log(self.high)
                                                              - math.log(self.low))
        return (value - self.low) / (self.high - self.low)


#: The free parameters: the effects that set the tracking error's level and its segment
#: pattern. Bounds: the plausible ranges of the README (never widened to fit).
FREE = (
    FreeParameter('orifice_conductance_m3_per_s_pa', 1.0e-10, 1.0e-9, True,
                  'sonic conductance of valve + line: micro 3-port valve to 4 mm tubing'),
    FreeParameter('itv_hysteresis_pa', 0.0, 2500.0, False,
                  'SMC ITV00x0 hysteresis: within 0.5 % F.S. (500 kPa)'),
    FreeParameter('rest_fluctuation_force_n', 0.0, 0.5, False,
                  "Fig. 8's fluctuations: up to ~0.3 mm at rest without tripping the motion "
                  'check'),
    FreeParameter('closure_stiffness_n_per_m', 0.0, 650.0, False,
                  "contact past closure: at most the opposing bellows' own k_t"),
)


@dataclass(frozen=True)
class FitSettings:
    """What one evaluation runs (the paper's sinusoid, established wave, 200 Hz)."""

    seed: int = 7
    duration_s: float = 30.0
    skip_s: float = 5.0
    max_nfev: int = 5
    diff_step: float = 0.08            # finite-difference step in the normalised coordinates
    start: tuple[float, ...] = (0.5, 0.5, 0.5, 0.5)


def _controller(name: str, unit: str, rig: Rig):
    return make_controller(name, rig, ControllerConfig(profile='paper', u_unit=unit))


def fitted_config(base: SimConfig, values: dict[str, float]) -> SimConfig:
    """``base`` (the rig_like plant) with the fitted effect values."""
    return replace(base, effects=replace(base.effects, **values))


def _values(z: Sequence[float]) -> dict[str, float]:
    return {p.name: p.value(float(np.clip(zi, 0.0, 1.0))) for p, zi in zip(FREE, z)}


def evaluate(rig: Rig, base: SimConfig, points: Sequence[dict[str, float]], unit: str,
             settings: FitSettings, *, waves: Sequence[str] | None = None,
             foods_ml: Sequence[float] | None = None) -> list[dict]:
    """Table 4's figures of the three laws at each parameter point (with its own wave and
    food when given): one ensemble of 3 x len(points) members. Returns per point
    {law: {'segment_rmse_mm', 'mean_rmse_mm', 'mean_control_norm'}}."""
    waves = list(waves) if waves is not None else [''] * len(points)
    foods_ml = list(foods_ml) if foods_ml is not None else [0.0] * len(points)
    references = {wave: sequencer_reference(rig, wave=wave, wave_established=True)
                  for wave in set(waves)}
    # one factory per law: the members of a law share one controller core (built for a wide
    # rig; the same numbers as alone, gastro_sim.ensemble_batch), which is much cheaper
    law_factories = {name: partial(_controller, name, unit) for name in CLOSED_LOOP}
    configs, factories, member_references = [], [], []
    for values, wave, food in zip(points, waves, foods_ml):
        config = fitted_config(base, values).with_seed(settings.seed).with_food(food * 1e-6)
        for name in CLOSED_LOOP:
            configs.append(config)
            factories.append(law_factories[name])
            member_references.append(references[wave])
    results = run_ensemble(rig, configs, factories, member_references,
                           duration_s=settings.duration_s)
    out = []
    for k in range(len(points)):
        figures = {}
        for j, name in enumerate(CLOSED_LOOP):
            f = results[3 * k + j].figures(skip_s=settings.skip_s)
            figures[name] = {'segment_rmse_mm': {s: float(f.segment_rmse_mm[s])
                                                 for s in SEGMENTS},
                             'mean_rmse_mm': float(f.mean_rmse_mm),
                             'mean_control_norm': float(f.mean_control_norm)}
        out.append(figures)
    return out


def residuals(figures: dict) -> np.ndarray:
    """log(simulated / paper): 9 segment RMSEs, then the norm ratios FL/FH and PD/FH."""
    rows = [math.log(figures[name]['segment_rmse_mm'][s] / PAPER_SEGMENT_RMSE[name][s])
            for name in CLOSED_LOOP for s in SEGMENTS]
    norm = {name: figures[name]['mean_control_norm'] for name in CLOSED_LOOP}
    for name in ('fl_lqr', 'pd'):
        rows.append(math.log((norm[name] / norm['fh_sdre'])
                             / (PAPER_NORM[name] / PAPER_NORM['fh_sdre'])))
    return np.array(rows)


RESIDUAL_NAMES = tuple(f'{name} {s} RMSE' for name in CLOSED_LOOP for s in SEGMENTS) + (
    'norm FL/FH-SDRE', 'norm PD/FH-SDRE')


class _Problem:
    """least_squares' fun and jac on one cache: a Jacobian is one ensemble of the point and
    all its perturbations (forward differences, stepped inward at an upper bound)."""

    def __init__(self, rig: Rig, base: SimConfig, unit: str, settings: FitSettings) -> None:
        self.rig, self.base, self.unit, self.settings = rig, base, unit, settings
        self.cache: dict[tuple[float, ...], tuple[np.ndarray, dict]] = {}
        self.evaluations = 0

    def _run(self, zs: list[np.ndarray]) -> None:
        todo = [z for z in zs if tuple(z) not in self.cache]
        if not todo:
            return
        figures = evaluate(self.rig, self.base, [_values(z) for z in todo], self.unit,
                           self.settings)
        self.evaluations += len(todo)
        for z, f in zip(todo, figures):
            self.cache[tuple(z)] = (residuals(f), f)
        print(f'  {self.unit}: {self.evaluations} points evaluated, best cost '
              f'{min(0.5 * float(r @ r) for r, _ in self.cache.values()):.4f}',
              file=sys.stderr, flush=True)

    def fun(self, z: np.ndarray) -> np.ndarray:
        z = np.asarray(z, dtype=float)
        self._run([z])
        return self.cache[tuple(z)][0]

    def steps(self, z: np.ndarray) -> list[np.ndarray]:
        out = []
        for i in range(len(z)):
            e = np.zeros(len(z))
            e[i] = self.settings.diff_step if z[i] + self.settings.diff_step <= 1.0 \
                else -self.settings.diff_step
            out.append(z + e)
        return out

    def jac(self, z: np.ndarray) -> np.ndarray:
        z = np.asarray(z, dtype=float)
        steps = self.steps(z)
        self._run([z, *steps])
        f0 = self.cache[tuple(z)][0]
        columns = [(self.cache[tuple(s)][0] - f0) / (s - z).sum() for s in steps]
        return np.stack(columns, axis=1)


def fit_unit(rig: Rig, base: SimConfig, unit: str, settings: FitSettings) -> dict:
    """Fit :data:`FREE` for one reading of u; returns the values, residuals and figures."""
    from scipy.optimize import least_squares

    problem = _Problem(rig, base, unit, settings)
    solution = least_squares(problem.fun, np.array(settings.start), jac=problem.jac,
                             bounds=(0.0, 1.0), method='trf', max_nfev=settings.max_nfev,
                             x_scale=1.0)
    # the best point seen (least_squares returns its last accepted one: the same or better)
    best = min(problem.cache, key=lambda z: float(problem.cache[z][0] @ problem.cache[z][0]))
    r, figures = problem.cache[best]
    return {'values': _values(best), 'coordinates': [float(v) for v in best],
            'residuals': [float(v) for v in r], 'cost': 0.5 * float(r @ r),
            'figures': figures, 'evaluations': problem.evaluations,
            'status': str(solution.message)}


def predict(rig: Rig, base: SimConfig, values: dict[str, float], unit: str,
            settings: FitSettings) -> dict:
    """The held-out figures at the fitted point: sawtooth RMSE and the effort with food."""
    cases = ['sawtooth', *([''] * len(FOODS_ML))]
    figures = evaluate(rig, base, [values] * len(cases), unit, settings, waves=cases,
                       foods_ml=[0.0, *FOODS_ML])
    sawtooth, food = figures[0], dict(zip(FOODS_ML, figures[1:]))
    return {'sawtooth_rmse_mm': {n: sawtooth[n]['mean_rmse_mm'] for n in CLOSED_LOOP},
            'food_norm': {n: [food[ml][n]['mean_control_norm'] for ml in FOODS_ML]
                          for n in CLOSED_LOOP},
            'food_rmse_mm': {n: [food[ml][n]['mean_rmse_mm'] for ml in FOODS_ML]
                             for n in CLOSED_LOOP}}


def default_fit_file() -> Path:
    return default_sim_file().with_name('rig_like_fit.yaml')


def load_fit(path: str | Path | None = None) -> dict:
    """The shipped fit (config/rig_like_fit.yaml)."""
    with open(path or default_fit_file(), encoding='utf-8') as handle:
        return yaml.safe_load(handle)


def _table(fits: dict) -> str:
    lines = ['| figure | paper | ' + ' | '.join(f'sim ({u}) | error ({u})' for u in fits)
             + ' |', '|---|---|' + '---|---|' * len(fits)]
    for k, name in enumerate(RESIDUAL_NAMES):
        law = name.split()[0]
        if k < 9:
            paper = PAPER_SEGMENT_RMSE[law][name.split()[1]]
            sims = [fits[u]['figures'][law]['segment_rmse_mm'][name.split()[1]] for u in fits]
        else:
            other = 'fl_lqr' if 'FL' in name else 'pd'
            paper = PAPER_NORM[other] / PAPER_NORM['fh_sdre']
            sims = [fits[u]['figures'][other]['mean_control_norm']
                    / fits[u]['figures']['fh_sdre']['mean_control_norm'] for u in fits]
        lines.append(f'| fit: {name} | {paper:.2f} | ' + ' | '.join(
            f'{s:.2f} | {100 * (s / paper - 1):+.0f} %' for s in sims) + ' |')
    for law in CLOSED_LOOP:
        paper = PAPER_SAWTOOTH_RMSE[law]
        sims = [fits[u]['prediction']['sawtooth_rmse_mm'][law] for u in fits]
        lines.append(f'| predicted: {law} sawtooth RMSE | {paper:.2f} | ' + ' | '.join(
            f'{s:.2f} | {100 * (s / paper - 1):+.0f} %' for s in sims) + ' |')
    for law in CLOSED_LOOP:
        norms = [fits[u]['prediction']['food_norm'][law] for u in fits]
        lines.append(f'| predicted: {law} norm 0/40/60/80 ml | rises | ' + ' | '.join(
            ' / '.join(f'{v:.0f}' for v in n) + ' | '
            + ('rises' if all(b > a for a, b in zip(n, n[1:])) else 'does not rise')
            for n in norms) + ' |')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--units', default='newton,kilopascal')
    parser.add_argument('--out', default=None, help='fit file to write (default: the shipped '
                        'config/rig_like_fit.yaml of the source tree)')
    parser.add_argument('--max-nfev', type=int, default=FitSettings.max_nfev)
    parser.add_argument('--duration', type=float, default=FitSettings.duration_s)
    parser.add_argument('--seed', type=int, default=FitSettings.seed)
    args = parser.parse_args(argv)
    units = [u for u in args.units.split(',') if u]
    for unit in units:
        if unit not in ('newton', 'kilopascal'):
            parser.error(f'--units: unknown unit {unit!r} (newton, kilopascal)')
    settings = FitSettings(seed=args.seed, duration_s=args.duration, max_nfev=args.max_nfev)
    rig = load_rig()
    base = load_sim_config(plant='rig_like')
    fits = {}
    for unit in units:
        fit = fit_unit(rig, base, unit, settings)
        fit['prediction'] = predict(rig, base, fit['values'], unit, settings)
        fits[unit] = fit
    out = Path(args.out) if args.out else (
        Path(__file__).resolve().parent.parent / 'config' / 'rig_like_fit.yaml')
    document = {
        'about': 'written by `ros2 run gastro_sim fit_paper` (gastro_sim/fit_paper.py): the '
                 'rig_like plant (config/rig_like.yaml) with these effects fitted to Table 4 '
                 'for the paper profile, per reading of u; residuals = log(sim / paper)',
        'settings': {'seed': settings.seed, 'duration_s': settings.duration_s,
                     'skip_s': settings.skip_s, 'max_nfev': settings.max_nfev,
                     'diff_step': settings.diff_step, 'start': list(settings.start)},
        'free': {p.name: {'low': p.low, 'high': p.high, 'log': p.log, 'why': p.why}
                 for p in FREE},
        'residual_names': list(RESIDUAL_NAMES),
        'fits': fits,
    }
    out.write_text(yaml.safe_dump(_plain(document), sort_keys=False, width=100),
                   encoding='utf-8')
    print(_table(fits))
    print(f'wrote {out}')
    return 0


def _plain(value):
    if isinstance(value, dict):
        return {str(k) if not isinstance(k, float) else f'{k:g}': _plain(v)
                for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value)
    return value


if __name__ == '__main__':
    raise SystemExit(main())
