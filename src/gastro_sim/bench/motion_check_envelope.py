#!/usr/bin/env python3
"""The actuation's motion check over the envelope: false vents per channel-hour at its corners,
beside the time it takes to vent a real no-motion fault (issue 24: the check vented channels
inside the envelope).

    python src/gastro_sim/bench/motion_check_envelope.py [--minutes 10] [--members 2]

Each region is the simulated plant (config/sim.yaml) at one corner of the envelope the check
must survive (docs/health.md, DESIGN.md section 9): stiffness and damping 0.7 and 1.3 of Table
3, the pneumatic lag 0.05 and 0.15 s, 30 ms of dead time, 0.1 mm sd of unfiltered sensor noise
(the top of the envelope), and the centre. FH-SDRE and PD track the paper's 0.05 Hz sinusoid
(the sawtooth too with ``--sawtooth``), ``--members`` runs per law and region. Every run is
recorded (the batch runner), then its commands (the signed pressure each channel's line is
given) and readings are replayed through a fresh :class:`gastro_actuation.motion_check.MotionCheck`
of each configuration compared: a latch is a false vent (no fault is injected), counted, the
channel released and the replay goes on. ``before``: the margins as they were (main 3dbcf07:
the rig file's ``limits.stiffness_margin``, 20 %, a 1 mm tolerance, the commands taken as the
chamber's pressure, readings pulling the bounds to themselves) under this kernel, whose side
away from the pressure is now the softest bellows' equilibrium (main's own check, whose away
side was twice that: 10 false vents in the same 21 channel-hours, bench/results.md);
``after``: the bounds the check derives now (:meth:`MotionCheckConfig.from_rig`).

Then the faults the check is for, on ma1 at 20 s (FH-SDRE, the softest-slowest and the
stiffest-fastest corners): the regulator vents (a dead line: pressure commanded, none
applied, no motion) and the sensor stuck at its reading: the time from the fault to the
check's latch.

The in-loop check (the simulator's safety core runs the rig file's) is the one derived now:
a latch there vents the channel for the rest of the run, which the replay then counts again
(a vented bellows does not move), so the figures of ``after`` are what the rig would do.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import os
import sys
import time
from functools import partial

import numpy as np

from gastro_actuation.motion_check import MotionCheck, MotionCheckConfig
from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.ensemble_batch import run_ensemble
from gastro_sim.faults import Faults

CHANNEL = 'ma1'
FAULT_AT_S = 20.0
#: how long after the fault the replay looks for the latch
FAULT_WINDOW_S = 10.0
FAULTS = {
    'regulator vents (dead line)': Faults(regulator_failure=frozenset({CHANNEL}),
                                          regulator_failure_mode='vent'),
    'sensor stuck': Faults(stuck=frozenset({CHANNEL})),
}
#: the sd of one reading at this displacement (as the health bench sets the sim's noise)
NOISE_AT_M = 0.006


def regions() -> list[tuple[str, dict[str, float]]]:
    """The 8 corners (stiffness, damping, lag) at 0.1 mm unfiltered noise and 30 ms dead time,
    and the centre."""
    out = [('centre', {'noise_mm': 0.05, 'dead_ms': 15.0, 'lag_s': 0.1, 'stiffness': 1.0,
                       'damping': 1.0})]
    for k, c, lag in itertools.product((0.7, 1.3), (0.7, 1.3), (0.05, 0.15)):
        out.append((f'k{k:g} c{c:g} lag{lag:g}', {'noise_mm': 0.1, 'dead_ms': 30.0,
                                                   'lag_s': lag, 'stiffness': k, 'damping': c}))
    return out


def region_config(base, values: dict[str, float], seed: int):
    calibration = base.sensor
    x = NOISE_AT_M - calibration.offset_m
    counts_per_m = calibration.exponent * (calibration.gain / x) ** calibration.exponent / x
    sensor = dataclasses.replace(base.sensor, noise_counts=values['noise_mm'] * 1e-3
                                 * counts_per_m, noise_fraction=0.0, filter_cutoff_hz=0.0)
    pneumatics = dataclasses.replace(base.pneumatics,
                                     regulator_time_constant_s=values['lag_s'],
                                     regulator_dead_time_s=values['dead_ms'] * 1e-3)
    mismatch = dataclasses.replace(base.mismatch, stiffness_scale=values['stiffness'],
                                   damping_scale=values['damping'])
    return dataclasses.replace(base, sensor=sensor, pneumatics=pneumatics,
                               mismatch=mismatch).with_seed(seed)


def old_config(rig) -> MotionCheckConfig:
    """The check as it was before its bounds were derived (main 3dbcf07): the rig's
    stiffness_margin (20 %) either way, a 1 mm tolerance, the commands taken as the chamber's
    pressure, readings pulling the bounds to themselves."""
    margin, fraction = rig.limits.stiffness_margin, rig.limits.motion_check.expected_fraction
    slowest = (rig.rispa.c_t_ns_per_m * (1.0 + margin)
               / (rig.rispa.k_t_n_per_m * (1.0 - margin)))
    return MotionCheckConfig(
        statics=rig.bellows_statics(), area_m2=rig.effective_areas_m2,
        stiff_scale=1.0 + margin, soft_scale=1.0 - margin, expected_fraction=fraction,
        tolerance_m=1e-3, stuck_time_s=rig.limits.motion_check.stuck_time_s,
        rise_time_constant_s=slowest / fraction, basis=f'stiffness_margin {margin:g}, 1 mm')


def replay(config: MotionCheckConfig, rig, results) -> list[tuple[int, int, float, str]]:
    """Every latch (run, channel, time, reason) of a fresh check fed the runs' commands and
    readings side by side; a latched channel is released at once and the replay goes on."""
    members, channels = len(results), len(rig.channels)
    check = MotionCheck(config, shape=(members, channels))
    t = results[0].t_s
    applied = np.stack([np.clip(r.pressure_cmd_pa + r.vacuum_cmd_pa, rig.limits.vacuum_min_pa,
                                rig.limits.pressure_max_pa) for r in results], axis=1)
    readings = np.stack([r.measured_m for r in results], axis=1)
    previous = np.full((members, channels), np.nan)
    latches = []
    for k in range(len(t)):
        reading = readings[k]
        valid = np.isfinite(reading)
        new = valid & (reading != previous)
        previous = reading
        newly = check.update(float(t[k]), applied[k], reading, valid, new)
        if newly.any():
            for m, c in zip(*np.nonzero(newly)):
                latches.append((int(m), int(c), float(t[k]), check.reason((m, c))))
            check.release(newly)
    return latches


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--minutes', type=float, default=10.0, help='simulated minutes a run')
    parser.add_argument('--members', type=int, default=2, help='runs per law and region')
    parser.add_argument('--sawtooth', action='store_true', help='the sawtooth as well')
    options = parser.parse_args(argv)
    rig = load_rig()
    base = load_sim_config()
    configs = {'before': old_config(rig), 'after': MotionCheckConfig.from_rig(rig)}
    for name, config in configs.items():
        print(f'{name}: {config.describe()}')
    waves = ['sinusoid'] + (['sawtooth'] if options.sawtooth else [])
    laws = [partial(make_controller, name, config=ControllerConfig())
            for name in ('fh_sdre', 'pd')]
    duration_s = options.minutes * 60.0
    print(f'motion check over the envelope: {len(regions())} regions x {len(waves)} wave(s) x '
          f'2 laws x {options.members} runs x {duration_s:.0f} s; load average '
          f'{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores')
    header = (f'{"region":<20} {"wave":<9} {"ch-hours":>8} ' + ' '.join(
        f'{name + " vents":>13} {"per ch-h":>8}' for name in configs))
    print(header)
    print('-' * len(header))
    totals = {name: 0 for name in configs}
    hours = 0.0
    began = time.monotonic()
    examples: dict[str, list[str]] = {name: [] for name in configs}
    for (region, values), wave in itertools.product(regions(), waves):
        reference = sequencer_reference(rig, wave=wave)
        members = 2 * options.members
        sims = [region_config(base, values, seed=300 + m) for m in range(members)]
        results = run_ensemble(rig, sims, [laws[m % 2] for m in range(members)], reference,
                               duration_s=duration_s)
        channel_hours = members * len(rig.channels) * duration_s / 3600.0
        hours += channel_hours
        cells = []
        for name, config in configs.items():
            latches = replay(config, rig, results)
            totals[name] += len(latches)
            examples[name] += [f'{region} {wave} run {m} {rig.channel_names[c]} at {t:.1f} s: '
                               f'{why}' for m, c, t, why in latches[:1]]
            cells.append(f'{len(latches):>13d} {len(latches) / channel_hours:>8.2f}')
        print(f'{region:<20} {wave:<9} {channel_hours:>8.2f} ' + ' '.join(cells), flush=True)
    print('-' * len(header))
    print(f'{"all":<30} {hours:>8.2f} ' + ' '.join(
        f'{totals[name]:>13d} {totals[name] / hours:>8.2f}' for name in configs))
    for name in configs:
        if totals[name] == 0:
            bound = 3.0 / hours      # 95 % upper bound of a Poisson rate with none seen
            print(f'{name}: no false vent in {hours:.1f} channel-hours: rate below '
                  f'{bound:.3f} per channel-hour ({bound * 24:.2f} per channel-day) at 95 %')
        for text in examples[name][:4]:
            print(f'  {name} e.g. {text}')
    print(f'({time.monotonic() - began:.0f} s wall)')

    print()
    print(f'faults on {CHANNEL} at {FAULT_AT_S:g} s (FH-SDRE): time from the fault to the latch')
    fault_header = f'{"fault":<28} {"region":<20} ' + ' '.join(f'{name:>9}' for name in configs)
    print(fault_header)
    print('-' * len(fault_header))
    missed = 0
    corners = [region for region in regions() if region[0] in ('k0.7 c1.3 lag0.15',
                                                                'k1.3 c0.7 lag0.05')]
    for (fault_name, fault), (region, values) in itertools.product(FAULTS.items(), corners):
        result = run_batch(rig, region_config(base, values, seed=7),
                           make_controller('fh_sdre', rig, ControllerConfig()),
                           sequencer_reference(rig, wave='sinusoid'),
                           duration_s=FAULT_AT_S + FAULT_WINDOW_S,
                           fault_schedule=[(FAULT_AT_S, fault)])
        cells = []
        for name, config in configs.items():
            latches = [t for m, c, t, _ in replay(config, rig, [result])
                       if rig.channel_names[c] == CHANNEL and t >= FAULT_AT_S]
            if latches:
                cells.append(f'{latches[0] - FAULT_AT_S:>8.2f}s')
            else:
                cells.append(f'{"missed":>9}')
                missed += name == 'after'
        print(f'{fault_name:<28} {region:<20} ' + ' '.join(cells), flush=True)
    print(f'faults missed by the derived check: {missed}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
