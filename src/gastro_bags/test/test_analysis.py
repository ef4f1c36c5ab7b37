"""Run analysis on synthetic bags whose figures are known in closed form."""

import math

import numpy as np
import pytest

from gastro_bags.analysis import (
    AnalysisError,
    analyze_run,
    autocorrelation_period,
    evaluate_reference,
    forward_lag,
)
from gastro_bags.bagdata import ReferenceMessages, load_bag
from gastro_bags.run_info import RunInfo
from gastro_control.reference import ReferencePreview
from gastro_description.diagnostics import Condition
from gastro_description.rig import load_rig
from gastro_testing.synthetic_bags import SyntheticRun, channel_lags, write_synthetic_bag

RIG = load_rig()
BIAS = (0.001, -0.0005, 0.0, 0.002, 0.001, -0.001, 0.0015)
EPISODES = (('actuation: pa1', 1, Condition.WATCHDOG, 10.0, 12.0),
            ('actuation: pa1', 1, Condition.WATCHDOG, 30.0, 31.0),
            ('controller: ma1', 1, Condition.STALE, 20.0, 25.0))
RUN = SyntheticRun(duration_s=120.0, rate_hz=10.0, preview_points=6, bias_m=BIAS,
                   episodes=EPISODES, run_info=RunInfo(controller='pd', reference='sinusoid'))
COMMANDS_RUN = SyntheticRun(**{**RUN.__dict__, 'duration_s': 50.0, 'state': False,
                               'dropout': ('ma1', 40.0, 43.0)})


@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    root = tmp_path_factory.mktemp('synthetic')
    write_synthetic_bag(root / 'state', RIG, RUN)
    write_synthetic_bag(root / 'commands', RIG, COMMANDS_RUN)
    return root


def _stamps(run):
    return run.start_s + np.arange(int(round(run.duration_s * run.rate_hz))) / run.rate_hz


def _window_starts(run, transient_s=0.0):
    """Each channel's window start, from the synthetic wave's own lags: the channel's wave
    begins at its lag (the last sample at the hold is at or before it), plus the transient."""
    t = _stamps(run)
    starts = []
    for lag in channel_lags(RIG, run).values():
        onset = t[t <= run.start_s + lag + 1e-9].max() if lag > 0 else run.start_s
        starts.append(max(onset, run.start_s) + transient_s)
    return np.array(starts)


def _expected_force(run, transient_s=0.0):
    t = _stamps(run)
    lags = np.array(list(channel_lags(RIG, run).values()))
    force = run.force_amplitude_n * np.sin(2 * math.pi * run.frequency_hz *
                                           (t[:, None] - run.start_s - lags[None, :]))
    return [force[t >= start - 1e-9, j] for j, start in enumerate(_window_starts(run,
                                                                                 transient_s))]


def test_rmse_is_the_known_bias_and_segments_average_channels(bags):
    figures = analyze_run(load_bag(bags / 'state', channels=RIG.channel_names), RIG).figures
    for channel, bias in zip(figures.channels, BIAS):
        assert channel.rmse_mm == pytest.approx(abs(bias) * 1e3, abs=1e-5)
        assert channel.uncovered_samples == 0
    # each channel from where its wave began (the wave travels PA -> TA at 2 mm/s)
    t = _stamps(RUN)
    for channel, start in zip(figures.channels, _window_starts(RUN)):
        assert channel.samples == np.count_nonzero(t >= start - 1e-9), channel
        assert channel.window_s == pytest.approx((start, t[-1]))
    expected = {'pa': (1.0 + 0.5) / 2, 'ma': (0.0 + 2.0) / 2, 'ta': (1.0 + 1.0 + 1.5) / 3}
    assert figures.segment_rmse_mm == pytest.approx(expected, abs=1e-5)
    assert figures.mean_rmse_mm == pytest.approx(np.mean(list(expected.values())), abs=1e-5)
    assert figures.controller == 'pd' and figures.reference_shape == 'sinusoid'


