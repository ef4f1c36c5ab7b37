"""Batch runner: the simulated rig stepped in-process with a controller core and a reference.

Pure module (no rclpy, no DDS): for sweeps and quick experiments. Each step does exactly what the
lockstep graph does, in the same order, and hands the controller what the controller node hands
it, so the same seed gives the same trajectories:

    t_k = sim.t_s                           # the simulator's clock (t_k-1 + dt)
    s_k = t_k as a message stamp (integer ns) read back as seconds
    m = sim.wire_positions()                # displacement at t_k (float32, as Range carries it)
    r = reference(s_k)
    out = controller.update(s_k, s_k - s_k-1 (0 at the first tick), m, r, sample_times_s=s_k)
    sim.step(t_k, dt, out.pressure_cmd_pa, out.vacuum_cmd_pa)    # command, then advance

When it can (see :func:`run_batch`), that loop runs in compiled runs of steps
(:mod:`gastro_sim.run_kernel`: the controller's compiled tick and the fused rig step called from
one compiled loop, the reference sampled ahead); the numbers are the same, bit for bit.
Stepped from Python it is the ensembles' own loop (:func:`gastro_sim.ensemble_batch.run_ensemble`'s,
on this rig's one-member ensemble): the per-step loop is written once for both runners.

API::

    result = run_batch(rig, sim_config, controller, reference, duration_s=40.0)
    result.figures(skip_s=10.0)   # RMSE (mm) and control norm per channel and segment
    result.write_csv(path)        # one row per step: t, then per channel reference, measured,
                                  # true, force, pressure, vacuum

CLI: ``ros2 run gastro_sim batch --controller all --wave sinusoid --duration 40`` prints the
table of figures (definitions printed beside it) and can write every run's time series.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from gastro_control.metrics import (
    CONTROL_NORM_DEFINITION,
    RMSE_DEFINITION,
    WINDOW_DEFINITION,
)
from gastro_description.rig import Rig, RigDescriptionError, load_rig
from gastro_description.signals import ReferenceSample
from gastro_sim import ensemble_batch
from gastro_sim.batch_result import (
    BatchError,
    BatchResult,
    ControllerCore,
    Figures,
    wire_time_s,
)
from gastro_sim.config import PLANTS, SimConfig, SimConfigError, load_sim_config
from gastro_sim.faults import Faults
from gastro_sim.simulator import Simulator

__all__ = [
    'BatchError',
    'BatchResult',
    'ControllerCore',
    'Figures',
    'main',
    'run_batch',
    'sequencer_reference',
    'wire_time_s',
]


def run_batch(rig: Rig, sim_config: SimConfig, controller: ControllerCore,
              reference: Callable[[float], ReferenceSample], *, duration_s: float,
              t0_s: float = 0.0, faults: Faults | None = None,
              fault_schedule: Sequence[tuple[float, Faults]] = (),
              metadata: dict[str, str] | None = None,
              compiled: bool | None = None) -> BatchResult:
    """Run ``duration_s`` of simulated time from ``t0_s`` (see the module docstring).

    ``fault_schedule``: (time, faults) pairs applied when the run reaches each time.
    ``compiled``: run the loop in compiled runs of steps (default: when it can, i.e. the fused
    rig step is there, no fault schedule, and the core ticks compiled, see
    :meth:`gastro_control.controllers.Controller.kernel_arguments`), or step by step from
    Python (False; the same numbers). True when it cannot is a :class:`BatchError`. The
    reference must be a function of time alone: compiled runs sample it up to 256 steps ahead.
    """
    dt = sim_config.step_s
    if not (math.isfinite(duration_s) and duration_s >= dt):
        raise BatchError(f'duration_s must be at least one step ({dt} s), got {duration_s!r}')
    steps = int(round(duration_s / dt))
    sim = Simulator(rig, sim_config, faults=faults, t0_s=t0_s)
    channels = len(rig.channels)
    shape = (steps, channels)
    t = np.empty(steps)
    arrays = {name: np.empty(shape) for name in (
        'reference', 'measured', 'true', 'force', 'pressure', 'vacuum', 'chamber')}
    #: the contact sample's true push per channel (stays 0 without a sample)
    contact = np.zeros(shape)
    schedule = sorted(fault_schedule, key=lambda item: item[0])
    if schedule:
        plan, refusal = None, 'a fault schedule runs step by step'
    elif compiled is False:
        plan, refusal = None, ''
    else:
        plan, refusal = ensemble_batch._compiled_plan(
            sim.ensemble, [(controller, slice(0, 1))], [(reference, slice(0, 1))], 1)
    if compiled and plan is None:
        raise BatchError(f'compiled=True, but this run cannot be compiled: {refusal}')
    if plan is not None:
        # the per-step loop in compiled runs of steps (gastro_sim.run_kernel; the same
        # numbers), recording into these arrays as a one-member ensemble's (members, steps,
        # channels)
        ensemble_batch._run_compiled(sim.ensemble, plan, reference, steps, dt, t,
                                     {name: values[None] for name, values in arrays.items()})
    else:
        # the ensembles' per-step loop, on this rig's one-member ensemble (one loop, not two)
        recorded = {name: values[None] for name, values in arrays.items()}
        if sim_config.contact.sample != 'none':
            # the sample's true push on each channel's sensed RiSPA (the fused step has none)
            recorded['contact'] = contact[None]
        ensemble_batch._run_stepwise(sim.ensemble, [(controller, slice(0, 1))],
                                     [(reference, slice(0, 1))], steps, dt, t, recorded,
                                     schedule=schedule)
    info = {'seed': str(sim_config.seed), 'step_s': repr(dt),
            'food_volume_m3': repr(sim_config.food.volume_m3), 'sim_file': sim_config.source}
    info.update(metadata or {})
    return BatchResult(
        channel_names=rig.channel_names,
        channel_segments=tuple(c.segment for c in rig.channels),
        t_s=t, reference_m=arrays['reference'], measured_m=arrays['measured'],
        true_m=arrays['true'], force_n=arrays['force'], pressure_cmd_pa=arrays['pressure'],
        vacuum_cmd_pa=arrays['vacuum'], chamber_pressure_pa=arrays['chamber'], metadata=info,
        contact_force_n=contact)


def sequencer_reference(rig: Rig, *, wave: str = '', preset: str = 'paper',
                        phase_zero_s: float = 0.0,
                        **settings: object) -> Callable[[float], ReferenceSample]:
    """The reference the ``sequencer`` node plays, as a function of time (its own core).

    ``phase_zero_s``: when the wave starts (the node autostarts at its first tick).
    """
    from gastro_sequencer.sequencer import Sequencer
    from gastro_sequencer.settings import SequencerSettings, build_source

    values = SequencerSettings(preset=preset, wave=wave, **settings)
    sequencer = Sequencer(build_source(rig, values))
    sequencer.start(phase_zero_s)
    return sequencer.sample


# -- CLI ------------------------------------------------------------------------------------

def _table(rows: list[tuple[str, Figures]], segments: Sequence[str]) -> str:
    header = f'{"controller":<10} {"mean RMSE":>9} {"mean norm":>10}' + ''.join(
        f' {s.upper() + " RMSE":>9} {s.upper() + " norm":>9}' for s in segments)
    lines = [header, '-' * len(header)]
    for name, figures in rows:
        lines.append(f'{name:<10} {figures.mean_rmse_mm:>9.3f} {figures.mean_control_norm:>10.2f}'
                     + ''.join(f' {figures.segment_rmse_mm[s]:>9.3f} '
                               f'{figures.segment_control_norm[s]:>9.2f}' for s in segments))
    return '\n'.join(lines)


def _channel_windows(figures: Figures, rig: Rig) -> str:
    """Which window each channel's figures cover (the wave travels PA -> TA)."""
    parts = []
    for name in rig.channel_names:
        window = figures.channel_window_s.get(name)
        parts.append(f'{name} {window[0]:g}..{window[1]:g} s' if window is not None
                     else f'{name}: its wave never began (no figures)')
    return f'channel windows ({WINDOW_DEFINITION}): ' + ', '.join(parts)


