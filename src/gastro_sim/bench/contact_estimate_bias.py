"""Benchmark: the contact-force estimate on Table 3 and after ``identify``, against the truth.

The estimate (gastro_control.contact_force) holds the measured displacement and the command
against a channel model. On the shipped rig file (Table 3, nothing identified) it reads 2.7 N
where the simulated sample pushes 1.4 N. This bench finds where that comes from and whether
identification, as a lab runs it, removes it:

1. **the squeeze**: ma1 and pa1 ramp to 60 kPa over 6 s and hold (``gelatin_regular`` lies
   under ma1's RiSPAs, nothing under pa1's); the estimate is averaged over 12-18 s against the
   true force on the sensed RiSPA (the simulator's ``TrueState.contact_force_n``);
2. **the budget**: the same balance written with the simulator's own parameters, term by term,
   says how much of the bias each model difference (area, stiffness, conduit, viscoelastic
   branch, neighbours) explains;
3. **identify**: the exciter core excites the simulator with no sample in the lumen
   (``gastro_sim.identify_truth.excite_simulator``, the readings the lockstep graph publishes),
   ``identify`` fits every channel (the sensor chain stated, as the recorded run would give
   it), writes a rig file, and the squeeze is run again with the estimate on that file.

Pressure and displacement alone cannot give a force scale: ``identify`` fits ``A / k`` and
writes ``k`` for the rig file's nominal area, so after identification the estimate is the true
force times ``A_nominal / A_true`` (1 / 0.93 on this simulator) plus what the identified model
still leaves out. That factor is unobservable without a force reference (a force sensor, or a
weight on the ring); it is named, not hidden.

    python src/gastro_sim/bench/contact_estimate_bias.py [--plot FIG.png]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from gastro_control.channel_model import SensorFilter
from gastro_control.contact_force import ContactForceEstimator, contact_force_models
from gastro_control.identify import choose_sensor_chain, identify_records, write_rig_file
from gastro_description.rig import Rig, load_rig
from gastro_sim.config import SimConfig, load_sim_config
from gastro_sim.identify_truth import excite_simulator
from gastro_sim.simulator import Simulator

SAMPLE = 'gelatin_regular'
SQUEEZED, FREE = 'ma1', 'pa1'
HOLD_PA = 60000.0
RAMP_S, DURATION_S, HOLD_FROM_S = 6.0, 18.0, 12.0


def squeeze(rig: Rig, config: SimConfig, estimate_rig: Rig | None = None,
            sample: str = SAMPLE) -> dict[str, np.ndarray]:
    """The squeeze of the simulated ``rig`` with the estimate on ``estimate_rig`` (default the
    same file): time, true force, estimate, sd (ma1), and the estimate and sd on the free
    channel. The simulator always runs the shipped rig (its truth derives from it): an
    identified file changes the estimate's model, never the plant."""
    names = rig.channel_names
    squeezed, free = names.index(SQUEEZED), names.index(FREE)
    sim = Simulator(rig, config.with_contact(sample))
    sensor = SensorFilter(config.sensor.filter_cutoff_hz, config.sensor.filter_order)
    estimator = ContactForceEstimator(contact_force_models(estimate_rig or rig),
                                      nominal_dt_s=config.step_s, sensor=sensor)
    sensed = rig.channels[squeezed].sensed_rispa - 1
    rows = []
    for step in range(int(DURATION_S / config.step_s)):
        t = sim.t_s
        pressure = np.zeros(len(names))
        pressure[[squeezed, free]] = min(t / RAMP_S, 1.0) * HOLD_PA
        measured = sim.measure().position_m
        estimate = estimator.update(t, config.step_s if step else 0.0, pressure, measured)
        sim.step(t, config.step_s, pressure, np.zeros(len(names)))
        truth = sim.true_state()
        rows.append((t, truth.contact_force_n[sensed], estimate.force_n[squeezed],
                     estimate.sd_n[squeezed], estimate.force_n[free], estimate.sd_n[free],
                     truth.position_m[sensed]))
    data = np.array(rows)
    return {key: data[:, i] for i, key in enumerate(
        ('t', 'truth', 'estimate', 'sd', 'free_estimate', 'free_sd', 'true_position'))}


def held(run: dict[str, np.ndarray]) -> dict[str, float]:
    hold = run['t'] >= HOLD_FROM_S
    return {key: float(np.mean(run[key][hold])) for key in run if key != 't'}


def budget(rig: Rig, config: SimConfig, position_m: float, pressure_pa: float) -> list:
    """The model differences at the held point, in N on the sensed RiSPA: each term is what
    the estimate on Table 3 adds to the true force because the model lacks it."""
    sim = Simulator(rig, config)
    p = sim.params
    channel = rig.channel(SQUEEZED)
    i = channel.sensed_rispa - 1
    d = position_m - rig.course.neutral_m
    span = rig.course.max_m - rig.course.neutral_m
    nominal_area = channel.effective_area_m2 * (1.0 - rig.bellows.area_slope * d / span)
    true_area = p.area0_m2[i] * (1.0 - config.mechanics.area_slope * d / span)
    k_model = rig.rispa.k_t_n_per_m
    spring_model = k_model * (d + rig.bellows.stiffening * d ** 3 / (3.0 * span ** 2))
    k_true = p.stiffness_n_per_m[i]
    spring_true = k_true * (d + config.mechanics.stiffening * d ** 3 / (3.0 * span ** 2))
    return [
        ('effective area (rig file 79 mm^2 against the plant\'s)',
         (nominal_area - true_area) * pressure_pa),
        ('spring (Table 3 k_t and stiffening against the plant\'s)', spring_true - spring_model),
        ('conduit stiffness (not in Table 3)', p.conduit_stiffness_n_per_m[i] * d),
    ]


