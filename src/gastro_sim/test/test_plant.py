"""The truth plant's ODE and its integrator, against independent references.

* the analytic Jacobian against central finite differences of the right-hand side;
* ROS2 (Rosenbrock) against scipy's Radau at tight tolerances, and its order of convergence;
* the stiff-ODE trap (DESIGN section 4): the literal Table 3 SI values put a pole near -1e6 1/s;
  explicit Euler at the 5 ms step blows up, ROS2 stays finite and accurate;
* static equilibria against a hand-written force balance solved with brentq;
* hysteresis, creep and food loading: the effects are there, and vanish when switched off.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from gastro_description.rig import load_rig
from gastro_sim.config import load_sim_config
from gastro_sim.fast_plant import PlantArrays, ros2_step_members
from gastro_sim.plant import PlantInputs, TruthPlant, build_plant_parameters, rosenbrock2_step

RIG = load_rig()
CONFIG = load_sim_config()
CHANNELS = len(RIG.channels)


def make_plant(config=CONFIG, seed: int = 3) -> TruthPlant:
    return TruthPlant(build_plant_parameters(RIG, config, np.random.default_rng(seed)))


def inputs(pressure_pa, vacuum_pa=0.0, *, line=True, rate=20.0, leak=0.0) -> PlantInputs:
    def full(value) -> np.ndarray:
        return np.broadcast_to(np.asarray(value, dtype=float), (CHANNELS,)).copy()
    return PlantInputs(full(pressure_pa), full(vacuum_pa), full(rate), full(rate),
                       np.broadcast_to(np.asarray(line, dtype=bool), (CHANNELS,)).copy(),
                       full(leak))


def structured_step(plant: TruthPlant, y: np.ndarray, u: PlantInputs, h_s: float) -> np.ndarray:
    """The simulator's step (gastro_sim.fast_plant): the same ROS2 on the block structure."""
    stacked = np.stack([u.pressure_setpoint_pa, u.vacuum_setpoint_pa, u.pressure_rate_per_s,
                        u.vacuum_rate_per_s, u.line_is_pressure.astype(float),
                        u.leak_rate_per_s])[:, None, :]
    return ros2_step_members(np.ascontiguousarray(y[None, :]), h_s,
                             PlantArrays.stack([plant.params]), np.ascontiguousarray(stacked))[0]


STEPPERS = {'dense': rosenbrock2_step, 'structured': structured_step}


def integrate(plant: TruthPlant, y0: np.ndarray, plan, h_s: float,
              step=rosenbrock2_step) -> np.ndarray:
    """ROS2 over a list of (inputs, duration); the x rows at the end of each segment."""
    y = y0.copy()
    ends = []
    for segment_inputs, duration in plan:
        for _ in range(int(round(duration / h_s))):
            y = step(plant, y, segment_inputs, h_s)
        ends.append(y[plant.layout.block('x')].copy())
    return np.array(ends)


def radau(plant: TruthPlant, y0: np.ndarray, plan) -> np.ndarray:
    y = y0.copy()
    ends = []
    for segment_inputs, duration in plan:
        solution = solve_ivp(lambda t, state: plant.rhs(state, segment_inputs), (0.0, duration),
                             y, method='Radau', rtol=1e-7, atol=1e-10,
                             jac=lambda t, state: plant.jacobian(state, segment_inputs))
        assert solution.success
        y = solution.y[:, -1]
        ends.append(y[plant.layout.block('x')].copy())
    return np.array(ends)


def test_jacobian_matches_finite_differences() -> None:
    plant = make_plant(CONFIG.with_food(8e-5))
    rng = np.random.default_rng(2)
    lay = plant.layout
    y = plant.rest_state()
    y[lay.block('x')] += rng.uniform(-5e-3, 11e-3, lay.rispas)   # some beyond the stops
    y[lay.block('v')] = rng.normal(0.0, 1e-3, lay.rispas)
    y[lay.block('s')] += rng.normal(0.0, 1e-3, lay.rispas)
    y[lay.block('h')] = rng.normal(0.0, 0.03, lay.rispas)
    y[lay.block('p_chamber')] = rng.uniform(-5e4, 1e5, lay.channels)
    y[lay.block('p_pressure')] = rng.uniform(0, 1e5, lay.channels)
    y[lay.block('p_vacuum')] = rng.uniform(-5e4, 0, lay.channels)
    u = inputs(5e4, -3e4, line=rng.random(CHANNELS) < 0.5, leak=0.5)
    analytic = plant.jacobian(y, u)
    numeric = np.zeros_like(analytic)
    for k in range(len(y)):
        step = 1e-7 * max(abs(y[k]), 1e-3)
        e = np.zeros(len(y))
        e[k] = step
        numeric[:, k] = (plant.rhs(y + e, u) - plant.rhs(y - e, u)) / (2 * step)
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-12
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-5


