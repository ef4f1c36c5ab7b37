"""Low-pass filter: a scipy-designed Butterworth run one sample at a time, on arrays or one channel.

Pure module (no rclpy). The filter is designed for the sweep rate (its sample rate), kept as
second-order sections (numerically safer than a transfer function at low cutoff/rate ratios),
and carries its state across samples. The first sample initialises the state to the steady
state for that value, so a filter started on a bellows resting at 6 mm outputs 6 mm rather
than ramping up from zero.

One source: :meth:`LowPassBank.update` runs :func:`lowpass_loops` (the sections channel by
channel), compiled by numba when it is installed (pinned; ``GASTRO_NUMBA=0`` turns it off), else
the very same function interpreted: there is no second copy of the arithmetic to keep equal.
``test_filters.py`` checks it against scipy (``lfilter``, the Butterworth definition). The
simulator filters every member's channels with it each step (its fused step calls the
compiled function directly).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal

from gastro_description.kernels import load_numba, numpy_rounding_jit

__all__ = ['FilterDesignError', 'FilterInputError', 'LowPassBank', 'LowPassFilter', 'compiled',
           'compiled_kernel', 'lowpass_loops']


class FilterDesignError(ValueError):
    """Cutoff, order or sample rate that do not make a low-pass filter."""


class FilterInputError(ValueError):
    """A sample the filter cannot take (NaN or infinite): it would poison the state forever."""


def _design(cutoff_hz: float, sample_rate_hz: float, order: int) -> np.ndarray:
    if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0.0):
        raise FilterDesignError(f'sample rate must be > 0 Hz, got {sample_rate_hz}')
    nyquist_hz = 0.5 * sample_rate_hz
    if not (math.isfinite(cutoff_hz) and 0.0 < cutoff_hz < nyquist_hz):
        raise FilterDesignError(
            f'cutoff must be in (0, {nyquist_hz:g}) Hz (half the {sample_rate_hz:g} Hz '
            f'sample rate), got {cutoff_hz}')
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 8:
        raise FilterDesignError(f'filter order must be an integer 1..8, got {order!r}')
    return signal.butter(order, cutoff_hz, btype='lowpass', fs=sample_rate_hz, output='sos')


class LowPassBank:
    """The Butterworth low-pass for many channels at once: samples of shape ``shape``.

    ``shape`` is ``(channels,)`` for one rig, ``(members, channels)`` for an ensemble, ``()``
    for one channel. Second-order sections in transposed direct form II (as ``sosfilt``), each
    channel started at the steady state of its first sample. A non-finite sample gives NaN and
    restarts that channel (a gap: the history means nothing afterwards).
    """

    def __init__(self, *, cutoff_hz: float, sample_rate_hz: float, order: int = 2,
                 shape: tuple[int, ...] = (), compiled: bool | None = None) -> None:
        """``compiled``: :func:`lowpass_loops` compiled (default: when numba is there) or
        interpreted (False): the same function either way."""
        if compiled and _KERNEL is None:
            raise FilterDesignError('compiled=True, but the compiled filter is off (numba '
                                    'missing or GASTRO_NUMBA=0)')
        use_compiled = _KERNEL is not None and (compiled is None or compiled)
        self._kernel = _KERNEL if use_compiled else lowpass_loops
        self.sos = _design(cutoff_hz, sample_rate_hz, order)
        self.cutoff_hz = float(cutoff_hz)
        self.sample_rate_hz = float(sample_rate_hz)
        self.order = order
        self.shape = tuple(shape)
        self._zi_unit = signal.sosfilt_zi(self.sos)          # (sections, 2)
        self._state = np.zeros(self.shape + self._zi_unit.shape)
        self.primed = np.zeros(self.shape, dtype=bool)
        self._kernel_views = None

    @property
    def compiled(self) -> bool:
        """Whether this bank runs the compiled kernel."""
        return self._kernel is not lowpass_loops

    @property
    def zi_unit(self) -> np.ndarray:
        """The sections' steady state for a unit input (a channel starts at it x its sample)."""
        return self._zi_unit

    def kernel_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(state (elements, sections, 2), primed (elements,)): flat views of this bank's own
        state, for a caller that runs :func:`lowpass_loops` on it itself."""
        cached = self._kernel_views
        if cached is not None and cached[0] is self._state and cached[1] is self.primed:
            return cached[2]
        if not (self._state.flags.c_contiguous and self.primed.flags.c_contiguous
                and self.primed.flags.writeable):
            self._state = np.ascontiguousarray(self._state)
            self.primed = self.primed.copy()
        views = (self._state.reshape(-1, self.sos.shape[0], 2), self.primed.reshape(-1))
        self._kernel_views = (self._state, self.primed, views)
        return views

    def reset(self, mask: np.ndarray | None = None) -> None:
        """Forget the history of the channels in ``mask`` (default all)."""
        if mask is None:
            self.primed = np.zeros(self.shape, dtype=bool)
        else:
            self.primed = self.primed & ~np.asarray(mask, dtype=bool)

    def update(self, samples: np.ndarray) -> np.ndarray:
        """Filter one sample per channel; NaN where the sample is not finite."""
        x = np.asarray(samples, dtype=float)
        if x.shape != self.shape:
            raise FilterInputError(f'samples must have shape {self.shape}, got {x.shape}')
        out = np.empty(self.shape)
        if not (self._state.flags.c_contiguous and self.primed.flags.c_contiguous
                and self.primed.flags.writeable):
            self._state = np.ascontiguousarray(self._state)
            self.primed = self.primed.copy()
        sections = self.sos.shape[0]
        self._kernel(self.sos, self._zi_unit, np.ascontiguousarray(x).reshape(-1),
                     self._state.reshape(-1, sections, 2), self.primed.reshape(-1),
                     out.reshape(-1))
        return out


def lowpass_loops(sos: np.ndarray, zi_unit: np.ndarray, samples: np.ndarray,
                  state: np.ndarray, primed: np.ndarray, out: np.ndarray) -> None:
    """One sample per channel through the sections (transposed direct form II, as ``sosfilt``),
    in place: ``state`` (channels, sections, 2), the rest flat. A channel not ``primed`` starts
    at the steady state of its sample; a non-finite sample gives NaN and unprimes it."""
    sections = sos.shape[0]
    for i in range(samples.shape[0]):
        value = samples[i]
        finite = math.isfinite(value)
        if finite and not primed[i]:
            for k in range(sections):
                state[i, k, 0] = zi_unit[k, 0] * value
                state[i, k, 1] = zi_unit[k, 1] * value
        primed[i] = finite
        signal_in = value if finite else 0.0
        for k in range(sections):
            z_first, z_second = state[i, k, 0], state[i, k, 1]
            y = sos[k, 0] * signal_in + z_first
            z0 = sos[k, 1] * signal_in - sos[k, 4] * y + z_second
            z1 = sos[k, 2] * signal_in - sos[k, 5] * y
            state[i, k, 0] = z0 if finite else 0.0
            state[i, k, 1] = z1 if finite else 0.0
            signal_in = y
        out[i] = signal_in if finite else math.nan


def _compile():
    numba = load_numba()
    if numba is None:
        return None
    # loaded from numba's cache at import
    kernel = numpy_rounding_jit(numba)(lowpass_loops)
    kernel.compile('void(f8[:, ::1], f8[:, ::1], f8[::1], f8[:, :, ::1], b1[::1], f8[::1])')
    return kernel


_KERNEL = _compile()


def compiled_kernel():
    """The compiled :func:`lowpass_loops` (None when off), for a compiled caller."""
    return _KERNEL


def compiled() -> bool:
    """Whether :class:`LowPassBank` runs the compiled kernel by default."""
    return _KERNEL is not None


class LowPassFilter:
    """Butterworth low-pass of ``order`` with -3 dB at ``cutoff_hz`` for ``sample_rate_hz``.

    One channel of :class:`LowPassBank` (the same arithmetic the simulator runs on arrays).
    """

    def __init__(self, *, cutoff_hz: float, sample_rate_hz: float, order: int = 2) -> None:
        self._bank = LowPassBank(cutoff_hz=cutoff_hz, sample_rate_hz=sample_rate_hz,
                                 order=order)
        self.cutoff_hz = self._bank.cutoff_hz
        self.sample_rate_hz = self._bank.sample_rate_hz
        self.order = order
        self.sos = self._bank.sos

    @property
    def primed(self) -> bool:
        """True once a sample went through (the state holds history)."""
        return bool(self._bank.primed)

    def reset(self) -> None:
        """Forget the history (after a gap: a stale channel coming back)."""
        self._bank.reset()

    def update(self, sample: float) -> float:
        """Filter one sample, return the filtered value."""
        value = float(sample)
        if not math.isfinite(value):
            raise FilterInputError(f'cannot filter a non-finite sample ({sample!r})')
        return float(self._bank.update(np.asarray(value)))
