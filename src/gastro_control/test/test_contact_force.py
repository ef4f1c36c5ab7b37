"""The contact-force estimate against a channel integrated by scipy with a known external force."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal
from scipy.integrate import solve_ivp

from gastro_control.channel_model import SensorFilter
from gastro_control.contact_calibration import (
    CalibrationError,
    ChannelCalibration,
    ContactCalibration,
    calibrate,
    load_calibration,
    write_calibration,
)
from gastro_control.contact_force import (
    ContactForceEstimator,
    ContactForceModel,
    contact_force_models,
)
from gastro_description.rig import load_rig

DT = 0.005
MODEL = ContactForceModel(
    stiffness_n_per_m=650.0, damping_ns_per_m=1000.0, area_m2=7.9e-5, area_slope=0.10,
    stiffening=0.6, neutral_m=0.006, span_m=0.012, vacuum_gain=0.95, dead_time_s=0.02,
    lag_s=0.12, lag_product_s2=0.002, viscoelastic_ratio=0.25, viscoelastic_time_constant_s=5.0,
    stiffness_sd_n_per_m=10.0, damping_sd_ns_per_m=30.0, lag_sd_s=0.005, noise_sd_m=2e-5,
    identified=True)


def _command(t):
    # the paper's wave, roughly: 0.05 Hz between vacuum and pressure
    return 45000.0 * math.sin(2 * math.pi * 0.05 * t) + 15000.0


def _simulate(force_of_t, duration_s: float, *, noise_sd_m: float, seed: int = 3,
              command=_command):
    """The channel as an ODE (no mass: its pole is far beyond 200 Hz), integrated by Radau."""
    m = MODEL
    tau1 = 0.5 * (m.lag_s + math.sqrt(m.lag_s ** 2 - 4 * m.lag_product_s2))
    tau2 = m.lag_product_s2 / tau1

    def effective(t):
        u = command(t - m.dead_time_s) if t >= m.dead_time_s else 0.0
        return u if u >= 0.0 else m.vacuum_gain * u

    def rhs(t, state):
        p1, p2, d, s = state
        extension = max(d, 0.0)
        pneumatic = m.area_m2 * (1 - m.area_slope * extension / m.span_m) * p2
        spring = m.stiffness_n_per_m * (d + m.stiffening * extension ** 3 / (3 * m.span_m ** 2))
        relax = m.viscoelastic_ratio * m.stiffness_n_per_m * (d - s)
        return [(effective(t) - p1) / tau1, (p1 - p2) / tau2,
                (pneumatic - spring - relax - force_of_t(t)) / m.damping_ns_per_m,
                (d - s) / m.viscoelastic_time_constant_s]

    times = np.arange(0.0, duration_s, DT)
    solution = solve_ivp(rhs, (0.0, duration_s), [0.0, 0.0, 0.0, 0.0], method='Radau',
                         t_eval=times, rtol=1e-8, atol=[1e-3, 1e-3, 1e-10, 1e-10], max_step=0.05)
    displacement = m.neutral_m + solution.y[2]
    sos = signal.butter(2, 10.0, fs=1 / DT, output='sos')
    zi = signal.sosfilt_zi(sos) * displacement[0]
    measured = signal.sosfilt(sos, displacement, zi=zi)[0]
    measured = measured + np.random.default_rng(seed).normal(0.0, noise_sd_m, measured.shape)
    return times, np.array([command(t) for t in times]), measured


def _estimate(times, commands, measured, *, noise_sd_m: float):
    # the estimator is told the noise the rig measured (here: the noise the test adds)
    model = dataclasses.replace(MODEL, noise_sd_m=noise_sd_m)
    estimator = ContactForceEstimator((model,), nominal_dt_s=DT, sensor=SensorFilter(10.0, 2))
    forces, sds, contact = [], [], []
    previous = 0.0
    for t, u, y in zip(times, commands, measured):
        out = estimator.update(t, t - previous, np.array([u]), np.array([y]))
        previous = t
        forces.append(out.force_n[0])
        sds.append(out.sd_n[0])
        contact.append(out.in_contact[0])
    return np.array(forces), np.array(sds), np.array(contact)


def _squeeze(t):
    # a sample pushing back 0.8 N from 14 s, ramped in over 2 s and out again at 30 s
    return 0.8 * float(np.clip((t - 14.0) / 2.0, 0.0, 1.0) * np.clip((32.0 - t) / 2.0, 0.0, 1.0))


def test_a_known_external_force_is_recovered_within_its_stated_spread() -> None:
    times, commands, measured = _simulate(_squeeze, 40.0, noise_sd_m=2e-5)
    forces, sds, contact = _estimate(times, commands, measured, noise_sd_m=2e-5)
    settled = times > 8.0                       # past the start-up of the filters
    plateau = (times > 18.0) & (times < 30.0)
    truth = np.array([_squeeze(t) for t in times])
    assert np.median(np.abs(forces[plateau] - 0.8)) < 0.08
    # honest spread: the error lies within 3 stated sigmas nearly everywhere once settled
    inside = np.abs(forces - truth)[settled] <= 3.0 * sds[settled]
    assert inside.mean() > 0.99, inside.mean()
    assert contact[plateau].mean() > 0.95
    assert not contact[settled & (times < 13.5)].any()
    assert not contact[times > 36.0].any()     # released: no contact left behind


def test_free_motion_never_reads_as_contact() -> None:
    times, commands, measured = _simulate(lambda t: 0.0, 40.0, noise_sd_m=5e-5, seed=11)
    forces, sds, contact = _estimate(times, commands, measured, noise_sd_m=5e-5)
    settled = times > 8.0
    assert not contact[settled].any()
    # the stated sd is the noise's: the free estimate scatters as it says (within 20 %)
    assert np.std(forces[settled]) == pytest.approx(np.median(sds[settled]), rel=0.2)


def test_a_fast_motion_is_not_read_as_force() -> None:
    # A law that chatters (FH-SDRE on the identified simulated rig swings its command by
    # +-40 kPa at ~1.5 Hz): the damper's force c dd/dt is then large and fast. Every term of the
    # balance has to pass the same filters, or the motion reads as force (a rate term one
    # low-pass stage behind the pressure left an error of ~0.6 c |dd/dt| here).
    def chatter(t):
        return _command(t) + 30000.0 * math.sin(2 * math.pi * 1.5 * t)

    times, commands, measured = _simulate(lambda t: 0.0, 30.0, noise_sd_m=2e-5, seed=5,
                                          command=chatter)
    forces, sds, contact = _estimate(times, commands, measured, noise_sd_m=2e-5)
    settled = times > 8.0
    rate = np.gradient(measured, DT)[settled]
    # the motion is fast: the damper alone carries over 1.5 N (rms) of the balance
    assert MODEL.damping_ns_per_m * np.sqrt(np.mean(rate ** 2)) > 1.5
    assert np.sqrt(np.mean(forces[settled] ** 2)) < 0.1
    assert not contact[settled].any()


def test_a_missing_reading_restarts_its_channel_without_a_spike() -> None:
    estimator = ContactForceEstimator((MODEL, MODEL), nominal_dt_s=DT,
                                      sensor=SensorFilter(0.0, 2))
    for step in range(400):
        y = np.array([0.006, np.nan if 100 <= step < 150 else 0.006])
        out = estimator.update(step * DT, DT, np.zeros(2), y)
        if 100 <= step < 150:
            assert math.isnan(out.force_n[1]) and not out.in_contact[1]
        assert abs(out.force_n[0]) < 1e-9
    assert abs(out.force_n[1]) < 1e-9


def test_an_unidentified_channel_is_wide_and_says_so() -> None:
    models = contact_force_models(load_rig())
    nominal = [m for m in models if not m.identified]
    assert nominal, 'the shipped rig file identifies no channel'
    first = nominal[0]
    assert first.stiffness_sd_n_per_m == pytest.approx(0.30 * first.stiffness_n_per_m)
    assert first.noise_sd_m == pytest.approx(1e-4)


def test_a_wrong_input_is_refused_by_name() -> None:
    estimator = ContactForceEstimator((MODEL,), nominal_dt_s=DT, sensor=SensorFilter())
    with pytest.raises(ValueError, match='expected 1 commands'):
        estimator.update(0.0, DT, np.zeros(2), np.zeros(1))
    with pytest.raises(ValueError, match='dt >= 0'):
        estimator.update(0.0, -DT, np.zeros(1), np.zeros(1))


@pytest.mark.parametrize('tick_hz', [20.0, 18.4])
def test_a_tick_slower_than_twice_the_sensor_cutoff_still_recovers_the_force(tick_hz) -> None:
    # A controller at 20 Hz (or a loaded one whose first ticks came at 18.4 Hz) beside a
    # sensor filtering at 10 Hz at its own rate: the tick cannot hold that filter as a digital
    # one (it crashed the controller: scipy refused a cutoff at or past Nyquist). The same
    # scipy-integrated channel, sampled at the tick, must still give the squeeze's force.
    times, commands, measured = _simulate(_squeeze, 40.0, noise_sd_m=2e-5)
    tick_dt = 1.0 / tick_hz
    picked = np.unique(np.round(np.arange(0.0, 40.0, tick_dt) / DT).astype(int))
    picked = picked[picked < len(times)]
    estimator = ContactForceEstimator((MODEL,), nominal_dt_s=tick_dt,
                                      sensor=SensorFilter(10.0, 2))
    forces = []
    previous = 0.0
    for i in picked:
        out = estimator.update(times[i], times[i] - previous, np.array([commands[i]]),
                               np.array([measured[i]]))
        previous = times[i]
        forces.append(out.force_n[0])
    forces = np.array(forces)
    at = times[picked]
    plateau = (at > 18.0) & (at < 30.0)
    free = (at > 8.0) & (at < 13.5)
    assert np.median(np.abs(forces[plateau] - 0.8)) < 0.1
    assert np.median(np.abs(forces[free])) < 0.1


def _chatter(t):
    return _command(t) + 30000.0 * math.sin(2 * math.pi * 1.5 * t)


def _run(model, times, commands, measured):
    estimator = ContactForceEstimator((model,), nominal_dt_s=DT, sensor=SensorFilter(10.0, 2))
    out = [estimator.update(t, DT, np.array([u]), np.array([y]))
           for t, u, y in zip(times, np.concatenate([[0.0], commands[:-1]]), measured)]
    return (np.array([o.force_n[0] for o in out]), np.array([o.sd_n[0] for o in out]))


def test_a_free_motion_calibration_takes_out_a_wrong_model_and_states_what_is_left() -> None:
    # The estimator's model is off the way the identified simulated rig's is along the wave
    # (its stiffness 15 % low, its damping 20 % high) and its dead time 10 ms short. A free run
    # (the wave with a chatter, nothing pressing) calibrates it; another run (the plain wave,
    # other noise, a known squeeze) checks it: the truth is the integrated channel's.
    wrong = dataclasses.replace(MODEL, stiffness_n_per_m=0.85 * MODEL.stiffness_n_per_m,
                                damping_ns_per_m=1.2 * MODEL.damping_ns_per_m,
                                dead_time_s=0.01, noise_sd_m=2e-5)
    times, commands, measured = _simulate(lambda t: 0.0, 40.0, noise_sd_m=2e-5, seed=5,
                                          command=_chatter)
    calibration = calibrate((wrong,), ('ch',), t_s=times, command_pa=commands[:, None],
                            measured_m=measured[:, None], sensor=SensorFilter(10.0, 2))
    calibrated = dataclasses.replace(wrong, **calibration.model_fields('ch'))
    found = calibration.channels[0]
    assert found.held_out_sd_n < 0.25 * found.uncorrected_sd_n

    times, commands, measured = _simulate(_squeeze, 40.0, noise_sd_m=2e-5, seed=9)
    raw, _ = _run(wrong, times, commands, measured)
    forces, sds = _run(calibrated, times, commands, measured)
    settled = times > 8.0
    # free: no force now nor in the last second (the estimate's two stages lag it)
    recent = np.array([_squeeze(t) + _squeeze(t - 0.5) + _squeeze(t - 1.0) for t in times])
    free = settled & (recent == 0.0)
    plateau = (times > 18.0) & (times < 30.0)
    raw_rms = np.sqrt(np.mean(raw[free] ** 2))
    rms = np.sqrt(np.mean(forces[free] ** 2))
    assert rms < 0.25 * raw_rms, (rms, raw_rms)
    assert np.median(np.abs(forces[plateau] - 0.8)) < 0.08
    # its stated sd covers what is left: free, within 3 sd nearly everywhere, and not 10x wide
    inside = np.abs(forces[free]) <= 3.0 * sds[free]
    assert inside.mean() > 0.99, inside.mean()
    assert np.median(sds[free]) < 3.0 * rms


def test_a_calibration_file_reads_back_and_a_bad_one_is_refused_by_key_and_file(tmp_path) -> None:
    rig = load_rig()
    found = ChannelCalibration(corrections=(0.02, 120.0, -150.0, 30.0, 0.004),
                               residual_sd_n=0.04, held_out_sd_n=0.04, fit_sd_n=0.03,
                               uncorrected_sd_n=0.3, samples=4000)
    calibration = ContactCalibration(channel_names=('ma1',), channels=(found,),
                                     bandwidth_hz=2.0, source='a free run')
    path = write_calibration(calibration, tmp_path / 'calibration.yaml')
    assert load_calibration(path, rig) == calibration
    models = contact_force_models(rig, calibration=calibration)
    ma1 = rig.channel_names.index('ma1')
    assert models[ma1].calibrated and models[ma1].stiffness_correction_n_per_m == 120.0
    assert not any(m.calibrated for j, m in enumerate(models) if j != ma1)
    text = path.read_text()
    for broken, named in ((text.replace('ma1:', 'mx1:'), 'contact_calibration.channels.mx1'),
                          (text.replace('residual_sd_n: 0.04', 'residual_sd_n: .nan'),
                           'contact_calibration.channels.ma1.residual_sd_n'),
                          (text.replace('      stiffness_correction_n_per_m: 120.0\n', ''),
                           'contact_calibration.channels.ma1.stiffness_correction_n_per_m')):
        path.write_text(broken)
        with pytest.raises(CalibrationError, match=named) as caught:
            load_calibration(path, rig)
        assert str(path) in str(caught.value)
