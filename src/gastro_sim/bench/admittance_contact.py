"""Admittance around a law on each sample in the simulated lumen: contact force and tracking.

For each sample preset and each law, batch runs (:func:`gastro_sim.batch.run_batch`, the same
loop as the lockstep graph) of the paper's wave with every channel's wave established: the law
alone, and ``admittance_<law>`` fed the contact-force estimate each tick (what the
``contact_force`` node gives it in a graph: no force sensor; the rig file's identified models
where it has them, Table 3 elsewhere; ``--rig-file`` an identified one). Printed per run, over
the channels the sample touches (the simulator's true force on each channel's sensed RiSPA):
mean contact force, time above the rig file's ``admittance.force_threshold_n``, tracking RMSE
outside contact (where the true force is 0, against the unshaped reference), each against the
law alone as a change in %, beside the goal (issue 27: -40 %, -40 %, at most +10 %) and the
anchor (Soft Robotics 2025, admittance FT-SDRE against the same SDRE: mean contact force
-11..-38 %, time above the threshold -35..-39 %).

    python src/gastro_sim/bench/admittance_contact.py [--samples gelatin_regular ...]
        [--laws fh_sdre pd] [--duration 30] [--skip 10] [--rig-file identified_rig.yaml]
        [--force estimate|sensor] [--graph OUT_DIR]

``--graph OUT_DIR``: the same comparison in the node graph (``scripts/launch.sh``: recorder, sim,
sequencer, controller and the ``contact_force`` node, each its own process, lockstep): the
controller node yields to ``<ch>/contact_force`` from the ``contact_force`` node. The sim runs a
copy of its sim file with ``contact.sample`` set and publishes its true push per channel on
``sim/contact_force`` (for the figures only: the controller never hears it); the figures come
from the recorded bag (the true force, the displacements, the recorded reference) with the same
definitions.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from gastro_control.controllers import make_controller
from gastro_control.law_admittance import SensorFedController, estimate_fed
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config

ROOT = Path(__file__).resolve().parents[3]
SAMPLES = ('gelatin_regular', 'gelatin_irregular', 'balloon')
#: issue 27's goals, as changes against the law alone: mean force, time above, RMSE outside
GOALS = (-0.40, -0.40, 0.10)
ANCHOR = 'anchor (Soft Robotics 2025, FT-SDRE): mean force -11..-38 %, time above -35..-39 %'


def contact_run(rig, sim_config, law: str, *, duration_s: float, skip_s: float,
                admittance: bool, force: str = 'estimate', channels: list[str] | None = None
                ) -> tuple[dict[str, tuple[float, float, float]], float]:
    """(per channel touched: mean force, time above, RMSE outside contact; wall seconds).
    ``force``: what the admittance law is fed, ``estimate`` or ``sensor`` (the simulator's
    true push, as a force sensor measures it)."""
    started = time.monotonic()
    controller = make_controller(f'admittance_{law}' if admittance else law, rig)
    if admittance and force == 'sensor':
        controller = SensorFedController(controller)
    elif admittance:
        controller = estimate_fed(controller, step_s=sim_config.step_s,
                                  sensor_filter_cutoff_hz=sim_config.sensor.filter_cutoff_hz,
                                  sensor_filter_order=sim_config.sensor.filter_order)
    reference = sequencer_reference(rig, preset='paper', wave_established=True)
    # the simulator runs the shipped rig (its plant derives from it); an identified rig file
    # changes the controller's and the estimate's model, never the plant
    result = run_batch(load_rig(), sim_config, controller, reference, duration_s=duration_s)
    figures = result.contact_figures(threshold_n=rig.admittance.force_threshold_n,
                                     skip_s=skip_s, channels=channels)
    return figures, time.monotonic() - started


def compare(rig, sample: str, law: str, *, duration_s: float, skip_s: float,
            seed: int | None = None, force: str = 'estimate'
            ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The mean over the touched channels of (mean force, time above, RMSE outside), alone and
    with admittance, and the channels."""
    config = load_sim_config().with_contact(sample)
    if seed is not None:
        config = config.with_seed(seed)
    alone, _ = contact_run(rig, config, law, duration_s=duration_s, skip_s=skip_s,
                           admittance=False)
    # the channels the sample touches when the law presses on it alone, for both runs
    channels = list(alone)
    shaped, _ = contact_run(rig, config, law, duration_s=duration_s, skip_s=skip_s,
                            admittance=True, force=force, channels=channels)
    return (np.mean([alone[name] for name in channels], axis=0),
            np.mean([shaped[name] for name in channels], axis=0), channels)


