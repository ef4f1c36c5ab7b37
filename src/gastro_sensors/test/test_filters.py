"""The per-channel low-pass filter against scipy.signal.lfilter and the Butterworth definition."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from gastro_sensors.filters import (
    FilterDesignError,
    FilterInputError,
    LowPassBank,
    LowPassFilter,
    compiled,
)


@pytest.mark.parametrize('order, cutoff_hz, rate_hz', [(1, 10.0, 100.0), (2, 5.0, 100.0),
                                                       (4, 2.0, 200.0), (2, 0.5, 50.0)])
def test_sample_by_sample_equals_lfilter_on_the_whole_record(order, cutoff_hz, rate_hz) -> None:
    rng = np.random.default_rng(order)
    t = np.arange(400) / rate_hz
    x = 0.006 + 0.004 * np.sin(2 * np.pi * 0.3 * t) + rng.normal(0.0, 2e-4, t.size)
    low_pass = LowPassFilter(cutoff_hz=cutoff_hz, sample_rate_hz=rate_hz, order=order)
    y = [low_pass.update(sample) for sample in x]
    b, a = signal.butter(order, cutoff_hz, fs=rate_hz)   # transfer-function form: independent
    expected, _ = signal.lfilter(b, a, x, zi=signal.lfilter_zi(b, a) * x[0])
    np.testing.assert_allclose(y, expected, rtol=0, atol=1e-10)


def test_minus_three_decibels_at_the_cutoff() -> None:
    rate_hz, cutoff_hz = 100.0, 5.0
    low_pass = LowPassFilter(cutoff_hz=cutoff_hz, sample_rate_hz=rate_hz, order=2)
    t = np.arange(4000) / rate_hz
    y = np.array([low_pass.update(v) for v in np.sin(2 * np.pi * cutoff_hz * t)])
    amplitude = np.max(np.abs(y[-400:]))           # after the transient
    assert amplitude == pytest.approx(1 / math.sqrt(2), rel=2e-3)


def test_starts_at_steady_state_and_resets() -> None:
    low_pass = LowPassFilter(cutoff_hz=1.0, sample_rate_hz=100.0)
    assert low_pass.update(0.006) == pytest.approx(0.006, abs=1e-15)
    low_pass.update(0.012)
    low_pass.reset()
    assert not low_pass.primed
    assert low_pass.update(0.012) == pytest.approx(0.012, abs=1e-15)


def test_state_is_kept_across_samples() -> None:
    low_pass = LowPassFilter(cutoff_hz=1.0, sample_rate_hz=100.0)
    low_pass.update(0.0)
    first = low_pass.update(1.0)
    second = low_pass.update(1.0)
    assert 0.0 < first < second < 1.0


@pytest.mark.parametrize('kwargs', [dict(cutoff_hz=50.0, sample_rate_hz=100.0),
                                    dict(cutoff_hz=0.0, sample_rate_hz=100.0),
                                    dict(cutoff_hz=5.0, sample_rate_hz=-1.0),
                                    dict(cutoff_hz=5.0, sample_rate_hz=100.0, order=0),
                                    dict(cutoff_hz=float('nan'), sample_rate_hz=100.0)])
def test_impossible_designs_are_refused(kwargs) -> None:
    with pytest.raises(FilterDesignError):
        LowPassFilter(**kwargs)


def test_nan_is_refused_and_does_not_poison_the_state() -> None:
    low_pass = LowPassFilter(cutoff_hz=2.0, sample_rate_hz=100.0)
    low_pass.update(0.006)
    with pytest.raises(FilterInputError):
        low_pass.update(float('nan'))
    assert low_pass.update(0.006) == pytest.approx(0.006, abs=1e-15)


def test_the_bank_filters_an_ensemble_exactly_as_one_filter_per_channel() -> None:
    """The simulator runs LowPassBank on (members, channels); the sensors node LowPassFilter."""
    import numpy as np

    from gastro_sensors.filters import LowPassBank

    rng = np.random.default_rng(5)
    samples = 0.006 + 1e-3 * rng.standard_normal((300, 3, 7))
    samples[100:104, 1, 2] = np.nan             # a gap on one channel of one member
    bank = LowPassBank(cutoff_hz=10.0, sample_rate_hz=200.0, order=2, shape=(3, 7))
    singles = [[LowPassFilter(cutoff_hz=10.0, sample_rate_hz=200.0, order=2) for _ in range(7)]
               for _ in range(3)]
    for row in samples:
        out = bank.update(row)
        for m in range(3):
            for j in range(7):
                if np.isfinite(row[m, j]):
                    assert out[m, j] == singles[m][j].update(row[m, j])
                else:
                    assert np.isnan(out[m, j])
                    singles[m][j].reset()          # what the sweep does after a gap


def test_calibration_on_arrays_is_the_scalar_curve() -> None:
    import numpy as np

    from gastro_description.calibration import Calibration, counts_to_displacement_m

    curves = [Calibration('inverse_sqrt', (-0.005, 1.2247, 0.0)),
              Calibration('inverse_sqrt', (-0.004, 1.2, 30.0)),
              Calibration('polynomial', (0.02, -1e-6, 1e-12))]
    counts = np.random.default_rng(6).integers(0, 65536, (50, 4, 3)).astype(float)
    counts[0, 0, 1] = 10.0                          # below the ambient term: undefined
    got = counts_to_displacement_m(curves, counts)
    for index in np.ndindex(counts.shape):
        expected = curves[index[-1]].counts_to_displacement_m(counts[index])
        assert (np.isnan(got[index]) and np.isnan(expected)) or got[index] == expected


ENGINES = [pytest.param(None, id='default'), pytest.param(False, id='interpreted')]


@pytest.mark.parametrize('engine', ENGINES)
@pytest.mark.parametrize('order', [1, 2, 4])
def test_a_gap_restarts_a_channel_as_lfilter_started_after_it(order, engine) -> None:
    """Members x channels with NaN gaps: each channel's stretch between gaps is lfilter (the
    transfer-function form, independent of the sections) started at that stretch's first
    sample, a gap gives NaN; both the compiled and the interpreted run of the one kernel."""
    rng = np.random.default_rng(order)
    shape = (3, 4)
    samples = 0.006 + 1e-3 * rng.standard_normal((600,) + shape)
    samples[rng.random(samples.shape) < 0.01] = np.nan
    bank = LowPassBank(cutoff_hz=10.0, sample_rate_hz=200.0, order=order, shape=shape,
                       compiled=engine)
    out = np.array([bank.update(row) for row in samples])
    b, a = signal.butter(order, 10.0, fs=200.0)
    for index in np.ndindex(shape):
        record, got = samples[(slice(None),) + index], out[(slice(None),) + index]
        assert np.array_equal(np.isnan(got), np.isnan(record))
        edges = np.flatnonzero(np.diff(np.concatenate([[0], np.isfinite(record), [0]])))
        for start, stop in zip(edges[::2], edges[1::2]):
            stretch = record[start:stop]
            expected, _ = signal.lfilter(b, a, stretch, zi=signal.lfilter_zi(b, a) * stretch[0])
            np.testing.assert_allclose(got[start:stop], expected, rtol=0, atol=1e-10)


def test_interpreted_on_request_and_compiled_refused_without_numba() -> None:
    bank = LowPassBank(cutoff_hz=10.0, sample_rate_hz=200.0, compiled=False)
    assert not bank.compiled
    if compiled():
        assert LowPassBank(cutoff_hz=10.0, sample_rate_hz=200.0).compiled
    else:
        with pytest.raises(FilterDesignError, match='compiled=True'):
            LowPassBank(cutoff_hz=10.0, sample_rate_hz=200.0, compiled=True)
