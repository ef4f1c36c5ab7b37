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

Two engines, one arithmetic: :func:`ros2_step_members_numpy` (arrays, vectorised across
members: the fallback) and :func:`ros2_step_members_loops` (the same expressions in the same
order, element by element), which numba compiles when it is installed (pinned in
requirements.txt; ``GASTRO_NUMBA=0`` turns it off). Compiled, a loop needs no temporary
arrays; the tests check that all of them give the same numbers, bit for bit.
:func:`ros2_step_members` runs the compiled one when there is one. Measured here
(``src/gastro_sim/bench/step_rate.py``): see gastro_sim's README, "Speed".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gastro_description.kernels import load_numba, numpy_rounding_jit
from gastro_sim.plant import (
    ATMOSPHERE_PA,
    ORIFICE_LAMINAR_RATIO,
    ROS2_GAMMA,
    PlantLayout,
    PlantParameters,
)

__all__ = [
    'PlantArrays',
    'PlantStructureError',
    'compiled',
    'compiled_step',
    'ros2_step_members',
    'ros2_step_members_loops',
    'ros2_step_members_numpy',
]

# Rows of PlantArrays.rispa (each (members, rispas)) and columns of PlantArrays.scalar.
_R_MASS, _R_STIFF, _R_CONDUIT, _R_VE, _R_DAMP, _R_AREA, _R_LSUB, _R_LDIAG, _R_LSUP, \
    _R_RADIUS, _R_FOOD, _R_REST, _R_GAP = range(13)
_S_KCP, _S_CCP, _S_RREF, _S_KF, _S_CF, _S_EPSF, _S_SIGMA, _S_FC, _S_EPSV, _S_KSTOP, _S_CSTOP, \
    _S_TAU, _S_STIFFENING, _S_SLOPE, _S_MIN, _S_NEUTRAL, _S_MAX, _S_KCL, _S_EPSCL, \
    _S_B = range(20)
#: The rows rig_effects moves between steps (Mullins softening, the rest fluctuation).
ROW_STIFFNESS, ROW_REST_FORCE = _R_STIFF, _R_REST


class PlantStructureError(ValueError):
    """Plant parameters the structured step cannot take (not a chain, members differ in shape)."""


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
            lap = np.asarray(p.coupling_laplacian, dtype=float)
            sub = np.concatenate([[0.0], np.diag(lap, -1)])
            sup = np.concatenate([np.diag(lap, 1), [0.0]])
            if not np.array_equal(lap, np.diag(np.diag(lap)) + np.diag(sub[1:], -1)
                                  + np.diag(sup[:-1], 1)):
                raise PlantStructureError(
                    f'member {index}: the coupling Laplacian is not tridiagonal (a chain)')
            rows.append(np.stack([
                p.mass_kg, p.stiffness_n_per_m, p.conduit_stiffness_n_per_m,
                p.viscoelastic_stiffness_n_per_m, p.damping_ns_per_m, p.area0_m2,
                sub, np.diag(lap).copy(), sup, p.lumen_radius_m, p.food_weight0,
                p.rest_force_n, p.closure_gap_m]).astype(float))
            scalars.append([
                p.coupling_stiffness_n_per_m, p.coupling_damping_ns_per_m,
                p.food_reference_radius_m, p.food_stiffness_n_per_m, p.food_damping_ns_per_m,
                p.food_smoothing_m, p.friction_stiffness_n_per_m,
                # Without friction sigma is 0 as well, so any positive F_c gives h' = 0 exactly.
                p.friction_force_n if p.friction_force_n > 0.0 else 1.0,
                p.velocity_smoothing_m_per_s, p.stop_stiffness_n_per_m,
                p.stop_damping_ns_per_m, p.viscoelastic_time_constant_s, p.stiffening,
                p.area_slope, p.min_m, p.neutral_m, p.max_m, p.closure_stiffness_n_per_m,
                p.closure_smoothing_m, p.orifice_critical_ratio])
            if p.friction_force_n <= 0.0 and p.friction_stiffness_n_per_m != 0.0:
                raise PlantStructureError(f'member {index}: friction stiffness without friction')
        rispa = np.ascontiguousarray(np.stack(rows, axis=1))
        scalar = np.ascontiguousarray(np.array(scalars, dtype=float).T[:, :, None])
        fill = np.ascontiguousarray(np.stack([p.fill_rate_per_s for p in params]).astype(float))
        orifice = np.ascontiguousarray(
            np.stack([p.orifice_gain_per_s for p in params]).astype(float))
        return cls(rispa, scalar, fill, np.asarray(first.channel_of_rispa, dtype=np.int64),
                   layout, orifice)


