"""The motion check core, pure: a bellows integrated independently (scipy) against stuck sensors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gastro_actuation.motion_check import (
    MotionCheck,
    MotionCheckConfig,
    MotionCheckError,
    MotionFault,
    compiled,
)
from gastro_actuation.safety import Line, SafetyConfig, SafetyCore
from gastro_description.rig import load_rig

RIG = load_rig()
CONFIG = MotionCheckConfig.from_rig(RIG)
NEUTRAL = RIG.course.neutral_m
N = len(RIG.channels)
DT = 0.005
PMAX = RIG.limits.pressure_max_pa


def bellows_response(pressure_of_t, *, stiffness_scale: float, duration_s: float) -> np.ndarray:
    """Displacement of a Table 3 bellows (k scaled, c_t, the rig's statics) sampled every DT."""
    statics = RIG.bellows_statics()
    area = RIG.channels[0].effective_area_m2
    k = RIG.rispa.k_t_n_per_m * stiffness_scale
    span = statics.span_m

    low = RIG.course.min_m - NEUTRAL

    def rhs(t, y):
        d = y[0]
        force = (area * (1 - statics.area_slope * d / span) * pressure_of_t(t)
                 - k * (d + statics.stiffening * max(d, 0.0) ** 3 / (3 * span ** 2)))
        if d <= low and force < 0.0:
            return [0.0]             # the collapsed bellows rests on its stop
        return [force / RIG.rispa.c_t_ns_per_m]
    times = np.arange(0.0, duration_s, DT)
    solution = solve_ivp(rhs, (0.0, duration_s), [0.0], t_eval=times, max_step=0.05, rtol=1e-8)
    return NEUTRAL + solution.y[0]


def run(readings: np.ndarray, applied: np.ndarray, check: MotionCheck) -> float | None:
    """Feed readings (steps, N) and the applied pressure; time of the first latch."""
    for k in range(len(readings)):
        newly = check.update(k * DT, applied[k], readings[k], np.ones(N, bool), np.ones(N, bool))
        if newly.any():
            return k * DT
    return None


@pytest.mark.parametrize('scale', [0.8, 1.0, 1.2])
def test_a_real_bellows_in_the_margin_never_latches(scale) -> None:
    # A hard profile: full vacuum, the limit, a sine, vent; the bellows is 20 % off either way.
    def pressure(t):
        if t < 3.0:
            return RIG.limits.vacuum_min_pa
        if t < 8.0:
            return PMAX
        if t < 20.0:
            return 60e3 * np.sin(2 * np.pi * 0.1 * t)
        return 0.0
    readings = bellows_response(pressure, stiffness_scale=scale, duration_s=30.0)
    noise = np.random.default_rng(1).normal(0.0, 5e-6, len(readings))
    applied = np.array([pressure(k * DT) for k in range(len(readings))])
    check = MotionCheck(CONFIG)
    latched = run(np.repeat((readings + noise)[:, None], N, 1), np.repeat(applied[:, None], N, 1),
                  check)
    assert latched is None, check.reason(0)


def test_a_sensor_stuck_at_neutral_under_the_limit_latches_with_a_reason() -> None:
    steps = int(5.0 / DT)
    rng = np.random.default_rng(2)
    # Stuck near neutral but not bit-identical (a reading that still carries noise): the
    # no-motion rule, not the identical-readings one.
    readings = NEUTRAL + rng.normal(0.0, 5e-6, (steps, N))
    applied = np.zeros((steps, N))
    applied[:, 0] = PMAX
    check = MotionCheck(CONFIG)
    latched_at = run(readings, applied, check)
    assert latched_at is not None and latched_at < 2.0
    print(f'\nnoisy reading stuck at neutral under {PMAX / 1e3:.0f} kPa: latched after '
          f'{latched_at:.2f} s')
    assert check.latched.tolist() == [True] + [False] * (N - 1)
    assert check.fault[0] == MotionFault.NO_MOTION_UNDER_PRESSURE
    assert check.reason(0).startswith('no motion under pressure: 95.0 kPa')
    assert 'a bellows 20% stiffer must have reached' in check.reason(0)
    # Latched: it stays latched whatever the readings do, until released.
    jumped = np.full(N, NEUTRAL)
    jumped[0] = NEUTRAL + 0.004
    check.update(latched_at + DT, applied[-1], jumped, np.ones(N, bool), np.ones(N, bool))
    assert check.latched[0]
    assert check.release().tolist() == [True] + [False] * (N - 1)
    assert not check.latched.any() and check.reason(0) == ''


def test_vacuum_that_does_not_retract_latches() -> None:
    steps = int(5.0 / DT)
    readings = NEUTRAL + np.random.default_rng(3).normal(0.0, 5e-6, (steps, N))
    applied = np.zeros((steps, N))
    applied[:, 3] = RIG.limits.vacuum_min_pa
    check = MotionCheck(CONFIG)
    assert run(readings, applied, check) is not None
    assert check.fault[3] == MotionFault.NO_MOTION_UNDER_VACUUM
    assert check.reason(3).startswith('no motion under vacuum: -80.0 kPa')


def test_identical_readings_while_the_commands_change_latch() -> None:
    steps = int(2.0 / DT)
    readings = np.full((steps, N), NEUTRAL + 0.001)
    applied = np.zeros((steps, N))
    # A small sine (cannot trip the no-motion rule from 7 mm) on ta3 only.
    applied[:, 6] = 5e3 + 25e3 * np.sin(np.arange(steps) * DT * 2 * np.pi)
    config = CONFIG
    check = MotionCheck(config)
    latched_at = run(readings, applied, check)
    assert latched_at == pytest.approx(config.stuck_time_s, abs=2 * DT)
    print(f'\nidentical readings while the command changes: latched after {latched_at:.2f} s')
    assert check.fault[6] == MotionFault.IDENTICAL_READINGS and check.latched.sum() == 1
    assert check.reason(6).startswith('stuck sensor: reading 7.000 mm identical for 0.50 s')
    # Identical readings with a constant command are no evidence: nothing else latched.


def test_an_ensemble_steps_like_its_members_alone() -> None:
    rng = np.random.default_rng(4)
    steps, members = 600, 5
    readings = NEUTRAL + np.cumsum(rng.normal(0.0, 2e-4, (steps, members, N)), axis=0)
    applied = rng.uniform(-40e3, 60e3, (steps, members, N))
    together = MotionCheck(CONFIG, shape=(members, N))
    alone = [MotionCheck(CONFIG) for _ in range(members)]
    ones = np.ones((members, N), bool)
    for k in range(steps):
        together.update(k * DT, applied[k], readings[k], ones, ones)
        for m, check in enumerate(alone):
            check.update(k * DT, applied[k, m], readings[k, m], ones[m], ones[m])
    assert together.latched.any()
    for m, check in enumerate(alone):
        np.testing.assert_array_equal(together.latched[m], check.latched)
        np.testing.assert_array_equal(together.lower_m[m], check.lower_m)
        np.testing.assert_array_equal(together.upper_m[m], check.upper_m)


#: every state array of a MotionCheck (what "the same numbers" compares)
STATE = ('lower_m', 'upper_m', 'latched', 'fault', 'trips', 'latched_at_s', 'latched_applied_pa',
         'latched_reading_m', 'latched_bound_m', 'latched_held_s', '_applied', '_plausible_at_s',
         '_last_value', '_changed_at_s', '_identical', '_span_low', '_span_high')


@pytest.mark.skipif(not compiled(), reason='numba not installed or GASTRO_NUMBA=0')
def test_the_compiled_kernel_and_the_numpy_fallback_give_the_same_numbers() -> None:
    # Random walks, NaN and invalid readings, a stuck channel, vented members, pressure and
    # vacuum, a clock stepping back and a release: both engines, every state array bit-equal.
    rng = np.random.default_rng(1)
    steps, members = 3000, 6
    readings = NEUTRAL + np.cumsum(rng.normal(0.0, 2e-4, (steps, members, N)), axis=0)
    readings[:, 1, 2] = readings[0, 1, 2]
    readings[rng.random((steps, members, N)) < 0.01] = np.nan
    applied = rng.uniform(-40e3, 60e3, (steps, members, N))
    applied[:, 2] = 0.0
    valid = rng.random((steps, members, N)) > 0.02
    new = rng.random((steps, members, N)) > 0.3
    fast = MotionCheck(CONFIG, shape=(members, N), compiled=True)
    slow = MotionCheck(CONFIG, shape=(members, N), compiled=False)
    for k in range(steps):
        t = 1.0 if k == 1500 else k * DT
        if k == 2000:
            np.testing.assert_array_equal(fast.release(), slow.release())
        np.testing.assert_array_equal(fast.update(t, applied[k], readings[k], valid[k], new[k]),
                                      slow.update(t, applied[k], readings[k], valid[k], new[k]))
    assert set(np.unique(fast.fault)) >= {1, 2}
    for name in STATE:
        assert getattr(fast, name).dtype == getattr(slow, name).dtype, name
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name), err_msg=name)
    assert fast.reason((0, 0)) == slow.reason((0, 0))


