"""The contact gate's rules on windows worked out by hand (gastro_control.contact_gate).

A channel is held still at a depth under a pressure, so that the contact-force estimate
settles at the closed-form balance ``A (1 - a d / D) p - k (d + beta d^3 / (3 D^2))`` (Table 3,
computed here from the rig file, not by the estimator's code); the gate is then asked about one
window with the monitor's figures given explicitly.
"""

from __future__ import annotations

import numpy as np
import pytest

from gastro_control.contact_gate import CONTACT_STIFFNESS_RATIO, FREE_MEMORY_S, ContactGate
from gastro_description.rig import load_rig

RIG = load_rig()
COUNT = len(RIG.channel_names)
J = 2                                  # ma1
DT = 0.005
SPAN = RIG.course.max_m - RIG.course.neutral_m


def _balance_n(depth_m: float, pressure_pa: float) -> float:
    area = RIG.channels[J].effective_area_m2 * (1.0 - RIG.bellows.area_slope * depth_m / SPAN)
    spring = RIG.rispa.k_t_n_per_m * (depth_m + RIG.bellows.stiffening * depth_m ** 3
                                      / (3.0 * SPAN ** 2))
    return area * pressure_pa - spring


def _free_pressure_pa(depth_m: float) -> float:
    """The pressure that holds a free ring at ``depth_m`` (the balance is 0 there)."""
    area = RIG.channels[J].effective_area_m2 * (1.0 - RIG.bellows.area_slope * depth_m / SPAN)
    return (_balance_n(depth_m, 0.0) * -1.0) / area


class _Held:
    """A gate fed a channel held at one (depth, pressure) after another."""

    def __init__(self) -> None:
        self.gate = ContactGate(RIG, window_s=RIG.health.window_s)
        self.t = 0.0

    def hold(self, depth_m: float, pressure_pa: float, seconds: float = 2.0) -> None:
        command = np.zeros(COUNT)
        measured = np.full(COUNT, RIG.course.neutral_m)
        command[J] = pressure_pa
        measured[J] = RIG.course.neutral_m + depth_m
        for _ in range(int(seconds / DT)):
            self.gate.observe(self.t, command, measured)
            self.t += DT


def _gate_held(depth_m: float, pressure_pa: float, seconds: float = 2.0) -> ContactGate:
    held = _Held()
    held.hold(depth_m, pressure_pa, seconds)
    return held.gate


def _free_then_pressed(free_depth_m: float, depth_m: float, pressure_pa: float) -> _Held:
    """Free at ``free_depth_m`` (judged: the reference), then held at (depth, pressure)."""
    held = _Held()
    pressure_free = _free_pressure_pa(free_depth_m)
    held.hold(free_depth_m, pressure_free)
    free = _judge(held.gate, shortfall_n=0.0, depth_m=free_depth_m,
                  commanded_n=_balance_n(free_depth_m, pressure_free) + 1.0, short=False)
    assert abs(free.force_n[J]) < 0.01
    held.hold(depth_m, pressure_pa)
    return held


def _judge(gate: ContactGate, *, shortfall_n: float, depth_m: float, commanded_n: float,
           bound_n: float = 0.5, short: bool = True, evaluable: bool = True):
    def one(value, fill):
        out = np.full(COUNT, fill)
        out[J] = value
        return out
    return gate.judge(short=one(short, False), evaluable=one(evaluable, False),
                      shortfall_n=one(shortfall_n, 0.0), bound_n=one(bound_n, 1.0),
                      commanded_n=one(commanded_n, 0.0), depth_m=one(depth_m, 0.0),
                      noise_n=one(0.1, 0.0), depth_noise_m=one(5e-5, 0.0))


def test_the_estimate_settles_at_the_closed_form_balance() -> None:
    depth, pressure = 0.002, 50000.0
    gate = _gate_held(depth, pressure)
    judgement = _judge(gate, shortfall_n=_balance_n(depth, pressure), depth_m=depth,
                       commanded_n=1.0)
    assert judgement.force_n[J] == pytest.approx(_balance_n(depth, pressure), abs=0.01)
    assert np.isfinite(judgement.sd_n[J]) and judgement.sd_n[J] > 0.0


def _area_force_n(depth_m: float, pressure_pa: float) -> float:
    return _balance_n(depth_m, pressure_pa) - _balance_n(depth_m, 0.0)


def test_a_ring_pressing_past_where_it_was_free_is_contact() -> None:
    # free at 1.5 mm, then 0.5 mm deeper under 50 kPa: the rest of the force (~2.4 N) is what
    # a sample of up to 10 k_t (3.25 N over 0.5 mm) can push
    held = _free_then_pressed(0.0015, 0.002, 50000.0)
    force = _balance_n(0.002, 50000.0)
    judgement = _judge(held.gate, shortfall_n=force, depth_m=0.002,
                       commanded_n=_area_force_n(0.002, 50000.0))
    assert judgement.free_depth_m[J] == pytest.approx(0.0015)
    assert judgement.allowance_n[J] > CONTACT_STIFFNESS_RATIO * RIG.rispa.k_t_n_per_m * 0.0005
    assert judgement.explained[J]
    assert not judgement.explained[[i for i in range(COUNT) if i != J]].any()


def test_a_shortfall_that_grows_where_the_ring_was_free_is_not_contact() -> None:
    # a leak or a stuck regulator: the commands rise to 60 kPa, the ring stays where the model
    # held a moment ago, so the whole shortfall (~3.2 N) appeared with no closing (a touch
    # gives no force without pressing deeper)
    held = _free_then_pressed(0.002, 0.002, 60000.0)
    force = _balance_n(0.002, 60000.0)
    judgement = _judge(held.gate, shortfall_n=force, depth_m=0.002,
                       commanded_n=_area_force_n(0.002, 60000.0))
    assert force > judgement.allowance_n[J]
    assert not judgement.explained[J]


