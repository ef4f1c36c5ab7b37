"""Admittance around any law: the reference yields to the contact force (pure, no rclpy).

Per channel, a virtual mass-damper-spring driven by the contact force beyond a threshold moves
the reference outward by ``e``:

    M e'' + B e' + K e = max(F - F_threshold, 0),      0 <= e <= max_yield_m

and the law then tracks ``r - e`` (with ``r' - e'`` and ``r'' - e''`` as its feedforward). Below
the threshold the excess is 0 and ``e`` relaxes back to 0 through K and B; the excess grows from
0 when contact starts, so ``e`` starts with zero value and zero rate: entry and exit are
bumpless. A missing force (NaN, a stale estimate) counts as no excess. The steady yield is
``(F - F_threshold) / K``: K is how hard the ring may press past the threshold per metre it gives.

Each step is the exact solution of the linear system over ``dt`` with the excess held (a 2x2
matrix exponential, cached per step length), so the virtual dynamics do not depend on the tick
rate, and a late tick integrates its real length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from gastro_description.signals import ReferenceSample

__all__ = ['AdmittanceParameters', 'AdmittanceShaper']


@dataclass(frozen=True)
class AdmittanceParameters:
    """The virtual dynamics (SI) and the force above which the reference yields."""

    force_threshold_n: float = 0.5
    stiffness_n_per_m: float = 1000.0        # 1 mm of yield per newton past the threshold
    damping_ns_per_m: float = 200.0
    mass_kg: float = 10.0                    # with the two above: critically damped, 10 rad/s
    max_yield_m: float = 0.004               # never more than the paper's wave amplitude

    def __post_init__(self) -> None:
        for name in ('stiffness_n_per_m', 'damping_ns_per_m', 'mass_kg'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'admittance {name} must be finite and > 0, got {value!r}')
        for name in ('force_threshold_n', 'max_yield_m'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'admittance {name} must be finite and >= 0, got {value!r}')


class AdmittanceShaper:
    """Every channel's yield, fed the reference and the contact force once per tick."""

    def __init__(self, channels: int, parameters: AdmittanceParameters = AdmittanceParameters()
                 ) -> None:
        self.parameters = parameters
        self._channels = int(channels)
        p = parameters
        self._system = np.array([[0.0, 1.0],
                                 [-p.stiffness_n_per_m / p.mass_kg,
                                  -p.damping_ns_per_m / p.mass_kg]])
        self._cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.reset()

    def reset(self) -> None:
        self.yield_m = np.zeros(self._channels)
        self.yield_rate_m_s = np.zeros(self._channels)
        self.yield_acceleration_m_s2 = np.zeros(self._channels)

    def _discrete(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        key = round(dt_s, 7)
        found = self._cache.get(key)
        if found is None:
            # [[A, b], [0, 0]] exponentiated: the state map and the held input's response
            block = np.zeros((3, 3))
            block[:2, :2] = self._system
            block[1, 2] = 1.0 / self.parameters.mass_kg
            expm = scipy.linalg.expm(block * key)
            found = (expm[:2, :2], expm[:2, 2])
            if len(self._cache) < 256:
                self._cache[key] = found
        return found

    def update(self, t_s: float, dt_s: float, reference: ReferenceSample,
               contact_force_n: np.ndarray) -> ReferenceSample:
        """The reference the law should track now (``t_s`` is for the caller's bookkeeping:
        the shaper's state is advanced by ``dt_s`` alone)."""
        if not (math.isfinite(dt_s) and dt_s >= 0.0):
            raise ValueError(f'dt must be finite and >= 0, got {dt_s!r}')
        force = np.asarray(contact_force_n, dtype=float)
        if force.shape != (self._channels,):
            raise ValueError(f'expected {self._channels} contact forces, got {force.shape}')
        p = self.parameters
        excess = np.where(np.isfinite(force), np.maximum(force - p.force_threshold_n, 0.0), 0.0)
        if dt_s > 0.0:
            state_map, input_map = self._discrete(dt_s)
            state = np.vstack([self.yield_m, self.yield_rate_m_s])
            state = state_map @ state + np.outer(input_map, excess)
            position, rate = state
            # the yield stays between none and max_yield_m: stopped at either end
            at_end = (position <= 0.0) | (position >= p.max_yield_m)
            self.yield_m = np.clip(position, 0.0, p.max_yield_m)
            self.yield_rate_m_s = np.where(at_end, 0.0, rate)
        self.yield_acceleration_m_s2 = np.where(
            (self.yield_m <= 0.0) & (excess <= 0.0), 0.0,
            (excess - p.damping_ns_per_m * self.yield_rate_m_s
             - p.stiffness_n_per_m * self.yield_m) / p.mass_kg)
        return ReferenceSample(
            t_s=reference.t_s,
            position_m=np.asarray(reference.position_m) - self.yield_m,
            velocity_m_s=np.asarray(reference.velocity_m_s) - self.yield_rate_m_s,
            acceleration_m_s2=np.asarray(reference.acceleration_m_s2)
            - self.yield_acceleration_m_s2)
