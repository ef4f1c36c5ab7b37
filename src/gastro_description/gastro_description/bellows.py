"""The bellows' static force balance: what a held pressure does to a RiSPA (pure, no rclpy).

One model, used twice: the rig loader derives from it the largest pressure limit that cannot push
a bellows past the interlock by itself (for a bellows softer than nominal by the rig's stated
margin), and the actuation's motion check derives from it how far a held pressure must at least
move a bellows (one stiffer than nominal by that margin).

With d the displacement from neutral (m), D = max_m - neutral_m the course above neutral, the
equilibrium under a chamber gauge pressure P (Pa) is

    A (1 - area_slope d / D) P = k (d + stiffening d+^3 / (3 D^2))

Table 3's linear spring k_t, stiffened toward full extension (the spring rate rises by the
fraction ``stiffening`` at d = D) and an effective area that shrinks as the bellows extends (by
``area_slope`` at d = D): the form the simulator's truth plant uses. Vacuum (P < 0) retracts the
bellows below neutral, where the spring is linear and the area grows. The course's stops bound the
result. Everything is vectorised: arrays of any shape broadcast together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ['NEWTON_STEPS', 'BellowsStatics']

#: Newton steps on the cubic (monotone and convex above the root: converges from the linear
#: solution to machine precision in fewer steps than this for every physical input)
NEWTON_STEPS = 12


@dataclass(frozen=True)
class BellowsStatics:
    """The static model of one bellows type on one course, SI units."""

    stiffness_n_per_m: float
    stiffening: float
    area_slope: float
    min_m: float
    neutral_m: float
    max_m: float

    @property
    def span_m(self) -> float:
        """D: the course from neutral to the most pressure."""
        return self.max_m - self.neutral_m

    def displacement_from_neutral_m(self, pressure_pa, area_m2, *,
                                    stiffness_scale=1.0) -> np.ndarray:
        """Static d (m from neutral) under ``pressure_pa`` for a spring ``stiffness_scale`` x k.

        Bounded by the course's stops (min_m - neutral_m .. max_m - neutral_m).
        """
        pressure = np.asarray(pressure_pa, dtype=float)
        area = np.asarray(area_m2, dtype=float)
        k = self.stiffness_n_per_m * np.asarray(stiffness_scale, dtype=float)
        span = self.span_m
        pressure, area, k = np.broadcast_arrays(pressure, area, k)
        # Linear part solved exactly; with P < 0 that is the answer (no stiffening below neutral).
        d = area * pressure / (k + area * self.area_slope * pressure / span)
        above = pressure > 0.0
        if np.any(above):
            cubic = k * self.stiffening / (3.0 * span * span)
            linear = k + area * self.area_slope * pressure / span
            for _ in range(NEWTON_STEPS):
                # d * d * d, not d ** 3: numpy's SIMD power rounds differently from a scalar
                # one; products round the same everywhere (the motion check's compiled kernel)
                residual = linear * d + cubic * (d * d * d) - area * pressure
                slope = linear + 3.0 * cubic * d * d
                d = np.where(above, d - residual / slope, d)
        return np.clip(d, self.min_m - self.neutral_m, self.max_m - self.neutral_m)

    def pressure_for_displacement_pa(self, displacement_from_neutral_m, area_m2, *,
                                     stiffness_scale=1.0) -> np.ndarray:
        """The held pressure whose equilibrium is ``d`` (m from neutral, within the course)."""
        d = np.asarray(displacement_from_neutral_m, dtype=float)
        k = self.stiffness_n_per_m * np.asarray(stiffness_scale, dtype=float)
        span = self.span_m
        d_plus = np.maximum(d, 0.0)
        spring = k * (d + self.stiffening * d_plus ** 3 / (3.0 * span * span))
        return spring / (np.asarray(area_m2, dtype=float) * (1.0 - self.area_slope * d / span))
