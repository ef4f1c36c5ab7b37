"""The truth plant's right-hand side, written once on plain arrays (pure; numba-compiled).

:func:`plant_rhs` is dy/dt of one rig (see :mod:`gastro_sim.plant` for the physics, the state
and the forces): the sum of :func:`rispa_forces`, each force on one RiSPA; :func:`rispa_slopes`
is the state-dependent part of its Jacobian; :func:`orifice_rate` is the ISO 6358 chamber
filling and its slopes. All are compiled by numba when it is there (``GASTRO_NUMBA=0`` turns it
off) and run interpreted otherwise: the same source. The simulator's structured ROS2 step
(:func:`gastro_sim.fast_plant.ros2_step_members_loops`) calls them inside its compiled loop, and
:class:`gastro_sim.plant.TruthPlant` (its forces, its dense Jacobian and reference step, the
tests against scipy's Radau and finite differences) calls them from Python: one plant, not two.

The constants of a rig are two arrays (:func:`member_constants`): per RiSPA (rows ``R_*``) and
per rig (``S_*``); :class:`gastro_sim.fast_plant.PlantArrays` stacks them across members.
"""

from __future__ import annotations

import math

import numpy as np

from gastro_description.kernels import compiled_or_python

__all__ = [
    'ATMOSPHERE_PA',
    'FORCE_TERMS',
    'ORIFICE_LAMINAR_RATIO',
    'PlantStructureError',
    'RISPA_ROWS',
    'SCALARS',
    'member_constants',
    'member_scalars',
    'orifice_rate',
    'plant_rhs',
    'rispa_forces',
    'rispa_slopes',
]

#: Standard reference atmosphere (ISO 8778, ANR): converts gauge to absolute pressure.
ATMOSPHERE_PA = 101325.0
#: Above this pressure ratio the orifice flow is taken laminar (linear in the difference):
#: the subsonic law's slope is infinite at ratio 1, which no stiff integrator can take.
ORIFICE_LAMINAR_RATIO = 0.999

# Rows of the per-RiSPA constants and entries of the per-rig ones.
(R_MASS, R_STIFF, R_CONDUIT, R_VE, R_DAMP, R_AREA, R_LSUB, R_LDIAG, R_LSUP, R_RADIUS, R_FOOD,
 R_REST, R_GAP, RISPA_ROWS) = range(14)
(S_KCP, S_CCP, S_RREF, S_KF, S_CF, S_EPSF, S_SIGMA, S_FC, S_EPSV, S_KSTOP, S_CSTOP, S_TAU,
 S_STIFFENING, S_SLOPE, S_MIN, S_NEUTRAL, S_MAX, S_KCL, S_EPSCL, S_B, SCALARS) = range(21)


class PlantStructureError(ValueError):
    """Plant parameters the structured step cannot take (not a chain, members differ in shape)."""


def member_constants(p) -> tuple[np.ndarray, np.ndarray]:
    """One rig's :class:`~gastro_sim.plant.PlantParameters` ``p`` as (per-RiSPA rows
    (RISPA_ROWS, rispas), per-rig values (SCALARS,)). The coupling must be a chain (a
    tridiagonal Laplacian): :class:`PlantStructureError` otherwise."""
    lap = np.asarray(p.coupling_laplacian, dtype=float)
    sub = np.concatenate([[0.0], np.diag(lap, -1)])
    sup = np.concatenate([np.diag(lap, 1), [0.0]])
    if not np.array_equal(lap, np.diag(np.diag(lap)) + np.diag(sub[1:], -1)
                          + np.diag(sup[:-1], 1)):
        raise PlantStructureError('the coupling Laplacian is not tridiagonal (a chain)')
    if p.friction_force_n <= 0.0 and p.friction_stiffness_n_per_m != 0.0:
        raise PlantStructureError('friction stiffness without friction')
    rows = np.stack([
        p.mass_kg, p.stiffness_n_per_m, p.conduit_stiffness_n_per_m,
        p.viscoelastic_stiffness_n_per_m, p.damping_ns_per_m, p.area0_m2,
        sub, np.diag(lap).copy(), sup, p.lumen_radius_m, p.food_weight0,
        p.rest_force_n, p.closure_gap_m]).astype(float)
    scalars = np.array([
        p.coupling_stiffness_n_per_m, p.coupling_damping_ns_per_m,
        p.food_reference_radius_m, p.food_stiffness_n_per_m, p.food_damping_ns_per_m,
        p.food_smoothing_m, p.friction_stiffness_n_per_m,
        # Without friction sigma is 0 as well, so any positive F_c gives h' = 0 exactly.
        p.friction_force_n if p.friction_force_n > 0.0 else 1.0,
        p.velocity_smoothing_m_per_s, p.stop_stiffness_n_per_m,
        p.stop_damping_ns_per_m, p.viscoelastic_time_constant_s, p.stiffening,
        p.area_slope, p.min_m, p.neutral_m, p.max_m, p.closure_stiffness_n_per_m,
        p.closure_smoothing_m, p.orifice_critical_ratio], dtype=float)
    return rows, scalars


