"""Contact figures of a run, from a bag written with rosbags and read back (hand-worked values)."""

from __future__ import annotations

import math

import pytest

from gastro_bags.analysis import OUTSIDE_CONTACT_MAX_N, AnalysisError, analyze_run
from gastro_bags.bagdata import load_bag
from gastro_description.rig import load_rig
from gastro_testing.synthetic_bags import SyntheticRun, write_synthetic_bag

RIG = load_rig()


def test_contact_force_time_above_threshold_and_rmse_outside_contact(tmp_path) -> None:
    # ma1 is squeezed with 1.5 N from 10 s to 25 s of a 40 s run and lags its reference by
    # 1 mm meanwhile; everywhere else it tracks exactly
    run = SyntheticRun(duration_s=40.0, rate_hz=50.0,
                       contact=(('ma1', 10.0, 25.0, 1.5, 0.001),))
    bag = tmp_path / 'contact'
    write_synthetic_bag(bag, RIG, run)
    data = load_bag(bag, channels=RIG.channel_names)
    assert set(data.contact_force) == {'ma1'}
    figures = analyze_run(data, RIG, contact_threshold_n=0.5).figures
    by_name = {c.channel: c for c in figures.channels}
    contact = by_name['ma1'].contact
    window = figures.window_s[1] - figures.window_s[0]        # 39.98 s: first to last sample
    assert contact.samples == 2000
    # 15 s of 1.5 N held over the window (each sample held 20 ms, the last to the window end)
    assert contact.mean_force_n == pytest.approx(1.5 * 15.0 / window, rel=1e-3)
    assert contact.peak_force_n == 1.5
    assert contact.time_above_s == pytest.approx(15.0, abs=0.021)
    # (the reference is the controller's quintic interpolation of its preview: ~1e-7 mm off)
    assert contact.rmse_outside_contact_mm == pytest.approx(0.0, abs=1e-5)
    # ma1's window (from its wave onset: the wave travels PA -> TA) carries the shortfall:
    # 1 mm on every sample of the squeeze (10-25 s) inside it
    w0, w1 = by_name['ma1'].window_s
    stamps = [run.start_s + k / run.rate_hz for k in range(2000)]
    inside = [t for t in stamps if w0 - 1e-9 <= t <= w1 + 1e-9]
    squeezed = [t for t in inside if run.start_s + 10.0 - 1e-9 <= t < run.start_s + 25.0 - 1e-9]
    assert by_name['ma1'].samples == len(inside)
    assert by_name['ma1'].rmse_mm == pytest.approx(math.sqrt(len(squeezed) / len(inside)),
                                                   rel=1e-3)
    assert by_name['pa1'].contact is None                      # no topic, no figures


def test_a_threshold_above_the_force_counts_no_contact_time(tmp_path) -> None:
    run = SyntheticRun(duration_s=20.0, contact=(('ta1', 5.0, 10.0, 0.4, 0.0),))
    bag = tmp_path / 'light'
    write_synthetic_bag(bag, RIG, run)
    figures = analyze_run(load_bag(bag, channels=RIG.channel_names), RIG,
                          contact_threshold_n=0.5).figures
    contact = {c.channel: c for c in figures.channels}['ta1'].contact
    assert contact.time_above_s == 0.0 and contact.peak_force_n == pytest.approx(0.4)


def test_the_analysis_command_prints_the_contact_table(tmp_path, capsys) -> None:
    from gastro_bags.cli import main
    run = SyntheticRun(duration_s=20.0, contact=(('ma2', 5.0, 10.0, 2.0, 0.0),))
    bag = tmp_path / 'printed'
    write_synthetic_bag(bag, RIG, run)
    assert main([str(bag), '--contact-threshold', '1.0', '--no-paper']) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if ' ma2 ' in f' {line} ' and 'ma2' in line
               and '2.000' in line)
    assert '1' in row.split() and '5.00' in row.split()    # threshold 1 N, 5 s above it


