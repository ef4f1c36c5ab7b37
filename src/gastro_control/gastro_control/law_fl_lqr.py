"""``fl_lqr``: feedback linearization (Eq. 7) with LQR (Eqs. 9-11) on the double integrator.

Pure module (no rclpy); one law, written once (see :class:`gastro_control.laws.SteppedLaw`).
v = -k [e, e_dot], k the LQR gain of the double integrator (Eq. 9) from Eq. 11
(``solve_continuous_are``) with R on v (``fl_weighting == 'acceleration'``, Eq. 10) or on the
force M v / b (``'force'``). ``paper``: u b = M v + K q + C q_dot (Eq. 7, with the sign of v
that Eq. 8 needs, q the measured position, q_dot its estimate); ``engineered``: u b =
M (r_ref'' + v) + K q + C q_dot in tracking form (the model's feedforward plus the error part).
FL cancels forces, so its command does not depend on u_unit except through R.
"""

from __future__ import annotations

import numpy as np

from gastro_control.config import ControllerConfig
from gastro_control.laws import NominalPlant, SteppedLaw, Tunable
from gastro_control.riccati import lqr_gain

__all__ = ['FeedbackLinearizationLaw']


class FeedbackLinearizationLaw(SteppedLaw):
    """Feedback linearization (Eq. 7) with LQR (Eqs. 9-11) on the double integrator."""

    name = 'fl_lqr'
    #: Q = q I (S tied, as FH-SDRE's; R = I) and the error-rate filter
    TUNABLE = (Tunable('q_weight', decades=2.0, tied=('s_weight',)),
               Tunable('velocity_filter_s', decades=2.0, low=0.05, high=5.0))

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        super().__init__(plant, config)
        double_integrator = np.array([[0.0, 1.0], [0.0, 0.0]])
        gains: dict[float, np.ndarray] = {}
        per_channel = []
        for mass, input_gain in zip(plant.mass, plant.input_gain):
            weight = config.r_weight
            if config.fl_weighting == 'force':
                # R on the outer loop's u = M v / b: R_v = (M / b)^T R (M / b)
                weight *= (mass / input_gain) ** 2
            if weight not in gains:
                gain, _ = lqr_gain(double_integrator, np.array([[0.0], [1.0]]),
                                   config.q_weight * np.eye(2), weight * np.eye(1))
                gains[weight] = gain[0]
            per_channel.append(gains[weight])
        #: v = -gain [e, e_dot] per channel (1/s^2, 1/s)
        self.gain = np.array(per_channel)
        #: the gain table (one row per channel) and row index
        self.kernel_table = np.ascontiguousarray(self.gain, dtype=float)
        self.kernel_index = np.arange(len(per_channel), dtype=np.intp)

    @property
    def lqr_gain(self) -> np.ndarray:
        """The one LQR gain every channel uses (the rig has one RiSPA mass and area)."""
        if not np.all(self.gain == self.gain[0]):
            raise ValueError('the channels have different LQR gains; use .gain per channel')
        return self.gain[0]

    @staticmethod
    def step(i: int, t_s: float, gain_e: float, gain_rate: float, params: np.ndarray,
             state: np.ndarray, error_mm: float, rate_mm_s: float, position_mm: float,
             velocity_mm_s: float, ref_mm: float, ref_velocity_mm_s: float,
             ref_acceleration_mm_s2: float, mass: float, k_t: float, c_t: float,
             input_gain: float, feedforward: bool) -> float:
        outer = -(gain_e * error_mm + gain_rate * rate_mm_s)
        if feedforward:
            # M (r_ref'' + v) + K q + C q_dot, with q = r_ref + e: feedforward plus error part
            feedforward_n = (mass * ref_acceleration_mm_s2 + c_t * ref_velocity_mm_s
                             + k_t * ref_mm)
            return feedforward_n + mass * outer + k_t * error_mm + c_t * rate_mm_s
        # Eq. 7 as printed but for the sign of v (Eq. 8 needs q'' = +v): M v + K q + C q_dot
        return mass * outer + k_t * position_mm + c_t * velocity_mm_s
