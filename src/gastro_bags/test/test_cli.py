"""The analyze CLI as a user runs it: tables, files, plots, comparisons, clear errors."""

import csv
import io
import json
import shutil

import numpy as np
import pytest

from gastro_bags.cli import main
from gastro_bags.run_info import RunInfo
from gastro_description.rig import load_rig
from gastro_testing.processes import run_to_completion
from gastro_testing.synthetic_bags import SyntheticRun, write_synthetic_bag

RIG = load_rig()
SHORT = dict(duration_s=60.0, rate_hz=5.0, preview_points=4, commands=False)
# two PD repeats (uniform bias 1 mm and 2 mm), one FH-SDRE run (0.5 mm), a sawtooth-labelled
# one and two food-volume runs
RUNS = {
    'pd_1': SyntheticRun(**SHORT, bias_m=(0.001,) * 7,
                         run_info=RunInfo(controller='pd', reference='sinusoid')),
    'pd_2': SyntheticRun(**SHORT, bias_m=(0.002,) * 7,
                         run_info=RunInfo(controller='pd', reference='sinusoid')),
    'sdre': SyntheticRun(**SHORT, bias_m=(0.0005,) * 7,
                         run_info=RunInfo(controller='fh_sdre', reference='sinusoid')),
    'saw': SyntheticRun(**SHORT, bias_m=(0.0005,) * 7,
                        run_info=RunInfo(controller='fh_sdre', reference='sawtooth')),
    'food40': SyntheticRun(**SHORT, force_amplitude_n=2.0, run_info=RunInfo(
        controller='pd', reference='sinusoid', extra={'food_volume_ml': '40'})),
    'food80': SyntheticRun(**SHORT, force_amplitude_n=4.0, run_info=RunInfo(
        controller='pd', reference='sinusoid', extra={'food_volume_ml': '80'})),
}


@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    root = tmp_path_factory.mktemp('cli')
    for name, run in RUNS.items():
        write_synthetic_bag(root / name, RIG, run)
    return root


def analyze(*args):
    return run_to_completion(['ros2', 'run', 'gastro_bags', 'analyze', *map(str, args)],
                             timeout_s=120)


class _Completed:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def analyze_here(capsys, *args):
    """The CLI's main() in this process (the error paths need no process of their own)."""
    code = main([str(arg) for arg in args])
    captured = capsys.readouterr()
    return _Completed(code, captured.out, captured.err)


def test_comparison_table_groups_repeats_with_mean_and_std(bags, tmp_path):
    result = analyze(bags / 'pd_1', bags / 'pd_2', bags / 'sdre', '--csv', tmp_path / 't.csv',
                     '--json', tmp_path / 't.json', '--markdown', tmp_path / 't.md')
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    pd_row = next(line for line in lines if line.startswith('pd sinusoid'))
    # RMSE 1 and 2 mm: mean 1.5, sample std 0.71; n = 2
    assert ' 2 ' in pd_row and '1.50 ± 0.71' in pd_row
    assert any(line.startswith('fh_sdre sinusoid') and '0.50' in line for line in lines)
    # the paper's rows beside, and the definitions under the table
    assert any(line.startswith('paper PD') and '2.10' in line and '257.73' in line
               for line in lines)
    assert any(line.startswith('paper FH-SDRE') and '0.80' in line for line in lines)
    assert 'control norm = sqrt(sum_k u_k^2)' in result.stdout
    document = json.loads((tmp_path / 't.json').read_text())
    pd_group = next(g for g in document['groups'] if g['controller'] == 'pd')
    assert pd_group['figures']['mean_rmse_mm']['mean'] == pytest.approx(1.5, abs=1e-4)
    assert pd_group['figures']['mean_rmse_mm']['std'] == pytest.approx(
        np.std([1.0, 2.0], ddof=1), abs=1e-4)
    assert pd_group['figures']['mean_rmse_mm']['n'] == 2
    assert len(document['runs']) == 3 and len(document['runs'][0]['channels']) == 7
    text = (tmp_path / 't.csv').read_text()
    table = list(csv.reader(io.StringIO(text.split('\n# ')[0].split('\n', 1)[1])))
    assert table[0][:4] == ['Controller', 'n', 'Mean RMSE (mm)', 'Mean control norm']
    assert table[1][0] == 'pd sinusoid' and table[1][2] == '1.50 ± 0.71'
    assert '| Controller | n | Mean RMSE (mm) |' in (tmp_path / 't.md').read_text()


