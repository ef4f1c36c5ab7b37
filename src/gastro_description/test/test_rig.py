"""The rig description loader: the shipped file, and every way a file can be wrong."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
import yaml

from gastro_description.calibration import Calibration, CalibrationError
from gastro_description.rig import RigDescriptionError, default_rig_file, load_rig, parse_rig

RIG_FILE = Path(__file__).resolve().parents[1] / 'config' / 'rig.yaml'


@pytest.fixture()
def document() -> dict:
    return yaml.safe_load(RIG_FILE.read_text())


def rig_section(document: dict) -> dict:
    return document['/**']['ros__parameters']['rig']


def write(tmp_path: Path, document: dict) -> Path:
    path = tmp_path / 'bad_rig.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def test_shipped_file_matches_the_paper_tables() -> None:
    rig = load_rig(RIG_FILE)
    assert rig.channel_names == ('pa1', 'pa2', 'ma1', 'ma2', 'ta1', 'ta2', 'ta3')
    # Table 1: 18 / 24 / 24 bellows, 4 RiSPAs per segment, diameters 62 / 59 / 58 mm.
    assert [sum(s.bellows_per_rispa) for s in rig.segments] == [18, 24, 24]
    assert [len(s.rispas) for s in rig.segments] == [4, 4, 4]
    assert [s.radius_m for s in rig.segments] == pytest.approx([0.031, 0.0295, 0.029])
    # Table 2: PA and MA link pairs of RiSPAs, TA has 9+10, 11, 12.
    assert [c.rispas for c in rig.channels] == [(1, 2), (3, 4), (5, 6), (7, 8), (9, 10), (11,),
                                                (12,)]
    # Table 3 in SI.
    assert rig.rispa.k_t_n_per_m == pytest.approx(650.0)
    assert rig.rispa.c_t_ns_per_m == pytest.approx(1000.0)
    assert rig.rispa.mass_kg == pytest.approx(1e-3)
    # Adjacent RiSPAs 10 mm apart along the central curve.
    positions = [info.position_m for info in rig.rispas]
    assert all(math.isclose(b - a, rig.rispa_spacing_m) for a, b in zip(positions, positions[1:]))
    assert rig.course.neutral_m == pytest.approx(0.006)
    assert len({c.mux_port for c in rig.channels}) == 7


def test_file_is_a_valid_ros2_parameter_file_shape(document: dict) -> None:
    """rcl's parameter parser needs every leaf to be a scalar or a homogeneous list."""
    def leaves(node, path=''):
        if isinstance(node, dict):
            for key, value in node.items():
                yield from leaves(value, f'{path}.{key}')
        else:
            yield path, node
    for path, value in leaves(document):
        if isinstance(value, list):
            assert value, path
            assert len({type(item) for item in value}) == 1, f'{path} mixes types: {value}'
        else:
            assert isinstance(value, (bool, int, float, str)), path


def test_default_rig_file_exists() -> None:
    assert default_rig_file().is_file()


