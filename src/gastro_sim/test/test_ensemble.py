"""Ensembles: N rigs stepped at once give each member the run it gets alone.

* run_ensemble (members differing in seed, food, plant mismatch and controller) against
  run_batch of each member alone: equal to 1e-12 (they are in fact bit for bit);
* SimulatorEnsemble against one Simulator per member under the same commands;
* members that cannot share a schedule, and bad commands, are refused and lose nothing.
"""

from __future__ import annotations

from dataclasses import replace
from functools import partial

import numpy as np
import pytest

from gastro_actuation import safety_kernel
from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_sim.batch import BatchError, run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.ensemble import EnsembleError, SimulatorEnsemble
from gastro_sim.ensemble_batch import run_ensemble, wide_rig
from gastro_sim.faults import Faults
from gastro_sim.simulator import CommandError, Simulator

RIG = load_rig()
CONFIG = load_sim_config()
C = len(RIG.channels)
SERIES = ('reference_m', 'measured_m', 'true_m', 'force_n', 'pressure_cmd_pa', 'vacuum_cmd_pa',
          'chamber_pressure_pa')


def members():
    stiffer = replace(CONFIG, mismatch=replace(CONFIG.mismatch, stiffness_scale=1.2))
    return [CONFIG.with_seed(1), CONFIG.with_seed(2).with_food(6e-5), stiffer.with_seed(3),
            CONFIG.with_seed(4).with_food(2e-5)]


def test_each_member_equals_its_run_alone() -> None:
    configs = members()
    fh_sdre, pd = partial(make_controller, 'fh_sdre'), partial(make_controller, 'pd')
    factories = [fh_sdre, pd, fh_sdre, pd]
    sinusoid = sequencer_reference(RIG)
    sawtooth = sequencer_reference(RIG, wave='sawtooth')
    references = [sinusoid, sinusoid, sawtooth, sinusoid]
    together = run_ensemble(RIG, configs, factories, references, duration_s=4.0)
    assert len(together) == len(configs)
    for config, factory, reference, result in zip(configs, factories, references, together):
        alone = run_batch(RIG, config, factory(RIG), reference, duration_s=4.0)
        np.testing.assert_array_equal(result.t_s, alone.t_s)
        for name in SERIES:
            np.testing.assert_allclose(getattr(result, name), getattr(alone, name),
                                       rtol=0.0, atol=1e-12, err_msg=name)
        assert result.metadata['seed'] == str(config.seed)
    # the members really differ (not one run copied four times)
    assert np.abs(together[0].measured_m - together[2].measured_m).max() > 1e-5
    assert np.abs(together[1].force_n - together[3].force_n).max() > 1e-3


def test_ensemble_steps_like_one_simulator_per_member_with_faults() -> None:
    configs = members()[:3]
    faults = Faults(dropout=frozenset({'ta1'}), leak=frozenset({'pa2'}))
    ensemble = SimulatorEnsemble(RIG, configs, faults=faults)
    alone = [Simulator(RIG, config, faults=faults) for config in configs]
    rng = np.random.default_rng(0)
    for k in range(300):
        pressure = np.where(rng.random((3, C)) < 0.7, rng.uniform(0, 1.2e5, (3, C)), 0.0)
        vacuum = np.where(pressure == 0.0, rng.uniform(-6e4, 0, (3, C)), 0.0)
        if k % 37 == 5:
            pressure[1, 2] = np.nan                   # refused by the safety core, alone too
            pressure[2, 4], vacuum[2, 4] = 3e4, -2e4  # contradictory
        silent = 150 <= k < 200                       # no command: the watchdog vents all
        if not silent:
            ensemble.command(ensemble.t_s, pressure, vacuum)
        ensemble.advance(ensemble.t_s, CONFIG.step_s)
        measured = ensemble.measure()
        for m, sim in enumerate(alone):
            if not silent:
                sim.command(sim.t_s, pressure[m], vacuum[m])
            sim.advance(sim.t_s, CONFIG.step_s)
            np.testing.assert_array_equal(measured.position_m[m], sim.measure().position_m)
    for m, sim in enumerate(alone):
        np.testing.assert_allclose(ensemble.state_vectors[m], sim.state_vector, rtol=0,
                                   atol=1e-12)
    assert np.isnan(measured.position_m[:, RIG.channel_names.index('ta1')]).all()
    assert (ensemble.safety.counts('watchdog_trips') >= 1).all()
    assert (ensemble.safety.counts('refusals')[1:, [2, 4]] >= 1).any()


