"""Force -> pressure/vacuum: the switching rules at their edges, deadband, the minimum dwell,
saturation."""

import math
from pathlib import Path

import numpy as np
import pytest

from gastro_control.allocation import LINE_NONE, LINE_PRESSURE, LINE_VACUUM, ForceAllocator
from gastro_description.rig import load_rig

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
AREA = 7.9e-5
NEUTRAL = 0.006


@pytest.fixture(scope='module')
def rig():
    return load_rig(RIG_FILE)


def one(allocator, force, measured=NEUTRAL, valid=True, *, t=0.0, feedforward=0.0):
    channels = len(allocator.area_m2)
    out = allocator.allocate(t, np.full(channels, force), np.full(channels, measured),
                             np.full(channels, valid),
                             feedforward_n=np.full(channels, feedforward))
    return out.pressure_cmd_pa[0], out.vacuum_cmd_pa[0], out.line[0], out


def test_the_rig_file_gives_the_dwell_and_the_band(rig) -> None:
    # the datasheet figures the defaults derive from: a 20 ms valve, 2 % of the time switching
    pneumatics = rig.pneumatics
    assert pneumatics.solenoid_switch_time_s == pytest.approx(0.02)
    allocator = ForceAllocator(rig, rule='feedforward', force_deadband_n=0.02,
                               measurement_deadband_m=2e-4)
    assert allocator.min_dwell_s == pytest.approx(0.02 / 0.02)
    assert rig.channels[0].effective_area_m2 == pytest.approx(AREA)
    assert pneumatics.pressure_regulator_min_pa == 1000.0       # ITV0030: 0.001 MPa


def test_force_rule_deadband_edges(rig) -> None:
    allocator = ForceAllocator(rig, rule='force', force_deadband_n=0.1,
                               measurement_deadband_m=2e-4, min_dwell_s=0.0)
    # exactly on the deadband: no line chosen yet, nothing commanded
    assert one(allocator, 0.1)[:3] == (0.0, 0.0, LINE_NONE)
    assert one(allocator, -0.1)[:3] == (0.0, 0.0, LINE_NONE)
    pressure, vacuum, line, _ = one(allocator, 0.1 + 1e-9)
    assert line == LINE_PRESSURE and pressure == pytest.approx((0.1 + 1e-9) / AREA)
    assert vacuum == 0.0
    # inside the band the line is held: a small pull on the pressure line is 0 Pa
    assert one(allocator, -0.05)[:3] == (0.0, 0.0, LINE_PRESSURE)
    pressure, _, line, _ = one(allocator, 0.05)
    assert line == LINE_PRESSURE and pressure == pytest.approx(0.05 / AREA)
    assert one(allocator, -0.1)[2] == LINE_PRESSURE
    pressure, vacuum, line, _ = one(allocator, -0.1 - 1e-9)
    assert line == LINE_VACUUM and pressure == 0.0 and vacuum == pytest.approx(-(0.1 + 1e-9) / AREA)
    # and on the vacuum line a small push is 0 Pa
    assert one(allocator, 0.05)[:3] == (0.0, 0.0, LINE_VACUUM)


def test_measurement_rule_around_six_mm(rig) -> None:
    band = 2e-4
    allocator = ForceAllocator(rig, rule='measurement', force_deadband_n=0.02,
                               measurement_deadband_m=band, min_dwell_s=0.0)
    # exactly at 6 mm with no line yet: the force decides, so a resting bellows can leave
    pressure, vacuum, line, _ = one(allocator, 1.0, NEUTRAL)
    assert line == LINE_PRESSURE and pressure == pytest.approx(1.0 / AREA) and vacuum == 0.0
    # below the band: vacuum line, whatever the force; a push there commands nothing
    assert one(allocator, 1.0, NEUTRAL - band - 1e-7)[:3] == (0.0, 0.0, LINE_VACUUM)
    _, vacuum, line, _ = one(allocator, -2.0, NEUTRAL - band - 1e-7)
    assert line == LINE_VACUUM and vacuum == pytest.approx(-2.0 / AREA)
    # exactly at the band edge and at 6 mm: held (hysteresis)
    assert one(allocator, -2.0, NEUTRAL - band)[2] == LINE_VACUUM
    assert one(allocator, 2.0, NEUTRAL)[2] == LINE_VACUUM
    assert one(allocator, 2.0, NEUTRAL + band)[2] == LINE_VACUUM
    pressure, _, line, _ = one(allocator, 2.0, NEUTRAL + band + 1e-7)
    assert line == LINE_PRESSURE and pressure == pytest.approx(2.0 / AREA)
    # a pull asked above 6 mm on the pressure line: vent the pressure, no vacuum
    assert one(allocator, -2.0, NEUTRAL + 0.001)[:3] == (0.0, 0.0, LINE_PRESSURE)


