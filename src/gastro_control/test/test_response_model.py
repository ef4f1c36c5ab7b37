"""The learned healthy response (gastro_control.response_model) on a synthetic channel.

The channel's windows follow a plant off the monitor's model by a known linear law plus noise;
the reference for the fit is numpy's least squares on the same windows, and the leak is a share
of the pressure force taken away at a known time.
"""

from __future__ import annotations

import numpy as np

from gastro_control.response_model import LEARN_S, TEACH_DELAY_S, ResponseModel

HOP_S = 0.25
Z = 5.0
#: the plant's residual law: d = B_DAMPER c r' + B_PRESSURE (A p)+ + B_VACUUM (A p)- + B_REST (N)
B_DAMPER, B_PRESSURE, B_VACUUM, B_REST = -0.1, 0.2, -0.15, 0.3
NOISE_N = 0.05


def _windows(seconds: float, rng: np.random.Generator, channels: int = 3):
    """Per hop: the damper and the pressure force (C,), the residual (C,) and the spring force
    (C,) of a 0.05 Hz wave of -3..8 N on every channel (phases apart)."""
    t = np.arange(HOP_S, seconds + 1e-9, HOP_S)
    phase = np.arange(channels) * 0.7
    pressure_force = 2.5 + 5.5 * np.sin(2 * np.pi * 0.05 * t[:, None] + phase)
    damper = 1.2 * np.cos(2 * np.pi * 0.05 * t[:, None] + phase)
    residual = (B_DAMPER * damper + B_PRESSURE * np.maximum(pressure_force, 0.0)
                + B_VACUUM * np.minimum(pressure_force, 0.0) + B_REST
                + rng.normal(0.0, NOISE_N, pressure_force.shape))
    spring = pressure_force - damper
    return t, damper, pressure_force, residual, spring


def _run(model: ResponseModel, t, damper, pressure_force, residual, spring, *, healthy_until):
    errors, bounds = [], []
    for k, t_now in enumerate(t):
        x = ResponseModel.regressors(damper[k], pressure_force[k])
        error, bound = model.judge(x, residual[k], spring[k], np.zeros(model.count),
                                   np.zeros(model.count), direction=np.ones(model.count),
                                   judged=np.ones(model.count, dtype=bool))
        outside = model.learned & (np.abs(error) > bound)
        healthy = ~outside & (t_now < healthy_until)
        model.observe(float(t_now), x, residual[k], healthy, suspect=~healthy)
        errors.append(error)
        bounds.append(bound)
    return np.array(errors), np.array(bounds)


def test_the_fit_is_least_squares_and_a_healthy_channel_stays_inside_its_bound() -> None:
    rng = np.random.default_rng(1)
    t, damper, pressure_force, residual, spring = _windows(300.0, rng)
    model = ResponseModel(3, hop_s=HOP_S, threshold_sigma=Z, prior_spread=0.6,
                          prior_offset_n=1.2)
    errors, bounds = _run(model, t, damper, pressure_force, residual, spring,
                          healthy_until=np.inf)
    learned = np.isfinite(errors)
    # learned after LEARN_S of taught windows and LEARN_S of scatter, TEACH_DELAY_S late
    first = t[np.argmax(learned[:, 0])]
    # (judged before the hop's own window is taken: one hop later)
    assert 2 * LEARN_S + TEACH_DELAY_S <= first <= 2 * LEARN_S + TEACH_DELAY_S + 2 * HOP_S
    assert np.all(np.abs(errors[learned]) <= bounds[learned])
    # the last minute's fit against numpy's least squares over the same (taught) windows:
    # with 60 s of memory the two agree to the noise's share of the coefficients
    recent = (t > 200.0) & (t <= t[-1] - TEACH_DELAY_S)
    for j in range(3):
        x = ResponseModel.regressors(damper[recent, j], pressure_force[recent, j])
        reference, *_ = np.linalg.lstsq(x, residual[recent, j], rcond=None)
        fitted, _ = model._fit()
        np.testing.assert_allclose(fitted[j], reference, atol=0.02)
        np.testing.assert_allclose(fitted[j], [B_DAMPER, B_PRESSURE, B_VACUUM, B_REST],
                                   atol=0.03)
    # once the young fit's errors are forgotten (a memory on), the scatter is the noise's: the
    # bound is the spread terms and 5 sd of 0.05 N (and the fit's own uncertainty)
    spread = 0.1 * (np.abs(damper) + np.abs(spring) + np.abs(pressure_force))
    late = t > 100.0
    assert np.all(bounds[late] - spread[late] < Z * NOISE_N * 1.6)


def test_a_leak_is_short_of_the_learned_response_within_two_seconds_and_is_not_taught() -> None:
    rng = np.random.default_rng(2)
    t, damper, pressure_force, residual, spring = _windows(80.0, rng)
    leak_at = 60.0
    # a leak: 35 % of the pressure line's force never reaches the bellows
    leaking = t >= leak_at
    residual = np.where(leaking[:, None], residual - 0.35 * np.maximum(pressure_force, 0.0),
                        residual)
    model = ResponseModel(3, hop_s=HOP_S, threshold_sigma=Z, prior_spread=0.6,
                          prior_offset_n=1.2)
    # the windows are healthy to the caller until they are outside the learned bound
    errors, bounds = _run(model, t, damper, pressure_force, residual, spring,
                          healthy_until=np.inf)
    fitted, _ = model._fit()
    # the leak's own term was not taught (the pressure line's coefficient is the healthy one)
    np.testing.assert_allclose(fitted[:, 1], B_PRESSURE, atol=0.03)
    short = (errors < -bounds) & leaking[:, None]
    for j in range(3):
        # a share of the force: seen where the wave's pressure force is well above the spread
        strong = leaking & (pressure_force[:, j] > 2.0)
        first_strong = t[np.argmax(strong)]
        first_short = t[np.argmax(short[:, j])]
        assert short[:, j].any()
        assert first_short - first_strong <= 2.0


def test_a_reset_forgets_the_model() -> None:
    rng = np.random.default_rng(3)
    t, damper, pressure_force, residual, spring = _windows(40.0, rng)
    model = ResponseModel(3, hop_s=HOP_S, threshold_sigma=Z, prior_spread=0.6,
                          prior_offset_n=1.2)
    _run(model, t, damper, pressure_force, residual, spring, healthy_until=np.inf)
    assert model.learned.all()
    model.reset()
    assert not model.learned.any()
    error, bound = model.judge(ResponseModel.regressors(damper[0], pressure_force[0]),
                               residual[0], spring[0], np.zeros(3), np.zeros(3),
                               direction=np.ones(3), judged=np.ones(3, dtype=bool))
    assert np.isnan(error).all() and np.isnan(bound).all()
