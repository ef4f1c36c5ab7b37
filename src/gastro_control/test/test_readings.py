"""The readings door (gastro_control.readings): what is refused, why, and what is counted."""

from __future__ import annotations

import math

import pytest

from gastro_control.readings import (
    FUTURE_TOLERANCE_S,
    REFUSAL_KINDS,
    ReadingDoor,
    ReadingLimits,
    ReadingLimitsError,
    reading_refusal,
)
from gastro_description.rig import load_rig

RIG = load_rig()
LIMITS = ReadingLimits.from_rig(RIG)
# float32 as on the wire: 0.018 arrives as 0.017999999225...
WIRE_MAX = 0.017999999225139618


def refusal(value_m: float, *, low: float = 0.0, high: float = WIRE_MAX, stamp_s: float = 10.0,
            now_s: float = 10.0):
    return reading_refusal(LIMITS, value_m=value_m, min_range_m=low, max_range_m=high,
                           stamp_s=stamp_s, now_s=now_s)


def test_limits_come_from_the_rig() -> None:
    assert (LIMITS.course_min_m, LIMITS.course_max_m) == (RIG.course.min_m, RIG.course.max_m)
    assert LIMITS.margin_m == RIG.limits.reading_margin_m == 0.001
    # the margin is far beyond one reading's noise: noise alone is never refused
    assert LIMITS.margin_m >= 50 * RIG.health.raw_noise_m
    assert LIMITS.future_tolerance_s == FUTURE_TOLERANCE_S


@pytest.mark.parametrize('value', [0.0, 0.006, WIRE_MAX, -0.001, 0.0189])
def test_readings_inside_the_course_and_margin_are_used(value) -> None:
    assert refusal(value) is None


@pytest.mark.parametrize(('value', 'kind', 'text'), [
    (math.nan, 'not_finite', 'reading nan is not finite'),
    (math.inf, 'not_finite', 'reading inf is not finite'),
    (-1.0, 'outside_range', 'reading -1000.000 mm outside the message range 0.000 .. 18.000 mm '
                            '(margin 1 mm)'),
    (-0.00101, 'outside_range', 'reading -1.010 mm'),
    (6.0, 'outside_range', 'reading 6000.000 mm'),            # millimetres written as metres
])
def test_impossible_readings_are_refused_with_the_reason(value, kind, text) -> None:
    refused = refusal(value)
    assert refused is not None and refused.kind == kind and refused.kind in REFUSAL_KINDS
    assert refused.reason.startswith(text), refused.reason


def test_the_course_bounds_a_range_message_that_claims_more() -> None:
    refused = refusal(0.025, high=0.05)
    assert refused.kind == 'outside_course'
    assert refused.reason == ('reading 25.000 mm outside the course 0.000 .. 18.000 mm '
                              '(margin 1 mm)')
    # and a message narrower than the course bounds its own readings
    assert refusal(0.012, high=0.01).kind == 'outside_range'


@pytest.mark.parametrize(('low', 'high'), [(0.0, 0.0), (math.nan, 0.018), (0.018, 0.0)])
def test_a_message_without_a_valid_range_is_refused(low, high) -> None:
    assert refusal(0.006, low=low, high=high).kind == 'no_valid_range'


def test_a_stamp_ahead_of_the_node_clock_is_refused_beyond_the_tolerance() -> None:
    assert refusal(0.006, stamp_s=10.0 + FUTURE_TOLERANCE_S, now_s=10.0) is None
    refused = refusal(0.006, stamp_s=20.0, now_s=10.0)
    assert refused.kind == 'future'
    assert refused.reason == 'stamped 10.000 s ahead of the node clock (tolerance 0.25 s)'
    assert refusal(0.006, stamp_s=1.0, now_s=10.0) is None      # old is stale, not refused
    # before the node clock started (sim time before the first /clock) stamps are not judged
    assert refusal(0.006, stamp_s=20.0, now_s=0.0) is None


def test_the_door_counts_per_channel_and_clears_on_the_next_good_reading() -> None:
    door = ReadingDoor(('pa1', 'pa2'), LIMITS)
    good = {'min_range_m': 0.0, 'max_range_m': WIRE_MAX, 'stamp_s': 1.0, 'now_s': 1.0}
    assert door.check(0, value_m=0.006, **good) is None
    assert door.check(0, value_m=-1.0, **good).kind == 'outside_range'
    assert door.check(0, value_m=math.nan, **good).kind == 'not_finite'
    assert door.refusals == [2, 0] and door.refused_now == [True, False]
    assert door.last_reason[0] == 'reading nan is not finite' and door.last_reason[1] == ''
    assert door.check(0, value_m=0.007, **good) is None
    assert door.refused_now == [False, False]
    assert door.refusals == [2, 0] and door.last_reason[0] == 'reading nan is not finite'


@pytest.mark.parametrize('changes', [{'course_min_m': 0.02}, {'margin_m': -1e-3},
                                     {'future_tolerance_s': math.nan}])
def test_limits_that_make_no_sense_are_refused(changes) -> None:
    values = {'course_min_m': 0.0, 'course_max_m': 0.018, 'margin_m': 0.001,
              'future_tolerance_s': 0.25} | changes
    with pytest.raises(ReadingLimitsError):
        ReadingLimits(**values)
