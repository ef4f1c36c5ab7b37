"""The motion check core, pure: bellows integrated independently (scipy) over the envelope,
with its pneumatic delay and a noisy sensor, against dead lines and stuck sensors; the stated
false-alarm rate against Gaussian tails (scipy.stats)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.stats import norm, poisson

from gastro_actuation.motion_check import (
    MotionCheck,
    MotionCheckConfig,
    MotionCheckError,
    MotionFault,
    compiled,
)
from gastro_actuation.safety import Line, SafetyConfig, SafetyCore
from gastro_description.rig import IdentifiedModel, load_rig

RIG = load_rig()
CONFIG = MotionCheckConfig.from_rig(RIG)
NEUTRAL = RIG.course.neutral_m
N = len(RIG.channels)
DT = 0.005
PMAX = RIG.limits.pressure_max_pa
VMIN = RIG.limits.vacuum_min_pa
#: the envelope's noisiest sensor (DESIGN.md section 9), unfiltered
NOISE_M = 1.0e-4


def measured_rig(noise_sd_m: float):
    """The rig with every channel identified at Table 3 (tight intervals) and its noise
    measured: what `identify` writes for a quiet rig."""
    rispa = RIG.rispa
    model = IdentifiedModel(
        k_t_n_per_m=rispa.k_t_n_per_m, c_t_ns_per_m=rispa.c_t_ns_per_m, stiffening=0.6,
        vacuum_gain=1.0, dead_time_s=0.01, lag_s=0.05, lag_product_s2=0.0, offset_m=0.0,
        viscoelastic_ratio=0.0, viscoelastic_time_constant_s=1.0,
        ci95=(('k_t_n_per_m', 0.05 * rispa.k_t_n_per_m), ('c_t_ns_per_m',
                                                           0.05 * rispa.c_t_ns_per_m),
              ('dead_time_s', 0.005), ('lag_s', 0.01)),
        noise_sd_m=noise_sd_m, quantization_m=0.0)
    return dataclasses.replace(RIG, channels=tuple(
        dataclasses.replace(channel, identified=model) for channel in RIG.channels))


def bellows_response(command_pa: np.ndarray, *, stiffness_scale: float, damping_scale: float,
                     dead_time_s: float, lag_s: float) -> np.ndarray:
    """Displacement of a bellows (k and c scaled from Table 3, the rig's statics, the stop
    below) whose chamber follows the command (held each DT) after ``dead_time_s`` through a
    first-order lag ``lag_s``, sampled every DT."""
    statics = RIG.bellows_statics()
    area = RIG.channels[0].effective_area_m2
    k = RIG.rispa.k_t_n_per_m * stiffness_scale
    c = RIG.rispa.c_t_ns_per_m * damping_scale
    span = statics.span_m
    low = RIG.course.min_m - NEUTRAL
    steps = len(command_pa)

    def command(t):
        k_at = int((t - dead_time_s) / DT)
        return 0.0 if k_at < 0 else command_pa[min(k_at, steps - 1)]

    def rhs(t, y):
        d, chamber = y
        force = (area * (1 - statics.area_slope * d / span) * chamber
                 - k * (d + statics.stiffening * max(d, 0.0) ** 3 / (3 * span ** 2)))
        velocity = 0.0 if d <= low and force < 0.0 else force / c
        return [velocity, (command(t) - chamber) / lag_s]
    times = np.arange(steps) * DT
    solution = solve_ivp(rhs, (0.0, times[-1] + DT), [0.0, 0.0], t_eval=times, max_step=DT,
                         rtol=1e-7, atol=1e-10)
    return NEUTRAL + np.maximum(solution.y[0], low)


def run(readings: np.ndarray, applied: np.ndarray, check: MotionCheck) -> float | None:
    """Feed readings (steps, N) and the applied pressure; time of the first latch."""
    for k in range(len(readings)):
        newly = check.update(k * DT, applied[k], readings[k], np.ones(N, bool), np.ones(N, bool))
        if newly.any():
            return k * DT
    return None


def blocks(steps: int, rng: np.random.Generator, low: float, high: float) -> np.ndarray:
    """Commands jumping between ``low`` and ``high`` in blocks of 5-400 ms: a law amplifying a
    noisy sensor (its rate filter makes the jumps come in runs)."""
    out = np.empty(steps)
    k, level = 0, high
    while k < steps:
        length = int(rng.integers(1, 81))
        out[k:k + length] = level
        k += length
        level = low if level == high else high
    return out


def hard_profile(steps: int, rng: np.random.Generator) -> np.ndarray:
    """Full vacuum, the limit, a sine, commands chattering between 0 and the limit, between
    the lines, vent."""
    t = np.arange(steps) * DT
    command = np.where(t < 3.0, VMIN, PMAX)
    command = np.where((t >= 8.0) & (t < 20.0), 60e3 * np.sin(2 * np.pi * 0.1 * t), command)
    chatter = (t >= 20.0) & (t < 30.0)
    command = np.where(chatter, blocks(steps, rng, 0.0, PMAX), command)
    both = (t >= 30.0) & (t < 36.0)
    command = np.where(both, blocks(steps, rng, VMIN, PMAX), command)
    return np.where(t >= 36.0, 0.0, command)


def corner_run(stiffness: float, damping: float) -> tuple[np.ndarray, np.ndarray]:
    """The hard profile's commands (steps, N) and the readings of a bellows at an envelope's
    corner: 30 ms of dead time, the slowest lag (0.15 s), 0.1 mm sd of unfiltered noise."""
    rng = np.random.default_rng(int(10 * stiffness + damping * 100))
    steps = int(40.0 / DT)
    command = hard_profile(steps, rng)
    position = bellows_response(command, stiffness_scale=stiffness, damping_scale=damping,
                                dead_time_s=0.03, lag_s=0.15)
    readings = position[:, None] + rng.normal(0.0, NOISE_M, (steps, N))
    return np.repeat(command[:, None], N, 1), readings


@pytest.mark.parametrize('stiffness', [0.7, 1.3])
@pytest.mark.parametrize('damping', [0.7, 1.3])
def test_a_bellows_at_the_envelopes_corners_never_latches(stiffness, damping) -> None:
    """The softest / stiffest, least / most damped bellows, 30 ms of dead time and the slowest
    lag, 0.1 mm sd of unfiltered noise, a rig file without identification: no latch."""
    command, readings = corner_run(stiffness, damping)
    check = MotionCheck(CONFIG)
    latched = run(readings, command, check)
    assert latched is None, check.reason(int(np.argmax(check.latched)))


def test_the_old_bounds_vented_a_corner() -> None:
    """The same soft, lightly damped bellows under the margins as they were (main 3dbcf07: 20 %
    stiffness, 1 mm, the commands taken as the chamber's pressure, readings pulling the bounds
    to themselves): the false vent this is about (the chamber still pushes after the command
    fell to 0 kPa, the upper bound says it must sag)."""
    rispa = RIG.rispa
    old = MotionCheckConfig(
        statics=RIG.bellows_statics(), area_m2=RIG.effective_areas_m2, stiff_scale=1.2,
        soft_scale=0.8, expected_fraction=0.5, tolerance_m=1e-3, stuck_time_s=0.5,
        rise_time_constant_s=rispa.c_t_ns_per_m * 1.2 / (rispa.k_t_n_per_m * 0.8) / 0.5)
    command, readings = corner_run(0.7, 0.7)
    check = MotionCheck(old)
    assert run(readings, command, check) is not None
    reason = check.reason(int(np.argmax(check.latched)))
    print(f'\nold margins: {reason}')
    assert reason.startswith(('no motion under', 'too much motion under')), reason


@pytest.mark.parametrize('rig, budget_s', [(RIG, 4.0), (measured_rig(5e-6), 1.5)])
def test_a_dead_line_under_the_limit_latches_with_a_reason(rig, budget_s) -> None:
    """Pressure commanded, none arrives (a dead line, or a sensor stuck near neutral that still
    carries noise): the no-motion rule. With the noise not measured the check assumes the
    envelope's 0.1 mm and waits longer; with a measured quiet sensor it latches faster."""
    config = MotionCheckConfig.from_rig(rig)
    steps = int(6.0 / DT)
    rng = np.random.default_rng(2)
    noise = NOISE_M if rig is RIG else 5e-6
    readings = NEUTRAL + rng.normal(0.0, noise, (steps, N))
    applied = np.zeros((steps, N))
    applied[:, 0] = PMAX
    check = MotionCheck(config)
    latched_at = run(readings, applied, check)
    print(f'\ndead line under {PMAX / 1e3:.0f} kPa ({config.describe()}): latched after '
          f'{latched_at} s')
    assert latched_at is not None and latched_at < budget_s
    assert check.latched.tolist() == [True] + [False] * (N - 1)
    assert check.fault[0] == MotionFault.NO_MOTION_UNDER_PRESSURE
    assert check.reason(0).startswith('no motion under pressure: 95.0 kPa')
    assert 'the stiffest plausible bellows (k_t x' in check.reason(0)
    # Latched: it stays latched whatever the readings do, until released.
    jumped = np.full(N, NEUTRAL)
    jumped[0] = NEUTRAL + 0.004
    check.update(latched_at + DT, applied[-1], jumped, np.ones(N, bool), np.ones(N, bool))
    assert check.latched[0]
    assert check.release().tolist() == [True] + [False] * (N - 1)
    assert not check.latched.any() and check.reason(0) == ''


