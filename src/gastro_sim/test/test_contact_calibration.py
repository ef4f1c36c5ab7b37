"""The contact-force estimate's stated sd against the simulator's true force, on several plants.

Per plant (a seed: its own spread of stiffness, damping and area per RiSPA, its own noise), on
the shipped rig file (Table 3) and on one plant identified first, as a lab does it: FH-SDRE
runs the wave on the empty lumen, the estimate is calibrated on that free run
(gastro_control.contact_calibration), then another law (PD) runs the wave with the regular
gelatin under MA. The truth is the simulator's own push on each sensed RiSPA (0 where nothing
touches), never seen by the estimate. Stated coverage: where the truth is 0 the error lies
within 2 stated sd in at least 90 % of the samples and within 3 in at least 99 % (a Gaussian
gives 95.4 % and 99.7 %), over every channel; the uncalibrated estimate's (wide) sd covers its
own, larger, error as well.
"""

from __future__ import annotations

import numpy as np
import pytest

from gastro_control.channel_model import SensorFilter
from gastro_control.contact_calibration import calibrate
from gastro_control.contact_force import ContactForceEstimator, contact_force_models
from gastro_control.controllers import make_controller
from gastro_control.identify import choose_sensor_chain, identify_records, write_rig_file
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.identify_truth import excite_simulator

#: plants on the shipped rig file (Table 3: the estimate's model unidentified)
SEEDS = (7, 11, 23)
#: a plant identified first (not the benches' seed 7)
IDENTIFIED_SEED = 11
DURATION_S = 25.0
SETTLED_S = 5.0


def _signed_command(result) -> np.ndarray:
    return np.where(result.pressure_cmd_pa > 0.0, result.pressure_cmd_pa, result.vacuum_cmd_pa)


def _replay(models, result, dt, sensor) -> tuple[np.ndarray, np.ndarray]:
    """The estimate over a recorded run, fed as the loop feeds it (the command before)."""
    estimator = ContactForceEstimator(models, nominal_dt_s=dt, sensor=sensor)
    command = _signed_command(result)
    forces = np.empty_like(result.measured_m)
    sds = np.empty_like(forces)
    previous = np.zeros(command.shape[1])
    for i, t in enumerate(result.t_s):
        out = estimator.update(float(t), dt, previous, result.measured_m[i])
        forces[i], sds[i] = out.force_n, out.sd_n
        previous = command[i]
    return forces, sds


def _identified(config, out):
    """The simulated plant identified as a lab does it (the exciter core, identify with the
    stated sensor chain, the rig file written): nothing read from the simulator's parameters."""
    rig = load_rig()
    records = excite_simulator(rig, config)
    chain = choose_sensor_chain(records, stated=SensorFilter(config.sensor.filter_cutoff_hz,
                                                             config.sensor.filter_order))
    return load_rig(str(write_rig_file(rig, identify_records(rig, records, sensor_chain=chain),
                                       out)))


@pytest.mark.parametrize('model, seed', [('table3', seed) for seed in SEEDS]
                         + [('identified', IDENTIFIED_SEED)])
def test_the_estimate_states_its_error_on_the_simulated_rig(model, seed, tmp_path) -> None:
    config = load_sim_config().with_seed(seed)
    rig = load_rig() if model == 'table3' else _identified(config, tmp_path / 'rig.yaml')
    dt = config.step_s
    sensor = SensorFilter(config.sensor.filter_cutoff_hz, config.sensor.filter_order)
    reference = sequencer_reference(rig, preset='paper', wave_established=True)
    # (the plant is the shipped rig's; an identified file changes the estimate's model only)
    free_run = run_batch(load_rig(), config, make_controller('fh_sdre', rig), reference,
                         duration_s=DURATION_S)
    assert not free_run.contact_force_n.any()          # the lumen is empty: the truth is 0
    calibration = calibrate(contact_force_models(rig), rig.channel_names, t_s=free_run.t_s,
                            command_pa=_signed_command(free_run),
                            measured_m=free_run.measured_m, sensor=sensor)

    run = run_batch(load_rig(), config.with_contact('gelatin_regular'), make_controller('pd', rig),
                    reference, duration_s=DURATION_S)
    truth = run.contact_force_n
    # free: nothing pushes now nor over the last second (the estimate's filters lag it)
    lag = int(round(1.0 / dt))
    pushed = np.array([truth[max(i - lag, 0):i + 1].any(axis=0) for i in range(len(truth))])
    free = (run.t_s >= SETTLED_S)[:, None] & ~pushed
    touched = [j for j in range(len(rig.channels)) if truth[:, j].max() > 0.5]
    assert touched and free.sum() > 0.5 * free.size  # (a real squeeze, and free time to judge)

    forces, sds = _replay(contact_force_models(rig, calibration=calibration), run, dt, sensor)
    error = np.abs(forces - truth)[free]
    within_2 = np.mean(error <= 2.0 * sds[free])
    within_3 = np.mean(error <= 3.0 * sds[free])
    assert within_2 >= 0.90 and within_3 >= 0.99, (within_2, within_3)
    if model == 'identified':
        # useful as well as honest: it states well under the admittance's 0.5 N threshold
        # (on Table 3 the pressure path has no lag nor dead time: what the calibration leaves
        # is honest, 0.3-0.4 N, but too wide to yield under the threshold)
        assert np.median(sds[free]) < 0.1, np.median(sds[free])
    # under the sample it reads the push (within the force scale no free run can fix)
    for j in touched:
        pressing = truth[:, j] > 0.5
        assert np.mean(forces[pressing, j]) == pytest.approx(np.mean(truth[pressing, j]),
                                                             rel=0.35)

    raw_forces, raw_sds = _replay(contact_force_models(rig), run, dt, sensor)
    raw_error = np.abs(raw_forces - truth)[free]
    assert np.sqrt(np.mean(raw_error ** 2)) > 2.0 * np.sqrt(np.mean(error ** 2))
    assert np.mean(raw_error <= 2.0 * raw_sds[free]) >= 0.90
