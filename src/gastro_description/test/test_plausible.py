"""Plausible ranges in rig.yaml: a unit slip is one line naming file, key, value and the slip."""

from __future__ import annotations

import copy
from fnmatch import fnmatchcase
from pathlib import Path

import pytest
import yaml

import gastro_description.rig as rig_module
from gastro_description.plausible import PLAUSIBLE_RANGES, plausible_range
from gastro_description.rig import RigDescriptionError, load_rig, parse_rig

ROOT = Path(__file__).resolve().parents[3]
RIG_FILE = Path(__file__).resolve().parents[1] / 'config' / 'rig.yaml'
#: float keys with no range, and why (gastro_description.plausible says the same)
UNRANGED = {
    'channels.*.calibration.coefficients': 'units depend on the model; calibrate checks them',
    'channels.*.identified.ci95.*': 'a fit statistic (>= 0 checked)',
    'channels.*.identified.heldout_nrmse': 'a fit statistic',
}
IDENTIFIED = {'k_t_n_per_m': 640.0, 'c_t_ns_per_m': 980.0, 'stiffening': 0.1,
              'vacuum_gain': 1.0, 'dead_time_s': 0.02, 'lag_s': 0.1, 'lag_product_s2': 0.001,
              'offset_m': 0.0002, 'viscoelastic_ratio': 0.2, 'viscoelastic_time_constant_s': 1.0,
              'noise_sd_m': 4.0e-5, 'quantization_m': 1.0e-5, 'tick_jitter_s': 0.002,
              'disturbance_force_sd_n': 0.4, 'disturbance_time_s': 0.8,
              'ci95': {'k_t_n_per_m': 12.0}, 'heldout_nrmse': 0.05}


def shipped() -> dict:
    return yaml.safe_load(RIG_FILE.read_text())


def edited(tmp_path: Path, key: str, value) -> Path:
    document = shipped()
    section = document['/**']['ros__parameters']['rig']
    *parents, leaf = key.split('.')
    for part in parents:
        section = section[part]
    section[leaf] = value
    path = tmp_path / 'rig.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


@pytest.mark.parametrize(('key', 'value', 'expected'), [
    # the two slips of issue 25
    ('limits.pressure_max_pa', 95.0, 'rig.limits.pressure_max_pa: 95.0 Pa: did you mean kPa '
                                     '(95000 Pa)?'),
    ('limits.command_timeout_s', 100.0, 'rig.limits.command_timeout_s: 100.0 s: did you mean '
                                        'ms (0.1 s)?'),
    ('limits.vacuum_min_pa', -80, 'rig.limits.vacuum_min_pa: -80.0 Pa: did you mean kPa '
                                  '(-80000 Pa)?'),
    ('pneumatics.pressure_full_scale_pa', 0.5, 'did you mean MPa (500000 Pa)?'),
    ('pneumatics.solenoid_switch_time_s', 20, 'did you mean ms (0.02 s)?'),
    ('limits.displacement_interlock_m', 17.5, 'did you mean mm (0.0175 m)?'),
    ('limits.measurement_max_age_s', 50, 'did you mean ms (0.05 s)?'),
    ('channels.pa1.effective_area_m2', 79, 'rig.channels.pa1.effective_area_m2: 79.0 m^2: did '
                                           'you mean mm^2 (7.9e-05 m^2)?'),
    ('rispa.k_t_n_per_m', 0.65, 'did you mean N/mm (650 N/m)?'),
    ('rispa.c_t_ns_per_m', 1, 'did you mean N.s/mm (1000 N.s/m)?'),
    ('rispa.mass_kg', 1, 'did you mean g (0.001 kg)?'),
    ('segments.pa.rispa_positions_m', [5, 15, 25, 35],
     'rig.segments.pa.rispa_positions_m[0]: 5.0 m: did you mean mm (0.005 m)?'),
    ('hardware.vcnl4040.led_current_a', 200, 'did you mean mA (0.2 A)?'),
    ('hardware.vcnl4040.field_of_view_rad', 30, 'did you mean deg (0.523599 rad)?'),
    ('hardware.pwm_frequency_hz', 1, 'did you mean kHz (1000 Hz)?'),
    ('health.unmeasured_noise_m', 100, 'did you mean um (0.0001 m)?'),
    ('health.lag_uncertainty_s', 80, 'did you mean ms (0.08 s)?'),
    ('health.raw_noise_m', 0.02, 'did you mean mm (2e-05 m)?'),
    ('lumen_volume_m3', 335.5, 'did you mean ml (0.0003355 m^3)?'),
])
def test_a_unit_slip_is_one_line_naming_file_key_value_and_slip(tmp_path, key, value,
                                                                 expected) -> None:
    path = edited(tmp_path, key, value)
    with pytest.raises(RigDescriptionError) as caught:
        load_rig(path)
    message = str(caught.value)
    assert '\n' not in message
    assert message.startswith(f'{path}: rig.{key}'), message
    assert expected in message, message


