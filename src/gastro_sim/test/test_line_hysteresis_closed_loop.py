"""No chatter in closed loop on the simulator (the chatter bench's own run, issue 25 item 6):
with 0.1 mm sd of noise on every reading, the default line choice (by the reference's force,
the rig's minimum dwell) toggles no solenoid more than once a second, and tracks at least as
well as the old choice by the sign of the noisy force. Here, not in gastro_control's tests: it
runs gastro_sim's simulator, whose safety core is gastro_actuation's."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest


def _bench():
    path = Path(__file__).resolve().parents[1] / 'bench' / 'bench_chatter.py'
    spec = importlib.util.spec_from_file_location('bench_chatter', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize('wave', ['sinusoid', 'sawtooth'])
def test_a_noisy_sensor_makes_no_chatter_and_tracking_is_kept(wave) -> None:
    """30 s of the paper's 0.05 Hz wave (fh_sdre) with 0.1 mm sd of noise on every reading the
    controller gets; every toggle of every solenoid counted at the safety core's outputs."""
    bench = _bench()
    before = bench.run(variant='before', duration_s=30.0, controller='fh_sdre', seed=3,
                       skip_s=5.0, wave=wave)
    after = bench.run(variant='after', duration_s=30.0, controller='fh_sdre', seed=3,
                      skip_s=5.0, wave=wave)
    print(f'\n{wave} before: {before}\nafter: {after}')
    assert before['max_per_s'] > 10                  # the chatter this is about
    assert after['max_per_s'] <= 1
    assert after['controller_dwell_s'] == 1.0        # the rig's: 20 ms valve / 2 %
    # a 0.05 Hz wave needs two switches a period (sinusoid: each zero of the reference's
    # force; sawtooth: its fast return and its way up through the spring's rest): 6 a minute
    assert after['per_min'] <= 7
    # no tracking lost (the sawtooth's fast return switches at once, not after a decision)
    assert after['rmse_mm'] <= before['rmse_mm'] * 1.01


def test_the_safety_cores_net_alone_stops_a_chattering_controller() -> None:
    """The old line rule (the sign of the noisy force) with the safety core's line hysteresis
    as the only guard: the last net holds the solenoids to one toggle a second too."""
    net = _bench().run(variant='net only', duration_s=30.0, controller='fh_sdre', seed=3,
                       skip_s=5.0, wave='sinusoid')
    print(f'\nnet only: {net}')
    assert net['controller_dwell_s'] == 0.0 and net['net_dwell_s'] == 1.0
    assert net['max_per_s'] <= 1
