"""``pd``: the paper's model-free PD, u = -kp e - kd e_dot (in u_unit), the same in both profiles.

Pure module (no rclpy); one law, written once (see :class:`gastro_control.laws.SteppedLaw`).
"""

from __future__ import annotations

import numpy as np

from gastro_control.config import ControllerConfig
from gastro_control.laws import NominalPlant, SteppedLaw, Tunable

__all__ = ['PdLaw']


class PdLaw(SteppedLaw):
    """The paper's model-free PD: u = -kp e - kd e_dot (in u_unit)."""

    name = 'pd'
    TUNABLE = (Tunable('kp_n_per_mm'), Tunable('kd_ns_per_mm'))

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        super().__init__(plant, config)
        #: one gain row (kp, kd) for every channel
        self.kernel_table = np.array([[float(config.kp_n_per_mm), float(config.kd_ns_per_mm)]])

    @staticmethod
    def step(i: int, t_s: float, gain_e: float, gain_rate: float, params: np.ndarray,
             state: np.ndarray, error_mm: float, rate_mm_s: float, position_mm: float,
             velocity_mm_s: float, ref_mm: float, ref_velocity_mm_s: float,
             ref_acceleration_mm_s2: float, mass: float, k_t: float, c_t: float,
             input_gain: float, feedforward: bool) -> float:
        return -(gain_e * error_mm + gain_rate * rate_mm_s) * input_gain