def table_lines(rows: list[tuple[str, str, np.ndarray, np.ndarray, list[str]]],
                threshold_n: float) -> list[str]:
    lines = [f'{"sample":<18} {"law":<8} {"channels":<18} {"mean F (N)":>16} '
             f'{"above " + format(threshold_n, "g") + " N (s)":>18} {"RMSE out (mm)":>16} '
             f'{"goals met":>9}',
             f'{"":<18} {"":<8} {"":<18} {"alone -> adm.":>16} {"alone -> adm.":>18} '
             f'{"alone -> adm.":>16}']
    for sample, law, alone, shaped, channels in rows:
        change = [(s - a) / a if a else math.nan for a, s in zip(alone, shaped)]
        met = goals_met(alone, shaped)
        cells = [f'{a:.3f}->{s:.3f} {c * 100:+.0f}%' if i != 1 else
                 f'{a:.2f}->{s:.2f} {c * 100:+.0f}%'
                 for i, (a, s, c) in enumerate(zip(alone, shaped, change))]
        lines.append(f'{sample:<18} {law:<8} {",".join(channels):<18} {cells[0]:>16} '
                     f'{cells[1]:>18} {cells[2]:>16} {"yes" if met else "NO":>9}')
    lines.append(f'goals (issue 27): mean force <= {GOALS[0] * 100:+.0f} %, time above <= '
                 f'{GOALS[1] * 100:+.0f} %, RMSE outside contact <= {GOALS[2] * 100:+.0f} %')
    lines.append(ANCHOR)
    return lines


def identify_simulated_rig(out: Path) -> Path:
    """The simulated rig identified as a lab identifies its rig, written to ``out``: the
    exciter core on the simulator with an empty lumen (``excite_simulator``: the readings the
    lockstep graph publishes), ``identify`` on every channel (the sensor chain stated, as a lab
    that knows its sensors node's filter states it), its rig file written. Nothing is read from
    the simulator's parameters."""
    from gastro_control.channel_model import SensorFilter
    from gastro_control.identify import (
        choose_sensor_chain,
        format_report,
        identify_records,
        write_rig_file,
    )
    from gastro_sim.identify_truth import excite_simulator

    rig = load_rig()
    config = load_sim_config()
    records = excite_simulator(rig, config)
    chain = choose_sensor_chain(records, stated=SensorFilter(config.sensor.filter_cutoff_hz,
                                                             config.sensor.filter_order))
    identification = identify_records(rig, records, sensor_chain=chain)
    print(format_report(rig, identification), flush=True)
    return write_rig_file(rig, identification, out)


# -- the same comparison in the node graph ------------------------------------------------

def _sim_file(sample: str, out: Path) -> Path:
    """A copy of the installed sim file with ``contact.sample`` set (its one ``sample:`` line)."""
    source = Path(load_sim_config().source)
    lines = source.read_text(encoding='utf-8').splitlines(keepends=True)
    found = [i for i, line in enumerate(lines) if line.strip().startswith('sample: "none"')]
    if len(found) != 1:
        raise SystemExit(f'{source}: expected one `sample: "none"` line, found {len(found)}')
    lines[found[0]] = lines[found[0]].replace('"none"', f'"{sample}"')
    path = out / f'sim_{sample}.yaml'
    path.write_text(''.join(lines), encoding='utf-8')
    return path


