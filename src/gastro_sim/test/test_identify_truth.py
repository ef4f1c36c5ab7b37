"""Identification recovers the simulator's true parameters within the stated intervals.

The truth is gastro_sim's plant (known, since the simulator is ours), excited in-process by the
exciter core exactly as the lockstep graph steps it. Effects the identified model does not have
(Dahl friction, the viscoelastic branch, coupling between RiSPAs, the area's fall with extension,
the sensor curve's mismatch against the calibration, the solenoid's switching time, which the
safety core waits at each line change) are switched off here, so that
each fitted number has one true value to be compared with; what the model lumps on the full
plant is shown in the README. Three plants differ by seed (per-RiSPA spread) and by their
mismatch scales.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gastro_control.excitation import ExcitationError, ExcitationPlan, Exciter
from gastro_control.identify import ChannelRecord, IdentifyError, identify_records, main
from gastro_description.rig import load_rig
from gastro_sim.config import load_sim_config
from gastro_sim.simulator import Simulator

# Step levels on the PWM's 122 Pa grid (sim.yaml command_resolution_pa): a rounded vacuum step
# would be a vacuum gain of 1.0004, not the plant's 1.
PLAN = ExcitationPlan(step_hold_s=4.0, chirp_start_hz=0.02, chirp_s=40.0, prbs_s=12.0,
                      step_pressure_pa=122.0 * 328, step_vacuum_pa=-122.0 * 246)
CHANNELS = ('pa1', 'ma2', 'ta3')


def identifiable_config(seed: int, stiffness_scale: float, damping_scale: float,
                        area_scale: float):
    config = load_sim_config()
    mechanics = dataclasses.replace(
        config.mechanics, friction_force_n=0.0, viscoelastic_ratio=0.0,
        coupling_stiffness_n_per_m=0.0, coupling_damping_ns_per_m=0.0, area_slope=0.0)
    sensor = dataclasses.replace(config.sensor, offset_m=-0.005, exponent=2.0,
                                 ambient_counts=0.0)
    mismatch = dataclasses.replace(config.mismatch, stiffness_scale=stiffness_scale,
                                   damping_scale=damping_scale, area_scale=area_scale)
    return dataclasses.replace(config, mechanics=mechanics, sensor=sensor, mismatch=mismatch,
                               seed=seed)


def identifiable_rig():
    rig = load_rig()
    # The 3/2 valve switches at once: no vacuum is lost, and the safety core's switching order
    # (the new line's regulator set only once the valve has switched) adds no delay at a line
    # change, which the identified model's one dead time could not describe.
    return dataclasses.replace(rig, pneumatics=dataclasses.replace(
        rig.pneumatics, solenoid_switch_time_s=0.0))


def excite(rig, config, plan=PLAN):
    exciter = Exciter(rig, plan)
    sim = Simulator(rig, config)
    steps = int(round(plan.duration_s(len(rig.channels)) / config.step_s))
    command = np.zeros((steps, len(rig.channels)))
    measured = np.zeros_like(command)
    age = np.zeros_like(command)
    for k in range(steps):
        m = sim.measure()
        y = m.position_m.astype(np.float32).astype(float)    # Range carries a float32
        out = exciter.update(sim.t_s, config.step_s, y)
        command[k] = out.pressure_cmd_pa + out.vacuum_cmd_pa
        measured[k] = y
        age[k] = sim.t_s - m.sample_time_s
        sim.command(sim.t_s, out.pressure_cmd_pa, out.vacuum_cmd_pa)
        sim.advance(sim.t_s, config.step_s)
    return sim, exciter, command, measured, age


def truth(rig, sim, config, age, name):
    """The true values in the identified model's terms (rig file form)."""
    p = sim.params
    pneumatics = config.pneumatics
    channel = rig.channel(name)
    i = channel.sensed_rispa - 1
    j = rig.channel_names.index(name)
    k_total = p.stiffness_n_per_m[i] + p.conduit_stiffness_n_per_m[i]
    scale = channel.effective_area_m2 / p.area0_m2[i]
    fill = pneumatics.fill_time_constant_s * len(channel.rispas)
    return {
        'k_t_n_per_m': scale * k_total,
        'c_t_ns_per_m': scale * p.damping_ns_per_m[i],
        # the plant's stiffening multiplies the bellows' k only, not the conduit's
        'stiffening': p.stiffening * p.stiffness_n_per_m[i] / k_total,
        'vacuum_gain': 1.0,
        # regulator dead time + how old the sensor's latest conversion is, on average
        'dead_time_s': pneumatics.regulator_dead_time_s + float(np.mean(age[:, j])),
        'lag_s': pneumatics.regulator_time_constant_s + fill,
        'lag_product_s2': pneumatics.regulator_time_constant_s * fill,
    }