@pytest.mark.parametrize(('edit', 'key', 'problem'), [
    (lambda r: r['rispa'].pop('k_t_n_per_m'), 'rig.rispa.k_t_n_per_m', 'missing'),
    (lambda r: r['channels'].pop('ta2'), 'rig.channels.ta2', 'missing'),
    (lambda r: r['rispa'].__setitem__('mass_kg', 'one gram'), 'rig.rispa.mass_kg',
     'must be a number'),
    (lambda r: r['rispa'].__setitem__('mass_kg', -1.0), 'rig.rispa.mass_kg', 'must be > 0'),
    (lambda r: r['hardware'].__setitem__('i2c_bus', True), 'rig.hardware.i2c_bus',
     'must be an integer'),
    (lambda r: r['segments']['pa'].__setitem__('bellows_per_rispa', [5, 4, 5]),
     'rig.segments.pa.bellows_per_rispa', 'has 3 entries for 4 RiSPAs'),
    (lambda r: r['channels']['pa1'].__setitem__('rispas', [1, 5]), 'rig.channels.pa1.rispas',
     "RiSPA 5 is not in segment 'pa'"),
    (lambda r: r['channels']['pa2'].__setitem__('rispas', [2, 3, 4]), 'rig.channels.pa2.rispas',
     "already driven by 'pa1'"),
    (lambda r: r['channels']['ta3'].__setitem__('mux_port', 0), 'rig.channels.ta3.mux_port',
     'already used by pa1.mux_port'),
    (lambda r: r['channels']['ta3'].__setitem__('mux_port', 8), 'rig.channels.ta3.mux_port',
     'must be in 0..7'),
    (lambda r: r['channels']['ma1'].__setitem__('vacuum_regulator_pin', 0),
     'rig.channels.ma1.vacuum_regulator_pin', 'already used by pa1.pressure_regulator_pin'),
    (lambda r: r['channels']['pa1'].__setitem__('sensed_rispa', 3), 'rig.channels.pa1.sensed_rispa',
     'not one of'),
    (lambda r: r['channels']['pa1']['calibration'].__setitem__('coefficients', [1.0]),
     'rig.channels.pa1.calibration', 'takes 3 coefficients'),
    (lambda r: r['channels']['pa1']['calibration'].__setitem__('model', 'magic'),
     'rig.channels.pa1.calibration', 'unknown calibration model'),
    (lambda r: r['channels'].__setitem__('names', ['pa2', 'pa1', 'ma1', 'ma2', 'ta1', 'ta2',
                                                   'ta3']),
     'rig.channels.names', 'propagation order'),
    (lambda r: r['course'].__setitem__('neutral_m', 0.02), 'rig.course', 'min_m < neutral_m'),
    (lambda r: r['limits'].__setitem__('displacement_interlock_m', 0.019),
     'rig.limits.displacement_interlock_m', 'between neutral_m and max_m'),
    (lambda r: r['limits'].__setitem__('pressure_max_pa', 600000.0), 'rig.limits.pressure_max_pa',
     'full scale'),
    (lambda r: r['hardware']['vcnl4040'].__setitem__('duty', 50), 'rig.hardware.vcnl4040.duty',
     'must be one of'),
    (lambda r: r['hardware']['vcnl4040'].__setitem__('led_current_a', 0.06),
     'rig.hardware.vcnl4040.led_current_a', '0.025 A steps'),
    (lambda r: r['hardware'].__setitem__('mux_address', 0x60), 'rig.hardware.mux_address',
     'must be in 112..119'),
    (lambda r: r['limits'].__setitem__('comand_timeout_s', 0.1), 'rig.limits.comand_timeout_s',
     'unknown key'),
    (lambda r: r['segments']['ta'].__setitem__('rispa_positions_m', [0.085, 0.08, 0.105, 0.115]),
     'rig.segments.ta.rispa_positions_m', 'must increase'),
])
def test_bad_file_names_file_key_and_problem(tmp_path, document, edit, key, problem) -> None:
    edit(rig_section(document))
    path = write(tmp_path, document)
    with pytest.raises(RigDescriptionError) as caught:
        load_rig(path)
    message = str(caught.value)
    assert '\n' not in message
    assert message.startswith(f'{path}: {key}:'), message
    assert problem in message, message


def test_unreadable_and_non_yaml_files(tmp_path) -> None:
    with pytest.raises(RigDescriptionError, match='cannot read file'):
        load_rig(tmp_path / 'absent.yaml')
    broken = tmp_path / 'broken.yaml'
    broken.write_text('rig: [unclosed\n')
    with pytest.raises(RigDescriptionError, match='not valid YAML at line'):
        load_rig(broken)
    wrong = tmp_path / 'wrong.yaml'
    wrong.write_text('sequencer:\n  ros__parameters:\n    rate_hz: 50.0\n')
    with pytest.raises(RigDescriptionError, match="no 'rig' mapping"):
        load_rig(wrong)


def test_node_named_section_is_accepted(document) -> None:
    renamed = {'controller': copy.deepcopy(document['/**'])}
    assert parse_rig(renamed).channel_names == load_rig(RIG_FILE).channel_names


