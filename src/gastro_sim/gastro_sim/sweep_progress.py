"""A progress bar with an ETA for sweeps (stderr by default; no dependencies).

On a terminal the bar redraws in place; into a file or a pipe it writes a line each time another
tenth of the runs is done, so a log stays short. The ETA is the remaining runs at the mean rate
so far (wall clock, ``time.monotonic`` unless a clock is given: this is a command-line tool's
display, not a node's time).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import IO

__all__ = ['Progress', 'format_duration']


def format_duration(seconds: float) -> str:
    """``0:07``, ``12:05``, ``1:02:03``."""
    seconds = max(0, int(round(seconds)))
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    return f'{hours}:{minutes:02d}:{secs:02d}' if hours else f'{minutes}:{secs:02d}'


class Progress:
    """``label [#####.....] 12/64  19% 0:12 elapsed, ETA 0:52, 1 failed``."""

    def __init__(self, total: int, *, stream: IO[str] | None = None, label: str = 'sweep',
                 width: int = 30, clock: Callable[[], float] = time.monotonic,
                 interactive: bool | None = None) -> None:
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.label = label
        self.width = width
        self._clock = clock
        self._start = clock()
        self.done = 0
        self.failed = 0
        self._interactive = (interactive if interactive is not None
                             else bool(getattr(self.stream, 'isatty', lambda: False)()))
        self._last_tenth = -1

    def line(self) -> str:
        elapsed = self._clock() - self._start
        fraction = self.done / self.total if self.total else 1.0
        filled = int(round(fraction * self.width))
        if self.done and self.done < self.total:
            eta = f'ETA {format_duration(elapsed / self.done * (self.total - self.done))}'
        elif self.done >= self.total:
            eta = 'done'
        else:
            eta = 'ETA --:--'
        failed = f', {self.failed} failed' if self.failed else ''
        return (f'{self.label} [{"#" * filled}{"." * (self.width - filled)}] '
                f'{self.done}/{self.total} {fraction:4.0%} {format_duration(elapsed)} elapsed, '
                f'{eta}{failed}')

    def update(self, done: int, *, failed: int = 0) -> None:
        self.done, self.failed = done, failed
        if self._interactive:
            self.stream.write('\r' + self.line())
        else:
            tenth = int(10 * done / self.total) if self.total else 10
            if tenth == self._last_tenth and done < self.total:
                return
            self._last_tenth = tenth
            self.stream.write(self.line() + '\n')
        self.stream.flush()

    def finish(self) -> None:
        if self._interactive:
            self.stream.write('\n')
            self.stream.flush()
