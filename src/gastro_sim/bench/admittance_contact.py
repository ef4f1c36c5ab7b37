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
        [--force estimate|sensor] [--calibrate] [--graph OUT_DIR]

``--calibrate``: before the comparison, the law alone runs the wave on the empty lumen and the
estimate is calibrated on that free-motion run (:mod:`gastro_control.contact_calibration`);
the admittance runs are fed the calibrated estimate.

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
from collections.abc import Callable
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
GRAPH_FORCE = {'sensor': 'the sim node\'s force sensors (ADS1115 codes)',
               'estimate': 'the contact_force node (the estimate)'}
ANCHOR = 'anchor (Soft Robotics 2025, FT-SDRE): mean force -11..-38 %, time above -35..-39 %'


def contact_run(rig, sim_config, law: str, *, duration_s: float, skip_s: float,
                admittance: bool, force: str = 'estimate', channels: list[str] | None = None,
                calibration=None) -> tuple[dict[str, tuple[float, float, float]], float]:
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
                                  sensor_filter_order=sim_config.sensor.filter_order,
                                  calibration=calibration)
    reference = sequencer_reference(rig, preset='paper', wave_established=True)
    # the simulator runs the shipped rig (its plant derives from it); an identified rig file
    # changes the controller's and the estimate's model, never the plant
    result = run_batch(load_rig(), sim_config, controller, reference, duration_s=duration_s)
    figures = result.contact_figures(threshold_n=rig.admittance.force_threshold_n,
                                     skip_s=skip_s, channels=channels)
    return figures, time.monotonic() - started


def compare(rig, sample: str, law: str, *, duration_s: float, skip_s: float,
            seed: int | None = None, force: str = 'estimate', calibration=None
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
                            admittance=True, force=force, channels=channels,
                            calibration=calibration)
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


def calibrate_free_motion(rig, law: str, *, duration_s: float):
    """The estimate's free-motion calibration, as a lab does it: the law alone runs the wave
    with the lumen empty (the true force is 0, so the estimate reads its own error), and
    :func:`gastro_control.contact_calibration.calibrate` fits it. Nothing is read from the
    simulator's parameters."""
    from gastro_control.channel_model import SensorFilter
    from gastro_control.contact_calibration import calibrate
    from gastro_control.contact_force import contact_force_models

    config = load_sim_config()
    reference = sequencer_reference(rig, preset='paper', wave_established=True)
    result = run_batch(load_rig(), config, make_controller(law, rig), reference,
                       duration_s=duration_s)
    command = np.where(result.pressure_cmd_pa > 0.0, result.pressure_cmd_pa,
                       result.vacuum_cmd_pa)
    calibration = calibrate(contact_force_models(rig), rig.channel_names, t_s=result.t_s,
                            command_pa=command,
                            measured_m=result.measured_m,
                            sensor=SensorFilter(config.sensor.filter_cutoff_hz,
                                                config.sensor.filter_order),
                            source=f'{law} alone, empty lumen, {duration_s:g} s of the wave')
    print(f'free-motion calibration ({calibration.source}): the estimate\'s free sd, N')
    for name, found in zip(calibration.channel_names, calibration.channels):
        print(f'  {name}: {found.uncorrected_sd_n:.3f} -> fitted {found.fit_sd_n:.3f}, '
              f'held out {found.held_out_sd_n:.3f}', flush=True)
    return calibration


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


#: a force sensor on every channel for ``--graph --force sensor``: a bridge amplifier's 0.5 V
#: zero and 2 N/V on an ADS1115 input (4.096 V range: -9.2..7.2 N, 0.25 mN a code), four
#: inputs to a chip; the sim node reads them as the sensors node would (gastro_sim.force_sensor)
FORCE_SENSOR = {'negative': 'gnd', 'full_scale_v': 4.096, 'rate_sps': 860,
                'newtons_per_volt': 2.0, 'zero_v': 0.5}


