"""The force disturbance learned from a fit's residual, against records of known truth.

The records are written here independently of the module: an AR(1) force (the exact
discretisation of an Ornstein-Uhlenbeck process) through a first-order bellows by
scipy.signal.lfilter, plus white sensor noise; the spectrum is checked against the closed-form
variance by scipy.integrate.quad.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, signal

from gastro_control.disturbance import (
    DisturbanceError,
    DisturbanceSource,
    ForceDisturbance,
    displacement_sd_m,
    displacement_spectrum,
    estimate_disturbance,
    whitening_filter,
)

DT = 0.005
K = 800.0           # N/m
T = 1.4             # s, the bellows' time constant c / k
TRUE = ForceDisturbance(sd_n=0.6, time_s=1.0)
NOISE_M = 3e-5


def record(seed: int, seconds: float = 90.0, disturbance: ForceDisturbance = TRUE,
           noise_m: float = NOISE_M) -> tuple[np.ndarray, np.ndarray]:
    """(residual, the bellows' own motion) of a known disturbance and noise."""
    rng = np.random.default_rng(seed)
    n = int(seconds / DT)
    a = math.exp(-DT / disturbance.time_s)
    force = signal.lfilter([disturbance.sd_n * math.sqrt(1.0 - a * a)], [1.0, -a],
                           rng.standard_normal(n),
                           zi=[a * disturbance.sd_n * rng.standard_normal()])[0]
    keep = math.exp(-DT / T)
    motion = signal.lfilter([0.0, 1.0 - keep], [1.0, -keep], force / K)
    return motion + noise_m * rng.standard_normal(n), motion


def test_the_spectrum_integrates_to_the_closed_form_variance():
    variance, _ = integrate.quad(
        lambda f: displacement_spectrum(np.array([f]), TRUE, k_n_per_m=K,
                                        time_constant_s=T)[0], -np.inf, np.inf, limit=200)
    closed = displacement_sd_m(TRUE, k_n_per_m=K, time_constant_s=T) ** 2
    assert variance == pytest.approx(closed, rel=1e-6)
    # by hand: sd / k sqrt(tau / (tau + T))
    assert math.sqrt(closed) == pytest.approx(0.6 / 800.0 * math.sqrt(1.0 / 2.4), rel=1e-12)


def test_the_estimate_finds_the_true_force_within_its_intervals():
    sds, taus, inside = [], [], []
    for seed in range(12):
        residual, _ = record(seed)
        fit = estimate_disturbance(residual, DT, k_n_per_m=K, time_constant_s=T)
        sds.append(fit.disturbance.sd_n)
        taus.append(fit.disturbance.time_s)
        inside.append(abs(fit.disturbance.sd_n - TRUE.sd_n) <= fit.sd_half_width_n)
        inside.append(abs(fit.disturbance.time_s - TRUE.time_s) <= fit.time_half_width_s)
        # the interval says something: narrower than the value
        assert fit.sd_half_width_n < fit.disturbance.sd_n
    # unbiased to a few per cent over the records, and honest intervals (95 % nominal; 12
    # records x 2 numbers: 20 of 24 is the 1-in-100 lower tail of 90 % coverage)
    assert np.mean(sds) == pytest.approx(TRUE.sd_n, rel=0.08)
    assert np.mean(taus) == pytest.approx(TRUE.time_s, rel=0.15)
    assert np.sum(inside) >= 20, f'{np.sum(inside)} of {len(inside)} inside'


def test_whitening_leaves_the_sensor_noise_alone(monkeypatch):
    import gastro_control.disturbance as disturbance

    residual, _ = record(3)
    fit = estimate_disturbance(residual, DT, k_n_per_m=K, time_constant_s=T)
    # as identify uses it: the weights span 20 dB (L(0) / L(inf) = 1 / sqrt(1 + 100)), no more
    b, a = whitening_filter(fit, k_n_per_m=K, time_constant_s=T, dt_s=DT)
    assert np.sum(b) / np.sum(a) == pytest.approx(1.0 / math.sqrt(101.0), rel=1e-6)
    # without that bound it undoes the disturbance whole
    monkeypatch.setattr(disturbance, 'WHITENING_RANGE', math.inf)
    b, a = whitening_filter(fit, k_n_per_m=K, time_constant_s=T, dt_s=DT)
    white = signal.lfilter(b, a, residual)[2000:]
    white = white - white.mean()
    raw = residual - residual.mean()
    for lag in (1, 5, 20, 100, 400):
        assert abs(np.corrcoef(white[:-lag], white[lag:])[0, 1]) < 0.05
        assert np.corrcoef(raw[:-lag], raw[lag:])[0, 1] > 0.3   # what it was before
    assert np.std(white) == pytest.approx(NOISE_M, rel=0.1)


def test_no_disturbance_whitens_to_nothing_and_short_records_are_refused():
    with pytest.raises(DisturbanceError, match='256 samples'):
        estimate_disturbance(np.zeros(100), DT, k_n_per_m=K, time_constant_s=T)
    with pytest.raises(DisturbanceError, match='non-finite'):
        estimate_disturbance(np.full(1000, np.nan), DT, k_n_per_m=K, time_constant_s=T)
    with pytest.raises(DisturbanceError, match='sd_n'):
        ForceDisturbance(-1.0, 1.0)


def test_the_source_draws_the_process_it_states():
    source = DisturbanceSource(np.array([[0.5, 2.0]]), np.array([[0.3, 1.5]]), dt_s=DT,
                               rng=np.random.default_rng(7))
    draws = np.array([source.step()[0] for _ in range(400_000)])
    assert np.std(draws[:, 0]) == pytest.approx(0.5, rel=0.03)
    assert np.std(draws[:, 1]) == pytest.approx(2.0, rel=0.06)
    # the correlation at one correlation time is 1 / e
    for column, tau in ((0, 0.3), (1, 1.5)):
        lag = int(round(tau / DT))
        x = draws[:, column]
        assert np.corrcoef(x[:-lag], x[lag:])[0, 1] == pytest.approx(math.exp(-1.0), abs=0.05)