def _orifice_rate(line_pa: float, chamber_pa: float, gain_per_s: float,
                  critical_ratio: float) -> tuple[float, float, float]:
    """ISO 6358 flow into the chamber as a pressure rate (Pa/s), and its two slopes.

    dp_c/dt = sign * gain * P_up * phi(P_down / P_up) (absolute pressures; gain = p_ANR C / V,
    isothermal chamber); phi = 1 choked (ratio <= b), sqrt(1 - ((r - b) / (1 - b))^2) subsonic,
    phi(r_lam) (1 - r) / (1 - r_lam) laminar. Returns (rate, d rate / d line, d rate / d chamber).
    """
    b = critical_ratio
    lam = ORIFICE_LAMINAR_RATIO
    p_line = line_pa + ATMOSPHERE_PA
    p_chamber = chamber_pa + ATMOSPHERE_PA
    into = p_line >= p_chamber
    up = p_line if into else p_chamber
    ratio = (p_chamber if into else p_line) / up
    if ratio <= b:
        phi, slope = 1.0, 0.0
    elif ratio > lam:
        ql = (lam - b) / (1.0 - b)
        phi_lam = math.sqrt(1.0 - ql * ql)
        phi, slope = phi_lam * (1.0 - ratio) / (1.0 - lam), -phi_lam / (1.0 - lam)
    else:
        q = (ratio - b) / (1.0 - b)
        root = math.sqrt(max(1.0 - q * q, 1e-300))
        phi, slope = root, -q / ((1.0 - b) * root)
    flow = gain_per_s * up * phi
    d_up = gain_per_s * (phi - ratio * slope)
    d_down = gain_per_s * slope
    if into:
        return flow, d_up, d_down
    return -flow, -d_down, -d_up


orifice_rate = compiled_or_python(_orifice_rate, inline=True)


def _member_scalars(scalar: np.ndarray, m: int) -> tuple:
    """Member ``m``'s per-rig constants (``S_*``) as a tuple, read once: the per-RiSPA functions
    below take it (compiled, a tuple's entries stay in registers; read from the array inside
    the RiSPA loop they would be loaded again after every store to an output array)."""
    return (scalar[0, m, 0], scalar[1, m, 0], scalar[2, m, 0], scalar[3, m, 0],
            scalar[4, m, 0], scalar[5, m, 0], scalar[6, m, 0], scalar[7, m, 0],
            scalar[8, m, 0], scalar[9, m, 0], scalar[10, m, 0], scalar[11, m, 0],
            scalar[12, m, 0], scalar[13, m, 0], scalar[14, m, 0], scalar[15, m, 0],
            scalar[16, m, 0], scalar[17, m, 0], scalar[18, m, 0], scalar[19, m, 0])


member_scalars = compiled_or_python(_member_scalars, inline=True)


#: the forces :func:`rispa_forces` gives, in its order (N, signed: a push toward larger x is
#: positive); :func:`plant_rhs` sums them in this order
FORCE_TERMS = ('pneumatic', 'spring', 'stiffening', 'viscoelastic', 'friction', 'damping',
               'stop_spring', 'stop_damper', 'coupling', 'food', 'closure', 'rest')


