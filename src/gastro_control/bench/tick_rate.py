"""CPU per control tick of the controller core and per reference sample (prints, asserts nothing).

    source scripts/env.sh && python src/gastro_control/bench/tick_rate.py [--ticks N]

What one batch-run step spends outside the simulator: ``Controller.update`` of each law, called
as the batch runner calls it (measurements read back from float32, per-channel sample stamps),
on the rig's 7 channels and on an ensemble's wide rig of 64 x 7 = 448 channels, and the
sequencer core's ``sample(t)`` of the paper's sinusoid and of its sawtooth. Each figure is CPU
time (``time.process_time``) per call, the median of 5 batches, beside the 50 us budget of one
whole 5 ms step at 100x real time (issue 13) as a ratio (0.10: a tenth of the budget). The
inputs are made before timing, so only the call is counted.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from pathlib import Path

import numpy as np

from gastro_control.config import ControllerConfig
from gastro_control.controllers import CONTROLLER_NAMES, compiled, make_controller
from gastro_description.rig import Rig, load_rig
from gastro_description.signals import ReferenceSample
from gastro_sequencer.sequencer import Sequencer
from gastro_sequencer.settings import SequencerSettings, build_source

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
#: one whole batch-run step's CPU budget at 100x real time (5 ms / 100)
BUDGET_US = 50.0
DT = 0.005
MEMBERS = 64
#: distinct input sets cycled through (made before timing)
INPUT_SETS = 256


def wide(rig: Rig, members: int) -> Rig:
    """``rig``'s channels repeated ``members`` times, as an ensemble's controller core sees
    them (the same layout as gastro_sim.ensemble_batch.wide_rig)."""
    import dataclasses
    channels = tuple(dataclasses.replace(channel, name=f'{channel.name}@{m}')
                     for m in range(members) for channel in rig.channels)
    return dataclasses.replace(rig, channels=channels)


def inputs(channels: int) -> list[tuple[float, np.ndarray, ReferenceSample, np.ndarray]]:
    """(stamp, measured, reference, sample times) per tick: the paper's wave, tracked with a
    small lag, measured through float32 as the wire carries it."""
    omega = 2.0 * math.pi * 0.05
    sets = []
    for k in range(INPUT_SETS):
        t = k * DT
        phase = omega * t - 0.3 * np.arange(channels)
        reference = ReferenceSample(t, 0.006 + 0.004 * np.sin(phase),
                                    0.004 * omega * np.cos(phase),
                                    -0.004 * omega ** 2 * np.sin(phase))
        measured = (0.006 + 0.0039 * np.sin(phase - 0.05)).astype(np.float32).astype(np.float64)
        sets.append((t, measured, reference, np.full(channels, t)))
    return sets


def cpu_us_per_call(function, calls: int) -> float:
    """Median of 5 batches of ``calls`` calls, CPU microseconds per call."""
    samples = []
    for _ in range(5):
        start = time.process_time()
        for index in range(calls):
            function(index)
        samples.append((time.process_time() - start) / calls * 1e6)
    return statistics.median(samples)


def controller_cost(rig: Rig, name: str, profile: str, ticks: int) -> float:
    controller = make_controller(name, rig, ControllerConfig(profile=profile))
    sets = inputs(len(rig.channels))
    for t, measured, reference, times in sets[:3]:       # warm: past the first tick
        controller.update(t, DT, measured, reference, sample_times_s=times)

    def tick(index: int) -> None:
        t, measured, reference, times = sets[index % INPUT_SETS]
        t += (3 + index) * DT       # time advances (the FH-SDRE horizon moves on)
        controller.update(t, DT, measured, reference, sample_times_s=times + (3 + index) * DT)

    # the time shift above is part of the loop: measure it alone and take it off
    def shift_only(index: int) -> None:
        t, measured, reference, times = sets[index % INPUT_SETS]
        t += (3 + index) * DT
        times + (3 + index) * DT

    return cpu_us_per_call(tick, ticks) - cpu_us_per_call(shift_only, ticks)


def reference_cost(rig: Rig, wave: str, calls: int) -> float:
    sequencer = Sequencer(build_source(rig, SequencerSettings(preset='paper', wave=wave)))
    sequencer.start(0.0)
    sample = sequencer.sample
    return cpu_us_per_call(lambda index: sample(index * DT), calls)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--ticks', type=int, default=4000, help='calls per batch (7 channels)')
    args = parser.parse_args()
    rig = load_rig(RIG_FILE)
    rigs = ((len(rig.channels), rig, args.ticks),
            (MEMBERS * len(rig.channels), wide(rig, MEMBERS), max(100, args.ticks // 4)))
    engine = 'compiled' if compiled() else 'numpy fallback'
    print(f'gastro_control tick rate: CPU (process_time) per call, median of 5 batches, '
          f'{engine}, load average '
          f'{os.getloadavg()[0]:.2f}')
    print(f'{"what":44s} {"us/call":>9s} {"budget":>9s} {"ratio":>7s}')
    for profile in ('engineered', 'paper'):
        for channels, wide_or_not, ticks in rigs:
            for name in CONTROLLER_NAMES:
                cost = controller_cost(wide_or_not, name, profile, ticks)
                label = f'{name} update, {profile}, {channels} ch'
                print(f'{label:44s} {cost:9.2f} {BUDGET_US:7.1f}us {cost / BUDGET_US:7.3f}')
    for wave in ('sinusoid', 'sawtooth'):
        cost = reference_cost(rig, wave, args.ticks)
        label = f'sequencer sample(t), paper {wave}, {len(rig.channels)} ch'
        print(f'{label:44s} {cost:9.2f} {BUDGET_US:7.1f}us {cost / BUDGET_US:7.3f}')


if __name__ == '__main__':
    main()
