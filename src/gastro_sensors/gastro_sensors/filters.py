"""Per-channel low-pass filter: a scipy-designed Butterworth run one sample at a time.

Pure module (no rclpy). The filter is designed for the sweep rate (its sample rate), kept as
second-order sections (numerically safer than a transfer function at low cutoff/rate ratios),
and carries its state across samples. The first sample initialises the state to the steady
state for that value, so a filter started on a bellows resting at 6 mm outputs 6 mm rather
than ramping up from zero.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal

__all__ = ['FilterDesignError', 'FilterInputError', 'LowPassFilter']


class FilterDesignError(ValueError):
    """Cutoff, order or sample rate that do not make a low-pass filter."""


class FilterInputError(ValueError):
    """A sample the filter cannot take (NaN or infinite): it would poison the state forever."""


class LowPassFilter:
    """Butterworth low-pass of ``order`` with -3 dB at ``cutoff_hz`` for ``sample_rate_hz``."""

    def __init__(self, *, cutoff_hz: float, sample_rate_hz: float, order: int = 2) -> None:
        if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0.0):
            raise FilterDesignError(f'sample rate must be > 0 Hz, got {sample_rate_hz}')
        nyquist_hz = 0.5 * sample_rate_hz
        if not (math.isfinite(cutoff_hz) and 0.0 < cutoff_hz < nyquist_hz):
            raise FilterDesignError(
                f'cutoff must be in (0, {nyquist_hz:g}) Hz (half the {sample_rate_hz:g} Hz '
                f'sample rate), got {cutoff_hz}')
        if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 8:
            raise FilterDesignError(f'filter order must be an integer 1..8, got {order!r}')
        self.cutoff_hz = float(cutoff_hz)
        self.sample_rate_hz = float(sample_rate_hz)
        self.order = order
        self.sos = signal.butter(order, cutoff_hz, btype='lowpass', fs=sample_rate_hz,
                                 output='sos')
        self._steady_state = signal.sosfilt_zi(self.sos)
        self._state: np.ndarray | None = None

    @property
    def primed(self) -> bool:
        """True once a sample went through (the state holds history)."""
        return self._state is not None

    def reset(self) -> None:
        """Forget the history (after a gap: a stale channel coming back)."""
        self._state = None

    def update(self, sample: float) -> float:
        """Filter one sample, return the filtered value."""
        value = float(sample)
        if not math.isfinite(value):
            raise FilterInputError(f'cannot filter a non-finite sample ({sample!r})')
        if self._state is None:
            self._state = self._steady_state * value
        output, self._state = signal.sosfilt(self.sos, (value,), zi=self._state)
        return float(output[0])
