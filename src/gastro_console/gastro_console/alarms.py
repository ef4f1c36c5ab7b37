"""Alarm model from /diagnostics and the console's own staleness check (pure: no rclpy).

Every diagnostic status at WARN or above is an active alarm, keyed by its name, with the time it
was first seen at that level and message; it clears when the status returns to OK. The console
also raises an alarm of its own for a channel whose displacement has not been heard for
``stale_after_s`` (a dead sensor node publishes no diagnostics at all). Each alarm carries a
category an operator scans for: e-stop, interlock, watchdog, stale sensor, recorder, health.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

__all__ = ['Alarm', 'AlarmModel', 'DiagnosticSample', 'LEVEL_NAMES', 'categorize']

LEVEL_NAMES = {0: 'ok', 1: 'warn', 2: 'error', 3: 'stale'}
HISTORY_LENGTH = 50
#: (category, words any of which in the name or message puts a status in it); first match wins
_CATEGORIES = (
    ('e-stop', ('emergency stop', 'e-stop', 'estop')),
    ('interlock', ('interlock',)),
    ('watchdog', ('watchdog', 'command timeout', 'no fresh command')),
    ('stale sensor', ('stale', 'no displacement', 'timed out')),
    ('recorder', ('recorder', 'recording')),
)


@dataclass(frozen=True)
class DiagnosticSample:
    """One DiagnosticStatus as plain data."""

    name: str
    level: int
    message: str
    values: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Alarm:
    """An alarm: active while ``cleared_s`` is None."""

    name: str
    category: str
    level: int
    message: str
    since_s: float
    cleared_s: float | None = None

    def as_dict(self) -> dict[str, object]:
        return {'name': self.name, 'category': self.category,
                'level': LEVEL_NAMES.get(self.level, str(self.level)), 'message': self.message,
                'since_s': self.since_s, 'cleared_s': self.cleared_s}


def categorize(name: str, message: str) -> str:
    text = f'{name} {message}'.lower()
    for category, words in _CATEGORIES:
        if any(word in text for word in words):
            return category
    return 'health'


class AlarmModel:
    """Active alarms and the most recent cleared ones."""

    def __init__(self, *, stale_after_s: float = 0.5) -> None:
        self.stale_after_s = float(stale_after_s)
        self._active: dict[str, Alarm] = {}
        self._history: deque[Alarm] = deque(maxlen=HISTORY_LENGTH)

    def update(self, t_s: float, statuses: list[DiagnosticSample]) -> None:
        """Fold one DiagnosticArray (received at ``t_s``) into the alarms."""
        for status in statuses:
            self._set(t_s, status.name, status.level, status.message)

    def check_stale(self, t_s: float, last_heard_s: dict[str, float | None]) -> None:
        """The console's own alarm: a channel not heard for ``stale_after_s`` (None: never)."""
        for channel, heard_s in last_heard_s.items():
            name = f'console: {channel} displacement'
            if heard_s is None:
                continue  # nothing ever heard: the graph may not run; shown as absent, not alarm
            age = t_s - heard_s
            if age > self.stale_after_s:
                self._set(t_s, name, 1, f'stale: not heard for {age:.1f} s')
            else:
                self._set(t_s, name, 0, 'fresh')

    def _set(self, t_s: float, name: str, level: int, message: str) -> None:
        current = self._active.get(name)
        if level <= 0:
            if current is not None:
                del self._active[name]
                self._history.appendleft(Alarm(current.name, current.category, current.level,
                                               current.message, current.since_s, t_s))
            return
        if current is not None and (current.level, current.message) == (level, message):
            return
        if current is not None:
            self._history.appendleft(Alarm(current.name, current.category, current.level,
                                           current.message, current.since_s, t_s))
        self._active[name] = Alarm(name, categorize(name, message), level, message, t_s)

    def reset_times(self) -> None:
        """Time went back (a new run on sim time): forget the old run's alarms."""
        self._active.clear()
        self._history.clear()

    @property
    def active(self) -> list[Alarm]:
        return sorted(self._active.values(), key=lambda alarm: (-alarm.level, alarm.since_s))

    @property
    def history(self) -> list[Alarm]:
        return list(self._history)