@pytest.mark.parametrize('source', ['state', 'commands'])
def test_control_norm_from_state_or_from_commands(bags, source):
    figures = analyze_run(load_bag(bags / source, channels=RIG.channel_names), RIG,
                          transient_s=15.0).figures
    force = _expected_force(RUN if source == 'state' else COMMANDS_RUN, transient_s=15.0)
    for index, channel in enumerate(figures.channels):
        if force[index].size == 0:   # its wave began too late in the run: no window
            assert channel.window_s is None and math.isnan(channel.control_norm), channel
            continue
        assert channel.control_norm == pytest.approx(
            math.sqrt(np.sum(force[index] ** 2)), rel=1e-6)
        assert channel.control_rms_n == pytest.approx(
            math.sqrt(np.mean(force[index] ** 2)), rel=1e-6)
        assert channel.control_rate_hz == pytest.approx(10.0, rel=1e-6)
    assert figures.control_source.startswith('control/state' if source == 'state'
                                             else 'pressure_cmd')


def test_transient_is_skipped(bags):
    data = load_bag(bags / 'state', channels=RIG.channel_names)
    figures = analyze_run(data, RIG, transient_s=30.0).figures
    t = _stamps(RUN)
    for channel, start in zip(figures.channels, _window_starts(RUN, transient_s=30.0)):
        assert channel.samples == np.count_nonzero(t >= start - 1e-9), channel
    assert figures.window_s[0] == pytest.approx(RUN.start_s + 30.0)
    with pytest.raises(AnalysisError, match='nothing left'):
        analyze_run(data, RIG, transient_s=500.0)


def test_peak_occlusion_wave_period_and_speed(bags):
    figures = analyze_run(load_bag(bags / 'state', channels=RIG.channel_names), RIG).figures
    for channel, bias in zip(figures.channels, BIAS):
        radius = RIG.segment(channel.segment).radius_m
        peak = RUN.offset_m + RUN.amplitude_m + bias
        assert channel.peak_displacement_mm == pytest.approx(peak * 1e3, abs=2e-3)
        assert channel.peak_occlusion_pct == pytest.approx(
            (peak - RIG.course.neutral_m) / radius * 100, abs=0.02)
    assert figures.wave.period_s == pytest.approx(20.0, rel=0.01)
    assert figures.wave.reference_period_s == pytest.approx(20.0, rel=0.01)
    assert figures.wave.speed_m_s == pytest.approx(RUN.wave_speed_m_s, rel=0.03)
    assert figures.wave.reference_speed_m_s == pytest.approx(RUN.wave_speed_m_s, rel=0.03)
    lags = list(channel_lags(RIG, RUN).values())
    assert figures.wave.arrival_s == pytest.approx(lags, abs=1.0)


def test_watchdog_trips_and_stale_time_from_diagnostics(bags):
    figures = analyze_run(load_bag(bags / 'state', channels=RIG.channel_names), RIG).figures
    assert figures.diagnostics.watchdog_trips == 2
    assert figures.diagnostics.watchdog_by_status == {'actuation: pa1': 2}
    # diagnostics every 0.5 s: the 5 s episode is seen from its first to its last report
    assert figures.diagnostics.stale_by_status['controller: ma1'] == pytest.approx(5.0, abs=0.5)
    assert all(channel.sensor_gap_s == 0.0 for channel in figures.channels)


def test_sensor_gap_time_from_the_stamps(bags):
    figures = analyze_run(load_bag(bags / 'commands', channels=RIG.channel_names), RIG).figures
    gaps = {channel.channel: channel.sensor_gap_s for channel in figures.channels}
    # samples at 39.9 s and 43.0 s: a 3.1 s gap, less the 0.2 s threshold (2 x 0.1 s interval)
    assert gaps.pop('ma1') == pytest.approx(2.9, abs=1e-6)
    assert set(gaps.values()) == {0.0}


def _sinusoid_messages(preview_dt=0.1, points=6, rate=10.0, duration=30.0):
    stamps = np.arange(0.0, duration, 1.0 / rate)
    offsets = np.arange(points) * preview_dt
    omega = 2 * math.pi * 0.05
    when = stamps[:, None] + offsets[None, :]
    positions = (0.006 + 0.004 * np.sin(omega * when))[:, :, None]
    velocities = (0.004 * omega * np.cos(omega * when))[:, :, None]
    accelerations = (-0.004 * omega ** 2 * np.sin(omega * when))[:, :, None]
    return ReferenceMessages(('pa1',), stamps, np.tile(offsets, (stamps.size, 1)), positions,
                             velocities, accelerations)


