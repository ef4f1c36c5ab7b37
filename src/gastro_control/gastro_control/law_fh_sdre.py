"""``fh_sdre``: the finite-horizon SDRE (Eqs. 4-6), P by the stable STM method, re-armed horizon.

Pure module (no rclpy); one law, written once (see :class:`gastro_control.laws.SteppedLaw`).
``paper`` u = -R^-1 (b B)^T P(tau) [e, e_dot] (Eq. 5 on the tracking error); ``engineered``
adds the nominal feedforward u_ff = m r_ref'' + c_t r_ref' + k_t r_ref (in N). P(tau) by
:class:`gastro_control.riccati.FiniteHorizonRiccati` with the time to go tau of the current
horizon; the radial rows of A(x), B(x) do not depend on x, so the gain is the radial 2x2
block's. Once per tick :meth:`FhSdreLaw.prepare` advances the horizon clock and writes K(tau)
(compiled, by :meth:`FiniteHorizonRiccati.gain_row`'s scalar formula) when the channels share
one model; otherwise :meth:`FhSdreLaw.fill_table` computes K(tau) per model in Python first.
"""

from __future__ import annotations

import math

import numpy as np

from gastro_control.config import ControllerConfig
from gastro_control.laws import NominalPlant, SteppedLaw, Tunable
from gastro_control.riccati import FiniteHorizonRiccati, solution_2x2_entries

__all__ = ['BAD_TIME_TO_GO', 'FhSdreLaw']

#: prepare's status for a time to go that is not finite and >= 0
BAD_TIME_TO_GO = 2
#: what prepare calls (its compiled copy calls the compiled one)
_riccati_entries = solution_2x2_entries


