#!/usr/bin/env python3
"""The health checks' false alarms per channel-day over the envelope, beside the detection time
of each injected fault (``make bench`` runs it; issue 24, docs/health.md).

    python src/gastro_sim/bench/health_false_alarms.py [--hours 24] [--members 16]
                                                       [--fault-regions centre,A,P]
                                                       [--identified centre,A,P]

The envelope (docs/health.md, issue 24): sensor noise 0.005-0.1 mm sd, quantization up to
0.02 mm, dead time 0-30 ms, pneumatic lag 0.05-0.15 s, stiffness and damping +-30 % of Table 3,
coupling between neighbouring rings (the plant's 60 N/m and 40 N s/m in every region), food
0-80 ml, controller ticks up to 20 ms late. Each region is the simulated plant (config/sim.yaml:
the truth differs from the controllers' model by stiffening, viscoelasticity, friction, the
effective area, a 5 % spread per bellows; the rig-like effects are off, so the runs are
compiled; the rig-like plant is the batch runs' of docs/health.md) with the factors at one
corner of a 16-run two-level fractional design over the eight factors (resolution IV: every
main effect clear of every two-factor interaction), or at the centre; half the corners publish
the sensor unfiltered (the independent plants of the issue), half through the sensors node's
10 Hz low-pass.

A channel the actuation has vented (its motion check latched it: the chamber sits at 0 Pa while
the controller commands a pressure) really does not respond: a no-response finding there is
true, and is counted apart ("vented"), not as a false alarm.

Each region runs ``--members`` closed loops (FH-SDRE and PD, a seed each) in one ensemble
(gastro_sim.ensemble_batch), so that the regions together make ``--hours`` simulated hours;
the health monitor (gastro_control.health, reaction ``report``: it changes no command, so the
run is the same as the monitor in the loop) then scans each run as the controller node would
see it: the readings quantized to the region's step, and the ticks late by up to the region's
lateness (half the ticks late by a uniform 0..max; a late tick reads the latest sample before
it, so samples repeat and spacing varies). Quantization and lateness act on the monitor's view
only: the controller ran on time on the unquantized stream (stated, not hidden). The clean
runs are scanned without the contact gate (gastro_control.contact_gate; no sample is in the
lumen): the gate only ever turns a short finding into a contact notice, so without it the false
dangers counted are an upper bound of the node's, and the scan takes ~40 % less time (the gate
runs the contact-force estimator on every tick). The fault runs keep it, as the node has it.
A danger raised is a false alarm (no fault is injected); it is counted and cleared, and the scan
goes on. Notices (noise burst) are counted apart: they are reported, never held.

Then each fault (stuck sensor, regulator vented = no response, leak, regulator passing its
supply = runaway) is injected on ma1 at 20 s in the named regions (FH-SDRE), and the time from
the fault to the first danger on ma1 is printed beside the stated budget (stuck 2 s, no
response and leak 3 s, runaway 1 s). The wave is established at the start (``--fault-wave
established``, every ring driven from 0 s, as the fault tests run it): the fault strikes a
channel that has been running for 20 s, whose own response the monitor has learned
(gastro_control.response_model). ``--fault-wave starting`` starts the wave at 0 s, as the clean
runs do: ma1 is first driven at about 20 s, when the fault strikes, and nothing is learned.

Calibrated, as a lab runs it (``--identified``): each named region's plant is excited with the
exciter core and identified (gastro_sim.identify_truth.excite_simulator, gastro_control.identify,
the sensor chain stated as a lab states it), the rig file identify writes is loaded as the
controller node loads it (measured noise and quantization; k, c, lag, dead time and their 95 %
intervals, which narrow the monitor's bounds: gastro_control.model_bounds), and the region is
run again on it: ``--identified-hours`` of clean runs scanned for false alarms (the narrower
bounds must keep the rate), and every fault with its detection time.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import tempfile
import time
from functools import partial
from pathlib import Path

import numpy as np

from gastro_control.channel_model import SensorFilter
from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.health import DANGERS, HealthMonitor
from gastro_control.identify import choose_sensor_chain, identify_records, write_rig_file
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.ensemble_batch import run_ensemble
from gastro_sim.faults import Faults
from gastro_sim.identify_truth import excite_simulator

CHANNEL = 'ma1'
FAULT_AT_S = 20.0
BUDGET_S = {'stuck sensor': 2.0, 'no response (regulator vents)': 3.0,
            'no response (regulator stuck)': 3.0, 'leak': 3.0,
            'runaway (regulator passes supply)': 1.0}
#: the findings each fault may be named as (a stuck regulator holds the pressure it had, which
#: pushes on against commands that ask for less: no response, or a runaway where it pushes on)
NAMED = {'stuck sensor': ('stuck_sensor',),
         'no response (regulator vents)': ('no_response',),
         'no response (regulator stuck)': ('no_response', 'runaway'),
         'leak': ('leak', 'no_response'),
         'runaway (regulator passes supply)': ('runaway',)}
FAULTS = {
    'stuck sensor': Faults(stuck=frozenset({CHANNEL})),
    'no response (regulator vents)': Faults(regulator_failure=frozenset({CHANNEL}),
                                            regulator_failure_mode='vent'),
    'no response (regulator stuck)': Faults(regulator_failure=frozenset({CHANNEL}),
                                            regulator_failure_mode='stuck'),
    'leak': Faults(leak=frozenset({CHANNEL}), leak_time_constant_s=0.05),
    'runaway (regulator passes supply)': Faults(regulator_failure=frozenset({CHANNEL}),
                                                regulator_failure_mode='supply'),
}
#: factor: (low, high, centre)
FACTORS = {
    'noise_mm': (0.005, 0.1, 0.03),
    'quant_mm': (0.0, 0.02, 0.01),
    'dead_ms': (0.0, 30.0, 15.0),
    'lag_s': (0.05, 0.15, 0.1),
    'stiffness': (0.7, 1.3, 1.0),
    'damping': (0.7, 1.3, 1.0),
    'food_ml': (0.0, 80.0, 40.0),
    'late_ms': (0.0, 20.0, 10.0),
}
#: where the sim's noise is set: the sd of one reading at this displacement, neutral (the counts
#: curve makes a count worth more toward the far end, so the runs' noise is printed as run)
NOISE_AT_M = 0.006
#: published sd / raw sd through the 10 Hz second-order low-pass at 200 Hz (its noise bandwidth
#: 1.11 x 10 Hz of the 100 Hz Nyquist band)
FILTER_NOISE_FACTOR = math.sqrt(1.11 * 10.0 / 100.0)
SCAN_BLOCK_S = 10.0
#: what a channel the actuation vented truly shows (a runaway there would be false)
VENTED_FINDINGS = ('no_response', 'leak')


def design() -> list[tuple[str, dict[str, float], bool]]:
    """The centre and the 16 corners (2^(8-4), generators E=BCD, F=ACD, G=ABC, H=ABD)."""
    names = list(FACTORS)
    regions = [('centre', {k: v[2] for k, v in FACTORS.items()}, True)]
    for index in range(16):
        a, b, c, d = (1 if index >> bit & 1 else -1 for bit in range(4))
        signs = [a, b, c, d, b * c * d, a * c * d, a * b * c, a * b * d]
        values = {name: FACTORS[name][0 if sign < 0 else 1] for name, sign in zip(names, signs)}
        regions.append((chr(ord('A') + index), values, index % 2 == 0))
    return regions


def region_config(base, values: dict[str, float], filtered: bool, rig, seed: int):
    calibration = base.sensor
    x = NOISE_AT_M - calibration.offset_m
    counts_per_m = calibration.exponent * (calibration.gain / x) ** calibration.exponent / x
    raw_sd_m = values['noise_mm'] * 1e-3 / (FILTER_NOISE_FACTOR if filtered else 1.0)
    sensor = dataclasses.replace(base.sensor, noise_counts=raw_sd_m * counts_per_m,
                                 noise_fraction=0.0,
                                 filter_cutoff_hz=base.sensor.filter_cutoff_hz if filtered
                                 else 0.0)
    pneumatics = dataclasses.replace(base.pneumatics,
                                     regulator_time_constant_s=values['lag_s'],
                                     regulator_dead_time_s=values['dead_ms'] * 1e-3)
    mismatch = dataclasses.replace(base.mismatch, stiffness_scale=values['stiffness'],
                                   damping_scale=values['damping'])
    config = dataclasses.replace(base, sensor=sensor, pneumatics=pneumatics, mismatch=mismatch)
    return config.with_food(values['food_ml'] * 1e-6).with_seed(seed)


def monitor_view(results, values: dict[str, float], rng: np.random.Generator):
    """What the controller node's monitor sees of runs side by side (one wide rig's columns):
    the readings quantized to the region's step, the ticks late by up to its lateness."""
    t = results[0].t_s
    measured = np.hstack([result.measured_m for result in results])
    pressure = np.hstack([result.pressure_cmd_pa for result in results])
    vacuum = np.hstack([result.vacuum_cmd_pa for result in results])
    q = values['quant_mm'] * 1e-3
    if q > 0.0:
        measured = q * np.round(measured / q)
    late_max = values['late_ms'] * 1e-3
    if late_max <= 0.0:
        return t, measured, pressure, vacuum, None
    late = np.where(rng.random(len(t)) < 0.5, rng.uniform(0.0, late_max, len(t)), 0.0)
    tick = np.maximum.accumulate(t + late)
    # a late tick reads the latest sample before it (a sample may be read twice)
    read = np.clip(np.searchsorted(t, tick, side='right') - 1, 0, len(t) - 1)
    stamps = np.broadcast_to(t[read][:, None], measured.shape)
    return tick, measured[read], pressure, vacuum, stamps


