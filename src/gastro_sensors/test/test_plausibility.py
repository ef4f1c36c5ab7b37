"""The sensors' own plausibility checks through the register-level fakes (smbus2-level calls).

A sweep over the fake TCA9548A + seven fake VCNL4040s with 2 counts of read noise (the
datasheet-like noise the simulator also uses): healthy readings, moving, raise nothing; a sensor
frozen (its counts stop changing) is flagged 'stuck counts' after the rig's ``stuck_sweeps``; a
step larger than the bellows can move in one period is flagged 'implausible jump' at once.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from gastro_description.rig import load_rig
from gastro_sensors.plausibility import PlausibilityCheck, max_bellows_speed_m_s
from gastro_sensors.sweep import SensorSweep, SweepOptions
from gastro_testing.fake_sensor_bus import DEFAULT_ORIGIN_OFFSET_M, build_fake_rig_bus

RIG = load_rig(Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' /
               'rig.yaml')
PORTS = {channel.name: channel.mux_port for channel in RIG.channels}
READ_S = 0.5e-3  # each reading advances the clock: 7 readings = 3.5 ms a sweep


def _setup(seed: int = 3):
    rng = np.random.default_rng(seed)
    ticks = itertools.count()
    bus, _, sensors = build_fake_rig_bus(PORTS, noise=lambda: rng.normal(0.0, 2.0))
    sweep = SensorSweep(bus, RIG, clock=lambda: next(ticks) * READ_S,
                        options=SweepOptions(filter_cutoff_hz=0.0))
    sweep.initialise(require_all=True)
    return sweep, sensors, PlausibilityCheck(RIG)


def _run(sweep, check, sweeps: int, before=None) -> list[tuple[int, str, str]]:
    verdicts = []
    for k in range(sweeps):
        if before is not None:
            before(k)
        for reading in sweep.sweep().readings:
            verdict = check.update(reading.channel, reading.stamp_s, int(reading.counts),
                                   reading.displacement_m)
            if verdict.problem:
                verdicts.append((k, reading.channel, verdict.problem))
    return verdicts


def test_the_bellows_speed_bound_comes_from_the_rig() -> None:
    # (79 mm^2 x the pressure limit + 0.65 N/mm x 18 mm) / 1 N.s/mm (19.2 mm/s at 95 kPa)
    expected = (7.9e-5 * RIG.limits.pressure_max_pa + 650 * 0.018) / 1000
    assert math.isclose(max_bellows_speed_m_s(RIG), expected)


def test_healthy_moving_sensors_raise_nothing() -> None:
    sweep, sensors, check = _setup()

    def move(k: int) -> None:  # every bellows on a 0.05 Hz, 4 mm wave, as fast as the paper's
        for j, sensor in enumerate(sensors.values()):
            sensor.distance_m = DEFAULT_ORIGIN_OFFSET_M + 0.006 + 0.004 * math.sin(
                2 * math.pi * 0.05 * k * 7 * READ_S + j)

    assert _run(sweep, check, 3000, move) == []


def test_a_frozen_sensor_is_stuck_after_the_rigs_sweep_count() -> None:
    sweep, sensors, check = _setup()
    assert _run(sweep, check, 50) == []
    sensors['ma1'].noise = None  # its counts stop changing: the bellows is still, no noise
    verdicts = _run(sweep, check, 2 * RIG.health.stuck_sweeps)
    first = verdicts[0]
    print(f'\nFIGURE stuck counts flagged after {first[0] + 1} sweeps '
          f'(rig stuck_sweeps {RIG.health.stuck_sweeps})')
    assert {channel for _, channel, _ in verdicts} == {'ma1'}
    assert first[2] == 'stuck counts' and first[0] + 1 <= RIG.health.stuck_sweeps
    rng = np.random.default_rng(5)
    sensors['ma1'].noise = lambda: rng.normal(0.0, 2.0)  # alive again: the verdict clears
    _run(sweep, check, 3)
    assert check.verdict('ma1').problem == ''


def test_a_step_faster_than_the_bellows_is_an_implausible_jump() -> None:
    sweep, sensors, check = _setup()
    assert _run(sweep, check, 20) == []
    sensors['ta2'].distance_m += 0.003  # 3 mm in one 3.5 ms sweep: ~860 mm/s
    verdicts = _run(sweep, check, 1)
    assert verdicts == [(0, 'ta2', 'implausible jump')]
    assert check.verdict('ta2').detail.startswith('3.')
    assert _run(sweep, check, 5) == []  # the new level is plausible from then on