@pytest.fixture(scope='module')
def radau_run():
    """A plant, a plan of inputs and Radau's states at the plan's segment ends: computed once
    for both steppers (the reference is the same for each; Radau is the slow half of the test)."""
    plant = make_plant(CONFIG.with_food(8e-5))
    rng = np.random.default_rng(5)
    plan = [(inputs(rng.uniform(0, 1.5e5, CHANNELS), rng.uniform(-8e4, 0, CHANNELS),
                    line=rng.random(CHANNELS) < 0.6), 0.3) for _ in range(3)]
    # Full vacuum then full supply pressure: the stops at 0 and 18 mm are hit.
    plan += [(inputs(0.0, -9e4, line=False, rate=40.0), 2.0),
             (inputs(3e5, 0.0, line=True, rate=40.0), 1.6)]
    return plant, plan, radau(plant, plant.rest_state(), plan)


@pytest.mark.parametrize('stepper', sorted(STEPPERS))
def test_rosenbrock_matches_radau_and_converges_with_order_two(stepper: str, radau_run) -> None:
    plant, plan, reference = radau_run
    assert reference.min() < RIG.course.min_m + 1e-4      # the lower stop was reached
    assert reference.max() > RIG.course.max_m            # pressed into the upper stop
    ends = {h: integrate(plant, plant.rest_state(), plan, h, STEPPERS[stepper])
            for h in (0.005, 0.0025)}
    errors = {h: np.abs(x - reference).max() for h, x in ends.items()}
    smooth = np.abs(ends[0.005][:3] - reference[:3]).max()
    # At the shipped 5 ms step: far below one sensor count (~0.4 um at 6 mm) on smooth motion;
    # the stop contacts (a kink in the force) cost some accuracy, still far below the sensor's
    # noise and calibration error.
    assert smooth < 1e-6
    assert errors[0.005] < 1e-5
    # Second order: halving the step divides the error by ~4 (stop contacts included).
    assert 2.5 < errors[0.005] / errors[0.0025] < 6.0, errors


def test_the_stiff_pole_is_there_and_rosenbrock_survives_it() -> None:
    plant = make_plant()
    u = inputs(6e4)
    eigenvalues = np.linalg.eigvals(plant.jacobian(plant.rest_state(), u))
    assert eigenvalues.real.min() < -5e5                  # c_t / m = 1e6 1/s, literally SI
    h = CONFIG.step_s
    y_euler = plant.rest_state()
    with np.errstate(all='ignore'):
        for _ in range(50):
            y_euler = y_euler + h * plant.rhs(y_euler, u)
    assert not np.all(np.abs(y_euler) < 1e3)              # explicit Euler diverges
    y = plant.rest_state()
    for _ in range(400):
        y = rosenbrock2_step(plant, y, u, h)
    assert np.all(np.isfinite(y))
    assert np.all((y[:12] > RIG.course.neutral_m) & (y[:12] < RIG.course.max_m))


def test_static_equilibrium_matches_a_hand_written_force_balance() -> None:
    """No coupling, friction, viscoelastic or food: A(d) p = (k + k_c) d + k beta d^3 / (3 D^2)."""
    mech = replace(CONFIG.mechanics, coupling_stiffness_n_per_m=0.0, friction_force_n=0.0,
                   viscoelastic_ratio=0.0)
    plant = make_plant(replace(CONFIG, mechanics=mech))
    p = plant.params
    pressure = 6e4
    u = inputs(pressure)
    y = plant.rest_state()
    for _ in range(6000):      # 30 s: ~25 of the slowest time constant (c/k up to ~1.2 s)
        y = rosenbrock2_step(plant, y, u, 0.005)
    span = RIG.course.max_m - RIG.course.neutral_m
    for i in range(12):
        k = p.stiffness_n_per_m[i]
        k_total = k + p.conduit_stiffness_n_per_m[i]

        def balance(d, i=i, k=k, k_total=k_total):
            area = p.area0_m2[i] * (1.0 - mech.area_slope * d / span)
            return area * pressure - k_total * d - k * mech.stiffening * d ** 3 / (3 * span ** 2)
        expected = RIG.course.neutral_m + brentq(balance, 0.0, span)
        assert y[i] == pytest.approx(expected, abs=1e-8)


