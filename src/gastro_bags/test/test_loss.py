"""LossCounter: sequence gaps, publishers coming and going, message-lost events, gaps in time."""

import json

import pytest

from gastro_bags.loss import MAX_GAPS_KEPT, LossCounter


def test_sequence_gaps_count_exactly_what_never_arrived() -> None:
    loss = LossCounter()
    loss.set_publisher_count('/a', 1)
    for number in [1, 2, 3, 7, 8, 10]:
        loss.observe('/a', number)
    assert loss.topic('/a').sequence_gaps == 4 and loss.total == 4


def test_a_publisher_gone_for_a_while_keeps_its_numbering_a_new_one_restarts() -> None:
    loss = LossCounter()
    loss.set_publisher_count('/a', 1)
    loss.observe('/a', 5)
    loss.set_publisher_count('/a', 0)   # a cut: the writer is not seen for a while
    loss.set_publisher_count('/a', 1)
    loss.observe('/a', 105)             # same writer: 99 lost during the cut
    assert loss.topic('/a').sequence_gaps == 99
    loss.observe('/a', 1)               # a restarted publisher numbers from 1 again: no loss
    loss.observe('/a', 2)
    assert loss.topic('/a').sequence_gaps == 99


def test_several_publishers_count_events_only() -> None:
    loss = LossCounter()
    loss.set_publisher_count('/d', 3)
    for number in [1, 40, 2, 90]:        # interleaved numberings are not gaps
        loss.observe('/d', number)
    loss.add_lost_events('/d', 2)
    assert loss.topic('/d').lost == 2
    assert not loss.topic('/d').gap_counting
    assert json.loads(loss.to_json())['topics'] == {'/d': 2}


def test_silence_longer_than_gap_s_is_marked_with_its_times() -> None:
    loss = LossCounter(gap_s=0.5)
    for t_ns in [0, 100_000_000, 200_000_000, 300_000_000, 400_000_000, 500_000_000,
                 2_200_000_000, 2_300_000_000]:  # 10 Hz, gap
        loss.observe_receive('/a', t_ns)
    [gap] = loss.gaps
    assert (gap.topic, gap.start_ns, gap.end_ns) == ('/a', 500_000_000, 2_200_000_000)
    assert gap.duration_s == pytest.approx(1.7)
    entry = json.loads(loss.to_json())
    assert entry['gaps'] == [{'topic': '/a', 'start_ns': 500_000_000,
                              'end_ns': 2_200_000_000, 'duration_s': 1.7}]
    t_ns = 0
    for _ in range(MAX_GAPS_KEPT + 5):   # 100 Hz, then 2 s of silence, again and again
        for _ in range(10):
            t_ns += 10_000_000
            loss.observe_receive('/b', t_ns)
        t_ns += 2_000_000_000
    assert len(loss.gaps) == MAX_GAPS_KEPT and loss.gap_count == 1 + MAX_GAPS_KEPT + 4


def test_a_slow_topic_is_not_a_gap_at_its_own_rate() -> None:
    loss = LossCounter(gap_s=1.0)
    for k in range(10):                  # a 1 Hz status, a little late now and then
        loss.observe_receive('/diagnostics', int(k * 1.01e9))
    assert loss.gaps == []
    loss.observe_receive('/diagnostics', int(20e9))   # 11 s of silence: a gap
    assert [gap.topic for gap in loss.gaps] == ['/diagnostics']


def test_a_status_sent_twice_at_start_up_then_at_1_hz_is_no_gap() -> None:
    # what every node's /diagnostics does (a first report, then the 1 Hz timer): the recorder
    # used to warn of a 1.00 s gap on /diagnostics at every start
    loss = LossCounter(gap_s=1.0)
    for t_ns in [0, 10_000_000] + [int(10_000_000 + k * 1.003e9) for k in range(1, 12)]:
        loss.observe_receive('/diagnostics', t_ns)
    assert loss.gaps == []
    loss.observe_receive('/diagnostics', int(30e9))
    assert [gap.topic for gap in loss.gaps] == ['/diagnostics']


def test_gap_s_must_be_positive() -> None:
    with pytest.raises(ValueError, match='gap_s'):
        LossCounter(gap_s=0.0)


def test_runs_of_samples_count_what_one_at_a_time_counts() -> None:
    # the recorder hands each topic's queued samples over as one run: same losses, same gaps
    import random

    generator = random.Random(15)
    one, runs = LossCounter(gap_s=0.05), LossCounter(gap_s=0.05)
    for counter in (one, runs):
        counter.set_publisher_count('/a', 1)
        counter.set_publisher_count('/m', 2)
    samples = {'/a': [], '/m': []}
    number, t_ns = 0, 0
    for _ in range(3000):
        number = 1 if generator.random() < 0.01 else number + generator.choice([1, 1, 1, 2, 5])
        t_ns += generator.choice([1_000_000, 1_000_000, 2_000_000, 300_000_000])
        topic = generator.choice(['/a', '/m'])
        samples[topic].append((generator.choice([number, number, None]), t_ns))
    for topic, run in samples.items():
        for start in range(0, len(run), 37):
            chunk = run[start:start + 37]
            runs.observe_samples(topic, [n for n, _ in chunk], [t for _, t in chunk])
            for n, t in chunk:
                one.observe(topic, n)
                one.observe_receive(topic, t)
    assert one.topic('/a').sequence_gaps > 100 and one.gap_count > 10
    assert runs.to_json() == one.to_json()
    assert runs.topic('/a') == one.topic('/a') and runs.topic('/m') == one.topic('/m')
