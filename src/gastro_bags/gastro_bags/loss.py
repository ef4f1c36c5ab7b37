"""Counting the samples a recorder never received (pure, no rclpy).

Two sources, per topic:

* **publication sequence gaps**: every DDS writer numbers its samples 1, 2, 3, ...; the
  middleware hands each taken sample's number to the reader (``publication_sequence_number`` of
  the message info). A jump from n to n + k means k - 1 samples were lost: dropped on the wire
  (best effort), or pushed out of the reader's queue before the recorder took them (keep-last
  history). Numbers interleave when a topic has several publishers, so gaps are counted only
  while the topic has one (none for a while, across a cut, keeps counting); a number that goes
  backwards is a new publisher and restarts the count. What a publisher sent before the
  recorder's first take of it is not counted (a recorder that joins late cannot tell it from
  history it was never meant to have).
* **message-lost events** of the middleware (``RCL_SUBSCRIPTION_MESSAGE_LOST``), counted on
  every topic whatever its publishers.

The larger of the two is the topic's loss (they see the same samples when both apply).

**Gaps**: a topic that was arriving and then stays silent longer than ``gap_s`` and longer
than ``GAP_INTERVALS`` of its own usual interval (receive times; a 1 Hz status is not a gap
every second; the usual interval is known after ``MIN_INTERVALS`` intervals) is marked with
the gap's start and end when it resumes: a cut cable, a stalled publisher. Sequence numbers
say how many samples a gap cost when the publisher went on publishing; the mark says when,
whatever it did.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ['GAP_INTERVALS', 'LOST_MESSAGES_KEY', 'MAX_GAPS_KEPT', 'MIN_INTERVALS', 'Gap',
           'LossCounter', 'TopicLoss']

#: the bag's metadata.yaml custom_data key holding the loss counts (JSON)
LOST_MESSAGES_KEY = 'gastro.lost_messages'
#: a gap is also longer than this many of the topic's usual intervals (exponential mean)
GAP_INTERVALS = 4.0
#: weight of the newest interval in that mean
_INTERVAL_WEIGHT = 0.1
#: a topic's usual interval is known (and a silence can be a gap) after this many intervals
MIN_INTERVALS = 5
#: the metadata keeps the latest gaps only (a flapping link must not grow it without bound)
MAX_GAPS_KEPT = 200


@dataclass(frozen=True)
class Gap:
    """A topic silent from ``start_ns`` (its last sample before) to ``end_ns`` (the next)."""

    topic: str
    start_ns: int
    end_ns: int

    @property
    def duration_s(self) -> float:
        return (self.end_ns - self.start_ns) * 1e-9


@dataclass(frozen=True)
class TopicLoss:
    """What is known to be lost on one topic."""

    sequence_gaps: int
    lost_events: int
    gap_counting: bool

    @property
    def lost(self) -> int:
        return max(self.sequence_gaps, self.lost_events)


class LossCounter:
    """Per-topic loss from sequence numbers and message-lost events."""

    def __init__(self, *, gap_s: float = 1.0) -> None:
        if not gap_s > 0.0:
            raise ValueError(f'gap_s must be > 0, got {gap_s!r}')
        self._gap_ns = int(gap_s * 1e9)
        self._last_receive: dict[str, int] = {}
        self._interval_ns: dict[str, float] = {}
        self._intervals_seen: dict[str, int] = {}
        self.gaps: list[Gap] = []
        self.gap_count = 0
        self._last: dict[str, int] = {}
        self._gaps: dict[str, int] = {}
        self._events: dict[str, int] = {}
        self._single: dict[str, bool] = {}

    def set_publisher_count(self, topic: str, count: int) -> None:
        """Gaps are counted only while ``topic`` has at most one publisher. None for a while
        (a cable cut, a restart) keeps the last number: the same writer goes on numbering, a
        new one starts again at 1 (a number that goes backwards restarts the count)."""
        if count == 0 and topic in self._single:
            return
        single = count <= 1
        if single != self._single.get(topic):
            self._last.pop(topic, None)  # the numbering to follow changes
        self._single[topic] = single

    def observe(self, topic: str, sequence_number: int | None) -> int:
        """Take one received sample's publication sequence number; returns the newly lost."""
        return self.observe_samples(topic, [sequence_number], [])

    def observe_receive(self, topic: str, receive_ns: int) -> Gap | None:
        """Take one sample's receive time; returns the gap it ends, if any."""
        count = self.gap_count
        self.observe_samples(topic, [], [receive_ns])
        return self.gaps[-1] if self.gap_count > count else None

    def observe_samples(self, topic: str, sequence_numbers: Sequence[int | None],
                        receive_ns: Sequence[int]) -> int:
        """Take a run of one topic's samples in the order taken (their publication sequence
        numbers and receive times; the recorder takes everything a topic has queued at once);
        returns the newly lost. One call per run keeps the per-sample cost to a few
        comparisons."""
        lost = 0
        if self._single.get(topic, False):
            last = self._last.get(topic)
            for number in sequence_numbers:
                if number is None or number <= 0:
                    continue
                if last is not None and number > last + 1:
                    lost += number - last - 1
                last = number  # a number that goes backwards: a new publisher, from 1 again
            if last is not None:
                self._last[topic] = last
            if lost:
                self._gaps[topic] = self._gaps.get(topic, 0) + lost
        if receive_ns:
            self._observe_intervals(topic, receive_ns)
        return lost

    def _observe_intervals(self, topic: str, receive_ns: Sequence[int]) -> None:
        previous = self._last_receive.get(topic)
        usual = self._interval_ns.get(topic)
        seen = self._intervals_seen.get(topic, 0)
        for received in receive_ns:
            if previous is not None:
                interval = received - previous
                if (interval <= self._gap_ns or seen < MIN_INTERVALS or usual is None
                        or interval <= GAP_INTERVALS * usual):
                    seen += 1
                    # a plain mean over the first intervals (a status published twice at
                    # start-up, then at 1 Hz, is not a gap at its third message), then an
                    # exponential one
                    weight = max(_INTERVAL_WEIGHT, 1.0 / seen)
                    usual = interval if usual is None else usual + weight * (interval - usual)
                else:
                    self._add_gap(Gap(topic, previous, received))
            previous = received
        self._last_receive[topic] = previous
        if usual is not None:
            self._interval_ns[topic] = usual
        self._intervals_seen[topic] = seen

    def _add_gap(self, gap: Gap) -> None:
        self.gap_count += 1
        self.gaps.append(gap)
        del self.gaps[:-MAX_GAPS_KEPT]

    def add_lost_events(self, topic: str, count: int) -> None:
        if count > 0:
            self._events[topic] = self._events.get(topic, 0) + count

    def topic(self, topic: str) -> TopicLoss:
        return TopicLoss(self._gaps.get(topic, 0), self._events.get(topic, 0),
                         self._single.get(topic, False))

    @property
    def total(self) -> int:
        topics = set(self._gaps) | set(self._events)
        return sum(self.topic(topic).lost for topic in topics)

    def lost_by_topic(self) -> dict[str, int]:
        topics = sorted(set(self._gaps) | set(self._events))
        return {topic: self.topic(topic).lost for topic in topics if self.topic(topic).lost}

    def to_json(self) -> str:
        """The metadata entry: lost count per topic (only topics that lost any) and the total."""
        return json.dumps({
            'total': self.total, 'topics': self.lost_by_topic(),
            'sequence_gaps': sum(self._gaps.values()),
            'lost_events': sum(self._events.values()),
            'gap_s': self._gap_ns * 1e-9,
            'gaps': [{'topic': gap.topic, 'start_ns': gap.start_ns, 'end_ns': gap.end_ns,
                      'duration_s': round(gap.duration_s, 6)} for gap in self.gaps]},
            sort_keys=True)
