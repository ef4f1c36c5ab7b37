"""The sweep runner: rows against the batch runner done by hand, one table from every backend,
failed members kept in their row, the files read back, the progress line, the CLI, the plot."""

from __future__ import annotations

import csv
import importlib
import json
import math
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.sweep import (
    MAX_AUTO_CHUNK,
    DaskBackend,
    PoolBackend,
    SerialBackend,
    SweepInterrupted,
    SweepRow,
    apply_plant,
    auto_chunk_size,
    run_member,
    run_members,
    run_sweep,
)
from gastro_sim.sweep_cli import main as sweep_main
from gastro_sim.sweep_ensemble import run_members_ensemble
from gastro_sim.sweep_plot import plot_series, plot_sweep
from gastro_sim.sweep_progress import Progress, format_duration
from gastro_sim.sweep_spec import parse_sweep_spec

RIG = load_rig()
SIM = load_sim_config()
LAGS = [0.0, 0.5, 1.0]

# Five short members: two PD gains, FH-SDRE with food and another seed, one whose plant
# parameter the simulator refuses (it must fail in its row, not vanish), and one with another
# regulator dead time (it cannot share an ensemble with the others).
DOCUMENT = {
    'name': 'backends', 'duration_s': 1.5, 'skip_s': 0.5,
    'base': {'controller': 'pd', 'reference.segment_lags_s': LAGS},
    'runs': [{'gains.kp_n_per_mm': 2.0}, {'gains.kp_n_per_mm': 8.0},
             {'controller': 'fh_sdre', 'food_ml': 40.0, 'seed': 3},
             {'plant.mismatch.mass_scale': -1.0},
             {'plant.pneumatics.regulator_dead_time_s': 0.02, 'gains.kp_n_per_mm': 2.0}],
}


def spec(document: dict | None = None):
    return parse_sweep_spec(document or DOCUMENT, rig=RIG, sim=SIM)


@pytest.fixture(scope='module')
def serial_table():
    """The reference: in this process, each member alone through run_batch."""
    return run_sweep(spec(), backend=SerialBackend(), runner=run_members)


def test_a_row_holds_the_batch_runners_figures(serial_table) -> None:
    row = serial_table.rows[1]
    assert row.ok and row.index == 1
    controller = make_controller('pd', RIG, ControllerConfig(kp_n_per_mm=8.0))
    result = run_batch(RIG, SIM, controller, sequencer_reference(RIG, segment_lags_s=LAGS),
                       duration_s=1.5)
    # Table 4 by hand from the time series: RMSE per channel, mean per segment, mean of those.
    window = result.t_s >= result.t_s[0] + 0.5 - 1e-9
    error_mm = (result.measured_m[window] - result.reference_m[window]) * 1e3
    per_channel = np.sqrt(np.mean(error_mm ** 2, axis=0))
    norm = np.sqrt(np.sum(result.force_n[window] ** 2, axis=0))
    segments = [c.segment for c in RIG.channels]
    for segment in ('pa', 'ma', 'ta'):
        mask = np.array([s == segment for s in segments])
        assert row.figure(f'{segment}_rmse_mm') == pytest.approx(per_channel[mask].mean(),
                                                                 rel=1e-12)
        assert row.figure(f'{segment}_control_norm') == pytest.approx(norm[mask].mean(),
                                                                      rel=1e-12)
    seg_rmse = [row.figure(f'{s}_rmse_mm') for s in ('pa', 'ma', 'ta')]
    assert row.figure('mean_rmse_mm') == pytest.approx(np.mean(seg_rmse), rel=1e-12)
    assert row.simulated_s == pytest.approx(1.5)


def test_each_setting_reaches_the_run(serial_table) -> None:
    low, high, sdre, _, slow_valves = serial_table.rows
    assert slow_valves.ok and slow_valves.figures != low.figures
    # A stiffer proportional gain tracks closer and pushes harder.
    assert high.figure('mean_rmse_mm') < low.figure('mean_rmse_mm')
    assert dict(sdre.settings)['seed'] == 3 and dict(sdre.settings)['food_ml'] == 40.0
    assert dict(low.settings)['seed'] == SIM.seed  # the default it ran with, in its row
    one = run_member(spec({**DOCUMENT, 'runs': [{'seed': 1}, {'seed': 2},
                                               {'plant.mismatch.stiffness_scale': 1.5}]})
                     .members[0])
    two, stiff = (run_member(m) for m in spec({**DOCUMENT, 'runs': [
        {'seed': 2}, {'plant.mismatch.stiffness_scale': 1.5}]}).members)
    assert one.figures != two.figures
    assert stiff.figures != one.figures