def test_food_volume_table_and_the_three_figures(bags, tmp_path):
    plots = tmp_path / 'plots'
    result = analyze(bags / 'pd_1', bags / 'saw', bags / 'food40', bags / 'food80',
                     '--plots', plots)
    assert result.returncode == 0, result.stderr
    food = result.stdout.split('Effort against food volume')[1].splitlines()
    header = next(line for line in food if line.startswith('Controller'))
    assert '40 ml control norm' in header and '80 ml control norm' in header
    row = next(line for line in food if line.startswith('pd')).split()
    norm40, norm80 = float(row[1]), float(row[2])
    assert norm80 == pytest.approx(2 * norm40, rel=1e-3)  # force doubled (2 decimals)
    for name in ('tracking.png', 'sawtooth.png', 'effort_vs_food.png'):
        data = (plots / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 10_000


def test_json_to_stdout_and_plain_console_script(bags):
    result = run_to_completion(['gastro-analyze', str(bags / 'sdre'), '--format', 'json',
                                '--transient', '10'], timeout_s=120)
    assert result.returncode == 0, result.stderr
    run = json.loads(result.stdout)['runs'][0]
    assert run['controller'] == 'fh_sdre' and run['transient_s'] == 10.0
    assert run['window_s'][1] - run['window_s'][0] == pytest.approx(49.8, abs=1e-6)


def _assert_one_line_error(result, *fragments):
    assert result.returncode == 2
    assert 'Traceback' not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith('error: '), result.stderr
    for fragment in fragments:
        assert fragment in lines[0]


def test_missing_foreign_truncated_and_topicless_bags(bags, tmp_path, capsys):
    _assert_one_line_error(analyze(tmp_path / 'nope'), 'no such bag')  # as a process too
    _assert_one_line_error(analyze_here(capsys, tmp_path / 'nope'), 'no such bag')
    foreign = tmp_path / 'foreign.mcap'
    foreign.write_bytes(b'this is not an mcap file at all' * 10)
    _assert_one_line_error(analyze_here(capsys, foreign), 'not a readable rosbag2 bag')
    not_a_bag = tmp_path / 'empty_dir'
    not_a_bag.mkdir()
    _assert_one_line_error(analyze_here(capsys, not_a_bag), 'not a rosbag2 bag (no metadata.yaml)')
    _assert_one_line_error(analyze_here(capsys, tmp_path / 'nope.txt'), 'no such bag')
    text_file = tmp_path / 'notes.txt'
    text_file.write_text('hello')
    _assert_one_line_error(analyze_here(capsys, text_file), 'not a rosbag2 bag')
    truncated = tmp_path / 'truncated'
    shutil.copytree(bags / 'sdre', truncated)
    storage = next(truncated.glob('*.mcap'))
    storage.write_bytes(storage.read_bytes()[:storage.stat().st_size // 2])
    _assert_one_line_error(analyze_here(capsys, truncated), str(truncated))
    missing_split = tmp_path / 'missing_split'
    shutil.copytree(bags / 'sdre', missing_split)
    next(missing_split.glob('*.mcap')).unlink()
    _assert_one_line_error(analyze_here(capsys, missing_split), 'storage file(s) missing')
    # a good bag followed by a bad one is still an error: nothing is half-reported
    _assert_one_line_error(analyze_here(capsys, bags / 'sdre', tmp_path / 'nope'), 'no such bag')


def test_bag_without_the_gastro_topics(tmp_path, capsys):
    from rosbags.rosbag2 import StoragePlugin, Writer

    from gastro_bags.typesupport import jazzy_typestore
    store = jazzy_typestore()
    with Writer(tmp_path / 'other', version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/chatter', 'std_msgs/msg/String', typestore=store)
        writer.write(connection, 1, store.serialize_cdr(
            store.types['std_msgs/msg/String'](data='hi'), 'std_msgs/msg/String'))
    _assert_one_line_error(analyze_here(capsys, tmp_path / 'other'), 'no /gastro/reference',
                           '/chatter')


def test_labels_keep_runs_apart_and_must_match_the_bags(bags, capsys):
    result = analyze_here(capsys, bags / 'pd_1', bags / 'pd_2', '--label', 'rig A',
                          '--label', 'rig B', '--no-paper')
    assert result.returncode == 0, result.stderr
    rows = [line for line in result.stdout.splitlines() if line.startswith('rig ')]
    assert rows[0].startswith('rig A sinusoid') and '1.00' in rows[0]
    assert rows[1].startswith('rig B sinusoid') and '2.00' in rows[1]
    _assert_one_line_error(analyze_here(capsys, bags / 'pd_1', '--label', 'a', '--label', 'b'),
                           '--label given 2 times for 1 bags')