def identified_rig(rig: Rig, config: SimConfig, out: Path) -> tuple[Rig, str]:
    records = excite_simulator(rig, config)
    chain = choose_sensor_chain(records, stated=SensorFilter(config.sensor.filter_cutoff_hz,
                                                             config.sensor.filter_order))
    identification = identify_records(rig, records, sensor_chain=chain)
    return load_rig(write_rig_file(rig, identification, out)), chain.describe()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--plot', default=None, help='write the figure (PNG) here')
    parser.add_argument('--identified', default=None,
                        help='an identified rig file to use (default: identify now)')
    parser.add_argument('--keep', default=None, help='keep the identified rig file here')
    args = parser.parse_args(argv)
    rig = load_rig()
    config = load_sim_config()
    table3 = squeeze(rig, config)
    figures = held(table3)
    print(f'squeeze: {SQUEEZED} at {HOLD_PA / 1e3:g} kPa on {SAMPLE}, held {HOLD_FROM_S:g}-'
          f'{DURATION_S:g} s (means)')
    print(f'  Table 3:    estimate {figures["estimate"]:.3f} +- {figures["sd"]:.3f} N, truth '
          f'{figures["truth"]:.3f} N, bias {figures["estimate"] - figures["truth"]:+.3f} N '
          f'({(figures["estimate"] - figures["truth"]) / figures["sd"]:+.2f} sd); free '
          f'{FREE} reads {figures["free_estimate"]:+.3f} +- {figures["free_sd"]:.3f} N')
    terms = budget(rig, config, figures['true_position'], HOLD_PA)
    for name, value in terms:
        print(f'    {name}: {value:+.3f} N')
    print(f'    sum of these: {sum(v for _, v in terms):+.3f} N; the rest (viscoelastic branch '
          'not relaxed, neighbours through the frame, friction, dynamics): '
          f'{figures["estimate"] - figures["truth"] - sum(v for _, v in terms):+.3f} N')
    if args.identified:
        identified, chain = load_rig(args.identified), f'rig file {args.identified}'
    else:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(args.keep) if args.keep else Path(tmp) / 'identified.yaml'
            identified, chain = identified_rig(rig, config, out)
    for name in (SQUEEZED, FREE):
        found = identified.channel(name).identified
        print(f'  identified {name}: k_t {found.k_t_n_per_m:.1f} N/m, c_t {found.c_t_ns_per_m:.1f} '
              f'N.s/m, stiffening {found.stiffening:.3f}, viscoelastic ratio '
              f'{found.viscoelastic_ratio:.3f} (tau {found.viscoelastic_time_constant_s:.2f} s), '
              f'lag {found.lag_s * 1e3:.1f} ms, dead time {found.dead_time_s * 1e3:.1f} ms')
    after = squeeze(rig, config, identified)
    fig_after = held(after)
    area_ratio = rig.channel(SQUEEZED).effective_area_m2 / Simulator(rig, config).params.area0_m2[
        rig.channel(SQUEEZED).sensed_rispa - 1]
    print(f'  identified ({chain}):')
    print(f'              estimate {fig_after["estimate"]:.3f} +- {fig_after["sd"]:.3f} N, truth '
          f'{fig_after["truth"]:.3f} N, bias {fig_after["estimate"] - fig_after["truth"]:+.3f} N '
          f'({(fig_after["estimate"] - fig_after["truth"]) / fig_after["sd"]:+.2f} sd); '
          f'truth x A_nominal/A_true ({area_ratio:.3f}) = {fig_after["truth"] * area_ratio:.3f} N;'
          f' free {FREE} reads {fig_after["free_estimate"]:+.3f} +- {fig_after["free_sd"]:.3f} N')
    empty = held(squeeze(rig, config, identified, sample='none'))
    print(f'  identified, empty lumen: {SQUEEZED} reads {empty["estimate"]:+.3f} +- '
          f'{empty["sd"]:.3f} N (no sample: the model holds the free ring)')
    if args.plot:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for axis, run, title in ((axes[0], table3, 'estimate on Table 3 (shipped rig file)'),
                                 (axes[1], after, 'estimate after identify')):
            axis.fill_between(run['t'], run['estimate'] - 3 * run['sd'],
                              run['estimate'] + 3 * run['sd'], alpha=0.25,
                              label='estimate +- 3 sd')
            axis.plot(run['t'], run['estimate'], label=f'{SQUEEZED} estimate')
            axis.plot(run['t'], run['truth'], 'k--', label='true contact force (sensed RiSPA)')
            axis.plot(run['t'], run['free_estimate'], ':', label=f'{FREE} estimate (no sample)')
            axis.set_title(title)
            axis.set_ylabel('force (N)')
            axis.grid(alpha=0.3)
        axes[0].legend(loc='upper left', fontsize=8)
        axes[1].set_xlabel(f'time (s): ramp to {HOLD_PA / 1e3:g} kPa over {RAMP_S:g} s, hold')
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f'figure: {args.plot}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
