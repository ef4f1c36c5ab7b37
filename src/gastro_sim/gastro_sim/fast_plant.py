"""The truth plant's Rosenbrock step for N independent rigs at once, on its block structure.

Pure module (no rclpy). Same ODE, same method (ROS2, L-stable, order 2) and the same analytic
Jacobian as :mod:`gastro_sim.plant`, which stays the reference (its dense step factorises the
whole 69x69 ``I - gamma h J`` with LU). Here the matrix is never formed. Its structure:

* pneumatics (per channel): the regulator rows are diagonal and the chamber row sees only its own
  regulators, so their part of ``(I - a J) k = f`` (a = gamma h) is three divisions per channel,
  solved first;
* per RiSPA, x' = v, s' = (x - s) / tau and h' = h(v, h) are scalar rows: x, s and h eliminate
  into the velocity rows, which couple only to their chain neighbours (the coupling Laplacian is
  tridiagonal). What is left is one tridiagonal 12x12 system per rig, solved by the Thomas
  algorithm (no pivoting needed: the velocity rows are strongly diagonally dominant,
  1 + a c/m ~ 1e4 against a c_cp/m ~ 3e2), factorised once and used for both stages.

All arrays carry a leading member axis: row m is rig m, and no operation mixes rows, so a member
stepped inside an ensemble gets the numbers it gets stepped alone (``test_fast_plant.py`` checks
both this and the agreement with the dense step).

One source: :func:`ros2_step_members_loops`, element by element, on the plant's one right-hand
side (:func:`gastro_sim.plant_kernel.plant_rhs`, which the dense reference calls too), compiled
by numba when it is installed (pinned in requirements.txt; ``GASTRO_NUMBA=0`` turns it off),
else the same function interpreted (slow, but no second copy of the arithmetic).
:func:`ros2_step_members` runs it. Measured here (``src/gastro_sim/bench/step_rate.py``): see
gastro_sim's README, "Speed".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gastro_description.kernels import drop_stale_cache, load_numba, numpy_rounding_jit
from gastro_sim import plant_kernel
from gastro_sim.plant import ROS2_GAMMA, PlantLayout, PlantParameters
from gastro_sim.plant_kernel import (
    R_REST,
    R_STIFF,
    S_B,
    S_CCP,
    S_KCP,
    S_TAU,
    PlantStructureError,
    member_constants,
    member_scalars,
    orifice_rate,
    plant_rhs,
    rispa_slopes,
)

__all__ = [
    'PlantArrays',
    'PlantStructureError',
    'compiled',
    'compiled_step',
    'ros2_step_members',
    'ros2_step_members_loops',
]

#: The rows rig_effects moves between steps (Mullins softening, the rest fluctuation).
ROW_STIFFNESS, ROW_REST_FORCE = R_STIFF, R_REST


@dataclass(frozen=True)
class PlantArrays:
    """The constants of N truth plants, stacked for the structured step.

    ``rispa``: (13, members, rispas) per-RiSPA constants; ``scalar``: (20, members, 1) per-rig
    constants (shaped to broadcast against per-RiSPA rows); ``fill_rate_per_s`` and
    ``orifice_gain_per_s``: (members, channels); ``channel_of_rispa``: (rispas,) shared (one
    rig layout).
    """

    rispa: np.ndarray
    scalar: np.ndarray
    fill_rate_per_s: np.ndarray
    channel_of_rispa: np.ndarray
    layout: PlantLayout
    orifice_gain_per_s: np.ndarray

    @property
    def members(self) -> int:
        return self.rispa.shape[1]

    @classmethod
    def stack(cls, params: Sequence[PlantParameters]) -> PlantArrays:
        if not params:
            raise PlantStructureError('an ensemble needs at least one member')
        first = params[0]
        n = len(first.mass_kg)
        layout = PlantLayout(rispas=n, channels=len(first.fill_rate_per_s))
        rows, scalars = [], []
        for index, p in enumerate(params):
            if len(p.mass_kg) != n or not np.array_equal(p.channel_of_rispa,
                                                         first.channel_of_rispa):
                raise PlantStructureError(f'member {index}: another rig layout than member 0')
            try:
                member_rows, member_scalars = member_constants(p)
            except PlantStructureError as error:
                raise PlantStructureError(f'member {index}: {error}') from None
            rows.append(member_rows)
            scalars.append(member_scalars)
        rispa = np.ascontiguousarray(np.stack(rows, axis=1))
        scalar = np.ascontiguousarray(np.array(scalars, dtype=float).T[:, :, None])
        fill = np.ascontiguousarray(np.stack([p.fill_rate_per_s for p in params]).astype(float))
        orifice = np.ascontiguousarray(
            np.stack([p.orifice_gain_per_s for p in params]).astype(float))
        return cls(rispa, scalar, fill, np.asarray(first.channel_of_rispa, dtype=np.int64),
                   layout, orifice)


def ros2_step_members_loops(y: np.ndarray, h_s: float, rispa: np.ndarray, scalar: np.ndarray,
                            fill: np.ndarray, orifice: np.ndarray, channel_of: np.ndarray,
                            inputs: np.ndarray) -> np.ndarray:
    """One ROS2 step of every member: y (members, 4n + 3c) -> y+ (see the module docstring).

    ``inputs`` (6, members, channels): pressure setpoint, vacuum setpoint, pressure rate,
    vacuum rate, line (1.0 pressure, 0.0 vacuum), leak rate; held over the step. Written as
    loops over members and RiSPAs: compiled, they need no temporary arrays.
    """
    members = y.shape[0]
    n = rispa.shape[2]
    c = fill.shape[1]
    a = ROS2_GAMMA * h_s
    y_out = np.empty_like(y)
    k_first = np.empty(y.shape[1])
    stage_y = np.empty(y.shape[1])
    diag = np.empty(n)
    lower = np.empty(n)
    upper = np.empty(n)
    denom = np.empty(n)
    c_prime = np.empty(n)
    j_vx = np.empty(n)
    j_vx_sub = np.empty(n)
    j_vx_sup = np.empty(n)
    j_vpc = np.empty(n)
    j_hv = np.empty(n)
    s_den = np.empty(n)
    h_den = np.empty(n)
    f = np.empty(y.shape[1])
    z = np.empty(n)
    rhs = np.empty(n)
    k_v = np.empty(n)
    k_pc = np.empty(c)
    jcc = np.empty(c)
    jcl = np.empty(c)
    for m in range(members):
        k = member_scalars(scalar, m)
        k_cp, c_cp = k[S_KCP], k[S_CCP]
        tau, crit = k[S_TAU], k[S_B]
        for j in range(c):
            jcc[j] = fill[m, j]
            jcl[j] = fill[m, j]
            if orifice[m, j] > 0.0:
                line_pa = y[m, 4 * n + j] if inputs[4, m, j] != 0.0 else y[m, 4 * n + c + j]
                _, d_line, d_chamber = orifice_rate(line_pa, y[m, 4 * n + 2 * c + j],
                                                    orifice[m, j], crit)
                jcc[j] = -d_chamber
                jcl[j] = d_line
        j_sx = 1.0 / tau
        j_ss = -1.0 / tau
        for i in range(n):
            inv_m = 1.0 / rispa[0, m, i]
            l_sub, l_diag, l_sup = rispa[6, m, i], rispa[7, m, i], rispa[8, m, i]
            # the plant's one set of slopes (plant_kernel.rispa_slopes, as the dense step's)
            dfdx, dfdv, area, jhv, j_hh = rispa_slopes(k, m, i, y, rispa, channel_of, n,
                                                       c)
            jvx = (-k_cp * l_diag) * inv_m + dfdx * inv_m
            jvv = (-c_cp * l_diag) * inv_m + dfdv * inv_m
            j_vx[i] = jvx
            j_vx_sub[i] = (-k_cp * l_sub) * inv_m
            j_vx_sup[i] = (-k_cp * l_sup) * inv_m
            jvv_sub = (-c_cp * l_sub) * inv_m
            jvv_sup = (-c_cp * l_sup) * inv_m
            j_vs = rispa[3, m, i] * inv_m
            j_vpc[i] = area * inv_m
            j_hv[i] = jhv
            sd = 1.0 - a * j_ss
            hd = 1.0 - a * j_hh
            s_den[i] = sd
            h_den[i] = hd
            diag[i] = 1.0 - a * (a * jvx + jvv + j_vs * (a * a * j_sx / sd)
                                 - inv_m * (a * jhv / hd))
            lower[i] = -a * (a * j_vx_sub[i] + jvv_sub)
            upper[i] = -a * (a * j_vx_sup[i] + jvv_sup)
        denom[0] = diag[0]
        c_prime[0] = upper[0] / denom[0]
        for i in range(1, n):
            denom[i] = diag[i] - lower[i] * c_prime[i - 1]
            c_prime[i] = upper[i] / denom[i]
        for q in range(y.shape[1]):
            stage_y[q] = y[m, q]
        for stage in range(2):
            # f(stage_y): the plant's one right-hand side
            plant_rhs(m, stage_y, rispa, scalar, fill, orifice, channel_of, inputs, z, f)
            if stage == 1:
                for q in range(y.shape[1]):
                    f[q] = f[q] - 2.0 * k_first[q]
            # solve (I - a J) k = f
            for j in range(c):
                line = inputs[4, m, j]
                k_pp = f[4 * n + j] / (1.0 + a * inputs[2, m, j])
                k_pv = f[4 * n + c + j] / (1.0 + a * inputs[3, m, j])
                k_pc[j] = ((f[4 * n + 2 * c + j] + a * (jcl[j] * line * k_pp
                                                         + jcl[j] * (1.0 - line) * k_pv))
                           / (1.0 + a * (jcc[j] + inputs[5, m, j])))
                f[4 * n + j] = k_pp
                f[4 * n + c + j] = k_pv
            for i in range(n):
                inv_m = 1.0 / rispa[0, m, i]
                jf = j_vx[i] * f[i]
                if i > 0:
                    jf += j_vx_sub[i] * f[i - 1]
                if i < n - 1:
                    jf += j_vx_sup[i] * f[i + 1]
                rhs[i] = f[n + i] + a * (jf + (rispa[3, m, i] * inv_m)
                                         * ((f[2 * n + i] + a * j_sx * f[i]) / s_den[i])
                                         - inv_m * (f[3 * n + i] / h_den[i])
                                         + j_vpc[i] * k_pc[channel_of[i]])
            k_v[0] = rhs[0] / denom[0]
            for i in range(1, n):
                k_v[i] = (rhs[i] - lower[i] * k_v[i - 1]) / denom[i]
            for i in range(n - 2, -1, -1):
                k_v[i] = k_v[i] - c_prime[i] * k_v[i + 1]
            for i in range(n):
                k_x = f[i] + a * k_v[i]
                f[i] = k_x
                f[2 * n + i] = (f[2 * n + i] + a * j_sx * k_x) / s_den[i]
                f[3 * n + i] = (f[3 * n + i] + a * j_hv[i] * k_v[i]) / h_den[i]
                f[n + i] = k_v[i]
            for j in range(c):
                f[4 * n + 2 * c + j] = k_pc[j]
            if stage == 0:
                for q in range(y.shape[1]):
                    k_first[q] = f[q]
                    stage_y[q] = y[m, q] + h_s * f[q]
            else:
                for q in range(y.shape[1]):
                    y_out[m, q] = y[m, q] + 1.5 * h_s * k_first[q] + 0.5 * h_s * f[q]
    return y_out


def _compile():
    numba = load_numba()
    if numba is None:
        return None
    step = numpy_rounding_jit(numba)(ros2_step_members_loops)
    # numba's cache looks at this file only: the plant's one source, inlined, counts too
    drop_stale_cache(step, sources=[plant_kernel.__file__])
    # Load (or compile, once per machine: ~6 s of CPU) the signature the simulator uses now,
    # at import, so no simulated step (a node's first lockstep step) pays for it.
    step.compile('f8[:, ::1](f8[:, ::1], f8, f8[:, :, ::1], f8[:, :, ::1], f8[:, ::1], '
                 'f8[:, ::1], i8[::1], f8[:, :, ::1])')
    return step


_COMPILED = _compile()


def compiled_step():
    """The compiled :func:`ros2_step_members_loops` (None when off), for a compiled caller."""
    return _COMPILED


def compiled() -> bool:
    """Whether :func:`ros2_step_members` runs the numba-compiled step."""
    return _COMPILED is not None


def ros2_step_members(y: np.ndarray, h_s: float, arrays: PlantArrays,
                      inputs: np.ndarray) -> np.ndarray:
    """One ROS2 step of every member (compiled when numba is there, else interpreted)."""
    step = _COMPILED if _COMPILED is not None else ros2_step_members_loops
    return step(y, float(h_s), arrays.rispa, arrays.scalar, arrays.fill_rate_per_s,
                arrays.orifice_gain_per_s, arrays.channel_of_rispa, inputs)