def test_reference_interpolation_against_the_closed_form():
    reference = _sinusoid_messages()
    t = np.random.default_rng(1).uniform(0.0, 29.5, 2000)
    value = evaluate_reference(reference, t, 0)
    exact = 0.006 + 0.004 * np.sin(2 * math.pi * 0.05 * t)
    assert np.max(np.abs(value - exact)) < 1e-9
    # the controller's own preview code gives the same values at the same instants
    stamps = reference.stamps_s
    for instant in t[:50]:
        row = int(np.searchsorted(stamps, instant, side='right')) - 1
        preview = ReferencePreview.from_points(
            stamp_s=float(stamps[row]), joint_names=['pa1'], channel_names=['pa1'],
            offsets_s=list(reference.offsets_s[row]),
            positions=reference.positions_m[row].tolist(),
            velocities=reference.velocities_m_s[row].tolist(),
            accelerations=reference.accelerations_m_s2[row].tolist())
        sample, exhausted = preview.sample(instant)
        assert not exhausted[0]
        assert evaluate_reference(reference, np.array([instant]), 0)[0] == pytest.approx(
            sample.position_m[0], abs=1e-15)
    # before the first message and beyond the last preview: not covered
    outside = evaluate_reference(reference, np.array([-0.1, 29.9 + 0.6]), 0)
    assert np.all(np.isnan(outside))


def test_lag_and_period_estimators_on_known_signals():
    rate = 20.0
    t = np.arange(0, 200, 1 / rate)
    rng = np.random.default_rng(2)
    leading = np.sin(2 * math.pi * 0.05 * t) + 0.05 * rng.standard_normal(t.size)
    trailing = np.sin(2 * math.pi * 0.05 * (t - 7.3)) + 0.05 * rng.standard_normal(t.size)
    assert forward_lag(leading, trailing, rate, 20.0) == pytest.approx(7.3, abs=0.1)
    sawtooth = (t * 0.05) % 1.0
    assert autocorrelation_period(sawtooth, rate) == pytest.approx(20.0, abs=0.05)
    assert math.isnan(autocorrelation_period(np.ones(100), rate))


def test_sqlite3_and_bare_storage_files_give_the_same_figures(bags, tmp_path):
    run = SyntheticRun(**{**RUN.__dict__, 'duration_s': 20.0, 'storage': 'sqlite3'})
    write_synthetic_bag(tmp_path / 'sqlite', RIG, run)
    write_synthetic_bag(tmp_path / 'mcap', RIG, SyntheticRun(**{**run.__dict__,
                                                                'storage': 'mcap'}))
    figures = [analyze_run(load_bag(path, channels=RIG.channel_names), RIG).figures
               for path in (tmp_path / 'sqlite', tmp_path / 'mcap',
                            tmp_path / 'mcap' / 'mcap.mcap', tmp_path / 'sqlite' / 'sqlite.db3')]
    for other in figures[1:]:
        assert other.channels == figures[0].channels
    assert figures[0].run_info['controller'] == 'pd'


def test_the_report_says_which_window_each_channel_had_and_why_a_window_is_short(tmp_path):
    from gastro_bags.report import channel_windows, definitions, window_shortfall
    run = SyntheticRun(**{**RUN.__dict__, 'duration_s': 40.0,
                          'run_info': RunInfo(controller='pd', reference='sinusoid',
                                              extra={'duration_s': '45'})})
    write_synthetic_bag(tmp_path / 'bag', RIG, run)
    figures = analyze_run(load_bag(tmp_path / 'bag', channels=RIG.channel_names), RIG,
                          transient_s=5.0).figures
    text = channel_windows(figures)
    # pa1 from the start, later channels from their wave onset, the far ones never reached
    assert text.startswith('channel windows: pa1')
    never = [c.channel for c in figures.channels if c.window_s is None]
    assert never and all(f'{name}: no wave in the run (no figures)' in text for name in never)
    # the bag holds 40 s (its last sample at +39.9 s) of a run whose info says 45: the window
    # is 5.1 s short of the 40 s planned after the transient, and says so
    shortfall = window_shortfall(figures)
    assert 'the window is 5.1 s short of the 40 s planned' in shortfall, shortfall
    assert any(shortfall in line for line in definitions([figures]))

    # a whole run: nothing said
    whole = SyntheticRun(**{**run.__dict__, 'run_info': RunInfo(
        controller='pd', reference='sinusoid', extra={'duration_s': '40'})})
    write_synthetic_bag(tmp_path / 'whole', RIG, whole)
    assert window_shortfall(analyze_run(load_bag(tmp_path / 'whole', channels=RIG.channel_names),
                                        RIG, transient_s=5.0).figures) == ''
