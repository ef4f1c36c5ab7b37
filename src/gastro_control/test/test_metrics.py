"""Metric definitions against hand-computed values."""

import math

import pytest

from gastro_control.metrics import control_norm, control_rms, rmse, segment_means


def test_rmse_by_hand() -> None:
    assert rmse([1.0, 2.0, 3.0], [1.0, 0.0, 3.0]) == pytest.approx(math.sqrt(4.0 / 3.0))
    with pytest.raises(ValueError):
        rmse([1.0], [1.0, 2.0])


def test_control_norm_and_rms() -> None:
    assert control_norm([3.0, 4.0]) == pytest.approx(5.0)
    assert control_rms([3.0, 4.0]) == pytest.approx(math.sqrt(12.5))
    # Doubling the rate of the same signal multiplies the norm by sqrt(2), not the RMS.
    assert control_norm([3.0, 3.0, 4.0, 4.0]) == pytest.approx(5.0 * math.sqrt(2.0))
    assert control_rms([3.0, 3.0, 4.0, 4.0]) == pytest.approx(control_rms([3.0, 4.0]))


def test_segment_means() -> None:
    means = segment_means({'pa1': 1.0, 'pa2': 3.0, 'ta1': 5.0},
                          {'pa1': 'pa', 'pa2': 'pa', 'ta1': 'ta'})
    assert means == {'pa': 2.0, 'ta': 5.0}


def test_segment_means_leave_out_channels_without_a_figure() -> None:
    import math
    means = segment_means({'pa1': 1.0, 'pa2': math.nan, 'ta1': math.nan},
                          {'pa1': 'pa', 'pa2': 'pa', 'ta1': 'ta'})
    assert means['pa'] == 1.0 and math.isnan(means['ta'])


def test_wave_onset_is_where_the_reference_leaves_its_hold() -> None:
    import math

    import numpy as np

    from gastro_control.metrics import channel_window, wave_onset_s
    t = np.arange(0.0, 60.0, 0.005)
    hold = 0.006
    # a sinusoid reaching this channel 52 s into the run (the paper's PA -> TA lag)
    reference = np.where(t < 52.0, hold, hold + 0.003 * np.sin(2 * np.pi * (t - 52.0) / 20.0))
    onset = wave_onset_s(t, reference)
    assert 51.99 <= onset <= 52.0
    assert channel_window(onset, start_s=0.0, end_s=60.0, transient_s=5.0) == \
        (onset + 5.0, 60.0)
    # moving from the first sample: the run's start; never moving: no window
    assert wave_onset_s(t, hold + 0.003 * np.sin(t)) == 0.0
    assert math.isnan(wave_onset_s(t, np.full_like(t, hold)))
    assert channel_window(math.nan, start_s=0.0, end_s=60.0, transient_s=5.0) is None
    # began too late to leave anything after the transient
    assert channel_window(57.0, start_s=0.0, end_s=60.0, transient_s=5.0) is None
    # the sensor's quantization (0.4 um) on a held reference is not an onset
    assert math.isnan(wave_onset_s(t, hold + 4e-7 * (np.arange(t.size) % 2)))
