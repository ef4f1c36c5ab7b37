"""Benchmark: does ``tune`` predict what its gains give? identify -> tune -> predict -> run.

    python src/gastro_sim/bench/tune_predict.py [--seed 23] [--noise-scale 3] [--controller fh_sdre]

The plant is the simulator's rig-like plant (``plant: rig_like``: every rig-like effect on)
with another seed than sim.yaml's and its sensor's read noise scaled by ``--noise-scale``: a
plant ``identify`` has never seen and whose structure its model does not have. Steps, as a lab
runs them: the exciter core excites it (gastro_sim.identify_truth.SHORT_PLAN, the readings as
the lockstep graph publishes them); ``identify`` fits every channel (the sensor chain stated,
as a lab that knows its sensors node's filter states it) and writes the rig file; ``tune`` tunes the
controller on it and prints its prediction (RMSE per segment on the identified plant, with the
measured noise, quantization, jitter and the force disturbance identify learned from the fit's
residual, the real controller core in the loop, the mean of ``--repeats`` runs); then the
controller core runs on the true plant (gastro_sim.batch.run_batch, the rig file loaded as
the node loads it) with the paper's and with the tuned gains, ``--measured-runs`` times each:
the same plant (the seed's RiSPA spread and regulator bows) with its sensor noise and rest
fluctuation drawn afresh per run (one 40 s window under a ~1 s random force is one draw: on
this plant the tuned MA figure ranged 0.233-0.273 mm over 3 draws). Printed per segment:
predicted against measured RMSE (the mean of the runs, and their sd), and the ratio (the
issue's bar: within 25 %).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gastro_control.channel_model import SensorFilter
from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.identify import (
    choose_sensor_chain,
    derive_pressure_limit,
    format_report,
    identify_records,
    write_rig_file,
)
from gastro_control.metrics import RMSE_DEFINITION
from gastro_control.tune import (
    _segment_mean,
    format_result,
    omitted_disturbances,
    sample_plants,
    tune_controller,
)
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.identify_truth import excite_simulator


class _FreshDraws:
    """Draw the true plant's sensor noise and rest fluctuation afresh for run ``draw`` (0: the
    seed's own streams). The simulator seeds its plant spread, regulator bows and noise from one
    seed; this bench wants the same plant under other draws, so it replaces the two noise
    generators of each new ensemble after construction (before any noise is drawn). Bench-only:
    it reaches into gastro_sim.ensemble's private streams."""

    def __init__(self) -> None:
        import gastro_sim.ensemble as ensemble

        self.draw = 0
        original = ensemble.SimulatorEnsemble._init_effects
        outer = self

        def init_effects(self, configs, rngs, channels):
            original(self, configs, rngs, channels)
            if outer.draw:
                self._noise_rngs = [np.random.default_rng([9901, outer.draw])]
                if self._slow is not None:
                    self._slow._rngs = [np.random.default_rng([9902, outer.draw])]

        ensemble.SimulatorEnsemble._init_effects = init_effects


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seed', type=int, default=23)
    parser.add_argument('--noise-scale', type=float, default=3.0)
    parser.add_argument('--controller', default='fh_sdre')
    parser.add_argument('--duration', type=float, default=50.0)
    parser.add_argument('--skip', type=float, default=10.0)
    parser.add_argument('--plants', type=int, default=4)
    parser.add_argument('--points', type=int, default=5)
    parser.add_argument('--repeats', type=int, default=8, help="tune's prediction runs")
    parser.add_argument('--measured-runs', type=int, default=3,
                        help='runs of the true plant per gain set, noise drawn afresh')
    args = parser.parse_args(argv)
    begin = time.monotonic()
    rig = load_rig()
    config = load_sim_config(plant='rig_like')
    config = dataclasses.replace(config, seed=args.seed, sensor=dataclasses.replace(
        config.sensor, noise_counts=config.sensor.noise_counts * args.noise_scale))
    print(f'plant: rig_like, seed {args.seed}, sensor read noise {config.sensor.noise_counts:g} '
          f'counts ({args.noise_scale:g} x sim.yaml)', flush=True)
    records = excite_simulator(rig, config)
    # The simulated graph's run records no sensors node; a lab knows its filter and states it
    # (--sensor-filter-hz): the rig-like plant's rest moves too much (its rest fluctuation)
    # for the estimate from the noise at rest.
    chain = choose_sensor_chain(records, stated=SensorFilter(config.sensor.filter_cutoff_hz,
                                                             config.sensor.filter_order))
    identification = identify_records(rig, records, sensor_chain=chain)
    print(format_report(rig, identification))
    print('\n'.join(derive_pressure_limit(rig, identification).lines), flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        identified = load_rig(write_rig_file(rig, identification, Path(tmp) / 'identified.yaml'))
        plants = sample_plants(identified, args.plants, seed=0)
        sensor = chain.sensor
        result = tune_controller(identified, args.controller, plants=plants,
                                 duration_s=args.duration, skip_s=args.skip,
                                 points=args.points, sensor_filter_hz=sensor.cutoff_hz,
                                 sensor_filter_order=sensor.order,
                                 prediction_repeats=args.repeats)
        predicted, spread = {}, {}
        for label, mean, sd in (
                ('paper', result.predicted_before_mm, result.predicted_before_sd_mm),
                ('tuned', result.predicted_after_mm, result.predicted_after_sd_mm)):
            per_segment, _ = _segment_mean(identified, mean[None, :])
            predicted[label] = {name: float(value[0]) for name, value in per_segment.items()}
            per_segment, _ = _segment_mean(identified, sd[None, :])
            spread[label] = {name: float(value[0]) for name, value in per_segment.items()}
        omitted = omitted_disturbances(identified)
        measured, measured_sd = {}, {}
        draws = _FreshDraws()
        for label, gains in (('paper', result.before), ('tuned', result.after)):
            runs = []
            for draw in range(max(1, args.measured_runs)):
                draws.draw = draw
                core = make_controller(args.controller, identified, gains)
                run = run_batch(rig, config, core,
                                sequencer_reference(rig, wave_established=True),
                                duration_s=args.duration, compiled=False)
                runs.append(run.figures(skip_s=args.skip).segment_rmse_mm)
            measured[label] = {name: float(np.mean([r[name] for r in runs])) for name in runs[0]}
            measured_sd[label] = {name: float(np.std([r[name] for r in runs]))
                                  for name in runs[0]}
    print(format_result(identified, result, 5e-4))
    tuned = ', '.join(f'{name} {getattr(result.after, name):.4g}'
                      for name in ('q_weight', 'velocity_filter_s'))
    print(f'{args.controller}: tuned {tuned} (paper: {ControllerConfig().q_weight:g}, '
          f'{ControllerConfig().velocity_filter_s:g} s)')
    if omitted:
        print(f'the prediction omits disturbances on {", ".join(omitted)} (none identified)')
    print(f'{"gains":<6} {"segment":<8} {"predicted mm":>13} {"(runs sd)":>10} '
          f'{"measured mm":>12} {"(runs sd)":>10} {"pred/meas":>10}')
    ratios = []
    for label in ('paper', 'tuned'):
        for segment in rig.segments:
            p, m = predicted[label][segment.name], measured[label][segment.name]
            ratios.append(p / m)
            print(f'{label:<6} {segment.name.upper():<8} {p:>13.4f} '
                  f'{spread[label][segment.name]:>10.4f} {m:>12.4f} '
                  f'{measured_sd[label][segment.name]:>10.4f} {p / m:>10.2f}')
    within = np.mean([abs(r - 1.0) <= 0.25 for r in ratios])
    print(f'{within:.0%} of the segments predicted within 25 % of the measured RMSE; '
          f'{RMSE_DEFINITION}; {args.duration:g} s of the paper sinusoid, first {args.skip:g} s '
          f'left out; predicted = the mean of tune\'s {args.repeats} prediction runs on the '
          f'identified plant (runs sd: their spread per channel, segment mean); '
          f'measured: the mean of {args.measured_runs} runs of the true plant, its noise and '
          f'rest fluctuation drawn afresh per run; {time.monotonic() - begin:.0f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
