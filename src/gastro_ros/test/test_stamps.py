"""Stamp conversions: one rounding everywhere (the graph and the batch runner agree to the bit)."""

from __future__ import annotations

import random

from gastro_ros.stamps import (
    ns_to_s,
    ns_to_sec_nanosec,
    s_to_ns,
    sec_nanosec_to_s,
    seconds_to_stamp,
    stamp_to_ns,
    stamp_to_seconds,
)


def test_every_path_from_nanoseconds_to_seconds_rounds_alike() -> None:
    rng = random.Random(7)
    for _ in range(10_000):
        stamp_ns = rng.randrange(0, 10 ** 12)
        sec, nanosec = ns_to_sec_nanosec(stamp_ns)
        assert 0 <= nanosec < 1_000_000_000 and sec * 1_000_000_000 + nanosec == stamp_ns
        message = seconds_to_stamp(ns_to_s(stamp_ns))
        assert ns_to_s(stamp_ns) == sec_nanosec_to_s(sec, nanosec) == stamp_to_seconds(message)
        assert stamp_to_ns(message) == s_to_ns(ns_to_s(stamp_ns)) == stamp_ns


def test_seconds_round_to_the_nearest_nanosecond() -> None:
    assert s_to_ns(1.0000000004) == 1_000_000_000
    assert s_to_ns(1.0000000006) == 1_000_000_001
    assert ns_to_sec_nanosec(-1) == (-1, 999_999_999)
