"""The controller core is composed once: one estimator, one allocator, laws as pure strategies.

The composition is checked against a hand-built one: the same parts (a fresh
:class:`ErrorRateEstimator`, a fresh :class:`ForceAllocator`, the laws of ``build_laws``) wired
in this test the way the module docstring of ``gastro_control.controllers`` says, tick by tick,
bit for bit.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from gastro_control.allocation import ForceAllocator
from gastro_control.config import ControllerConfig
from gastro_control.controllers import CONTROLLER_NAMES, Controller, compiled, make_controller
from gastro_control.estimation import ErrorRateEstimator
from gastro_control.laws import NominalPlant, ReferenceState, TrackingState, build_laws
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
DT = 0.005
OMEGA = 2.0 * math.pi * 0.05


@pytest.fixture(scope='module')
def rig():
    return load_rig(RIG_FILE)


def reference_at(t: float, channels: int) -> ReferenceSample:
    phase = OMEGA * t - 0.3 * np.arange(channels)
    return ReferenceSample(t, 0.006 + 0.004 * np.sin(phase), 0.004 * OMEGA * np.cos(phase),
                           -0.004 * OMEGA ** 2 * np.sin(phase))


def measured_at(t: float, channels: int) -> np.ndarray:
    phase = OMEGA * (t - 0.4) - 0.3 * np.arange(channels)
    return 0.006 + 0.0035 * np.sin(phase) + 1e-5 * np.sin(37.0 * t)


def _instances(obj, kinds) -> list:
    return [value for value in vars(obj).values() if isinstance(value, kinds)]


def test_one_estimator_and_one_allocator_for_all_laws(rig) -> None:
    controller = Controller(rig)
    assert set(controller.laws) == set(CONTROLLER_NAMES)
    assert len(_instances(controller, ErrorRateEstimator)) == 1
    assert len(_instances(controller, ForceAllocator)) == 1
    for law in controller.laws.values():
        # a law holds neither: it is handed the observed state and returns a force
        assert not _instances(law, (ErrorRateEstimator, ForceAllocator, Controller)), law.name


@pytest.mark.parametrize('profile', ['engineered', 'paper'])
@pytest.mark.parametrize('name', CONTROLLER_NAMES)
def test_update_is_the_documented_composition(rig, name, profile) -> None:
    config = ControllerConfig(profile=profile)
    controller = make_controller(name, rig, config)
    channels = len(rig.channels)
    estimator = ErrorRateEstimator(channels, time_constant_s=config.velocity_filter_s)
    allocator = ForceAllocator(rig, rule=config.line_rule,
                               force_deadband_n=config.force_deadband_n,
                               measurement_deadband_m=config.measurement_deadband_m)
    plant = NominalPlant.from_rig(rig, u_unit=config.u_unit)
    law = build_laws(plant, config)[name]
    neutral = rig.course.neutral_m
    for k in range(600):
        t = k * DT
        measured = measured_at(t, channels)
        ref = reference_at(t, channels)
        out = controller.update(t, DT if k else 0.0, measured, ref)
        position = (measured - neutral) * 1000.0
        ref_mm = (ref.position_m - neutral) * 1000.0
        error = position - ref_mm
        rate = estimator.update(error, np.full(channels, t))
        state = TrackingState(error, rate, position, ref.velocity_m_s * 1000.0 + rate)
        reference = ReferenceState(ref_mm, ref.velocity_m_s * 1000.0,
                                   ref.acceleration_m_s2 * 1000.0)
        force = law.update(t, DT, state, reference) + 0.0   # no switch: no transfer offset
        # the line by the reference's force: the nominal plant's own feedforward formula
        expected = allocator.allocate(t, force, measured, np.ones(channels, dtype=bool),
                                      feedforward_n=plant.feedforward_n(reference))
        np.testing.assert_array_equal(out.pressure_cmd_pa, expected.pressure_cmd_pa)
        np.testing.assert_array_equal(out.vacuum_cmd_pa, expected.vacuum_cmd_pa)
        np.testing.assert_array_equal(out.force_n, expected.applied_force_n)


@pytest.mark.parametrize('name', ['fl_lqr', 'pd', 'open_loop'])
def test_stateless_laws_are_pure_functions_of_their_inputs(rig, name) -> None:
    law = Controller(rig, active=name).active_law
    channels = len(rig.channels)
    state = TrackingState(np.linspace(-1, 1, channels), np.linspace(0.5, -0.5, channels),
                          np.linspace(-3, 3, channels), np.linspace(1, 2, channels))
    reference = ReferenceState(np.linspace(2, -2, channels), np.full(channels, 0.3),
                               np.full(channels, -0.1))
    frozen = [array.copy() for array in (*vars(state).values(), *vars(reference).values())]
    first = law.update(1.0, DT, state, reference)
    second = law.update(7.0, 0.1, state, reference)   # time and step do not enter
    np.testing.assert_array_equal(first, second)
    for before, after in zip(frozen, (*vars(state).values(), *vars(reference).values())):
        np.testing.assert_array_equal(before, after)


def test_switch_keeps_lines_and_rate_and_rearms_the_incoming_horizon(rig) -> None:
    channels = len(rig.channels)
    config = ControllerConfig(sdre_horizon_s=2.0, sdre_rearm_s=0.1)
    controller = Controller(rig, config, active='fh_sdre')
    for k in range(200):
        t = k * DT
        controller.update(t, DT, measured_at(t, channels), reference_at(t, channels))
    horizon = controller.law('fh_sdre')
    assert horizon.horizon_end_s == pytest.approx(2.0)
    lines = controller.allocator.line
    rate = controller.estimator.rate
    controller.switch('pd')
    np.testing.assert_array_equal(controller.allocator.line, lines)
    np.testing.assert_array_equal(controller.estimator.rate, rate)
    t = 200 * DT
    controller.update(t, DT, measured_at(t, channels), reference_at(t, channels))
    controller.switch('fh_sdre')   # back within the old horizon: a fresh one starts
    assert horizon.horizon_end_s is None
    t += DT
    controller.update(t, DT, measured_at(t, channels), reference_at(t, channels))
    assert horizon.horizon_end_s == pytest.approx(t + 2.0)


def test_reconfigure_changes_profile_and_keeps_the_warm_state(rig) -> None:
    channels = len(rig.channels)
    # (the force rule before and after: a change of rule moves lines, which is no bump of
    # the transfer's)
    controller = Controller(rig, ControllerConfig(switching_rule='force'), active='pd')
    assert controller.allocator.rule == 'force'
    forces = []
    for k in range(300):
        t = k * DT
        forces.append(controller.update(t, DT, measured_at(t, channels),
                                        reference_at(t, channels)).force_n)
    rate = controller.estimator.rate
    lines = controller.allocator.line
    assert np.any(lines != 0)
    # an explicit rule overrides the profile's (the paper's is the measurement rule)
    assert ControllerConfig(profile='paper').line_rule == 'measurement'
    controller.reconfigure(ControllerConfig(profile='paper', u_unit='kilopascal',
                                            switching_rule='force'))
    np.testing.assert_array_equal(controller.estimator.rate, rate)
    np.testing.assert_array_equal(controller.allocator.line, lines)
    assert controller.allocator.rule == 'force'
    np.testing.assert_allclose(controller.plant.input_gain,
                               [c.effective_area_m2 * 1e3 for c in rig.channels])
    before = forces[-1]
    t = 300 * DT
    after = controller.update(t, DT, measured_at(t, channels), reference_at(t, channels))
    # bumpless: the first tick after the retune moves no more than an ordinary tick ...
    ordinary = np.max(np.abs(np.diff(forces[-50:], axis=0)))
    assert np.max(np.abs(after.force_n - before)) <= 2.0 * ordinary + 1e-9
    plain = Controller(rig, ControllerConfig(profile='paper', u_unit='kilopascal',
                                             switching_rule='force'), active='pd')
    alone = plain.update(t, DT, measured_at(t, channels), reference_at(t, channels))
    # ... though the retuned law alone (kPa: ~12 times less force per mm) asks far off
    assert np.max(np.abs(alone.force_n - before)) > 20.0 * ordinary


def test_reset_forgets_everything(rig) -> None:
    channels = len(rig.channels)
    controller = Controller(rig)
    fresh = Controller(rig)
    for k in range(50):
        t = k * DT
        controller.update(t, DT, measured_at(t, channels), reference_at(t, channels))
    controller.reset()
    for k in range(50):
        t = 5.0 + k * DT
        a = controller.update(t, DT, measured_at(t, channels), reference_at(t, channels))
        b = fresh.update(t, DT, measured_at(t, channels), reference_at(t, channels))
        np.testing.assert_array_equal(a.force_n, b.force_n)


@pytest.mark.skipif(not compiled(), reason='numba not installed or GASTRO_NUMBA=0')
@pytest.mark.parametrize('u_unit', ['newton', 'kilopascal'])
@pytest.mark.parametrize('profile', ['engineered', 'paper'])
@pytest.mark.parametrize('name', CONTROLLER_NAMES)
def test_the_compiled_tick_and_the_numpy_path_give_the_same_numbers(rig, name, profile,
                                                                     u_unit) -> None:
    # Noise, NaN channels, saturation, a channel whose sample did not advance, a switch (its
    # tick on the numpy path, the fading offset after it on the compiled one) and a retune:
    # bit for bit.
    config = ControllerConfig(profile=profile, u_unit=u_unit)
    fast = make_controller(name, rig, config, compiled=True)
    slow = make_controller(name, rig, config, compiled=False)
    channels = len(rig.channels)
    rng = np.random.default_rng(3)
    saturated = 0
    for k in range(1500):
        t = k * DT
        measured = measured_at(t, channels) + 1e-4 * rng.standard_normal(channels)
        if k % 97 < 5:
            measured[k % channels] = np.nan
        if 300 <= k < 340:
            measured[:3] += 0.01 * (1.0 if k < 320 else -1.0)    # saturate both lines
        times = np.full(channels, t)
        if k % 13 == 0:
            times[2] = t - DT
        if k == 700:
            for controller in (fast, slow):
                # (to a law that saturates here: PD under the paper's gains does not)
                controller.switch('pd' if not name.endswith('pd') else 'fh_sdre')
        if k == 1100:
            for controller in (fast, slow):
                controller.reconfigure(ControllerConfig(profile=profile, u_unit=u_unit,
                                                        kp_n_per_mm=3.0))
        ref = reference_at(t, channels)
        one = fast.update(t, DT, measured, ref, sample_times_s=times)
        other = slow.update(t, DT, measured, ref, sample_times_s=times)
        for field in ('force_n', 'pressure_cmd_pa', 'vacuum_cmd_pa', 'valid'):
            np.testing.assert_array_equal(getattr(one, field), getattr(other, field),
                                          err_msg=f'{field} at tick {k}')
        np.testing.assert_array_equal(fast.velocity_estimate_m_s, slow.velocity_estimate_m_s)
        np.testing.assert_array_equal(fast.allocator.line, slow.allocator.line)
        np.testing.assert_array_equal(fast.last_allocation.saturated,
                                      slow.last_allocation.saturated)
        saturated += int(fast.last_allocation.saturated.any())
    np.testing.assert_array_equal(fast.estimator.rate, slow.estimator.rate)
    # (with u in kPa the paper's weights ask less than the limits here)
    assert saturated > 0 or name == 'open_loop' or u_unit == 'kilopascal'


def test_strided_views_and_lists_go_through_the_compiled_tick(rig) -> None:
    # The kernel takes contiguous float64 arrays: columns of a table, float32 and a list are
    # converted, not refused, and give what the numpy path gives.
    channels = len(rig.channels)
    fast, slow = (make_controller('fh_sdre', rig, compiled=engine)
                  for engine in ((None if compiled() else False), False))
    table = np.column_stack([measured_at(0.0, channels)] * 3)
    for k in range(20):
        t = k * DT
        table[:, 1] = measured_at(t, channels)
        ref = reference_at(t, channels)
        ref = ReferenceSample(t, np.column_stack([ref.position_m] * 2)[:, 0],
                              ref.velocity_m_s.astype(np.float32),
                              np.column_stack([ref.acceleration_m_s2] * 2)[:, 1])
        one = fast.update(t, DT, table[:, 1], ref, sample_times_s=[t] * channels)
        other = slow.update(t, DT, table[:, 1], ref, sample_times_s=[t] * channels)
        np.testing.assert_array_equal(one.pressure_cmd_pa, other.pressure_cmd_pa)
        np.testing.assert_array_equal(one.vacuum_cmd_pa, other.vacuum_cmd_pa)
