"""The simulated rig as a whole: pneumatics, sensor, faults, actuation rules, reproducibility."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gastro_actuation.safety_kernel import MODE_NAMES
from gastro_description.rig import load_rig
from gastro_sim.config import load_sim_config
from gastro_sim.faults import FaultError, Faults, parse_channel_list
from gastro_sim.simulator import CommandError, SimulationTimeError, Simulator

RIG = load_rig()
CONFIG = load_sim_config()
DT = CONFIG.step_s
NAMES = RIG.channel_names
C = len(NAMES)
TA2 = NAMES.index('ta2')   # a single-RiSPA channel
#: the rig with a pressure limit at the supply: enough to push a bellows to the interlock
STRONG_RIG = dataclasses.replace(RIG, limits=dataclasses.replace(
    RIG.limits, pressure_max_pa=CONFIG.pneumatics.pressure_supply_pa))


def zeros() -> np.ndarray:
    return np.zeros(C)


def run(sim: Simulator, pressure: np.ndarray, vacuum: np.ndarray, seconds: float) -> None:
    for _ in range(int(round(seconds / DT))):
        sim.command(sim.t_s, pressure, vacuum)
        sim.advance(sim.t_s, DT)


def chamber(sim: Simulator) -> np.ndarray:
    return sim.true_state().chamber_pressure_pa


def test_same_seed_same_run_bit_for_bit_other_seed_differs() -> None:
    def trace(seed: int) -> np.ndarray:
        sim = Simulator(RIG, CONFIG.with_seed(seed))
        rows = []
        for k in range(200):
            pressure = np.full(C, 4e4 * (1 + np.sin(0.05 * k)))
            sim.command(sim.t_s, pressure, zeros())
            sim.advance(sim.t_s, DT)
            rows.append(np.concatenate([sim.measure().position_m, sim.state_vector]))
        return np.array(rows)
    first, again, other = trace(5), trace(5), trace(6)
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)


def test_pressure_response_matches_an_independent_model_of_the_pneumatics() -> None:
    """ta2 (one RiSPA): dead time, regulator lag, solenoid delay, chamber fill (solve_ivp)."""
    sim = Simulator(RIG, CONFIG)
    pneu = CONFIG.pneumatics
    command = 6e4
    pressure = zeros()
    pressure[TA2] = command
    samples = []
    for _ in range(40):
        sim.command(sim.t_s, pressure, zeros())
        sim.advance(sim.t_s, DT)
        samples.append((sim.t_s, chamber(sim)[TA2]))
    setpoint = round(command / pneu.command_resolution_pa) * pneu.command_resolution_pa
    dead, switch = pneu.regulator_dead_time_s, RIG.pneumatics.solenoid_switch_time_s
    tau_r, tau_f = pneu.regulator_time_constant_s, pneu.fill_time_constant_s

    def model(t, y):
        regulator, chamber_pa = y
        # The safety core's switching order: the regulator is set once the solenoid switched.
        target = setpoint if t >= switch + dead else 0.0
        line = regulator if t >= switch else 0.0       # the vacuum line (at 0) until it switches
        return [(target - regulator) / tau_r, (line - chamber_pa) / tau_f]
    times = [t for t, _ in samples]
    reference = solve_ivp(model, (0.0, times[-1]), [0.0, 0.0], t_eval=times, rtol=1e-10,
                          atol=1e-6, max_step=1e-3).y[1]
    simulated = np.array([p for _, p in samples])
    assert np.all(simulated[:3] == 0.0)               # nothing before the solenoid switched
    assert np.max(np.abs(simulated - reference)) < 0.01 * setpoint


def test_regulator_vents_below_its_range_and_saturates_at_the_limits() -> None:
    sim = Simulator(RIG, CONFIG)
    pressure = zeros()
    pressure[0] = 500.0                               # below the ITV0030's 1 kPa: vents
    pressure[1] = 4e5                                 # above the rig's 150 kPa limit
    vacuum = zeros()
    vacuum[TA2] = -1e3                                # ITV0090 cannot regulate -1 kPa: vents
    vacuum[TA2 + 1] = -9.5e4                          # beyond the rig's -80 kPa limit
    run(sim, pressure, vacuum, 0.05)                  # the solenoids have switched
    report = sim.command(sim.t_s, pressure, vacuum)
    assert report.pressure_setpoint_pa[0] == 0.0
    assert report.pressure_setpoint_pa[1] == pytest.approx(RIG.limits.pressure_max_pa, abs=200)
    assert report.vacuum_setpoint_pa[TA2] == 0.0
    assert report.vacuum_setpoint_pa[TA2 + 1] == pytest.approx(RIG.limits.vacuum_min_pa, abs=200)
    assert list(report.clamped) == [False, True, False, False, False, False, True]
    run(sim, pressure, vacuum, 1.0)
    assert chamber(sim)[0] == pytest.approx(0.0, abs=1.0)
    assert chamber(sim)[1] == pytest.approx(RIG.limits.pressure_max_pa, rel=0.01)
    assert chamber(sim)[TA2 + 1] == pytest.approx(RIG.limits.vacuum_min_pa, rel=0.01)


def test_zero_commands_vent_the_chambers() -> None:
    sim = Simulator(RIG, CONFIG)
    run(sim, np.full(C, 5e4), zeros(), 0.5)
    assert np.all(chamber(sim) > 4e4)
    run(sim, zeros(), zeros(), 1.0)
    assert np.all(np.abs(chamber(sim)) < 100.0)


def test_bad_commands_are_refused_by_the_safety_core_and_the_previous_ones_stay() -> None:
    """NaN, inf, wrong sign, both lines at once: refused with the reason, as on the rig (the
    actuation node's safety core), and the previous stamp's commands go on."""
    sim = Simulator(RIG, CONFIG)
    good = np.full(C, 3e4)
    run(sim, good, zeros(), 0.1)
    before = sim.safety.output_arrays()[0].copy()
    assert np.all(before > 0.0)
    bad = [(np.full(C, np.nan), zeros(), 'not finite'),
           (np.full(C, np.inf), zeros(), 'not finite'),
           (np.full(C, -1.0), zeros(), 'negative'),
           (zeros(), np.full(C, 5.0), 'positive'),
           (np.full(C, 1e4), np.full(C, -1e4), 'contradictory')]
    refusals = 0
    for pressure, vacuum, problem in bad:
        report = sim.command(sim.t_s, pressure, vacuum)
        refusals += C
        assert report.refused.all(), problem
        assert all(problem in reason for reason in report.refusal_reasons), \
            (problem, report.refusal_reasons)
        assert np.array_equal(sim.safety.output_arrays()[0], before)      # the last good stamp
        assert np.all(sim.safety.counts('refusals') == refusals // C)
        sim.advance(sim.t_s, DT)
    report = sim.command(sim.t_s, np.full(C, 2e4), zeros())               # a good one again
    assert not report.refused.any() and report.refusal_reasons == ('',) * C


def test_wrong_shapes_and_times_raise_and_lose_nothing() -> None:
    sim = Simulator(RIG, CONFIG)
    before = sim.state_vector
    with pytest.raises(CommandError, match='must have 7 entries'):
        sim.command(sim.t_s, np.zeros(3), zeros())
    with pytest.raises(SimulationTimeError, match='simulator is at t=0.0'):
        sim.command(1.0, zeros(), zeros())
    with pytest.raises(SimulationTimeError, match='dt > 0'):
        sim.advance(sim.t_s, 0.0)
    assert np.array_equal(sim.state_vector, before)
    sim.command(sim.t_s, np.full(C, 3e4), zeros())   # still works
    sim.advance(sim.t_s, DT)


def test_the_watchdog_vents_a_simulated_rig_whose_commands_stop() -> None:
    """The rig's watchdog in simulation: no command for command_timeout_s -> regulators 0."""
    sim = Simulator(RIG, CONFIG)
    run(sim, np.full(C, 5e4), zeros(), 0.5)
    t_last = sim.t_s - DT
    modes = []
    while sim.t_s < t_last + 2.0 * RIG.limits.command_timeout_s:
        sim.advance(sim.t_s, DT)                      # no command: the core ticks by itself
        modes.append((sim.t_s, sim.safety.modes[0].copy()))
    tripped = [t for t, mode in modes if (mode == MODE_NAMES.index('watchdog')).all()]
    assert tripped and tripped[0] - t_last == pytest.approx(
        RIG.limits.command_timeout_s + DT, abs=DT + 1e-9)
    run(sim, zeros(), zeros(), 0.0)
    for _ in range(200):
        sim.advance(sim.t_s, DT)
    assert np.all(np.abs(chamber(sim)) < 100.0)      # vented
    assert np.all(sim.safety.counts('watchdog_trips') == 1)


def test_the_interlock_holds_inside_its_hysteresis_in_simulation() -> None:
    """The rig's interlock (released only below limit - hysteresis), on what actuation sees."""
    sim = Simulator(STRONG_RIG, CONFIG)
    limit = RIG.limits.displacement_interlock_m
    release = limit - sim.safety.config.interlock_hysteresis_m
    seen_band = False
    for _ in range(int(8.0 / DT)):
        report = sim.command(sim.t_s, np.full(C, 3e5), zeros())
        measured = sim.measure().position_m.astype(np.float32).astype(float)
        assert np.all(report.interlocked[measured > limit])
        assert not np.any(report.interlocked[measured < release])
        band = (measured >= release) & (measured <= limit)
        # inside the band the interlock keeps what it was: pressure still cut after a trip
        seen_band |= bool(np.any(report.interlocked & band))
        assert np.all(report.pressure_setpoint_pa[report.interlocked] == 0.0)
        sim.advance(sim.t_s, DT)
    assert seen_band
    assert np.all(sim.safety.counts('interlock_trips') >= 3)     # tripped, released, again


def test_sensor_through_a_true_curve_that_differs_from_the_calibration() -> None:
    sim = Simulator(RIG, CONFIG)
    run(sim, np.array([0, 2e4, 4e4, 6e4, 8e4, 1e5, 1.2e5]), zeros(), 6.0)
    errors, counts = [], []
    for _ in range(200):
        run(sim, np.array([0, 2e4, 4e4, 6e4, 8e4, 1e5, 1.2e5]), zeros(), DT)
        measurement = sim.measure()
        errors.append(measurement.position_m - sim.true_state().sensed_position_m)
        counts.append(measurement.counts)
    errors = np.array(errors)
    counts = np.array(counts)
    assert np.array_equal(counts, np.rint(counts))            # integer counts
    bias = errors.mean(axis=0)
    # A realistic calibration error: present, systematic, below a third of a millimetre.
    assert np.all(np.abs(bias) < 3e-4)
    assert np.max(np.abs(bias)) > 2e-5
    assert np.ptp(bias) > 1e-5                                # it depends on the position
    # The noise left after the sensors' low-pass is a few micrometres.
    assert np.all(errors.std(axis=0) < 2e-5)
    assert np.all(errors.std(axis=0) > 1e-7)


def test_sensor_converts_every_sample_period_in_turn() -> None:
    sim = Simulator(RIG, CONFIG)
    times = []
    for _ in range(100):
        sim.advance(sim.t_s, DT)
        times.append(sim.measure().sample_time_s)
    times = np.array(times)
    period = CONFIG.sensor.sample_period_s
    for j in range(C):
        conversions = np.unique(times[:, j])[1:]   # after the reading taken at start
        # A 4.85 ms sensor read every 5 ms step: now and then two conversions fall into one
        # step and only the newer one is seen.
        periods = np.diff(conversions) / period
        assert np.allclose(periods, np.round(periods)) and set(np.round(periods)) <= {1.0, 2.0}
        assert np.all(times[:, j] <= np.arange(1, 101) * DT + 1e-12)   # never from the future
    assert len(set(np.round(times[-1] % period, 9))) == C                # channels staggered


def test_dropout_stuck_and_noise_burst_faults() -> None:
    sim = Simulator(RIG, CONFIG)
    run(sim, np.full(C, 3e4), zeros(), 1.0)
    sim.set_faults(Faults(dropout=frozenset({'pa1'}), stuck=frozenset({'pa2'}),
                          noise_burst=frozenset({'ma1'}), noise_burst_counts=800.0))
    stuck_counts = sim.measure().counts[1]
    positions, truths = [], []
    for _ in range(200):
        run(sim, np.full(C, 6e4), zeros(), DT)
        measurement = sim.measure()
        positions.append(measurement.position_m)
        truths.append(sim.true_state().sensed_position_m)
        assert not measurement.available[0] and np.isnan(measurement.position_m[0])
        assert measurement.counts[1] == stuck_counts
    positions, truths = np.array(positions), np.array(truths)
    assert np.ptp(truths[:, 1]) > 1e-3                    # the bellows moved ...
    assert np.ptp(positions[50:, 1]) < 1e-6               # ... its stuck sensor did not
    noisy = np.std(np.diff(positions[:, 2]))
    quiet = np.std(np.diff(positions[:, 3]))
    assert noisy > 5 * quiet
    sim.set_faults(Faults())
    run(sim, np.full(C, 6e4), zeros(), 0.2)
    assert sim.measure().available.all()


def test_regulator_failures() -> None:
    failing = frozenset({'ma1'})
    j = NAMES.index('ma1')
    for mode, expected in (('stuck', 5e4), ('vent', 0.0), ('supply', None)):
        sim = Simulator(RIG, CONFIG)
        run(sim, np.full(C, 5e4), zeros(), 1.0)
        sim.set_faults(Faults(regulator_failure=failing, regulator_failure_mode=mode))
        run(sim, np.full(C, 2e4), zeros(), 1.0)
        assert chamber(sim)[j + 1] == pytest.approx(2e4, rel=0.01)      # the others obey
        if mode != 'supply':
            assert chamber(sim)[j] == pytest.approx(expected, rel=0.01, abs=50.0), mode
            continue
        # A regulator at its supply pushes the bellows beyond what 20 kPa can: the rig's
        # safety core (its motion check) vents the channel to the safe line and latches it.
        # The failed vacuum regulator is at its supply too: the bellows is pulled back in.
        assert sim.motion_check.latched[0, j] and sim.motion_check.latched.sum() == 1
        assert not sim.true_state().line_is_pressure[j]
        assert chamber(sim)[j] == pytest.approx(CONFIG.pneumatics.vacuum_supply_pa, rel=0.01)
        assert sim.true_state().position_m.max() < RIG.limits.displacement_interlock_m


def test_leak_lowers_the_chamber_pressure_as_a_divider() -> None:
    sim = Simulator(RIG, CONFIG, faults=Faults(leak=frozenset({'ta2'}), leak_time_constant_s=0.1))
    run(sim, np.full(C, 5e4), zeros(), 1.5)
    setpoint = round(5e4 / CONFIG.pneumatics.command_resolution_pa) * \
        CONFIG.pneumatics.command_resolution_pa
    fill_rate = 1.0 / CONFIG.pneumatics.fill_time_constant_s
    expected = setpoint * fill_rate / (fill_rate + 1.0 / 0.1)
    assert chamber(sim)[TA2] == pytest.approx(expected, rel=1e-3)
    assert chamber(sim)[TA2 - 1] == pytest.approx(setpoint, rel=1e-3)


def test_interlock_cuts_pressure_above_the_limit() -> None:
    sim = Simulator(STRONG_RIG, CONFIG)
    run(sim, np.full(C, 3e5), zeros(), 8.0)
    # Nothing pushes past the interlock by much: each time it is crossed the pressure is cut
    # (on the published, low-passed displacement the actuation node sees: it lags a little).
    assert sim.true_state().sensed_position_m.max() < RIG.limits.displacement_interlock_m + 1e-3


def test_fault_validation() -> None:
    with pytest.raises(FaultError, match='dropout: unknown channel'):
        Faults(dropout=frozenset({'xx'})).validate(NAMES)
    with pytest.raises(FaultError, match='regulator_failure_mode'):
        Faults(regulator_failure_mode='explode').validate(NAMES)
    with pytest.raises(FaultError, match='leak_time_constant_s'):
        Faults(leak_time_constant_s=0.0).validate(NAMES)
    assert parse_channel_list(' ta1, ,ta2 ') == {'ta1', 'ta2'}
    sim = Simulator(RIG, CONFIG)
    with pytest.raises(FaultError):
        sim.set_faults(Faults(stuck=frozenset({'nope'})))
    assert not sim.faults.active


def test_food_needs_more_pressure_for_the_same_stroke() -> None:
    def stroke(volume_ml: float) -> float:
        config = CONFIG.with_food(volume_ml * 1e-6)
        sim = Simulator(RIG, config)
        run(sim, np.full(C, 6e4), zeros(), 4.0)
        return float(np.mean(sim.true_state().sensed_position_m - RIG.course.neutral_m))
    strokes = [stroke(v) for v in (0.0, 40.0, 80.0)]
    assert strokes[0] > strokes[1] > strokes[2]
