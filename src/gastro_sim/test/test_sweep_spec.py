"""Sweep files: the shipped example, how members are expanded, and every way a file is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from gastro_description.rig import load_rig
from gastro_sim.config import load_sim_config
from gastro_sim.sweep_spec import (
    SweepSpecError,
    figure_names,
    load_sweep_spec,
    parse_sweep_spec,
    sweep_members,
    variable_names,
)

EXAMPLE = Path(__file__).resolve().parents[1] / 'config' / 'sweep_example.yaml'
RIG = load_rig()
SIM = load_sim_config()


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / 'spec.yaml'
    path.write_text(text)
    return path


def refused(tmp_path: Path, text: str) -> SweepSpecError:
    path = write(tmp_path, text)
    with pytest.raises(SweepSpecError) as caught:
        load_sweep_spec(path)
    assert str(path) in str(caught.value)
    return caught.value


def test_shipped_example_expands_runs_times_grid() -> None:
    spec = load_sweep_spec(EXAMPLE)
    assert spec.name == 'pd_gain_food'
    assert len(spec.members) == 2 * 4 * 2
    first, last = spec.members[0], spec.members[-1]
    # A plant column some member sets holds the sim file's value for the others.
    assert first.setting('plant.mismatch.stiffness_scale') == 1.05
    assert last.setting('plant.mismatch.stiffness_scale') == 1.3
    # The last grid key changes fastest.
    assert [m.setting('food_ml') for m in spec.members[:3]] == [0.0, 80.0, 0.0]
    assert [m.setting('gains.kp_n_per_mm') for m in spec.members[:3]] == [1.0, 1.0, 2.5]
    assert spec.plot_against == 'gains.kp_n_per_mm'
    assert set(spec.varied) == {'plant.mismatch.stiffness_scale', 'gains.kp_n_per_mm',
                                'food_ml'}
    assert {m.setting('controller') for m in spec.members} == {'pd'}
    assert [m.index for m in spec.members] == list(range(16))
    assert spec.main_figure in figure_names(['pa', 'ma', 'ta'])


def test_members_without_runs_are_the_grid_over_the_base() -> None:
    members = sweep_members({'controller': 'pd', 'seed': 1}, {'seed': [4, 5], 'food_ml': [0.0]})
    assert members == [{'controller': 'pd', 'seed': 4, 'food_ml': 0.0},
                       {'controller': 'pd', 'seed': 5, 'food_ml': 0.0}]
    assert sweep_members({'controller': 'pd'}) == [{'controller': 'pd'}]


def test_python_api_takes_a_plain_dict() -> None:
    spec = parse_sweep_spec({'duration_s': 2.0, 'base': {'controller': 'pd'},
                             'runs': [{'plant.mismatch.stiffness_scale': 1.2},
                                      {'reference.frequency_hz': 0.1}]}, rig=RIG, sim=SIM)
    assert len(spec.members) == 2
    assert spec.members[0].group('plant') == {'mismatch.stiffness_scale': 1.2}
    assert spec.members[1].group('reference') == {'frequency_hz': 0.1}
    assert spec.variables[:5] == ('controller', 'wave', 'preset', 'food_ml', 'seed')
    assert spec.plot_against == 'plant.mismatch.stiffness_scale'


def test_variables_cover_gains_plant_and_reference() -> None:
    names = variable_names(SIM)
    assert 'gains.kp_n_per_mm' in names and 'gains.switching_rule' in names
    assert 'plant.mismatch.area_scale' in names and 'plant.sensor.filter_order' in names
    assert 'reference.wave_speed_m_s' in names
    # Set at the top level only: one way to set each.
    assert 'plant.seed' not in names and 'plant.food.volume_m3' not in names


def test_unknown_top_level_key_names_the_nearest_and_the_position(tmp_path: Path) -> None:
    error = refused(tmp_path, 'name: x\nduraton_s: 4.0\nbase: {controller: pd}\n')
    assert error.key == 'duraton_s'
    assert "did you mean 'duration_s'" in str(error)
    assert (error.line, error.column) == (2, 1)
    assert ':2:1:' in str(error)


def test_unknown_variable_in_the_grid_names_the_nearest(tmp_path: Path) -> None:
    error = refused(tmp_path, 'duration_s: 4.0\nbase: {controller: pd}\ngrid:\n'
                              '  gains.kp_n_per: [1.0, 2.0]\n')
    assert error.key == 'grid.gains.kp_n_per'
    assert "'gains.kp_n_per_mm'" in str(error)
    assert (error.line, error.column) == (4, 3)


def test_unknown_plant_parameter_names_the_nearest(tmp_path: Path) -> None:
    error = refused(tmp_path, 'duration_s: 4.0\nbase:\n  controller: pd\n'
                              '  plant.mismatch.stifness_scale: 1.1\n')
    assert "'plant.mismatch.stiffness_scale'" in str(error)
    assert error.line == 4


def test_a_wrong_value_type_points_at_the_list_item(tmp_path: Path) -> None:
    error = refused(tmp_path, 'duration_s: 4.0\nbase: {controller: pd}\ngrid:\n'
                              '  seed: [1, two]\n')
    assert 'must be an integer' in str(error)
    assert (error.line, error.column) == (4, 13)
    error = refused(tmp_path, 'duration_s: 4.0\nbase: {controller: pd, food_ml: 1e5}\n')
    assert 'write 1.0e+5' in str(error)


def test_unknown_controller_names_the_nearest(tmp_path: Path) -> None:
    error = refused(tmp_path, 'duration_s: 4.0\nruns:\n  - {controller: fh_sdr}\n')
    assert "did you mean 'fh_sdre'" in str(error)
    assert error.line == 3


def test_duplicate_key_is_refused_not_overwritten(tmp_path: Path) -> None:
    error = refused(tmp_path, 'duration_s: 4.0\nbase: {controller: pd}\nduration_s: 8.0\n')
    assert 'duplicate key' in str(error) and error.line == 3


@pytest.mark.parametrize(('text', 'problem'), [
    ('base: {controller: pd}\n', "missing key 'duration_s'"),
    ('duration_s: 4.0\nskip_s: 4.0\nbase: {controller: pd}\n', 'skip_s'),
    ('duration_s: 4.0\ngrid: {seed: [1, 2]}\n', 'no controller'),
    ('duration_s: 4.0\nbase: {controller: pd}\ngrid: {seed: []}\n', 'non-empty list'),
    ('duration_s: 4.0\nbase: {controller: pd}\ngrid: {seed: [1, 2]}\nruns: [{seed: 3}]\n',
     'also a grid variable'),
    ('duration_s: 4.0\nbase: {controller: pd}\nmain_figure: mean_rmse\n', "'mean_rmse_mm'"),
    ('duration_s: 4.0\nbase: {controller: pd}\ngrid: {seed: [1, 2]}\nplot_against: food_ml\n',
     'not a variable the sweep varies'),
    ('duration_s: 4.0\nbase: {controller: pd}\nsim_file: nowhere.yaml\n', 'cannot read'),
    ('duration_s: [4.0\n', 'not valid YAML'),
    ('- 1\n- 2\n', 'must hold a mapping'),
])
def test_other_refusals(tmp_path: Path, text: str, problem: str) -> None:
    assert problem in str(refused(tmp_path, text))