def test_the_bounds_targets_are_the_bellows_statics() -> None:
    # The kernel solves the statics itself (scalar Newton): against the rig's model, vectorised.
    if not compiled():
        pytest.skip('numba not installed or GASTRO_NUMBA=0')
    pressures = np.linspace(-60e3, 80e3, 4 * N).reshape(4, N)
    check = MotionCheck(CONFIG, shape=(4, N))
    check.update(0.0, pressures, np.full((4, N), np.nan), np.zeros((4, N), bool),
                 np.zeros((4, N), bool))
    check.update(10.0, pressures, np.full((4, N), np.nan), np.zeros((4, N), bool),
                 np.zeros((4, N), bool))
    lower, upper = CONFIG.bounds_targets_m(pressures)
    follow = 1.0 - np.exp(-10.0 / CONFIG.rise_time_constant_s)
    start_low, start_high = RIG.course.min_m, RIG.course.max_m
    np.testing.assert_allclose(check.lower_m, np.where(
        lower < start_low, lower, start_low + (lower - start_low) * follow), rtol=0, atol=1e-15)
    np.testing.assert_allclose(check.upper_m, np.where(
        upper > start_high, upper, start_high + (upper - start_high) * follow), rtol=0, atol=1e-15)


def test_compiled_without_the_kernel_is_refused(monkeypatch) -> None:
    import gastro_actuation.motion_check as module
    monkeypatch.setattr(module, '_KERNEL', None)
    with pytest.raises(MotionCheckError, match='compiled=True'):
        MotionCheck(CONFIG, compiled=True)


