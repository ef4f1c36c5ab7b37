#!/usr/bin/env python3
"""Benchmark: the safety core's cost per simulated step, against the simulator's step budget.

Run by hand: ``python src/gastro_actuation/bench/bench_safety_kernel.py [--steps 4000]``.
What :class:`gastro_sim.ensemble.SimulatorEnsemble` does with the rig's safety core at every
5 ms step: both commands of every channel (``submit_commands``), the displacements actuation
sees (``submit_displacements``) and the tick (``tick``: watchdog, interlock, line switching),
for 1 rig and for 64, compiled (numba) and interpreted (the same loops, as with
``GASTRO_NUMBA=0``); the motion check (its own module, compiled) measured apart. Each figure
beside the single-run budget (50 us for the whole simulated step, issue 13) as a ratio, and the
ensemble's per member. CPU time (process_time): the machine is shared.
No assertion: timings on a shared machine are noisy.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from gastro_actuation import safety_kernel
from gastro_actuation.safety import SafetyConfig, SafetyCore
from gastro_description.rig import load_rig

#: issue 13: one batch run at >= 100x real time: <= 50 us per 5 ms step, everything included
STEP_BUDGET_S = 50e-6
STEP_S = 0.005


def _cost(core: SafetyCore, steps: int) -> float:
    """CPU seconds per step."""
    members, channels = core.members, len(core.channel_names)
    rng = np.random.default_rng(0)
    pressure = np.ascontiguousarray(rng.uniform(0.0, 1e5, (members, channels)))
    vacuum = np.zeros((members, channels))
    reading = np.full((members, channels), 0.008)
    arrived = np.ones((members, channels), dtype=bool)
    start = time.process_time()
    for k in range(steps):
        t = k * STEP_S
        core.submit_displacements(t, reading, arrived)
        core.submit_commands(t, pressure, vacuum)
        core.tick(t)
    return (time.process_time() - start) / steps


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=4000)
    args = parser.parse_args()
    rig = load_rig()
    engines = [('compiled', True), ('interpreted', False)] if safety_kernel.compiled() else \
        [('interpreted', False)]
    load = os.getloadavg()[0]
    print(f'safety core per simulated step (CPU), budget {STEP_BUDGET_S * 1e6:.0f} us for the '
          f'whole step; load average {load:.1f} on {os.cpu_count()} cores')
    for name, use_compiled in engines:
        saved = safety_kernel._COMPILED
        if not use_compiled:
            safety_kernel._COMPILED = None
        try:
            for members in (1, 64):
                for motion in (False, True):
                    config = SafetyConfig.from_rig(rig, motion_check=motion)
                    core = SafetyCore(rig.channel_names, config, members=members)
                    _cost(core, 50)                  # warm
                    per_step = _cost(core, args.steps if members == 1 else args.steps // 8)
                    what = 'with the motion check' if motion else 'rules only'
                    print(f'  {name:<11} {members:>2} member(s) {what:<22} '
                          f'{per_step * 1e6:8.1f} us/step  {per_step / members * 1e6:6.2f} '
                          f'us/member   {per_step / members / STEP_BUDGET_S:5.3f} of the '
                          f'{STEP_BUDGET_S * 1e6:.0f} us budget per member-step')
        finally:
            safety_kernel._COMPILED = saved
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