def test_feedforward_rule_follows_the_reference_force_not_the_noisy_total(rig) -> None:
    allocator = ForceAllocator(rig, rule='feedforward', force_deadband_n=0.02,
                               measurement_deadband_m=2e-4, min_dwell_s=0.0)
    push = rig.pneumatics.pressure_regulator_min_pa * AREA      # 0.079 N
    pull = rig.pneumatics.vacuum_regulator_min_pa * AREA        # -0.103 N
    # no line yet and a reference force inside the band: the force asked decides
    assert one(allocator, -1.0, feedforward=0.5 * push)[2] == LINE_VACUUM
    # a reference force the pressure regulator can produce: pressure, whatever the total asks
    pressure, vacuum, line, _ = one(allocator, -1.0, feedforward=push * (1 + 1e-9))
    assert (pressure, vacuum, line) == (0.0, 0.0, LINE_PRESSURE)
    pressure, _, line, _ = one(allocator, 2.0, feedforward=push * (1 + 1e-9))
    assert line == LINE_PRESSURE and pressure == pytest.approx(2.0 / AREA)
    # below what the vacuum regulator produces: held (the regulator would vent it)
    assert one(allocator, -3.0, feedforward=pull)[2] == LINE_PRESSURE
    assert one(allocator, -3.0, feedforward=0.0)[2] == LINE_PRESSURE
    _, vacuum, line, _ = one(allocator, -3.0, feedforward=pull * (1 + 1e-9))
    assert line == LINE_VACUUM and vacuum == pytest.approx(-3.0 / AREA)
    assert one(allocator, 3.0, feedforward=push)[:3] == (0.0, 0.0, LINE_VACUUM)


def test_feedforward_rule_needs_the_feedforward(rig) -> None:
    allocator = ForceAllocator(rig, rule='feedforward', force_deadband_n=0.02,
                               measurement_deadband_m=2e-4)
    channels = len(rig.channels)
    with pytest.raises(ValueError, match='feedforward_n'):
        allocator.allocate(0.0, np.ones(channels), np.full(channels, NEUTRAL),
                           np.ones(channels, bool))
    with pytest.raises(ValueError, match='feedforward_n must have one value per channel'):
        allocator.allocate(0.0, np.ones(channels), np.full(channels, NEUTRAL),
                           np.ones(channels, bool), feedforward_n=np.ones(channels - 1))


def _switch_times(lines: np.ndarray, times: np.ndarray) -> list[float]:
    return [float(times[k]) for k in range(1, len(lines)) if lines[k] != lines[k - 1]]


def test_the_dwell_caps_toggles_whatever_the_force_does(rig) -> None:
    """The force rule on a force that flips sign every tick (100 Hz for 10 s): the line may
    leave only after holding the rig's dwell; checked against the spec, switch by switch."""
    dwell = rig.pneumatics.solenoid_min_dwell_s
    allocator = ForceAllocator(rig, rule='force', force_deadband_n=0.02,
                               measurement_deadband_m=2e-4)
    rng = np.random.default_rng(7)
    times = np.arange(1000) * 0.01
    lines = []
    for t in times:
        force = rng.choice((-1.0, 1.0)) * rng.uniform(0.5, 3.0)
        lines.append(one(allocator, force, t=float(t))[2])
    lines = np.array(lines)
    assert lines[0] != LINE_NONE                # the first line is taken at once
    switches = _switch_times(lines, times)
    assert len(switches) >= 8                   # it does switch (the noise asks 500 times)
    gaps = np.diff([0.0, *switches])
    assert np.all(gaps >= dwell - 1e-9), gaps
    # and it switches as soon as the dwell allows: the first tick asking after the dwell
    assert np.all(gaps <= dwell + 0.01 * 20), gaps


def test_dropping_a_line_never_waits_and_a_clock_jump_ends_the_wait(rig) -> None:
    allocator = ForceAllocator(rig, rule='force', force_deadband_n=0.02,
                               measurement_deadband_m=2e-4)
    assert one(allocator, 1.0, t=10.0)[2] == LINE_PRESSURE
    assert one(allocator, -1.0, t=10.5)[2] == LINE_PRESSURE       # held 0.5 s of 1 s
    assert one(allocator, 1.0, valid=False, t=10.6)[:3] == (0.0, 0.0, LINE_NONE)
    assert one(allocator, -1.0, t=10.7)[2] == LINE_VACUUM         # from none: at once
    assert allocator.line_since_s[0] == 10.7
    assert one(allocator, 1.0, t=11.0)[2] == LINE_VACUUM
    # the clock jumps back (sim restarted): a wait measured across it means nothing
    assert one(allocator, 1.0, t=0.2)[2] == LINE_PRESSURE
    allocator.reset()
    assert allocator.line[0] == LINE_NONE and math.isnan(allocator.line_since_s[0])


