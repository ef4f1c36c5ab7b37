#!/usr/bin/env python3
"""Benchmark: the cost of one reference tick (evaluate the preview + serialize the message as
the node publishes it, ``reference_bytes``).

Run by hand: `source scripts/env.sh && python src/gastro_sequencer/bench/bench_reference.py`.
Prints the mean time per tick beside the tick budget at the default 50 Hz (20 ms) as a ratio;
the sequencer keeps up while the ratio is well below 1.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from rclpy.time import Time

from gastro_description.rig import load_rig
from gastro_sequencer.sequencer import Sequencer
from gastro_sequencer.sequencer_node import reference_bytes
from gastro_sequencer.settings import SequencerSettings, build_source

RATE_HZ = 50.0
POINTS = 21
STEP_NS = 50_000_000
TICKS = 2000


def bench(label: str, sequencer: Sequencer) -> None:
    offsets_ns = [k * STEP_NS for k in range(POINTS)]
    durations = []
    now_ns = 1_700_000_000_000_000_000
    for tick in range(TICKS):
        stamp_ns = now_ns + tick * 20_000_000
        started = time.perf_counter()
        values = sequencer.evaluate(np.array([(stamp_ns + o) * 1e-9 for o in offsets_ns]))
        reference_bytes(Time(nanoseconds=stamp_ns), sequencer.channel_names, offsets_ns, values)
        durations.append(time.perf_counter() - started)
    mean_s = statistics.fmean(durations)
    budget_s = 1.0 / RATE_HZ
    print(f'{label:<28} {mean_s * 1e6:8.1f} us/tick  budget {budget_s * 1e6:.0f} us  '
          f'ratio {mean_s / budget_s:.4f}  (p99 {np.percentile(durations, 99) * 1e6:.1f} us)')


def main() -> None:
    rig = load_rig()
    t0 = 1_700_000_000.0
    bench('sinusoid', Sequencer(build_source(rig, SequencerSettings()), running=True, t_s=t0))
    fading = Sequencer(build_source(rig, SequencerSettings()), running=True, t_s=t0,
                       transition_s=1e9)
    fading.set_source(t0, build_source(rig, SequencerSettings(wave='sawtooth')))
    bench('sinusoid -> sawtooth fade', fading)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / 'person.csv'
        times = np.arange(0.0, 600.0, 0.1)
        values = 6.0 + 4.0 * np.sin(2 * np.pi * 0.05 * times)
        path.write_text('time_s,displacement_mm\n' + '\n'.join(
            f'{t:.3f},{v:.6f}' for t, v in zip(times, values)) + '\n')
        recorded = build_source(rig, SequencerSettings(csv_file=str(path)))
        bench('recorded (6000 samples)', Sequencer(recorded, running=True, t_s=t0))


if __name__ == '__main__':
    main()
