"""Alarm model from /diagnostics and the console's own staleness check (pure: no rclpy).

Every diagnostic status at WARN or above is an active alarm, keyed by its name, with the time it
was first seen at that level and message; it clears when the status returns to OK. The console
also raises an alarm of its own for a channel whose displacement has not been heard for
``stale_after_s`` (a dead sensor node publishes no diagnostics at all), and for a recorder whose
status has not been heard for ``RECORDER_SILENT_S`` (a recorder that died cannot say it is not
recording; the one scripts/launch.sh starts again then reports the interruption until
acknowledged). Each alarm carries a
category an operator scans for: e-stop, interlock, watchdog, stale sensor, recorder, health,
read from the status's ``condition`` key and its name (:mod:`gastro_description.diagnostics`),
never from the message text.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from gastro_description.diagnostics import (
    AGE_S_KEY,
    CONDITION_KEY,
    CONSOLE_RECORDER,
    Condition,
    Level,
    Status,
    console_displacement,
    level_name,
)

__all__ = ['Alarm', 'AlarmModel', 'DiagnosticSample', 'categorize']

HISTORY_LENGTH = 50
#: the recorder publishes its status every second (and at once on a change): silent this long,
#: three publications missed on a reliable topic, it is gone or stalled (no false alarm from
#: the transport; a recorder blocked for 3 s is not recording either)
RECORDER_SILENT_S = 3.0
#: the category of each condition an operator scans for (the rest: 'health')
_CATEGORIES = {
    Condition.EMERGENCY_STOP: 'e-stop',
    Condition.INTERLOCK: 'interlock',
    Condition.WATCHDOG: 'watchdog',
    Condition.STALE: 'stale sensor',
}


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
                'level': level_name(self.level), 'message': self.message,
                'since_s': self.since_s, 'cleared_s': self.cleared_s}


def categorize(name: str, values: Sequence[tuple[str, str]] = ()) -> str:
    """The category of a status from its ``condition`` value, then its node (the recorder)."""
    condition = dict(values).get(CONDITION_KEY)
    if condition in _CATEGORIES:
        return _CATEGORIES[condition]
    if name.split(':', 1)[0] == Status.RECORDER:
        return 'recorder'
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
            self._set(t_s, status.name, status.level, status.message,
                      categorize(status.name, status.values))

    def check_stale(self, t_s: float, last_heard_s: dict[str, float | None]) -> None:
        """The console's own alarm: a channel not heard for ``stale_after_s`` (None: never)."""
        for channel, heard_s in last_heard_s.items():
            name = console_displacement(channel)
            if heard_s is None:
                continue  # nothing ever heard: the graph may not run; shown as absent, not alarm
            age = t_s - heard_s
            if age > self.stale_after_s:
                # stable message: the alarm keeps its time while the age grows
                self._set(t_s, name, Level.WARN,
                          f'stale: not heard for more than {self.stale_after_s:g} s',
                          categorize(name, ((CONDITION_KEY, Condition.STALE),
                                            (AGE_S_KEY, f'{age:.1f}'))))
            else:
                self._set(t_s, name, Level.OK, 'fresh', 'stale sensor')

    def check_recorder(self, t_s: float, heard_s: float | None) -> None:
        """The console's own alarm: the recorder's status heard once, then silent for
        ``RECORDER_SILENT_S`` (None: never heard; a graph without a recorder is no alarm)."""
        if heard_s is None:
            return
        if t_s - heard_s > RECORDER_SILENT_S:
            self._set(t_s, CONSOLE_RECORDER, Level.ERROR,
                      f'not recording: the recorder not heard for more than '
                      f'{RECORDER_SILENT_S:g} s', 'recorder')
        else:
            self._set(t_s, CONSOLE_RECORDER, Level.OK, 'recorder heard', 'recorder')

    def _set(self, t_s: float, name: str, level: int, message: str, category: str) -> None:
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
        self._active[name] = Alarm(name, category, int(level), message, t_s)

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
