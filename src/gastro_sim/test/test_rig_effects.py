"""The rig-like effects (gastro_sim.rig_effects, the plant's orifice / closure / rest terms),
each against an independent computation, and the rig_like plant as a whole.

* orifice flow against ISO 6358's formula written out here (mass flow, then the isothermal
  chamber's pressure rate with R, T and the ANR density);
* the plant's Jacobian with every new term against finite differences, the structured step
  against the dense one and its engines bit-equal, both against scipy's Radau;
* ITV hysteresis (the loop's width), the RC lag (the exponential), the linearity bow (bounded,
  0 at the ends), the loop delay (measured from a step), the switch transient (volume mixing),
  sensor drift (the reading's slope), Mullins softening, the closure load (TA's heavier), the
  rest fluctuation (its standard deviation);
* a rig_like 60 s run: every bellows crosses neutral and Fig. 5c's rule opens both lines in
  every channel (on the nominal plant it latches); a member of a rig_like ensemble equals its
  run alone.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_sim import fast_plant
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import PLANTS, SimConfigError, load_sim_config, parse_sim_config
from gastro_sim.ensemble import SimulatorEnsemble
from gastro_sim.ensemble_batch import run_ensemble
from gastro_sim.fast_plant import PlantArrays
from gastro_sim.plant import (
    PlantInputs,
    TruthPlant,
    build_plant_parameters,
    orifice_flow,
    rosenbrock2_step,
)
from gastro_sim.rig_effects import CommandPath, SlowMechanics, switch_transient

RIG = load_rig()
NOMINAL = load_sim_config()
RIG_LIKE = load_sim_config(plant='rig_like')
C = len(RIG.channels)


def only(**effects) -> object:
    """The nominal plant with just these effects on."""
    return replace(NOMINAL, effects=replace(NOMINAL.effects, **effects))


def rig_like_plant(seed: int = 3, food_ml: float = 0.0) -> TruthPlant:
    config = RIG_LIKE.with_food(food_ml * 1e-6)
    return TruthPlant(build_plant_parameters(RIG, config, np.random.default_rng(seed)))


# -- configuration ---------------------------------------------------------------------------

def test_nominal_has_every_effect_off_and_rig_like_has_them_on() -> None:
    assert PLANTS == ('nominal', 'rig_like')
    assert not NOMINAL.effects.active and NOMINAL.plant == 'nominal'
    assert RIG_LIKE.effects.active and RIG_LIKE.plant == 'rig_like'
    assert RIG_LIKE.mismatch == NOMINAL.mismatch          # the overlay sets effects only
    with pytest.raises(SimConfigError, match='unknown plant'):
        load_sim_config(plant='hardware')


def test_a_wrong_effect_key_or_value_is_named() -> None:
    document = {'sim': {'seed': 1, 'step_s': 0.005, 'substeps': 1,
                        **{name: vars(getattr(NOMINAL, name))
                           for name in ('mismatch', 'mechanics', 'pneumatics', 'sensor',
                                        'food')}}}
    document['sim']['effects'] = {'itv_hysteresys_pa': 1.0}
    with pytest.raises(SimConfigError, match="effects.itv_hysteresys_pa.*itv_hysteresis_pa"):
        parse_sim_config(document)
    document['sim']['effects'] = {'loop_delay_s': -0.1}
    with pytest.raises(SimConfigError, match='effects.loop_delay_s'):
        parse_sim_config(document)
    del document['sim']['effects']                      # absent: the nominal plant
    assert not parse_sim_config(document).effects.active


# -- orifice flow ----------------------------------------------------------------------------

def iso_6358_pressure_rate(p_line_abs: float, p_chamber_abs: float, conductance: float,
                           b: float, volume: float) -> float:
    """ISO 6358: q_m = C rho_0 p_1 sqrt(T_0 / T_1) phi(p_2 / p_1); isothermal chamber
    dp/dt = R T q_m / V (flow from the higher pressure to the lower)."""
    rho_0, r_air, temperature = 1.185, 287.05, 293.15      # ANR: 100 kPa, 20 C, 65 % RH
    p1, p2 = max(p_line_abs, p_chamber_abs), min(p_line_abs, p_chamber_abs)
    ratio = p2 / p1
    phi = 1.0 if ratio <= b else math.sqrt(1.0 - ((ratio - b) / (1.0 - b)) ** 2)
    q_m = conductance * rho_0 * p1 * phi
    rate = r_air * temperature * q_m / volume
    return rate if p_line_abs >= p_chamber_abs else -rate


@pytest.mark.parametrize('line_pa, chamber_pa', [
    (3.0e5, 0.0),          # choked filling
    (5.0e4, 1.0e4),        # subsonic filling
    (-8.0e4, 0.0),         # choked evacuation
    (-2.0e4, 1.5e4),       # subsonic evacuation
])
def test_orifice_flow_is_iso_6358(line_pa: float, chamber_pa: float) -> None:
    conductance, b, volume = 4.0e-10, 0.3, 5.0e-6
    gain = 1.0e5 * conductance / volume
    rate, _, _ = orifice_flow(np.array([line_pa]), np.array([chamber_pa]), gain, b)
    expected = iso_6358_pressure_rate(line_pa + 101325.0, chamber_pa + 101325.0,
                                      conductance, b, volume)
    # R T rho_0 = 99.7 kPa against the ANR 100 kPa of the gain: 0.3 %
    assert rate[0] == pytest.approx(expected, rel=5e-3)


def test_the_plant_fills_a_chamber_through_its_orifice() -> None:
    plant = rig_like_plant()
    params = plant.params
    lay = plant.layout
    y = plant.rest_state()
    y[lay.block('p_pressure')] = 2.0e5
    u = PlantInputs(np.full(C, 2.0e5), np.zeros(C), np.zeros(C), np.zeros(C),
                    np.ones(C, dtype=bool), np.zeros(C))
    dy = plant.rhs(y, u)[lay.block('p_chamber')]
    pairs = np.array([len(ch.rispas) for ch in RIG.channels])
    effects = RIG_LIKE.effects
    for j in range(C):
        expected = iso_6358_pressure_rate(
            3.01325e5, 101325.0, effects.orifice_conductance_m3_per_s_pa,
            effects.orifice_critical_ratio, effects.chamber_volume_m3 * pairs[j])
        assert dy[j] == pytest.approx(expected, rel=5e-3)
    assert params.orifice


# -- the ODE with every new term -------------------------------------------------------------

def effect_state(plant: TruthPlant, rng: np.random.Generator) -> tuple[np.ndarray, PlantInputs]:
    lay = plant.layout
    y = plant.rest_state()
    y[lay.block('x')] += rng.uniform(-3e-3, 11e-3, lay.rispas)     # TA past its closure gap
    y[lay.block('x')][8:] = 6e-3 + rng.uniform(9.0e-3, 11e-3, 4)
    y[lay.block('v')] = rng.normal(0.0, 1e-3, lay.rispas)
    y[lay.block('s')] += rng.normal(0.0, 1e-3, lay.rispas)
    y[lay.block('h')] = rng.normal(0.0, 0.03, lay.rispas)
    # chamber against its line: choked, subsonic, laminar (within 0.1 %), both directions
    line = np.array([2.0e5, 5.0e4, 3.0e4, -6.0e4, -2.0e4, 1.0e3, -5.0e4])
    chamber = np.array([1.0e4, 2.0e4, 3.0e4 - 40.0, 1.0e4, 1.0e4, 1.0e3 + 30.0, 4.0e4])
    pressure_line = line >= 0.0
    y[lay.block('p_pressure')] = np.where(pressure_line, line, 1.5e4)
    y[lay.block('p_vacuum')] = np.where(pressure_line, -1e4, line)
    y[lay.block('p_chamber')] = chamber
    u = PlantInputs(rng.uniform(0, 1e5, C), rng.uniform(-5e4, 0, C), np.full(C, 20.0),
                    np.full(C, 20.0), pressure_line, np.where(rng.random(C) < 0.3, 0.5, 0.0))
    return y, u


def test_jacobian_with_every_effect_matches_finite_differences() -> None:
    plant = rig_like_plant(food_ml=60.0)
    assert np.any(plant.params.rest_force_n != 0.0)
    y, u = effect_state(plant, np.random.default_rng(4))
    d = y[plant.layout.block('x')] - plant.params.neutral_m
    assert np.any(d > plant.params.closure_gap_m)              # the closure contact is on
    analytic = plant.jacobian(y, u)
    numeric = np.zeros_like(analytic)
    for k in range(len(y)):
        step = 1e-7 * max(abs(y[k]), 1e-3)
        e = np.zeros(len(y))
        e[k] = step
        numeric[:, k] = (plant.rhs(y + e, u) - plant.rhs(y - e, u)) / (2 * step)
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-12
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-5
    # the chamber rows are the orifice's, not the linear fill's
    pcs = plant.layout.block('p_chamber')
    linear = plant.linear_jacobian(u)
    assert not np.allclose(analytic[pcs, pcs], linear[pcs, pcs])


def stacked(u: PlantInputs) -> np.ndarray:
    return np.ascontiguousarray(np.stack([
        u.pressure_setpoint_pa, u.vacuum_setpoint_pa, u.pressure_rate_per_s,
        u.vacuum_rate_per_s, u.line_is_pressure.astype(float), u.leak_rate_per_s])[:, None, :])


def test_structured_step_with_effects_is_the_dense_step() -> None:
    rng = np.random.default_rng(8)
    for seed in (1, 2):
        plant = rig_like_plant(seed, food_ml=40.0)
        arrays = PlantArrays.stack([plant.params])
        for _ in range(4):
            y, u = effect_state(plant, rng)
            dense = rosenbrock2_step(plant, y, u, 0.005)
            results = [fast_plant.ros2_step_members(y[None, :].copy(), 0.005, arrays,
                                                    stacked(u))]
            for block in ('x', 'v', 's', 'h', 'p_pressure', 'p_vacuum', 'p_chamber'):
                rows = plant.layout.block(block)
                scale = np.abs(dense[rows] - y[rows]).max() + 1e-300
                assert np.abs(results[0][0, rows] - dense[rows]).max() <= 1e-12 * scale, block


def test_rosenbrock_with_effects_matches_radau() -> None:
    plant = rig_like_plant(food_ml=80.0)
    lay = plant.layout
    x = lay.block('x')

    def u_of(p, v, line) -> PlantInputs:
        return PlantInputs(np.full(C, p), np.full(C, v), np.full(C, 20.0), np.full(C, 20.0),
                           np.full(C, line), np.zeros(C))
    # choked filling into TA's closure contact, choked evacuation, subsonic filling
    plan = [(u_of(2.5e5, 0.0, True), 1.5), (u_of(0.0, -7e4, False), 1.0),
            (u_of(6e4, 0.0, True), 1.0)]
    ends = []
    y_ref = plant.rest_state()
    for u, duration in plan:
        solution = solve_ivp(lambda t, s: plant.rhs(s, u), (0.0, duration), y_ref,
                             method='Radau', rtol=1e-8, atol=1e-11,
                             jac=lambda t, s: plant.jacobian(s, u))
        assert solution.success
        y_ref = solution.y[:, -1]
        ends.append(y_ref[x].copy())
    arrays = PlantArrays.stack([plant.params])
    errors = {}
    for name, h in (('dense', 0.005), ('structured', 0.005), ('dense', 0.0025)):
        y = plant.rest_state()[None, :].copy() if name == 'structured' else plant.rest_state()
        worst = 0.0
        for (u, duration), end in zip(plan, ends):
            for _ in range(int(round(duration / h))):
                y = (fast_plant.ros2_step_members(y, h, arrays, stacked(u)) if name ==
                     'structured' else rosenbrock2_step(plant, y, u, h))
            worst = max(worst, np.abs(np.atleast_2d(y)[0, x] - end).max())
        errors[(name, h)] = worst
    gap = plant.params.closure_gap_m[8:].min() + plant.params.neutral_m
    assert max(end[8:].max() for end in ends) > gap       # TA went into its closure contact
    # as the nominal plant through its stops (< 10 um there): here < 25 um at 5 ms, order 2
    assert errors[('dense', 0.005)] < 25e-6 and errors[('structured', 0.005)] < 25e-6, errors
    assert errors[('dense', 0.005)] / errors[('dense', 0.0025)] > 3.0, errors


# -- the signal-path stages ------------------------------------------------------------------

def test_itv_hysteresis_loop_has_the_configured_width() -> None:
    width = 2500.0
    path = CommandPath([only(itv_hysteresis_pa=width)], [np.random.default_rng(0)], C, 0.005,
                       pwm_frequency_hz=1000.0)
    up = np.linspace(0.0, 1e5, 201)
    rising = [path.update(np.full((1, C), p), np.zeros((1, C)))[0][0, 0] for p in up]
    falling = [path.update(np.full((1, C), p), np.zeros((1, C)))[0][0, 0] for p in up[::-1]]
    at_half_up = rising[100]
    at_half_down = falling[100]
    assert at_half_down - at_half_up == pytest.approx(width, rel=1e-9)
    # the vacuum regulator's play is the same fraction of its own 100 kPa full scale
    vac = [path.update(np.zeros((1, C)), np.full((1, C), -p))[1][0, 0] for p in up]
    back = [path.update(np.zeros((1, C)), np.full((1, C), -p))[1][0, 0] for p in up[::-1]]
    assert back[100] - vac[100] == pytest.approx(-width / 5.0, rel=1e-9)


def test_pwm_rc_filter_lags_as_an_exponential() -> None:
    tau, step = 0.01, 0.005
    path = CommandPath([only(pwm_filter_time_constant_s=tau)], [np.random.default_rng(0)], C,
                       step, pwm_frequency_hz=1000.0)
    outputs = [path.update(np.full((1, C), 5e4), np.zeros((1, C)))[0][0, 0] for _ in range(6)]
    expected = 5e4 * (1.0 - np.exp(-step * np.arange(1, 7) / tau))
    assert np.allclose(outputs, expected, rtol=1e-12)


def test_pwm_ripple_has_the_rc_formula_amplitude_after_the_itv() -> None:
    tau, step, f_pwm = 0.01, 0.005, 1000.0
    config = only(pwm_filter_time_constant_s=tau, pwm_ripple_scale=1.0)
    path = CommandPath([config], [np.random.default_rng(0)], C, step, pwm_frequency_hz=1000.0)
    outputs = np.array([path.update(np.full((1, C), 2.5e5), np.zeros((1, C)))[0][0, 0]
                        for _ in range(400)])
    ripple = 0.5 * np.ptp(outputs[-10:])
    # peak ripple of RC-filtered PWM: FS D (1 - D) / (2 f RC), times the ITV's lag
    # |H(f_pwm)| / |H(f_nyquist)| (it is injected at the step's Nyquist frequency)
    tau_itv = config.pneumatics.regulator_time_constant_s
    h = lambda f: 1.0 / math.sqrt(1.0 + (2 * math.pi * f * tau_itv) ** 2)  # noqa: E731
    expected = 5e5 * 0.5 * 0.5 / (2 * f_pwm * tau) * h(f_pwm) / h(100.0)
    assert ripple == pytest.approx(expected, rel=1e-6)


def test_itv_linearity_error_is_a_bounded_bow() -> None:
    amplitude = 5000.0
    path = CommandPath([only(itv_linearity_pa=amplitude)], [np.random.default_rng(3)], C,
                       0.005, pwm_frequency_hz=1000.0)
    for p in (2e4, 1e5, 2.5e5):
        out = path.update(np.full((1, C), p), np.zeros((1, C)))[0][0]
        bound = amplitude * 4 * (p / 5e5) * (1 - p / 5e5)
        assert np.all(np.abs(out - p) <= bound + 1e-9)
        assert np.abs(out - p).max() > 0.1 * bound          # seeded per channel, not zero
    assert np.all(path.update(np.zeros((1, C)), np.zeros((1, C)))[0] == 0.0)


def first_regulator_motion_s(config, steps: int = 20) -> float:
    ensemble = SimulatorEnsemble(RIG, [config])
    for _ in range(steps):
        t = ensemble.t_s
        ensemble.command(t, np.full((1, C), 5e4), np.zeros((1, C)))
        ensemble.advance(t, config.step_s)
        if ensemble.true_state().pressure_regulator_pa[0, 0] > 1.0:
            return ensemble.t_s
    raise AssertionError('the regulator never moved')


def test_loop_delay_is_measured_from_a_step() -> None:
    nominal = first_regulator_motion_s(NOMINAL)
    delayed = first_regulator_motion_s(only(loop_delay_s=0.01))
    assert delayed - nominal == pytest.approx(0.01, abs=1e-9)
    with pytest.raises(ValueError, match='effects.loop_delay_s'):
        SimulatorEnsemble(RIG, [NOMINAL, only(loop_delay_s=0.01)])


def test_switch_transient_mixes_the_dead_volume_in() -> None:
    chamber = np.array([[2.0e4, 2.0e4]])
    line = np.array([[-6.0e4, -6.0e4]])
    out = switch_transient(chamber, line, np.array([[0.1]]), np.array([[True, False]]))
    # isothermal: p V + p_line f V = p' (1 + f) V (gauge, the atmosphere cancels)
    assert out[0, 0] == pytest.approx((2.0e4 - 0.1 * 6.0e4) / 1.1, rel=1e-12)
    assert out[0, 1] == 2.0e4
    # in the ensemble: a switch to the vacuum line makes the chamber jump at the switch
    config = only(switch_transient_fraction=0.2)
    ensemble = SimulatorEnsemble(RIG, [config])
    zeros = np.zeros((1, C))
    for _ in range(100):                                  # pressurise on the pressure line
        ensemble.command(ensemble.t_s, np.full((1, C), 4e4), zeros)
        ensemble.advance(ensemble.t_s, 0.005)
    jumps = []
    for _ in range(20):                                   # then ask for vacuum
        before = ensemble.true_state().chamber_pressure_pa[0, 0]
        ensemble.command(ensemble.t_s, zeros, np.full((1, C), -6e4))
        ensemble.advance(ensemble.t_s, 0.005)
        jumps.append(before - ensemble.true_state().chamber_pressure_pa[0, 0])
    assert max(jumps) > 5e3


def test_sensor_drift_moves_the_reading_at_its_rate() -> None:
    drift = 2e-6
    readings = {}
    for name, config in (('nominal', NOMINAL), ('drift', only(sensor_drift_m_per_s=drift))):
        ensemble = SimulatorEnsemble(RIG, [config])
        zeros = np.zeros((1, C))
        for _ in range(2000):
            ensemble.command(ensemble.t_s, zeros, zeros)
            ensemble.advance(ensemble.t_s, 0.005)
        readings[name] = ensemble.measure().position_m[0]
    # same seed and noise: the difference is the drift (through the calibration's slope ~1)
    assert np.allclose(readings['drift'] - readings['nominal'], drift * 10.0, rtol=0.1)


def test_mullins_softening_follows_the_travel() -> None:
    config = only(mullins_softening=0.2, mullins_travel_m=0.05)
    k0 = np.full((1, 12), 650.0)
    slow = SlowMechanics([config], [np.random.default_rng(0)], k0, np.zeros((1, 12)))
    x = 6e-3 + 4e-3 * np.sin(np.linspace(0, 20 * np.pi, 2001))
    for a, b in zip(x[:-1], x[1:]):
        slow.after_step(np.full((1, 12), a), np.full((1, 12), b))
    travel = np.abs(np.diff(x)).sum()                    # 10 cycles of 16 mm: 0.16 m
    assert slow.travel_m[0, 0] == pytest.approx(travel, rel=1e-12)
    assert slow.stiffness()[0, 0] == pytest.approx(650.0 * (1 - 0.2 * (1 - math.exp(-travel
                                                                                  / 0.05))))


def test_rest_fluctuation_has_its_standard_deviation() -> None:
    config = only(rest_fluctuation_force_n=0.5, rest_fluctuation_time_s=0.2)
    slow = SlowMechanics([config], [np.random.default_rng(1)], np.full((1, 12), 650.0),
                         np.zeros((1, 12)))
    rows = np.zeros((13, 1, 12))
    samples = []
    for _ in range(20000):
        slow.before_step(rows, (1, 11), 0.005)
        samples.append(rows[11, 0].copy())
    samples = np.array(samples)
    assert samples.std() == pytest.approx(0.5, rel=0.1)
    lag = round(0.2 / 0.005)                             # correlation exp(-1) at one tau
    corr = np.mean([np.corrcoef(samples[:-lag, i], samples[lag:, i])[0, 1] for i in range(12)])
    assert corr == pytest.approx(math.exp(-1.0), abs=0.1)


def test_closure_loads_ta_most() -> None:
    plant = rig_like_plant()
    y = plant.rest_state()
    y[plant.layout.block('x')] = 6e-3 + 9.9e-3                 # every RiSPA near closure
    forces = plant.forces(y, PlantInputs(*(np.zeros(C),) * 4, np.ones(C, dtype=bool),
                                         np.zeros(C)))['closure']
    radius = np.array([info.radius_m for info in RIG.rispas])
    effects = RIG_LIKE.effects
    gap = 9.9e-3 - (radius - effects.closure_radius_m)
    eps = 3e-4
    expected = -effects.closure_stiffness_n_per_m * 0.5 * (gap + np.sqrt(gap ** 2 + eps ** 2))
    assert np.allclose(forces, expected, rtol=1e-12)
    ta, pa = forces[8:].mean(), forces[:4].mean()
    assert ta < 5 * pa <= 0.0                                   # TA's load far the largest


# -- the rig_like plant as a whole -----------------------------------------------------------

def crossings(plant: str, duration_s: float):
    """Per channel, after 5 s of the paper profile's PD with Fig. 5c's rule: did the reading
    cross 6 mm, and did the channel open both its pressure and its vacuum line."""
    sim = load_sim_config(plant=plant)
    controller = make_controller('pd', RIG, ControllerConfig(profile='paper'))
    result = run_batch(RIG, sim, controller, sequencer_reference(RIG, wave_established=True),
                       duration_s=duration_s)
    late = result.t_s > 5.0
    measured = result.measured_m[late]
    chamber = result.chamber_pressure_pa[late]
    return ((measured < 6e-3).any(axis=0) & (measured > 6e-3).any(axis=0),
            (chamber > 500.0).any(axis=0) & (chamber < -500.0).any(axis=0))


def test_rig_like_bellows_cross_neutral_and_fig5c_mostly_unlatches() -> None:
    # at rest (no command) every rig_like bellows wanders across neutral by itself
    ensemble = SimulatorEnsemble(RIG, [RIG_LIKE])
    zeros = np.zeros((1, C))
    seen = []
    for _ in range(3000):
        ensemble.command(ensemble.t_s, zeros, zeros)
        ensemble.advance(ensemble.t_s, 0.005)
        seen.append(ensemble.true_positions()[0][0])
    seen = np.array(seen)[200:]
    assert ((seen < 6e-3).any(axis=0) & (seen > 6e-3).any(axis=0)).all()
    # with the paper's rule: on the nominal plant no channel ever opens both lines (it
    # latches); on rig_like most do, and no motion check trips (README: what is left)
    crossed, both_lines = crossings('rig_like', 60.0)
    assert crossed.sum() >= 5 and both_lines.sum() >= 5, (crossed, both_lines)
    _, nominal_both = crossings('nominal', 30.0)
    assert nominal_both.sum() <= 1, nominal_both


def test_a_rig_like_ensemble_member_is_its_run_alone() -> None:
    configs = [RIG_LIKE.with_seed(s) for s in (1, 2, 3)]
    reference = sequencer_reference(RIG, wave_established=True)

    def factory(rig):
        return make_controller('fh_sdre', rig, ControllerConfig(profile='paper'))
    together = run_ensemble(RIG, configs, factory, reference, duration_s=2.0)
    for config, member in zip(configs, together):
        alone = run_batch(RIG, config, factory(RIG), reference, duration_s=2.0)
        assert np.allclose(member.measured_m, alone.measured_m, rtol=0, atol=1e-12)
        assert np.allclose(member.chamber_pressure_pa, alone.chamber_pressure_pa, rtol=0,
                           atol=1e-12 * 1e5)


def test_the_plant_is_one_parameter_of_the_sweep_spec_and_the_batch_cli() -> None:
    from gastro_sim.batch import main as batch_main
    from gastro_sim.sweep_spec import SweepSpecError, parse_sweep_spec

    spec = parse_sweep_spec({'duration_s': 1.0, 'plant': 'rig_like',
                             'base': {'controller': 'pd'},
                             'grid': {'gains.kp_n_per_mm': [2.0, 5.0]}})
    assert all(member.sim.effects == RIG_LIKE.effects for member in spec.members)
    nominal = parse_sweep_spec({'duration_s': 1.0, 'base': {'controller': 'pd'},
                                'grid': {'gains.kp_n_per_mm': [2.0]}})
    assert not nominal.members[0].sim.effects.active
    with pytest.raises(SweepSpecError, match='plant'):
        parse_sweep_spec({'duration_s': 1.0, 'plant': 'hardware',
                          'base': {'controller': 'pd'}, 'grid': {'gains.kp_n_per_mm': [2.0]}})
    with pytest.raises(SystemExit):
        batch_main(['--plant', 'hardware'])
