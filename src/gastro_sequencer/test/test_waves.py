"""Waveforms, their derivatives, the sawtooth edge, phase lags and the course check."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import cumulative_trapezoid

from gastro_description.kernels import kernels_wanted
from gastro_description.rig import load_rig
from gastro_sequencer import waves
from gastro_sequencer.waves import (
    TravellingWave,
    WaveError,
    WaveShape,
    WaveSpec,
    lags_from_segments,
    lags_from_speed,
    travelling_wave_loops,
    waveform,
)

RIG = load_rig()
PAPER = WaveSpec(WaveShape.SINUSOID, 0.05, 0.004, 0.006)


def central_difference(function, t: np.ndarray, h: float) -> np.ndarray:
    return (function(t + h) - function(t - h)) / (2.0 * h)


def test_sinusoid_matches_closed_form_and_its_derivatives() -> None:
    t = np.linspace(0.0, 60.0, 2001)
    wave = waveform(PAPER, t)
    omega = 2.0 * math.pi * 0.05
    assert wave.position_m == pytest.approx(0.006 + 0.004 * np.sin(omega * t), abs=1e-15)
    assert wave.velocity_m_s == pytest.approx(0.004 * omega * np.cos(omega * t), abs=1e-15)
    assert wave.acceleration_m_s2 == pytest.approx(-0.004 * omega ** 2 * np.sin(omega * t),
                                                   abs=1e-15)
    # the paper's numbers: 4 mm about 6 mm, 20 s period
    assert wave.position_m.max() == pytest.approx(0.010, abs=1e-9)
    assert wave.position_m.min() == pytest.approx(0.002, abs=1e-9)
    assert waveform(PAPER, np.array([25.0])).position_m[0] == pytest.approx(
        waveform(PAPER, np.array([5.0])).position_m[0])


def test_sinusoid_derivatives_against_finite_differences() -> None:
    t = np.linspace(0.5, 50.0, 400)
    h = 1e-4
    position = lambda s: waveform(PAPER, s).position_m  # noqa: E731
    velocity = lambda s: waveform(PAPER, s).velocity_m_s  # noqa: E731
    assert waveform(PAPER, t).velocity_m_s == pytest.approx(
        central_difference(position, t, h), abs=1e-10)
    assert waveform(PAPER, t).acceleration_m_s2 == pytest.approx(
        central_difference(velocity, t, h), abs=1e-10)


def test_hold_before_phase_zero_and_continuous_arrival() -> None:
    t = np.array([-30.0, -1.0, -1e-9])
    for shape in WaveShape:
        spec = WaveSpec(shape, 0.05, 0.004, 0.006, 0.5 if shape is WaveShape.SAWTOOTH else 0.0)
        wave = waveform(spec, t)
        assert wave.position_m == pytest.approx([0.006] * 3, abs=0.0)
        assert np.all(wave.velocity_m_s == 0.0) and np.all(wave.acceleration_m_s2 == 0.0)
        # the position is continuous where the wave arrives
        assert waveform(spec, np.array([1e-9])).position_m[0] == pytest.approx(0.006, abs=1e-11)


def test_ideal_sawtooth_matches_scipy_and_keeps_the_ramp_slope() -> None:
    spec = WaveSpec(WaveShape.SAWTOOTH, 0.05, 0.004, 0.006, 0.0)
    t = np.linspace(0.0, 80.0, 4001)
    # scipy's sawtooth rises from -1 to 1 over 2*pi; ours crosses the offset at phase zero
    reference = 0.006 + 0.004 * signal.sawtooth(2.0 * math.pi * (0.05 * t + 0.5), width=1.0)
    wave = waveform(spec, t)
    assert wave.position_m == pytest.approx(reference, abs=1e-12)
    assert np.all(wave.velocity_m_s == pytest.approx(2 * 0.004 * 0.05))
    assert np.all(wave.acceleration_m_s2 == 0.0)
    # the jump is at phase 1/2: 10 s after phase zero, from the top to the bottom
    before, after = waveform(spec, np.array([10.0 - 1e-9, 10.0 + 1e-9])).position_m
    assert before == pytest.approx(0.010, abs=1e-9)
    assert after == pytest.approx(0.002, abs=1e-9)


def test_smoothed_sawtooth_edge_is_c2_and_its_derivatives_are_exact() -> None:
    spec = WaveSpec(WaveShape.SAWTOOTH, 0.05, 0.004, 0.006, 0.5)
    ramp = spec.period_s - spec.edge_s
    edge_start = 0.5 * ramp  # phase zero is mid-ramp
    edge_end = edge_start + spec.edge_s
    eps = 1e-7
    for t_edge in (edge_start, edge_end, edge_start + spec.period_s):
        left = waveform(spec, np.array([t_edge - eps]))
        right = waveform(spec, np.array([t_edge + eps]))
        assert right.position_m[0] == pytest.approx(left.position_m[0], abs=1e-9)
        assert right.velocity_m_s[0] == pytest.approx(left.velocity_m_s[0], abs=1e-8)
        assert right.acceleration_m_s2[0] == pytest.approx(left.acceleration_m_s2[0], abs=1e-5)
    # the edge goes top -> bottom
    assert waveform(spec, np.array([edge_start])).position_m[0] == pytest.approx(0.010)
    assert waveform(spec, np.array([edge_end])).position_m[0] == pytest.approx(0.002)
    # the derivatives are those of the published position: integrate them back
    t = np.linspace(edge_start - 1.0, edge_end + 1.0, 200001)
    wave = waveform(spec, t)
    rebuilt_v = wave.velocity_m_s[0] + cumulative_trapezoid(wave.acceleration_m_s2, t, initial=0)
    rebuilt_p = wave.position_m[0] + cumulative_trapezoid(wave.velocity_m_s, t, initial=0)
    np.testing.assert_allclose(rebuilt_v, wave.velocity_m_s, rtol=0, atol=1e-6)
    np.testing.assert_allclose(rebuilt_p, wave.position_m, rtol=0, atol=1e-8)
    # the fall is bounded, and the exact bounds include the small overshoot
    low, high = spec.bounds_m()
    dense = waveform(spec, np.linspace(0.0, 40.0, 400001)).position_m
    assert dense.max() == pytest.approx(high, abs=1e-10)
    assert dense.min() == pytest.approx(low, abs=1e-10)
    assert 0.0 < high - 0.010 < 1e-5
    assert np.abs(wave.velocity_m_s).max() < 2.0 * 2 * 0.004 / spec.edge_s


def test_phase_lags_follow_positions_and_speed() -> None:
    lags = lags_from_speed(RIG, 0.002)
    positions = np.array([channel.position_m for channel in RIG.channels])
    assert lags == pytest.approx((positions - positions[0]) / 0.002)
    # pa1 (RiSPA 1+2 at 5, 15 mm) -> ta3 (RiSPA 12 at 115 mm): 105 mm at 2 mm/s
    assert lags[0] == 0.0
    assert lags[-1] == pytest.approx(52.5)
    wave = TravellingWave(PAPER, RIG.channel_names, lags)
    # each channel is the first one delayed by its lag
    t = np.linspace(0.0, 120.0, 601)
    values = wave.evaluate(t).position_m
    for index, lag in enumerate(lags):
        assert values[:, index] == pytest.approx(waveform(PAPER, t - lag).position_m)
    # a channel holds the offset until the wave reaches it
    assert wave.evaluate(np.array([52.4])).position_m[0, -1] == 0.006


def test_explicit_segment_lags() -> None:
    lags = lags_from_segments(RIG, {'pa': 0.0, 'ma': 7.0, 'ta': 14.0})
    assert lags.tolist() == [0.0, 0.0, 7.0, 7.0, 14.0, 14.0, 14.0]
    assert lags_from_segments(RIG, [0.0, 1.0, 2.0]).tolist() == [0, 0, 1, 1, 2, 2, 2]
    with pytest.raises(WaveError, match='one lag per segment'):
        lags_from_segments(RIG, [0.0, 1.0])
    with pytest.raises(WaveError, match='unknown segment'):
        lags_from_segments(RIG, {'pa': 0.0, 'ma': 1.0, 'ta': 2.0, 'duodenum': 3.0})
    with pytest.raises(WaveError, match=">= 0"):
        lags_from_segments(RIG, [0.0, -1.0, 2.0])
    with pytest.raises(WaveError, match='wave_speed_m_s must be > 0'):
        lags_from_speed(RIG, 0.0)


@pytest.mark.parametrize('amplitude_m, offset_m, problem', [
    (0.013, 0.006, 'beyond the bellows course max 18 mm'),
    (0.004, 0.015, 'beyond the bellows course max 18 mm'),
    (0.007, 0.006, 'below the bellows course min 0 mm'),
])
def test_waves_outside_the_course_are_refused(amplitude_m, offset_m, problem) -> None:
    spec = WaveSpec(WaveShape.SINUSOID, 0.05, amplitude_m, offset_m)
    with pytest.raises(WaveError, match=problem):
        TravellingWave.on_rig(RIG, spec, wave_speed_m_s=0.002)


def test_sawtooth_overshoot_counts_in_the_course_check() -> None:
    # offset + amplitude exactly 18 mm: the ideal sawtooth fits, the smoothed edge's tiny
    # overshoot does not.
    WaveSpec(WaveShape.SAWTOOTH, 0.05, 0.006, 0.012, 0.0).check_course(RIG.course)
    with pytest.raises(WaveError, match='beyond the bellows course max'):
        WaveSpec(WaveShape.SAWTOOTH, 0.05, 0.006, 0.012, 0.5).check_course(RIG.course)


@pytest.mark.parametrize('kwargs, problem', [
    ({'frequency_hz': 0.0}, 'frequency_hz must be > 0'),
    ({'frequency_hz': math.nan}, 'frequency_hz must be finite'),
    ({'amplitude_m': -0.001}, 'amplitude_m must be >= 0'),
    ({'edge_s': 11.0, 'shape': 'sawtooth'}, 'at most half the period'),
    ({'shape': 'square'}, 'wave must be one of sinusoid, sawtooth'),
])
def test_bad_wave_specs_say_what_is_wrong(kwargs, problem) -> None:
    values = {'shape': 'sinusoid', 'frequency_hz': 0.05, 'amplitude_m': 0.004,
              'offset_m': 0.006, 'edge_s': 0.0} | kwargs
    with pytest.raises(WaveError, match=problem):
        WaveSpec(**values)


def test_established_wave_plays_every_channel_at_its_phase_from_phase_zero() -> None:
    rig = load_rig()
    spec = WaveSpec(WaveShape.SINUSOID, 0.05, 0.004, 0.006, 0.0)
    first = TravellingWave.on_rig(rig, spec, wave_speed_m_s=0.002)
    established = TravellingWave(spec, first.channel_names, first.lags_s, established=True)
    times = np.linspace(0.0, 60.0, 601)
    values = established.evaluate(times)
    omega = 2.0 * math.pi * 0.05
    tau = times[:, None] - first.lags_s[None, :]
    # closed form of a wave that has always been travelling (no hold anywhere from phase zero)
    np.testing.assert_allclose(values.position_m, 0.006 + 0.004 * np.sin(omega * tau),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(values.velocity_m_s, 0.004 * omega * np.cos(omega * tau),
                               rtol=0, atol=1e-12)
    # once the wave reached a channel the two starts agree; before, the first-wave start holds
    reached = tau >= 0.0
    assert np.array_equal(values.position_m[reached], first.evaluate(times).position_m[reached])
    assert np.all(first.evaluate(times).position_m[~reached] == 0.006)
    assert not np.allclose(values.position_m[~reached], 0.006)
    # before phase zero (not started) both hold the offset
    assert np.all(established.evaluate(np.array([-1.0])).position_m == 0.006)


def _sample_cases():
    for established in (False, True):
        for shape, edge_s in ((WaveShape.SINUSOID, 0.0), (WaveShape.SAWTOOTH, 0.0),
                              (WaveShape.SAWTOOTH, 0.5), (WaveShape.SAWTOOTH, 2.0)):
            yield shape, edge_s, established


def _times(grid_s: float = 0.005) -> np.ndarray:
    # before phase zero, before each lag, on ramps and edges, many periods on
    rng = np.random.default_rng(0)
    return np.concatenate([rng.uniform(-30.0, 200.0, 2000), np.arange(0.0, 40.0, grid_s)])


def _wave(shape, edge_s, established) -> TravellingWave:
    spec = WaveSpec(shape=shape, frequency_hz=0.05, amplitude_m=0.004, offset_m=0.006,
                    edge_s=edge_s)
    return TravellingWave(spec, RIG.channel_names, np.linspace(0.0, 7.3, len(RIG.channels)),
                          established=established)


@pytest.mark.parametrize('compiled', [False, True])
@pytest.mark.parametrize('shape, edge_s, established', list(_sample_cases()))
def test_the_sample_is_the_evaluated_row(shape, edge_s, established, compiled,
                                         monkeypatch) -> None:
    # sample, plain Python loops or compiled (where the process has numba), against evaluate
    # (numpy, the reference): bit for bit
    if compiled:
        pytest.importorskip('numba')
    else:
        monkeypatch.delitem(sys.modules, 'numba', raising=False)
    monkeypatch.setattr(waves, '_KERNEL', None)
    assert (waves.sample_kernel() is travelling_wave_loops) is not compiled or \
        not kernels_wanted()
    wave = _wave(shape, edge_s, established)
    # a 20 ms grid (25 samples on the shortest edge, 0.5 s) beside the 2000 random times: one
    # evaluate call per time is what costs, 16 cases (the 5 ms grid took 2.5x as long)
    for t in _times(grid_s=0.02):
        position, velocity, acceleration = wave.sample(float(t))
        row = wave.evaluate(np.array([t]))
        np.testing.assert_array_equal(position, row.position_m[0])
        np.testing.assert_array_equal(velocity, row.velocity_m_s[0])
        np.testing.assert_array_equal(acceleration, row.acceleration_m_s2[0])


@pytest.fixture(scope='module')
def old_compiled_kernel():
    """The loops compiled as the sequencer compiled them before issue 28 (once per module)."""
    numba = pytest.importorskip('numba')
    return numba.njit(cache=False, fastmath=False, error_model='numpy')(travelling_wave_loops)


@pytest.mark.parametrize('shape, edge_s, established', list(_sample_cases()))
def test_the_sample_is_the_old_compiled_kernels(shape, edge_s, established, old_compiled_kernel,
                                                monkeypatch) -> None:
    # Before issue 28 the sequencer sampled with these loops compiled by numba; the plain
    # loops give those numbers bit for bit (the run's references did not change).
    kernel = old_compiled_kernel
    monkeypatch.setattr(waves, '_KERNEL', travelling_wave_loops)   # the plain loops
    wave = _wave(shape, edge_s, established)
    constants = wave._kernel_constants  # what the old sample passed the kernel
    for t in _times()[::4]:
        compiled = np.empty((3, len(RIG.channels)))
        kernel(constants, float(t), wave.lags_s, compiled)
        np.testing.assert_array_equal(np.stack(wave.sample(float(t))), compiled)
