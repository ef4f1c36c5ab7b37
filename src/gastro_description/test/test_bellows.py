"""The bellows statics and the pressure limit the rig loader derives from them."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from scipy.optimize import brentq

from gastro_description.rig import RigDescriptionError, load_rig

RIG_FILE = Path(__file__).resolve().parents[1] / 'config' / 'rig.yaml'
RIG = load_rig(RIG_FILE)


def force_balance(rig, pressure_pa: float, area_m2: float, scale: float):
    """The equilibrium written out from the rig's comment, for an independent root finder."""
    k = rig.rispa.k_t_n_per_m * scale
    span = rig.course.max_m - rig.course.neutral_m
    beta, slope = rig.bellows.stiffening, rig.bellows.area_slope

    def residual(d: float) -> float:
        spring = k * (d + beta * max(d, 0.0) ** 3 / (3.0 * span ** 2))
        return area_m2 * (1.0 - slope * d / span) * pressure_pa - spring
    return residual


@pytest.mark.parametrize('pressure_pa', [-80e3, -20e3, 0.0, 10e3, 50e3, 95e3])
@pytest.mark.parametrize('scale', [0.8, 1.0, 1.2])
def test_equilibrium_matches_an_independent_root_finder(pressure_pa, scale) -> None:
    statics = RIG.bellows_statics()
    area = RIG.channels[0].effective_area_m2
    low, high = RIG.course.min_m - RIG.course.neutral_m, RIG.course.max_m - RIG.course.neutral_m
    residual = force_balance(RIG, pressure_pa, area, scale)
    if residual(low) > 0.0 and residual(high) > 0.0:
        expected = high
    elif residual(low) < 0.0 and residual(high) < 0.0:
        expected = low          # against the stop
    else:
        expected = brentq(residual, low, high, xtol=1e-15)
    got = statics.displacement_from_neutral_m(pressure_pa, area, stiffness_scale=scale)
    assert float(got) == pytest.approx(expected, abs=1e-12)
    if low < expected < high:
        back = statics.pressure_for_displacement_pa(expected, area, stiffness_scale=scale)
        assert float(back) == pytest.approx(pressure_pa, abs=1e-6)


def test_shipped_limit_cannot_hold_a_soft_bellows_past_the_interlock() -> None:
    limits = RIG.limits
    assert limits.stiffness_margin >= 0.2
    statics = RIG.bellows_statics()
    for channel in RIG.channels:
        reached = RIG.course.neutral_m + float(statics.displacement_from_neutral_m(
            limits.pressure_max_pa, channel.effective_area_m2,
            stiffness_scale=1.0 - limits.stiffness_margin))
        assert reached < limits.displacement_interlock_m
    assert limits.pressure_max_pa <= limits.safe_pressure_max_pa
    # The safe limit is the pressure whose soft equilibrium is the interlock exactly.
    residual = force_balance(RIG, limits.safe_pressure_max_pa, RIG.channels[0].effective_area_m2,
                             1.0 - limits.stiffness_margin)
    assert residual(limits.displacement_interlock_m - RIG.course.neutral_m) == pytest.approx(
        0.0, abs=1e-9)
    print(f'\nderived limit: at most {limits.safe_pressure_max_pa / 1e3:.1f} kPa for a bellows '
          f'{limits.stiffness_margin:.0%} softer than k_t; '
          f'shipped {limits.pressure_max_pa / 1e3:.0f} kPa')


def edited(tmp_path: Path, edit) -> Path:
    document = yaml.safe_load(RIG_FILE.read_text())
    edit(document['/**']['ros__parameters']['rig'])
    path = tmp_path / 'rig.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def test_a_limit_that_could_pass_the_interlock_is_refused_in_one_line(tmp_path) -> None:
    path = edited(tmp_path, lambda r: r['limits'].__setitem__('pressure_max_pa', 150000.0))
    with pytest.raises(RigDescriptionError) as caught:
        load_rig(path)
    message = str(caught.value)
    assert '\n' not in message
    assert message.startswith(f'{path}: rig.limits.pressure_max_pa: 150000 Pa would hold a pa1 '
                              'bellows 20% softer than k_t (520 N/m, area 79.0 mm^2'), message
    assert 'at the stop, past the interlock at 17.50 mm; at most 99097 Pa' in message, message


def test_without_the_stiffening_the_limit_is_the_linear_one(tmp_path) -> None:
    def linear(rig: dict) -> None:
        rig['bellows']['stiffening'] = 0.0
        rig['bellows']['area_slope'] = 0.0
    with pytest.raises(RigDescriptionError) as caught:
        load_rig(edited(tmp_path, linear))
    # 520 N/m x 11.5 mm / 79 mm^2 = 75.7 kPa: the stiffening model is what makes 95 kPa safe.
    assert 'at most 75696 Pa' in str(caught.value)


@pytest.mark.parametrize(('edit', 'key', 'problem'), [
    (lambda r: r['limits'].__setitem__('stiffness_margin', 0.1), 'rig.limits.stiffness_margin',
     'at least 20% softer'),
    (lambda r: r['bellows'].__setitem__('area_slope', 1.5), 'rig.bellows.area_slope',
     'must be in [0, 1)'),
    (lambda r: r['bellows'].pop('stiffening'), 'rig.bellows.stiffening', 'missing'),
    (lambda r: r['limits']['motion_check'].__setitem__('expected_fraction', 2.0),
     'rig.limits.motion_check.expected_fraction', 'must be in (0, 1]'),
    (lambda r: r['limits']['motion_check'].__setitem__('tolerance_m', 0.0),
     'rig.limits.motion_check.tolerance_m', 'must be > 0'),
])
def test_bad_margins_name_the_key(tmp_path, edit, key, problem) -> None:
    path = edited(tmp_path, edit)
    with pytest.raises(RigDescriptionError) as caught:
        load_rig(path)
    assert str(caught.value).startswith(f'{path}: {key}:'), str(caught.value)
    assert problem in str(caught.value)