def vented_by_actuation(results, column: int, t_s: float) -> bool:
    """Whether the channel's chamber sat at ~0 Pa through the half second before ``t_s`` (the
    window the finding was made on) while the controller commanded a pressure: the actuation
    (its motion check) had vented it, so a no-response finding there is true, not a false alarm
    (counted apart)."""
    channels = results[0].chamber_pressure_pa.shape[1]
    result, j = results[column // channels], column % channels
    window = (result.t_s > t_s - 0.5) & (result.t_s <= t_s)
    commanded = np.abs(result.pressure_cmd_pa[window, j] + result.vacuum_cmd_pa[window, j])
    return bool(np.abs(result.chamber_pressure_pa[window, j]).max() < 2000.0
                and commanded.mean() > 20000.0)


def scan(rig, view, results) -> tuple[np.ndarray, int, int, list[str]]:
    """Dangers per column (counted and cleared per block), notices, true findings on channels
    the actuation had vented, and the first few texts."""
    tick, measured, pressure, vacuum, stamps = view
    monitor = HealthMonitor(rig, reaction='report', contact_gate=False)
    scan.monitor = monitor
    dangers = np.zeros(len(rig.channel_names), dtype=int)
    notices = 0
    vented = 0
    texts: list[str] = []
    scan.peak = 0.0
    block = int(round(SCAN_BLOCK_S / float(np.median(np.diff(tick)))))
    for start in range(0, len(tick), block):
        part = slice(start, start + block)
        raised = monitor.observe_block(tick[part], measured[part], pressure[part], vacuum[part],
                                       sample_times_s=None if stamps is None else stamps[part])
        for name, finding in raised:
            column = rig.channel_names.index(name)
            if finding.fault in VENTED_FINDINGS and vented_by_actuation(results, column,
                                                                        finding.since_s):
                vented += 1
            elif finding.fault in DANGERS:
                dangers[column] += 1
                if len(texts) < 3:
                    texts.append(f'{name} {finding.since_s:.1f} s {finding.text}')
            else:
                notices += 1
        if monitor.flagged.any():
            monitor.reset()
    scan.peak = float(monitor.residual_peak.max())
    scan.runaway_peak = float(monitor.runaway.peak.max())
    scan.learned_peak = float(monitor.response.peak.max())
    return dangers, notices, vented, texts


def noise_sd_mm(results) -> float:
    """The readings' noise as run: sd of (measured - true) less its 1 s running mean, mm."""
    figures = []
    for result in results:
        error = result.measured_m - result.true_m
        width = int(round(1.0 / float(np.median(np.diff(result.t_s)))))
        kernel = np.ones(width) / width
        for j in range(error.shape[1]):
            smooth = np.convolve(error[:, j], kernel, mode='same')
            figures.append(np.std((error[:, j] - smooth)[width:-width]))
    return float(np.median(figures)) * 1e3


def identified_rig(rig, config, directory: Path, region: str):
    """Excite the region's plant, identify it as a lab does and load the rig file identify
    writes (the sensor chain stated: the lab knows its sensors node's filter)."""
    records = excite_simulator(rig, config)
    chain = choose_sensor_chain(records, stated=SensorFilter(config.sensor.filter_cutoff_hz,
                                                             config.sensor.filter_order))
    identification = identify_records(rig, records, sensor_chain=chain)
    return load_rig(write_rig_file(rig, identification, directory / f'identified_{region}.yaml'))


CLEAN_HEADER = (f'{"region":<7} {"rig":<10} {"noise":>6} {"quant":>5} {"dead":>4} {"lag":>5} '
                f'{"k":>4} {"c":>4} {"food":>4} {"late":>4} {"filt":>4} {"noise run":>9} '
                f'{"ch-days":>7} {"dangers":>7} {"per ch-day":>10} {"notices/ch-day":>14} '
                f'{"vented":>6} {"peak d/bound":>12} {"runaway peak":>12} {"learned peak":>12}')


def clean_rows(rig_for, regions, base, duration_s: float, members: int, laws, reference, rng,
               label: str) -> tuple[float, int, int, float, list[str]]:
    """Scan each region's clean runs; print a row each. Returns channel-days, false dangers,
    vented, the worst rate and the first texts."""
    from gastro_sim.ensemble_batch import wide_rig
    total_days, total_dangers, total_vented, worst = 0.0, 0, 0, 0.0
    all_texts = []
    for name, values, filtered in regions:
        rig = rig_for(name)
        configs = [region_config(base, values, filtered, rig, seed=100 + m)
                   for m in range(members)]
        factories = [laws[m % 2] for m in range(members)]
        results = run_ensemble(rig, configs, factories, reference, duration_s=duration_s)
        wide = wide_rig(rig, len(results))
        dangers, notices, vented, texts = scan(wide, monitor_view(results, values, rng),
                                               results)
        total_vented += vented
        all_texts += [f'{name} ({label}): {text}' for text in texts]
        days = len(results) * len(rig.channels) * duration_s / 86400.0
        rate = dangers.sum() / days
        total_days += days
        total_dangers += int(dangers.sum())
        worst = max(worst, rate)
        print(f'{name:<7} {label:<10} {values["noise_mm"]:>6.3f} {values["quant_mm"]:>5.2f} '
              f'{values["dead_ms"]:>4.0f} {values["lag_s"]:>5.2f} {values["stiffness"]:>4.1f} '
              f'{values["damping"]:>4.1f} {values["food_ml"]:>4.0f} {values["late_ms"]:>4.0f} '
              f'{"yes" if filtered else "no":>4} {noise_sd_mm(results):>7.4f}mm '
              f'{days:>7.2f} {int(dangers.sum()):>7d} {rate:>10.3f} '
              f'{notices / days:>14.3f} {vented:>6d} {scan.peak:>12.2f} '
              f'{scan.runaway_peak:>12.2f} {scan.learned_peak:>12.2f}', flush=True)
    return total_days, total_dangers, total_vented, worst, all_texts


FAULT_HEADER = (f'{"fault":<34} {"region":<7} {"rig":<10} {"detected":>9} {"budget":>7} '
                f'{"ratio":>6}  finding')


def fault_rows(rig, region: str, values, filtered: bool, base, reference,
               label: str) -> tuple[int, int]:
    """Inject each fault on CHANNEL at FAULT_AT_S in the region, on ``rig``; print a row each.
    Returns (cases, within budget and named as the fault)."""
    good = 0
    for fault_name, fault in FAULTS.items():
        config = region_config(base, values, filtered, rig, seed=7)
        result = run_batch(rig, config, make_controller('fh_sdre', rig, ControllerConfig()),
                           reference, duration_s=FAULT_AT_S + 6.0,
                           fault_schedule=[(FAULT_AT_S, fault)])
        view = monitor_view([result], values, np.random.default_rng(7))
        monitor = HealthMonitor(rig, reaction='report')
        tick, measured, pressure, vacuum, stamps = view
        monitor.observe_block(tick, measured, pressure, vacuum, sample_times_s=stamps)
        before = [e for e in monitor.events if e[0] < FAULT_AT_S and e[2] in DANGERS
                  and not (e[2] in VENTED_FINDINGS and vented_by_actuation(
                      [result], rig.channel_names.index(e[1]), e[0]))]
        mine = [e for e in monitor.events if e[1] == CHANNEL and e[0] >= FAULT_AT_S
                and e[2] in DANGERS]
        budget = BUDGET_S[fault_name]
        lead = f'{fault_name:<34} {region:<7} {label:<10}'
        if vented_by_actuation([result], rig.channel_names.index(CHANNEL), FAULT_AT_S):
            print(f'{lead} {"-":>9} {budget:>6.1f}s {"-":>6}  '
                  f'{CHANNEL} already vented by the actuation before the fault', flush=True)
            continue
        if mine and not before:
            latency = mine[0][0] - FAULT_AT_S
            named = mine[0][2] in NAMED[fault_name]
            good += latency <= budget and named
            print(f'{lead} {latency:>8.2f}s {budget:>6.1f}s {latency / budget:>6.2f}  '
                  f'{mine[0][2]}{"" if named else " (misnamed)"}', flush=True)
        else:
            print(f'{lead} {"missed":>9} {budget:>6.1f}s {"-":>6}  {monitor.events[:3]}',
                  flush=True)
    return len(FAULTS), good


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--hours', type=float, default=24.0,
                        help='simulated hours of clean runs in all (default 24; 0: none)')
    parser.add_argument('--members', type=int, default=16, help='runs per region (default 16)')
    parser.add_argument('--regions', default='',
                        help='run only these regions of the design (default: all)')
    parser.add_argument('--fault-regions', default='centre,A,P',
                        help='regions the faults are injected in (default centre,A,P)')
    parser.add_argument('--identified', default='centre,A,P',
                        help='regions identified and run again on the rig file identify wrote '
                             '(default centre,A,P; empty: none)')
    parser.add_argument('--identified-hours', type=float, default=0.5,
                        help='simulated hours of clean runs per identified region (default 0.5)')
    parser.add_argument('--fault-rigs', default='shipped,identified',
                        help='the rig files the faults run on (default shipped,identified)')
    parser.add_argument('--fault-wave', choices=('established', 'starting'),
                        default='established',
                        help='the fault runs\' wave: established at 0 s (every ring driven '
                             'from the start; default) or starting at 0 s (ma1 first driven at '
                             'about the fault\'s time)')
    options = parser.parse_args(argv)
    rig = load_rig()
    base = load_sim_config()
    regions = design()
    by_name = {name: (values, filtered) for name, values, filtered in regions}
    if options.regions:
        regions = [region for region in regions if region[0] in options.regions.split(',')]
    reference = sequencer_reference(rig, wave='sinusoid')
    laws = [partial(make_controller, name, config=ControllerConfig())
            for name in ('fh_sdre', 'pd')]
    began = time.monotonic()
    rng = np.random.default_rng(24)
    if options.hours > 0:
        duration_s = options.hours * 3600.0 / len(regions) / options.members
        print(f'health false alarms over the envelope: {len(regions)} regions x '
              f'{options.members} runs x {duration_s:.0f} s = {options.hours:g} simulated '
              f'hours (FH-SDRE and PD) on the rig file as shipped (no measured noise, no '
              f'intervals); load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores')
        print(CLEAN_HEADER)
        print('-' * len(CLEAN_HEADER))
        days, dangers, vented, worst, texts = clean_rows(
            lambda _name: rig, regions, base, duration_s, options.members, laws, reference,
            rng, 'shipped')
        print(f'all regions: {days:.1f} channel-days, {dangers} false dangers = '
              f'{dangers / days:.3f} per channel-day (stated: <= 1 per channel per 24 h in '
              f'every region; worst region {worst:.3f}); {time.monotonic() - began:.0f} s wall')
        print(f'vented: {vented} true no-response findings on channels the actuation had '
              'vented (its motion check latched them; not counted as false alarms)')
        for text in texts:
            print(f'  false danger: {text}')
        print()
    identified = {}
    names = [name for name in options.identified.split(',') if name]
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            values, filtered = by_name[name]
            start = time.monotonic()
            config = region_config(base, values, filtered, rig, seed=3)
            identified[name] = identified_rig(rig, config, Path(tmp), name)
            model = identified[name].channel(CHANNEL).identified
            print(f'identified region {name} ({time.monotonic() - start:.0f} s): {CHANNEL} '
                  f'k {model.k_t_n_per_m:.0f} +- {model.half_width("k_t_n_per_m"):.1f} N/m, '
                  f'c {model.c_t_ns_per_m:.0f} +- {model.half_width("c_t_ns_per_m"):.1f} N s/m, '
                  f'lag {model.lag_s * 1e3:.0f} ms, dead {model.dead_time_s * 1e3:.0f} ms, '
                  f'noise {model.noise_sd_m * 1e3:.4f} mm', flush=True)
    if identified and options.identified_hours > 0:
        chosen = [region for region in design() if region[0] in identified]
        duration_s = options.identified_hours * 3600.0 / options.members
        print(f'\nthe same on the rig file identify wrote for each region: {len(chosen)} '
              f'regions x {options.members} runs x {duration_s:.0f} s')
        print(CLEAN_HEADER)
        print('-' * len(CLEAN_HEADER))
        days, dangers, vented, worst, texts = clean_rows(
            identified.__getitem__, chosen, base, duration_s, options.members, laws,
            reference, rng, 'identified')
        print(f'identified regions: {days:.2f} channel-days, {dangers} false dangers = '
              f'{dangers / days:.3f} per channel-day; {vented} vented')
        for text in texts:
            print(f'  false danger: {text}')
    print()
    print(f'detection time of each fault on {CHANNEL} at {FAULT_AT_S:g} s (FH-SDRE, wave '
          f'{options.fault_wave} at 0 s), beside the stated budget, on the rig file as shipped '
          'and on the one identify wrote:')
    fault_reference = sequencer_reference(
        rig, wave='sinusoid', wave_established=options.fault_wave == 'established')
    print(FAULT_HEADER)
    print('-' * len(FAULT_HEADER))
    cases = good = 0
    for region in [region for region in options.fault_regions.split(',') if region]:
        values, filtered = by_name[region]
        for label, fault_rig in (('shipped', rig), ('identified', identified.get(region))):
            if fault_rig is None or label not in options.fault_rigs.split(','):
                continue
            n, g = fault_rows(fault_rig, region, values, filtered, base, fault_reference,
                              label)
            cases += n
            good += g
    print(f'faults detected within budget and named as the fault: {good} of {cases}; '
          f'{time.monotonic() - began:.0f} s wall')
    return 0


if __name__ == '__main__':
    sys.exit(main())