def test_implausible_without_a_slip_is_refused_after_the_specific_checks(tmp_path) -> None:
    # 3 s is no factor-1000 slip of a plausible watchdog (3 ms is below one tick): the range
    with pytest.raises(RigDescriptionError, match=r'rig\.limits\.command_timeout_s: 3\.0 s is '
                                                  r'not plausible \(plausible: 0\.005 \.\. 1 s'):
        load_rig(edited(tmp_path, 'limits.command_timeout_s', 3.0))
    # a ratio outside its range keeps the loader's own, more specific message
    with pytest.raises(RigDescriptionError, match=r'rig\.bellows\.area_slope: must be in'):
        load_rig(edited(tmp_path, 'bellows.area_slope', 1.5))


def test_the_shipped_rig_and_every_rig_file_in_the_repository_pass() -> None:
    load_rig(RIG_FILE)
    holders = []
    for path in sorted(ROOT.glob('**/*.yaml')):
        if any(part in {'build', 'install', 'log', '.venv', 'bags'} for part in path.parts):
            continue
        text = path.read_text(encoding='utf-8')
        if 'rig:' not in text:
            continue
        document = yaml.safe_load(text)
        params = [value.get('ros__parameters', {}) for value in (document or {}).values()
                  if isinstance(value, dict)]
        if any(isinstance(p, dict) and isinstance(p.get('rig'), dict) for p in params):
            load_rig(path)
            holders.append(path.name)
    assert 'rig.yaml' in holders


def test_every_number_read_from_the_rig_has_a_range_and_its_slips_are_caught(monkeypatch) -> None:
    """Every float the loader reads (identified section included) has a plausible range that
    holds the shipped value, and each slip listed for it is caught at the shipped value."""
    seen: list[tuple[str, float]] = []
    real = rig_module.plausibility_problem

    def recording(key: str, value: float) -> str:
        seen.append((key, value))
        return real(key, value)
    monkeypatch.setattr(rig_module, 'plausibility_problem', recording)
    document = shipped()
    document['/**']['ros__parameters']['rig']['channels']['pa1']['identified'] = copy.deepcopy(
        IDENTIFIED)
    document['/**']['ros__parameters']['rig']['channels']['pa1']['force_sensor'] = {
        'adc_address': 72, 'positive': 'ain0', 'negative': 'gnd', 'full_scale_v': 2.048,
        'rate_sps': 860, 'newtons_per_volt': 2.0, 'zero_v': 0.5}
    parse_rig(document)
    assert any(key == 'limits.command_timeout_s' for key, _ in seen)
    missing = set()
    for key, value in seen:
        entry = plausible_range(key)
        if entry is None:
            if not any(fnmatchcase(key, pattern) for pattern in UNRANGED):
                missing.add(key)
            continue
        assert entry.contains(value), (key, value)
        for unit, size in entry.slips:
            if value != 0.0:
                assert not entry.contains(value / size), \
                    f'{key} {value} written in {unit} would pass'
    assert not missing, f'numbers without a plausible range: {sorted(missing)}'
    used = {pattern for pattern in PLAUSIBLE_RANGES
            if any(fnmatchcase(key, pattern) for key, _ in seen)}
    assert used == set(PLAUSIBLE_RANGES), f'ranges of no key: {set(PLAUSIBLE_RANGES) - used}'
