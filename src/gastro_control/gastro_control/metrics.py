"""Figures of merit, defined once: the controllers' tests, the batch runner and bag analysis use
these.

Pure module (no rclpy). Definitions (printed beside every figure by the analysis):

* **RMSE** of a channel: ``sqrt(mean((y_k - r_k)^2))`` over the samples of the analysed window,
  y the measured displacement and r the reference at the same instant; reported in mm.
* **Control norm** of a channel: the 2-norm of the control force sequence,
  ``||u||_2 = sqrt(sum_k u_k^2)``, u in N sampled at the control rate over the analysed window.
  It grows with the rate and the duration (as sqrt(rate * duration)); so it is always printed
  with both, and :func:`control_rms` gives the rate-free ``sqrt(mean u_k^2)`` beside it.
* A **segment's** figure is the mean of its channels' figures (the paper's Table 4 averages two,
  two and three RiSPAs), over the channels that have one (NaN: none has).
* A channel's **window** starts where its wave is established: the later of the run's start and
  the channel's **wave onset** (the last instant its reference holds the value it started at, to
  within 1 um, before it leaves it), plus the transient skipped. The wave travels PA -> TA, so
  a run that starts the wave in PA reaches TA tens of seconds later; before that TA rests at its
  hold and its figures would measure resting, not tracking. In a run where some channel's
  reference moves, a channel whose reference never leaves its hold has no window and no
  figures; in a run where none moves (a hold, a regulation test) every channel has the run's.
* **Outside contact**: a measurement whose latest recorded contact force is at or below
  :data:`OUTSIDE_CONTACT_MAX_N` (0.05 N); the tracking RMSE outside contact takes those, against the
  unshaped reference. One definition for the bag analysis and the simulator's benches, from
  the recorded force: an operator's analysis has only that, never the true force to test for
  zero. Not the force threshold: a ring that yields to a sample (the admittance laws engage at
  half the threshold) is in contact below it, and counting its yield as tracking error charges
  the admittance for doing its job. 0.05 N is a tenth of the default 0.5 N threshold, 200
  codes of the ADS1115 force channel of docs/contact.md and well above a strain-gauge bridge's
  mN noise; a contact-force estimate whose free-motion error is larger makes free motion count
  as contact (fewer measurements outside contact, which the figures count).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

#: the recorded contact force (N) at or below which a measurement is outside contact (the
#: module docstring says why this level)
OUTSIDE_CONTACT_MAX_N = 0.05
OUTSIDE_CONTACT_DEFINITION = ('outside contact = measurements whose latest recorded contact '
                              'force is at or below the contact level (gastro_control.metrics)')

__all__ = [
    'OUTSIDE_CONTACT_MAX_N',
    'CONTROL_NORM_DEFINITION',
    'OUTSIDE_CONTACT_DEFINITION',
    'RMSE_DEFINITION',
    'WAVE_ONSET_TOLERANCE_M',
    'WINDOW_DEFINITION',
    'channel_window',
    'channel_windows',
    'control_norm',
    'control_rms',
    'rmse',
    'segment_means',
    'wave_onset_s',
]

RMSE_DEFINITION = 'RMSE = sqrt(mean((y_k - r_k)^2)) over the window, y measured, r reference'
CONTROL_NORM_DEFINITION = (
    'control norm = sqrt(sum_k u_k^2), u = control force (N) at every control tick in the window')
WINDOW_DEFINITION = ("each channel's window starts once its wave is established: the later of "
                     'the run start and the wave onset (its reference leaves its hold), plus the '
                     'transient')
#: a reference closer than this to the value it started at is still holding it (the sensor's
#: count is ~0.4 um; a held reference is exact, a moving one leaves it by far more per tick)
WAVE_ONSET_TOLERANCE_M = 1e-6


def rmse(measured: Sequence[float] | np.ndarray, reference: Sequence[float] | np.ndarray) -> float:
    """Root-mean-square of ``measured - reference`` (same units as the inputs)."""
    y = np.asarray(measured, dtype=float)
    r = np.asarray(reference, dtype=float)
    if y.shape != r.shape or y.size == 0:
        raise ValueError(f'rmse needs two equal, non-empty arrays, got {y.shape} and {r.shape}')
    return float(np.sqrt(np.mean((y - r) ** 2)))


def control_norm(force_n: Sequence[float] | np.ndarray) -> float:
    """2-norm of a control force sequence sampled at the control rate (N)."""
    u = np.asarray(force_n, dtype=float)
    if u.size == 0:
        raise ValueError('control_norm needs at least one sample')
    return float(np.sqrt(np.sum(u ** 2)))


def control_rms(force_n: Sequence[float] | np.ndarray) -> float:
    """Root-mean-square control force (N): the control norm without its rate and length."""
    u = np.asarray(force_n, dtype=float)
    if u.size == 0:
        raise ValueError('control_rms needs at least one sample')
    return float(np.sqrt(np.mean(u ** 2)))


def segment_means(per_channel: Mapping[str, float],
                  channel_segments: Mapping[str, str]) -> dict[str, float]:
    """Mean of per-channel figures over each segment, in first-seen segment order.

    A channel without a figure (NaN: no window, no effort) is left out of its segment's mean;
    a segment none of whose channels has one is NaN.
    """
    totals: dict[str, list[float]] = {}
    for channel, value in per_channel.items():
        totals.setdefault(channel_segments[channel], []).append(value)
    return {segment: float(np.mean(finite)) if (finite := [v for v in values if np.isfinite(v)])
            else float('nan') for segment, values in totals.items()}


def wave_onset_s(t_s: Sequence[float] | np.ndarray, reference_m: Sequence[float] | np.ndarray,
                 *, tolerance_m: float = WAVE_ONSET_TOLERANCE_M) -> float:
    """When a channel's wave begins: the last sample at which its reference still holds the value
    it started at (within ``tolerance_m``), before it leaves it.

    ``t_s[0]`` for a reference moving from its first sample on; NaN for one that never leaves
    its first value (the wave did not reach the channel). NaN samples are skipped.
    """
    t = np.asarray(t_s, dtype=float)
    r = np.asarray(reference_m, dtype=float)
    if t.shape != r.shape or t.ndim != 1:
        raise ValueError(f'wave_onset_s: times {t.shape} and reference {r.shape} must be one '
                         'sample each')
    known = np.isfinite(r) & np.isfinite(t)
    t, r = t[known], r[known]
    if t.size == 0:
        return math.nan
    moved = np.flatnonzero(np.abs(r - r[0]) > tolerance_m)
    if moved.size == 0:
        return math.nan
    return float(t[max(int(moved[0]) - 1, 0)])


def channel_window(onset_s: float, *, start_s: float, end_s: float,
                   transient_s: float) -> tuple[float, float] | None:
    """A channel's window (see the module doc): ``(max(start, onset) + transient, end)``.

    None when the wave never began (NaN onset) or began too late to leave any of the run.
    """
    if not np.isfinite(onset_s):
        return None
    # start + transient itself (not max() + transient) where the wave began first, so that a
    # channel's window starts exactly where the run's does
    begin = (float(start_s) + float(transient_s) if onset_s <= start_s
             else float(onset_s) + float(transient_s))
    return (begin, float(end_s)) if begin < end_s else None



def channel_windows(onsets_s: Mapping[str, float], *, start_s: float, end_s: float,
                    transient_s: float) -> dict[str, tuple[float, float] | None]:
    """Every channel's window from its wave onset (see the module doc).

    When no channel's reference moves (every onset NaN: a hold, not a wave) each channel has the
    run's window, ``(start + transient, end)``.
    """
    if not any(np.isfinite(onset) for onset in onsets_s.values()):
        begin = float(start_s) + float(transient_s)
        whole = (begin, float(end_s)) if begin < end_s else None
        return {name: whole for name in onsets_s}
    return {name: channel_window(onset, start_s=start_s, end_s=end_s, transient_s=transient_s)
            for name, onset in onsets_s.items()}