def main(argv: Sequence[str] | None = None) -> int:
    """``batch``: run controllers on the simulated rig in-process and print their figures."""
    from gastro_control.config import ControllerConfig, ControllerConfigError
    from gastro_control.controllers import CONTROLLER_NAMES, make_controller
    from gastro_control.law_admittance import AdmittanceLaw, estimate_fed

    parser = argparse.ArgumentParser(prog='batch', description=main.__doc__)
    parser.add_argument('--controller', default='all',
                        help=f'one of {", ".join(CONTROLLER_NAMES)} or all (default)')
    parser.add_argument('--profile', default='engineered',
                        help='controller profile: engineered (default) | paper')
    parser.add_argument('--u-unit', default='newton',
                        help="the laws' input unit: newton (default) | kilopascal")
    parser.add_argument('--wave', default='sinusoid', help='sinusoid | sawtooth (default sinusoid)')
    parser.add_argument('--preset', default='paper', help='sequencer preset (default paper)')
    parser.add_argument('--wave-established', action='store_true',
                        help='every channel runs the wave from the start (the sequencer\'s '
                             'wave_established; a sample in MA or TA is reached at once)')
    parser.add_argument('--duration', type=float, default=40.0, help='simulated seconds')
    parser.add_argument('--skip', type=float, default=10.0,
                        help='seconds left out of the figures at the start (default 10)')
    parser.add_argument('--food-ml', type=float, default=None, help='food volume (ml)')
    parser.add_argument('--contact', default=None,
                        help="a contact sample of the sim file's contact section in the lumen "
                             '(gelatin_regular, gelatin_irregular, balloon; none: empty)')
    parser.add_argument('--seed', type=int, default=None)
    parser.add_argument('--sim-file', default=None)
    parser.add_argument('--plant', default='nominal', choices=PLANTS,
                        help='nominal (sim.yaml) or rig_like (config/rig_like.yaml over it)')
    parser.add_argument('--rig-file', default=None)
    parser.add_argument('--out-dir', default=None, help='write <controller>.csv here')
    parser.add_argument('--health', default='', choices=('', 'report', 'hold', 'stop'),
                        help="run the controller's health monitor with this reaction and print "
                             'its flags (default: off, the figures as the paper compares them)')
    args = parser.parse_args(argv)
    try:
        rig = load_rig(args.rig_file)
        config = load_sim_config(args.sim_file, plant=args.plant)
        if args.seed is not None:
            config = config.with_seed(args.seed)
        if args.food_ml is not None:
            config = config.with_food(args.food_ml * 1e-6)
        if args.contact is not None:
            config = config.with_contact(args.contact)
    except (RigDescriptionError, SimConfigError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    names = list(CONTROLLER_NAMES) if args.controller == 'all' else [args.controller]
    unknown = [name for name in names if name not in CONTROLLER_NAMES]
    if unknown:
        print(f'error: --controller: unknown {unknown[0]!r} (known: '
              f'{", ".join(CONTROLLER_NAMES)}, all)', file=sys.stderr)
        return 2
    try:
        controller_config = ControllerConfig(profile=args.profile, u_unit=args.u_unit)
    except ControllerConfigError as exc:
        print(f'error: --{exc.field.replace("_", "-")}: {exc.problem}', file=sys.stderr)
        return 2
    try:
        reference = sequencer_reference(rig, wave=args.wave, preset=args.preset,
                                        wave_established=args.wave_established)
    except ValueError as exc:
        print(f'error: --wave/--preset: {exc}', file=sys.stderr)
        return 2
    if args.duration <= args.skip:
        print('error: --duration must exceed --skip', file=sys.stderr)
        return 2
    rows = []
    contact_rows = []
    for name in names:
        controller = make_controller(name, rig, controller_config)
        if isinstance(controller.active_law, AdmittanceLaw):
            # what the contact_force node gives it in a graph: the estimate, fed each tick
            controller = estimate_fed(controller, step_s=config.step_s,
                                      sensor_filter_cutoff_hz=config.sensor.filter_cutoff_hz,
                                      sensor_filter_order=config.sensor.filter_order)
        if args.health:
            from gastro_control.health import HealthMonitor, MonitoredController
            controller = MonitoredController(controller,
                                             HealthMonitor(rig, reaction=args.health))
        result = run_batch(rig, config, controller, reference, duration_s=args.duration,
                           metadata={'controller': name, 'wave': args.wave,
                                     'profile': args.profile, 'u_unit': args.u_unit})
        rows.append((name, result.figures(skip_s=args.skip)))
        if config.contact.sample != 'none':
            contact_rows.append((name, result.contact_figures(
                threshold_n=rig.admittance.force_threshold_n, skip_s=args.skip)))
        if args.health:
            events = controller.monitor.events
            print(f'{name}: health flags ({args.health}): '
                  + (', '.join(f'{ch} {fault} at {t:.2f} s' for t, ch, fault in events)
                     or 'none'))
        if args.out_dir:
            out_dir = Path(args.out_dir)
            out_dir.mkdir(parents=True, exist_ok=True)
            result.write_csv(out_dir / f'{name}.csv')
    segments = [segment.name for segment in rig.segments]
    figures = rows[0][1]
    print(f'{args.profile} profile, u in {args.u_unit}; {args.wave}, {args.duration:g} s '
          f'simulated, figures over {figures.window_s[0]:g}..{figures.window_s[1]:g} s, '
          f'seed {config.seed}, food {config.food.volume_m3 * 1e6:g} ml')
    print(_table(rows, segments))
    print(_channel_windows(figures, rig))
    print(f'RMSE in mm: {RMSE_DEFINITION}')
    print(f'norm: {CONTROL_NORM_DEFINITION}; here {figures.samples} ticks at '
          f'{figures.rate_hz:g} Hz')
    if contact_rows:
        print(_contact_table(contact_rows, config.contact.sample,
                             rig.admittance.force_threshold_n))
    return 0


def _contact_table(rows: list[tuple[str, dict[str, tuple[float, float, float]]]], sample: str,
                   threshold_n: float) -> str:
    """The contact figures per controller, averaged over the channels the sample touches."""
    lines = [f'contact ({sample}; the simulator\'s true force on each channel\'s sensed RiSPA, '
             f'over the channels it touches): mean force (N, time average), time above '
             f'{threshold_n:g} N (rig admittance.force_threshold_n; s per channel), RMSE outside '
             'contact (mm; where the force is 0, against the unshaped reference)',
             f'{"controller":<20} {"channels":<12} {"mean F (N)":>10} {"above (s)":>9} '
             f'{"RMSE out (mm)":>13}']
    for name, per_channel in rows:
        if not per_channel:
            lines.append(f'{name:<20} (no channel touched the sample)')
            continue
        mean = np.mean(list(per_channel.values()), axis=0)
        lines.append(f'{name:<20} {",".join(per_channel):<12} {mean[0]:>10.3f} {mean[1]:>9.2f} '
                     f'{mean[2]:>13.3f}')
    return '\n'.join(lines)


if __name__ == '__main__':
    raise SystemExit(main())