def graph_run(rig_file: str | None, sample: str, law: str, out: Path, *,
              duration_s: float) -> Path:
    """One lockstep graph run; the bag's path."""
    config = load_sim_config()
    bag = out / f'{sample}_{law}_bag'
    params = out / f'{sample}_{law}.yaml'
    rig_line = f'    rig_file: "{rig_file}"\n' if rig_file else ''
    params.write_text(
        '/**/sim:\n  ros__parameters:\n'
        f'    sim_file: "{_sim_file(sample, out)}"\n    max_duration_s: {duration_s}\n'
        f'/**/controller:\n  ros__parameters:\n    controller: "{law}"\n{rig_line}'
        '/**/contact_force:\n  ros__parameters:\n'
        f'    sensor_filter_cutoff_hz: {config.sensor.filter_cutoff_hz}\n'
        f'    sensor_filter_order: {config.sensor.filter_order}\n{rig_line}'
        f'/**/recorder:\n  ros__parameters:\n    output: "{bag}"\n', encoding='utf-8')
    command = [str(ROOT / 'scripts' / 'launch.sh'), '--ready', 'recorder',
               '--params', str(ROOT / 'config' / 'sim_graph.yaml'), '--params', str(params),
               '--until', 'sim', '--log-dir', str(out / f'{sample}_{law}_log'), '--',
               'gastro_bags:recorder', 'gastro_sim:sim', 'gastro_sequencer:sequencer',
               'gastro_control:controller', 'gastro_control:contact_force']
    subprocess.run(command, check=True, env=os.environ.copy())
    return bag


def bag_figures(bag: Path, rig, *, skip_s: float, channels: list[str] | None = None
                ) -> dict[str, tuple[float, float, float]]:
    """Per channel the sample touched (or each of ``channels``): (mean force, time above,
    RMSE outside contact)."""
    from gastro_bags.bag_reader import BagFiles
    from gastro_bags.bagdata import load_bag
    from gastro_bags.typesupport import jazzy_typestore

    data = load_bag(bag, channels=rig.channel_names)
    typestore = jazzy_typestore()
    stamps, forces = [], []
    topic = f'{data.namespace}/sim/contact_force'
    for _, _, raw in BagFiles(bag).messages({topic}):
        msg = typestore.deserialize_cdr(raw, 'sensor_msgs/msg/JointState')
        stamps.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        forces.append(np.asarray(msg.effort, dtype=float))
    if not stamps:
        raise SystemExit(f'{bag}: no {topic}')
    stamps = np.asarray(stamps)
    forces = np.asarray(forces)
    start = stamps[0] + skip_s
    reference = data.reference
    found = {}
    for j, name in enumerate(rig.channel_names):
        series = data.displacement[name]
        inside = series.stamps_s >= start
        t, measured = series.stamps_s[inside], series.values[inside]
        # the force and the reference's first point at each displacement stamp
        index = np.clip(np.searchsorted(stamps, t), 0, stamps.size - 1)
        exact = np.abs(stamps[index] - t) < 1e-6
        force = np.maximum(forces[index, j], 0.0)
        column = reference.joint_names.index(name)
        ref = np.interp(t, reference.stamps_s, reference.positions_m[:, 0, column])
        keep = exact & np.isfinite(measured)
        force, error = force[keep], (measured - ref)[keep]
        if (name not in channels) if channels is not None else not (force > 0.0).any():
            continue
        dt = float(np.median(np.diff(t[keep])))
        outside = force <= 0.0
        found[name] = (float(np.mean(force)),
                       float(np.sum(force > rig.admittance.force_threshold_n) * dt),
                       float(np.sqrt(np.mean(error[outside] ** 2)) * 1e3) if outside.any()
                       else math.nan)
    return found