def _orifice_numpy(line, chamber, gain, b):
    """gastro_sim.plant.orifice_flow, in the loops engine's arithmetic (rate, d/dline,
    d/dchamber)."""
    p_line = line + ATMOSPHERE_PA
    p_chamber = chamber + ATMOSPHERE_PA
    into = p_line >= p_chamber
    up = np.where(into, p_line, p_chamber)
    ratio = np.where(into, p_chamber, p_line) / up
    lam = ORIFICE_LAMINAR_RATIO
    ql = (lam - b) / (1.0 - b)
    phi_lam = np.sqrt(1.0 - ql * ql)
    q = (ratio - b) / (1.0 - b)
    root = np.sqrt(np.maximum(1.0 - q * q, 1e-300))
    choked = ratio <= b
    laminar = ratio > lam
    phi = np.where(choked, 1.0, np.where(laminar, phi_lam * (1.0 - ratio) / (1.0 - lam), root))
    slope = np.where(choked, 0.0, np.where(laminar, -phi_lam / (1.0 - lam),
                                           -q / ((1.0 - b) * root)))
    flow = gain * up * phi
    d_up = gain * (phi - ratio * slope)
    d_down = gain * slope
    return (np.where(into, flow, -flow), np.where(into, d_up, -d_down),
            np.where(into, d_down, -d_up))


