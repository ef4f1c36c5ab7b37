"""The admittance yield against independent references, and the admittance laws of the registry.

The yield's step is checked against scipy's matrix exponential of the same linear system and
against the closed-form critically damped response; the laws against their inner laws (with no
contact force they must compute exactly what the inner law computes, in both engines) and
against the shaped reference they promise (the inner law's step fed r - e by hand).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg

from gastro_control.admittance import yield_step
from gastro_control.config import ControllerConfig
from gastro_control.controllers import compiled, make_controller
from gastro_control.law_admittance import (
    ENGAGE_SIGMA,
    AdmittanceLaw,
    AdmittanceSettingsMissing,
    feed_contact_force,
)
from gastro_control.registry import LAWS
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample

ADMITTANCE_LAWS = [name for name in LAWS if name.startswith('admittance_')]


def _scipy_step(dt, drive, position, rate, stiffness, damping, mass):
    block = np.zeros((3, 3))
    block[:2, :2] = [[0.0, 1.0], [-stiffness / mass, -damping / mass]]
    block[1, 2] = 1.0 / mass
    state = scipy.linalg.expm(block * dt) @ np.array([position, rate, drive])
    return state[0], state[1]


@pytest.mark.parametrize('stiffness, damping, mass', [
    (100.0, 300.0, 0.05),          # overdamped, stiff fast pole (the rig file's kind)
    (1000.0, 20.0, 1.0),           # underdamped
    (1000.0, 200.0, 10.0),         # critically damped
])
def test_one_step_is_the_matrix_exponential_of_the_system(stiffness, damping, mass) -> None:
    for dt in (0.001, 0.005, 0.05):
        position, rate, _ = yield_step(dt, 2.0, 0.0, 1e-3, 2e-3, 0.25, stiffness, damping,
                                       mass, 0.01)
        expected = _scipy_step(dt, 2.0 - 0.25, 1e-3, 2e-3, stiffness, damping, mass)
        assert position == pytest.approx(expected[0], rel=1e-9, abs=1e-15)
        assert rate == pytest.approx(expected[1], rel=1e-9, abs=1e-12)


def test_a_held_push_yields_as_a_critically_damped_spring() -> None:
    # K 1000 N/m, B 200 N.s/m, M 10 kg: critically damped at 10 rad/s
    position = rate = 0.0
    excess = 1.5
    for step in range(1, 201):
        position, rate, _ = yield_step(0.005, 0.25 + excess, 0.0, position, rate, 0.25, 1000.0,
                                       200.0, 10.0, 0.01)
        t = step * 0.005
        assert position == pytest.approx(excess / 1000.0 * (1 - (1 + 10 * t) * math.exp(-10 * t)),
                                         abs=1e-12)


def test_the_step_length_does_not_change_the_dynamics() -> None:
    fine = coarse = (0.0, 0.0)
    for _ in range(400):
        fine = yield_step(0.0025, 1.0, 0.0, *fine[:2], 0.25, 50.0, 1000.0, 100.0, 0.004)
    for _ in range(50):
        coarse = yield_step(0.02, 1.0, 0.0, *coarse[:2], 0.25, 50.0, 1000.0, 100.0, 0.004)
    assert fine[0] == pytest.approx(coarse[0], rel=1e-9)


def test_the_yield_starts_below_the_threshold() -> None:
    # engage 0.25 N: a 0.4 N push (under a 0.5 N threshold) already yields, toward
    # (F - F_engage) / K (K / B = 0.5 1/s: settled after 20 s)
    state = (0.0, 0.0)
    for _ in range(4000):
        state = yield_step(0.005, 0.4, 0.0, *state[:2], 0.25, 500.0, 1000.0, 100.0, 0.01)
    assert state[0] == pytest.approx(0.15 / 500.0, rel=1e-3)


def test_engaged_the_yield_absorbs_the_reference_and_gives_it_back_with_it() -> None:
    # a force held at F_engage + K e keeps the yield in balance: it then moves with the
    # reference, in (v > 0: deeper into the sample) and back out (v < 0), whatever B is
    for damping in (300.0, 1000.0, 3000.0):
        state = yield_step(0.005, 0.25, 0.0, 1e-3, 0.0, 0.25, 0.0 + 1e-9, damping,
                           damping * 0.1, 0.01)
        for velocity in (1.3e-3, -1.3e-3):
            for _ in range(400):             # 2 s: past the M / B = 0.1 s transient
                state = yield_step(0.005, 0.25, velocity, *state[:2], 0.25, 1e-9, damping,
                                   damping * 0.1, 0.01)
            assert state[1] == pytest.approx(velocity, rel=1e-3)
    # not engaged (no yield, force under F_engage): the reference's motion is not counted
    assert yield_step(0.005, 0.2, 1.3e-3, 0.0, 0.0, 0.25, 50.0, 1000.0, 100.0, 0.01) == (0, 0, 0)


def test_no_force_and_a_missing_force_rest_on_the_reference() -> None:
    assert yield_step(0.005, 0.1, 0.0, 0.0, 0.0, 0.25, 50.0, 1000.0, 100.0, 0.004) == (0, 0, 0)
    assert yield_step(0.005, math.nan, 0.0, 0.0, 0.0, 0.25, 50.0, 1000.0, 100.0, 0.004) == \
        (0, 0, 0)
    # the yield stops at its limit
    state = (0.0, 0.0)
    for _ in range(2000):
        state = yield_step(0.005, 50.0, 0.0, *state[:2], 0.25, 50.0, 1000.0, 100.0, 0.001)
    assert state[:2] == (0.001, 0.0)


def _reference(t: float, channels: int) -> ReferenceSample:
    return ReferenceSample(t, np.full(channels, 0.006 + 0.003 * math.sin(t)),
                           np.full(channels, 0.003 * math.cos(t)),
                           np.full(channels, -0.003 * math.sin(t)))


def _run(controller, forces) -> np.ndarray:
    rows = []
    channels = controller.channels
    for k, force in enumerate(forces):
        t = 0.005 * k
        if force is not None:
            feed_contact_force(controller, np.full(channels, force))
        out = controller.update(t, 0.0 if k == 0 else 0.005, np.full(channels, 0.0065),
                                _reference(t, channels), sample_times_s=np.full(channels, t))
        rows.append(out.force_n.copy())
    return np.array(rows)


@pytest.mark.parametrize('name', ADMITTANCE_LAWS)
def test_with_no_contact_force_the_law_is_its_inner_law(name) -> None:
    rig = load_rig()
    inner = make_controller(name, rig).active_law.inner.name
    forces = [None] * 100 + [math.nan] * 100 + [0.0] * 100
    assert np.array_equal(_run(make_controller(name, rig, compiled=False), forces),
                          _run(make_controller(inner, rig, compiled=False), forces))


@pytest.mark.skipif(not compiled(), reason='the compiled tick is off')
@pytest.mark.parametrize('name', ADMITTANCE_LAWS)
def test_compiled_and_python_ticks_give_the_same_numbers(name) -> None:
    rig = load_rig()
    forces = [0.0] * 100 + [1.5] * 200 + [0.0] * 100
    fast = make_controller(name, rig, compiled=True)
    slow = make_controller(name, rig, compiled=False)
    assert np.array_equal(_run(fast, forces), _run(slow, forces))
    assert np.array_equal(fast.active_law.yield_m, slow.active_law.yield_m)
    assert fast.active_law.yield_m[0] > 1e-4       # (the push moved it: a real comparison)


def test_the_inner_law_tracks_the_shaped_reference() -> None:
    # PD without its D term has no feedforward and no state: its force is -kp (y - (r - e)),
    # so the force reads the yield back, and the yield is yield_step's own, tick by tick
    rig = load_rig()
    controller = make_controller('admittance_pd', rig, ControllerConfig(kd_ns_per_mm=0.0),
                                 compiled=False)
    settings = rig.admittance
    position = rate = 0.0
    law = controller.active_law
    kp = controller.config.kp_n_per_mm
    held = ReferenceSample(0.0, np.full(7, 0.007), np.zeros(7), np.zeros(7))
    for k in range(300):
        t = 0.005 * k
        feed_contact_force(controller, np.full(controller.channels, 1.0))
        demand = controller.compute_demand(t, 0.0, np.full(controller.channels, 0.0065), held,
                                           sample_times_s=np.full(controller.channels, t))[0]
        if k:
            position, rate, _ = yield_step(
                0.005, 1.0, 0.0, position, rate, settings.engage_force_n,
                settings.stiffness_n_per_m, settings.damping_ns_per_m, settings.mass_kg,
                settings.max_yield_m)
        assert law.yield_m[0] == pytest.approx(position, rel=1e-12, abs=1e-18)
        # 6.5 mm measured, 7 mm asked, the reference 7 mm - yield
        assert demand[0] == pytest.approx(-kp * (-0.5 + position * 1e3), rel=1e-9)
    assert position > 1e-4


@pytest.mark.parametrize('sd_n', [math.nan, 0.05, 0.12, 0.2])
def test_a_force_s_uncertainty_raises_the_engage_level(sd_n) -> None:
    # An estimate fed with its sd engages at max(F_engage, ENGAGE_SIGMA sd): 0.25 N, 0.25 N,
    # 0.36 N, 0.6 N here; a 0.5 N push then yields as yield_step says at that level (and not
    # at all past its own level), in both engines
    rig = load_rig()
    settings = rig.admittance
    level = max(settings.engage_force_n, ENGAGE_SIGMA * sd_n) if sd_n == sd_n else \
        settings.engage_force_n
    engines = [False] + ([True] if compiled() else [])
    yields = []
    for engine in engines:
        controller = make_controller('admittance_pd', rig, compiled=engine)
        channels = controller.channels
        position = rate = 0.0
        for k in range(400):
            t = 0.005 * k
            feed_contact_force(controller, np.full(channels, 0.5), np.full(channels, sd_n))
            controller.update(t, 0.0 if k == 0 else 0.005, np.full(channels, 0.0065),
                              _reference(t, channels), sample_times_s=np.full(channels, t))
            if k:
                position, rate, _ = yield_step(
                    0.005, 0.5, 0.003 * math.cos(t), position, rate, level,
                    settings.stiffness_n_per_m, settings.damping_ns_per_m, settings.mass_kg,
                    settings.max_yield_m)
            assert controller.active_law.yield_m[0] == pytest.approx(position, rel=1e-9,
                                                                     abs=1e-15)
        yields.append(controller.active_law.yield_m.copy())
    assert (yields[0] > 1e-5).all() if level < 0.5 else (yields[0] == 0.0).all()
    assert all(np.array_equal(yields[0], other) for other in yields[1:])


def test_a_rig_without_the_admittance_section_is_refused_by_name() -> None:
    rig = dataclasses.replace(load_rig(), admittance=None)
    with pytest.raises(AdmittanceSettingsMissing, match='admittance_fh_sdre.*rig.admittance'):
        make_controller('admittance_fh_sdre', rig)


def test_every_wrapped_law_is_a_registry_law() -> None:
    rig = load_rig()
    controller = make_controller('fh_sdre', rig)
    for name in ADMITTANCE_LAWS:
        law = controller.law(name)
        assert isinstance(law, AdmittanceLaw)
        assert law.inner.name in LAWS and name == f'admittance_{law.inner.name}'