def force_sensor_rig_file(base: str | None, out: Path) -> Path:
    """``base`` (the installed rig file by default) with a ``force_sensor`` on every channel."""
    import yaml

    from gastro_description.rig import default_rig_file

    source = Path(base or default_rig_file())
    document = yaml.safe_load(source.read_text(encoding='utf-8'))
    channels = document['/**']['ros__parameters']['rig']['channels']
    for index, name in enumerate(channels['names']):
        channels[name]['force_sensor'] = {'adc_address': 0x48 + index // 4,
                                          'positive': f'ain{index % 4}', **FORCE_SENSOR}
    path = out / f'{source.stem}_force_sensors.yaml'
    path.write_text(yaml.safe_dump(document, sort_keys=False), encoding='utf-8')
    load_rig(path)      # refused here, with its key, rather than by three nodes at once
    return path


def _run_graph(command: list[str]) -> None:
    subprocess.run(command, check=True, env=os.environ.copy())


def graph_run(sample: str, law: str, out: Path, *, duration_s: float, force: str,
              rig_file: str | None, run: Callable[[list[str]], None] = _run_graph) -> Path:
    """One lockstep graph run; the bag's path. ``force``: ``sensor`` (``rig_file`` has a
    force sensor on every channel: the sim node publishes ``<ch>/contact_force`` as the sensors
    node does, and reads the same file, whose plant is the shipped one) or ``estimate`` (the
    ``contact_force`` node on ``rig_file``, an identified one; the sim on the shipped rig).
    ``run`` runs the ``scripts/launch.sh`` command (and raises if it fails)."""
    config = load_sim_config()
    bag = out / f'{sample}_{law}_{force}_bag'
    params = out / f'{sample}_{law}_{force}.yaml'
    rig_line = f'    rig_file: "{rig_file}"\n' if rig_file else ''
    text = ('/**/sim:\n  ros__parameters:\n'
            f'    sim_file: "{_sim_file(sample, out)}"\n    max_duration_s: {duration_s}\n'
            + (rig_line if force == 'sensor' else '')
            + f'/**/controller:\n  ros__parameters:\n    controller: "{law}"\n{rig_line}'
            f'/**/recorder:\n  ros__parameters:\n    output: "{bag}"\n')
    nodes = ['gastro_bags:recorder', 'gastro_sim:sim', 'gastro_sequencer:sequencer',
             'gastro_control:controller']
    if force == 'estimate':
        text += ('/**/contact_force:\n  ros__parameters:\n'
                 f'    sensor_filter_cutoff_hz: {config.sensor.filter_cutoff_hz}\n'
                 f'    sensor_filter_order: {config.sensor.filter_order}\n{rig_line}')
        nodes.append('gastro_control:contact_force')
    params.write_text(text, encoding='utf-8')
    command = [str(ROOT / 'scripts' / 'launch.sh'), '--ready', 'recorder',
               '--params', str(ROOT / 'config' / 'sim_graph.yaml'), '--params', str(params),
               '--until', 'sim', '--log-dir', str(out / f'{sample}_{law}_{force}_log'), '--',
               *nodes]
    run(command)
    return bag


def true_contact_force(bag: Path, namespace: str, channels: tuple[str, ...]) -> dict:
    """The simulator's true push per channel from ``sim/contact_force``, as analysis series."""
    from gastro_bags.bag_reader import BagFiles
    from gastro_bags.bagdata import Series
    from gastro_bags.typesupport import jazzy_typestore

    typestore = jazzy_typestore()
    topic = f'{namespace}/sim/contact_force'
    stamps, forces = [], []
    for _, _, raw in BagFiles(bag).messages({topic}):
        msg = typestore.deserialize_cdr(raw, 'sensor_msgs/msg/JointState')
        stamps.append(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9)
        forces.append([msg.effort[list(msg.name).index(name)] for name in channels])
    if not stamps:
        raise SystemExit(f'{bag}: no {topic}')
    stamps, forces = np.asarray(stamps), np.asarray(forces, dtype=float)
    return {name: Series(stamps, forces[:, j]) for j, name in enumerate(channels)}