def test_a_ring_yielding_below_the_threshold_is_in_contact(tmp_path) -> None:
    # ma1 held at 0.3 N (over the 0.05 N contact level, under the 0.5 N threshold) from 5 s to
    # 15 s and 1 mm off its (unshaped) reference meanwhile, as a ring yielding to a sample:
    # that is contact, not a tracking error outside it
    run = SyntheticRun(duration_s=20.0, rate_hz=50.0, contact=(('ma1', 5.0, 15.0, 0.3, 0.001),))
    bag = tmp_path / 'yield'
    write_synthetic_bag(bag, RIG, run)
    data = load_bag(bag, channels=RIG.channel_names)
    contact = {c.channel: c for c in analyze_run(data, RIG).figures.channels}['ma1'].contact
    assert contact.contact_level_n == OUTSIDE_CONTACT_MAX_N == 0.05
    assert contact.time_above_s == 0.0
    assert contact.rmse_outside_contact_mm == pytest.approx(0.0, abs=1e-5)
    assert contact.samples_outside == pytest.approx(500, abs=2)      # the 10 s without force
    # the level at the threshold (the analysis's former definition) counts the yield as error:
    # 500 of ~1000 samples 1 mm off
    at_threshold = {c.channel: c for c in analyze_run(
        data, RIG, contact_level_n=0.5).figures.channels}['ma1'].contact
    assert at_threshold.rmse_outside_contact_mm == pytest.approx(math.sqrt(0.5), rel=0.01)
    with pytest.raises(AnalysisError, match='contact level'):
        analyze_run(data, RIG, contact_threshold_n=0.5, contact_level_n=0.6)


def test_segment_figures_and_the_comparison_beside_the_anchor(tmp_path, capsys) -> None:
    from gastro_bags.cli import main
    bags = []
    # the "law alone" presses MA's rings with 2 N for 8 s; the "admittance" with 0.4 N
    for label, force in (('alone', 2.0), ('admittance', 0.4)):
        run = SyntheticRun(duration_s=20.0, rate_hz=50.0,
                           contact=(('ma1', 4.0, 12.0, force, 0.0), ('ma2', 6.0, 10.0, force,
                                                                      0.0)))
        bags.append(tmp_path / label)
        write_synthetic_bag(bags[-1], RIG, run)
    analyses = [analyze_run(load_bag(b, channels=RIG.channel_names), RIG).figures
                for b in bags]
    ma = analyses[0].segment_contact['ma']
    channels = {c.channel: c.contact for c in analyses[0].channels}
    assert set(analyses[0].segment_contact) == {'ma'}          # PA, TA: no force recorded
    assert ma.mean_force_n == pytest.approx(
        (channels['ma1'].mean_force_n + channels['ma2'].mean_force_n) / 2)
    assert ma.time_above_s == pytest.approx((8.0 + 4.0) / 2, abs=0.03)
    assert analyses[1].segment_contact['ma'].time_above_s == 0.0
    plots = tmp_path / 'plots'
    assert main([*map(str, bags), '--label', 'alone', '--label', 'admittance', '--no-paper',
                 '--plots', str(plots)]) == 0
    out = capsys.readouterr().out
    # the comparison row: MA's mean force 0.4 / 2 of the law alone's (-80 %), time above -100 %
    row = next(line for line in out.splitlines() if line.startswith('admittance')
               and ' MA ' in line and '%' in line)
    assert '-80 %' in row and '-100 %' in row and '-38..-11 %' in row and '-39..-35 %' in row
    assert 'Soft Robotics 2025' in out
    assert 'at or below 0.05 N' in out                          # the definition is printed
    image = (plots / 'contact.png').read_bytes()
    assert image[:8] == b'\x89PNG\r\n\x1a\n'


def test_the_contact_plot_draws_each_recorded_force(tmp_path) -> None:
    from gastro_bags.plots import contact_figure
    run = SyntheticRun(duration_s=10.0, contact=(('ta2', 2.0, 6.0, 1.0, 0.0),))
    write_synthetic_bag(tmp_path / 'bag', RIG, run)
    analysis = analyze_run(load_bag(tmp_path / 'bag', channels=RIG.channel_names), RIG)
    traces = analysis.traces
    assert set(traces.contact_stamps_s) == {'ta2'}
    assert traces.contact_force_n['ta2'].max() == 1.0
    assert contact_figure([analysis], RIG, tmp_path / 'contact.png') == tmp_path / 'contact.png'
    plain = SyntheticRun(duration_s=10.0)
    write_synthetic_bag(tmp_path / 'plain', RIG, plain)
    without = analyze_run(load_bag(tmp_path / 'plain', channels=RIG.channel_names), RIG)
    assert contact_figure([without], RIG, tmp_path / 'none.png') is None
    assert not (tmp_path / 'none.png').exists()