def graph_compare(rig, rig_file: str | None, sample: str, law: str, out: Path, *,
                  duration_s: float, skip_s: float
                  ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """:func:`compare` in the node graph: two lockstep runs (their bags reused when there)."""
    figures: dict[str, dict[str, tuple[float, float, float]]] = {}
    for name in (law, f'admittance_{law}'):
        bag = out / f'{sample}_{name}_bag'
        if not (bag / 'metadata.yaml').is_file():
            bag = graph_run(rig_file, sample, name, out, duration_s=duration_s)
        # the channels the sample touches under the law alone, for both runs
        figures[name] = bag_figures(bag, rig, skip_s=skip_s,
                                    channels=list(figures[law]) if figures else None)
    alone, shaped = figures[law], figures[f'admittance_{law}']
    channels = list(alone)
    return (np.mean([alone[n] for n in channels], axis=0),
            np.mean([shaped[n] for n in channels], axis=0), channels)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--samples', nargs='+', default=list(SAMPLES))
    parser.add_argument('--laws', nargs='+', default=['fh_sdre'])
    parser.add_argument('--duration', type=float, default=30.0)
    parser.add_argument('--skip', type=float, default=10.0)
    parser.add_argument('--force', default='estimate', choices=('estimate', 'sensor'),
                        help='what the admittance law is fed: the contact-force estimate '
                             '(default) or a force sensor (the simulator\'s true push)')
    parser.add_argument('--graph', default=None, metavar='OUT_DIR',
                        help='run the comparison in the node graph instead (lockstep, each '
                             'node its own process), its files and bags in OUT_DIR')
    parser.add_argument('--identify', default=None, metavar='RIG_FILE',
                        help='identify the simulated rig first (as a lab does: excitation, '
                             'identify) into RIG_FILE, unless it is there, and run on it')
    parser.add_argument('--rig-file', default=None,
                        help='rig file (an identified one gives the estimate its models)')
    args = parser.parse_args(argv)
    if args.identify:
        if not Path(args.identify).is_file():
            identify_simulated_rig(Path(args.identify))
        args.rig_file = args.identify
    rig_file = str(Path(args.rig_file).resolve()) if args.rig_file else None
    rig = load_rig(rig_file)
    identified = sum(channel.identified is not None for channel in rig.channels)
    settings = rig.admittance
    print(f'admittance (rig file {rig.source}): threshold {settings.force_threshold_n:g} N, '
          f'engage {settings.engage_force_n:g} N, K {settings.stiffness_n_per_m:g} N/m, B '
          f'{settings.damping_ns_per_m:g} N.s/m, M '
          f'{settings.mass_kg:g} kg; force fed: '
          + (f'the contact-force estimate ({identified} of {len(rig.channels)} channels '
             'identified)' if args.force == 'estimate' else 'a force sensor (true push)')
          + f'; {args.duration:g} s, figures after '
          f'{args.skip:g} s', flush=True)
    rows = []
    for sample in args.samples:
        for law in args.laws:
            if args.graph:
                out = Path(args.graph).resolve()
                out.mkdir(parents=True, exist_ok=True)
                alone, shaped, channels = graph_compare(
                    rig, rig_file, sample, law, out, duration_s=args.duration, skip_s=args.skip)
            else:
                alone, shaped, channels = compare(rig, sample, law, duration_s=args.duration,
                                                  skip_s=args.skip, force=args.force)
            rows.append((sample, law, alone, shaped, channels))
            print(table_lines(rows[-1:], settings.force_threshold_n)[-3], flush=True)
    print(('graph (lockstep, each node its own process; the contact_force node feeds the '
           'controller):\n' if args.graph else '')
          + '\n'.join(table_lines(rows, settings.force_threshold_n)))
    return 0 if all(goals_met(alone, shaped) for _, _, alone, shaped, _ in rows) else 1


def goals_met(alone: np.ndarray, shaped: np.ndarray) -> bool:
    change = [(s - a) / a if a else math.nan for a, s in zip(alone, shaped)]
    return all(c <= goal for c, goal in zip(change, GOALS))


if __name__ == '__main__':
    sys.exit(main())
