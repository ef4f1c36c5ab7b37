"""What a recorded run measured of its sensor and its loop's timing (pure; numpy + scipy).

``identify`` writes these per channel beside the fitted model (the rig file's
:data:`gastro_description.rig.MEASURED_KEYS`), so that nothing downstream takes a simulator's
figure for them:

* **noise sd**: 1.4826 x the median absolute deviation (MAD) of a high-pass residual (4th-order
  Butterworth above :data:`NOISE_HIGHPASS_HZ`, run forward and back): at rest, of the readings
  themselves; while excited, of the readings minus the fitted model's prediction. The MAD
  ignores the few large residuals a step edge or a model error leaves. Its 95 % interval is
  +-1.96 x 1.166 sd / sqrt(n_eff) (the MAD's asymptotic spread for normal noise, over the
  number of independent samples the residual's lag-1 autocorrelation leaves).
* **quantization step**: the spacing of the distinct readings at rest (their differences'
  median), when the distinct readings lie on that lattice (at least 80 % of the differences
  within 20 % of a whole multiple of it); 0 when they do not (no step seen, e.g. a sensor
  filtered after its converter).
* **tick jitter**: the sd of the delay from a measurement's stamp to the recorder's receipt of
  the command answering it (the command carries the measurement's stamp).
* **sensor filter**: when the run does not say which low-pass the readings went through, the
  Butterworth whose autocorrelation best matches that of the first difference of the readings
  at rest (which leaves a bellows' slow motion at rest far below the noise),
  over lags 1 .. :data:`FILTER_LAGS`: none, or a cutoff of :data:`FILTER_CUTOFFS_HZ` of order 1, 2
  or 4. It needs noise at rest above the quantization; without it, nothing is estimated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import signal

from gastro_control.channel_model import SensorFilter

__all__ = [
    'FILTER_CUTOFFS_HZ',
    'FILTER_LAGS',
    'NOISE_HIGHPASS_HZ',
    'FilterEstimate',
    'NoiseFigure',
    'estimate_sensor_filter',
    'noise_sd',
    'quantization_step',
    'tick_jitter_s',
]

#: the high-pass that separates the noise from the motion, Hz (the excitation's chirp ends at
#: 2 Hz, but a 1 Hz high-pass of a resting reading keeps > 90 % of a 10 Hz-filtered noise)
NOISE_HIGHPASS_HZ = 1.0
FILTER_LAGS = 12
FILTER_CUTOFFS_HZ = (2.0, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0, 30.0, 40.0)
_FILTER_ORDERS = (1, 2, 4)
#: the fewest rest samples a noise figure or a filter estimate is made from
MIN_REST_SAMPLES = 100


@dataclass(frozen=True)
class NoiseFigure:
    sd_m: float
    half_width_m: float
    samples: int


@dataclass(frozen=True)
class FilterEstimate:
    sensor: SensorFilter
    #: RMS difference of the matched autocorrelations (lags 1 .. FILTER_LAGS)
    mismatch: float
    #: the best unfiltered candidate's mismatch, for comparison
    unfiltered_mismatch: float


def _highpass(values: np.ndarray, dt_s: float) -> np.ndarray:
    sos = _highpass_sos(float(dt_s))
    pad = min(3 * 13, values.size - 1)
    return signal.sosfiltfilt(sos, values, padlen=pad)


@lru_cache(maxsize=8)
def _highpass_sos(dt_s: float) -> np.ndarray:
    return signal.butter(4, NOISE_HIGHPASS_HZ, btype='highpass', fs=1.0 / dt_s, output='sos')


def _autocorrelation(values: np.ndarray, lags: int) -> np.ndarray:
    x = values - values.mean()
    denominator = float(np.dot(x, x))
    if denominator <= 0.0:
        return np.zeros(lags)
    return np.array([float(np.dot(x[k:], x[:-k])) / denominator for k in range(1, lags + 1)])


def noise_sd(residual_m: np.ndarray, dt_s: float) -> NoiseFigure:
    """The noise figure (module docstring) of a residual: readings at rest, or minus the model."""
    values = np.asarray(residual_m, dtype=float)
    values = values[np.isfinite(values)]
    if values.size < MIN_REST_SAMPLES:
        return NoiseFigure(math.nan, math.nan, int(values.size))
    high = _highpass(values, dt_s)
    centred = high - np.median(high)
    sd = 1.482602218505602 * float(np.median(np.abs(centred)))
    if sd == 0.0:
        # readings that move by less than one quantization step most of the time: the MAD is
        # 0, but the residual is not; its plain sd is then the figure (quantization noise)
        sd = float(np.std(centred))
    rho = float(np.clip(_autocorrelation(high, 1)[0], -0.99, 0.99))
    effective = values.size * (1.0 - rho) / (1.0 + rho)
    width = 1.959963984540054 * 1.166 * sd / math.sqrt(max(effective, 1.0))
    return NoiseFigure(sd, width, int(values.size))


def quantization_step(readings_m: np.ndarray) -> float:
    """The readings' step (module docstring); 0 when they lie on no lattice, NaN if too few."""
    values = np.unique(np.asarray(readings_m, dtype=float)[np.isfinite(readings_m)])
    if values.size < 3:
        return math.nan
    spacing = np.diff(values)
    step = float(np.median(spacing))
    if step <= 0.0:
        return 0.0
    multiple = spacing / step
    whole = np.maximum(np.rint(multiple), 1.0)
    on_lattice = np.abs(multiple - whole) <= 0.2 * whole
    return step if float(np.mean(on_lattice)) >= 0.8 else 0.0