@pytest.mark.parametrize('seed,scales', [(3, (1.05, 0.85, 0.93)), (17, (0.8, 1.2, 1.1)),
                                         (29, (1.3, 0.7, 0.85))])
def test_identification_recovers_the_true_plant(seed, scales):
    rig = identifiable_rig()
    config = identifiable_config(seed, *scales)
    sim, exciter, command, measured, age = excite(rig, config)
    assert not exciter.interlock_events.any()
    assert measured.max() < rig.limits.displacement_interlock_m
    records = {name: [ChannelRecord(name, config.step_s, command[:, j], measured[:, j])]
               for j, name in enumerate(rig.channel_names)}
    identification = identify_records(rig, records, channels=CHANNELS)
    assert identification.poor_channels == ()
    inside = []
    for fit in identification.fits:
        values, widths = fit.rig_values(rig.channel(fit.channel).effective_area_m2)
        assert fit.stiffening_supported
        assert fit.heldout_nrmse < 0.02
        for key, true_value in truth(rig, sim, config, age, fit.channel).items():
            miss = abs(values[key] - true_value)
            inside.append(miss <= widths[key])
            # A 95 % interval misses 1 in 20 by design (21 numbers per plant here), and the
            # pneumatic path's dead time and lags trade against each other (their intervals are
            # marginal, from a linearisation): every number must lie within twice the 95 %
            # half-width ...
            assert miss <= 2.0 * widths[key], (
                f'seed {seed} {fit.channel} {key}: {values[key]:.6g} +- {widths[key]:.3g} '
                f'misses the true {true_value:.6g}')
            # ... and the interval says something: narrower than the value itself
            assert widths[key] < abs(true_value), f'seed {seed} {fit.channel} {key}: +-' \
                f'{widths[key]:.3g} for a true {true_value:.6g}'
    # ... and most within the 95 % one.
    assert np.mean(inside) >= 0.85, f'only {np.mean(inside):.0%} inside the 95 % intervals'


def test_linear_plant_reports_no_stiffening():
    rig = identifiable_rig()
    config = identifiable_config(5, 1.0, 1.0, 1.0)
    config = dataclasses.replace(config, mechanics=dataclasses.replace(config.mechanics,
                                                                       stiffening=0.0))
    plan = dataclasses.replace(PLAN, chirp_s=25.0, prbs_s=8.0, step_hold_s=3.0)
    _, _, command, measured, _ = excite(rig, config, plan)
    records = {'ma1': [ChannelRecord('ma1', config.step_s, command[:, 2], measured[:, 2])]}
    fit = identify_records(rig, records, channels=['ma1']).fits[0]
    assert not fit.stiffening_supported
    assert fit.params.stiffening == 0.0


def test_exciter_keeps_inside_the_limits_and_cuts_near_the_interlock():
    rig = load_rig()
    with pytest.raises(ExcitationError, match='pressure_max_pa'):
        Exciter(rig, ExcitationPlan(step_pressure_pa=rig.limits.pressure_max_pa + 1.0))
    with pytest.raises(ExcitationError, match='amplitude_pa'):
        ExcitationPlan(bias_pa=10000.0, amplitude_pa=20000.0)
    with pytest.raises(ExcitationError, match='mode'):
        ExcitationPlan(mode='some')
    exciter = Exciter(rig, ExcitationPlan())
    near = np.full(7, rig.course.neutral_m)
    near[2] = rig.limits.displacement_interlock_m - 0.001      # inside the 1.5 mm margin
    near[4] = np.nan
    out = exciter.update(100.0, 0.005, near)
    out = exciter.update(100.0 + ExcitationPlan().settle_s + 0.1, 0.005, near)
    assert out.pressure_cmd_pa[2] == 0.0 and out.pressure_cmd_pa[4] == 0.0
    assert out.pressure_cmd_pa[0] == ExcitationPlan().step_pressure_pa
    assert exciter.interlock_events[2] == 1
    assert np.all(out.pressure_cmd_pa * out.vacuum_cmd_pa == 0.0)


def test_each_mode_excites_one_channel_at_a_time():
    plan = ExcitationPlan(mode='each')
    t = np.arange(0.0, plan.duration_s(7), 0.05)
    active = np.array([plan.command_pa(t, j) != 0.0 for j in range(7)])
    assert active.sum(axis=0).max() == 1
    assert all(active[j].any() for j in range(7))


def test_cli_names_a_missing_bag(tmp_path, capsys):
    assert main([str(tmp_path / 'nothing'), '--out', str(tmp_path / 'x.yaml')]) == 2
    assert 'no such bag' in capsys.readouterr().err


def test_record_refuses_mismatched_arrays():
    with pytest.raises(IdentifyError):
        ChannelRecord('pa1', 0.005, np.zeros(10), np.zeros(11))
