"""The control laws as pure strategies: ``force_n = law.update(t_s, dt_s, state, reference)``.

Pure module (no rclpy). In ros2_control's sense each law is a controller's ``update(time,
period)``: it reads the state (:class:`TrackingState`: the tracking error and its rate, the
measured position and its estimated velocity) and the reference (:class:`ReferenceState`), and
writes one command, the force per bellows (N) of every channel. A law owns no estimator, no
allocator and no switching: :class:`gastro_control.controllers.Controller` composes those once
around the laws (one estimator, one allocator, bumpless transfer).

Units: the controllers' mm, N, s (see :mod:`gastro_control.model`), positions from the 6 mm
neutral where the spring rests. The law's input u is in ``config.u_unit``: one unit of u is
``b`` newtons on the bellows, b = 1 (``newton``) or b = A * 1e3 (``kilopascal``: 1 kPa of chamber
pressure on the channel's effective area A in m^2). The model-based laws design with the input
matrix b B (the radial rows of Eq. 1 with that input), so R weighs u in its unit; the command
handed back is always the force b u.

Profiles (``config.profile``), e = y - r_ref, e_dot = y_dot - r_ref_dot; every law returns
the force b u:

* ``fh_sdre`` (Eqs. 4-6): ``paper`` u = -R^-1 (b B)^T P(tau) [e, e_dot] (Eq. 5 on the tracking
  error); ``engineered`` adds the nominal feedforward u_ff = m r_ref'' + c_t r_ref' + k_t r_ref
  (in N), which makes the nominal model follow the reference exactly. P(tau) by the stable
  state-transition-matrix form (:class:`gastro_control.riccati.FiniteHorizonRiccati`) with the
  time to go tau of the current horizon. The radial rows of A(x), B(x) do not depend on x
  (:mod:`gastro_control.model`), so the gain is the radial 2x2 block's.
* ``fl_lqr`` (Eqs. 7-11): v = -k [e, e_dot], k the LQR gain of the double integrator (Eq. 9)
  from Eq. 11 (``solve_continuous_are``) with R on v (``fl_weighting == 'acceleration'``, Eq. 10)
  or on the force M v / b (``'force'``). ``paper``: u b = M v + K q + C q_dot (Eq. 7, with the sign
  of v that Eq. 8 needs, q the measured position, q_dot its estimate); ``engineered``:
  u b = M (r_ref'' + v) + K q + C q_dot in tracking form (the model's feedforward plus the error
  part). FL cancels forces, so its command does not depend on u_unit except through R.
* ``pd``: u = -kp e - kd e_dot, model free, the same in both profiles.
* ``open_loop``: the feedforward alone (not in the paper; a baseline, the same in both profiles).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from gastro_control.config import ControllerConfig
from gastro_control.model import ChannelModel, RadialBlock, build_channel_models
from gastro_control.registry import LAWS, law_class
from gastro_control.riccati import FiniteHorizonRiccati, lqr_gain
from gastro_description.rig import Rig

__all__ = [
    'FeedbackLinearizationLaw',
    'FhSdreLaw',
    'Law',
    'NominalPlant',
    'OpenLoopLaw',
    'PdLaw',
    'ReferenceState',
    'TrackingState',
    'build_laws',
]

#: N per kPa on 1 m^2
_N_PER_KPA_M2 = 1e3


@dataclass(frozen=True)
class TrackingState:
    """What a law reads of the plant, per channel (mm, mm/s from the 6 mm neutral)."""

    error_mm: np.ndarray
    error_rate_mm_s: np.ndarray
    position_mm: np.ndarray
    velocity_mm_s: np.ndarray


@dataclass(frozen=True)
class ReferenceState:
    """The reference per channel (mm from neutral, mm/s, mm/s^2)."""

    position_mm: np.ndarray
    velocity_mm_s: np.ndarray
    acceleration_mm_s2: np.ndarray


class Law(Protocol):
    """A control law: force per bellows (N) from the state and the reference."""

    name: str

    def update(self, t_s: float, dt_s: float, state: TrackingState,
               reference: ReferenceState) -> np.ndarray: ...

    def reset(self) -> None: ...


@dataclass(frozen=True)
class NominalPlant:
    """The radial model the laws design with, per channel, and the unit of their input."""

    blocks: tuple[RadialBlock, ...]
    mass: np.ndarray
    k_t: np.ndarray
    c_t: np.ndarray
    #: N on the bellows per unit of u (1 for newton, A * 1e3 for kilopascal)
    input_gain: np.ndarray

    @classmethod
    def from_rig(cls, rig: Rig, *, u_unit: str,
                 models: tuple[ChannelModel, ...] | None = None) -> NominalPlant:
        models = models if models is not None else build_channel_models(rig)
        blocks = tuple(model.radial_block() for model in models)
        if u_unit == 'newton':
            gain = np.ones(len(blocks))
        elif u_unit == 'kilopascal':
            gain = np.array([channel.effective_area_m2 * _N_PER_KPA_M2
                             for channel in rig.channels])
        else:
            raise ValueError(f'u_unit must be newton or kilopascal, got {u_unit!r}')
        return cls(blocks=blocks, mass=np.array([block.mass for block in blocks]),
                   k_t=np.array([block.k_t for block in blocks]),
                   c_t=np.array([block.c_t for block in blocks]), input_gain=gain)

    def feedforward_n(self, reference: ReferenceState) -> np.ndarray:
        """Force that makes the nominal bellows follow the reference exactly."""
        return (self.mass * reference.acceleration_mm_s2 + self.c_t * reference.velocity_mm_s
                + self.k_t * reference.position_mm)


class FhSdreLaw:
    """Finite-horizon SDRE (Eqs. 4-6), P by the stable STM method, re-armed horizon."""

    name = 'fh_sdre'

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        self._plant = plant
        self._feedforward = config.feedforward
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
        #: the horizon clock as the compiled tick reads and advances it: [armed (0/1), end (s)]
        self._horizon = np.zeros(2)
        #: K(tau) per solver after the last update (columns e, e_dot), see kernel_table
        self._gain_table = np.zeros((len(self._solvers), 2))
        terms = self._solvers[0]._scalar_terms
        row = self._solvers[0]._r_inv_bt_row
        #: what the compiled tick needs to compute K(tau) itself (FiniteHorizonRiccati.gain_row's
        #: scalar formula): [1, horizon, re-arm, R^-1 B^T row (2), the solver's 22 scalar
        #: terms], or [0, ...] when it cannot (several solvers, or no scalar form): the table
        #: is then filled here before the tick
        self.kernel_riccati = np.zeros(5 + 22)
        self.kernel_riccati[1:3] = self._horizon_s, self._rearm_s
        #: whether the compiled tick computes K(tau) itself (else fill_gain_table does)
        self.kernel_computes_gain = (len(self._solvers) == 1 and terms is not None
                                     and row is not None)
        if self.kernel_computes_gain:
            self.kernel_riccati[0] = 1.0
            self.kernel_riccati[3:5] = row
            self.kernel_riccati[5:] = terms
        #: the compiled tick's gain table: K(tau) per solver (rows; columns e, e_dot), written
        #: at each tick (by fill_gain_table, or by the compiled tick itself), and which row
        #: each channel uses
        self.kernel_table = self._gain_table
        self.kernel_index = self._solver_index

    @property
    def horizon_end_s(self) -> float | None:
        """When the current horizon ends (s); None before the first tick and after a reset."""
        return float(self._horizon[1]) if self._horizon[0] else None

    @horizon_end_s.setter
    def horizon_end_s(self, value: float | None) -> None:
        if value is None:
            self._horizon[:] = 0.0
        else:
            self._horizon[:] = 1.0, value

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

    def fill_gain_table(self, t_s: float) -> np.ndarray:
        """Advance the horizon to ``t_s`` and write K(tau) into :attr:`kernel_table`."""
        tau = self.time_to_go(t_s)
        if len(self._solvers) == 1 and (row := self._solvers[0].gain_row(tau)) is not None:
            self._gain_table[0] = row                 # (the rig's channels share one model)
        else:
            self._gain_table[:] = [solver.gain(tau)[0] for solver in self._solvers]
        return self._gain_table

    def kernel_gains(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """What :meth:`update` multiplies e and e_dot with (u_unit per mm, mm/s), per channel;
        the horizon advances as in :meth:`update`."""
        per_channel = self.fill_gain_table(t_s)[self._solver_index]
        return np.ascontiguousarray(per_channel[:, 0]), np.ascontiguousarray(per_channel[:, 1])

    def update(self, t_s: float, dt_s: float, state: TrackingState,
               reference: ReferenceState) -> np.ndarray:
        self.fill_gain_table(t_s)
        gain = self.last_gain
        feedback_n = (gain[:, 0] * state.error_mm
                      + gain[:, 1] * state.error_rate_mm_s) * self._plant.input_gain
        if self._feedforward:
            return self._plant.feedforward_n(reference) - feedback_n
        return -feedback_n


class FeedbackLinearizationLaw:
    """Feedback linearization (Eq. 7) with LQR (Eqs. 9-11) on the double integrator."""

    name = 'fl_lqr'

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        self._plant = plant
        self._feedforward = config.feedforward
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
        self._kernel_gains = (np.ascontiguousarray(self.gain[:, 0]),
                              np.ascontiguousarray(self.gain[:, 1]))
        #: the compiled tick's gain table (one row per channel) and row index
        self.kernel_table = np.ascontiguousarray(self.gain, dtype=float)
        self.kernel_index = np.arange(len(per_channel), dtype=np.intp)

    def kernel_gains(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The outer loop's gains on e and e_dot, per channel (see FhSdreLaw.kernel_gains)."""
        return self._kernel_gains

    @property
    def lqr_gain(self) -> np.ndarray:
        """The one LQR gain every channel uses (the rig has one RiSPA mass and area)."""
        if not np.all(self.gain == self.gain[0]):
            raise ValueError('the channels have different LQR gains; use .gain per channel')
        return self.gain[0]

    def reset(self) -> None:
        """No state."""

    def update(self, t_s: float, dt_s: float, state: TrackingState,
               reference: ReferenceState) -> np.ndarray:
        plant = self._plant
        outer = -(self.gain[:, 0] * state.error_mm + self.gain[:, 1] * state.error_rate_mm_s)
        if self._feedforward:
            # M (r_ref'' + v) + K q + C q_dot, with q = r_ref + e: feedforward plus error part.
            return (plant.feedforward_n(reference) + plant.mass * outer
                    + plant.k_t * state.error_mm + plant.c_t * state.error_rate_mm_s)
        # Eq. 7 as printed but for the sign of v (Eq. 8 needs q'' = +v): M v + K q + C q_dot.
        return (plant.mass * outer + plant.k_t * state.position_mm
                + plant.c_t * state.velocity_mm_s)


