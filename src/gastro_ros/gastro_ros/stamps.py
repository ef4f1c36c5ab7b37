"""Conversions between message stamps (sec, nanosec), integer nanoseconds and float seconds.

Pure module (no rclpy): a stamp here is anything with ``sec`` and ``nanosec`` (a
builtin_interfaces/Time, a rosbags message); :func:`to_stamp` builds rclpy's message, importing
it only when called. Every gastro module converts stamps through these, so rounding is the same
everywhere (nanoseconds are the exact form; float seconds only for arithmetic on the core side).
"""

from __future__ import annotations

from typing import Protocol

__all__ = ['NS_PER_S', 'SupportsStamp', 'ns_to_s', 'ns_to_sec_nanosec', 's_to_ns',
           'sec_nanosec_to_s', 'seconds_to_stamp', 'stamp_to_ns', 'stamp_to_seconds']

NS_PER_S = 1_000_000_000


class SupportsStamp(Protocol):
    sec: int
    nanosec: int


def stamp_to_ns(stamp: SupportsStamp) -> int:
    """A message stamp as integer nanoseconds."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def sec_nanosec_to_s(sec: int, nanosec: int) -> float:
    """(sec, nanosec) as float seconds: ``sec + nanosec * 1e-9``, the one rounding used.

    Computed from the two parts, not as ``ns * 1e-9``: the two differ in the last bits, and
    the graph (stamps) and the batch runner (times) must agree to the bit.
    """
    return sec + nanosec * 1e-9


def stamp_to_seconds(stamp: SupportsStamp) -> float:
    """A message stamp (or a Duration) as float seconds."""
    return sec_nanosec_to_s(stamp.sec, stamp.nanosec)


def ns_to_s(stamp_ns: int) -> float:
    """Integer nanoseconds as float seconds (rounded as :func:`sec_nanosec_to_s`)."""
    return sec_nanosec_to_s(*divmod(int(stamp_ns), NS_PER_S))


def s_to_ns(seconds: float) -> int:
    """Float seconds as integer nanoseconds, rounded to the nearest."""
    return int(round(seconds * NS_PER_S))


def ns_to_sec_nanosec(stamp_ns: int) -> tuple[int, int]:
    """Integer nanoseconds as a stamp's (sec, nanosec), nanosec in [0, 1e9)."""
    sec, nanosec = divmod(stamp_ns, NS_PER_S)
    return sec, nanosec


def seconds_to_stamp(seconds: float) -> object:
    """Float seconds as a builtin_interfaces/Time message (imports it: ROS side only)."""
    from builtin_interfaces.msg import Time as TimeMsg
    sec, nanosec = ns_to_sec_nanosec(s_to_ns(seconds))
    return TimeMsg(sec=sec, nanosec=nanosec)