def test_a_refused_plant_parameter_fails_its_row_only(serial_table) -> None:
    assert [row.status for row in serial_table.rows] == ['ok', 'ok', 'ok', 'failed', 'ok']
    failed = serial_table.rows[3]
    assert 'plant.mismatch.mass_scale' in failed.error and 'must be > 0' in failed.error
    assert failed.figures == ()
    record = serial_table.records()[3]
    assert record['mean_rmse_mm'] is None and record['status'] == 'failed'
    assert serial_table.failed == (failed,)


def test_apply_plant_validates_with_the_parameter_files_checks() -> None:
    changed = apply_plant(SIM, {'pneumatics.regulator_dead_time_s': 0.03, 'substeps': 2})
    assert changed.pneumatics.regulator_dead_time_s == 0.03 and changed.substeps == 2
    assert changed.mechanics == SIM.mechanics
    with pytest.raises(ValueError, match='plant.sensor.exponent'):
        apply_plant(SIM, {'sensor.exponent': 9.0})
    # the contact samples stay the sim file's; a sweep picks the one in the lumen
    assert changed.contact == SIM.contact
    squeezed = apply_plant(SIM, {'contact.sample': 'balloon', 'substeps': 2})
    assert squeezed.contact.sample == 'balloon' and squeezed.substeps == 2
    assert squeezed.contact.samples == SIM.contact.samples
    with pytest.raises(ValueError, match="plant.contact.sample: must be one of none, "):
        apply_plant(SIM, {'contact.sample': 'jelly'})


def test_ensembles_give_the_rows_of_members_run_alone(serial_table) -> None:
    # One chunk of all five: the refused member fails alone, the dead-time member gets an
    # ensemble of its own, PD 2 and PD 8 share one wide controller core.
    rows = run_members_ensemble(spec().members)
    assert [row.record(serial_table.variables, serial_table.figures) for row in rows] == \
        serial_table.records()
    table = run_sweep(spec(), backend=SerialBackend(chunk_size=2))
    assert table.records() == serial_table.records()


def test_pool_and_local_cluster_give_the_serial_table(serial_table) -> None:
    from distributed import Client, LocalCluster

    pool_table = run_sweep(spec(), backend=PoolBackend(workers=2, chunk_size=2))
    assert pool_table.records() == serial_table.records()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        dask_table = run_sweep(spec(), backend=DaskBackend(client=client, chunk_size=3))
        alone_table = run_sweep(spec(), backend=DaskBackend(client=client), runner=run_members)
    assert dask_table.records() == serial_table.records()
    assert alone_table.records() == serial_table.records()
    assert pool_table.columns == serial_table.columns == dask_table.columns


def test_auto_chunks_keep_every_worker_busy() -> None:
    assert auto_chunk_size(64, 2) == 32 and auto_chunk_size(4, 2) == 2
    assert auto_chunk_size(1000, 2) == MAX_AUTO_CHUNK and auto_chunk_size(0, 4) == 1


def _interrupting_runner(members):
    if members[0].index == 2:
        raise KeyboardInterrupt
    return run_members(members)


def test_ctrl_c_keeps_the_finished_rows() -> None:
    with pytest.raises(SweepInterrupted) as caught:
        run_sweep(spec(), backend=SerialBackend(chunk_size=1), runner=_interrupting_runner)
    table = caught.value.table
    assert [row.status for row in table.rows] == ['ok', 'ok', 'failed', 'failed', 'failed']
    assert 'interrupted' in table.rows[4].error


def _exploding_runner(members):
    raise RuntimeError('worker lost')


def _short_runner(members):
    return []


def test_a_dead_task_fails_its_members_in_their_rows() -> None:
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        table = run_sweep(spec(), backend=DaskBackend(client=client, chunk_size=2),
                          runner=_exploding_runner)
    assert [row.status for row in table.rows] == ['failed'] * 5
    assert all('worker failed: RuntimeError: worker lost' in row.error for row in table.rows)
    table = run_sweep(spec(), backend=SerialBackend(), runner=_short_runner)
    assert len(table.rows) == 5
    assert all(row.error == 'the member runner returned no row' for row in table.rows)