class PdLaw:
    """The paper's model-free PD: u = -kp e - kd e_dot (in u_unit)."""

    name = 'pd'

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        self._input_gain = plant.input_gain
        self._kp = config.kp_n_per_mm
        self._kd = config.kd_ns_per_mm
        channels = len(plant.blocks)
        self._kernel_gains = (np.full(channels, float(self._kp)),
                              np.full(channels, float(self._kd)))
        #: the compiled tick's gain table (one row for every channel) and row index
        self.kernel_table = np.array([[float(self._kp), float(self._kd)]])
        self.kernel_index = np.zeros(channels, dtype=np.intp)

    def kernel_gains(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """kp and kd per channel (see FhSdreLaw.kernel_gains)."""
        return self._kernel_gains

    def reset(self) -> None:
        """No state."""

    def update(self, t_s: float, dt_s: float, state: TrackingState,
               reference: ReferenceState) -> np.ndarray:
        return -(self._kp * state.error_mm + self._kd * state.error_rate_mm_s) * self._input_gain


class OpenLoopLaw:
    """Model feedforward from the reference alone (the measurement only gates validity)."""

    name = 'open_loop'

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        self._plant = plant
        zeros = np.zeros(len(plant.blocks))
        self._kernel_gains = (zeros, zeros)
        self.kernel_table = np.zeros((1, 2))
        self.kernel_index = np.zeros(len(plant.blocks), dtype=np.intp)

    def kernel_gains(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """No feedback (see FhSdreLaw.kernel_gains)."""
        return self._kernel_gains

    def reset(self) -> None:
        """No state."""

    def update(self, t_s: float, dt_s: float, state: TrackingState,
               reference: ReferenceState) -> np.ndarray:
        return self._plant.feedforward_n(reference)


def build_laws(plant: NominalPlant, config: ControllerConfig) -> dict[str, Law]:
    """Every law of the registry (:data:`gastro_control.registry.LAWS`) for ``plant`` with
    ``config``'s gains and profile."""
    return {name: law_class(name)(plant, config) for name in LAWS}
