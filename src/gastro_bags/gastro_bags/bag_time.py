"""Bag time on sim time: what the recorder does with messages taken before the clock starts.

Pure module (no rclpy). On sim time the recorder stamps each message with the node clock when it
takes it. Until the first /clock is received that clock reads 0, and a message stamped then
would make the bag start in 1970. ROS calls a clock *started* once it reads non-zero
(rclcpp's ``Clock::started``); gastro's simulator publishes /clock = 0 first, during its
warm-up, so the first /clock that moves the clock is the first non-zero one.

:class:`PreClockHold` keeps what arrives before the clock starts, in arrival order, up to a
bound (messages and bytes), and counts what it has to drop beyond it. When the clock starts the
recorder writes everything held, stamped with that first time: nothing in the bag is stamped 0
and the bag's first log_time is the first /clock's. The rule and the counts go into the run info
(``bag_time``, see :mod:`gastro_bags.run_info`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = [
    'HOLD_LIMIT_BYTES',
    'HOLD_LIMIT_MESSAGES',
    'PreClockHold',
    'bag_time_rule',
]

#: messages held before the clock starts; a lockstep graph sends a few thousand before its
#: first step (3,061 in a run of the standard graph), the rest are diagnostics and latched data
HOLD_LIMIT_MESSAGES = 100_000
#: bytes held before the clock starts (a bound on the recorder's memory while it waits)
HOLD_LIMIT_BYTES = 64 * 2 ** 20


def bag_time_rule(*, sim_time: bool, limit_messages: int = HOLD_LIMIT_MESSAGES,
                  limit_bytes: int = HOLD_LIMIT_BYTES) -> str:
    """The rule the recorder stamps by, in words (stored in the run info)."""
    if not sim_time:
        return 'wall time: each message stamped with the middleware\'s receive time'
    return ('sim time: each message stamped with the node clock when taken (at most one poll '
            'late); messages taken before the clock started (first non-zero /clock) held, up '
            f'to {limit_messages} messages and {limit_bytes // 2 ** 20} MiB, and stamped with '
            'the first /clock time; beyond that dropped and counted')


@dataclass
class PreClockHold:
    """Messages taken before the clock started, per arrival, with what was dropped."""

    limit_messages: int = HOLD_LIMIT_MESSAGES
    limit_bytes: int = HOLD_LIMIT_BYTES
    held: list[tuple[str, bytes]] = field(default_factory=list)
    held_bytes: int = 0
    #: messages dropped: beyond the bound, or still held when the recording ended unstarted
    dropped: dict[str, int] = field(default_factory=dict)
    #: messages held and then written, stamped with the first clock time
    held_total: int = 0
    first_clock_ns: int | None = None

    def hold(self, topic: str, payloads: list[bytes]) -> None:
        """Keep one topic's run of messages (in order), dropping and counting beyond the bound."""
        for data in payloads:
            size = len(data)
            if (len(self.held) >= self.limit_messages
                    or self.held_bytes + size > self.limit_bytes):
                self.dropped[topic] = self.dropped.get(topic, 0) + 1
                continue
            self.held.append((topic, bytes(data)))
            self.held_bytes += size

    def release(self, clock_ns: int) -> list[tuple[str, bytes]]:
        """The clock started at ``clock_ns``: everything held, in order, to be stamped with it."""
        if clock_ns <= 0:
            raise ValueError(f'the clock starts at a non-zero time, got {clock_ns} ns')
        self.first_clock_ns = int(clock_ns)
        held, self.held, self.held_bytes = self.held, [], 0
        self.held_total += len(held)
        return held

    def drop_held(self) -> int:
        """The recording ends before the clock started: what is held is dropped and counted."""
        for topic, _ in self.held:
            self.dropped[topic] = self.dropped.get(topic, 0) + 1
        count = len(self.held)
        self.held, self.held_bytes = [], 0
        return count

    @property
    def dropped_total(self) -> int:
        return sum(self.dropped.values())

    def summary(self) -> dict[str, object]:
        """The counts, as stored in the run info's ``bag_time``."""
        return {'first_clock_ns': self.first_clock_ns,
                'held_before_first_clock': self.held_total,
                'dropped_before_first_clock': self.dropped_total,
                'dropped_by_topic': dict(sorted(self.dropped.items()))}
