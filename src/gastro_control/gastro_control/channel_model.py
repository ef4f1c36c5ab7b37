"""The identified per-channel model: pneumatic path and bellows, simulated on a uniform grid.

Pure module (no rclpy). One channel, command u (Pa, signed: > 0 pressure line, < 0 vacuum line)
to measured displacement y (m):

    u_eff = u            (u >= 0)      the vacuum line's gain relative to the pressure line's
            g_v u        (u < 0)
    p     = 1 / (P s^2 + S s + 1)  u_eff(t - T_d)        regulator + tubing: dead time, lag
    T dd/dt + d + beta d+^3 / (3 D^2) + rho (d - s) = K p  bellows, d from neutral,
                                                           D = max - neutral
    tau_ve ds/dt = d - s                                   viscoelastic (Maxwell) branch,
                                                           rho = k_ve / k
    y     = sensor low-pass(neutral + offset + d)         the sensors node's Butterworth

K = A g / k (m/Pa: effective area x regulator gain over stiffness) and T = c / k (s) are what
pressure and displacement can tell apart; the force scale is not observable without a force
measurement, so the rig file's effective area fixes it (k = A_rig / K, c = T k). The RiSPA's
mass is left out: with Table 3's 1 g against c_t = 1 N.s/mm its pole sits near -1e6 1/s, far
beyond anything a 200 Hz record can show. Discretization is exact for the linear parts under a
zero-order hold of the command between samples (what the rig's regulators receive), and the
bellows is driven by the pressure's mean over each step (it moves during the step); the dead
time interpolates the command linearly between samples; the stiffening term is solved by a
contraction (fixed-point) iteration over the whole record, each pass one linear filter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import signal

__all__ = [
    'PARAMETER_NAMES',
    'ChannelModelParameters',
    'ModelGrid',
    'SensorFilter',
    'delayed',
    'simulate_channel',
    'step_mean',
]

#: the fitted vector's entries, in order, with their units (gain in mm/kPa so all are ~1)
PARAMETER_NAMES = ('gain_mm_per_kpa', 'time_constant_s', 'dead_time_s', 'lag_s',
                   'lag_product_s2', 'vacuum_gain', 'offset_mm', 'stiffening',
                   'viscoelastic_ratio', 'viscoelastic_time_constant_s')


@dataclass(frozen=True)
class SensorFilter:
    """The measurement chain's low-pass (Butterworth, as gastro_sensors runs it); 0 Hz = off."""

    cutoff_hz: float = 10.0
    order: int = 2


@dataclass(frozen=True)
class ModelGrid:
    """The uniform sample grid and the course the model needs."""

    dt_s: float
    neutral_m: float
    span_m: float                 # max_m - neutral_m (D of the stiffening term)
    sensor: SensorFilter = SensorFilter()


@dataclass(frozen=True)
class ChannelModelParameters:
    """One channel's model in the fit's own units (see PARAMETER_NAMES)."""

    gain_mm_per_kpa: float
    time_constant_s: float
    dead_time_s: float
    lag_s: float
    lag_product_s2: float
    vacuum_gain: float
    offset_mm: float
    stiffening: float
    viscoelastic_ratio: float = 0.0
    viscoelastic_time_constant_s: float = 5.0

    @classmethod
    def from_vector(cls, theta: np.ndarray) -> ChannelModelParameters:
        return cls(*[float(value) for value in theta])

    def vector(self) -> np.ndarray:
        return np.array([getattr(self, name) for name in PARAMETER_NAMES])


def delayed(u: np.ndarray, delay_samples: float) -> np.ndarray:
    """``u`` delayed by a fractional number of samples (linear between; u[0] before the start)."""
    whole = int(math.floor(delay_samples))
    frac = delay_samples - whole
    padded = np.concatenate([np.full(whole + 1, u[0]), u])
    n = u.size
    start = 1  # padded[start + k] == u[k - whole]
    now = padded[start:start + n]
    before = padded[start - 1:start - 1 + n]
    return (1.0 - frac) * now + frac * before