def test_members_must_share_the_schedule() -> None:
    slower = replace(CONFIG, step_s=0.01)
    with pytest.raises(EnsembleError, match='member 1: step_s'):
        SimulatorEnsemble(RIG, [CONFIG, slower])
    with pytest.raises(EnsembleError, match='at least one member'):
        SimulatorEnsemble(RIG, [])
    with pytest.raises(BatchError, match='controllers: 1 given for 2 members'):
        run_ensemble(RIG, [CONFIG, CONFIG], [partial(make_controller, 'pd')],
                     sequencer_reference(RIG), duration_s=1.0)


def test_bad_commands_are_refused_per_member_and_channel_as_on_the_rig() -> None:
    """The safety core refuses a bad command where it is (member, channel) and keeps that
    element's previous stamp; every other element takes its command. A wrong shape raises."""
    ensemble = SimulatorEnsemble(RIG, members()[:2])
    good = np.full((2, C), 5e4)
    ensemble.command(0.0, good, np.zeros((2, C)))
    ensemble.advance(0.0, CONFIG.step_s)
    t = ensemble.t_s
    bad = np.full((2, C), 4e4)
    bad[1, 3] = np.nan
    vacuum = np.zeros((2, C))
    vacuum[0, 0] = -1e3                           # with 4e4 on the pressure line: contradictory
    report = ensemble.command(t, bad, vacuum)
    expected = np.zeros((2, C), dtype=bool)
    expected[1, 3] = expected[0, 0] = True
    np.testing.assert_array_equal(report.refused, expected)
    demand = ensemble.safety._f[safety_kernel.F_DEMAND_P]
    assert demand[1, 3] == demand[0, 0] == 5e4     # their previous stamp stands
    assert (demand[~expected] == 4e4).all()
    assert report.refusal[0, 0] == safety_kernel.R_CONTRADICTORY_VACUUM
    assert report.refusal[1, 3] == safety_kernel.R_PRESSURE_NOT_FINITE
    with pytest.raises(CommandError, match=r'shape \(2, 7\)'):
        ensemble.command(t, good[0], np.zeros(C))
    ensemble.advance(t, CONFIG.step_s)


def test_wide_rig_repeats_the_channels() -> None:
    wide = wide_rig(RIG, 3)
    assert len(wide.channels) == 3 * C
    assert wide.channel_names[C] == f'{RIG.channel_names[0]}@1'
    assert [c.rispas for c in wide.channels[C:2 * C]] == [c.rispas for c in RIG.channels]


def test_compiled_sensor_conversion_gives_the_numpy_numbers(monkeypatch) -> None:
    from gastro_sim import ensemble as engine
    if engine._CONVERT is None:
        pytest.skip('numba off or not installed: only the numpy conversion runs')
    faults = Faults(stuck=frozenset({'ma1'}), noise_burst=frozenset({'pa2'}))

    def run() -> tuple[np.ndarray, np.ndarray]:
        ensemble = SimulatorEnsemble(RIG, members()[:3], faults=faults)
        rows = []
        for k in range(300):
            pressure = np.full((3, C), 4e4 * (1.0 + np.sin(0.02 * k)))
            ensemble.command(ensemble.t_s, pressure, np.zeros((3, C)))
            ensemble.advance(ensemble.t_s, CONFIG.step_s if k % 7 else 0.0123)
            m = ensemble.measure()
            rows.append(np.concatenate([m.position_m, m.counts, m.sample_time_s], axis=1))
        return np.array(rows), ensemble.state_vectors
    compiled_rows, compiled_state = run()
    monkeypatch.setattr(engine, '_CONVERT', None)
    numpy_rows, numpy_state = run()
    np.testing.assert_array_equal(compiled_rows, numpy_rows)
    np.testing.assert_array_equal(compiled_state, numpy_state)


def test_sensor_and_calibration_are_the_sensor_models() -> None:
    """The ensemble's vectorised sensor read and calibration = gastro_sim.sensor.SensorModel."""
    from gastro_sim.sensor import SensorModel
    configs = members()[:2]
    ensemble = SimulatorEnsemble(RIG, configs)
    rng = np.random.default_rng(4)
    x = rng.uniform(-1e-3, 19e-3, (2, C))
    normals = rng.standard_normal((2, C))
    ensemble._noise, ensemble._noise_used = normals.copy(), 0
    counts = ensemble._read(x)
    calibrated = ensemble._calibration(counts)
    calibrations = tuple(c.calibration for c in RIG.channels)
    for m, config in enumerate(configs):
        model = SensorModel(config.sensor, calibrations)

        class Replay:                      # hands SensorModel.read the same normals
            def standard_normal(self, shape, row=normals[m]):
                return row.reshape(shape)
        np.testing.assert_array_equal(counts[m], model.read(x[m], Replay(), np.zeros(C)))
        np.testing.assert_array_equal(calibrated[m], model.to_displacement_m(counts[m]))