def test_a_sawtooth_return_switches_at_once(rig) -> None:
    """The reference's force of the paper's sawtooth (ramp up ~19 s, fast return) with a
    noisy total: two switches a period, the return's within one tick of the reference asking."""
    allocator = ForceAllocator(rig, rule='feedforward', force_deadband_n=0.02,
                               measurement_deadband_m=2e-4)
    k_t, c_t, dt = 0.65, 1.0, 0.01
    times = np.arange(4000) * dt
    phase = (times % 20.0) / 20.0
    # 8 mm of ramp over 19 s, back in 1 s: the reference's force, k x + c v
    rising = phase < 0.95
    x = np.where(rising, -4.0 + 8.0 * phase / 0.95, 4.0 - 8.0 * (phase - 0.95) / 0.05)
    v = np.where(rising, 8.0 / (0.95 * 20.0), -8.0 / (0.05 * 20.0))
    feedforward = k_t * x + c_t * v
    rng = np.random.default_rng(3)
    lines = np.array([one(allocator, f + rng.normal(0.0, 2.0), t=float(t), feedforward=f)[2]
                      for t, f in zip(times, feedforward)])
    switches = _switch_times(lines, times)
    assert len(switches) == 2 * 2, switches
    returns = times[1:][np.diff(rising.astype(int)) == -1]
    for start in returns:
        assert any(0.0 <= s - start <= dt for s in switches), (start, switches)


def test_saturation_at_the_rig_limits(rig) -> None:
    allocator = ForceAllocator(rig, rule='force', force_deadband_n=0.0,
                               measurement_deadband_m=0.0)
    pmax, vmin = rig.limits.pressure_max_pa, rig.limits.vacuum_min_pa
    pressure, vacuum, _, out = one(allocator, pmax * AREA)             # exactly at the limit
    assert pressure == pytest.approx(pmax) and not out.saturated[0]
    pressure, _, _, out = one(allocator, 3.0 * pmax * AREA)
    assert pressure == pmax and out.saturated[0]
    assert out.applied_force_n[0] == pytest.approx(pmax * AREA)
    _, vacuum, _, out = one(allocator, 5.0 * vmin * AREA, t=2.0)
    assert vacuum == vmin and out.saturated[0]
    assert out.applied_force_n[0] == pytest.approx(vmin * AREA)


def test_invalid_channels_command_nothing_and_lose_their_line(rig) -> None:
    allocator = ForceAllocator(rig, rule='force', force_deadband_n=0.0,
                               measurement_deadband_m=0.0)
    channels = len(rig.channels)
    allocator.allocate(0.0, np.full(channels, 1.0), np.full(channels, NEUTRAL),
                       np.ones(channels, bool))
    valid = np.ones(channels, bool)
    valid[3] = False
    force = np.full(channels, 1.0)
    force[5] = np.nan                              # a NaN force is treated as invalid too
    out = allocator.allocate(0.01, force, np.full(channels, NEUTRAL), valid)
    for index in (3, 5):
        assert out.pressure_cmd_pa[index] == 0.0 and out.vacuum_cmd_pa[index] == 0.0
        assert out.line[index] == LINE_NONE and out.applied_force_n[index] == 0.0
    assert out.pressure_cmd_pa[0] > 0.0


def test_never_both_lines_and_no_negative_zero(rig) -> None:
    rng = np.random.default_rng(4)
    channels = len(rig.channels)
    for rule in ('feedforward', 'force', 'measurement'):
        allocator = ForceAllocator(rig, rule=rule, force_deadband_n=0.02,
                                   measurement_deadband_m=2e-4)
        for k in range(300):
            force = rng.normal(0.0, 3.0, channels)
            measured = rng.uniform(0.0, 0.018, channels)
            out = allocator.allocate(k * 0.1, force, measured, np.ones(channels, bool),
                                     feedforward_n=rng.normal(0.0, 1.0, channels))
            assert np.all((out.pressure_cmd_pa == 0.0) | (out.vacuum_cmd_pa == 0.0))
            assert np.all(out.pressure_cmd_pa >= 0.0) and np.all(out.vacuum_cmd_pa <= 0.0)
            assert not np.any(np.signbit(out.pressure_cmd_pa))


def test_bad_options_and_line_restore(rig) -> None:
    with pytest.raises(ValueError, match='switching rule'):
        ForceAllocator(rig, rule='sign', force_deadband_n=0.0, measurement_deadband_m=0.0)
    with pytest.raises(ValueError, match='min_dwell_s'):
        ForceAllocator(rig, rule='force', force_deadband_n=0.0, measurement_deadband_m=0.0,
                       min_dwell_s=math.nan)
    allocator = ForceAllocator(rig, rule='force', force_deadband_n=0.0,
                               measurement_deadband_m=0.0)
    with pytest.raises(ValueError, match='line state'):
        allocator.restore_lines(np.full(len(rig.channels), 2))
    allocator.restore_lines(np.full(len(rig.channels), LINE_VACUUM),
                            np.full(len(rig.channels), 5.0))
    assert one(allocator, 0.0, t=5.5)[2] == LINE_VACUUM
    assert one(allocator, 1.0, t=5.5)[2] == LINE_VACUUM          # held 0.5 s of the dwell
    assert one(allocator, 1.0, t=6.0)[2] == LINE_PRESSURE
