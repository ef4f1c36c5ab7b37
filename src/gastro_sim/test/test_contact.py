"""The contact model against its documentation, closed forms and Boyle's law."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.integrate import quad

from gastro_sim.config import SimConfigError, load_sim_config, parse_sim_config
from gastro_sim.contact import (
    ATMOSPHERE_PA,
    FREE,
    LOADING,
    RELEASE,
    BalloonSample,
    SolidSample,
    advance,
    contact_force,
    initial_state,
    quasi_static_path,
)

DOC = Path(__file__).resolve().parents[3] / 'docs' / 'contact.md'
SAMPLES = load_sim_config().contact.samples


def _documented_rows():
    text = DOC.read_text()
    table = text.split('<!-- contact-curves')[1].split('<!-- end contact-curves')[0]
    rows = []
    for line in table.splitlines():
        cells = [cell.strip() for cell in line.strip().strip('|').split('|')]
        if len(cells) == 5 and re.fullmatch(r'[0-9.]+', cells[3]):
            rows.append((cells[0], int(cells[1]), cells[2], float(cells[3]), float(cells[4])))
    return rows


def test_the_documented_curves_are_the_models() -> None:
    rows = _documented_rows()
    assert {row[0] for row in rows} == set(SAMPLES), 'every preset has its documented curve'
    for preset, rispa, path, depth_mm, force_n in rows:
        sample = SAMPLES[preset]
        if path == 'load':
            walk = [depth_mm * 1e-3]
        else:
            deepest = float(re.fullmatch(r'release from ([0-9.]+) mm', path).group(1))
            walk = [deepest * 1e-3, depth_mm * 1e-3]
        got = quasi_static_path(sample, rispa, walk)[-1]
        assert got == pytest.approx(force_n, abs=1e-3), (preset, path, depth_mm)


def _solid(**changes) -> SolidSample:
    values = dict(name='test', rispas=(3,), gap_m=(0.001,), force_at_1mm_n=(0.8,), exponent=1.5,
                  recovery_fraction=0.8, unloading_exponent=2.0, recovery_time_constant_s=2.0,
                  damping_s_per_m=0.0)
    values.update(changes)
    return SolidSample(**values)


def test_a_squeeze_and_its_release_dissipate_the_closed_form_energy() -> None:
    sample = _solid()
    deepest = 3e-3
    loading = np.linspace(0.0, deepest, 3001)
    release = loading[::-1]
    forces_in = quasi_static_path(sample, 3, loading)
    forces_out = quasi_static_path(sample, 3, np.concatenate([loading, release]))[len(loading):]
    work_in = np.trapezoid(forces_in, loading)
    work_out = np.trapezoid(forces_out[::-1], loading)
    n, m, f1, r = 1.5, 2.0, 0.8, 0.8
    peak = f1 * (deepest / 1e-3) ** n
    dent = (1 - r) * deepest
    expected_in, _ = quad(lambda d: f1 * (d / 1e-3) ** n, 0.0, deepest)
    expected_out, _ = quad(lambda d: peak * ((d - dent) / (deepest - dent)) ** m, dent, deepest)
    assert work_in == pytest.approx(expected_in, rel=1e-4)
    assert work_out == pytest.approx(expected_out, rel=1e-3)
    assert work_out < work_in                   # the loop dissipates: the release curve is lower


def test_the_three_phases_along_a_squeeze() -> None:
    sample = _solid()
    state = initial_state(12)
    phases = []
    for depth in (-0.5e-3, 1e-3, 2e-3, 1.5e-3, 0.3e-3):
        closing = np.zeros(12)
        closing[2] = 0.001 + depth
        phases.append(int(contact_force(sample, state, closing, np.zeros(12)).phase[2]))
        state = advance(sample, state, closing, dt=1e-3)
    # below the gap: free; deeper each time: loading; back up: release; inside the dent: free
    assert phases == [FREE, LOADING, LOADING, RELEASE, FREE]


def test_the_dent_heals_with_its_time_constant() -> None:
    sample = _solid(recovery_time_constant_s=2.0)
    closing = np.zeros(12)
    closing[2] = 0.001 + 3e-3
    state = advance(sample, initial_state(12), closing, dt=0.005)
    assert state.deepest_m[2] == pytest.approx(3e-3)
    closing[2] = 0.0                           # released, off the sample
    for _ in range(400):                       # 2 s = one time constant
        state = advance(sample, state, closing, dt=0.005)
    assert state.deepest_m[2] == pytest.approx(3e-3 * np.exp(-1.0), rel=1e-9)
    for _ in range(4000):
        state = advance(sample, state, closing, dt=0.005)
    closing[2] = 0.001 + 1e-3
    healed = contact_force(sample, state, closing, np.zeros(12)).force_n[2]
    assert healed == pytest.approx(0.8, rel=1e-3)   # the virgin curve again


def test_viscosity_adds_on_closing_and_never_pulls() -> None:
    sample = _solid(damping_s_per_m=50.0)
    closing = np.zeros(12)
    closing[2] = 0.002
    state = initial_state(12)
    still = contact_force(sample, state, closing, np.zeros(12)).force_n[2]
    velocity = np.zeros(12)
    velocity[2] = 2e-3
    assert contact_force(sample, state, closing, velocity).force_n[2] == pytest.approx(
        still * 1.1)
    velocity[2] = -1.0                          # pulled away fast
    assert contact_force(sample, state, closing, velocity).force_n[2] == 0.0
    assert np.count_nonzero(contact_force(sample, state, closing, velocity).force_n) == 0


def test_the_balloon_follows_boyle_and_couples_its_rings() -> None:
    balloon = SAMPLES['balloon']
    assert isinstance(balloon, BalloonSample)
    depth = 2e-3
    closing = np.full(12, -0.01)
    closing[9] = balloon.gap_m[1] + depth      # RiSPA 10 alone
    alone = contact_force(balloon, initial_state(12), closing, np.zeros(12))
    # independently: pV = const for the gas, from ambient + inflation at rest
    half_chord = np.sqrt(2 * balloon.radius_m * depth)
    displaced = balloon.pad_width_m * (4.0 / 3.0) * half_chord * depth
    absolute = ((ATMOSPHERE_PA + balloon.inflation_pressure_pa) * balloon.volume_m3
                / (balloon.volume_m3 - displaced))
    assert alone.pressure_pa == pytest.approx(absolute - ATMOSPHERE_PA, rel=1e-12)
    area = balloon.pad_width_m * 2 * half_chord
    assert alone.force_n[9] == pytest.approx((absolute - ATMOSPHERE_PA) * area, rel=1e-12)
    closing[10] = balloon.gap_m[2] + 3e-3     # RiSPA 11 squeezes too
    both = contact_force(balloon, initial_state(12), closing, np.zeros(12))
    assert both.force_n[9] > alone.force_n[9] and both.pressure_pa > alone.pressure_pa
    assert np.count_nonzero(both.force_n) == 2


def test_no_sample_no_force() -> None:
    forces = contact_force(None, initial_state(12), np.full(12, 0.012), np.ones(12))
    assert not forces.force_n.any() and not forces.phase.any()


def _document(contact: dict) -> dict:
    path = Path(load_sim_config().source)
    document = yaml.safe_load(path.read_text())
    document['/**']['ros__parameters']['sim']['contact'] = contact
    return document


def _gelatin(**changes) -> dict:
    entry = {'kind': 'solid', 'rispas': [5, 6], 'gap_m': [0.001], 'force_at_1mm_n': [0.8],
             'exponent': 1.5, 'recovery_fraction': 0.8, 'unloading_exponent': 2.0,
             'recovery_time_constant_s': 3.0, 'damping_s_per_m': 50.0}
    entry.update(changes)
    return entry


def test_a_preset_is_read_with_one_value_for_every_rispa() -> None:
    config = parse_sim_config(_document({'sample': 'gel', 'names': ['gel'],
                                          'gel': _gelatin()}), source='sim.yaml')
    assert config.contact.selected().gap_m == (0.001, 0.001)


@pytest.mark.parametrize('contact, key, words', [
    ({'sample': 'jelly', 'names': ['gel'], 'gel': _gelatin()}, 'contact.sample', 'one of none'),
    ({'sample': 'gel', 'names': ['gel'], 'gel': _gelatin(gap_m=[0.001, 0.002, 0.003])},
     'contact.gel.gap_m', 'one per RiSPA'),
    ({'sample': 'gel', 'names': ['gel'], 'gel': _gelatin(gap_m=[1.5])},
     'contact.gel.gap_m[0]', 'must be in 0..0.012'),       # mm written as m
    ({'sample': 'gel', 'names': ['gel'], 'gel': _gelatin(rispas=[13])},
     'contact.gel.rispas[0]', 'must be in 1..12'),
    ({'sample': 'gel', 'names': ['gel'], 'gel': {**_gelatin(), 'exponnent': 1.5}},
     'contact.gel.exponnent', 'exponent'),
])
def test_a_wrong_preset_names_the_file_and_the_key(contact, key, words) -> None:
    with pytest.raises(SimConfigError) as caught:
        parse_sim_config(_document(contact), source='my_sim.yaml')
    message = str(caught.value)
    assert 'my_sim.yaml' in message and key in message and words in message, message


def test_a_sample_in_the_simulated_lumen_pushes_back_and_the_estimate_sees_it() -> None:
    from gastro_control.channel_model import SensorFilter
    from gastro_control.contact_force import ContactForceEstimator, contact_force_models
    from gastro_description.rig import load_rig
    from gastro_sim.simulator import Simulator

    rig = load_rig()
    config = load_sim_config()
    names = rig.channel_names
    squeezed = names.index('ma1')               # RiSPAs 5 and 6: under gelatin_regular
    free = names.index('pa1')
    results = {}
    for sample in ('none', 'gelatin_regular'):
        sim = Simulator(rig, config.with_contact(sample))
        if sample != 'none':
            assert not sim.ensemble.fused        # the fused step has no contact in it
        estimator = ContactForceEstimator(
            contact_force_models(rig), nominal_dt_s=config.step_s,
            sensor=SensorFilter(config.sensor.filter_cutoff_hz, config.sensor.filter_order))
        rows = []
        for step in range(int(18.0 / config.step_s)):
            t = sim.t_s
            pressure = np.zeros(len(names))
            pressure[[squeezed, free]] = min(t / 6.0, 1.0) * 60000.0    # ramp, then hold
            measured = sim.measure().position_m
            estimate = estimator.update(t, config.step_s if step else 0.0, pressure, measured)
            sim.step(t, config.step_s, pressure, np.zeros(len(names)))
            truth = sim.true_state()
            sensed = rig.channels[squeezed].sensed_rispa - 1
            rows.append((t, truth.position_m[sensed], truth.contact_force_n[sensed],
                         estimate.force_n[squeezed], estimate.sd_n[squeezed],
                         estimate.in_contact[free], estimate.force_n[free], estimate.sd_n[free]))
        results[sample] = np.array(rows)
    empty, gel = results['none'], results['gelatin_regular']
    hold = gel[:, 0] > 12.0
    assert (empty[:, 2] == 0.0).all()
    # the gel holds the ring back: less closing under the same pressure, and a real push
    assert gel[hold, 1].mean() < empty[hold, 1].mean() - 0.5e-3
    assert gel[hold, 2].min() > 1.0
    # the estimate, on Table 3 (the shipped rig file identifies nothing), covers the truth;
    # measured: 2.7 N against 1.4 N, 2.3 sd high (the plant's smaller bellows area, its
    # conduit, ring coupling and viscoelastic branch are not in Table 3): identify first
    error = np.abs(gel[hold, 3] - gel[hold, 2])
    assert (error <= 3.0 * gel[hold, 4]).all(), (error.max(), gel[hold, 4].min())
    assert gel[hold, 3].mean() > 0.5 * gel[hold, 2].mean()
    # pa1, under the same pressure with nothing to squeeze, never reads as contact
    assert not gel[gel[:, 0] > 5.0, 5].any()


def test_a_sweep_sets_the_sample_in_the_lumen_and_names_a_wrong_one() -> None:
    from gastro_sim.sweep_member import PlantSettingError, apply_plant
    from gastro_sim.sweep_spec import variable_names

    base = load_sim_config()
    assert 'plant.contact.sample' in variable_names(base)
    assert not any(name.startswith('plant.contact.samples') for name in variable_names(base))
    chosen = apply_plant(base, {'contact.sample': 'balloon', 'mismatch.mass_scale': 1.1})
    assert chosen.contact.selected().name == 'balloon'
    assert chosen.mismatch.mass_scale == 1.1 and chosen.contact.samples == base.contact.samples
    with pytest.raises(PlantSettingError, match='plant.contact.sample: must be one of none'):
        apply_plant(base, {'contact.sample': 'jelly'})
