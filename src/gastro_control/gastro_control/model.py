"""The controllers' nominal model: Eqs. 1-3 of the paper for every RiSPA of every channel.

Pure module (no rclpy).

Unit system (chosen on purpose)
-------------------------------
The controllers compute in **millimetres, newtons, seconds**; the consistent mass unit is then
N.s^2/mm (= 1000 kg), so the RiSPA's 1 g is ``1e-6``. Table 3 becomes k_t = 0.65 N/mm,
c_t = 1 N.s/mm, k_theta = 0.68 N.mm/rad, c_theta = 1.9 N.mm.s/rad, m = 1e-6 N.s^2/mm. Why:

* it is the system Table 3 is written in (N/mm, N.s/mm), and the one in which the paper's gains
  mean something: kp = 5 is 5 N/mm (a 1 mm error asks 5 N, ~63 kPa on a bellows), and the
  weights Q = 100 I, R = I trade 1 mm of error against 10 N of force. Read in metres the same
  numbers would trade a metre of error against 10 N: no control at all.
* all numbers stay within a few decades of 1 except the mass, which is what it physically is.

Everything on the wire (and in :mod:`gastro_description.signals`) stays SI; the conversions live
in :data:`MM_PER_M` and the controllers' entry points.

The stiffness trap
------------------
No choice of units removes it: the time constant m / c_t = 1 g / (1 N.s/mm) = 1 us is physical.
The radial block has poles at about -c_t/m = -1e6 1/s and -k_t/c_t = -0.65 1/s, the angular
block at about -c_theta/I_p ~ -1.8e4 1/s and -k_theta/c_theta ~ -0.36 1/s. The slow poles are
what matters at 0.05 Hz; the fast ones make the ODE stiff and the Hamiltonian's exponential
overflow (exp(1e6 * t) passes 1e308 after 0.7 ms). This module therefore offers
:func:`zoh_discretization` (exact, decaying exponentials only) to step the model, and
:mod:`gastro_control.riccati` solves the Riccati equation in a form that only exponentiates
stable matrices. ``test_model.py`` and ``test_riccati.py`` prove both against scipy's Radau.

Model
-----
Per bellows j of a channel (all bellows of all RiSPAs the channel drives; they share one
pressure, so one command): radial displacement from the 6 mm neutral r_j (the spring rests
there) and lateral angle theta_j. ``q = [r_1..r_n, theta_1..theta_n]``, ``x = [q, q_dot]``:

    x_dot = A(x) x + B(x) u,   A = [[0, I], [-M^-1 K, -M^-1 C]],   B = [[0], [M^-1 [1..1, 0..0]^T]]
    M(x) = diag(m I, I_p(r_1)..I_p(r_n)),   K = diag(k_t I, k_theta I),   C = diag(c_t I, c_theta I)
    I_p(r) = m [0.5 (R^2 + r^2) - kappa(n) ((R^3 - r^3) / (R^2 - r^2))^2]

with r in I_p the bellows' absolute displacement (neutral + deviation), R half the segment's
average diameter and kappa(n) = (2 sin(alpha) / (3 alpha))^2, alpha = pi / n: the squared
centroid distance of the annular sector, by the parallel-axis theorem (Eq. 3). The paper prints
the constant 0.38, which is kappa(5) = 0.389 (its RiSPA had five bellows, Fig. 6a); here kappa
follows each RiSPA's own bellows count.

Only M's angular block depends on the state, and the angles carry no input and no coupling:
the radial rows of A(x) and B(x) are constant. :meth:`ChannelModel.radial_block` is that
2-state system, identical for every bellows of a channel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from gastro_description.rig import Rig

__all__ = [
    'MM_PER_M',
    'ChannelModel',
    'ModelError',
    'RadialBlock',
    'RispaParameters',
    'build_channel_models',
    'inertia_coefficient',
    'polar_inertia',
    'zoh_discretization',
]

#: millimetres per metre: SI (wire) <-> controller units.
MM_PER_M = 1000.0
#: N.s^2/mm per kg.
_MASS_PER_KG = 1e-3
#: N.mm per N.m.
_NMM_PER_NM = 1e3


class ModelError(ValueError):
    """A model that cannot be built from the rig (inconsistent geometry or constants)."""


@dataclass(frozen=True)
class RispaParameters:
    """Table 3 in controller units (mm, N, s; mass in N.s^2/mm)."""

    mass: float
    k_t: float
    c_t: float
    k_theta: float
    c_theta: float

    @classmethod
    def from_rig(cls, rig: Rig) -> RispaParameters:
        constants = rig.rispa
        return cls(
            mass=constants.mass_kg * _MASS_PER_KG,
            k_t=constants.k_t_n_per_m / MM_PER_M,
            c_t=constants.c_t_ns_per_m / MM_PER_M,
            k_theta=constants.k_theta_nm_per_rad * _NMM_PER_NM,
            c_theta=constants.c_theta_nms_per_rad * _NMM_PER_NM,
        )


def inertia_coefficient(bellows: int) -> float:
    """kappa(n) = (2 sin(alpha) / (3 alpha))^2 with alpha = pi / n (Eq. 3's 0.38 for n = 5)."""
    if bellows < 2:
        raise ModelError(f'a RiSPA needs at least 2 bellows, got {bellows}')
    alpha = math.pi / bellows
    return (2.0 * math.sin(alpha) / (3.0 * alpha)) ** 2


def polar_inertia(r_mm: np.ndarray | float, *, radius_mm: float, bellows: int,
                  mass: float) -> np.ndarray:
    """I_p(r) of Eq. 3 (mass units times mm^2); r is the bellows' absolute displacement in mm."""
    r = np.asarray(r_mm, dtype=float)
    if np.any(r >= radius_mm) or np.any(r < 0.0):
        raise ModelError(f'I_p needs 0 <= r < R = {radius_mm} mm, got {r}')
    centroid = (radius_mm ** 3 - r ** 3) / (radius_mm ** 2 - r ** 2)
    return mass * (0.5 * (radius_mm ** 2 + r ** 2) - inertia_coefficient(bellows) * centroid ** 2)


@dataclass(frozen=True)
class RadialBlock:
    """One bellows' radial dynamics in error form: x = [r, r_dot] (mm, mm/s), u in N."""

    a: np.ndarray
    b: np.ndarray
    mass: float
    k_t: float
    c_t: float

    def feedforward_n(self, position_mm: np.ndarray, velocity_mm_s: np.ndarray,
                      acceleration_mm_s2: np.ndarray) -> np.ndarray:
        """Force that makes the nominal bellows follow a reference (position from neutral)."""
        return (self.mass * acceleration_mm_s2 + self.c_t * velocity_mm_s
                + self.k_t * position_mm)


@dataclass(frozen=True)
class ChannelModel:
    """The full Eq. 1-3 model of one channel: every bellows of every RiSPA it drives."""

    name: str
    rispas: tuple[int, ...]
    bellows_per_rispa: tuple[int, ...]
    radius_mm: tuple[float, ...]
    neutral_mm: float
    course_mm: tuple[float, float]
    params: RispaParameters

    @property
    def bellows(self) -> int:
        """Number of bellows the channel's one command drives."""
        return sum(self.bellows_per_rispa)

    @property
    def state_size(self) -> int:
        return 4 * self.bellows

    def _per_bellows(self) -> tuple[np.ndarray, np.ndarray]:
        counts = np.repeat(np.array(self.bellows_per_rispa), self.bellows_per_rispa)
        radii = np.repeat(np.array(self.radius_mm), self.bellows_per_rispa)
        return counts, radii

    def inertia(self, r_deviation_mm: np.ndarray) -> np.ndarray:
        """I_p of every bellows at deviations from neutral (clipped to the course)."""
        counts, radii = self._per_bellows()
        absolute = np.clip(self.neutral_mm + np.asarray(r_deviation_mm, dtype=float),
                           *self.course_mm)
        return np.array([
            polar_inertia(r, radius_mm=radius, bellows=int(n), mass=self.params.mass)
            for r, radius, n in zip(absolute, radii, counts)])

    def state_matrices(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A(x), B(x) of Eq. 1 at state x (size 4n), single shared input (N per bellows)."""
        n = self.bellows
        x = np.asarray(x, dtype=float)
        if x.shape != (4 * n,):
            raise ModelError(f'{self.name}: state must have {4 * n} entries, got {x.shape}')
        p = self.params
        inertia = self.inertia(x[:n])
        mass_diag = np.concatenate([np.full(n, p.mass), inertia])
        stiffness = np.concatenate([np.full(n, p.k_t), np.full(n, p.k_theta)])
        damping = np.concatenate([np.full(n, p.c_t), np.full(n, p.c_theta)])
        a = np.zeros((4 * n, 4 * n))
        a[:2 * n, 2 * n:] = np.eye(2 * n)
        a[2 * n:, :2 * n] = np.diag(-stiffness / mass_diag)
        a[2 * n:, 2 * n:] = np.diag(-damping / mass_diag)
        b = np.zeros((4 * n, 1))
        b[2 * n:3 * n, 0] = 1.0 / p.mass
        return a, b

    def radial_block(self) -> RadialBlock:
        """The state-independent radial subsystem every bellows of this channel shares."""
        p = self.params
        a = np.array([[0.0, 1.0], [-p.k_t / p.mass, -p.c_t / p.mass]])
        b = np.array([[0.0], [1.0 / p.mass]])
        return RadialBlock(a=a, b=b, mass=p.mass, k_t=p.k_t, c_t=p.c_t)


def build_channel_models(rig: Rig) -> tuple[ChannelModel, ...]:
    """One :class:`ChannelModel` per rig channel, in channel order.

    A channel with an ``identified`` model in the rig file (``gastro_control identify``) uses
    its k_t and c_t instead of Table 3's; mass and the angular constants stay Table 3's.
    """
    nominal = RispaParameters.from_rig(rig)
    course = (rig.course.min_m * MM_PER_M, rig.course.max_m * MM_PER_M)
    models = []
    for channel in rig.channels:
        params = nominal
        if channel.identified is not None:
            params = replace(nominal, k_t=channel.identified.k_t_n_per_m / MM_PER_M,
                             c_t=channel.identified.c_t_ns_per_m / MM_PER_M)
        infos = [rig.rispa_info(index) for index in channel.rispas]
        radii = tuple(info.radius_m * MM_PER_M for info in infos)
        if any(course[1] >= radius for radius in radii):
            raise ModelError(f'{channel.name}: the course ({course[1]} mm) reaches the '
                             f'segment radius {min(radii)} mm; Eq. 3 needs r < R')
        models.append(ChannelModel(
            name=channel.name,
            rispas=channel.rispas,
            bellows_per_rispa=tuple(info.bellows for info in infos),
            radius_mm=radii,
            neutral_mm=rig.course.neutral_m * MM_PER_M,
            course_mm=course,
            params=params,
        ))
    return tuple(models)


def zoh_discretization(a: np.ndarray, b: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretization x+ = Ad x + Bd u of x_dot = A x + B u.

    One matrix exponential of the augmented [[A, B], [0, 0]] dt: for a stable stiff A this only
    contains decaying exponentials, so the fast pole is integrated exactly at any step.
    """
    if not dt_s > 0.0:
        raise ModelError(f'dt must be > 0, got {dt_s}')
    n, m = b.shape
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n] = a
    augmented[:n, n:] = b
    exponential = scipy.linalg.expm(augmented * dt_s)
    return exponential[:n, :n], exponential[:n, n:]