def test_vacuum_that_does_not_retract_latches() -> None:
    steps = int(6.0 / DT)
    readings = NEUTRAL + np.random.default_rng(3).normal(0.0, NOISE_M, (steps, N))
    applied = np.zeros((steps, N))
    applied[:, 3] = VMIN
    check = MotionCheck(CONFIG)
    assert run(readings, applied, check) is not None
    assert check.fault[3] == MotionFault.NO_MOTION_UNDER_VACUUM
    assert check.reason(3).startswith('no motion under vacuum: -80.0 kPa')


def test_identical_readings_while_the_commands_change_latch() -> None:
    steps = int(2.0 / DT)
    readings = np.full((steps, N), NEUTRAL + 0.001)
    applied = np.zeros((steps, N))
    # A sine (cannot trip the no-motion rule from 7 mm within the time) on ta3 only.
    applied[:, 6] = 10e3 + 30e3 * np.sin(np.arange(steps) * DT * 2 * np.pi)
    check = MotionCheck(CONFIG)
    latched_at = run(readings, applied, check)
    assert latched_at == pytest.approx(CONFIG.stuck_time_s, abs=2 * DT)
    print(f'\nidentical readings while the command changes: latched after {latched_at:.2f} s')
    assert check.fault[6] == MotionFault.IDENTICAL_READINGS and check.latched.sum() == 1
    assert check.reason(6).startswith('stuck sensor: reading 7.000 mm identical for 0.50 s')
    # Identical readings with a constant command are no evidence: nothing else latched.