def _rispa_forces(k: tuple, x: float, v: float, s: float, h: float, chamber: float,
                  coupling: float, k_t: float, k_conduit: float, k_ve: float, c_t: float,
                  area0: float, radius: float, food_w0: float, rest_force: float,
                  closure_gap: float) -> tuple:
    """Each force on one RiSPA (:data:`FORCE_TERMS`, N): at displacement ``x``, velocity ``v``,
    the viscoelastic branch at ``s``, the friction force ``h``, its chamber's pressure
    ``chamber``; ``coupling``: the coupling Laplacian's row times every RiSPA's
    ``k_cp x + c_cp v``; the RiSPA's constants (rows ``R_*``) and ``k``, the rig's
    (:func:`member_scalars`).

    Plain floats in, a tuple out: compiled callers inline it with nothing to count (an array
    handed to an inlined function is reference-counted at every call: measured, a third more
    time for the whole plant step).
    """
    span = k[S_MAX] - k[S_NEUTRAL]
    ds_ = x - k[S_NEUTRAL]
    dps = max(ds_, 0.0)
    penetration = max(x - k[S_MAX], 0.0) + min(x - k[S_MIN], 0.0)
    eps_f = k[S_EPSF]
    smooth_s = math.sqrt(ds_ * ds_ + eps_f * eps_f)
    ratio_s = k[S_RREF] / (radius - ds_)
    gap_s = ds_ - closure_gap
    eps_cl = k[S_EPSCL]
    return (area0 * (1.0 - k[S_SLOPE] * ds_ / span) * chamber,
            -(k_t + k_conduit) * ds_,
            -(k_t * k[S_STIFFENING] * (dps * dps * dps) / (3.0 * (span * span))),
            -(k_ve * (x - s)),
            -h,
            -(c_t * v),
            -(k[S_KSTOP] * penetration),
            -(k[S_CSTOP] * v * (1.0 if penetration != 0.0 else 0.0)),
            -coupling,
            -(food_w0 * (ratio_s * ratio_s) * (k[S_KF] * 0.5 * (ds_ + smooth_s) + k[S_CF] * v)),
            -(k[S_KCL] * 0.5 * (gap_s + math.sqrt(gap_s * gap_s + eps_cl * eps_cl))),
            rest_force)


rispa_forces = compiled_or_python(_rispa_forces, inline=True)


def _rispa_slopes(k: tuple, m: int, i: int, y: np.ndarray, rispa: np.ndarray,
                  channel_of: np.ndarray, n: int, c: int) -> tuple:
    """The state-dependent Jacobian entries of RiSPA ``i`` of member ``m`` at its state
    ``y[m]`` (``k``: its :func:`member_scalars`): the
    sum of :func:`rispa_forces` (less the coupling, which is linear) differentiated by x and by
    v, by the chamber pressure (the effective area), and the friction row's
    dh'/dv and dh'/dh. Returns (df/dx, df/dv, df/dp_chamber, dh'/dv, dh'/dh)."""
    r_ref, k_f, c_f = k[S_RREF], k[S_KF], k[S_CF]
    eps_f, sigma, f_c = k[S_EPSF], k[S_SIGMA], k[S_FC]
    eps_v, k_stop, c_stop = k[S_EPSV], k[S_KSTOP], k[S_CSTOP]
    stiffening, slope = k[S_STIFFENING], k[S_SLOPE]
    x_min, neutral, x_max = k[S_MIN], k[S_NEUTRAL], k[S_MAX]
    k_cl, eps_cl = k[S_KCL], k[S_EPSCL]
    span = x_max - neutral
    k_t, k_conduit = rispa[R_STIFF, m, i], rispa[R_CONDUIT, m, i]
    k_ve, c_t, area0 = rispa[R_VE, m, i], rispa[R_DAMP, m, i], rispa[R_AREA, m, i]
    x = y[m, i]
    v = y[m, n + i]
    h = y[m, 3 * n + i]
    chamber = y[m, 4 * n + 2 * c + channel_of[i]]
    d = x - neutral
    d_plus = max(d, 0.0)
    in_contact = 1.0 if (x > x_max) or (x < x_min) else 0.0
    free_radius = rispa[R_RADIUS, m, i] - d
    ratio = r_ref / free_radius
    weight = rispa[R_FOOD, m, i] * (ratio * ratio)
    weight_slope = 2.0 * weight / free_radius
    smooth = math.sqrt(d * d + eps_f * eps_f)
    food_elastic = k_f * 0.5 * (d + smooth)
    food_elastic_slope = k_f * 0.5 * (1.0 + d / smooth)
    gap = d - rispa[R_GAP, m, i]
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
    # |v| with a rounded corner that is exactly 0 at rest keeps the Jacobian continuous
    root = math.sqrt(v * v + eps_v * eps_v)
    return (dfdx, dfdv, area0 * (1.0 - slope * d / span),
            sigma * (1.0 - v / root * h / f_c), -sigma * (root - eps_v) / f_c)