def ros2_step_members_numpy(y: np.ndarray, h_s: float, rispa: np.ndarray, scalar: np.ndarray,
                            fill: np.ndarray, orifice: np.ndarray, channel_of: np.ndarray,
                            inputs: np.ndarray) -> np.ndarray:
    """One ROS2 step of every member: y (members, 4n + 3c) -> y+ (see the module docstring).

    ``inputs`` (6, members, channels): pressure setpoint, vacuum setpoint, pressure rate,
    vacuum rate, line (1.0 pressure, 0.0 vacuum), leak rate; held over the step.
    """
    n = rispa.shape[2]
    c = fill.shape[1]
    mass, k_t, k_conduit, k_ve, c_t, area0 = (rispa[0], rispa[1], rispa[2], rispa[3], rispa[4],
                                              rispa[5])
    l_sub, l_diag, l_sup, radius, food_w0 = rispa[6], rispa[7], rispa[8], rispa[9], rispa[10]
    rest_force, closure_gap = rispa[11], rispa[12]
    k_cl, eps_cl, crit = scalar[17], scalar[18], scalar[19]
    k_cp, c_cp, r_ref, k_f, c_f, eps_f = (scalar[0], scalar[1], scalar[2], scalar[3], scalar[4],
                                          scalar[5])
    sigma, f_c, eps_v, k_stop, c_stop, tau = (scalar[6], scalar[7], scalar[8], scalar[9],
                                              scalar[10], scalar[11])
    stiffening, slope, x_min, neutral, x_max = (scalar[12], scalar[13], scalar[14], scalar[15],
                                                scalar[16])
    p_set, v_set, rate_p, rate_v, line, leak = (inputs[0], inputs[1], inputs[2], inputs[3],
                                                inputs[4], inputs[5])
    span = x_max - neutral
    inv_m = 1.0 / mass
    a = ROS2_GAMMA * h_s

    x = y[:, 0:n]
    v = y[:, n:2 * n]
    h = y[:, 3 * n:4 * n]
    chamber = y[:, 4 * n + 2 * c:4 * n + 3 * c][:, channel_of]

    # -- the Jacobian's state-dependent entries, at y (held for both stages) ----------------
    d = x - neutral
    d_plus = np.maximum(d, 0.0)
    # 1.0 / 0.0 rather than a bool mask: numba broadcasts arithmetic, not np.where.
    in_contact = np.where((x > x_max) | (x < x_min), 1.0, 0.0)
    free_radius = radius - d
    ratio = r_ref / free_radius
    weight = food_w0 * (ratio * ratio)
    weight_slope = 2.0 * weight / free_radius
    smooth = np.sqrt(d * d + eps_f * eps_f)
    food_elastic = k_f * 0.5 * (d + smooth)
    food_elastic_slope = k_f * 0.5 * (1.0 + d / smooth)
    gap = d - closure_gap
    gap_root = np.sqrt(gap * gap + eps_cl * eps_cl)
    dfdx = (-area0 * slope / span * chamber
            - k_t - k_conduit
            - k_t * stiffening * (d_plus * d_plus) / (span * span)
            - k_ve
            - k_stop * in_contact
            - weight_slope * (food_elastic + c_f * v)
            - weight * food_elastic_slope
            - k_cl * 0.5 * (1.0 + gap / gap_root))
    dfdv = -c_t - c_stop * in_contact - weight * c_f
    j_vx = (-k_cp * l_diag) * inv_m + dfdx * inv_m
    j_vv = (-c_cp * l_diag) * inv_m + dfdv * inv_m
    j_vx_sub, j_vx_sup = (-k_cp * l_sub) * inv_m, (-k_cp * l_sup) * inv_m
    j_vv_sub, j_vv_sup = (-c_cp * l_sub) * inv_m, (-c_cp * l_sup) * inv_m
    j_vs = k_ve * inv_m
    j_vpc = area0 * (1.0 - slope * d / span) * inv_m
    j_sx = 1.0 / tau
    j_ss = -1.0 / tau
    speed = np.sqrt(v * v + eps_v * eps_v) - eps_v
    speed_slope = v / np.sqrt(v * v + eps_v * eps_v)
    j_hv = sigma * (1.0 - speed_slope * h / f_c)
    j_hh = -sigma * speed / f_c

    # -- eliminate x, s, h into the velocity rows: tridiagonal T kv = r -----------------------
    s_den = 1.0 - a * j_ss
    h_den = 1.0 - a * j_hh
    diag = 1.0 - a * (a * j_vx + j_vv + j_vs * (a * a * j_sx / s_den)
                      - inv_m * (a * j_hv / h_den))
    lower = -a * (a * j_vx_sub + j_vv_sub)
    upper = -a * (a * j_vx_sup + j_vv_sup)
    # Thomas factorisation, once for both stages.
    denom = np.empty_like(diag)
    c_prime = np.empty_like(diag)
    denom[:, 0] = diag[:, 0]
    c_prime[:, 0] = upper[:, 0] / denom[:, 0]
    for i in range(1, n):
        denom[:, i] = diag[:, i] - lower[:, i] * c_prime[:, i - 1]
        c_prime[:, i] = upper[:, i] / denom[:, i]

    # Pneumatic diagonal rows (state independent, but for orifice flow).
    use_orifice = bool((orifice > 0.0).any())
    jcc, jcl = fill, fill
    if use_orifice:
        line_y = np.where(line != 0.0, y[:, 4 * n:4 * n + c], y[:, 4 * n + c:4 * n + 2 * c])
        _, d_line, d_chamber = _orifice_numpy(line_y, y[:, 4 * n + 2 * c:4 * n + 3 * c],
                                              orifice, crit)
        jcc = np.where(orifice > 0.0, -d_chamber, fill)
        jcl = np.where(orifice > 0.0, d_line, fill)
    pp_den = 1.0 + a * rate_p
    pv_den = 1.0 + a * rate_v
    pc_den = 1.0 + a * (jcc + leak)
    fill_p = jcl * line
    fill_v = jcl * (1.0 - line)

    y_out = np.empty_like(y)
    k_first = np.empty_like(y)
    stage_y = y
    for stage in range(2):
        # -- f(stage_y): the right-hand side (as TruthPlant.rhs) -----------------------------
        xs = stage_y[:, 0:n]
        vs = stage_y[:, n:2 * n]
        ss = stage_y[:, 2 * n:3 * n]
        hs = stage_y[:, 3 * n:4 * n]
        pp = stage_y[:, 4 * n:4 * n + c]
        pv = stage_y[:, 4 * n + c:4 * n + 2 * c]
        pc = stage_y[:, 4 * n + 2 * c:4 * n + 3 * c]
        ds_ = xs - neutral
        dps = np.maximum(ds_, 0.0)
        penetration = np.maximum(xs - x_max, 0.0) + np.minimum(xs - x_min, 0.0)
        smooth_s = np.sqrt(ds_ * ds_ + eps_f * eps_f)
        z = k_cp * xs + c_cp * vs
        coupling = l_diag * z
        coupling[:, 1:] += l_sub[:, 1:] * z[:, :-1]
        coupling[:, :-1] += l_sup[:, :-1] * z[:, 1:]
        ratio_s = r_ref / (radius - ds_)
        gap_s = ds_ - closure_gap
        total = (area0 * (1.0 - slope * ds_ / span) * pc[:, channel_of]
                 - (k_t + k_conduit) * ds_
                 - k_t * stiffening * (dps * dps * dps) / (3.0 * (span * span))
                 - k_ve * (xs - ss)
                 - hs
                 - c_t * vs
                 - k_stop * penetration
                 - c_stop * vs * np.where(penetration != 0.0, 1.0, 0.0)
                 - coupling
                 - food_w0 * (ratio_s * ratio_s) * (k_f * 0.5 * (ds_ + smooth_s) + c_f * vs)
                 - k_cl * 0.5 * (gap_s + np.sqrt(gap_s * gap_s + eps_cl * eps_cl))
                 + rest_force)
        f_x = vs
        f_v = total / mass
        f_s = (xs - ss) / tau
        f_h = sigma * (vs - (np.sqrt(vs * vs + eps_v * eps_v) - eps_v) * hs / f_c)
        f_pp = rate_p * (p_set - pp)
        f_pv = rate_v * (v_set - pv)
        line_s = np.where(line != 0.0, pp, pv)
        flow_s = fill * (line_s - pc)
        if use_orifice:
            flow_s = np.where(orifice > 0.0, _orifice_numpy(line_s, pc, orifice, crit)[0],
                              flow_s)
        f_pc = flow_s - leak * pc
        if stage == 1:
            # stage 2 solves (I - a J) k2 = f(y + h k1) - 2 k1
            f_x = f_x - 2.0 * k_first[:, 0:n]
            f_v = f_v - 2.0 * k_first[:, n:2 * n]
            f_s = f_s - 2.0 * k_first[:, 2 * n:3 * n]
            f_h = f_h - 2.0 * k_first[:, 3 * n:4 * n]
            f_pp = f_pp - 2.0 * k_first[:, 4 * n:4 * n + c]
            f_pv = f_pv - 2.0 * k_first[:, 4 * n + c:4 * n + 2 * c]
            f_pc = f_pc - 2.0 * k_first[:, 4 * n + 2 * c:4 * n + 3 * c]
        # -- solve (I - a J) k = f -------------------------------------------------------------
        k_pp = f_pp / pp_den
        k_pv = f_pv / pv_den
        k_pc = (f_pc + a * (fill_p * k_pp + fill_v * k_pv)) / pc_den
        jf = j_vx * f_x
        jf[:, 1:] += j_vx_sub[:, 1:] * f_x[:, :-1]
        jf[:, :-1] += j_vx_sup[:, :-1] * f_x[:, 1:]
        rhs = f_v + a * (jf + j_vs * ((f_s + a * j_sx * f_x) / s_den)
                         - inv_m * (f_h / h_den) + j_vpc * k_pc[:, channel_of])
        g = np.empty_like(rhs)
        g[:, 0] = rhs[:, 0] / denom[:, 0]
        for i in range(1, n):
            g[:, i] = (rhs[:, i] - lower[:, i] * g[:, i - 1]) / denom[:, i]
        k_v = np.empty_like(rhs)
        k_v[:, n - 1] = g[:, n - 1]
        for i in range(n - 2, -1, -1):
            k_v[:, i] = g[:, i] - c_prime[:, i] * k_v[:, i + 1]
        k_x = f_x + a * k_v
        k_s = (f_s + a * j_sx * k_x) / s_den
        k_h = (f_h + a * j_hv * k_v) / h_den
        k = k_first if stage == 0 else y_out
        k[:, 0:n] = k_x
        k[:, n:2 * n] = k_v
        k[:, 2 * n:3 * n] = k_s
        k[:, 3 * n:4 * n] = k_h
        k[:, 4 * n:4 * n + c] = k_pp
        k[:, 4 * n + c:4 * n + 2 * c] = k_pv
        k[:, 4 * n + 2 * c:4 * n + 3 * c] = k_pc
        if stage == 0:
            stage_y = y + h_s * k_first
    # y_out holds k2 here
    return y + 1.5 * h_s * k_first + 0.5 * h_s * y_out