def test_the_safety_core_vents_a_latched_channel_until_released() -> None:
    core = SafetyCore(RIG.channel_names, SafetyConfig.from_rig(RIG))
    t = 0.0
    status = None
    while t < 3.0:
        for channel in RIG.channel_names:
            core.submit_displacement(channel, t, NEUTRAL + 1e-6 * np.sin(t * 1000))
        core.submit_pressure('pa1', t, t, PMAX)
        core.submit_vacuum('pa1', t, t, 0.0)
        frame = core.update(t)
        status = frame.statuses[0]
        if status.mode == 'motion_latch':
            break
        t += DT
    assert status.mode == 'motion_latch', status
    out = frame.outputs[0]
    assert (out.pressure_pa, out.vacuum_pa) == (0.0, 0.0)
    assert out.solenoid_line is core.config.safe_line
    assert status.motion_latch.startswith('no motion under pressure') and status.motion_trips == 1
    assert core.motion_latched == ('pa1',)
    # Fresh commands do not release it.
    for _ in range(10):
        t += DT
        core.submit_pressure('pa1', t, t, 50e3)
        core.submit_vacuum('pa1', t, t, 0.0)
        assert core.update(t).outputs[0].pressure_pa == 0.0
    assert core.release_motion_latch(['pa2']) == ()
    assert core.release_motion_latch() == ('pa1',)
    t += DT
    frame = core.update(t)
    assert frame.statuses[0].mode == 'idle'      # demands were cleared: waits for a fresh one
    assert frame.statuses[0].output.solenoid_line is Line.VACUUM
