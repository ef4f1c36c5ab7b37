"""The error-rate estimator against closed forms and scipy's lfilter (its one source, compiled
and interpreted: the controller's compiled tick calls the same per-channel function)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from gastro_control import estimation
from gastro_control.estimation import ErrorRateEstimator

TAU_S = 0.5


@pytest.fixture(params=['default', 'interpreted'])
def estimator(request, monkeypatch) -> ErrorRateEstimator:
    if request.param == 'interpreted':
        # the very functions the compiled kernels are made of, run by Python
        loops = getattr(estimation.error_rate_loops, 'py_func', estimation.error_rate_loops)
        channel = getattr(estimation.error_rate_channel, 'py_func',
                          estimation.error_rate_channel)
        monkeypatch.setattr(estimation, 'error_rate_loops', loops)
        monkeypatch.setattr(estimation, 'error_rate_channel', channel)
    return ErrorRateEstimator(3, time_constant_s=TAU_S)


def test_a_ramp_converges_as_the_first_order_closed_form(estimator) -> None:
    # e = c t sampled every dt: every difference is c, so rate_k = c (1 - a^k), a = exp(-dt/tau)
    slope, dt = np.array([2.0, -1.0, 0.0]), 0.005
    keep = math.exp(-dt / TAU_S)
    for k in range(400):
        rate = estimator.update(slope * k * dt + 1.0, np.full(3, k * dt))
        np.testing.assert_allclose(rate, slope * (1.0 - keep ** k), rtol=1e-12, atol=1e-12)


def test_uneven_sampling_is_lfilter_of_each_spacing(estimator) -> None:
    rng = np.random.default_rng(3)
    times = np.cumsum(rng.uniform(0.002, 0.02, 300))
    error = np.sin(times)[:, None] * np.array([1.0, 2.0, -0.5])
    got = np.array([estimator.update(e, np.full(3, t)) for e, t in zip(error, times)])
    # the recursion written out: rate_k = a_k rate_{k-1} + (1 - a_k) diff_k, rate_0 = 0
    spacing = np.diff(times)
    keep = np.exp(-spacing / TAU_S)
    expected = np.zeros_like(error)
    for k in range(1, len(times)):
        expected[k] = keep[k - 1] * expected[k - 1] + (1.0 - keep[k - 1]) * (
            (error[k] - error[k - 1]) / spacing[k - 1])
    np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-12)
    # and with a constant spacing it is scipy's first-order IIR on the backward difference
    estimator.reset()
    dt = 0.01
    samples = np.sin(np.arange(200) * dt)
    rates = [estimator.update(np.full(3, e), np.full(3, k * dt))[0]
             for k, e in enumerate(samples)]
    a = math.exp(-dt / TAU_S)
    reference = signal.lfilter([1.0 - a], [1.0, -a], np.diff(samples) / dt)
    np.testing.assert_allclose(rates[1:], reference, rtol=1e-10, atol=1e-12)


def test_a_gap_restarts_at_zero_and_a_repeated_time_holds(estimator) -> None:
    dt = 0.01
    for k in range(50):
        estimator.update(np.full(3, 0.5 * k * dt), np.full(3, k * dt))
    before = estimator.rate
    assert np.all(before > 0.0)
    held = estimator.update(np.full(3, 99.0), np.full(3, 49 * dt))     # time did not advance
    np.testing.assert_array_equal(held, before)
    gap = estimator.update(np.array([np.nan, 0.3, 0.3]), np.full(3, 50 * dt))
    assert gap[0] == 0.0 and gap[1] > 0.0
    back = estimator.update(np.full(3, 0.3), np.full(3, 51 * dt))
    assert back[0] == 0.0                              # fresh start after the gap: no spike
    after = estimator.update(np.full(3, 0.3 + 0.5 * dt), np.full(3, 52 * dt))
    assert after[0] == pytest.approx(0.5 * (1.0 - math.exp(-dt / TAU_S)), rel=1e-12)


def test_zero_time_constant_is_the_raw_backward_difference() -> None:
    estimator = ErrorRateEstimator(1, time_constant_s=0.0)
    estimator.update(np.array([1.0]), np.array([0.0]))
    assert estimator.update(np.array([1.5]), np.array([0.25]))[0] == pytest.approx(2.0)
    with pytest.raises(ValueError, match='one value per channel'):
        estimator.update(np.zeros(2), np.zeros(2))
