"""Admittance around a law on a sample in the simulated lumen: contact force and tracking.

For each sample preset and each law, three closed loops on the simulator (60 s of the paper's
wave with every channel's wave established, window 20-60 s): the law alone; the law with the
admittance shaper fed the simulator's TRUE contact force (what a measured force channel gives);
the law with the shaper fed the contact-force ESTIMATE (no force sensor; Table 3, since the
shipped rig file identifies no channel). Printed per loop, over the channels the sample
touches: mean contact force (truth), time above the threshold, tracking RMSE outside contact
(against the unshaped reference, where the truth force is at or below the threshold), and each
against the law alone as a ratio.

    python src/gastro_sim/bench/admittance_contact.py [--samples gelatin_regular ...]
        [--laws fh_sdre pd] [--duration 60]
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from gastro_control.admittance import AdmittanceParameters, AdmittanceShaper
from gastro_control.channel_model import SensorFilter
from gastro_control.contact_force import ContactForceEstimator, contact_force_models
from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_sim.batch import sequencer_reference
from gastro_sim.batch_result import wire_time_s
from gastro_sim.config import load_sim_config
from gastro_sim.simulator import Simulator


def run(rig, config, law: str, mode: str, duration_s: float, parameters: AdmittanceParameters):
    sim = Simulator(rig, config)
    controller = make_controller(law, rig)
    reference = sequencer_reference(rig, preset='paper', wave_established=True)
    estimator = ContactForceEstimator(
        contact_force_models(rig), nominal_dt_s=config.step_s,
        sensor=SensorFilter(config.sensor.filter_cutoff_hz, config.sensor.filter_order))
    shaper = AdmittanceShaper(len(rig.channels), parameters)
    sensed = np.array([channel.sensed_rispa - 1 for channel in rig.channels])
    rows = []
    previous = None
    true_force = np.zeros(len(rig.channels))
    commands = np.zeros(len(rig.channels))
    for _ in range(int(round(duration_s / config.step_s))):
        t = sim.t_s
        stamp = wire_time_s(t)
        measured, available = sim.wire_positions()
        tick_dt = 0.0 if previous is None else stamp - previous
        previous = stamp
        ref = reference(stamp)
        estimate = estimator.update(stamp, tick_dt, commands, np.where(available, measured,
                                                                       np.nan))
        if mode == 'alone':
            shaped = ref
        else:
            force = true_force if mode == 'truth' else estimate.force_n
            shaped = shaper.update(stamp, tick_dt, ref, force)
        out = controller.update(stamp, tick_dt, measured, shaped,
                                sample_times_s=np.where(available, stamp, np.nan))
        commands = np.where(out.pressure_cmd_pa > 0.0, out.pressure_cmd_pa, out.vacuum_cmd_pa)
        sim.step(t, config.step_s, out.pressure_cmd_pa, out.vacuum_cmd_pa)
        true_force = sim.true_state().contact_force_n[sensed]
        rows.append((t, *ref.position_m, *measured, *true_force))
    return np.array(rows)


def figures(rows: np.ndarray, channels: list[int], count: int, threshold_n: float,
            start_s: float) -> tuple[float, float, float]:
    t = rows[:, 0]
    inside = t >= start_s
    dt = float(np.median(np.diff(t)))
    reference = rows[inside, 1:1 + count][:, channels]
    measured = rows[inside, 1 + count:1 + 2 * count][:, channels]
    force = rows[inside, 1 + 2 * count:1 + 3 * count][:, channels]
    mean_force = float(np.mean(np.maximum(force, 0.0)))
    above_s = float(np.mean(np.sum(force > threshold_n, axis=0) * dt))
    outside = force <= threshold_n
    error = (measured - reference)[outside]
    rmse_mm = float(np.sqrt(np.mean(error ** 2)) * 1e3) if error.size else math.nan
    return mean_force, above_s, rmse_mm


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--samples', nargs='+',
                        default=['gelatin_regular', 'gelatin_irregular', 'balloon'])
    parser.add_argument('--laws', nargs='+', default=['fh_sdre', 'pd'])
    parser.add_argument('--duration', type=float, default=60.0)
    parser.add_argument('--window-start', type=float, default=20.0)
    args = parser.parse_args(argv)
    rig = load_rig()
    parameters = AdmittanceParameters()
    names = rig.channel_names
    print(f'admittance: threshold {parameters.force_threshold_n} N, K '
          f'{parameters.stiffness_n_per_m:g} N/m, B {parameters.damping_ns_per_m:g} N.s/m, M '
          f'{parameters.mass_kg:g} kg; {args.duration:g} s, window from {args.window_start:g} s')
    print(f'{"sample":<18} {"law":<8} {"loop":<9} {"mean F (N)":>10} {"x alone":>8} '
          f'{"above (s)":>9} {"x alone":>8} {"RMSE out (mm)":>13} {"x alone":>8} {"wall s":>7}')
    for sample_name in args.samples:
        config = load_sim_config().with_contact(sample_name)
        sample = config.contact.selected()
        touched = sorted({index for index, channel in enumerate(rig.channels)
                          if set(channel.rispas) & set(sample.rispas)})
        for law in args.laws:
            baseline = None
            for mode in ('alone', 'truth', 'estimate'):
                started = time.monotonic()
                rows = run(rig, config, law, mode, args.duration, parameters)
                mean_force, above_s, rmse_mm = figures(rows, touched, len(names),
                                                       parameters.force_threshold_n,
                                                       args.window_start)
                if baseline is None:
                    baseline = (mean_force, above_s, rmse_mm)
                ratio = [value / base if base else math.nan
                         for value, base in zip((mean_force, above_s, rmse_mm), baseline)]
                print(f'{sample_name:<18} {law:<8} {mode:<9} {mean_force:>10.3f} '
                      f'{ratio[0]:>8.2f} {above_s:>9.1f} {ratio[1]:>8.2f} {rmse_mm:>13.3f} '
                      f'{ratio[2]:>8.2f} {time.monotonic() - started:>7.1f}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