def test_the_false_alarm_rate_is_what_the_config_states() -> None:
    """The noise part of the bounds against Gaussian tails, at a rate set high enough to count
    (1000 false vents per channel-day): a bellows resting exactly on its lower bound's target
    (the worst place: the bound reaches it), Gaussian noise of the stated sd, the tolerance
    left at its noise part alone. Over 700 channel-minutes the latches are no more than the
    stated rate allows (Poisson, 99.9 %) and not far fewer (the stated rate is what the bound
    gives, not a loose promise)."""
    rig = measured_rig(2e-5)
    check_limits = dataclasses.replace(RIG.limits.motion_check, false_vents_per_day=1000.0)
    rig = dataclasses.replace(rig, limits=dataclasses.replace(RIG.limits,
                                                              motion_check=check_limits))
    derived = MotionCheckConfig.from_rig(rig)
    z = derived.ratchet_m / derived.noise_sd_m
    per_reading = 1000.0 / (2.0 * check_limits.readings_per_s * 86400.0)
    assert z == pytest.approx(norm.isf(per_reading), rel=1e-9)
    config = dataclasses.replace(derived, tolerance_m=derived.ratchet_m)
    members, steps = 20, int(300.0 / DT)
    check = MotionCheck(config, shape=(members, N))
    held = np.full((members, N), 40e3)
    ones, no = np.ones((members, N), bool), np.zeros((members, N), bool)
    for t in (0.0, 100.0, 200.0):             # the envelopes and the bounds settle
        check.update(t, held, np.full((members, N), np.nan), no, no)
    rest = check.lower_m.copy()
    rng = np.random.default_rng(9)
    latches = 0
    for k in range(steps):
        newly = check.update(200.0 + (k + 1) * DT, held, rest + rng.normal(
            0.0, config.noise_sd_m, (members, N)), ones, ones)
        if newly.any():
            latches += int(newly.sum())
            check.release(newly)
    stated = 1000.0 * members * N * steps * DT / 86400.0
    print(f'\n{latches} latches in {members * N * steps * DT / 60:.0f} channel-minutes '
          f'(stated at most {stated:.1f}, z = {z:.2f})')
    assert poisson.ppf(0.001, 0.25 * stated) <= latches <= poisson.ppf(0.999, stated)


