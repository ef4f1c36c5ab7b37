"""The safety core, pure: every rule with time passed in."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gastro_actuation.safety import Line, SafetyConfig, SafetyConfigError, SafetyCore, Verdict
from gastro_description.rig import load_rig

RIG = load_rig()
CHANNELS = RIG.channel_names
SWITCH_S = RIG.pneumatics.solenoid_switch_time_s  # 0.02 s
TIMEOUT_S = RIG.limits.command_timeout_s          # 0.1 s
NEUTRAL_M = RIG.course.neutral_m


def make_core(*, motion_check: bool = False, **overrides) -> SafetyCore:
    # These tests feed a fixed displacement whatever the commands (a pretend sensor): the motion
    # check would rightly call that a stuck sensor. It has its own tests (test_motion_check.py).
    config = dataclasses.replace(SafetyConfig.from_rig(RIG, motion_check=motion_check),
                                 **overrides)
    core = SafetyCore(CHANNELS, config)
    return core


def feed_displacement(core: SafetyCore, t: float, value: float = NEUTRAL_M) -> None:
    for channel in CHANNELS:
        core.submit_displacement(channel, t, value)


def command(core: SafetyCore, t: float, pressure: float = 0.0, vacuum: float = 0.0,
            channel: str = 'pa1'):
    return (core.submit_pressure(channel, t, t, pressure),
            core.submit_vacuum(channel, t, t, vacuum))


def output(core: SafetyCore, t: float, channel: str = 'pa1'):
    frame = core.update(t)
    index = CHANNELS.index(channel)
    return frame.outputs[index], frame.statuses[index]


def settle(core: SafetyCore, t0: float, pressure: float = 0.0, vacuum: float = 0.0,
           channel: str = 'pa1', steps: int = 6, dt: float = 0.005) -> float:
    t = t0
    for _ in range(steps):
        feed_displacement(core, t)
        command(core, t, pressure, vacuum, channel)
        core.update(t)
        t += dt
    return t


def test_safe_line_is_the_de_energized_one_and_start_is_safe() -> None:
    core = make_core()
    assert core.config.safe_line is Line.VACUUM  # rig: energized = pressure
    out, status = output(core, 0.0)
    assert (out.pressure_pa, out.vacuum_pa, out.solenoid_line) == (0.0, 0.0, Line.VACUUM)
    assert status.mode == 'idle'


def test_clamping_to_the_rig_limits_is_counted() -> None:
    core = make_core()
    feed_displacement(core, 0.0)
    p, _ = command(core, 0.0, pressure=300e3)
    assert p.verdict is Verdict.CLAMPED
    t = settle(core, 0.0, pressure=300e3)
    out, status = output(core, t)
    assert out.pressure_pa == RIG.limits.pressure_max_pa == 95e3
    assert status.clamps >= 1
    t = settle(core, t, vacuum=-95e3)
    out, _ = output(core, t)
    assert out.vacuum_pa == RIG.limits.vacuum_min_pa == -80e3


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_commands_are_refused_and_change_nothing(bad: float) -> None:
    core = make_core()
    t = settle(core, 0.0, pressure=50e3)
    assert output(core, t)[0].pressure_pa == 50e3
    for submit in (core.submit_pressure, core.submit_vacuum):
        verdict = submit('pa1', t, t, bad)
        assert verdict.verdict is Verdict.REFUSED and 'not finite' in verdict.reason
    out, status = output(core, t)
    assert out.pressure_pa == 50e3  # the running state is kept ...
    assert status.refusals == 2 and 'not finite' in status.last_refusal
    # ... but a refused command is not fresh: the watchdog still runs from the last good one.
    feed_displacement(core, t + TIMEOUT_S)
    core.submit_pressure('pa1', t + TIMEOUT_S, t + TIMEOUT_S, bad)
    out, status = output(core, t + TIMEOUT_S + 0.01)
    assert status.mode == 'watchdog' and out.pressure_pa == 0.0


def test_wrong_signs_are_refused() -> None:
    core = make_core()
    assert core.submit_pressure('pa1', 0.0, 1.0, -1.0).verdict is Verdict.REFUSED
    assert core.submit_vacuum('pa1', 0.0, 2.0, 1.0).verdict is Verdict.REFUSED
    assert core.submit_vacuum('pa1', 0.0, 3.0, -0.0).verdict is Verdict.ACCEPTED
    assert core.update(0.0).statuses[0].refusals == 2


def test_a_refused_command_refuses_its_whole_stamp() -> None:
    core = make_core()
    t = settle(core, 0.0, pressure=50e3)
    # NaN pressure, then a valid-looking vacuum 0 of the same stamp: both refused, state kept.
    assert core.submit_pressure('pa1', t, t, math.nan).verdict is Verdict.REFUSED
    assert core.submit_vacuum('pa1', t, t, 0.0).verdict is Verdict.REFUSED
    feed_displacement(core, t)
    assert output(core, t)[0].pressure_pa == 50e3
    # Other order: vacuum 0 applied first, then the bad pressure undoes it.
    t += 0.005
    assert core.submit_vacuum('pa1', t, t, 0.0).verdict is Verdict.ACCEPTED
    assert core.submit_pressure('pa1', t, t, -5.0).verdict is Verdict.REFUSED
    feed_displacement(core, t)
    assert output(core, t)[0].pressure_pa == 50e3


def test_contradictory_pair_is_refused_but_a_newer_stamp_supersedes() -> None:
    core = make_core()
    t = settle(core, 0.0, vacuum=-20e3)
    # Same stamp, both non-zero: contradictory.
    core.submit_vacuum('pa1', t, t, -20e3)
    verdict = core.submit_pressure('pa1', t, t, 30e3)
    assert verdict.verdict is Verdict.REFUSED and 'contradictory' in verdict.reason
    out, status = output(core, t)
    assert (out.pressure_pa, out.vacuum_pa) == (0.0, -20e3)
    assert 'contradictory' in status.last_refusal
    # A newer stamp on the pressure line supersedes the older vacuum command.
    later = t + 0.005
    assert core.submit_pressure('pa1', later, later, 30e3).verdict is Verdict.ACCEPTED
    # ... and the late vacuum command of an older tick is dropped.
    assert core.submit_vacuum('pa1', later, t, -20e3).verdict is Verdict.SUPERSEDED
    feed_displacement(core, later)
    out, _ = output(core, later)
    assert out.vacuum_pa == 0.0 and out.solenoid_line is Line.PRESSURE


def test_line_switch_order_and_timing() -> None:
    core = make_core()
    feed_displacement(core, 0.0)
    dt = 0.005
    history = []
    for k in range(20):
        t = k * dt
        feed_displacement(core, t)
        if k < 10:
            command(core, t, pressure=50e3)
        else:
            command(core, t, vacuum=-20e3)
        out, _ = output(core, t)
        history.append((round(t, 3), out.solenoid_line, out.pressure_pa, out.vacuum_pa))
    # Start on the safe (vacuum) line: switch to pressure, regulators zero for 20 ms.
    assert history[0] == (0.0, Line.PRESSURE, 0.0, 0.0)
    assert history[3] == (0.015, Line.PRESSURE, 0.0, 0.0)
    assert history[4] == (0.02, Line.PRESSURE, 50e3, 0.0)
    # Vacuum demand at 50 ms: pressure zeroed and solenoid switched at once, vacuum after 20 ms.
    assert history[10] == (0.05, Line.VACUUM, 0.0, 0.0)
    assert history[13] == (0.065, Line.VACUUM, 0.0, 0.0)
    assert history[14] == (0.07, Line.VACUUM, 0.0, -20e3)


def test_a_change_of_mind_while_switching_restarts_the_wait() -> None:
    core = make_core()
    t = settle(core, 0.0, pressure=50e3)
    command(core, t, vacuum=-20e3)
    feed_displacement(core, t)
    assert output(core, t)[0].switching
    t2 = t + 0.01
    command(core, t2, pressure=50e3)
    feed_displacement(core, t2)
    out, _ = output(core, t2)
    assert out.solenoid_line is Line.PRESSURE and out.pressure_pa == 0.0
    t3 = t2 + SWITCH_S - 0.005
    command(core, t3, pressure=50e3)
    feed_displacement(core, t3)
    assert output(core, t3)[0].pressure_pa == 0.0
    t4 = t2 + SWITCH_S
    command(core, t4, pressure=50e3)
    feed_displacement(core, t4)
    assert output(core, t4)[0].pressure_pa == 50e3


def test_random_commands_never_open_both_lines_nor_skip_the_switching_time() -> None:
    """Independent check over a long random run, computed from the outputs alone."""
    rng = np.random.default_rng(7)
    core = make_core()
    dt = 0.005
    last_change: dict[str, float] = {c: -1.0 for c in CHANNELS}
    line: dict[str, Line] = {c: Line.VACUUM for c in CHANNELS}
    for k in range(3000):
        t = k * dt
        for channel in CHANNELS:
            core.submit_displacement(channel, t, rng.uniform(0.0, 0.019))
            if rng.random() < 0.8:  # sometimes silent: exercises the watchdog
                kind = rng.integers(4)
                pressure = rng.uniform(0, 2e5) if kind in (0, 3) else 0.0
                vacuum = -rng.uniform(0, 1e5) if kind in (1, 3) else 0.0
                core.submit_pressure(channel, t, t, pressure)
                core.submit_vacuum(channel, t, t, vacuum)
        if rng.random() < 0.002:
            core.emergency_stop('test')
        if core.emergency_stopped and rng.random() < 0.05:
            core.release()
        frame = core.update(t)
        for out in frame.outputs:
            assert out.pressure_pa == 0.0 or out.vacuum_pa == 0.0
            assert 0.0 <= out.pressure_pa <= RIG.limits.pressure_max_pa
            assert RIG.limits.vacuum_min_pa <= out.vacuum_pa <= 0.0
            if out.solenoid_line is not line[out.channel]:
                line[out.channel] = out.solenoid_line
                last_change[out.channel] = t
            if out.pressure_pa > 0.0:
                assert out.solenoid_line is Line.PRESSURE
            if out.vacuum_pa < 0.0:
                assert out.solenoid_line is Line.VACUUM
            if out.pressure_pa or out.vacuum_pa:
                assert t - last_change[out.channel] >= SWITCH_S - 1e-9
            if frame.emergency_stop:
                assert (out.pressure_pa, out.vacuum_pa, out.solenoid_line) == (
                    0.0, 0.0, Line.VACUUM)


def test_watchdog_trips_to_the_safe_line_and_recovers() -> None:
    core = make_core()
    t = settle(core, 0.0, pressure=50e3)
    last_command = t - 0.005
    feed_displacement(core, last_command + TIMEOUT_S)
    out, status = output(core, last_command + TIMEOUT_S)  # exactly the timeout: still fresh
    assert status.mode == 'active' and out.pressure_pa == 50e3
    t_trip = last_command + TIMEOUT_S + 0.005
    feed_displacement(core, t_trip)
    out, status = output(core, t_trip)
    assert status.mode == 'watchdog' and status.watchdog_trips == 1
    assert (out.pressure_pa, out.vacuum_pa, out.solenoid_line) == (0.0, 0.0, Line.VACUUM)
    out, status = output(core, t_trip + 1.0)  # stays tripped, counted once
    assert status.watchdog_trips == 1 and status.mode == 'watchdog'
    t_back = settle(core, t_trip + 1.0, pressure=50e3)
    out, status = output(core, t_back)
    assert status.mode == 'active' and out.pressure_pa == 50e3


def test_interlock_cuts_pressure_with_hysteresis_and_lets_vacuum_through() -> None:
    core = make_core()
    limit = RIG.limits.displacement_interlock_m
    hysteresis = core.config.interlock_hysteresis_m
    t = settle(core, 0.0, pressure=80e3)

    def at(displacement: float, pressure: float = 80e3, vacuum: float = 0.0):
        nonlocal t
        t += 0.005
        core.submit_displacement('pa1', t, displacement)
        command(core, t, pressure, vacuum)
        return output(core, t)

    assert at(limit - 1e-4)[0].pressure_pa == 80e3
    out, status = at(limit + 1e-4)
    assert out.pressure_pa == 0.0 and status.mode == 'interlock' and status.interlock_trips == 1
    assert out.solenoid_line is Line.PRESSURE  # no needless switch: the regulator vents
    assert at(limit - hysteresis / 2)[0].pressure_pa == 0.0   # inside the band: still cut
    assert at(limit - hysteresis - 1e-4)[0].pressure_pa == 80e3
    at(limit + 2e-4)
    out, status = at(limit + 2e-4, pressure=0.0, vacuum=-30e3)
    assert status.interlock_trips == 2
    t_vac = t
    while t < t_vac + SWITCH_S:
        out, _ = at(limit + 2e-4, pressure=0.0, vacuum=-30e3)
    assert out.vacuum_pa == -30e3  # retracting is allowed


def test_missing_stale_or_invalid_displacement_cuts_pressure() -> None:
    core = make_core()
    for k in range(6):
        command(core, k * 0.005, pressure=50e3)
    out, status = output(core, 0.03)
    assert out.pressure_pa == 0.0 and status.pressure_inhibit == 'no displacement'
    t = settle(core, 0.03, pressure=50e3)
    command(core, t + 0.25, pressure=50e3)
    out, status = output(core, t + 0.25)
    assert out.pressure_pa == 0.0 and status.pressure_inhibit == 'displacement stale'
    core.submit_displacement('pa1', t + 0.25, math.nan)
    out, status = output(core, t + 0.25)
    assert status.pressure_inhibit == 'displacement invalid'
    relaxed = make_core(require_displacement=False)
    t = 0.0
    for k in range(6):
        t = k * 0.005
        command(relaxed, t, pressure=50e3)
        relaxed.update(t)
    assert output(relaxed, t)[0].pressure_pa == 50e3


def test_emergency_stop_latches_until_released_then_waits_for_fresh_commands() -> None:
    core = make_core()
    t = settle(core, 0.0, pressure=50e3)
    core.emergency_stop('button')
    for k in range(5):
        t += 0.005
        feed_displacement(core, t)
        p, _ = command(core, t, pressure=50e3)
        assert p.verdict is Verdict.REFUSED
        frame = core.update(t)
        assert frame.emergency_stop and frame.emergency_reason == 'button'
        assert all(o.pressure_pa == 0.0 and o.solenoid_line is Line.VACUUM for o in frame.outputs)
    core.release()
    out, status = output(core, t)
    assert out.pressure_pa == 0.0 and status.mode == 'idle'  # nothing resumes by itself
    t = settle(core, t, pressure=50e3)
    assert output(core, t)[0].pressure_pa == 50e3


def test_clock_jumping_back_forgets_every_demand() -> None:
    core = make_core()
    t = settle(core, 10.0, pressure=50e3)
    assert output(core, t)[0].pressure_pa == 50e3
    out, status = output(core, 1.0)
    assert core.clock_resets == 1
    assert out.pressure_pa == 0.0 and status.mode == 'idle'


def test_config_is_validated() -> None:
    base = SafetyConfig.from_rig(RIG)
    for field, value in [('command_timeout_s', 0.0), ('interlock_hysteresis_m', -1e-3),
                         ('pressure_max_pa', math.nan), ('vacuum_min_pa', 1.0),
                         ('interlock_hysteresis_m', 0.02)]:
        with pytest.raises(SafetyConfigError, match=field):
            dataclasses.replace(base, **{field: value})
    with pytest.raises(KeyError):
        SafetyCore(CHANNELS, base).submit_pressure('xx9', 0.0, 0.0, 1.0)


def test_interlock_messages_are_true_in_every_band() -> None:
    core = make_core()
    limit = RIG.limits.displacement_interlock_m
    hysteresis = core.config.interlock_hysteresis_m

    def inhibit_at(t: float, displacement: float) -> str:
        feed_displacement(core, t, displacement)
        command(core, t, pressure=50e3)
        return output(core, t)[1].pressure_inhibit

    assert inhibit_at(0.0, limit + 3e-4) == 'interlock: displacement 17.80 mm above 17.50 mm'
    # Inside the hysteresis band: below the limit, still held, and the message says so.
    assert inhibit_at(0.005, limit - 3e-4) == (
        'interlock: displacement 17.20 mm, not yet below the 17.00 mm release '
        '(tripped above 17.50 mm)')
    assert inhibit_at(0.010, math.nan) == (
        'interlock: displacement invalid, held until a reading below 17.00 mm')
    assert inhibit_at(0.015, limit - hysteresis - 1e-4) == ''
