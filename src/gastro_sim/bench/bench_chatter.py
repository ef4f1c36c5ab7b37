#!/usr/bin/env python3
"""Solenoid chatter: line switches per solenoid and tracking RMSE, without and with the line
hysteresis of the safety core (issue 25).

A simulated run (gastro_sim's Simulator; its safety core is the actuation node's
:class:`gastro_actuation.safety.SafetyCore`) of the paper's 0.05 Hz wave (``--wave``) under
the default controller, with Gaussian noise of 0.1 mm sd added to every displacement the
controller receives (an independent sensor noise, on top of the simulated VCNL4040's own).
Twice with the same seed and noise: the core as it runs by default (every demand switches at
once) and with the rig's line hysteresis (``SafetyConfig.from_rig(line_hysteresis=True)``: the
dwell from the valve's switching time, the decision over that dwell, the regulators' lower
ends). Printed per run: the most line switches of any solenoid in any 1 s window, switches per
solenoid per minute, and the RMSE of the true position against the reference (mm, mean over
channels).
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from gastro_actuation.safety import SafetyConfig
from gastro_control.config import ControllerConfig
from gastro_control.controllers import Controller
from gastro_description.rig import load_rig
from gastro_sim.batch import sequencer_reference, wire_time_s
from gastro_sim.config import load_sim_config
from gastro_sim.simulator import Simulator

#: the issue's figure of a noisy sensor
NOISE_SD_M = 1.0e-4
#: what SafetyConfig.from_rig(line_hysteresis=True) sets (the simulator's core runs without)
HYSTERESIS_FIELDS = ('solenoid_min_dwell_s', 'pressure_switch_min_pa', 'vacuum_switch_min_pa',
                     'line_decision_time_s')


def run(*, hysteresis: bool, duration_s: float, controller: str, seed: int,
        skip_s: float, decision_s: float | None = None,
        noise_sd_m: float = NOISE_SD_M, wave: str = '') -> dict[str, float]:
    rig = load_rig()
    sim_config = load_sim_config()
    sim = Simulator(rig, sim_config)
    safety = sim.ensemble.safety
    if hysteresis:
        rigs = SafetyConfig.from_rig(rig, line_hysteresis=True)
        changes = {name: getattr(rigs, name) for name in HYSTERESIS_FIELDS}
        if decision_s is not None:
            changes['line_decision_time_s'] = decision_s
        safety.reconfigure(dataclasses.replace(safety.config, **changes))
    core = Controller(rig, ControllerConfig(), active=controller)
    reference = sequencer_reference(rig, wave=wave, preset='paper', wave_established=True)
    rng = np.random.default_rng(seed)
    dt = sim_config.step_s
    steps = int(round(duration_s / dt))
    channels = len(rig.channels)
    line = np.zeros((steps, channels), dtype=bool)
    error = np.zeros((steps, channels))
    previous = None
    for k in range(steps):
        t_k = sim.t_s
        stamp = wire_time_s(t_k)
        measured, available = sim.wire_positions()
        noisy = measured + rng.normal(0.0, noise_sd_m, channels)
        ref = reference(stamp)
        out = core.update(stamp, 0.0 if previous is None else stamp - previous, noisy, ref,
                          sample_times_s=np.where(available, stamp, np.nan))
        previous = stamp
        true_m, _ = sim.true_positions()
        error[k] = true_m - ref.position_m
        sim.step(t_k, dt, out.pressure_cmd_pa, out.vacuum_cmd_pa)
        line[k] = safety.output_arrays()[2][0]
    keep = slice(int(round(skip_s / dt)), steps)
    toggles = np.diff(line[keep].astype(int), axis=0) != 0
    per_second = int(round(1.0 / dt))
    window = np.array([np.convolve(toggles[:, c], np.ones(per_second), mode='valid').max()
                       for c in range(channels)])
    minutes = (steps - keep.start) * dt / 60.0
    return {'max_per_s': float(window.max()),
            'per_min': float(toggles.sum(axis=0).mean() / minutes),
            'rmse_mm': float(np.sqrt((error[keep] ** 2).mean(axis=0)).mean() * 1e3),
            'dwell_s': safety.config.solenoid_min_dwell_s,
            'decision_s': safety.config.line_decision_time_s}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=60.0, help='simulated s')
    parser.add_argument('--skip', type=float, default=10.0, help='s left out at the start')
    parser.add_argument('--controller', default='fh_sdre')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--wave', default='', help="sinusoid or sawtooth ('': the preset's)")
    parser.add_argument('--noise', type=float, default=NOISE_SD_M,
                        help='sd (m) of the noise added to the controller input')
    parser.add_argument('--decision', type=float, default=None,
                        help="line decision time (s; default the rig's)")
    args = parser.parse_args()
    print(f'paper wave 0.05 Hz {args.wave or "(preset)"}, {args.controller}, noise '
          f'{args.noise * 1e3:g} mm sd on the controller input, {args.duration:g} s '
          f'simulated ({args.skip:g} s skipped)')
    for hysteresis in (False, True):
        figures = run(hysteresis=hysteresis, duration_s=args.duration,
                      controller=args.controller, seed=args.seed, skip_s=args.skip,
                      decision_s=args.decision, noise_sd_m=args.noise, wave=args.wave)
        name = 'with line hysteresis' if hysteresis else 'without hysteresis'
        print(f'{name:22s} dwell {figures["dwell_s"]:g} s, decision {figures["decision_s"]:g} '
              f's: most switches of one solenoid in '
              f'1 s {figures["max_per_s"]:.0f} (goal <= 1), {figures["per_min"]:.1f} per '
              f'solenoid per minute, tracking RMSE {figures["rmse_mm"]:.3f} mm')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
