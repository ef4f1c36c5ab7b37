"""The health monitor's noise is measured, never assumed (docs/health.md).

* a rig file without measured noise gives one calibration note (the controller logs it once);
  with measured noise and quantization in the identified sections the note is gone and the
  figures are used (the floor never below quantization / sqrt(12));
* the measured noise matches the noise put in (an independent figure: numpy's sd of the noise
  itself), with ticks regular, late, or reading the same sample twice;
* a quantized, noisy plant in a corner of the envelope raises no danger for three simulated
  minutes (the compiled batch, then the monitor over the run as the node would see it); the
  law's commands chatter between the lines there (0.1 mm of unfiltered noise), which is
  reported as a notice;
* a noise burst on a channel is reported (a notice) and the channel is not held.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.health import DANGERS, HealthMonitor, MonitoredController
from gastro_description.rig import IdentifiedModel, load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.faults import Faults

RIG = load_rig()
NOISE_M = 2.0e-5


def _identified(noise_m: float, quantization_m: float) -> IdentifiedModel:
    rispa = RIG.rispa
    return IdentifiedModel(
        k_t_n_per_m=rispa.k_t_n_per_m, c_t_ns_per_m=rispa.c_t_ns_per_m,
        stiffening=RIG.bellows.stiffening, vacuum_gain=1.0, dead_time_s=0.015, lag_s=0.085,
        lag_product_s2=0.0, offset_m=0.0, viscoelastic_ratio=0.0,
        viscoelastic_time_constant_s=1.0, noise_sd_m=noise_m, quantization_m=quantization_m)


def test_a_rig_file_without_measured_noise_gives_one_calibration_note() -> None:
    monitor = HealthMonitor(RIG)
    assert monitor.calibration_note is not None
    assert 'identify' in monitor.calibration_note and '7 of 7 channels' in monitor.calibration_note
    assert np.all(monitor.assumed_noise_m == RIG.health.unmeasured_noise_m)
    measured = dataclasses.replace(RIG, channels=tuple(
        dataclasses.replace(channel, identified=_identified(3e-6, 2e-5))
        for channel in RIG.channels))
    monitor = HealthMonitor(measured)
    assert monitor.calibration_note is None
    assert np.all(monitor.assumed_noise_m == 0.0)
    # 3 um measured, but a 20 um step: the floor is the step's 5.77 um
    assert np.allclose(monitor.noise_sd_m, 2e-5 / math.sqrt(12.0))


def _ticks(kind: str, rng: np.random.Generator, seconds: float = 20.0):
    """Sample times of a 200 Hz sensor and the ticks that read it: regular, late by up to
    20 ms (a late tick reads the latest sample before it), or every sample read twice."""
    t = np.arange(int(seconds / 0.005)) * 0.005
    if kind == 'regular':
        return t, np.arange(len(t))
    if kind == 'late':
        tick = np.maximum.accumulate(t + np.where(rng.random(len(t)) < 0.5,
                                                  rng.uniform(0.0, 0.02, len(t)), 0.0))
        return tick, np.clip(np.searchsorted(t, tick, side='right') - 1, 0, len(t) - 1)
    tick = np.repeat(t, 2) + np.tile([0.0, 0.002], len(t))
    return tick, np.repeat(np.arange(len(t)), 2)


def test_the_measured_noise_is_the_noise_put_in_whatever_the_ticks() -> None:
    rng = np.random.default_rng(24)
    count = len(RIG.channel_names)
    sample_t = np.arange(int(20.0 / 0.005)) * 0.005
    noise = rng.standard_normal((len(sample_t), count)) * NOISE_M
    wave = RIG.course.neutral_m + 0.004 * np.sin(2 * np.pi * 0.05 * sample_t)[:, None]
    readings = (wave + noise).astype(np.float32).astype(float)
    reference_sd = float(np.std(noise))
    for kind in ('regular', 'late', 'twice'):
        tick, read = _ticks(kind, rng)
        monitor = HealthMonitor(RIG, reaction='report')
        zeros = np.zeros((len(tick), count))
        monitor.observe_block(tick, readings[read], zeros, zeros,
                              sample_times_s=np.repeat(sample_t[read][:, None], count, axis=1))
        measured = monitor.noise_sd_m
        print(f'\nFIGURE measured noise, ticks {kind}: {measured.min() * 1e6:.2f}-'
              f'{measured.max() * 1e6:.2f} um (put in: {reference_sd * 1e6:.2f} um sd)')
        # the tracker follows the windows' 90th percentile: above the sd by the spread of the
        # window figures (wider when late ticks leave fewer fresh readings), never below it
        assert np.all(measured > 0.95 * reference_sd) and np.all(measured < 1.7 * reference_sd)
        # the readings move 4 mm with no command at all: far from the model (the notice says
        # so), and nothing else
        assert {fault for _, _, fault in monitor.events} <= {'model_mismatch'}, monitor.events


def test_a_quantized_noisy_plant_in_an_envelope_corner_raises_nothing_for_minutes() -> None:
    # noise 0.1 mm sd unfiltered, 0.02 mm steps, 30 ms dead time, 0.15 s lag, 30 % stiffer and
    # 30 % more damped than Table 3, ticks up to 20 ms late (the monitor's view)
    base = load_sim_config()
    x = RIG.course.neutral_m - base.sensor.offset_m
    counts_per_m = base.sensor.exponent * (base.sensor.gain / x) ** base.sensor.exponent / x
    config = dataclasses.replace(
        base,
        sensor=dataclasses.replace(base.sensor, noise_counts=1e-4 * counts_per_m,
                                   noise_fraction=0.0, filter_cutoff_hz=0.0),
        pneumatics=dataclasses.replace(base.pneumatics, regulator_time_constant_s=0.15,
                                       regulator_dead_time_s=0.03),
        mismatch=dataclasses.replace(base.mismatch, stiffness_scale=1.3, damping_scale=1.3))
    # the actuation's own motion check vents channels of this plant (its "slowest plausible
    # bellows" is 20 % off Table 3; this one is 30 % off): relaxed here, so that what is
    # tested is the health monitor on a channel that does respond
    check = dataclasses.replace(RIG.limits.motion_check, tolerance_m=0.018, stuck_time_s=1e3)
    plant_rig = dataclasses.replace(RIG, limits=dataclasses.replace(RIG.limits,
                                                                    motion_check=check))
    reference = sequencer_reference(RIG, wave='sinusoid')
    result = run_batch(plant_rig, config, make_controller('fh_sdre', RIG, ControllerConfig()),
                       reference, duration_s=180.0)
    assert np.abs(result.chamber_pressure_pa[-2000:]).max(axis=0).min() > 1e4  # not vented
    step = 2e-5
    quantized = step * np.round(result.measured_m / step)
    rng = np.random.default_rng(7)
    tick = np.maximum.accumulate(result.t_s + np.where(
        rng.random(len(result.t_s)) < 0.5, rng.uniform(0.0, 0.02, len(result.t_s)), 0.0))
    read = np.clip(np.searchsorted(result.t_s, tick, side='right') - 1, 0, len(tick) - 1)
    monitor = HealthMonitor(RIG, reaction='report')
    monitor.observe_block(tick, quantized[read], result.pressure_cmd_pa, result.vacuum_cmd_pa,
                          sample_times_s=np.repeat(result.t_s[read][:, None],
                                                   len(RIG.channel_names), axis=1))
    error = result.measured_m - result.true_m
    true_sd = np.std(np.diff(error, axis=0), axis=0) / math.sqrt(2.0)
    dangers = [event for event in monitor.events if event[2] in DANGERS]
    notices = sorted({fault for _, _, fault in monitor.events} - set(DANGERS))
    print(f'\nFIGURE envelope corner, 180 s: dangers {dangers}; notices {notices}; noise measured '
          f'{np.round(monitor.noise_sd_m * 1e3, 4)} mm, run (diff/sqrt 2) '
          f'{np.round(true_sd * 1e3, 4)} mm, quantization learned '
          f'{np.round(monitor.quantization_m * 1e3, 4)} mm; peak |d|/bound '
          f'{monitor.residual_peak.max():.2f}')
    assert dangers == []
    assert notices in ([], ['command_chatter'])
    assert np.all(monitor.quantization_m >= step * 0.999)
    assert np.all(monitor.noise_sd_m > 0.5 * true_sd)


def test_an_injected_noise_burst_is_reported_and_not_held() -> None:
    monitor = HealthMonitor(RIG, reaction='hold')
    core = MonitoredController(make_controller('fh_sdre', RIG, ControllerConfig()), monitor)
    reference = sequencer_reference(RIG, wave='sinusoid', wave_established=True)
    result = run_batch(RIG, load_sim_config(), core, reference, duration_s=26.0,
                       fault_schedule=[(20.0, Faults(noise_burst=frozenset({'ma1'})))])
    index = RIG.channel_names.index('ma1')
    print(f'\nFIGURE noise burst on ma1 at 20 s: events {monitor.events}; '
          f'{monitor.findings()[index].text}')
    assert [(name, fault) for _, name, fault in monitor.events] == [('ma1', 'noise_burst')]
    assert not monitor.flagged.any() and not monitor.held().any()
    assert monitor.findings()[index].fault == 'noise_burst'
    after = result.t_s > monitor.events[0][0]
    commanded = np.abs(result.pressure_cmd_pa[after, index]) + np.abs(
        result.vacuum_cmd_pa[after, index])
    assert commanded.max() > 0.0
