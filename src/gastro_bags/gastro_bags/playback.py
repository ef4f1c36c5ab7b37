"""Bag playback, the pure part: when each recorded message is due, which topics are commands,
and whether a graph may receive them (no rclpy; time is passed in).

:class:`PlaybackClock` maps steady time since the start of a pass onto bag time: ``rate`` bag
seconds per steady second, beginning ``start_offset_s`` into the bag (a loop begins a new pass
at the offset when the bag ends). :func:`command_refusal` is the rule that keeps a recorded run from
driving real air: command topics go onto a graph only if every actuation node there runs a
backend that touches no hardware, unless the operator says otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ['COMMAND_SUFFIXES', 'SAFE_BACKENDS', 'PlaybackClock', 'PlaybackError',
           'command_refusal', 'is_command_topic']

COMMAND_SUFFIXES = ('/pressure_cmd', '/vacuum_cmd')
#: actuation backends that drive no air (gastro_actuation: dry_run records, fake is registers)
SAFE_BACKENDS = ('dry_run', 'fake')


class PlaybackError(ValueError):
    """A playback option or a bag that cannot be played."""


def is_command_topic(topic: str) -> bool:
    return topic.endswith(COMMAND_SUFFIXES)


def command_refusal(backends: dict[str, str | None], *, allow_hardware: bool) -> str:
    """'' when commands may be played; otherwise why not.

    ``backends``: every actuation node on the graph -> its ``backend`` parameter (None when it
    did not answer: treated as hardware, since that cannot be ruled out).
    """
    risky = {node: backend for node, backend in backends.items()
             if backend not in SAFE_BACKENDS}
    if not risky or allow_hardware:
        return ''
    described = ', '.join(f'{node} (backend {backend or "unknown: no answer"})'
                          for node, backend in sorted(risky.items()))
    return (f'refusing to play command topics onto a graph with an actuation node on hardware: '
            f'{described}; use --skip-commands to play the rest, or '
            f'--allow-commands-on-hardware if the rig really should follow the recording')


@dataclass(frozen=True)
class PlaybackClock:
    """Bag time (ns) at a given steady time since playback began."""

    bag_start_ns: int
    bag_end_ns: int
    rate: float = 1.0
    start_offset_s: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rate) and self.rate > 0):
            raise PlaybackError(f'rate must be a positive number, got {self.rate!r}')
        if not (math.isfinite(self.start_offset_s) and self.start_offset_s >= 0):
            raise PlaybackError(
                f'start offset must be >= 0 s, got {self.start_offset_s!r}')
        if self.bag_end_ns < self.bag_start_ns:
            raise PlaybackError('bag ends before it starts')
        if self.first_ns > self.bag_end_ns:
            raise PlaybackError(
                f'start offset {self.start_offset_s:g} s is past the end of the bag '
                f'({(self.bag_end_ns - self.bag_start_ns) * 1e-9:.3f} s long)')

    @property
    def first_ns(self) -> int:
        return self.bag_start_ns + int(round(self.start_offset_s * 1e9))

    def position(self, steady_elapsed_ns: int) -> int:
        """Bag time in ns after ``steady_elapsed_ns`` of this pass (runs on past the end)."""
        if steady_elapsed_ns < 0:
            raise PlaybackError('steady time went back')
        return self.first_ns + int(steady_elapsed_ns * self.rate)
