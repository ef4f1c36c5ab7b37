"""The paper's qualitative findings that the simulated rig reproduces (README "Fidelity").

Short runs (15 s simulated, figures over the last 10 s) at the controllers' defaults (the
paper's gains) and wave (0.05 Hz, 4 mm around 6 mm), with the segment lags shortened to
0 / 1 / 2 s so that every channel moves within the run (with the paper's PA -> TA in 60 s, TA
starts ~50 s in). The plant is the shipped config/sim.yaml, untouched. Eight runs, ~3.5 s of CPU
each. Findings that do not reproduce (FH-SDRE better and cheaper than FL, PD worst in TA, the
model-based laws' effort rising with food) are not tested; the README says which and why.
"""

from __future__ import annotations

import functools

import pytest

from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_sim.batch import Figures, run_batch, sequencer_reference
from gastro_sim.config import load_sim_config

RIG = load_rig()
CONFIG = load_sim_config()


@functools.cache
def figures(controller: str, wave: str = 'sinusoid', food_ml: float = 0.0) -> Figures:
    result = run_batch(RIG, CONFIG.with_food(food_ml * 1e-6), make_controller(controller, RIG),
                       sequencer_reference(RIG, wave=wave, segment_lags_s=(0.0, 1.0, 2.0)),
                       duration_s=15.0)
    return result.figures(skip_s=5.0)


@pytest.mark.parametrize('model_based', ['fh_sdre', 'fl_lqr'])
def test_model_based_laws_track_better_than_pd(model_based: str) -> None:
    # Paper (Table 4): mean RMSE FH-SDRE 0.80, FL 1.26 < PD 2.10 mm. Here (README) ~0.12 vs
    # ~0.5 mm: the feedforward carries the wave, PD has to hold it with error alone.
    assert figures(model_based).mean_rmse_mm < 0.5 * figures('pd').mean_rmse_mm


@pytest.mark.parametrize('model_based', ['fh_sdre', 'fl_lqr'])
def test_pd_uses_the_least_effort(model_based: str) -> None:
    # Paper: control norm PD 257.73 < FH-SDRE 411.39 < FL 506.86.
    assert figures('pd').mean_control_norm < 0.85 * figures(model_based).mean_control_norm


def test_sawtooth_keeps_the_ordering_fh_sdre_against_pd() -> None:
    # Paper: sawtooth RMSE FH-SDRE 0.79 < PD 1.92 mm, "the tendency consistent" with the
    # sinusoid. Here the margin is small (~3-5 %): every law loses most of its error at the
    # sawtooth's jump, which ~0.1 s of pneumatics cannot follow. (Measured 2026-12-22: FH-SDRE
    # 1.282, PD 1.318 mm, 0.973; PD gained 1.2 % when the line came to follow the reference's
    # force, from 1.333 mm, FH-SDRE 1.280.)
    model_based, pd = figures('fh_sdre', 'sawtooth'), figures('pd', 'sawtooth')
    assert model_based.mean_rmse_mm < 0.985 * pd.mean_rmse_mm
    assert pd.mean_control_norm < 0.9 * model_based.mean_control_norm


def test_pd_effort_rises_with_food_while_tracking_holds() -> None:
    # Paper (Fig. 10b): effort rises with 40, 60, 80 ml and tracking holds. Here PD shows it;
    # the model-based laws' effort falls with food (README: the food damps their ~2 Hz ripple).
    empty, light, full = (figures('pd', food_ml=food) for food in (0.0, 40.0, 80.0))
    assert empty.mean_control_norm < light.mean_control_norm < full.mean_control_norm
    assert full.mean_rmse_mm < 1.1 * empty.mean_rmse_mm


def test_fh_sdre_tracking_holds_with_80_ml_of_food() -> None:
    empty, full = figures('fh_sdre'), figures('fh_sdre', food_ml=80.0)
    assert full.mean_rmse_mm < 1.1 * empty.mean_rmse_mm
    # still far better than the PD with the same food
    assert full.mean_rmse_mm < 0.5 * figures('pd', food_ml=80.0).mean_rmse_mm
