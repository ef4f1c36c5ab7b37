"""``pid``: PD plus an integral of the error, u = -kp e - kd e_dot - ki integral(e dt).

Pure module (no rclpy): the worked example of ``docs/adding-a-law.md``, the whole law in one
file (and one line of :mod:`gastro_control.registry`). kp and kd are the PD's
(``kp_n_per_mm``, ``kd_ns_per_mm``); ki is this law's own parameter (:data:`PARAMETERS`). The
integral is per channel, from the tick times: each tick adds e (t - t_previous); a channel's
first tick after a reset (or a switch to this law) adds nothing. No anti-windup: the allocator
clamps the command, not the integral (the example stays one page; a law for the rig would
bound it).
"""

from __future__ import annotations

import math

import numpy as np

from gastro_control.config import ControllerConfig, LawParameter
from gastro_control.laws import NominalPlant, SteppedLaw, Tunable

__all__ = ['PARAMETERS', 'PidLaw']

#: this law's own parameter (the node declares it; ``ControllerConfig.with_changes`` takes it)
PARAMETERS = (LawParameter('ki_n_per_mm_s', 1.0, 'PID integral gain (u_unit per mm.s)',
                           low=0.0),)


class PidLaw(SteppedLaw):
    """u = -kp e - kd e_dot - ki integral(e dt) (in u_unit)."""

    name = 'pid'
    TUNABLE = (Tunable('kp_n_per_mm'), Tunable('kd_ns_per_mm'),
               Tunable('ki_n_per_mm_s'))
    PARAMETERS = PARAMETERS

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        super().__init__(plant, config)
        channels = len(plant.blocks)
        self.kernel_table = np.array([[float(config.kp_n_per_mm), float(config.kd_ns_per_mm)]])
        #: ki per channel
        self.kernel_params = np.full((1, channels), config.law_parameter('ki_n_per_mm_s'))
        #: per channel: the integral of e (mm.s), the last tick's time (s; NaN: none yet)
        self.kernel_state = self.initial_state()

    def initial_state(self) -> np.ndarray:
        state = np.zeros((2, self.kernel_index.shape[0]))
        state[1] = math.nan
        return state

    @staticmethod
    def step(i: int, t_s: float, gain_e: float, gain_rate: float, params: np.ndarray,
             state: np.ndarray, error_mm: float, rate_mm_s: float, position_mm: float,
             velocity_mm_s: float, ref_mm: float, ref_velocity_mm_s: float,
             ref_acceleration_mm_s2: float, mass: float, k_t: float, c_t: float,
             input_gain: float, feedforward: bool) -> float:
        last_s = state[1, i]
        if math.isfinite(last_s) and t_s > last_s:
            state[0, i] = state[0, i] + error_mm * (t_s - last_s)
        state[1, i] = t_s
        return -(gain_e * error_mm + gain_rate * rate_mm_s + params[0, i] * state[0, i]) \
            * input_gain
