"""The sequencer core: which reference is played when, with start/stop/restart and smooth changes.

Pure module (no rclpy). Every call takes the time ``t_s`` explicitly (the node passes its clock,
sim time aware). :meth:`Sequencer.sample` and :meth:`Sequencer.preview` are pure functions of
``t_s`` given the commands issued so far, so the preview a consumer received is exactly what
later samples say, unless a command intervenes.

Behaviour:

* ``start`` (when stopped) and ``restart`` (any time) make *now* the experiment's phase zero,
  at once: the wave starts at pa1 at that instant and reaches the other channels after their lags.
  Starting from the hold is continuous in position (the waves start at their hold value).
  A ``restart`` while running steps back to phase zero on purpose (a position step of at most
  the amplitude).
* ``stop`` fades to the hold reference (each channel's hold: the offset for waves, the first
  sample of a recording), and ``set_source`` (a new preset, wave, speed, ...) fades from what is
  played to the new source, both over ``transition_s`` with a C2 quintic blend
  ``(1 - b) old + b new``; position, velocity and acceleration stay continuous and are the exact
  derivatives of the blend (product rule). A new source keeps the experiment clock (phase zero
  unchanged), so after the fade the reference is exactly the new wave as if it had run since the
  start. A blend of two references that each stay inside the bellows course stays inside too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Protocol

import numpy as np

from gastro_description.signals import ReferenceSample
from gastro_sequencer.waves import TrajectoryArrays

__all__ = [
    'ReferenceSource',
    'Sequencer',
    'SequencerError',
    'SequencerState',
]


class SequencerError(ValueError):
    """A command or query the sequencer cannot honour (bad transition time, bad preview)."""


class ReferenceSource(Protocol):
    """What the sequencer plays: a travelling wave or a recording."""

    channel_names: tuple[str, ...]

    def hold_position_m(self) -> np.ndarray: ...

    def evaluate(self, elapsed_s: np.ndarray) -> TrajectoryArrays: ...

    def describe(self) -> str: ...


class SequencerState(str, Enum):
    STOPPED = 'stopped'
    RUNNING = 'running'


@dataclass(frozen=True)
class _Hold:
    position_m: np.ndarray

    def evaluate(self, times_s: np.ndarray) -> TrajectoryArrays:
        shape = (len(times_s), len(self.position_m))
        return TrajectoryArrays(np.broadcast_to(self.position_m, shape).copy(),
                                np.zeros(shape), np.zeros(shape))


@dataclass(frozen=True)
class _Play:
    source: ReferenceSource
    origin_s: float

    def evaluate(self, times_s: np.ndarray) -> TrajectoryArrays:
        return self.source.evaluate(times_s - self.origin_s)


@dataclass(frozen=True)
class _Blend:
    old: _Hold | _Play | _Blend
    new: _Hold | _Play
    start_s: float
    duration_s: float

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    def evaluate(self, times_s: np.ndarray) -> TrajectoryArrays:
        old = self.old.evaluate(times_s)
        new = self.new.evaluate(times_s)
        u = np.clip((times_s - self.start_s) / self.duration_s, 0.0, 1.0).reshape(-1, 1)
        inside = (u > 0.0) & (u < 1.0)
        b = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
        db = np.where(inside, 30.0 * u * u * (1.0 - u) ** 2 / self.duration_s, 0.0)
        ddb = np.where(inside, 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / self.duration_s ** 2,
                       0.0)
        dp = new.position_m - old.position_m
        dv = new.velocity_m_s - old.velocity_m_s
        position = old.position_m + b * dp
        velocity = old.velocity_m_s + b * dv + db * dp
        acceleration = (old.acceleration_m_s2 + b * (new.acceleration_m_s2
                                                     - old.acceleration_m_s2)
                        + 2.0 * db * dv + ddb * dp)
        return TrajectoryArrays(position, velocity, acceleration)


def _sample(t_s: float, position_m: np.ndarray, velocity_m_s: np.ndarray,
            acceleration_m_s2: np.ndarray) -> ReferenceSample:
    """A :class:`ReferenceSample` of three rows of one wave sample (one length by
    construction), without its __post_init__ shape check and the frozen dataclass's per-field
    setattr (together ~1 us, most of the per-tick sample's cost): the fields go straight into
    the instance's __dict__, where object.__setattr__ would put them (test_sequencer.py checks
    the result equals the checked constructor's)."""
    sample = object.__new__(ReferenceSample)
    fields = sample.__dict__
    fields['t_s'] = t_s
    fields['position_m'] = position_m
    fields['velocity_m_s'] = velocity_m_s
    fields['acceleration_m_s2'] = acceleration_m_s2
    return sample


def _settle(timeline: _Hold | _Play | _Blend, t_s: float) -> _Hold | _Play | _Blend:
    """Drop blends that are over at ``t_s`` (they keep the timeline shallow)."""
    while isinstance(timeline, _Blend) and t_s >= timeline.end_s:
        timeline = timeline.new
    if isinstance(timeline, _Blend):
        timeline = _Blend(_settle(timeline.old, t_s), timeline.new, timeline.start_s,
                          timeline.duration_s)
    return timeline


class Sequencer:
    """Plays a :class:`ReferenceSource` with start/stop/restart; see the module notes."""

    def __init__(self, source: ReferenceSource, *, transition_s: float = 2.0,
                 running: bool = False, t_s: float = 0.0) -> None:
        self._check_transition(transition_s)
        self._source = source
        self._transition_s = transition_s
        self._state = SequencerState.STOPPED
        self._origin_s: float | None = None
        self._timeline: _Hold | _Play | _Blend = _Hold(source.hold_position_m())
        if running:
            self.start(t_s)

    @staticmethod
    def _check_transition(transition_s: float) -> None:
        if not math.isfinite(transition_s) or transition_s < 0.0:
            raise SequencerError(f'transition_s must be finite and >= 0, got {transition_s!r}')

    @property
    def state(self) -> SequencerState:
        return self._state

    @property
    def source(self) -> ReferenceSource:
        return self._source

    @property
    def channel_names(self) -> tuple[str, ...]:
        return self._source.channel_names

    @property
    def phase_zero_s(self) -> float | None:
        """When the running experiment began (None while stopped)."""
        return self._origin_s if self._state is SequencerState.RUNNING else None

    @property
    def transition_s(self) -> float:
        return self._transition_s

    @transition_s.setter
    def transition_s(self, value: float) -> None:
        self._check_transition(value)
        self._transition_s = value

    def start(self, t_s: float) -> bool:
        """Begin at phase zero now; False (and nothing changes) when already running."""
        if self._state is SequencerState.RUNNING:
            return False
        self.restart(t_s)
        return True

    def restart(self, t_s: float) -> None:
        """Phase zero now, whatever was playing."""
        self._origin_s = t_s
        self._state = SequencerState.RUNNING
        self._timeline = _Play(self._source, t_s)

    def stop(self, t_s: float) -> bool:
        """Fade to the hold reference; False (and nothing changes) when already stopped."""
        if self._state is SequencerState.STOPPED:
            return False
        self._state = SequencerState.STOPPED
        self._fade_to(t_s, _Hold(self._source.hold_position_m()))
        return True

    def set_source(self, t_s: float, source: ReferenceSource) -> None:
        """Play ``source`` from now on (faded in, experiment clock kept)."""
        if tuple(source.channel_names) != tuple(self._source.channel_names):
            raise SequencerError(f'new source has channels {source.channel_names}, '
                                 f'expected {self._source.channel_names}')
        self._source = source
        if self._state is SequencerState.RUNNING:
            assert self._origin_s is not None
            self._fade_to(t_s, _Play(source, self._origin_s))
        else:
            self._fade_to(t_s, _Hold(source.hold_position_m()))

    def _fade_to(self, t_s: float, target: _Hold | _Play) -> None:
        current = _settle(self._timeline, t_s)
        if self._transition_s == 0.0:
            self._timeline = target
        else:
            self._timeline = _Blend(current, target, t_s, self._transition_s)

    def evaluate(self, times_s: np.ndarray) -> TrajectoryArrays:
        """The reference at each of ``times_s`` (1-D): arrays shaped (times, channels)."""
        return self._timeline.evaluate(np.asarray(times_s, dtype=float).reshape(-1))

    def sample(self, t_s: float) -> ReferenceSample:
        """The reference at ``t_s``."""
        timeline = self._timeline
        if type(timeline) is _Play and hasattr(timeline.source, 'sample'):
            # a wave playing (the common tick): its one-instant sample, compiled, the same
            # numbers as evaluate's row
            position, velocity, acceleration = timeline.source.sample(t_s - timeline.origin_s)
            return _sample(t_s, position, velocity, acceleration)
        values = self.evaluate(np.array([t_s]))
        return ReferenceSample(t_s, values.position_m[0], values.velocity_m_s[0],
                               values.acceleration_m_s2[0])

    def preview(self, t_s: float, *, points: int, step_s: float
                ) -> tuple[np.ndarray, TrajectoryArrays]:
        """``points`` samples at ``t_s + k * step_s`` (k = 0..points-1): (times, arrays)."""
        if points < 1:
            raise SequencerError(f'preview needs at least 1 point, got {points}')
        if not math.isfinite(step_s) or step_s <= 0.0:
            raise SequencerError(f'preview step must be > 0, got {step_s!r}')
        times = t_s + step_s * np.arange(points)
        return times, self.evaluate(times)
