"""The structured ROS2 step (gastro_sim.fast_plant) against the dense reference step.

* the same step as gastro_sim.plant.rosenbrock2_step (dense 69x69 LU) from states that touch
  every term (stops, friction, food, leaks, both lines), and over a trajectory;
* run compiled and interpreted (the one source, ``ros2_step_members_loops``), against it;
* a member stepped inside an ensemble gets the numbers it gets alone;
* parameters it cannot take are refused with a clear error.
(The Radau comparison of both steps is in test_plant.py.)
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gastro_description.kernels import kernels_wanted
from gastro_description.rig import load_rig
from gastro_sim import fast_plant
from gastro_sim.config import load_sim_config
from gastro_sim.fast_plant import PlantArrays, PlantStructureError
from gastro_sim.plant import PlantInputs, TruthPlant, build_plant_parameters, rosenbrock2_step

RIG = load_rig()
CONFIG = load_sim_config()
C = len(RIG.channels)


def plant_of(seed: int, food_ml: float = 0.0) -> TruthPlant:
    config = CONFIG.with_food(food_ml * 1e-6)
    return TruthPlant(build_plant_parameters(RIG, config, np.random.default_rng(seed)))


def random_case(plant: TruthPlant, rng: np.random.Generator) -> tuple[np.ndarray, PlantInputs]:
    lay = plant.layout
    y = plant.rest_state()
    y[lay.block('x')] += rng.uniform(-7e-3, 13e-3, lay.rispas)     # some beyond both stops
    y[lay.block('v')] = rng.normal(0.0, 1e-3, lay.rispas)
    y[lay.block('s')] += rng.normal(0.0, 1e-3, lay.rispas)
    y[lay.block('h')] = rng.normal(0.0, 0.04, lay.rispas)
    for block in ('p_pressure', 'p_vacuum', 'p_chamber'):
        y[lay.block(block)] = rng.normal(0.0, 4e4, C)
    u = PlantInputs(rng.uniform(0, 2e5, C), rng.uniform(-9e4, 0, C), rng.uniform(0, 40, C),
                    rng.uniform(0, 40, C), rng.random(C) < 0.5,
                    np.where(rng.random(C) < 0.3, 0.5, 0.0))
    return y, u


def stacked(cases: list[PlantInputs]) -> np.ndarray:
    return np.ascontiguousarray(np.stack([
        np.stack([u.pressure_setpoint_pa, u.vacuum_setpoint_pa, u.pressure_rate_per_s,
                  u.vacuum_rate_per_s, u.line_is_pressure.astype(float), u.leak_rate_per_s])
        for u in cases], axis=1))


def interpreted_step(y, h, arrays, u):
    """The one source run by Python (what runs without numba)."""
    step = getattr(fast_plant.ros2_step_members_loops, 'py_func',
                   fast_plant.ros2_step_members_loops)
    return step(y, h, arrays.rispa, arrays.scalar, arrays.fill_rate_per_s,
                arrays.orifice_gain_per_s, arrays.channel_of_rispa, u)


ENGINES = {'selected': fast_plant.ros2_step_members, 'interpreted': interpreted_step}


@pytest.mark.parametrize('engine', ENGINES)
@pytest.mark.parametrize('h_s', [0.005, 0.0005])
def test_structured_step_is_the_dense_step(h_s: float, engine: str) -> None:
    rng = np.random.default_rng(11)
    step = ENGINES[engine]
    for seed, food in ((1, 0.0), (2, 80.0), (3, 40.0)):
        plant = plant_of(seed, food)
        for _ in range(5):
            y, u = random_case(plant, rng)
            dense = rosenbrock2_step(plant, y, u, h_s)
            arrays = PlantArrays.stack([plant.params])
            fast = step(y[None, :].copy(), h_s, arrays, stacked([u]))[0]
            # relative to the step's own increment, block by block (metres vs pascals)
            for block in ('x', 'v', 's', 'h', 'p_pressure', 'p_vacuum', 'p_chamber'):
                rows = plant.layout.block(block)
                scale = np.abs(dense[rows] - y[rows]).max() + 1e-300
                assert np.abs(fast[rows] - dense[rows]).max() <= 1e-12 * scale + 1e-300, block


def test_structured_trajectory_stays_on_the_dense_one() -> None:
    plant = plant_of(4, 60.0)
    arrays = PlantArrays.stack([plant.params])
    rng = np.random.default_rng(2)
    y_dense = plant.rest_state()
    y_fast = y_dense[None, :].copy()
    for k in range(600):
        if k % 100 == 0:
            u = PlantInputs(rng.uniform(0, 2.5e5, C), rng.uniform(-9e4, 0, C), np.full(C, 20.0),
                            np.full(C, 20.0), rng.random(C) < 0.6, np.zeros(C))
        y_dense = rosenbrock2_step(plant, y_dense, u, 0.005)
        y_fast = fast_plant.ros2_step_members(y_fast, 0.005, arrays, stacked([u]))
    x = plant.layout.block('x')
    assert np.abs(y_fast[0, x] - y_dense[x]).max() < 1e-12        # metres
    assert np.ptp(y_dense[x]) > 5e-3                               # and it did move


def test_members_do_not_mix() -> None:
    rng = np.random.default_rng(5)
    plants = [plant_of(seed, food) for seed, food in ((1, 0.0), (2, 80.0), (9, 20.0))]
    cases = [random_case(plant, rng) for plant in plants]
    y = np.ascontiguousarray(np.stack([case[0] for case in cases]))
    u = stacked([case[1] for case in cases])
    arrays = PlantArrays.stack([plant.params for plant in plants])
    results = {'selected': fast_plant.ros2_step_members(y.copy(), 0.005, arrays, u)}
    # each member alone
    for m, plant in enumerate(plants):
        alone = fast_plant.ros2_step_members(y[m:m + 1].copy(), 0.005,
                                             PlantArrays.stack([plant.params]),
                                             np.ascontiguousarray(u[:, m:m + 1]))
        assert np.array_equal(alone[0], results['selected'][m])


def test_the_compiled_engine_is_used_when_numba_is_installed() -> None:
    try:
        import numba  # noqa: F401
    except ImportError:
        pytest.skip('numba not installed: the interpreted step runs (checked above)')
    assert fast_plant.compiled() == kernels_wanted()


def test_parameters_it_cannot_take_are_refused() -> None:
    plant = plant_of(1)
    ring = plant.params.coupling_laplacian.copy()
    ring[0, -1] = ring[-1, 0] = -1.0           # a ring, not a chain
    with pytest.raises(PlantStructureError, match='member 1: .*not tridiagonal'):
        PlantArrays.stack([plant.params, replace(plant.params, coupling_laplacian=ring)])
    shorter = replace(plant.params, mass_kg=plant.params.mass_kg[:-1])
    with pytest.raises(PlantStructureError, match='member 1: another rig layout'):
        PlantArrays.stack([plant.params, shorter])
    with pytest.raises(PlantStructureError, match='at least one member'):
        PlantArrays.stack([])
