"""A channel's unmodelled force, learned from the fit's residual (pure; numpy + scipy).

What moves a bellows besides its command (a rig's rest fluctuation, the regulators' hysteresis,
whatever the identified model leaves out) shows in the residual of ``identify``'s fit as slow
motion above the sensor's noise. It is modelled as a band-limited random force on the bellows:
an Ornstein-Uhlenbeck force w (N, against the channel's effective area like k_t) of sd
``sd_n`` and correlation time ``time_s``,

    dw = -w / tau dt + sd sqrt(2 / tau) dW,      S_w(f) = 2 sd^2 tau / (1 + (2 pi f tau)^2)

(two-sided power spectral density), driving the identified bellows d = w / (k (T s + 1)), seen
through the sensor's low-pass F with the sensor's noise (white before the filter, as a
converter's is):

    S_e(f) = |F(f)|^2 (S_w(f) / (k^2 (1 + (2 pi f T)^2)) + N0).

:func:`estimate_disturbance` fits (sd, tau, N0) to the residual's periodogram below
:data:`BAND_HZ` by the Whittle likelihood (sum over the ordinates of log S + I / S; Whittle 1953,
the periodogram ordinates of a stationary series are nearly independent exponentials of mean
S), the periodogram taken of the first difference (no leakage from the slow motion into the
floor, no taper to correlate neighbours). Its 95 % intervals: on the log parameters, the larger
of the sandwich H^-1 M H^-1 (H the Whittle information sum g g^T, g = d log S / d theta; M the
scores' outer products with a Bartlett window over :data:`SCORE_BANDWIDTH` neighbouring
ordinates: a residual whose variance changes over the run, larger while excited, makes
neighbours correlate, and a misfit of the spectrum's shape inflates the scores) and H^-1
itself (the meat is an estimate too; alone, the sandwich covered 87 % on synthetic records,
with the floor 97 %, test_disturbance.py). Half-widths are written symmetric, the larger side of
the interval on the log scale.

:class:`DisturbanceSource` draws the force tick by tick (exact AR(1) of the OU process at the
step) for ``tune``'s prediction runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize, signal

from gastro_control.channel_model import SensorFilter

__all__ = [
    'BAND_HZ',
    'DISTURBANCE_DEFINITION',
    'DisturbanceError',
    'DisturbanceFit',
    'DisturbanceSource',
    'ForceDisturbance',
    'displacement_spectrum',
    'displacement_sd_m',
    'estimate_disturbance',
    'sensor_power_gain',
    'whitening_filter',
]

#: the top of the band the disturbance is fitted in, Hz: far above the bellows' corner
#: (1 / (2 pi T) ~ 0.1 Hz for T ~ 1.5 s), so the noise floor N0 is pinned where the force's
#: share has fallen below it (a 2 Hz top left N0 and tau trading on synthetic records)
BAND_HZ = 5.0
#: the largest ratio of the disturbance's low-frequency level to the floor the whitening
#: filter undoes (see whitening_filter)
WHITENING_RANGE = 100.0
#: the neighbouring ordinates the scores' covariance spans (Bartlett weights)
SCORE_BANDWIDTH = 4
Z95 = 1.959963984540054
#: the correlation times the fit may choose, s (a shorter one is white beside the bellows;
#: a longer one is a drift the record cannot tell from an offset)
TIME_BOUNDS_S = (0.01, 100.0)
DISTURBANCE_DEFINITION = (
    'disturbance = the force the residual needs beside the sensor noise: an Ornstein-Uhlenbeck '
    'force (sd N against the channel\'s effective area, correlation time s) on the identified '
    f'bellows, Whittle fit of the residual\'s periodogram below {BAND_HZ:g} Hz; +- = 95 % '
    'sandwich interval')


class DisturbanceError(ValueError):
    """A residual the disturbance cannot be estimated from (too short, not finite)."""


@dataclass(frozen=True)
class ForceDisturbance:
    """An Ornstein-Uhlenbeck force on a bellows: sd (N) and correlation time (s)."""

    sd_n: float
    time_s: float

    def __post_init__(self) -> None:
        if not (self.sd_n >= 0.0 and math.isfinite(self.sd_n)):
            raise DisturbanceError(f'sd_n must be finite and >= 0, got {self.sd_n}')
        if not (self.time_s > 0.0 and math.isfinite(self.time_s)):
            raise DisturbanceError(f'time_s must be finite and > 0, got {self.time_s}')


@dataclass(frozen=True)
class DisturbanceFit:
    """What the residual says: the force, its 95 % half-widths, the noise floor, the band."""

    disturbance: ForceDisturbance
    sd_half_width_n: float
    time_half_width_s: float
    noise_floor_m2_per_hz: float
    ordinates: int
    band_hz: float


def displacement_spectrum(frequency_hz: np.ndarray, disturbance: ForceDisturbance, *,
                          k_n_per_m: float, time_constant_s: float,
                          sensor: SensorFilter = SensorFilter(0.0)) -> np.ndarray:
    """Two-sided PSD (m^2/Hz) of the reading the force moves (module docstring, without N0)."""
    f = np.asarray(frequency_hz, dtype=float)
    w = 2.0 * math.pi * f
    tau = disturbance.time_s
    force = 2.0 * disturbance.sd_n ** 2 * tau / (1.0 + (w * tau) ** 2)
    bellows = 1.0 / (k_n_per_m ** 2 * (1.0 + (w * time_constant_s) ** 2))
    return force * bellows * sensor_power_gain(f, sensor)


def displacement_sd_m(disturbance: ForceDisturbance, *, k_n_per_m: float,
                      time_constant_s: float) -> float:
    """sd of the bellows' displacement the force alone gives (closed form, no sensor filter)."""
    tau, big_t = disturbance.time_s, time_constant_s
    return disturbance.sd_n / k_n_per_m * math.sqrt(tau / (tau + big_t))


