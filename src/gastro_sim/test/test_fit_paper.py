"""The shipped fit (config/rig_like_fit.yaml) and the fidelity report's scoring.

* the shipped file is what ``fit_paper`` writes: its fitted parameters lie inside the plausible
  bounds it records (the bounds of gastro_sim.fit_paper.FREE, never widened), and re-evaluating
  them (one ensemble, the file's seed and window) gives the shipped residuals and figures (the
  evaluation is deterministic, so this is exact up to rounding);
* the residuals are log(simulated / paper) of Table 4, computed here by hand from the figures;
* the report's verdicts (reproduced / not reproduced / opposite) from per-seed margins, and one
  short cell run through the ensemble.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gastro_description.rig import load_rig
from gastro_sim import fit_paper
from gastro_sim.config import load_sim_config
from gastro_sim.fidelity_report import FINDINGS, classify, run_cell

RIG = load_rig()


@pytest.fixture(scope='module')
def shipped() -> dict:
    return fit_paper.load_fit()


def test_shipped_fit_stays_inside_the_plausible_bounds(shipped: dict) -> None:
    assert set(shipped['fits']) == {'newton', 'kilopascal'}
    for parameter in fit_paper.FREE:
        recorded = shipped['free'][parameter.name]
        assert (recorded['low'], recorded['high']) == (parameter.low, parameter.high)
        for unit, fit in shipped['fits'].items():
            value = fit['values'][parameter.name]
            assert parameter.low <= value <= parameter.high, (unit, parameter.name, value)


def test_residuals_are_log_ratios_to_table_4(shipped: dict) -> None:
    figures = shipped['fits']['newton']['figures']
    by_hand = [math.log(figures['fh_sdre']['segment_rmse_mm']['pa'] / 0.64),
               math.log(figures['pd']['segment_rmse_mm']['ta'] / 4.49),
               math.log(figures['fl_lqr']['mean_control_norm']
                        / figures['fh_sdre']['mean_control_norm'] / (506.86 / 411.39))]
    r = fit_paper.residuals(figures)
    assert [r[0], r[8], r[9]] == pytest.approx(by_hand, rel=1e-12)
    assert shipped['fits']['newton']['residuals'] == pytest.approx(list(r), rel=1e-12)


def test_shipped_parameters_reproduce_the_shipped_residuals(shipped: dict) -> None:
    settings = shipped['settings']
    fit_settings = fit_paper.FitSettings(seed=settings['seed'],
                                         duration_s=settings['duration_s'],
                                         skip_s=settings['skip_s'])
    fit = shipped['fits']['newton']
    base = load_sim_config(plant='rig_like')
    figures = fit_paper.evaluate(RIG, base, [fit['values']], 'newton', fit_settings)[0]
    assert list(fit_paper.residuals(figures)) == pytest.approx(fit['residuals'], rel=1e-9,
                                                               abs=1e-12)


def test_verdicts_from_margins() -> None:
    assert classify([0.20, 0.25, 0.30], 0.05) == 'reproduced'
    assert classify([-0.20, -0.25, -0.30], 0.05) == 'opposite'
    assert classify([0.02, 0.03, 0.01], 0.05) == 'not reproduced'      # too small a margin
    assert classify([0.30, -0.20, 0.10], 0.05) == 'not reproduced'     # seeds disagree
    assert len(FINDINGS) >= 30


def test_a_short_cell_runs_every_case_and_law() -> None:
    runs = run_cell(RIG, 'rig_like', 'paper', [1], duration_s=1.0, skip_s=0.5)
    figures = runs[0]
    assert set(figures) == {'sine', 'saw', 'food40', 'food60', 'food80'}
    for case in figures.values():
        assert set(case) == {'fh_sdre', 'fl_lqr', 'pd'}
        for law in case.values():
            assert np.isfinite([law['rmse']['mean'], law['norm']['mean']]).all()
    for finding in FINDINGS:
        assert np.isfinite([finding.a(figures), finding.b(figures)]).all()
