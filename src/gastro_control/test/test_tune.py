"""tune's identified plant (the real controller core in the loop) against a plain loop, the noise
in its prediction, and the tuner's contract."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from scipy import signal

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.tune import (
    IdentifiedPlants,
    TuneError,
    judged_runs,
    main,
    omitted_disturbances,
    reference_arrays,
    run_ensemble,
    sample_plants,
    tune_controller,
    write_parameter_file,
)
from gastro_description.rig import IdentifiedModel, load_rig
from gastro_description.signals import ReferenceSample

MODEL = dict(k_t_n_per_m=760.0, c_t_ns_per_m=950.0, stiffening=0.5, vacuum_gain=0.95,
             dead_time_s=0.0174, lag_s=0.1, lag_product_s2=0.0025, offset_m=1e-4,
             viscoelastic_ratio=0.2, viscoelastic_time_constant_s=5.0)
WIDTHS = dict(k_t_n_per_m=20.0, c_t_ns_per_m=30.0, dead_time_s=0.004, lag_s=0.005)


def identified_rig():
    rig = load_rig()
    channels = []
    for j, channel in enumerate(rig.channels):
        values = dict(MODEL, k_t_n_per_m=MODEL['k_t_n_per_m'] * (1.0 + 0.03 * j),
                      lag_s=0.1 if channel.segment == 'pa' else 0.075,
                      lag_product_s2=0.0025 if channel.segment == 'pa' else 0.00125)
        channels.append(dataclasses.replace(channel, identified=IdentifiedModel(
            **values, ci95=tuple(WIDTHS.items()))))
    return dataclasses.replace(rig, channels=tuple(channels))


def discrete(a, b, dt):
    """Exact ZOH by the augmented matrix exponential (not the tuner's cont2discrete)."""
    n = a.shape[0]
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a
    m[:n, n] = b
    e = scipy.linalg.expm(m * dt)
    return e[:n, :n], e[:n, n]


def reference_loop(rig, controller_name, config, duration_s, dt=0.005):
    """One channel at a time in plain loops, the real controller core in the loop."""
    core = make_controller(controller_name, rig, config)
    steps = int(round(duration_s / dt))
    times = np.arange(steps) * dt
    positions, velocities, accelerations = reference_arrays(rig, times)
    channels = len(rig.channels)
    span = rig.course.max_m - rig.course.neutral_m
    plants = []
    for channel in rig.channels:
        m = channel.identified
        gain = channel.effective_area_m2 / m.k_t_n_per_m
        big_t = m.c_t_ns_per_m / m.k_t_n_per_m
        p2 = m.lag_product_s2
        lag = discrete(np.array([[0.0, 1.0], [-1.0 / p2, -m.lag_s / p2]]),
                       np.array([0.0, 1.0 / m.lag_product_s2]), dt)
        rho, tau = m.viscoelastic_ratio, m.viscoelastic_time_constant_s
        mech = discrete(np.array([[-(1 + rho) / big_t, rho / big_t], [1 / tau, -1 / tau]]),
                        np.array([1.0 / big_t, 0.0]), dt)
        plants.append(dict(m=m, gain=gain, lag=lag, mech=mech, x=np.zeros(2), z=np.zeros(2),
                           history=[0.0] * 200))
    sos = signal.butter(2, 10.0, fs=1.0 / dt, output='sos')
    zis = [signal.sosfilt_zi(sos) * (rig.course.neutral_m + p['m'].offset_m) for p in plants]
    measured = np.array([rig.course.neutral_m + p['m'].offset_m for p in plants])
    trace = np.zeros((steps, channels))
    for k in range(steps):
        t = k * dt
        reference = ReferenceSample(t, positions[k], velocities[k], accelerations[k])
        out = core.update(t, 0.0 if k == 0 else dt, measured, reference)
        trace[k] = measured
        for j, p in enumerate(plants):
            m = p['m']
            u = out.pressure_cmd_pa[j] + m.vacuum_gain * out.vacuum_cmd_pa[j]
            p['history'].insert(0, u)
            p['history'].pop()
            n = m.dead_time_s / dt
            whole = int(np.floor(n))
            frac = n - whole
            delayed = (1 - frac) * p['history'][whole] + frac * p['history'][whole + 1]
            before = p['x'][0]
            p['x'] = p['lag'][0] @ p['x'] + p['lag'][1] * delayed
            # the bellows sees the pressure's mean over the step
            pressure = 0.5 * (before + p['x'][0])
            d = p['z'][0]
            drive = p['gain'] * pressure - m.stiffening / (3 * span ** 2) * max(d, 0.0) ** 3
            p['z'] = p['mech'][0] @ p['z'] + p['mech'][1] * drive
            y, zis[j] = signal.sosfilt(sos, [rig.course.neutral_m + m.offset_m + p['z'][0]],
                                       zi=zis[j])
            measured[j] = y[0]
    return trace


@pytest.mark.parametrize('controller', ['fh_sdre', 'fl_lqr', 'pd'])
def test_identified_plant_matches_a_plain_loop(controller):
    rig = identified_rig()
    config = ControllerConfig()
    plants = sample_plants(rig, 1)
    figures = run_ensemble(rig, controller, [config], plants, duration_s=12.0, skip_s=0.0,
                           keep_traces=True)
    expected = reference_loop(rig, controller, config, 12.0)
    got = figures.measured_m[:, 0, :]
    assert np.max(np.abs(got - expected)) < 2e-6      # m, float32 traces


def test_tuning_removes_the_ringing_and_improves_the_objective(tmp_path):
    rig = identified_rig()
    plants = sample_plants(rig, 3, seed=1)
    result = tune_controller(rig, 'fh_sdre', plants=plants, duration_s=25.0, skip_s=5.0,
                             points=5)
    before = result.before_figures.ringing_mm[0]
    after = result.after_figures.ringing_mm
    assert before.max() > 0.05                 # the paper's gains ring on this plant ...
    assert after.max() < 0.02                  # ... the tuned ones on none of the plants
    assert result.objective_after < result.objective_before
    path = write_parameter_file(result, rig, tmp_path / 'tuned.yaml')
    text = path.read_text()
    assert 'q_weight' in text and 'controller: fh_sdre' in text


def test_tune_refuses_a_rig_without_identification(tmp_path, capsys):
    from gastro_description.rig import default_rig_file
    assert main(['--rig-file', str(default_rig_file()), '--out', str(tmp_path / 'x.yaml')]) == 2
    assert 'identified: missing' in capsys.readouterr().err
    with pytest.raises(TuneError):
        sample_plants(load_rig(), 2)


def test_the_prediction_includes_the_measured_noise():
    rig = identified_rig()
    noisy = dataclasses.replace(rig, channels=tuple(
        dataclasses.replace(channel, identified=dataclasses.replace(
            channel.identified, noise_sd_m=5e-5, quantization_m=1e-5, tick_jitter_s=0.002))
        for channel in rig.channels))
    config = ControllerConfig()
    quiet = run_ensemble(noisy, 'pd', [config], sample_plants(noisy, 1), duration_s=12.0,
                         skip_s=2.0, noise=False, keep_traces=True)
    loud = run_ensemble(noisy, 'pd', [config], sample_plants(noisy, 1), duration_s=12.0,
                        skip_s=2.0, keep_traces=True)
    # without the noise: the model alone, as on the rig file without measured figures
    plain = run_ensemble(rig, 'pd', [config], sample_plants(rig, 1), duration_s=12.0,
                         skip_s=2.0, keep_traces=True)
    assert np.array_equal(quiet.measured_m, plain.measured_m)
    assert np.all(loud.rmse_mm > quiet.rmse_mm)
    # the readings carry the noise and the step: on the 10 um lattice, spread about the model's
    readings = loud.measured_m[:, 0, :].astype(float)
    assert np.allclose(readings / 1e-5, np.round(readings / 1e-5), atol=1e-2)
    assert 3e-5 < np.std(np.diff(readings[:, 0])) / np.sqrt(2.0) < 8e-5


def test_any_registry_law_with_tunable_gains_is_tuned_pid_included(tmp_path):
    """The worked example of docs/adding-a-law.md, ``pid``, tuned through the registry: its
    class's TUNABLE gains (kp, kd and its own ki) span the grid, every run is the pid core
    (ki = 0 gives PD's numbers, ki > 0 does not: no law runs as another), and the parameter
    file names it and its ki. A law that declares no gains is refused by name."""
    from gastro_control.tune import tunable_laws

    assert {'fh_sdre', 'fl_lqr', 'pd', 'pid'} <= set(tunable_laws())
    assert 'open_loop' not in tunable_laws()
    rig = identified_rig()
    plants = sample_plants(rig, 1)
    base = ControllerConfig()
    loop = dict(duration_s=8.0, skip_s=2.0, keep_traces=True)
    pd = run_ensemble(rig, 'pd', [base], plants, **loop)
    no_integral = run_ensemble(rig, 'pid', [base.with_changes(ki_n_per_mm_s=0.0)], plants,
                               **loop)
    integral = run_ensemble(rig, 'pid', [base.with_changes(ki_n_per_mm_s=2.0)], plants, **loop)
    assert np.array_equal(no_integral.measured_m, pd.measured_m)
    assert not np.array_equal(integral.measured_m, pd.measured_m)

    result = tune_controller(rig, 'pid', plants=plants, duration_s=8.0, skip_s=2.0, points=3)
    assert result.candidates == 2 * 3 ** 3            # coarse and fine, over kp x kd x ki
    assert result.feasible_candidates >= 1
    assert result.objective_after <= result.objective_before + 1e-12  # base is on the grid
    text = write_parameter_file(result, rig, tmp_path / 'pid.yaml').read_text()
    assert 'controller: pid' in text and 'ki_n_per_mm_s' in text
    with pytest.raises(TuneError, match="'open_loop' declares no gains"):
        tune_controller(rig, 'open_loop', plants=plants, duration_s=8.0, skip_s=2.0)
    with pytest.raises(TuneError, match="unknown controller 'nonesuch'"):
        tune_controller(rig, 'nonesuch', plants=plants, duration_s=8.0, skip_s=2.0)


def with_disturbance(rig, sd_n=0.5, time_s=0.8):
    return dataclasses.replace(rig, channels=tuple(
        dataclasses.replace(channel, identified=dataclasses.replace(
            channel.identified, disturbance_force_sd_n=sd_n, disturbance_time_s=time_s))
        for channel in rig.channels))


def test_the_prediction_carries_the_identified_disturbance():
    """Left alone (no command), the identified bellows moves as its force says: the
    displacement's sd is sd / k sqrt(tau / (tau + T)) (closed form), its correlation at one
    second that of the OU force through a first-order lag (closed form, not the module's)."""
    from gastro_control.disturbance import ForceDisturbance, displacement_sd_m

    plain = identified_rig()
    # a linear bellows, no viscoelastic branch: the closed forms hold exactly
    plain = dataclasses.replace(plain, channels=tuple(
        dataclasses.replace(channel, identified=dataclasses.replace(
            channel.identified, stiffening=0.0, viscoelastic_ratio=0.0))
        for channel in plain.channels))
    rig = with_disturbance(plain)
    assert omitted_disturbances(plain) == list(plain.channel_names)
    assert omitted_disturbances(rig) == []
    dt = 0.005
    plant = IdentifiedPlants(rig, sample_plants(rig, 1), 1, dt_s=dt, sensor_filter_hz=0.0,
                             sensor_filter_order=2, noise=True, seed=3)
    zero = np.zeros((1, len(rig.channels)))
    trace = np.array([plant.step(zero, zero)[0] for _ in range(int(600.0 / dt))])
    trace = trace[int(20.0 / dt):] - trace[int(20.0 / dt):].mean(axis=0)
    for j, channel in enumerate(rig.channels):
        model = channel.identified
        big_t = model.c_t_ns_per_m / model.k_t_n_per_m
        expected = displacement_sd_m(ForceDisturbance(0.5, 0.8), k_n_per_m=model.k_t_n_per_m,
                                     time_constant_s=big_t)
        assert np.std(trace[:, j]) == pytest.approx(expected, rel=0.12), channel.name
        lag = int(1.0 / dt)
        rho = (0.8 * np.exp(-1.0 / 0.8) - big_t * np.exp(-1.0 / big_t)) / (0.8 - big_t)
        got = np.corrcoef(trace[:-lag, j], trace[lag:, j])[0, 1]
        assert got == pytest.approx(rho, abs=0.08), channel.name
    # without the noise switch the model alone (as without the keys)
    quiet = run_ensemble(rig, 'pd', [ControllerConfig()], sample_plants(rig, 1), duration_s=12.0,
                         skip_s=2.0, noise=False, keep_traces=True)
    alone = run_ensemble(plain, 'pd', [ControllerConfig()], sample_plants(plain, 1),
                         duration_s=12.0, skip_s=2.0, noise=False, keep_traces=True)
    assert np.array_equal(quiet.measured_m, alone.measured_m)


def test_tune_keeps_the_starting_gains_when_its_prediction_says_they_are_best():
    """With the control norm weighed heavily the search's best is a soft loop that tracks
    worse than the starting gains: tune's own prediction says so, and it keeps them."""
    rig = with_disturbance(identified_rig(), sd_n=0.3, time_s=0.8)
    plants = sample_plants(rig, 1)
    base = ControllerConfig()
    loop = dict(plants=plants, duration_s=10.0, skip_s=2.0, points=3, prediction_repeats=2,
                ringing_limit_mm=1.0)
    result = tune_controller(rig, 'fh_sdre', lam=1.0, **loop)
    assert result.after == base and 'starting gains are best' in result.kept_start
    assert np.array_equal(result.predicted_after_mm, result.predicted_before_mm)
    # what it turned down: the soft loop the norm prefers tracks worse on the same draws
    soft = base.with_changes(q_weight=1.0, s_weight=1.0)
    figures = run_ensemble(rig, 'fh_sdre', [base, soft], plants, duration_s=10.0, skip_s=2.0)
    assert figures.rmse_mm[1].mean() > figures.rmse_mm[0].mean()


def test_the_ringing_is_judged_without_the_noise_and_the_rest_with_it():
    """judged_runs' figures against two separate runs: the RMSE, norm, saturation and error of
    a run with the noise, the ringing of the run without it (noise=False), which leaves out
    what the noise (here large) moves the bellows above 1 Hz."""
    rig = with_disturbance(identified_rig(), sd_n=0.5, time_s=0.8)
    rig = dataclasses.replace(rig, channels=tuple(
        dataclasses.replace(channel, identified=dataclasses.replace(
            channel.identified, noise_sd_m=5e-5)) for channel in rig.channels))
    plants = sample_plants(rig, 2, seed=4)
    configs = [ControllerConfig(), ControllerConfig().with_changes(q_weight=10.0, s_weight=10.0)]
    loop = dict(duration_s=8.0, skip_s=2.0)
    judged = judged_runs(rig, 'fh_sdre', configs, plants, **loop)
    quiet = run_ensemble(rig, 'fh_sdre', configs, plants, noise=False, **loop)
    noisy = run_ensemble(rig, 'fh_sdre', configs, plants, **loop)
    assert np.allclose(judged.ringing_mm, quiet.ringing_mm, rtol=1e-9, atol=1e-12)
    # the soft loop (q 10, rows 2-3) does not ring; with the noise its bellows moves above 1 Hz
    assert np.all(noisy.ringing_mm[2:] > 2.0 * quiet.ringing_mm[2:])
    # the other figures are a run with the noise (its own draws: near noisy's, not equal)
    assert judged.rmse_mm[2:].mean() > 1.1 * quiet.rmse_mm[2:].mean()
    assert judged.rmse_mm.mean() == pytest.approx(noisy.rmse_mm.mean(), rel=0.2)
    assert not np.allclose(judged.rmse_mm, quiet.rmse_mm)