def tick_jitter_s(delays_s: np.ndarray) -> float:
    """sd of the measurement-to-command delays (NaN with fewer than 10)."""
    values = np.asarray(delays_s, dtype=float)
    values = values[np.isfinite(values)]
    if values.size < 10:
        return math.nan
    return float(np.std(values))


@lru_cache(maxsize=64)
def _filter_autocorrelation(order: int, cutoff_hz: float, dt_s: float) -> np.ndarray:
    response = np.zeros(4096)
    response[0] = 1.0
    if cutoff_hz > 0.0:
        sos = signal.butter(order, cutoff_hz, btype='lowpass', fs=1.0 / dt_s, output='sos')
        response = signal.sosfilt(sos, response)
    # the readings' first difference, as the measured noise is taken
    response = np.diff(response, prepend=0.0)
    energy = float(np.dot(response, response))
    return np.array([float(np.dot(response[k:], response[:-k])) / energy
                     for k in range(1, FILTER_LAGS + 1)])


def estimate_sensor_filter(rest_segments_m: list[np.ndarray], dt_s: float, *,
                           quantization_m: float = 0.0) -> FilterEstimate | None:
    """The low-pass the noise at rest went through (module docstring), or None (too little).

    ``rest_segments_m``: one channel's or several channels' readings at rest (one grid). A
    segment whose noise is not above its quantization (sd below the step) says nothing of a
    filter and is left out.
    """
    measured = []
    for segment in rest_segments_m:
        values = np.asarray(segment, dtype=float)
        if values.size < MIN_REST_SAMPLES:
            continue
        # The first difference: what is left of a bellows that still moves a little at rest
        # (a slow fluctuation, a drift) is then far below the noise, and its autocorrelation
        # is exact for a short record (a causal two-tap filter; a forward-and-back high-pass
        # would shape the lags that tell filters apart).
        residual = np.diff(values)
        if not float(np.std(values - np.mean(values))) > max(quantization_m, 0.0):
            continue
        measured.append(_autocorrelation(residual, FILTER_LAGS))
    if not measured:
        return None
    rho = np.mean(measured, axis=0)
    nyquist = 0.5 / dt_s
    best: tuple[float, SensorFilter] | None = None
    unfiltered = float(np.sqrt(np.mean((rho - _filter_autocorrelation(1, 0.0, dt_s)) ** 2)))
    for cutoff in FILTER_CUTOFFS_HZ:
        if cutoff >= 0.8 * nyquist:
            continue
        for order in _FILTER_ORDERS:
            model = _filter_autocorrelation(order, cutoff, dt_s)
            mismatch = float(np.sqrt(np.mean((rho - model) ** 2)))
            if best is None or mismatch < best[0]:
                best = (mismatch, SensorFilter(cutoff, order))
    if best is None or unfiltered <= best[0]:
        return FilterEstimate(SensorFilter(0.0, 2), unfiltered, unfiltered)
    return FilterEstimate(best[1], best[0], unfiltered)
