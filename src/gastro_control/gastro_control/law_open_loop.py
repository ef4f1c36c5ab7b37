"""``open_loop``: the model's feedforward alone (not in the paper; a baseline, both profiles).

Pure module (no rclpy); one law, written once (see :class:`gastro_control.laws.SteppedLaw`).
The measurement only gates validity.
"""

from __future__ import annotations

import numpy as np

from gastro_control.laws import SteppedLaw

__all__ = ['OpenLoopLaw']


class OpenLoopLaw(SteppedLaw):
    """Model feedforward from the reference alone (the measurement only gates validity)."""

    name = 'open_loop'

    @staticmethod
    def step(i: int, t_s: float, gain_e: float, gain_rate: float, params: np.ndarray,
             state: np.ndarray, error_mm: float, rate_mm_s: float, position_mm: float,
             velocity_mm_s: float, ref_mm: float, ref_velocity_mm_s: float,
             ref_acceleration_mm_s2: float, mass: float, k_t: float, c_t: float,
             input_gain: float, feedforward: bool) -> float:
        return mass * ref_acceleration_mm_s2 + c_t * ref_velocity_mm_s + k_t * ref_mm
