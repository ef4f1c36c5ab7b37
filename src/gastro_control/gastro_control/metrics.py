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
  two and three RiSPAs).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = [
    'CONTROL_NORM_DEFINITION',
    'RMSE_DEFINITION',
    'control_norm',
    'control_rms',
    'rmse',
    'segment_means',
]

RMSE_DEFINITION = 'RMSE = sqrt(mean((y_k - r_k)^2)) over the window, y measured, r reference'
CONTROL_NORM_DEFINITION = (
    'control norm = sqrt(sum_k u_k^2), u = control force (N) at every control tick in the window')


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
    """Mean of per-channel figures over each segment, in first-seen segment order."""
    totals: dict[str, list[float]] = {}
    for channel, value in per_channel.items():
        totals.setdefault(channel_segments[channel], []).append(value)
    return {segment: float(np.mean(values)) for segment, values in totals.items()}