rispa_slopes = compiled_or_python(_rispa_slopes, inline=True)


def _plant_rhs(m: int, state: np.ndarray, rispa: np.ndarray, scalar: np.ndarray,
               fill: np.ndarray, orifice: np.ndarray, channel_of: np.ndarray,
               inputs: np.ndarray, z: np.ndarray, f: np.ndarray) -> None:
    """dy/dt of member ``m`` at ``state`` (its 4n + 3c state vector) into ``f``.

    ``rispa`` (RISPA_ROWS, members, n), ``scalar`` (SCALARS, members, 1), ``fill`` and
    ``orifice`` (members, c), ``channel_of`` (n,), ``inputs`` (6, members, c): pressure
    set-point, vacuum set-point, pressure rate, vacuum rate, line (1.0 pressure, 0.0 vacuum),
    leak rate. ``z`` (n,): scratch.
    """
    n = rispa.shape[2]
    c = fill.shape[1]
    k = member_scalars(scalar, m)
    k_cp, c_cp = k[S_KCP], k[S_CCP]
    sigma, f_c, eps_v = k[S_SIGMA], k[S_FC], k[S_EPSV]
    tau, crit = k[S_TAU], k[S_B]
    for i in range(n):
        z[i] = k_cp * state[i] + c_cp * state[n + i]
    for i in range(n):
        coupling = rispa[R_LDIAG, m, i] * z[i]
        if i > 0:
            coupling += rispa[R_LSUB, m, i] * z[i - 1]
        if i < n - 1:
            coupling += rispa[R_LSUP, m, i] * z[i + 1]
        (pneumatic, spring, stiffening, viscoelastic, friction, damping, stop_spring,
         stop_damper, coupling, food, closure, rest) = rispa_forces(
            k, state[i], state[n + i], state[2 * n + i], state[3 * n + i],
            state[4 * n + 2 * c + channel_of[i]], coupling, rispa[R_STIFF, m, i],
            rispa[R_CONDUIT, m, i], rispa[R_VE, m, i], rispa[R_DAMP, m, i],
            rispa[R_AREA, m, i], rispa[R_RADIUS, m, i], rispa[R_FOOD, m, i],
            rispa[R_REST, m, i], rispa[R_GAP, m, i])
        total = (pneumatic + spring + stiffening + viscoelastic + friction + damping
                 + stop_spring + stop_damper + coupling + food + closure + rest)
        xs = state[i]
        vs = state[n + i]
        hs = state[3 * n + i]
        f[i] = vs
        f[n + i] = total / rispa[R_MASS, m, i]
        f[2 * n + i] = (xs - state[2 * n + i]) / tau
        f[3 * n + i] = sigma * (vs - (math.sqrt(vs * vs + eps_v * eps_v) - eps_v) * hs / f_c)
    for j in range(c):
        pp = state[4 * n + j]
        pv = state[4 * n + c + j]
        pc = state[4 * n + 2 * c + j]
        f[4 * n + j] = inputs[2, m, j] * (inputs[0, m, j] - pp)
        f[4 * n + c + j] = inputs[3, m, j] * (inputs[1, m, j] - pv)
        line_s = pp if inputs[4, m, j] != 0.0 else pv
        flow_s = fill[m, j] * (line_s - pc)
        if orifice[m, j] > 0.0:
            flow_s = orifice_rate(line_s, pc, orifice[m, j], crit)[0]
        f[4 * n + 2 * c + j] = flow_s - inputs[5, m, j] * pc


plant_rhs = compiled_or_python(_plant_rhs, inline=True)
