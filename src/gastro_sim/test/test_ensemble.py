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


@pytest.mark.parametrize('engine', ['default', 'interpreted'])
@pytest.mark.parametrize('calibrate', [True, False])
def test_the_conversion_kernel_is_the_sensor_model(engine, calibrate) -> None:
    """convert_loops (the one source of the ensemble's and the fused step's conversions,
    compiled and interpreted) against gastro_sim.sensor.SensorModel: each due channel's counts
    from its normal, a stuck channel's counts kept (its normal used all the same), the sample
    times and the next conversions moved on, and the inverse_sqrt calibration when asked."""
    from gastro_sim import ensemble as engine_module
    from gastro_sim.sensor import SensorModel

    convert = engine_module.convert_loops
    if engine == 'interpreted':
        convert = getattr(convert, 'py_func', convert)
    elif engine_module._CONVERT is not None:
        convert = engine_module._CONVERT
    configs = members()[:2]
    rng = np.random.default_rng(9)
    x0 = rng.uniform(1e-3, 17e-3, (2, C))
    x1 = rng.uniform(1e-3, 17e-3, (2, C))
    normals = np.ascontiguousarray(rng.standard_normal((2, 4 * C)))
    period = 0.002
    t_start, t_end = 1.0, 1.005
    next_conversion = t_start + period * (0.5 + np.arange(C) / C)   # some convert twice
    expected_next = next_conversion.copy()
    sample_time = np.zeros(C)
    counts = np.full((2, C), 7.0)
    stuck = np.zeros(C, dtype=bool)
    stuck[2] = True
    sensor_rows = np.ascontiguousarray(np.array([
        [getattr(config.sensor, name) for config in configs]
        for name in ('offset_m', 'gain', 'exponent', 'ambient_counts', 'noise_counts',
                     'noise_fraction', 'counts_max')]))
    calibrations = tuple(channel.calibration for channel in RIG.channels)
    cal = [np.array(column, dtype=float) for column in zip(*(c.coefficients for c in calibrations))]
    measured = np.full((2, C), -1.0)
    used = convert(t_start, t_end, 1e-9, period, x0, x1, next_conversion, sample_time, counts,
                   sensor_rows, np.zeros(C), stuck, cal[0], cal[1], cal[2], normals, 0,
                   calibrate, measured)
    # by hand: conversion passes while any channel is due, C normals a pass
    expected_counts = np.full((2, C), 7.0)
    expected_time = np.zeros(C)
    passes = 0
    while expected_next.min() <= t_end + 1e-9:
        due = expected_next <= t_end + 1e-9
        when = np.where(due, expected_next, t_end)
        x = x0 + (x1 - x0) * (when - t_start) / (t_end - t_start)
        for m, config in enumerate(configs):
            model = SensorModel(config.sensor, calibrations)

            class Replay:                  # hands SensorModel.read this pass's normals
                def standard_normal(self, shape, row=normals[m, passes * C:(passes + 1) * C]):
                    return row.reshape(shape)
            read = model.read(x[m], Replay(), np.zeros(C))
            expected_counts[m] = np.where(due & ~stuck, read, expected_counts[m])
        expected_time = np.where(due, when, expected_time)
        expected_next = np.where(due, expected_next + period, expected_next)
        passes += 1
    assert passes >= 2 and used == passes * C
    np.testing.assert_array_equal(counts, expected_counts)
    assert np.all(counts[:, 2] == 7.0)
    np.testing.assert_array_equal(sample_time, expected_time)
    np.testing.assert_array_equal(next_conversion, expected_next)
    if calibrate:
        for m, config in enumerate(configs):
            model = SensorModel(config.sensor, calibrations)
            np.testing.assert_allclose(measured[m], model.to_displacement_m(counts[m]),
                                       rtol=0.0, atol=1e-15)
    else:
        assert np.all(measured == -1.0)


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
