"""Ring buffers per display series and decimation for display (pure: no rclpy, time passed in).

A 200 Hz displacement is far more than a browser plot needs: :class:`DisplayTable` keeps at most
``display_hz`` rows per second (every line's latest value, sampled together) for the last
``window_s`` seconds. Every row gets a running index, so a client that asks for what came after
the last index it saw gets exactly the new rows; a client that fell further behind than the
buffer holds gets what is held and is told it missed some (``DisplayDelta.gap``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ['DisplayDelta', 'DisplayTable', 'RingBuffer', 'RingBufferError', 'min_max_decimate']


class RingBufferError(ValueError):
    """A ring buffer or display series got an impossible setting."""


class RingBuffer:
    """Fixed-capacity rows (t, values[width]); the oldest are overwritten; ``total`` counts all."""

    def __init__(self, capacity: int, width: int = 1) -> None:
        if capacity < 1 or width < 1:
            raise RingBufferError(f'capacity and width must be >= 1, got {capacity}, {width}')
        self.capacity = int(capacity)
        self.width = int(width)
        self._t = np.zeros(self.capacity)
        self._v = np.zeros((self.capacity, self.width))
        self.total = 0

    def __len__(self) -> int:
        return min(self.total, self.capacity)

    def push(self, t_s: float, values: object) -> None:
        row = np.asarray(values, dtype=float).reshape(-1)
        if row.shape != (self.width,):
            raise RingBufferError(f'a row must have {self.width} values, got {row.shape[0]}')
        slot = self.total % self.capacity
        self._t[slot] = t_s
        self._v[slot] = row
        self.total += 1

    def clear(self) -> None:
        self.total = 0

    def since(self, index: int) -> tuple[np.ndarray, np.ndarray, int]:
        """Rows pushed after the first ``index`` ones (oldest first) and the first index held."""
        first_held = self.total - len(self)
        start = max(index, first_held)
        if self.total - start <= 0:
            return np.zeros(0), np.zeros((0, self.width)), first_held
        slots = np.arange(start, self.total) % self.capacity
        return self._t[slots].copy(), self._v[slots].copy(), first_held

    def last(self) -> tuple[float, np.ndarray] | None:
        if self.total == 0:
            return None
        slot = (self.total - 1) % self.capacity
        return float(self._t[slot]), self._v[slot].copy()


@dataclass(frozen=True)
class DisplayDelta:
    """What a client has not seen yet: times and one column per line (NaN: no fresh value)."""

    t_s: tuple[float, ...]
    columns: dict[str, tuple[float | None, ...]]
    next_index: int
    gap: bool      # some rows were overwritten before this client took them
    reset: bool    # the table restarted (time jumped back: a new run on sim time)


class DisplayTable:
    """Every plotted line sampled together at ``display_hz`` for the last ``window_s`` seconds.

    One time column for all lines, so the page plots them against one x axis (what uPlot wants),
    and the reference and the measurement of a channel are compared at the same instant.
    """

    def __init__(self, names: tuple[str, ...], *, window_s: float = 60.0,
                 display_hz: float = 30.0) -> None:
        if not (math.isfinite(window_s) and window_s > 0):
            raise RingBufferError(f'window_s must be > 0, got {window_s!r}')
        if not (math.isfinite(display_hz) and display_hz > 0):
            raise RingBufferError(f'display_hz must be > 0, got {display_hz!r}')
        self.names = tuple(names)
        self.window_s = float(window_s)
        self.period_s = 1.0 / float(display_hz)
        # headroom: a display period is counted from the row that opened it
        self.ring = RingBuffer(int(math.ceil(window_s * display_hz * 1.1)) + 1, len(self.names))
        self.generation = 0        # bumped when the table restarts
        self._last_kept_t: float | None = None

    def add(self, t_s: float, values: object) -> bool:
        """Offer a row; True when it was kept (at most one per display period)."""
        if not math.isfinite(t_s):
            return False
        last = self._last_kept_t
        if last is not None and t_s < last - 1.0:
            # time went back by more than jitter: a new run (sim time restarts near 0)
            self.ring.clear()
            self.generation += 1
            last = None
        if last is not None and t_s - last < self.period_s * 0.999:
            return False
        self._last_kept_t = t_s
        self.ring.push(t_s, values)
        return True

    def since(self, index: int, generation: int) -> DisplayDelta:
        """New rows for a client that saw ``index`` rows of ``generation``."""
        reset = generation != self.generation
        if reset:
            index = 0
        t_s, values, first_held = self.ring.since(index)
        if len(t_s):
            keep = t_s >= t_s[-1] - self.window_s
            t_s, values = t_s[keep], values[keep]
        columns = {name: tuple(float(v) if math.isfinite(v) else None for v in values[:, k])
                   for k, name in enumerate(self.names)}
        return DisplayDelta(t_s=tuple(float(t) for t in t_s), columns=columns,
                            next_index=self.ring.total,
                            gap=0 < index < first_held and not reset, reset=reset)


def min_max_decimate(t_s: np.ndarray, values: np.ndarray, max_points: int
                     ) -> tuple[np.ndarray, np.ndarray]:
    """At most ``max_points`` samples that keep each bucket's minimum and maximum (peaks survive).

    For a long history drawn into a few hundred pixels: striding would drop the peaks of a
    sawtooth's fall; min/max per bucket keeps the envelope a person reads.
    """
    if max_points < 2:
        raise RingBufferError(f'max_points must be >= 2, got {max_points}')
    n = len(t_s)
    if n <= max_points:
        return t_s, values
    buckets = max_points // 2
    edges = np.linspace(0, n, buckets + 1).astype(int)
    keep: list[int] = []
    for start, stop in zip(edges[:-1], edges[1:]):
        if stop <= start:
            continue
        chunk = values[start:stop]
        if np.all(np.isnan(chunk)):
            keep.append(start)
            continue
        low, high = start + int(np.nanargmin(chunk)), start + int(np.nanargmax(chunk))
        keep.extend(sorted({low, high}))
    index = np.array(keep)
    return t_s[index], values[index]
