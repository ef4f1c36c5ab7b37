"""Contact figures of a run, from a bag written with rosbags and read back (hand-worked values)."""

from __future__ import annotations

import math

import pytest

from gastro_bags.analysis import analyze_run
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
    assert '1' in row.split() and '5.0' in row.split()     # threshold 1 N, 5 s above it