def test_a_shortfall_that_grows_while_the_ring_retracts_is_not_contact() -> None:
    # contact at 2.5 mm (explained), then the ring retracts to 2.0 mm while the shortfall
    # grows by 3 N: a sample's force falls on release; a leak's grows
    held = _free_then_pressed(0.0015, 0.0025, 60000.0)
    pressed = _balance_n(0.0025, 60000.0)
    assert _judge(held.gate, shortfall_n=pressed, depth_m=0.0025,
                  commanded_n=_area_force_n(0.0025, 60000.0)).explained[J]
    held.hold(0.002, 60000.0 + 3.0 / RIG.channels[J].effective_area_m2)
    retracted = _balance_n(0.002, 60000.0 + 3.0 / RIG.channels[J].effective_area_m2)
    judgement = _judge(held.gate, shortfall_n=retracted, depth_m=0.002,
                       commanded_n=_area_force_n(0.002, 60000.0) + 3.0)
    assert retracted > pressed + 2.5
    assert not judgement.explained[J]
    # the same retraction with the shortfall falling, as a sample's does, stays contact
    released = _balance_n(0.002, 50000.0)
    held.hold(0.002, 50000.0)
    assert released < pressed
    assert _judge(held.gate, shortfall_n=released, depth_m=0.002,
                  commanded_n=_area_force_n(0.002, 50000.0)).explained[J]


def test_a_shortfall_the_estimate_does_not_see_is_not_contact() -> None:
    # the ring stands at 2 mm with nothing commanded: the estimate reads the spring pulling
    # back (negative), no contact; a shortfall of the monitor's there is something else
    gate = _gate_held(0.002, 0.0)
    judgement = _judge(gate, shortfall_n=2.0, depth_m=0.002, commanded_n=1.0)
    assert judgement.force_n[J] < 0.0
    assert not judgement.explained[J]


def test_the_vacuum_side_and_a_retracted_ring_are_never_contact() -> None:
    depth, pressure = 0.002, 50000.0
    force = _balance_n(depth, pressure)
    gate = _gate_held(depth, pressure)
    assert not _judge(gate, shortfall_n=force, depth_m=depth, commanded_n=-1.0).explained[J]
    assert not _judge(gate, shortfall_n=force, depth_m=-0.001, commanded_n=1.0).explained[J]


def test_only_a_short_finding_is_judged() -> None:
    depth, pressure = 0.002, 50000.0
    gate = _gate_held(depth, pressure)
    assert not _judge(gate, shortfall_n=_balance_n(depth, pressure), depth_m=depth,
                      commanded_n=1.0, short=False).explained[J]


def test_bad_settings_are_refused_by_name() -> None:
    with pytest.raises(ValueError, match='stiffness_ratio_max'):
        ContactGate(RIG, window_s=0.5, stiffness_ratio_max=0.0)


def test_a_ring_that_retracts_under_held_commands_is_not_contact() -> None:
    # a leak during a squeeze: explained at 2.5 mm, then the ring retracts 0.5 mm while the
    # commands hold 60 kPa (the shortfall grows by the spring's 0.33 N only: within the touch
    # rule's tolerance; the retraction is what gives it away)
    held = _free_then_pressed(0.0015, 0.0025, 60000.0)
    assert _judge(held.gate, shortfall_n=_balance_n(0.0025, 60000.0), depth_m=0.0025,
                  commanded_n=_area_force_n(0.0025, 60000.0)).explained[J]
    held.hold(0.002, 60000.0)
    judgement = _judge(held.gate, shortfall_n=_balance_n(0.002, 60000.0), depth_m=0.002,
                       commanded_n=_area_force_n(0.0025, 60000.0))
    assert not judgement.explained[J]
    # the same retraction after the commands fell by what it takes (a release) stays contact
    fell = (1.0 - RIG.health.model_force_uncertainty) * RIG.rispa.k_t_n_per_m * 0.0005
    judgement = _judge(held.gate, shortfall_n=_balance_n(0.002, 60000.0) - 1.2 * fell,
                       depth_m=0.002, commanded_n=_area_force_n(0.0025, 60000.0) - 1.2 * fell)
    assert judgement.explained[J]


def test_a_shortfall_where_the_ring_closed_freely_a_wave_ago_is_not_contact() -> None:
    # the ring closed freely to 2.5 mm (the last wave), then a leak: the same pressing as the
    # first test, now at a depth where no contents can lie
    held = _Held()
    pressure_free = _free_pressure_pa(0.0025)
    held.hold(0.0025, pressure_free)
    _judge(held.gate, shortfall_n=0.0, depth_m=0.0025,
           commanded_n=_balance_n(0.0025, pressure_free) + 1.0, short=False)
    pressure_free = _free_pressure_pa(0.0015)
    held.hold(0.0015, pressure_free)
    _judge(held.gate, shortfall_n=0.0, depth_m=0.0015,
           commanded_n=_balance_n(0.0015, pressure_free) + 1.0, short=False)
    held.hold(0.002, 50000.0)
    judgement = _judge(held.gate, shortfall_n=_balance_n(0.002, 50000.0), depth_m=0.002,
                       commanded_n=_area_force_n(0.002, 50000.0))
    assert not judgement.explained[J]
    # forgotten after FREE_MEMORY_S: the same window is contact again
    held.hold(0.002, 50000.0, seconds=FREE_MEMORY_S)
    assert _judge(held.gate, shortfall_n=_balance_n(0.002, 50000.0), depth_m=0.002,
                  commanded_n=_area_force_n(0.002, 50000.0)).explained[J]