class FhSdreLaw(SteppedLaw):
    """Finite-horizon SDRE (Eqs. 4-6), P by the stable STM method, re-armed horizon."""

    name = 'fh_sdre'
    #: Q = S = q I (R = I) and the error-rate filter
    TUNABLE = (Tunable('q_weight', decades=2.0, tied=('s_weight',)),
               Tunable('velocity_filter_s', decades=2.0, low=0.05, high=5.0))
    kernel_calls = {'_riccati_entries': solution_2x2_entries}

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        super().__init__(plant, config)
        self._horizon_s = config.sdre_horizon_s
        self._rearm_s = config.sdre_rearm_s
        solvers: dict[bytes, FiniteHorizonRiccati] = {}
        index_of_key: dict[bytes, int] = {}
        solver_index = []
        for block, gain in zip(plant.blocks, plant.input_gain):
            # the radial rows of Eq. 1 with u in its unit: b B
            b = block.b * gain
            key = block.a.tobytes() + b.tobytes()
            if key not in solvers:
                solvers[key] = FiniteHorizonRiccati(
                    block.a, b, config.q_weight * np.eye(2), config.r_weight * np.eye(1),
                    config.s_weight * np.eye(2))
                index_of_key[key] = len(index_of_key)
            solver_index.append(index_of_key[key])
        self._solvers = tuple(solvers.values())
        #: which solver each channel uses: one gather per tick, not a loop over channels (an
        #: ensemble's wide rig has members x channels of them)
        self._solver_index = np.array(solver_index, dtype=np.intp)
        #: the horizon clock as prepare reads and advances it: [armed (0/1), end (s)]
        self.kernel_clock = np.zeros(2)
        #: K(tau) per solver after the last update (columns e, e_dot), see kernel_table
        self._gain_table = np.zeros((len(self._solvers), 2))
        terms = self._solvers[0]._scalar_terms
        row = self._solvers[0]._r_inv_bt_row
        #: what prepare needs to compute K(tau) itself (FiniteHorizonRiccati.gain_row's scalar
        #: formula): [1, horizon, re-arm, R^-1 B^T row (2), the solver's 22 scalar terms], or
        #: [0, ...] when it cannot (several solvers, or no scalar form): fill_table then fills
        #: the table before the tick
        self.kernel_vector = np.zeros(5 + 22)
        self.kernel_vector[1:3] = self._horizon_s, self._rearm_s
        #: whether prepare computes K(tau) itself (else fill_table does, in Python)
        self.kernel_prepares = (len(self._solvers) == 1 and terms is not None
                                and row is not None)
        if self.kernel_prepares:
            self.kernel_vector[0] = 1.0
            self.kernel_vector[3:5] = row
            self.kernel_vector[5:] = terms
        #: K(tau) per solver (rows; columns e, e_dot), written at each tick, and which row each
        #: channel uses
        self.kernel_table = self._gain_table
        self.kernel_index = self._solver_index

    @property
    def kernel_computes_gain(self) -> bool:
        """(the older name of :attr:`kernel_prepares`)"""
        return self.kernel_prepares

    @property
    def horizon_end_s(self) -> float | None:
        """When the current horizon ends (s); None before the first tick and after a reset."""
        return float(self.kernel_clock[1]) if self.kernel_clock[0] else None

    @horizon_end_s.setter
    def horizon_end_s(self, value: float | None) -> None:
        if value is None:
            self.kernel_clock[:] = 0.0
        else:
            self.kernel_clock[:] = 1.0, value

    @property
    def last_gain(self) -> np.ndarray:
        """K(tau) per channel after the last update, u = -K [e, e_dot] (u_unit per mm, mm/s)."""
        return self._gain_table[self._solver_index]

    def reset(self) -> None:
        self.horizon_end_s = None

    def time_to_go(self, t_s: float) -> float:
        """Time left in the current horizon at ``t_s``, re-arming it when it runs short."""
        if self.horizon_end_s is None or self.horizon_end_s - t_s < self._rearm_s:
            self.horizon_end_s = t_s + self._horizon_s
        return self.horizon_end_s - t_s

    def fill_table(self, t_s: float) -> None:
        """Advance the horizon to ``t_s`` and write K(tau) into :attr:`kernel_table`."""
        tau = self.time_to_go(t_s)
        if len(self._solvers) == 1 and (row := self._solvers[0].gain_row(tau)) is not None:
            self._gain_table[0] = row                 # (the rig's channels share one model)
        else:
            self._gain_table[:] = [solver.gain(tau)[0] for solver in self._solvers]

    def fill_gain_table(self, t_s: float) -> np.ndarray:
        """:meth:`fill_table`, returning the table."""
        self.fill_table(t_s)
        return self._gain_table

    @staticmethod
    def prepare(t_s: float, vector: np.ndarray, clock: np.ndarray, gains: np.ndarray) -> int:
        """:meth:`fill_table` for one model, compiled: :meth:`time_to_go` on ``clock`` and
        K(tau) by :meth:`FiniteHorizonRiccati.gain_row`'s formula into ``gains[0]``; nothing
        when ``vector[0]`` is 0 (fill_table did it). :data:`BAD_TIME_TO_GO` (and nothing
        changed) for a time to go that is not finite and >= 0."""
        if vector[0] == 0.0:
            return 0
        horizon_s, rearm_s = vector[1], vector[2]
        armed, end = clock[0] != 0.0, clock[1]
        if not armed or end - t_s < rearm_s:
            end = t_s + horizon_s
        tau = end - t_s
        if tau < 0.0 or not math.isfinite(tau):
            return BAD_TIME_TO_GO
        r0, r1 = vector[3], vector[4]
        p00, p01, p11 = _riccati_entries(
            tau, vector[5], vector[6], vector[7], vector[8], vector[9], vector[10], vector[11],
            vector[12], vector[13], vector[14], vector[15], vector[16], vector[18], vector[19],
            vector[20], vector[22], vector[23], vector[24], vector[26])
        clock[0] = 1.0
        clock[1] = end
        gains[0, 0] = r0 * p00 + r1 * p01
        gains[0, 1] = r0 * p01 + r1 * p11
        return 0

    @staticmethod
    def step(i: int, t_s: float, gain_e: float, gain_rate: float, params: np.ndarray,
             state: np.ndarray, error_mm: float, rate_mm_s: float, position_mm: float,
             velocity_mm_s: float, ref_mm: float, ref_velocity_mm_s: float,
             ref_acceleration_mm_s2: float, mass: float, k_t: float, c_t: float,
             input_gain: float, feedforward: bool) -> float:
        feedback_n = (gain_e * error_mm + gain_rate * rate_mm_s) * input_gain
        if feedforward:
            return (mass * ref_acceleration_mm_s2 + c_t * ref_velocity_mm_s
                    + k_t * ref_mm) - feedback_n
        return -feedback_n