def test_a_worker_process_that_dies_fails_its_rows(tmp_path: Path, monkeypatch) -> None:
    # A real crash: the worker process exits mid-task (the runner must be importable there).
    (tmp_path / 'sweep_crasher.py').write_text(
        'import os\n\ndef crash(members):\n    os._exit(3)\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    sweep_crasher = importlib.import_module('sweep_crasher')
    # spawn: the worker takes this sys.path (a fork server keeps the one it started with).
    table = run_sweep(spec().members[:2], backend=PoolBackend(workers=1, start_method='spawn'),
                      runner=sweep_crasher.crash)
    assert len(table.rows) == 2
    assert all(row.status == 'failed' and 'worker failed: BrokenProcessPool' in row.error
               for row in table.rows)
    sys.modules.pop('sweep_crasher', None)


def test_csv_and_json_read_back_to_the_same_rows(serial_table, tmp_path: Path) -> None:
    serial_table.write_csv(tmp_path / 'r.csv')
    serial_table.write_json(tmp_path / 'r.json')
    with (tmp_path / 'r.csv').open(newline='') as handle:
        csv_rows = list(csv.DictReader(handle))
    document = json.loads((tmp_path / 'r.json').read_text())
    assert document['columns'] == list(serial_table.columns)
    assert len(csv_rows) == len(document['rows']) == 5
    for text_row, json_row in zip(csv_rows, document['rows']):
        assert list(text_row) == document['columns']
        for name in ('mean_rmse_mm', 'ta_control_norm', 'food_ml'):
            value = json_row[name]
            assert (text_row[name] == '') if value is None else float(text_row[name]) == value
        assert text_row['status'] == json_row['status']
        assert text_row['error'] == json_row['error']
    assert csv_rows[0]['reference.segment_lags_s'] == '0.0 0.5 1.0'
    assert 'Table 4' in document['definitions']['rmse_mm']


def test_progress_line_and_eta_with_a_given_clock() -> None:
    import io
    now = [100.0]
    stream = io.StringIO()
    progress = Progress(4, stream=stream, label='s', width=8, clock=lambda: now[0],
                        interactive=False)
    now[0] = 110.0
    progress.update(1)
    assert '1/4' in stream.getvalue() and 'ETA 0:30' in stream.getvalue()
    now[0] = 140.0
    progress.update(4, failed=1)
    last = stream.getvalue().splitlines()[-1]
    assert last.startswith('s [########] 4/4') and 'done' in last and '1 failed' in last
    assert format_duration(3723) == '1:02:03' and format_duration(7) == '0:07'


def test_plot_series_and_png(serial_table, tmp_path: Path) -> None:
    table = run_sweep(spec({**DOCUMENT, 'runs': [], 'grid': {
        'gains.kp_n_per_mm': [2.0, 8.0], 'seed': [1, 2]}}), backend=SerialBackend())
    series = plot_series(table)
    assert series['against'] == 'gains.kp_n_per_mm' and series['x'] == [2.0, 8.0]
    assert series['over_seeds']
    (line,) = series['lines'].values()
    for i, kp in enumerate((2.0, 8.0)):
        values = [r['mean_rmse_mm'] for r in table.records() if r['gains.kp_n_per_mm'] == kp]
        assert line['mean'][i] == pytest.approx(np.mean(values))
        assert line['count'][i] == 2
    png = plot_sweep(table, tmp_path / 'p.png')
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    # Failed runs leave gaps, counted: the series of the serial table has no value there.
    failing = plot_series(serial_table, against='gains.kp_n_per_mm')
    assert all(not math.isnan(v) or c == 0 for line in failing['lines'].values()
               for v, c in zip(line['mean'], line['count']))


def test_cli_writes_the_table_and_exits_1_on_a_failed_run(tmp_path: Path, capsys) -> None:
    path = tmp_path / 'cli.yaml'
    path.write_text(textwrap.dedent('''\
        name: cli
        duration_s: 1.0
        skip_s: 0.2
        base: {controller: pd}
        grid:
          gains.kp_n_per_mm: [2.0, 4.0]
        runs:
          - {}
          - {plant.pneumatics.fill_time_constant_s: -0.1}
        '''))
    code = sweep_main([str(path), '--serial', '--out', str(tmp_path / 'out')])
    captured = capsys.readouterr()
    assert code == 1
    assert (tmp_path / 'out' / 'results.csv').is_file()
    assert (tmp_path / 'out' / 'mean_rmse_mm.png').is_file()
    rows = json.loads((tmp_path / 'out' / 'results.json').read_text())['rows']
    assert [r['status'] for r in rows] == ['ok', 'ok', 'failed', 'failed']
    assert 'cli [' in captured.err and '4/4' in captured.err  # the progress bar, on stderr
    assert 'run 2 failed: PlantSettingError: plant.pneumatics.fill_time_constant_s' in captured.err
    assert 'control norm' in captured.out


def test_cli_refuses_a_bad_spec_with_its_position(tmp_path: Path, capsys) -> None:
    path = tmp_path / 'bad.yaml'
    path.write_text('duration_s: 1.0\nbase: {controller: pd}\ngird: {seed: [1]}\n')
    assert sweep_main([str(path), '--serial', '--out', str(tmp_path / 'o')]) == 2
    err = capsys.readouterr().err
    assert f'{path}:3:1: gird: unknown key' in err and "did you mean 'grid'" in err
    assert not (tmp_path / 'o').exists()


def test_rows_are_plain_frozen_data() -> None:
    row = SweepRow(0, (('controller', 'pd'),), 'ok', '', (('mean_rmse_mm', 1.0),), 1.0)
    assert row.ok and row.figure('mean_rmse_mm') == 1.0 and row.figure('x') is None
    with pytest.raises(AttributeError):
        row.status = 'failed'  # type: ignore[misc]
