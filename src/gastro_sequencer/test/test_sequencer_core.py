"""The sequencer core: start/stop/restart, smooth run-time changes, preview consistency."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample
from gastro_sequencer.sequencer import Sequencer, SequencerError, SequencerState
from gastro_sequencer.settings import SequencerSettings, build_source
from gastro_sequencer.waves import waveform

RIG = load_rig()
PAPER = build_source(RIG, SequencerSettings())
SAWTOOTH = build_source(RIG, SequencerSettings(wave='sawtooth'))


def derivative(sequencer: Sequencer, t: np.ndarray, field: str, h: float = 1e-4) -> np.ndarray:
    upper = getattr(sequencer.evaluate(t + h), field)
    lower = getattr(sequencer.evaluate(t - h), field)
    return (upper - lower) / (2.0 * h)


def test_stopped_sequencer_holds_the_offset() -> None:
    sequencer = Sequencer(PAPER)
    assert sequencer.state is SequencerState.STOPPED
    values = sequencer.evaluate(np.array([0.0, 10.0, 1e6]))
    assert np.all(values.position_m == 0.006)
    assert np.all(values.velocity_m_s == 0.0) and np.all(values.acceleration_m_s2 == 0.0)
    assert sequencer.phase_zero_s is None


def test_start_and_restart_make_phase_zero_now() -> None:
    sequencer = Sequencer(PAPER)
    assert sequencer.start(100.0)
    assert not sequencer.start(105.0)  # already running: nothing changes
    assert sequencer.phase_zero_s == 100.0
    t = np.linspace(100.0, 200.0, 501)
    expected = waveform(PAPER.spec, (t - 100.0)[:, None] - PAPER.lags_s[None, :]).position_m
    assert sequencer.evaluate(t).position_m == pytest.approx(expected)
    sequencer.restart(137.3)
    assert sequencer.phase_zero_s == 137.3
    sample = sequencer.sample(137.3)
    assert sample.position_m == pytest.approx([0.006] * 7)
    assert sample.velocity_m_s[0] == pytest.approx(2 * np.pi * 0.05 * 0.004)
    assert sequencer.sample(142.3).position_m[0] == pytest.approx(0.010)


def test_stop_fades_to_the_hold_smoothly() -> None:
    sequencer = Sequencer(PAPER, transition_s=2.0, running=True, t_s=0.0)
    assert sequencer.stop(5.0)  # pa1 at its crest
    assert not sequencer.stop(6.0)
    assert sequencer.state is SequencerState.STOPPED
    assert sequencer.sample(5.0).position_m[0] == pytest.approx(0.010)
    assert sequencer.sample(7.0).position_m == pytest.approx([0.006] * 7)
    assert sequencer.sample(7.0).velocity_m_s == pytest.approx([0.0] * 7, abs=1e-15)
    # inside the fade the published derivatives are the derivatives of the published position
    # (grid off the fade's ends, where the jerk steps and a central difference is O(h))
    t = np.linspace(4.512, 7.488, 61)
    values = sequencer.evaluate(t)
    assert values.velocity_m_s == pytest.approx(derivative(sequencer, t, 'position_m'),
                                                abs=1e-9)
    assert values.acceleration_m_s2 == pytest.approx(derivative(sequencer, t, 'velocity_m_s'),
                                                     abs=1e-7)
    for edge in (5.0, 7.0):
        left, right = sequencer.sample(edge - 1e-9), sequencer.sample(edge + 1e-9)
        assert right.acceleration_m_s2 == pytest.approx(left.acceleration_m_s2, abs=1e-9)
        assert right.velocity_m_s == pytest.approx(left.velocity_m_s, abs=1e-12)


def test_change_of_wave_is_continuous_and_then_exact() -> None:
    sequencer = Sequencer(PAPER, transition_s=2.0, running=True, t_s=0.0)
    before = sequencer.sample(33.0)
    sequencer.set_source(33.0, SAWTOOTH)
    after = sequencer.sample(33.0)
    assert after.position_m == pytest.approx(before.position_m, abs=1e-15)
    assert after.velocity_m_s == pytest.approx(before.velocity_m_s, abs=1e-15)
    assert after.acceleration_m_s2 == pytest.approx(before.acceleration_m_s2, abs=1e-15)
    t = np.linspace(32.0, 36.0, 161)
    values = sequencer.evaluate(t)
    assert values.velocity_m_s == pytest.approx(derivative(sequencer, t, 'position_m'),
                                                abs=1e-8)
    # after the fade: the sawtooth as if it had run since phase zero (clock kept)
    t = np.linspace(35.0, 90.0, 300)
    expected = SAWTOOTH.evaluate(t).position_m
    assert sequencer.evaluate(t).position_m == pytest.approx(expected, abs=1e-15)


def test_preview_equals_later_samples() -> None:
    sequencer = Sequencer(PAPER, running=True, t_s=10.0)
    sequencer.set_source(12.0, SAWTOOTH)
    times, preview = sequencer.preview(11.5, points=21, step_s=0.05)
    assert times == pytest.approx(11.5 + 0.05 * np.arange(21))
    for index, t in enumerate(times):
        sample = sequencer.sample(float(t))
        assert preview.position_m[index] == pytest.approx(sample.position_m, abs=0.0)
        assert preview.velocity_m_s[index] == pytest.approx(sample.velocity_m_s, abs=0.0)


def test_rapid_changes_stay_continuous() -> None:
    sequencer = Sequencer(PAPER, transition_s=2.0, running=True, t_s=0.0)
    t_change = [20.0, 20.5, 21.0]
    previous = None
    for t, source in zip(t_change, [SAWTOOTH, PAPER, SAWTOOTH]):
        before = sequencer.sample(t).position_m
        sequencer.set_source(t, source)
        assert sequencer.sample(t).position_m == pytest.approx(before, abs=1e-15)
        previous = source
    assert sequencer.sample(30.0).position_m == pytest.approx(
        previous.evaluate(np.array([30.0])).position_m[0])


def test_bad_commands_are_refused() -> None:
    with pytest.raises(SequencerError, match='transition_s'):
        Sequencer(PAPER, transition_s=-1.0)
    sequencer = Sequencer(PAPER)
    with pytest.raises(SequencerError, match='at least 1 point'):
        sequencer.preview(0.0, points=0, step_s=0.1)
    with pytest.raises(SequencerError, match='step must be > 0'):
        sequencer.preview(0.0, points=3, step_s=0.0)


@pytest.mark.parametrize('source', [PAPER, SAWTOOTH], ids=['sinusoid', 'sawtooth'])
def test_the_per_tick_sample_is_the_checked_reference_sample_of_the_evaluated_row(source) -> None:
    # sample() builds its ReferenceSample without the dataclass's checks (the per-tick path):
    # it must equal, field by field and bit for bit, the checked one of evaluate's row, while
    # playing, fading and holding.
    sequencer = Sequencer(source, transition_s=1.0)
    sequencer.start(2.0)
    for t in np.arange(0.0, 30.0, 0.005):
        if t == 20.0:
            sequencer.stop(t)
        sample = sequencer.sample(float(t))
        row = sequencer.evaluate(np.array([t]))
        checked = ReferenceSample(float(t), row.position_m[0], row.velocity_m_s[0],
                                  row.acceleration_m_s2[0])
        assert type(sample) is ReferenceSample
        assert vars(sample).keys() == {field.name for field in dataclasses.fields(checked)}
        assert sample.t_s == checked.t_s
        for name in ('position_m', 'velocity_m_s', 'acceleration_m_s2'):
            assert getattr(sample, name).tobytes() == getattr(checked, name).tobytes(), (name, t)
            assert getattr(sample, name).shape == (len(RIG.channels),)
