"""The admittance shaper against the closed-form response of its mass-damper-spring."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gastro_control.admittance import AdmittanceParameters, AdmittanceShaper
from gastro_description.signals import ReferenceSample

REFERENCE = ReferenceSample(t_s=0.0, position_m=np.full(2, 0.008), velocity_m_s=np.zeros(2),
                            acceleration_m_s2=np.zeros(2))


def test_a_held_push_yields_as_a_critically_damped_spring() -> None:
    # K 1000 N/m, B 200 N.s/m, M 10 kg: critically damped, omega 10 rad/s
    shaper = AdmittanceShaper(2, AdmittanceParameters(force_threshold_n=0.5))
    dt, excess = 0.005, 1.5
    for step in range(1, 201):
        shaped = shaper.update(step * dt, dt, REFERENCE, np.array([0.5 + excess, 0.3]))
        t = step * dt
        closed_form = excess / 1000.0 * (1 - (1 + 10 * t) * math.exp(-10 * t))
        assert shaper.yield_m[0] == pytest.approx(closed_form, abs=1e-9)
    assert shaper.yield_m[0] == pytest.approx(1.5e-3, rel=1e-3)   # (F - threshold) / K
    assert shaper.yield_m[1] == 0.0                                # below the threshold
    assert shaped.position_m[0] == pytest.approx(0.008 - shaper.yield_m[0])
    assert shaped.position_m[1] == 0.008


def test_entry_and_exit_are_bumpless() -> None:
    shaper = AdmittanceShaper(1, AdmittanceParameters(force_threshold_n=0.5))
    positions, rates = [], []
    reference = ReferenceSample(0.0, np.array([0.008]), np.zeros(1), np.zeros(1))
    for step in range(1200):                      # 6 s: a push ramps up, holds, goes
        t = step * 0.005
        force = 0.5 + 2.0 * min(max(t - 1.0, 0.0), 1.0) * (1.0 if t < 3.0 else 0.0)
        shaped = shaper.update(t, 0.005, reference, np.array([force]))
        positions.append(shaped.position_m[0])
        rates.append(shaped.velocity_m_s[0])
    steps = np.abs(np.diff(positions))
    full_yield = 2.0 / 1000.0                     # 2 N past the threshold over K
    assert max(0.008 - p for p in positions) == pytest.approx(full_yield, rel=0.01)
    # even when the push vanishes at once (t = 3 s), the shaped reference moves by under 2 %
    # of the yield in one tick: it glides back, it does not jump
    assert steps.max() < 0.02 * full_yield
    assert positions[-1] == pytest.approx(0.008, abs=1e-6)   # back on the reference
    assert abs(rates[0]) == 0.0


def test_the_yield_stops_at_its_limit_and_a_missing_force_is_no_push() -> None:
    shaper = AdmittanceShaper(1, AdmittanceParameters(max_yield_m=0.001))
    reference = ReferenceSample(0.0, np.array([0.008]), np.zeros(1), np.zeros(1))
    for step in range(400):
        shaper.update(step * 0.005, 0.005, reference, np.array([10.0]))
    assert shaper.yield_m[0] == 0.001 and shaper.yield_rate_m_s[0] == 0.0
    for step in range(2000):
        shaper.update(step * 0.005, 0.005, reference, np.array([math.nan]))
    assert shaper.yield_m[0] == pytest.approx(0.0, abs=1e-9)


def test_the_step_length_does_not_change_the_dynamics() -> None:
    fine, coarse = AdmittanceShaper(1), AdmittanceShaper(1)
    one = ReferenceSample(0.0, np.array([0.008]), np.zeros(1), np.zeros(1))
    for step in range(400):
        fine.update(step * 0.0025, 0.0025, one, np.array([2.0]))
    for step in range(50):
        coarse.update(step * 0.02, 0.02, one, np.array([2.0]))
    assert fine.yield_m[0] == pytest.approx(coarse.yield_m[0], rel=1e-9)


@pytest.mark.parametrize('field, value', [('stiffness_n_per_m', 0.0), ('mass_kg', -1.0),
                                          ('force_threshold_n', math.nan)])
def test_a_bad_parameter_is_refused_by_name(field, value) -> None:
    with pytest.raises(ValueError, match=field):
        AdmittanceParameters(**{field: value})
