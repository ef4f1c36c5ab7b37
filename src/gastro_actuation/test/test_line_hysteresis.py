"""The line hysteresis of the safety core (issue 25): no solenoid chatter, tracking kept.

The rules on their own (pure core, time passed in), then a simulated run of the paper's wave
with a noisy sensor in which every toggle of every solenoid is counted in the core.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from gastro_actuation.safety import Line, SafetyConfig, SafetyCore
from gastro_description.rig import MAX_SWITCHING_SHARE, load_rig

RIG = load_rig()
CHANNELS = RIG.channel_names
CONFIG = SafetyConfig.from_rig(RIG, motion_check=False, line_hysteresis=True)
DT = 0.005
NEUTRAL_M = RIG.course.neutral_m


def test_the_hysteresis_is_off_unless_asked_for() -> None:
    off = SafetyConfig.from_rig(RIG)
    assert (off.solenoid_min_dwell_s, off.line_decision_time_s, off.pressure_switch_min_pa,
            off.vacuum_switch_min_pa) == (0.0, 0.0, 0.0, 0.0)
    channel = Channel(off)
    channel.hold(20e3, 2.0)
    assert channel.tick(-30e3).solenoid_line is Line.VACUUM       # every demand at once


def test_the_hysteresis_comes_from_the_valve_and_the_regulators() -> None:
    switch_s = RIG.pneumatics.solenoid_switch_time_s
    assert CONFIG.solenoid_min_dwell_s == pytest.approx(switch_s / MAX_SWITCHING_SHARE) == 1.0
    assert CONFIG.line_decision_time_s == CONFIG.solenoid_min_dwell_s
    assert CONFIG.pressure_switch_min_pa == RIG.pneumatics.pressure_regulator_min_pa == 1000.0
    assert CONFIG.vacuum_switch_min_pa == RIG.pneumatics.vacuum_regulator_min_pa == -1300.0


class Channel:
    """pa1 of a core fed a neutral displacement and one command pair per 5 ms tick."""

    def __init__(self, config: SafetyConfig = CONFIG) -> None:
        self.core = SafetyCore(CHANNELS, config)
        self.t = 0.0

    def tick(self, demand_pa: float):
        for channel in CHANNELS:
            self.core.submit_displacement(channel, self.t, NEUTRAL_M)
        pressure, vacuum = max(demand_pa, 0.0), min(demand_pa, 0.0)
        self.core.submit_pressure('pa1', self.t, self.t, pressure)
        self.core.submit_vacuum('pa1', self.t, self.t, vacuum)
        output = self.core.update(self.t).outputs[0]
        self.t += DT
        return output

    def hold(self, demand_pa: float, seconds: float):
        for _ in range(int(round(seconds / DT))):
            output = self.tick(demand_pa)
        return output

    @property
    def switches(self) -> int:
        return int(self.core.counts('line_switches')[0, 0])


def test_the_first_demand_after_rest_switches_at_once() -> None:
    channel = Channel()
    assert channel.tick(50e3).solenoid_line is Line.PRESSURE      # from the safe vacuum line
    assert channel.hold(50e3, 0.03).pressure_pa == 50e3            # after the switching time


def test_a_short_opposite_demand_keeps_the_line() -> None:
    """Noise flips a small force's sign for a few ticks: the average stays, so does the line;
    meanwhile the channel gives the held line's part of the demand (none)."""
    channel = Channel()
    channel.hold(20e3, 2.0)
    before = channel.switches
    output = channel.hold(-30e3, 0.1)         # 20 ticks the other way
    assert output.solenoid_line is Line.PRESSURE and output.pressure_pa == 0.0
    assert output.vacuum_pa == 0.0
    assert channel.hold(20e3, 0.01).pressure_pa == 20e3
    assert channel.switches == before


def test_a_lasting_opposite_demand_switches_once_its_average_crosses() -> None:
    channel = Channel()
    channel.hold(20e3, 2.0)
    ticks = 0
    while channel.tick(-30e3).solenoid_line is Line.PRESSURE:
        ticks += 1
        assert ticks < 1000
    # the average of 20 kPa then -30 kPa, a first-order filter of 1 s at 5 ms ticks, passes
    # the ITV0090's -1.3 kPa when 50 kPa (1 - 0.005)^n = 28.7 kPa
    expected = math.log(28.7 / 50.0) / math.log(1.0 - DT / CONFIG.line_decision_time_s)
    assert ticks == pytest.approx(expected, abs=1.0)
    assert channel.hold(-30e3, 0.03).vacuum_pa == -30e3


def test_a_demand_below_the_other_regulators_lower_end_never_switches() -> None:
    channel = Channel()
    channel.hold(20e3, 2.0)
    output = channel.hold(-1000.0, 5.0)       # vacuum of 1 kPa: the ITV0090 cannot make it
    assert output.solenoid_line is Line.PRESSURE


def test_the_line_is_held_its_minimum_dwell() -> None:
    channel = Channel(dataclasses.replace(CONFIG, line_decision_time_s=0.0))  # the dwell alone
    channel.hold(20e3, 2.0)
    switched_at = channel.t
    assert channel.tick(-30e3).solenoid_line is Line.VACUUM
    output = channel.hold(30e3, CONFIG.solenoid_min_dwell_s - 2 * DT)
    assert output.solenoid_line is Line.VACUUM and output.pressure_pa == 0.0
    while True:
        at = channel.t
        if channel.tick(30e3).solenoid_line is Line.PRESSURE:
            break
        assert at < switched_at + 2.0
    assert at - switched_at == pytest.approx(CONFIG.solenoid_min_dwell_s, abs=DT)


def test_going_safe_never_waits_and_does_not_delay_the_next_demand() -> None:
    channel = Channel()
    channel.hold(20e3, 2.0)
    channel.hold(-30e3, 1.0)                  # now on vacuum, switched within the last second
    assert channel.core.update(channel.t).outputs[0].solenoid_line is Line.VACUUM
    channel.hold(30e3, 1.5)
    assert channel.core.update(channel.t).outputs[0].solenoid_line is Line.PRESSURE
    channel.core.emergency_stop('test')
    assert channel.core.update(channel.t).outputs[0].solenoid_line is Line.VACUUM   # at once
    channel.core.release()
    channel.t += DT
    assert channel.tick(30e3).solenoid_line is Line.PRESSURE                        # at once