def sensor_power_gain(f: np.ndarray, sensor: SensorFilter) -> np.ndarray:
    """|F(f)|^2 of the sensor's Butterworth low-pass (1 without one)."""
    f = np.asarray(f, dtype=float)
    if sensor.cutoff_hz <= 0.0:
        return np.ones_like(f)
    # the analog Butterworth's |F|^2 (the band sits far below the digital filter's warping)
    return 1.0 / (1.0 + (f / sensor.cutoff_hz) ** (2 * sensor.order))


def estimate_disturbance(residual_m: np.ndarray, dt_s: float, *, k_n_per_m: float,
                         time_constant_s: float, sensor: SensorFilter = SensorFilter(0.0),
                         band_hz: float = BAND_HZ) -> DisturbanceFit:
    """The force disturbance behind a fit's residual (module docstring).

    ``residual_m``: measured minus predicted on a uniform grid of ``dt_s``; ``k_n_per_m``,
    ``time_constant_s``: the identified bellows (k_t against the effective area, c_t / k_t).
    """
    e = np.asarray(residual_m, dtype=float)
    if e.ndim != 1 or e.size < 256:
        raise DisturbanceError(f'the residual needs >= 256 samples, got {e.size}')
    if not np.all(np.isfinite(e)):
        raise DisturbanceError('the residual has non-finite samples')
    if not (k_n_per_m > 0.0 and time_constant_s > 0.0 and dt_s > 0.0):
        raise DisturbanceError('k_n_per_m, time_constant_s and dt_s must be > 0')
    # The periodogram of the first difference (its spectrum is the residual's times
    # 4 sin^2(pi f dt)): the residual's power at 0.02 Hz is ~1e6 times the noise floor, and
    # the bare periodogram's leakage (side lobes falling as 1 / f^2) would lift the floor
    # several fold; the difference's spectrum spans ~1e3, and its ordinates stay independent
    # (a taper would make neighbours correlate, and the intervals too narrow).
    e = np.diff(e)
    n = e.size
    frequency = np.fft.rfftfreq(n, dt_s)
    periodogram = dt_s / n * np.abs(np.fft.rfft(e - e.mean())) ** 2
    use = (frequency > 0.0) & (frequency <= band_hz)
    f = frequency[use]
    spectrum = periodogram[use] / (4.0 * np.sin(np.pi * f * dt_s) ** 2)
    if f.size < 10:
        raise DisturbanceError(f'only {f.size} periodogram ordinates below {band_hz:g} Hz: '
                               'the residual is too short')
    sensor_gain2 = sensor_power_gain(f, sensor)
    shape_fixed = sensor_gain2 / (k_n_per_m ** 2 * (1.0 + (2.0 * math.pi * f
                                                             * time_constant_s) ** 2))

    def model(theta: np.ndarray) -> np.ndarray:
        log_var, log_tau, log_floor = theta
        tau = math.exp(log_tau)
        force = 2.0 * math.exp(log_var) * tau / (1.0 + (2.0 * math.pi * f * tau) ** 2)
        return force * shape_fixed + math.exp(log_floor) * sensor_gain2

    def whittle(theta: np.ndarray) -> float:
        s = model(theta)
        return float(np.sum(np.log(s) + spectrum / s))

    top = f > 0.5 * band_hz
    floor0 = float(np.mean(spectrum[top])) if top.any() else float(np.mean(spectrum))
    floor0 = max(floor0, 1e-30)
    low = spectrum[: max(3, f.size // 20)].mean()
    best = None
    for tau0 in (0.1, 0.5, 2.0, 10.0):
        # the force variance that meets the lowest ordinates, for this correlation time
        level = max(low - floor0, 0.1 * low) / (2.0 * tau0 * shape_fixed[0])
        start = np.array([math.log(max(level, 1e-30)), math.log(tau0), math.log(floor0)])
        result = optimize.minimize(whittle, start, method='L-BFGS-B', bounds=[
            (math.log(1e-30), math.log(1e6)), tuple(math.log(b) for b in TIME_BOUNDS_S),
            (math.log(1e-40), math.log(1e10))])
        if best is None or result.fun < best.fun:
            best = result
    theta = best.x
    # sandwich on the log parameters, gradients of log S by central differences
    s = model(theta)
    grads = np.zeros((f.size, 3))
    for i in range(3):
        step = np.zeros(3)
        step[i] = 1e-5
        grads[:, i] = (np.log(model(theta + step)) - np.log(model(theta - step))) / 2e-5
    info = grads.T @ grads
    scores = grads * (1.0 - spectrum / s)[:, None]
    meat = scores.T @ scores
    for lag in range(1, SCORE_BANDWIDTH + 1):
        weight = 1.0 - lag / (SCORE_BANDWIDTH + 1.0)
        gamma = scores[lag:].T @ scores[:-lag]
        meat += weight * (gamma + gamma.T)
    bread = np.linalg.pinv(info)
    # the larger of the sandwich and the exponential model's own H^-1: the sandwich's meat is
    # itself an estimate, and where it comes out low by chance the interval would be too narrow
    variance = np.maximum(np.diag(bread @ meat @ bread), np.diag(bread))
    se = np.sqrt(np.clip(variance, 0.0, None))
    sd = math.exp(0.5 * theta[0])
    tau = math.exp(theta[1])
    # log sd = log var / 2; the larger side of the interval on the log scale
    sd_width = sd * math.expm1(min(Z95 * 0.5 * se[0], 50.0))
    tau_width = tau * math.expm1(min(Z95 * se[1], 50.0))
    return DisturbanceFit(ForceDisturbance(sd, tau), sd_width, tau_width,
                          math.exp(theta[2]), int(f.size), band_hz)


def whitening_filter(fit: DisturbanceFit, *, k_n_per_m: float, time_constant_s: float,
                     dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The causal filter (b, a) that turns the residual this fit describes into white noise.

    The residual's spectrum without the sensor's filter (which is ~1 in the band that matters),
    N0 + K / ((1 + w^2 tau^2)(1 + w^2 T^2)) with K = 2 sd^2 tau / k^2, is 1 / |L(jw)|^2 times
    N0 for L(s) = (1 + s tau)(1 + s T) / (tau T (s - r1)(s - r2)), r1, r2 the left half-plane
    roots of N0 (1 - s^2 tau^2)(1 - s^2 T^2) + K (spectral factorization): L is 1 at high
    frequency and sqrt(N0 / (N0 + K)) at 0. Discretized by the bilinear transform. ``identify``
    weights its fit's residual with it (a prediction-error fit: the slow disturbance no longer
    drowns the fast timing the dead time and the lag show in).
    """
    tau, big_t = fit.disturbance.time_s, time_constant_s
    k_low = 2.0 * fit.disturbance.sd_n ** 2 * tau / k_n_per_m ** 2
    # The floor at least K / WHITENING_RANGE: the weights span at most sqrt(WHITENING_RANGE)
    # (20 dB). Unbounded, a strong slow force leaves the fit almost no frequency below the
    # bellows' corner, and the static gain (k_t) apart from the time constant with it: on a
    # 60 s synthetic record with a 0.4 N force the fit then went astray (held-out NRMSE 2).
    floor = max(fit.noise_floor_m2_per_hz, k_low / WHITENING_RANGE)
    if not (floor > 0.0 and k_low > 0.0):
        return np.array([1.0]), np.array([1.0])
    even = np.array([floor * tau ** 2 * big_t ** 2, 0.0, -floor * (tau ** 2 + big_t ** 2), 0.0,
                     floor + k_low])
    roots = np.roots(even)
    left = roots[np.real(roots) < 0.0]
    if left.size != 2:
        return np.array([1.0]), np.array([1.0])
    numerator = np.array([tau * big_t, tau + big_t, 1.0])
    denominator = tau * big_t * np.real(np.poly(left))
    b, a = signal.bilinear(numerator, denominator, fs=1.0 / dt_s)
    return b / a[0], a / a[0]


class DisturbanceSource:
    """The force of (runs, channels) OU processes, drawn tick by tick (exact AR(1) at ``dt_s``).

    Starts in its stationary distribution (a record that began long after the force did).
    """

    def __init__(self, sd_n: np.ndarray, time_s: np.ndarray, *, dt_s: float,
                 rng: np.random.Generator) -> None:
        self.sd = np.asarray(sd_n, dtype=float)
        tau = np.asarray(time_s, dtype=float)
        if self.sd.shape != tau.shape:
            raise DisturbanceError('sd_n and time_s must have one shape')
        self.decay = np.exp(-dt_s / np.where(tau > 0.0, tau, 1.0))
        self.spread = self.sd * np.sqrt(1.0 - self.decay ** 2)
        self.rng = rng
        self.force_n = self.sd * rng.standard_normal(self.sd.shape)

    def step(self) -> np.ndarray:
        """The force over the next tick, N."""
        self.force_n = self.decay * self.force_n + self.spread * self.rng.standard_normal(
            self.sd.shape)
        return self.force_n
