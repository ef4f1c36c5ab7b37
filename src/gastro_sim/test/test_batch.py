"""The batch runner: time series, figures, CSV (read back with another reader), the CLI."""

from __future__ import annotations

import numpy as np
import pytest

from gastro_control.controllers import make_controller
from gastro_control.metrics import rmse
from gastro_description.rig import load_rig
from gastro_sim.batch import BatchError, run_batch, sequencer_reference, wire_time_s
from gastro_sim.config import load_sim_config
from gastro_sim.faults import Faults
from gastro_testing.processes import run_to_completion

RIG = load_rig()
CONFIG = load_sim_config()
LAGS = (0.0, 0.5, 1.0)


def short_run(name: str = 'pd', seconds: float = 3.0, **kwargs):
    return run_batch(RIG, CONFIG, make_controller(name, RIG),
                     sequencer_reference(RIG, segment_lags_s=LAGS), duration_s=seconds,
                     **kwargs)


def test_time_series_shapes_and_what_they_hold() -> None:
    result = short_run()
    steps = int(round(3.0 / CONFIG.step_s))
    assert result.t_s.shape == (steps,)
    assert np.allclose(np.diff(result.t_s), CONFIG.step_s)
    for array in (result.reference_m, result.measured_m, result.true_m, result.force_n,
                  result.pressure_cmd_pa, result.vacuum_cmd_pa):
        assert array.shape == (steps, len(RIG.channels))
    # Measured = the true displacement through the sensor: close, never identical.
    assert np.max(np.abs(result.measured_m - result.true_m)) < 5e-4
    assert not np.array_equal(result.measured_m, result.true_m)
    # On the wire: float32 displacements, one line per channel.
    assert np.array_equal(result.measured_m, result.measured_m.astype(np.float32))
    assert np.all((result.pressure_cmd_pa == 0.0) | (result.vacuum_cmd_pa == 0.0))
    # The reference is the sequencer's wave, with pa1 leading.
    assert np.ptp(result.reference_m[:, 0]) > 1e-3


def test_same_seed_reproduces_bit_for_bit() -> None:
    first, second = short_run(seconds=1.0), short_run(seconds=1.0)
    assert np.array_equal(first.measured_m, second.measured_m)
    assert np.array_equal(first.force_n, second.force_n)


def test_figures_use_the_shared_metric_definitions() -> None:
    result = short_run()
    figures = result.figures(skip_s=1.0)
    window = result.t_s >= result.t_s[0] + 1.0 - 1e-9
    expected = rmse(result.measured_m[window, 0] * 1e3, result.reference_m[window, 0] * 1e3)
    assert figures.rmse_mm['pa1'] == pytest.approx(expected)
    # ta3's wave begins at its segment's lag: its window starts there, 1 s later
    ta3 = result.reference_m[:, 6]
    began = result.t_s[np.flatnonzero(ta3 != ta3[0])[0] - 1]
    assert began == pytest.approx(result.t_s[0] + LAGS[2], abs=2 * CONFIG.step_s)
    ta3_window = result.t_s >= began + 1.0 - 1e-9
    assert figures.channel_window_s['ta3'] == pytest.approx((began + 1.0, result.t_s[-1]))
    assert figures.control_norm['ta3'] == pytest.approx(
        np.sqrt(np.sum(result.force_n[ta3_window, 6] ** 2)))
    assert figures.channel_window_s['pa1'] == pytest.approx((result.t_s[0] + 1.0,
                                                             result.t_s[-1]))
    assert figures.segment_rmse_mm['pa'] == pytest.approx(
        (figures.rmse_mm['pa1'] + figures.rmse_mm['pa2']) / 2)
    assert figures.samples == int(window.sum())
    with pytest.raises(BatchError, match='leaves no sample'):
        result.figures(skip_s=10.0)


def test_csv_round_trip_with_numpy(tmp_path) -> None:
    result = short_run(seconds=0.5)
    path = result.write_csv(tmp_path / 'run.csv')
    text = path.read_text()
    assert text.startswith('# seed: 7\n')
    metadata_lines = sum(line.startswith('#') for line in text.splitlines())
    table = np.genfromtxt(path, delimiter=',', names=True, skip_header=metadata_lines)
    assert np.array_equal(table['t_s'], result.t_s)
    assert np.array_equal(table['ta2_measured_m'], result.measured_m[:, 5])
    assert np.array_equal(table['pa1_force_n'], result.force_n[:, 0])


def test_dropout_reaches_the_controller_as_nan() -> None:
    result = short_run(seconds=1.0, fault_schedule=[(0.5, Faults(dropout=frozenset({'ma2'})))])
    late = result.t_s >= 0.5 - 1e-9
    assert np.all(np.isnan(result.measured_m[late, 3]))
    assert np.all(np.isfinite(result.measured_m[~late, 3]))
    # The controller commands nothing on a channel it cannot see.
    assert np.all(result.pressure_cmd_pa[late, 3] == 0.0)
    assert np.all(result.vacuum_cmd_pa[late, 3] == 0.0)


def test_bad_duration_is_refused() -> None:
    with pytest.raises(BatchError, match='at least one step'):
        short_run(seconds=0.0)


def test_wire_time_is_integer_nanoseconds() -> None:
    assert wire_time_s(1.0000000004) == 1.0
    assert wire_time_s(2.5) == 2.5


def test_cli_prints_the_table_and_refuses_bad_arguments(tmp_path) -> None:
    done = run_to_completion(['ros2', 'run', 'gastro_sim', 'batch', '--controller', 'pd',
                              '--duration', '2', '--skip', '1', '--out-dir', str(tmp_path)],
                             timeout_s=120)
    assert done.returncode == 0, done.stderr
    assert 'pd ' in done.stdout and 'RMSE' in done.stdout and 'control norm' in done.stdout
    assert (tmp_path / 'pd.csv').is_file()
    bad = run_to_completion(['ros2', 'run', 'gastro_sim', 'batch', '--controller', 'lqg',
                             '--duration', '2', '--skip', '1'], timeout_s=60)
    assert bad.returncode == 2 and "unknown 'lqg'" in bad.stderr
    bad_file = run_to_completion(['ros2', 'run', 'gastro_sim', 'batch', '--sim-file',
                                  str(tmp_path / 'none.yaml')], timeout_s=60)
    assert bad_file.returncode == 2 and 'none.yaml' in bad_file.stderr


def test_cli_runs_the_paper_profile_and_refuses_an_unknown_unit() -> None:
    done = run_to_completion(['ros2', 'run', 'gastro_sim', 'batch', '--controller', 'pd',
                              '--profile', 'paper', '--u-unit', 'kilopascal',
                              '--duration', '2', '--skip', '1'], timeout_s=120)
    assert done.returncode == 0, done.stderr
    assert 'paper profile, u in kilopascal' in done.stdout
    bad = run_to_completion(['ros2', 'run', 'gastro_sim', 'batch', '--u-unit', 'psi',
                             '--duration', '2', '--skip', '1'], timeout_s=60)
    assert bad.returncode == 2 and '--u-unit' in bad.stderr and 'psi' in bad.stderr