def test_bounds_derive_from_the_identified_model_and_the_measured_noise() -> None:
    quiet = MotionCheckConfig.from_rig(measured_rig(5e-6))
    assert quiet.soft_scale == pytest.approx(0.9) and quiet.stiff_scale == pytest.approx(1.1)
    assert quiet.noise_sd_m == 5e-6 and quiet.pressure_time_constant_s == pytest.approx(0.075)
    assert 'identified' in quiet.basis and 'measured noise' in quiet.basis
    # unidentified: the envelope, wide and safe
    assert (CONFIG.soft_scale, CONFIG.stiff_scale) == pytest.approx((0.7, 1.3))
    assert CONFIG.noise_sd_m == RIG.health.unmeasured_noise_m
    assert CONFIG.pressure_time_constant_s == RIG.limits.motion_check.unidentified_delay_s
    assert 'not identified' in CONFIG.basis and 'noise not measured' in CONFIG.basis
    assert quiet.tolerance_m < CONFIG.tolerance_m and quiet.ratchet_m < CONFIG.ratchet_m
    # the slowest plausible bellows: damping up, stiffness down
    rispa = RIG.rispa
    assert CONFIG.rise_time_constant_s == pytest.approx(
        rispa.c_t_ns_per_m * 1.3 / (rispa.k_t_n_per_m * 0.7) / 0.5)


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


def test_the_bounds_targets_are_the_bellows_statics() -> None:
    # The kernel solves the statics itself (scalar Newton): against the rig's model,
    # vectorised. A pressure held long enough that both envelopes of the chamber pressure
    # reach it; the force the model leaves out counts against the motion.
    pressures = np.linspace(-60e3, 80e3, 4 * N).reshape(4, N)
    check = MotionCheck(CONFIG, shape=(4, N))
    nothing, no = np.full((4, N), np.nan), np.zeros((4, N), bool)
    for t in (0.0, 50.0, 100.0):
        check.update(t, pressures, nothing, no, no)
    np.testing.assert_array_equal(check.pressure_low_pa, pressures)
    np.testing.assert_array_equal(check.pressure_high_pa, pressures)
    statics, area = RIG.bellows_statics(), np.asarray(RIG.effective_areas_m2)
    adverse = RIG.health.unmodelled_force_n / area
    fraction = CONFIG.expected_fraction
    low_d, high_d = statics.min_m - NEUTRAL, statics.max_m - NEUTRAL

    def toward(p):
        return fraction * statics.displacement_from_neutral_m(
            p, area, stiffness_scale=CONFIG.stiff_scale)

    def away(p):
        return np.clip(statics.displacement_from_neutral_m(
            p, area, stiffness_scale=CONFIG.soft_scale), low_d, high_d)
    lower_p, upper_p = pressures - adverse, pressures + adverse
    lower = NEUTRAL + np.where(lower_p >= 0.0, toward(lower_p), away(lower_p))
    upper = NEUTRAL + np.where(upper_p <= 0.0, toward(upper_p), away(upper_p))
    # after 100 s of a held pressure (17 bound time constants) the bounds sit on their targets
    np.testing.assert_allclose(check.lower_m, lower, rtol=0, atol=1e-9)
    np.testing.assert_allclose(check.upper_m, upper, rtol=0, atol=1e-9)


def test_compiled_without_the_kernel_is_refused(monkeypatch) -> None:
    import gastro_actuation.motion_check as module
    monkeypatch.setattr(module, '_KERNEL', None)
    with pytest.raises(MotionCheckError, match='compiled=True'):
        MotionCheck(CONFIG, compiled=True)


@pytest.mark.skipif(not compiled(), reason='numba not installed or GASTRO_NUMBA=0')
def test_the_interpreted_kernel_is_the_same_function() -> None:
    # one source: compiled=False runs motion_check_loops itself, interpreted
    import gastro_actuation.motion_check as module
    check = MotionCheck(CONFIG, compiled=False)
    assert not check.compiled and check._kernel is module.compiled_kernel().py_func


def test_bad_configs_are_refused_by_name() -> None:
    with pytest.raises(MotionCheckError, match='soft_scale'):
        dataclasses.replace(CONFIG, soft_scale=1.5, stiff_scale=1.2)
    with pytest.raises(MotionCheckError, match='ratchet_m'):
        dataclasses.replace(CONFIG, ratchet_m=math.nan)


def test_the_safety_core_vents_a_latched_channel_until_released() -> None:
    core = SafetyCore(RIG.channel_names, SafetyConfig.from_rig(RIG))
    t = 0.0
    status = None
    while t < 6.0:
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
