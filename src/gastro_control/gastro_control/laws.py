"""What every control law shares: ``force_n = law.update(t_s, dt_s, state, reference)``.

Pure module (no rclpy). In ros2_control's sense each law is a controller's ``update(time,
period)``: it reads the state (:class:`TrackingState`: the tracking error and its rate, the
measured position and its estimated velocity) and the reference (:class:`ReferenceState`), and
writes one command, the force per bellows (N) of every channel. A law owns no estimator, no
allocator and no switching: :class:`gastro_control.controllers.Controller` composes those once
around the laws (one estimator, one allocator, bumpless transfer).

Each law is one module, listed by one line of :mod:`gastro_control.registry`: a
:class:`SteppedLaw` whose per-channel ``step`` is its arithmetic, written once; the
controller's compiled tick runs it compiled, :meth:`SteppedLaw.update` runs the same function
in Python (``docs/adding-a-law.md``). The laws: ``fh_sdre`` (Eqs. 4-6,
:mod:`gastro_control.law_fh_sdre`), ``fl_lqr`` (Eqs. 7-11, :mod:`gastro_control.law_fl_lqr`),
``pd`` (:mod:`gastro_control.law_pd`), ``open_loop`` (the feedforward alone, a baseline,
:mod:`gastro_control.law_open_loop`).

Units: the controllers' mm, N, s (see :mod:`gastro_control.model`), positions from the 6 mm
neutral where the spring rests. The law's input u is in ``config.u_unit``: one unit of u is
``b`` newtons on the bellows, b = 1 (``newton``) or b = A * 1e3 (``kilopascal``: 1 kPa of chamber
pressure on the channel's effective area A in m^2). The model-based laws design with the input
matrix b B (the radial rows of Eq. 1 with that input), so R weighs u in its unit; the command
handed back is always the force b u. Profiles (``config.profile``): ``engineered`` (tracking
form with the model's feedforward) or ``paper`` (the laws as printed); e = y - r_ref,
e_dot = y_dot - r_ref_dot.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from gastro_control.config import ControllerConfig
from gastro_control.model import ChannelModel, RadialBlock, build_channel_models
from gastro_control.registry import LAWS, law_class
from gastro_description.rig import AdmittanceSettings, Rig

__all__ = [
    'Law',
    'NominalPlant',
    'ReferenceState',
    'SteppedLaw',
    'TrackingState',
    'Tunable',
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
    #: the rig file's admittance section (the admittance laws read it; None: none there)
    admittance: AdmittanceSettings | None = None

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
                   c_t=np.array([block.c_t for block in blocks]), input_gain=gain,
                   admittance=rig.admittance)

    def feedforward_n(self, reference: ReferenceState) -> np.ndarray:
        """Force that makes the nominal bellows follow the reference exactly."""
        return (self.mass * reference.acceleration_mm_s2 + self.c_t * reference.velocity_mm_s
                + self.k_t * reference.position_mm)


@dataclass(frozen=True)
class Tunable:
    """A gain ``tune`` searches for a law: ``name`` is a :class:`ControllerConfig` field or one
    of the law's own parameters; the grid is geometric, ``decades`` either side of the current
    value on the coarse pass, clipped to ``low``..``high``; ``tied``: options set to the same
    value (FH-SDRE's terminal weight S follows Q)."""

    name: str
    decades: float = 1.0
    low: float = 0.0
    high: float = float('inf')
    tied: tuple[str, ...] = ()


class SteppedLaw:
    """A law written once: its per-channel arithmetic :meth:`step`, run by both engines.

    A law module (one per law, listed in :mod:`gastro_control.registry`) defines a subclass
    with:

    * ``name`` (its registry name) and ``__init__(plant, config)``, which sets the arrays the
      step reads: ``kernel_table`` (gain rows, columns e and e_dot) and ``kernel_index`` (the
      row of each channel), ``kernel_params`` and ``kernel_state`` (the law's own parameters
      and state, rows of one value per channel; (0, channels) when it has none; the state is
      changed in place, :meth:`reset` clears it);
    * optionally ``TUNABLE``: the gains ``tune`` may search (:class:`Tunable`);
    * ``step`` (a ``staticmethod`` on plain floats, numba-compilable): the force (N) of
      channel ``i`` from its gains, parameters, state and observation (below). The controller's
      compiled tick calls it compiled, once per channel; :meth:`update` (the numpy path) calls
      the very same function in Python, so there is no second copy to keep equal;
    * optionally ``prepare`` (a ``staticmethod``, compiled before the channels' loop: what the
      law advances once per tick, FH-SDRE's horizon clock and K(tau)) with
      :meth:`fill_table` (what the numpy path does in its place), and ``kernel_calls`` (the
      functions ``prepare`` or ``step`` call, compiled for them).

    ``step(i, t_s, gain_e, gain_rate, params, state, error_mm, rate_mm_s, position_mm,
    velocity_mm_s, ref_mm, ref_velocity_mm_s, ref_acceleration_mm_s2, mass, k_t, c_t,
    input_gain, feedforward)``: ``params`` and ``state`` are the whole (rows, channels)
    arrays, the law reads and writes its column ``i``; an invalid channel's inputs are zeros and
    its force is replaced by 0 afterwards. ``prepare(t_s, vector, clock, gains)`` returns 0, or
    a nonzero status (the tick then stops and changes nothing else).
    """

    name = ''
    #: what ``tune`` searches for this law (:class:`Tunable`; none: tune refuses the law)
    TUNABLE: tuple[Tunable, ...] = ()
    #: compiled functions ``prepare`` and ``step`` call, by the global name they use
    kernel_calls: dict[str, object] = {}
    #: whether the compiled tick's ``prepare`` does all :meth:`fill_table` does (else the
    #: controller calls fill_table before the compiled tick)
    kernel_prepares = True

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        self._plant = plant
        self._feedforward = config.feedforward
        channels = len(plant.blocks)
        self.kernel_table = np.zeros((1, 2))
        self.kernel_index = np.zeros(channels, dtype=np.intp)
        self.kernel_params = np.zeros((0, channels))
        self.kernel_state = np.zeros((0, channels))
        #: what ``prepare`` reads, and the clock it advances (none by default)
        self.kernel_vector = np.zeros(1)
        self.kernel_clock = np.zeros(2)

    @staticmethod
    def prepare(t_s: float, vector: np.ndarray, clock: np.ndarray, gains: np.ndarray) -> int:
        """Nothing to advance once per tick."""
        return 0

    @staticmethod
    def step(i: int, t_s: float, gain_e: float, gain_rate: float, params: np.ndarray,
             state: np.ndarray, error_mm: float, rate_mm_s: float, position_mm: float,
             velocity_mm_s: float, ref_mm: float, ref_velocity_mm_s: float,
             ref_acceleration_mm_s2: float, mass: float, k_t: float, c_t: float,
             input_gain: float, feedforward: bool) -> float:
        raise NotImplementedError('a law defines its step')

    def fill_table(self, t_s: float) -> None:
        """What ``prepare`` does, for the numpy path (nothing by default)."""

    def reset(self) -> None:
        """Forget the law's state (a switch to it, a controller reset)."""
        self.kernel_state[:] = self.initial_state()

    def initial_state(self) -> np.ndarray:
        """The state after a reset, rows of one value per channel (none by default)."""
        return np.zeros_like(self.kernel_state)

    def update(self, t_s: float, dt_s: float, state: TrackingState,
               reference: ReferenceState) -> np.ndarray:
        """The force per channel (N): :meth:`step` channel by channel, in Python."""
        self.fill_table(float(t_s))
        plant, table, index = self._plant, self.kernel_table, self.kernel_index
        params, law_state = self.kernel_params, self.kernel_state
        step = type(self).step
        t = float(t_s)
        force = np.empty(len(plant.blocks))
        for i in range(force.shape[0]):
            row = index[i]
            force[i] = step(i, t, table[row, 0], table[row, 1], params, law_state,
                            state.error_mm[i], state.error_rate_mm_s[i], state.position_mm[i],
                            state.velocity_mm_s[i], reference.position_mm[i],
                            reference.velocity_mm_s[i], reference.acceleration_mm_s2[i],
                            plant.mass[i], plant.k_t[i], plant.c_t[i], plant.input_gain[i],
                            self._feedforward)
        return force

    def kernel_gains(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The gains on e and e_dot per channel at ``t_s`` (after :meth:`fill_table`)."""
        self.fill_table(float(t_s))
        per_channel = self.kernel_table[self.kernel_index]
        return np.ascontiguousarray(per_channel[:, 0]), np.ascontiguousarray(per_channel[:, 1])


def build_laws(plant: NominalPlant, config: ControllerConfig) -> dict[str, Law]:
    """Every law of the registry (:data:`gastro_control.registry.LAWS`) for ``plant`` with
    ``config``'s gains and profile."""
    return {name: law_class(name)(plant, config) for name in LAWS}
