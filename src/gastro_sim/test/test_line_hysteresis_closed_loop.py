"""The safety core's line hysteresis in closed loop on the simulator (the bench's own run):
a noisy sensor makes no chatter and tracking is kept. Here, not in gastro_actuation's tests: it
runs gastro_sim's simulator and gastro_control's controller, which depend on gastro_actuation."""

from __future__ import annotations

import importlib.util
from pathlib import Path


def _bench():
    path = Path(__file__).resolve().parents[1] / 'bench' / 'bench_chatter.py'
    spec = importlib.util.spec_from_file_location('bench_chatter', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_noisy_sensor_makes_no_chatter_and_tracking_is_kept() -> None:
    """30 s of the paper's 0.05 Hz wave (fh_sdre) with 0.1 mm sd of noise on every reading the
    controller gets; every toggle of every solenoid counted in the core."""
    bench = _bench()
    without = bench.run(hysteresis=False, duration_s=30.0, controller='fh_sdre', seed=3,
                        skip_s=5.0)
    with_ = bench.run(hysteresis=True, duration_s=30.0, controller='fh_sdre', seed=3,
                      skip_s=5.0)
    print(f'\nwithout: {without}\nwith: {with_}')
    assert without['max_per_s'] > 10                 # the chatter this is about
    assert with_['max_per_s'] <= 1
    # a 0.05 Hz wave around neutral needs a switch each half period: 6 a minute
    assert with_['per_min'] <= 12
    assert with_['rmse_mm'] <= without['rmse_mm']     # no tracking lost