def bag_figures(bag: Path, rig, *, skip_s: float, force: str,
                channels: list[str] | None = None) -> dict[str, tuple[float, float, float]]:
    """Per channel the sample touched (or each of ``channels``): (mean force, time above,
    RMSE outside contact), by ``gastro_bags.analysis`` on the bag. ``sensor``: from the
    recorded ``<ch>/contact_force`` (the measured force, what an operator's analysis has);
    ``estimate``: the recorded force is the estimate, so the simulator's true push
    (``sim/contact_force``) stands in its place, as a force sensor beside it would."""
    from dataclasses import replace

    from gastro_bags.analysis import analyze_run
    from gastro_bags.bagdata import load_bag

    data = load_bag(bag, channels=rig.channel_names)
    if force == 'estimate':
        data = replace(data, contact_force=true_contact_force(bag, data.namespace,
                                                              rig.channel_names))
    missing = [name for name in rig.channel_names if name not in data.contact_force]
    if missing:
        raise SystemExit(f'{bag}: no contact force recorded for {", ".join(missing)}')
    threshold = rig.admittance.force_threshold_n
    figures = analyze_run(data, rig, transient_s=skip_s, contact_threshold_n=threshold).figures
    found = {}
    for channel in figures.channels:
        contact = channel.contact
        if contact is None:
            raise SystemExit(f'{bag}: {channel.channel}: no contact force in the window')
        wanted = (channel.channel in channels) if channels is not None else \
            contact.peak_force_n > 0.0
        if wanted:
            found[channel.channel] = (contact.mean_force_n, contact.time_above_s,
                                      contact.rmse_outside_contact_mm)
    return found


def graph_compare(rig, rig_file: str | None, sample: str, law: str, out: Path, *,
                  duration_s: float, skip_s: float, force: str,
                  run: Callable[[list[str]], None] = _run_graph
                  ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """:func:`compare` in the node graph: two lockstep runs (their bags reused when there)."""
    figures: dict[str, dict[str, tuple[float, float, float]]] = {}
    for name in (law, f'admittance_{law}'):
        bag = out / f'{sample}_{name}_{force}_bag'
        if not (bag / 'metadata.yaml').is_file():
            bag = graph_run(sample, name, out, duration_s=duration_s, force=force,
                            rig_file=rig_file, run=run)
        # the channels the sample touches under the law alone, for both runs
        figures[name] = bag_figures(bag, rig, skip_s=skip_s, force=force,
                                    channels=list(figures[law]) if figures else None)
    alone, shaped = figures[law], figures[f'admittance_{law}']
    channels = list(alone)
    if not channels:
        raise SystemExit(f'{sample}: {law} alone never touched the sample in the graph')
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
    parser.add_argument('--calibrate', action='store_true',
                        help='calibrate the estimate on a free-motion run of each law first '
                             '(the law alone, the lumen empty) and feed the calibrated one')
    args = parser.parse_args(argv)
    if args.identify:
        if not Path(args.identify).is_file():
            identify_simulated_rig(Path(args.identify))
        args.rig_file = args.identify
    rig_file = str(Path(args.rig_file).resolve()) if args.rig_file else None
    rig = load_rig(rig_file)
    graph_rig_file = rig_file
    if args.graph:
        out = Path(args.graph).resolve()
        out.mkdir(parents=True, exist_ok=True)
        if args.force == 'sensor':
            graph_rig_file = str(force_sensor_rig_file(rig_file, out))
            rig = load_rig(graph_rig_file)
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
    calibrations = {}
    for sample in args.samples:
        for law in args.laws:
            if args.graph:
                alone, shaped, channels = graph_compare(
                    rig, graph_rig_file, sample, law, out, duration_s=args.duration,
                    skip_s=args.skip, force=args.force)
            else:
                if args.calibrate and law not in calibrations:
                    calibrations[law] = calibrate_free_motion(rig, law,
                                                              duration_s=args.duration)
                alone, shaped, channels = compare(rig, sample, law, duration_s=args.duration,
                                                  skip_s=args.skip, force=args.force,
                                                  calibration=calibrations.get(law))
            rows.append((sample, law, alone, shaped, channels))
            print(table_lines(rows[-1:], settings.force_threshold_n)[-3], flush=True)
    print((f'graph (lockstep, each node its own process; the controller fed '
           f'<ch>/contact_force from {GRAPH_FORCE[args.force]}; figures by gastro_bags '
           'analysis from the bags):\n' if args.graph else '')
          + '\n'.join(table_lines(rows, settings.force_threshold_n)))
    return 0 if all(goals_met(alone, shaped) for _, _, alone, shaped, _ in rows) else 1


def goals_met(alone: np.ndarray, shaped: np.ndarray) -> bool:
    change = [(s - a) / a if a else math.nan for a, s in zip(alone, shaped)]
    return all(c <= goal for c, goal in zip(change, GOALS))


if __name__ == '__main__':
    sys.exit(main())