def _lag_filter(dt_s: float, lag_s: float, lag_product_s2: float) -> tuple[np.ndarray, np.ndarray]:
    numd, dend, _ = signal.cont2discrete(([1.0], [lag_product_s2, lag_s, 1.0]), dt_s, method='zoh')
    return np.atleast_1d(np.squeeze(numd)), np.atleast_1d(np.squeeze(dend))


@lru_cache(maxsize=16)
def _sensor_sos(order: int, cutoff_hz: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    # A fit simulates the record thousands of times on one grid: design the filter once.
    # (scipy's sosfilt wants writable arrays; nothing here writes them.)
    sos = signal.butter(order, cutoff_hz, btype='lowpass', fs=1.0 / dt_s, output='sos')
    return sos, signal.sosfilt_zi(sos)


def step_mean(samples: np.ndarray) -> np.ndarray:
    """Each step's mean of a signal moving linearly between its samples (the last held)."""
    following = np.concatenate([samples[1:], samples[-1:]])
    return 0.5 * (samples + following)


def _steady_filter(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """lfilter started in the steady state of x[0] (a record that begins at rest)."""
    zi = signal.lfilter_zi(b, a) * x[0]
    return signal.lfilter(b, a, x, zi=zi)[0]


def simulate_channel(params: ChannelModelParameters, command_pa: np.ndarray,
                     grid: ModelGrid, *, max_iterations: int = 60) -> np.ndarray:
    """Predicted measurement (m) for the command sequence on ``grid`` (model: module docstring)."""
    u = np.asarray(command_pa, dtype=float)
    u_eff = np.where(u >= 0.0, u, params.vacuum_gain * u)
    u_d = delayed(u_eff, params.dead_time_s / grid.dt_s)
    b_lag, a_lag = _lag_filter(grid.dt_s, params.lag_s, params.lag_product_s2)
    pressure = _steady_filter(b_lag, a_lag, u_d)
    gain_m_per_pa = params.gain_mm_per_kpa * 1e-6
    # Exact ZOH of the linear part, forcing F -> d:
    #   d = F (tau s + 1) / ((T s + 1)(tau s + 1) + rho tau s)
    # with the stiffening term moved into F; the whole-record map is a contraction while
    # beta (d/D)^2 < 1.
    tau, rho, big_t = (params.viscoelastic_time_constant_s, params.viscoelastic_ratio,
                       params.time_constant_s)
    if rho > 0.0:
        numd, dend, _ = signal.cont2discrete(
            ([tau, 1.0], [big_t * tau, big_t + tau + rho * tau, 1.0]), grid.dt_s, method='zoh')
        b_mech, a_mech = np.atleast_1d(np.squeeze(numd)), np.atleast_1d(np.squeeze(dend))
    else:
        keep = math.exp(-grid.dt_s / big_t)
        b_mech = np.array([0.0, 1.0 - keep])
        a_mech = np.array([1.0, -keep])
    # The bellows sees the pressure as it moves during the step, not held at its value at the
    # step's start: its mean over the step (the two ends' average). Held, the cascade of the
    # two discretized stages would lag the continuous one by half a step, and the fit would
    # hand the dead time that half step less.
    drive = gain_m_per_pa * step_mean(pressure)
    # the filter's unit steady state, scaled by each pass's first sample (one pass per iteration)
    unit_zi = signal.lfilter_zi(b_mech, a_mech)
    d = signal.lfilter(b_mech, a_mech, drive, zi=unit_zi * drive[0])[0]
    if params.stiffening > 0.0:
        scale = params.stiffening / (3.0 * grid.span_m ** 2)
        for _ in range(max_iterations):
            extra = scale * np.maximum(d, 0.0) ** 3
            forcing = drive - extra
            updated = signal.lfilter(b_mech, a_mech, forcing, zi=unit_zi * forcing[0])[0]
            change = float(np.max(np.abs(updated - d)))
            d = updated
            if change < 1e-10:
                break
    position = grid.neutral_m + params.offset_mm * 1e-3 + d
    if grid.sensor.cutoff_hz > 0.0:
        sos, unit_zi = _sensor_sos(grid.sensor.order, float(grid.sensor.cutoff_hz),
                                   float(grid.dt_s))
        position = signal.sosfilt(sos, position, zi=unit_zi * position[0])[0]
    return position
