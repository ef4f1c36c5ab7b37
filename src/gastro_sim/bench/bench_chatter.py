#!/usr/bin/env python3
"""Solenoid chatter: line switches per solenoid and tracking RMSE, per law and wave, before and
after the controller's line choice on the reference's force with the rig's minimum dwell
(issue 25 item 6).

A simulated run (gastro_sim's Simulator; its safety core is the actuation node's
:class:`gastro_actuation.safety.SafetyCore`) of the paper's 0.05 Hz wave (sinusoid and
sawtooth) under each law of the registry, with Gaussian noise of 0.1 mm sd added to every
displacement the controller receives (an independent sensor noise, on top of the simulated
VCNL4040's own). Same seed and noise for every variant:

* ``before``: the line by the sign of the force asked (``switching_rule='force'``), no dwell
  (the default until issue 25 item 6);
* ``after``: the default now (engineered profile: ``switching_rule='feedforward'``, the line by
  the force the reference needs, the rig's minimum dwell, 1 s);
* ``net only`` (``--net``): the old line rule with the actuation core's line hysteresis
  (``SafetyConfig.from_rig(line_hysteresis=True)``) as the only guard.

Printed per run: the most line switches of any solenoid in any 1 s window (the solenoid
outputs as the safety core drives them), switches per solenoid per minute, and the RMSE of the
true position against the reference (mm, mean over channels).
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from gastro_actuation.safety import SafetyConfig
from gastro_control.config import ControllerConfig
from gastro_control.controllers import Controller
from gastro_control.registry import LAW_NAMES
from gastro_description.rig import load_rig
from gastro_sim.batch import sequencer_reference, wire_time_s
from gastro_sim.config import load_sim_config
from gastro_sim.simulator import Simulator

#: the issue's figure of a noisy sensor
NOISE_SD_M = 1.0e-4
#: what SafetyConfig.from_rig(line_hysteresis=True) sets (the simulator's core runs without)
HYSTERESIS_FIELDS = ('solenoid_min_dwell_s', 'pressure_switch_min_pa', 'vacuum_switch_min_pa',
                     'line_decision_time_s')
#: the variants compared: (controller's switching rule, controller dwell (None: the rig's),
#: the actuation core's line hysteresis)
VARIANTS = {
    'before': ('force', 0.0, False),
    'after': ('profile', None, False),
    'net only': ('force', 0.0, True),
}


def run(*, variant: str = 'after', duration_s: float, controller: str, seed: int,
        skip_s: float, noise_sd_m: float = NOISE_SD_M, wave: str = '') -> dict[str, float]:
    rule, dwell_s, net = VARIANTS[variant]
    rig = load_rig()
    sim_config = load_sim_config()
    sim = Simulator(rig, sim_config)
    safety = sim.ensemble.safety
    if net:
        rigs = SafetyConfig.from_rig(rig, line_hysteresis=True)
        changes = {name: getattr(rigs, name) for name in HYSTERESIS_FIELDS}
        safety.reconfigure(dataclasses.replace(safety.config, **changes))
    core = Controller(rig, ControllerConfig(switching_rule=rule), active=controller,
                      line_min_dwell_s=dwell_s)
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
            'controller_dwell_s': core.allocator.min_dwell_s,
            'net_dwell_s': safety.config.solenoid_min_dwell_s}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=60.0, help='simulated s')
    parser.add_argument('--skip', type=float, default=10.0, help='s left out at the start')
    parser.add_argument('--controller', action='append', choices=LAW_NAMES,
                        help='a law (repeat; default every law of the registry)')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--wave', action='append', choices=('sinusoid', 'sawtooth'),
                        help='repeat; default both')
    parser.add_argument('--noise', type=float, default=NOISE_SD_M,
                        help='sd (m) of the noise added to the controller input')
    parser.add_argument('--net', action='store_true',
                        help="also the actuation core's line hysteresis alone")
    args = parser.parse_args()
    variants = ['before', 'after'] + (['net only'] if args.net else [])
    print(f'paper wave 0.05 Hz, noise {args.noise * 1e3:g} mm sd on the controller input, '
          f'{args.duration:g} s simulated ({args.skip:g} s skipped), seed {args.seed}; '
          'toggles: most switches of one solenoid in any 1 s (goal <= 1)')
    print(f'{"wave":9s} {"law":10s} {"variant":9s} {"toggles/1s":>10s} {"per min":>8s} '
          f'{"RMSE mm":>8s}')
    for wave in args.wave or ['sinusoid', 'sawtooth']:
        for law in args.controller or list(LAW_NAMES):
            for variant in variants:
                figures = run(variant=variant, duration_s=args.duration, controller=law,
                              seed=args.seed, skip_s=args.skip, noise_sd_m=args.noise,
                              wave=wave)
                print(f'{wave:9s} {law:10s} {variant:9s} {figures["max_per_s"]:10.0f} '
                      f'{figures["per_min"]:8.1f} {figures["rmse_mm"]:8.3f}', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