def ros2_step_members_loops(y: np.ndarray, h_s: float, rispa: np.ndarray, scalar: np.ndarray,
                            fill: np.ndarray, orifice: np.ndarray, channel_of: np.ndarray,
                            inputs: np.ndarray) -> np.ndarray:
    """:func:`ros2_step_members_numpy` element by element, for the compiler.

    The same expressions in the same order (so the same rounding), written as loops over members
    and RiSPAs because compiled loops need no temporary arrays. Uncompiled it is slow; the tests
    run both and compare.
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
    lam = ORIFICE_LAMINAR_RATIO
    for m in range(members):
        k_cp, c_cp, r_ref = scalar[0, m, 0], scalar[1, m, 0], scalar[2, m, 0]
        k_f, c_f, eps_f = scalar[3, m, 0], scalar[4, m, 0], scalar[5, m, 0]
        sigma, f_c, eps_v = scalar[6, m, 0], scalar[7, m, 0], scalar[8, m, 0]
        k_stop, c_stop, tau = scalar[9, m, 0], scalar[10, m, 0], scalar[11, m, 0]
        stiffening, slope = scalar[12, m, 0], scalar[13, m, 0]
        x_min, neutral, x_max = scalar[14, m, 0], scalar[15, m, 0], scalar[16, m, 0]
        k_cl, eps_cl, crit = scalar[17, m, 0], scalar[18, m, 0], scalar[19, m, 0]
        ql = (lam - crit) / (1.0 - crit)
        phi_lam = math.sqrt(1.0 - ql * ql)
        span = x_max - neutral
        for j in range(c):
            jcc[j] = fill[m, j]
            jcl[j] = fill[m, j]
            if orifice[m, j] > 0.0:
                p_line = ((y[m, 4 * n + j] if inputs[4, m, j] != 0.0 else y[m, 4 * n + c + j])
                          + ATMOSPHERE_PA)
                p_chamber = y[m, 4 * n + 2 * c + j] + ATMOSPHERE_PA
                into = p_line >= p_chamber
                up = p_line if into else p_chamber
                ratio = (p_chamber if into else p_line) / up
                q = (ratio - crit) / (1.0 - crit)
                root = math.sqrt(max(1.0 - q * q, 1e-300))
                if ratio <= crit:
                    phi, oslope = 1.0, 0.0
                elif ratio > lam:
                    phi, oslope = phi_lam * (1.0 - ratio) / (1.0 - lam), -phi_lam / (1.0 - lam)
                else:
                    phi, oslope = root, -q / ((1.0 - crit) * root)
                d_up = orifice[m, j] * (phi - ratio * oslope)
                d_down = orifice[m, j] * oslope
                jcc[j] = -(d_down if into else -d_up)
                jcl[j] = d_up if into else -d_down
        j_sx = 1.0 / tau
        j_ss = -1.0 / tau
        for i in range(n):
            mass, k_t, k_conduit = rispa[0, m, i], rispa[1, m, i], rispa[2, m, i]
            k_ve, c_t, area0 = rispa[3, m, i], rispa[4, m, i], rispa[5, m, i]
            l_sub, l_diag, l_sup = rispa[6, m, i], rispa[7, m, i], rispa[8, m, i]
            radius, food_w0 = rispa[9, m, i], rispa[10, m, i]
            closure_gap = rispa[12, m, i]
            inv_m = 1.0 / mass
            x = y[m, i]
            v = y[m, n + i]
            h = y[m, 3 * n + i]
            chamber = y[m, 4 * n + 2 * c + channel_of[i]]
            d = x - neutral
            d_plus = max(d, 0.0)
            in_contact = 1.0 if (x > x_max) or (x < x_min) else 0.0
            free_radius = radius - d
            ratio = r_ref / free_radius
            weight = food_w0 * (ratio * ratio)
            weight_slope = 2.0 * weight / free_radius
            smooth = math.sqrt(d * d + eps_f * eps_f)
            food_elastic = k_f * 0.5 * (d + smooth)
            food_elastic_slope = k_f * 0.5 * (1.0 + d / smooth)
            gap = d - closure_gap
            gap_root = math.sqrt(gap * gap + eps_cl * eps_cl)
            dfdx = (-area0 * slope / span * chamber
                    - k_t - k_conduit
                    - k_t * stiffening * (d_plus * d_plus) / (span * span)
                    - k_ve
                    - k_stop * in_contact
                    - weight_slope * (food_elastic + c_f * v)
                    - weight * food_elastic_slope
                    - k_cl * 0.5 * (1.0 + gap / gap_root))
            dfdv = -c_t - c_stop * in_contact - weight * c_f
            jvx = (-k_cp * l_diag) * inv_m + dfdx * inv_m
            jvv = (-c_cp * l_diag) * inv_m + dfdv * inv_m
            j_vx[i] = jvx
            j_vx_sub[i] = (-k_cp * l_sub) * inv_m
            j_vx_sup[i] = (-k_cp * l_sup) * inv_m
            jvv_sub = (-c_cp * l_sub) * inv_m
            jvv_sup = (-c_cp * l_sup) * inv_m
            j_vs = k_ve * inv_m
            j_vpc[i] = area0 * (1.0 - slope * d / span) * inv_m
            speed = math.sqrt(v * v + eps_v * eps_v) - eps_v
            speed_slope = v / math.sqrt(v * v + eps_v * eps_v)
            jhv = sigma * (1.0 - speed_slope * h / f_c)
            j_hv[i] = jhv
            j_hh = -sigma * speed / f_c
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
            # f(stage_y), as TruthPlant.rhs
            for i in range(n):
                z[i] = k_cp * stage_y[i] + c_cp * stage_y[n + i]
            for i in range(n):
                mass, k_t, k_conduit = rispa[0, m, i], rispa[1, m, i], rispa[2, m, i]
                k_ve, c_t, area0 = rispa[3, m, i], rispa[4, m, i], rispa[5, m, i]
                l_sub, l_diag, l_sup = rispa[6, m, i], rispa[7, m, i], rispa[8, m, i]
                radius, food_w0 = rispa[9, m, i], rispa[10, m, i]
                rest_force, closure_gap = rispa[11, m, i], rispa[12, m, i]
                xs = stage_y[i]
                vs = stage_y[n + i]
                ss = stage_y[2 * n + i]
                hs = stage_y[3 * n + i]
                ds_ = xs - neutral
                dps = max(ds_, 0.0)
                penetration = max(xs - x_max, 0.0) + min(xs - x_min, 0.0)
                smooth_s = math.sqrt(ds_ * ds_ + eps_f * eps_f)
                coupling = l_diag * z[i]
                if i > 0:
                    coupling += l_sub * z[i - 1]
                if i < n - 1:
                    coupling += l_sup * z[i + 1]
                ratio_s = r_ref / (radius - ds_)
                gap_s = ds_ - closure_gap
                total = (area0 * (1.0 - slope * ds_ / span)
                         * stage_y[4 * n + 2 * c + channel_of[i]]
                         - (k_t + k_conduit) * ds_
                         - k_t * stiffening * (dps * dps * dps) / (3.0 * (span * span))
                         - k_ve * (xs - ss)
                         - hs
                         - c_t * vs
                         - k_stop * penetration
                         - c_stop * vs * (1.0 if penetration != 0.0 else 0.0)
                         - coupling
                         - food_w0 * (ratio_s * ratio_s) * (k_f * 0.5 * (ds_ + smooth_s)
                                                            + c_f * vs)
                         - k_cl * 0.5 * (gap_s + math.sqrt(gap_s * gap_s + eps_cl * eps_cl))
                         + rest_force)
                f[i] = vs
                f[n + i] = total / mass
                f[2 * n + i] = (xs - ss) / tau
                f[3 * n + i] = sigma * (vs - (math.sqrt(vs * vs + eps_v * eps_v) - eps_v)
                                        * hs / f_c)
            for j in range(c):
                pp = stage_y[4 * n + j]
                pv = stage_y[4 * n + c + j]
                pc = stage_y[4 * n + 2 * c + j]
                f[4 * n + j] = inputs[2, m, j] * (inputs[0, m, j] - pp)
                f[4 * n + c + j] = inputs[3, m, j] * (inputs[1, m, j] - pv)
                line_s = pp if inputs[4, m, j] != 0.0 else pv
                flow_s = fill[m, j] * (line_s - pc)
                if orifice[m, j] > 0.0:
                    p_line = line_s + ATMOSPHERE_PA
                    p_chamber = pc + ATMOSPHERE_PA
                    into = p_line >= p_chamber
                    up = p_line if into else p_chamber
                    ratio = (p_chamber if into else p_line) / up
                    if ratio <= crit:
                        phi = 1.0
                    elif ratio > lam:
                        phi = phi_lam * (1.0 - ratio) / (1.0 - lam)
                    else:
                        q = (ratio - crit) / (1.0 - crit)
                        phi = math.sqrt(max(1.0 - q * q, 1e-300))
                    flow = orifice[m, j] * up * phi
                    flow_s = flow if into else -flow
                f[4 * n + 2 * c + j] = flow_s - inputs[5, m, j] * pc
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
    """One ROS2 step of every member (compiled when numba is there, else numpy)."""
    step = _COMPILED if _COMPILED is not None else ros2_step_members_numpy
    return step(y, float(h_s), arrays.rispa, arrays.scalar, arrays.fill_rate_per_s,
                arrays.orifice_gain_per_s, arrays.channel_of_rispa, inputs)