def _cycle(plant: TruthPlant, period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Chamber pressure swept 0 -> 80 kPa -> 0 (triangle); displacement of RiSPA 1 on the way."""
    h = 0.01
    steps = int(period_s / h)
    y = plant.rest_state()
    pc = plant.layout.block('p_chamber')
    pp = plant.layout.block('p_pressure')
    xs, ps = [], []
    for k in range(2 * steps):
        level = 8e4 * (1.0 - abs(1.0 - k / steps))
        # Impose the regulator output and the chamber pressure (no pneumatic dynamics here).
        y[pc] = level
        y[pp] = level
        y = rosenbrock2_step(plant, y, inputs(level, rate=0.0), h)
        xs.append(y[0])
        ps.append(level)
    return np.array(ps), np.array(xs)


def _loop_width_m(plant: TruthPlant, period_s: float) -> float:
    """Unloading minus loading displacement at mid-pressure (40 kPa)."""
    pressure, x = _cycle(plant, period_s)
    half = len(x) // 2
    at = np.argmin(np.abs(pressure[:half] - 4e4))
    back = half + np.argmin(np.abs(pressure[half:] - 4e4))
    return x[back] - x[at]


def test_rate_independent_hysteresis_from_friction() -> None:
    # With the damping made small (and no viscoelastic branch) what is left of the loop is the
    # Dahl friction's, and it does not depend on how fast the pressure is swept.
    quiet = replace(CONFIG, mismatch=replace(CONFIG.mismatch, damping_scale=0.01),
                    mechanics=replace(CONFIG.mechanics, viscoelastic_ratio=0.0))
    with_friction = make_plant(quiet)
    without = make_plant(replace(quiet, mechanics=replace(quiet.mechanics,
                                                          friction_force_n=0.0)))
    width = {period: _loop_width_m(with_friction, period) for period in (6.0, 12.0)}
    assert width[6.0] > 1e-4                           # 0.1 mm: visible on the rig
    assert width[12.0] == pytest.approx(width[6.0], rel=0.1)
    assert abs(_loop_width_m(without, 6.0)) < 0.2 * width[6.0]


def test_creep_under_a_constant_pressure() -> None:
    h = 0.01

    def creep(plant: TruthPlant) -> float:
        """Displacement gained between 6 s and 20 s of a constant 60 kPa."""
        y = plant.rest_state()
        at = {}
        for k in range(1, int(20.0 / h) + 1):
            y = rosenbrock2_step(plant, y, inputs(6e4), h)
            if k in (int(6.0 / h), int(20.0 / h)):
                at[k] = y[0]
        first, last = sorted(at)
        return at[last] - at[first]
    no_ve = make_plant(replace(CONFIG, mechanics=replace(CONFIG.mechanics,
                                                         viscoelastic_ratio=0.0)))
    with_ve = creep(make_plant())
    assert with_ve > 2e-4                 # still moving long after c/k: the Prony branch
    assert with_ve > 5 * abs(creep(no_ve))


def test_food_loads_most_where_the_lumen_is_narrowest() -> None:
    h = 0.005

    def settled(volume_m3: float) -> np.ndarray:
        config = replace(CONFIG.with_food(volume_m3),
                         mismatch=replace(CONFIG.mismatch, spread=0.0))
        plant = make_plant(config)
        y = plant.rest_state()
        for _ in range(1500):
            y = rosenbrock2_step(plant, y, inputs(7e4), h)
        return y[:12] - RIG.course.neutral_m
    empty = settled(0.0)
    lost = [1.0 - settled(v * 1e-6) / empty for v in (40.0, 60.0, 80.0)]
    for less, more in zip(lost, lost[1:]):
        assert np.all(more > less)        # more food, less stroke at the same pressure
    assert np.all(lost[0] > 0.01)
    # TA (RiSPAs 9..12, 58 mm) loses more than PA (1..4, 62 mm) at every volume.
    for fraction in lost:
        assert fraction[8:].mean() > fraction[:4].mean()


def test_rest_state_is_an_equilibrium_of_the_empty_rig() -> None:
    # (With food the balloon's smoothed contact presses a little even at neutral.)
    plant = make_plant()
    y = plant.rest_state()
    assert np.max(np.abs(plant.rhs(y, inputs(0.0)))) < 1e-9
    assert math.isclose(y[0], RIG.course.neutral_m)


def test_the_reported_forces_are_what_accelerates_each_rispa() -> None:
    # forces() hands rispa_forces each RiSPA's own state and constants: their sum over the mass
    # is the velocity row of the right-hand side, and the pneumatic term is pressure x area
    plant = make_plant(CONFIG.with_food(8e-5))
    rng = np.random.default_rng(9)
    lay = plant.layout
    y = plant.rest_state()
    y[lay.block('x')] += rng.uniform(-5e-3, 11e-3, lay.rispas)
    y[lay.block('v')] = rng.normal(0.0, 1e-3, lay.rispas)
    y[lay.block('s')] += rng.normal(0.0, 1e-3, lay.rispas)
    y[lay.block('h')] = rng.normal(0.0, 0.03, lay.rispas)
    y[lay.block('p_chamber')] = rng.uniform(-5e4, 1e5, lay.channels)
    u = inputs(5e4)
    forces = plant.forces(y, u)
    total = sum(forces.values())
    p = plant.params
    assert np.allclose(total / p.mass_kg, plant.rhs(y, u)[lay.block('v')], rtol=1e-12,
                       atol=1e-9 * np.abs(total).max() / p.mass_kg.min())
    d = y[lay.block('x')] - p.neutral_m
    area = p.area0_m2 * (1.0 - p.area_slope * d / (p.max_m - p.neutral_m))
    assert np.allclose(forces['pneumatic'], area * y[lay.block('p_chamber')][p.channel_of_rispa],
                       rtol=1e-14)
    assert np.allclose(forces['coupling'], -(p.coupling_laplacian @ (
        p.coupling_stiffness_n_per_m * y[lay.block('x')]
        + p.coupling_damping_ns_per_m * y[lay.block('v')])), rtol=1e-12, atol=1e-12)
    assert np.array_equal(forces['friction'], -y[lay.block('h')])
