"""Benchmark: are identify's 95 % intervals honest on plants drawn from the envelope?

    python src/gastro_sim/bench/identify_envelope.py [--seeds 8] [--channels pa1,ma2,ta3]

Each seed draws a plant from gastro_sim.identify_truth.ENVELOPE (stiffness and damping +-30 %,
dead time 0-30 ms, lag 0.05-0.15 s, sensor noise 0.005-0.1 mm, quantization up to 0.02 mm, with
``--disturbance`` a random force on each bellows of 0.05-0.5 N sd and 0.3-2 s correlation time;
odd seeds through the sensors node's 10 Hz order-2 low-pass, even seeds unfiltered), excites it
with the exciter core (SHORT_PLAN), and runs ``identify`` as the CLI does: the sensor chain
estimated from the noise at rest (the run does not record it). It prints, per channel, each
true value (in the form the fit chose: a dead time and one lag, or with a second lag),
the estimate and its interval, and the share of true stiffness, damping, lag, dead
time (and with ``--disturbance`` the force's sd and correlation time) inside their stated
95 % interval (the issue's bar: at least 90 %), and how far the measured noise sd and
quantization step are from the truth.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from gastro_control.identify import choose_sensor_chain, identify_records
from gastro_sim.identify_truth import draw_plant, excite, identifiable_rig

COVERED = ('k_t_n_per_m', 'c_t_ns_per_m', 'lag_s', 'dead_time_s', 'disturbance_force_sd_n',
           'disturbance_time_s')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seeds', type=int, default=8)
    parser.add_argument('--first-seed', type=int, default=100)
    parser.add_argument('--channels', default='pa1,ma2,ta3')
    parser.add_argument('--json', default=None)
    parser.add_argument('--disturbance', action='store_true',
                        help='a random force on every bellows too (DISTURBANCE_ENVELOPE): '
                             "identify's disturbance term checked against its truth")
    args = parser.parse_args(argv)
    rig = identifiable_rig()
    channels = args.channels.split(',')
    rows = []
    covered = COVERED if args.disturbance else COVERED[:4]
    inside = {key: [] for key in covered}
    begin = time.monotonic()
    print(f'{"seed":>4} {"ch":<4} {"filter":>9} {"chain":>14} '
          + ' '.join(f'{key:>26}' for key in covered)
          + f' {"noise um (true)":>18} {"quant um (true)":>17}')
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        plant = draw_plant(seed, sensor_filter_hz=10.0 if seed % 2 else 0.0,
                           disturbance=args.disturbance)
        run = excite(plant, rig=rig)
        chain = choose_sensor_chain(run.records)
        identification = identify_records(rig, run.records, channels=channels,
                                          sensor_chain=chain)
        for fit in identification.fits:
            area = rig.channel(fit.channel).effective_area_m2
            values, widths = fit.rig_values(area)
            extra, extra_widths = fit.disturbance_values(area)
            values, widths = {**values, **extra}, {**widths, **extra_widths}
            measured, _ = fit.measured_values()
            truth = run.truth_for(fit.channel, second_lag=fit.params.lag_product_s2 > 1e-6)
            cells = []
            row = {'seed': seed, 'channel': fit.channel, 'filter_hz': plant.sensor_filter_hz,
                   'chain': f'{chain.sensor.cutoff_hz:g}/{chain.sensor.order}'}
            for key in covered:
                ok = key in values and abs(values[key] - truth[key]) <= widths[key]
                inside[key].append(ok)
                values.setdefault(key, math.nan)
                widths.setdefault(key, math.nan)
                scale = 1e3 if key.endswith('_s') and key != 'disturbance_time_s' else 1.0
                cells.append(f'{values[key] * scale:9.4g}+-{widths[key] * scale:<7.3g}'
                             f'({truth[key] * scale:.4g}){"" if ok else "!"}')
                row[key] = [values[key], widths[key], truth[key], bool(ok)]
            noise = measured.get('noise_sd_m', math.nan)
            quant = measured.get('quantization_m', math.nan)
            row['noise_sd_m'] = [noise, truth['noise_sd_m']]
            row['quantization_m'] = [quant, truth['quantization_m']]
            rows.append(row)
            print(f'{seed:>4} {fit.channel:<4} {plant.sensor_filter_hz:>9g} {row["chain"]:>14} '
                  + ' '.join(f'{cell:>26}' for cell in cells)
                  + f' {noise * 1e6:7.2f} ({truth["noise_sd_m"] * 1e6:6.2f})'
                  + f' {quant * 1e6:6.2f} ({truth["quantization_m"] * 1e6:6.2f})', flush=True)
    total = [ok for values in inside.values() for ok in values]
    print('inside the stated 95 % interval: ' + ', '.join(
        f'{key} {np.mean(values):.0%}' for key, values in inside.items())
        + f'; all {np.mean(total):.0%} of {len(total)} (bar: >= 90 %)')
    noise_err = [abs(r['noise_sd_m'][0] / r['noise_sd_m'][1] - 1.0) for r in rows]
    print(f'noise sd: median |error| {np.median(noise_err):.1%}, worst {np.max(noise_err):.1%}; '
          f'dead and lag in ms; "!" = truth outside; chain = the estimated sensor filter '
          f'(cutoff Hz / order); {args.seeds} plants x {len(channels)} channels, '
          f'{time.monotonic() - begin:.0f} s')
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as handle:
            json.dump(rows, handle, indent=1)
    return 0 if np.mean(total) >= 0.9 else 1


if __name__ == '__main__':
    sys.exit(main())