def test_inverse_sqrt_calibration_round_trip_and_shape() -> None:
    calibration = load_rig(RIG_FILE).channel('pa1').calibration
    displacements = [0.0, 0.003, 0.006, 0.012, 0.018]
    counts = [calibration.displacement_to_counts(d) for d in displacements]
    # The target recedes as the bellows extends: counts fall, and they fall ever slower.
    assert all(b < a for a, b in zip(counts, counts[1:]))
    assert counts[0] <= 65535, 'must fit the 16-bit PS_Data register'
    for d, c in zip(displacements, counts):
        assert calibration.counts_to_displacement_m(c) == pytest.approx(d, abs=1e-12)
    assert math.isnan(calibration.counts_to_displacement_m(0.0))


def test_polynomial_calibration_and_errors() -> None:
    calibration = Calibration('polynomial', (0.001, 2e-6, 3e-12))
    assert calibration.counts_to_displacement_m(1000.0) == pytest.approx(
        0.001 + 2e-6 * 1000 + 3e-12 * 1e6)
    with pytest.raises(CalibrationError, match='no closed-form inverse'):
        calibration.displacement_to_counts(0.01)
    with pytest.raises(CalibrationError, match='finite'):
        Calibration('polynomial', (math.nan,))


IDENTIFIED = {'k_t_n_per_m': 640.0, 'c_t_ns_per_m': 980.0, 'stiffening': 0.0,
              'vacuum_gain': 1.0, 'dead_time_s': 0.02, 'lag_s': 0.1, 'lag_product_s2': 0.0,
              'offset_m': 0.0, 'viscoelastic_ratio': 0.0, 'viscoelastic_time_constant_s': 1.0}


def test_identified_measured_noise_and_timing_are_optional(document) -> None:
    """A channel's measured noise, quantization and jitter: read when given, NaN when not."""
    section = document['/**']['ros__parameters']['rig']['channels']
    section['pa1']['identified'] = dict(IDENTIFIED, noise_sd_m=4.0e-5, quantization_m=1.0e-5,
                                        tick_jitter_s=0.002, ci95={'noise_sd_m': 2.0e-6})
    section['pa2']['identified'] = dict(IDENTIFIED)
    rig = parse_rig(document)
    measured = rig.channel('pa1').identified
    assert (measured.noise_sd_m, measured.quantization_m, measured.tick_jitter_s) == (
        4.0e-5, 1.0e-5, 0.002)
    assert measured.measured('noise_sd_m') and measured.half_width('noise_sd_m') == 2.0e-6
    unmeasured = rig.channel('pa2').identified
    assert not any(unmeasured.measured(key) for key in ('noise_sd_m', 'quantization_m',
                                                          'tick_jitter_s'))
    assert math.isnan(unmeasured.noise_sd_m)
    section['pa1']['identified']['noise_sd_m'] = -1.0e-5
    with pytest.raises(RigDescriptionError, match=r'pa1\.identified\.noise_sd_m: must be >= 0'):
        parse_rig(document)


def test_an_identified_disturbance_is_optional_and_comes_whole(document) -> None:
    """disturbance_force_sd_n / disturbance_time_s: read when given, NaN when not, never one."""
    section = document['/**']['ros__parameters']['rig']['channels']
    section['pa1']['identified'] = dict(IDENTIFIED, disturbance_force_sd_n=0.4,
                                        disturbance_time_s=0.9,
                                        ci95={'disturbance_force_sd_n': 0.05})
    section['pa2']['identified'] = dict(IDENTIFIED)
    rig = parse_rig(document)
    given = rig.channel('pa1').identified
    assert (given.disturbance_force_sd_n, given.disturbance_time_s) == (0.4, 0.9)
    assert given.measured('disturbance_force_sd_n') and given.half_width(
        'disturbance_force_sd_n') == 0.05
    assert not rig.channel('pa2').identified.measured('disturbance_force_sd_n')
    del section['pa1']['identified']['disturbance_time_s']
    with pytest.raises(RigDescriptionError, match='go together'):
        parse_rig(document)
    section['pa1']['identified']['disturbance_time_s'] = 0.0
    with pytest.raises(RigDescriptionError, match=r'disturbance_time_s: must be > 0'):
        parse_rig(document)
    # 400 (mN written as N) is a unit slip: refused by name
    section['pa1']['identified'].update(disturbance_force_sd_n=400.0, disturbance_time_s=0.9)
    with pytest.raises(RigDescriptionError, match='disturbance_force_sd_n'):
        parse_rig(document)
