"""The pre-clock hold's bound and counts (pure), and where recording goes on after a failure."""

from __future__ import annotations

import pytest

from gastro_bags.bag_time import PreClockHold, bag_time_rule


def test_hold_keeps_order_up_to_the_bound_and_counts_what_it_drops():
    hold = PreClockHold(limit_messages=3, limit_bytes=10)
    hold.hold('/a', [b'1234', b'5678'])
    hold.hold('/b', [b'90', b'xyz'])       # the bytes bound: 4 + 4 + 2 = 10, 'xyz' would be 13
    hold.hold('/a', [b'!'])                # the message bound: 3 held already
    assert [topic for topic, _ in hold.held] == ['/a', '/a', '/b']
    assert hold.dropped == {'/b': 1, '/a': 1} and hold.dropped_total == 2
    with pytest.raises(ValueError, match='non-zero'):
        hold.release(0)
    released = hold.release(1_000_000)
    assert released == [('/a', b'1234'), ('/a', b'5678'), ('/b', b'90')]
    assert hold.held == [] and hold.held_bytes == 0
    assert hold.summary() == {'first_clock_ns': 1_000_000, 'held_before_first_clock': 3,
                              'dropped_before_first_clock': 2,
                              'dropped_by_topic': {'/a': 1, '/b': 1}}


def test_a_recording_that_ends_before_the_clock_drops_and_counts_what_it_held():
    hold = PreClockHold()
    hold.hold('/a', [b'x', b'y'])
    assert hold.drop_held() == 2
    assert hold.summary()['held_before_first_clock'] == 0
    assert hold.summary()['dropped_before_first_clock'] == 2
    assert hold.summary()['first_clock_ns'] is None


def test_the_rule_is_stated_for_each_clock():
    assert 'receive time' in bag_time_rule(sim_time=False)
    rule = bag_time_rule(sim_time=True, limit_messages=5, limit_bytes=2 * 2 ** 20)
    assert 'first non-zero /clock' in rule and 'up to 5 messages and 2 MiB' in rule


@pytest.mark.ros
def test_restart_bag_path_takes_the_next_free_name(tmp_path):
    from gastro_bags.recorder_node import restart_bag_path

    assert restart_bag_path(tmp_path / 'run') == tmp_path / 'run'
    (tmp_path / 'run').mkdir()
    assert restart_bag_path(tmp_path / 'run') == tmp_path / 'run-2'
    (tmp_path / 'run-2').mkdir()
    (tmp_path / 'run-3').mkdir()
    assert restart_bag_path(tmp_path / 'run') == tmp_path / 'run-4'
