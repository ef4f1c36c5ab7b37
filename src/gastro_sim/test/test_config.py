"""The simulator parameter file: the shipped one, and every way a file can be wrong."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from gastro_sim.config import SimConfigError, load_sim_config, parse_sim_config

SIM_FILE = Path(__file__).resolve().parents[1] / 'config' / 'sim.yaml'


@pytest.fixture()
def document() -> dict:
    return yaml.safe_load(SIM_FILE.read_text())


def section(document: dict) -> dict:
    return document['/**']['ros__parameters']['sim']


def write(tmp_path: Path, document: dict) -> Path:
    path = tmp_path / 'bad_sim.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def test_shipped_file_loads_with_si_values() -> None:
    config = load_sim_config(SIM_FILE)
    assert config.step_s == pytest.approx(0.005)
    assert config.sensor.counts_max == 65535
    assert config.food.volume_m3 == 0.0
    assert config.pneumatics.vacuum_supply_pa < config.pneumatics.vacuum_regulator_min_pa < 0.0
    assert config.source == str(SIM_FILE)


def test_every_leaf_is_a_ros2_parameter_scalar(document: dict) -> None:
    """Loadable as --params-file: no nested lists, mixed lists or nulls."""
    def leaves(node):
        if isinstance(node, dict):
            for value in node.values():
                yield from leaves(value)
        else:
            yield node
    for leaf in leaves(section(document)):
        if isinstance(leaf, list):
            # a ROS 2 array parameter: non-empty, one scalar type throughout
            assert leaf and len({type(item) for item in leaf}) == 1, leaf
            assert isinstance(leaf[0], (int, float, str, bool)), leaf
        else:
            assert isinstance(leaf, (int, float, str, bool)), leaf


@pytest.mark.parametrize('path', [('seed',), ('mismatch', 'spread'), ('mechanics', 'stiffening'),
                                  ('pneumatics', 'regulator_dead_time_s'), ('sensor', 'gain'),
                                  ('food', 'volume_m3')])
def test_missing_key_names_file_and_key(tmp_path: Path, document: dict, path: tuple) -> None:
    doc = copy.deepcopy(document)
    node = section(doc)
    for key in path[:-1]:
        node = node[key]
    del node[path[-1]]
    bad = write(tmp_path, doc)
    with pytest.raises(SimConfigError) as info:
        load_sim_config(bad)
    assert str(info.value) == f'{bad}: sim.{".".join(path)}: missing'


@pytest.mark.parametrize('path, value, problem', [
    (('mechanics', 'friction_force_n'), -0.1, 'must be >= 0.0'),
    (('mismatch', 'stiffness_scale'), 0.0, 'must be > 0.0'),
    (('sensor', 'noise_counts'), 'loud', 'must be a number'),
    (('sensor', 'counts_max'), 70000, 'must be in 1..65535'),
    (('substeps',), 0, 'must be in 1..1000'),
    (('pneumatics', 'vacuum_supply_pa'), 5.0, 'must be <= 0.0'),
    (('sensor', 'filter_cutoff_hz'), 150.0, 'below half the step rate'),
    (('sensor', 'offset_m'), 0.001, 'must be < 0'),
])
def test_bad_values_are_refused_with_the_reason(tmp_path: Path, document: dict, path: tuple,
                                                value: object, problem: str) -> None:
    doc = copy.deepcopy(document)
    node = section(doc)
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(SimConfigError) as info:
        load_sim_config(write(tmp_path, doc))
    assert problem in str(info.value)
    assert '\n' not in str(info.value)


def test_unknown_key_is_a_typo(tmp_path: Path, document: dict) -> None:
    doc = copy.deepcopy(document)
    section(doc)['food']['volume_ml'] = 40
    with pytest.raises(SimConfigError, match=r'sim\.food\.volume_ml: unknown key'):
        load_sim_config(write(tmp_path, doc))


def test_exponent_without_sign_gets_a_hint(tmp_path: Path) -> None:
    text = SIM_FILE.read_text().replace('2.0e+5', '2.0e5')
    path = tmp_path / 'sim.yaml'
    path.write_text(text)
    with pytest.raises(SimConfigError, match=r'stop_stiffness_n_per_m.*write 1\.0e\+5'):
        load_sim_config(path)


def test_unreadable_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(SimConfigError, match='cannot read file'):
        load_sim_config(tmp_path / 'absent.yaml')
    broken = tmp_path / 'broken.yaml'
    broken.write_text('sim: [unclosed\n')
    with pytest.raises(SimConfigError, match='not valid YAML'):
        load_sim_config(broken)
    with pytest.raises(SimConfigError, match="no 'sim' mapping"):
        parse_sim_config({'other': {}})


def test_with_helpers_validate() -> None:
    config = load_sim_config(SIM_FILE)
    assert config.with_food(4e-5).food.volume_m3 == 4e-5
    assert config.with_seed(3).seed == 3
    assert config.with_step(0.002).step_s == 0.002
    with pytest.raises(SimConfigError, match='food.volume_m3'):
        config.with_food(-1e-6)
    with pytest.raises(SimConfigError, match='seed'):
        config.with_seed(-2)
    with pytest.raises(SimConfigError, match='filter_cutoff_hz'):
        config.with_step(0.06)   # 8.3 Hz Nyquist is below the 10 Hz filter
