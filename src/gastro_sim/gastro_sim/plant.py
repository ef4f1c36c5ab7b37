"""The truth plant: 12 RiSPAs and 7 pneumatic channels as one stiff ODE (pure, no rclpy).

Units are SI throughout, taken literally from Table 3 (m = 1 g, c_t = 1000 N.s/m): the velocity
pole sits near -c_t/m = -1e6 1/s while the motion that matters is slower than 1 1/s. That ODE is
stiff on purpose (it is what the rig's numbers say) and is integrated with the L-stable,
second-order Rosenbrock method ROS2 (Verwer, Spee, Blom, Hundsdorfer 1999) on the analytic
Jacobian: the fast pole is damped exactly as the physics damps it, at any step size, and the slow
motion is second-order accurate. The tests check it against scipy's Radau at tight tolerances.

State, per RiSPA i (12): x_i displacement (0 = full vacuum, 6 mm neutral, 18 mm most pressure),
v_i velocity, s_i the viscoelastic branch's dashpot position, h_i the Dahl friction force; per
channel j (7): the pressure regulator's output, the vacuum regulator's output, the chamber (bellows
+ tubing) pressure, all gauge Pa.

Forces on RiSPA i (what the controllers' linear model k_t, c_t, m lacks is marked *):
  * pneumatic  A_i(x) p_chamber        A_i falls linearly with extension (bellows effective area)
  * spring     -k_i d - k_i beta d+^3 / (3 D^2) - k_conduit,i d
               (d = x - neutral, D = max - neutral)
  * SLS        -k_ve (x - s),  ds/dt = (x - s) / tau_ve      one-term Prony series: creep/relaxation
  * friction   -h,  dh/dt = sigma (v - |v| h / F_c)          Dahl: rate-independent hysteresis
    damping    -c_i v
  * stops      penalty spring + damper outside [min_m, max_m]
  * coupling   -k_cp (L x) - c_cp (L v)                      L: Laplacian of neighbouring RiSPAs
  * food       -w_i(x) (k_f softplus(d) + c_f v),  w = fill fraction * (R_ref / (R_i - d))^2
  * closure    -k_cl softplus(d - gap_i)   the closing walls meet the conduit (gap_i = R_i - r_cl:
               TA, the narrowest segment, first); off at k_cl = 0
  * rest       +F_rest,i  a constant per RiSPA (its unpressurised rest is not exactly at 6 mm,
               plus the rig's fluctuations, which gastro_sim.rig_effects moves between steps)

Chamber filling: the linear fill rate (time constant per RiSPA), or, when the line's sonic
conductance is set, ISO 6358 orifice flow from the connected line (choked below the critical
pressure ratio b, the elliptic subsonic law above it, laminar (linear) above 0.999).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from gastro_description.rig import Rig
from gastro_sim.config import SimConfig
from gastro_sim.plant_kernel import (
    FORCE_TERMS,
    R_AREA,
    R_CONDUIT,
    R_DAMP,
    R_FOOD,
    R_GAP,
    R_LDIAG,
    R_LSUB,
    R_LSUP,
    R_RADIUS,
    R_REST,
    R_STIFF,
    R_VE,
    member_constants,
    member_scalars,
    orifice_rate,
    plant_rhs,
    rispa_forces,
    rispa_slopes,
)

__all__ = [
    'PlantInputs',
    'PlantLayout',
    'PlantParameters',
    'TruthPlant',
    'build_plant_parameters',
    'orifice_flow',
    'rosenbrock2_step',
]

#: ISO 6358 reference pressure of the sonic conductance's ANR volume (100 kPa).
ANR_PRESSURE_PA = 100000.0


def orifice_flow(line_pa, chamber_pa, gain_per_s, critical_ratio: float):
    """ISO 6358 flow into the chamber as a pressure rate (Pa/s), and its two slopes, element
    by element on arrays (:func:`gastro_sim.plant_kernel.orifice_rate`, the one source).
    Returns (rate, d rate / d line, d rate / d chamber)."""
    line, chamber, gain = np.broadcast_arrays(np.asarray(line_pa, dtype=float),
                                              np.asarray(chamber_pa, dtype=float),
                                              np.asarray(gain_per_s, dtype=float))
    out = np.empty((3,) + line.shape)
    for index in np.ndindex(line.shape):
        out[(slice(None),) + index] = orifice_rate(float(line[index]), float(chamber[index]),
                                                   float(gain[index]), float(critical_ratio))
    return out[0], out[1], out[2]

#: ROS2's gamma: 1 + 1/sqrt(2) makes the method L-stable.
ROS2_GAMMA = 1.0 + 1.0 / math.sqrt(2.0)


@dataclass(frozen=True)
class PlantLayout:
    """Where each quantity sits in the state vector."""

    rispas: int
    channels: int

    @property
    def size(self) -> int:
        return 4 * self.rispas + 3 * self.channels

    def block(self, name: str) -> slice:
        n, c = self.rispas, self.channels
        starts = {'x': 0, 'v': n, 's': 2 * n, 'h': 3 * n,
                  'p_pressure': 4 * n, 'p_vacuum': 4 * n + c, 'p_chamber': 4 * n + 2 * c}
        width = n if name in ('x', 'v', 's', 'h') else c
        return slice(starts[name], starts[name] + width)


@dataclass(frozen=True)
class PlantParameters:
    """Every constant of the truth plant, per RiSPA (arrays of 12) or per channel (7)."""

    mass_kg: np.ndarray
    stiffness_n_per_m: np.ndarray
    damping_ns_per_m: np.ndarray
    area0_m2: np.ndarray
    conduit_stiffness_n_per_m: np.ndarray
    viscoelastic_stiffness_n_per_m: np.ndarray
    viscoelastic_time_constant_s: float
    stiffening: float
    area_slope: float
    friction_force_n: float
    friction_stiffness_n_per_m: float
    velocity_smoothing_m_per_s: float
    stop_stiffness_n_per_m: float
    stop_damping_ns_per_m: float
    coupling_laplacian: np.ndarray
    coupling_stiffness_n_per_m: float
    coupling_damping_ns_per_m: float
    lumen_radius_m: np.ndarray
    food_weight0: np.ndarray
    food_reference_radius_m: float
    food_stiffness_n_per_m: float
    food_damping_ns_per_m: float
    food_smoothing_m: float
    channel_of_rispa: np.ndarray
    fill_rate_per_s: np.ndarray
    min_m: float
    neutral_m: float
    max_m: float
    # rig-like effects (gastro_sim.rig_effects), all off by default
    rest_force_n: np.ndarray | None = None
    closure_gap_m: np.ndarray | None = None
    closure_stiffness_n_per_m: float = 0.0
    closure_smoothing_m: float = 3.0e-4
    orifice_gain_per_s: np.ndarray | None = None
    orifice_critical_ratio: float = 0.3

    def __post_init__(self) -> None:
        n, c = len(self.mass_kg), len(self.fill_rate_per_s)
        for name, size in (('rest_force_n', n), ('closure_gap_m', n),
                           ('orifice_gain_per_s', c)):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.full(size, 1.0 if name == 'closure_gap_m'
                                                       else 0.0))

    @property
    def orifice(self) -> bool:
        return bool(np.any(self.orifice_gain_per_s > 0.0))


@dataclass(frozen=True)
class PlantInputs:
    """What the discrete pneumatics hold constant over one integration step (per channel)."""

    pressure_setpoint_pa: np.ndarray
    vacuum_setpoint_pa: np.ndarray
    pressure_rate_per_s: np.ndarray
    vacuum_rate_per_s: np.ndarray
    line_is_pressure: np.ndarray
    leak_rate_per_s: np.ndarray


def build_plant_parameters(rig: Rig, config: SimConfig,
                           rng: np.random.Generator) -> PlantParameters:
    """The truth plant's constants: Table 3 times the configured mismatch and a seeded spread."""
    infos = rig.rispas
    n = len(infos)
    mismatch = config.mismatch
    mech = config.mechanics

    def spread() -> np.ndarray:
        # Clipped at 3 sd so no RiSPA ever gets a non-physical (negative) constant.
        return 1.0 + mismatch.spread * np.clip(rng.standard_normal(n), -3.0, 3.0)

    channel_of = np.zeros(n, dtype=int)
    area0 = np.zeros(n)
    for j, channel in enumerate(rig.channels):
        for index in channel.rispas:
            channel_of[index - 1] = j
            area0[index - 1] = channel.effective_area_m2
    mass = rig.rispa.mass_kg * mismatch.mass_scale * spread()
    stiffness = rig.rispa.k_t_n_per_m * mismatch.stiffness_scale * spread()
    damping = rig.rispa.c_t_ns_per_m * mismatch.damping_scale * spread()
    area = area0 * mismatch.area_scale * spread()
    radius = np.array([info.radius_m for info in infos])
    reference_radius = float(np.max(radius))
    laplacian = np.zeros((n, n))
    for i in range(n - 1):
        laplacian[i, i] += 1.0
        laplacian[i + 1, i + 1] += 1.0
        laplacian[i, i + 1] -= 1.0
        laplacian[i + 1, i] -= 1.0
    rispas_per_channel = np.array([len(channel.rispas) for channel in rig.channels], dtype=float)
    fill_fraction = config.food.volume_m3 / rig.lumen_volume_m3
    friction_force = mech.friction_force_n
    effects = config.effects
    # The unpressurised rest sits off 6 mm by a seeded offset per RiSPA (drawn after the
    # spread, so the nominal plant's draws are unchanged): a preload k_i * offset_i.
    rest_offset = (effects.rest_offset_sd_m * np.clip(rng.standard_normal(n), -3.0, 3.0)
                   if effects.rest_offset_sd_m > 0.0 else np.zeros(n))
    closure_on = effects.closure_stiffness_n_per_m > 0.0
    orifice_gain = np.zeros(len(rig.channels))
    if effects.orifice_conductance_m3_per_s_pa > 0.0:
        orifice_gain = (ANR_PRESSURE_PA * effects.orifice_conductance_m3_per_s_pa
                        / (effects.chamber_volume_m3 * rispas_per_channel))
    return PlantParameters(
        mass_kg=mass,
        stiffness_n_per_m=stiffness,
        damping_ns_per_m=damping,
        area0_m2=area,
        conduit_stiffness_n_per_m=mech.conduit_stiffness_n_per_m * (reference_radius / radius) ** 2,
        viscoelastic_stiffness_n_per_m=mech.viscoelastic_ratio * stiffness,
        viscoelastic_time_constant_s=mech.viscoelastic_time_constant_s,
        stiffening=mech.stiffening,
        area_slope=mech.area_slope,
        friction_force_n=friction_force,
        friction_stiffness_n_per_m=friction_force / mech.friction_presliding_m,
        velocity_smoothing_m_per_s=mech.velocity_smoothing_m_per_s,
        stop_stiffness_n_per_m=mech.stop_stiffness_n_per_m,
        stop_damping_ns_per_m=mech.stop_damping_ns_per_m,
        coupling_laplacian=laplacian,
        coupling_stiffness_n_per_m=mech.coupling_stiffness_n_per_m,
        coupling_damping_ns_per_m=mech.coupling_damping_ns_per_m,
        lumen_radius_m=radius,
        food_weight0=np.full(n, fill_fraction),
        food_reference_radius_m=reference_radius,
        food_stiffness_n_per_m=config.food.stiffness_n_per_m,
        food_damping_ns_per_m=config.food.damping_ns_per_m,
        food_smoothing_m=config.food.contact_smoothing_m,
        channel_of_rispa=channel_of,
        fill_rate_per_s=1.0 / (config.pneumatics.fill_time_constant_s * rispas_per_channel),
        min_m=rig.course.min_m,
        neutral_m=rig.course.neutral_m,
        max_m=rig.course.max_m,
        rest_force_n=stiffness * rest_offset,
        closure_gap_m=(radius - effects.closure_radius_m if closure_on else np.ones(n)),
        closure_stiffness_n_per_m=effects.closure_stiffness_n_per_m,
        orifice_gain_per_s=orifice_gain,
        orifice_critical_ratio=effects.orifice_critical_ratio,
    )


class TruthPlant:
    """Right-hand side and analytic Jacobian of the truth plant's ODE."""

    def __init__(self, params: PlantParameters) -> None:
        self.params = params
        self.layout = PlantLayout(rispas=len(params.mass_kg), channels=len(params.fill_rate_per_s))
        lay = self.layout
        self._x, self._v, self._s, self._h = (lay.block(b) for b in 'xvsh')
        self._pp, self._pv, self._pc = (lay.block(b)
                                        for b in ('p_pressure', 'p_vacuum', 'p_chamber'))
        self._rows = np.arange(lay.rispas)
        # the one right-hand side's constants, as the ensemble's arrays (one member)
        rispa, scalar = member_constants(params)
        self._kernel_constants = (
            np.ascontiguousarray(rispa[:, None, :]), np.ascontiguousarray(scalar[:, None, None]),
            np.ascontiguousarray(np.asarray(params.fill_rate_per_s, dtype=float)[None, :]),
            np.ascontiguousarray(np.asarray(params.orifice_gain_per_s, dtype=float)[None, :]),
            np.ascontiguousarray(params.channel_of_rispa, dtype=np.int64))
        self._scratch = np.empty(lay.rispas)

    def rest_state(self) -> np.ndarray:
        """Every RiSPA at neutral, no pressure anywhere, no stored viscoelastic/friction force."""
        y = np.zeros(self.layout.size)
        y[self._x] = self.params.neutral_m
        y[self._s] = self.params.neutral_m
        return y

    def pneumatic_force_n(self, y: np.ndarray) -> np.ndarray:
        """The pressure's force on each RiSPA (N)."""
        p = self.params
        d = y[self._x] - p.neutral_m
        area = p.area0_m2 * (1.0 - p.area_slope * d / (p.max_m - p.neutral_m))
        return area * y[self._pc][p.channel_of_rispa]

    def forces(self, y: np.ndarray, inputs: PlantInputs) -> dict[str, np.ndarray]:
        """Each force on each RiSPA (N), for the debug output and the tests: those
        :func:`gastro_sim.plant_kernel.plant_rhs` sums (:func:`~gastro_sim.plant_kernel.
        rispa_forces`, the one source), the spring's and the stops' two parts added up."""
        del inputs                      # (no force depends on them: they drive the pressures)
        rispa, scalar, _, _, _ = self._kernel_constants
        k = member_scalars(scalar, 0)
        rows = rispa[:, 0, :]
        x, v, s, h = (y[block] for block in (self._x, self._v, self._s, self._h))
        chamber = y[self._pc][self.params.channel_of_rispa]
        # the Laplacian's row times k_cp x + c_cp v, summed as plant_rhs sums it
        z = self.params.coupling_stiffness_n_per_m * x + self.params.coupling_damping_ns_per_m * v
        coupling = rows[R_LDIAG] * z
        coupling[1:] += rows[R_LSUB, 1:] * z[:-1]
        coupling[:-1] += rows[R_LSUP, :-1] * z[1:]
        terms = np.array([rispa_forces(
            k, x[i], v[i], s[i], h[i], chamber[i], coupling[i], *rows[
                [R_STIFF, R_CONDUIT, R_VE, R_DAMP, R_AREA, R_RADIUS, R_FOOD, R_REST, R_GAP], i])
            for i in range(len(x))]).T
        named = dict(zip(FORCE_TERMS, terms))
        named['spring'] = named['spring'] + named.pop('stiffening')
        named['stops'] = named.pop('stop_spring') + named.pop('stop_damper')
        return named

    def rhs(self, y: np.ndarray, inputs: PlantInputs) -> np.ndarray:
        """dy/dt: :func:`gastro_sim.plant_kernel.plant_rhs`, the right-hand side the simulator's
        compiled step runs (the same forces as :meth:`forces`, summed in one pass)."""
        rispa, scalar, fill, orifice, channel_of = self._kernel_constants
        packed = np.ascontiguousarray(np.stack([
            inputs.pressure_setpoint_pa, inputs.vacuum_setpoint_pa, inputs.pressure_rate_per_s,
            inputs.vacuum_rate_per_s, np.asarray(inputs.line_is_pressure, dtype=float),
            inputs.leak_rate_per_s]).astype(float)[:, None, :])
        dy = np.empty(self.layout.size)
        plant_rhs(0, np.ascontiguousarray(y, dtype=float), rispa, scalar, fill, orifice,
                  channel_of, packed, self._scratch, dy)
        return dy

    def linear_jacobian(self, inputs: PlantInputs) -> np.ndarray:
        """The part of the Jacobian that does not depend on the state (built once per input)."""
        p = self.params
        n = self.layout.rispas
        rows = self._rows
        inv_m = 1.0 / p.mass_kg
        jac = np.zeros((self.layout.size, self.layout.size))
        xs, vs, ss, hs = (blk.start for blk in (self._x, self._v, self._s, self._h))
        jac[xs + rows, vs + rows] = 1.0
        jac[vs:vs + n, xs:xs + n] = (-p.coupling_stiffness_n_per_m * p.coupling_laplacian
                                     * inv_m[:, None])
        jac[vs:vs + n, vs:vs + n] = (-p.coupling_damping_ns_per_m * p.coupling_laplacian
                                     * inv_m[:, None])
        jac[vs + rows, ss + rows] = p.viscoelastic_stiffness_n_per_m * inv_m
        jac[vs + rows, hs + rows] = -inv_m
        tau = p.viscoelastic_time_constant_s
        jac[ss + rows, xs + rows] = 1.0 / tau
        jac[ss + rows, ss + rows] = -1.0 / tau
        channels = np.arange(self.layout.channels)
        pps, pvs, pcs = self._pp.start, self._pv.start, self._pc.start
        jac[pps + channels, pps + channels] = -inputs.pressure_rate_per_s
        jac[pvs + channels, pvs + channels] = -inputs.vacuum_rate_per_s
        jac[pcs + channels, pcs + channels] = -p.fill_rate_per_s - inputs.leak_rate_per_s
        jac[pcs + channels, pps + channels] = p.fill_rate_per_s * inputs.line_is_pressure
        jac[pcs + channels, pvs + channels] = p.fill_rate_per_s * ~inputs.line_is_pressure
        return jac

    def jacobian(self, y: np.ndarray, inputs: PlantInputs,
                 linear_part: np.ndarray | None = None) -> np.ndarray:
        """d(rhs)/dy, analytic (checked against finite differences in the tests).

        ``linear_part`` (from :meth:`linear_jacobian` for the same inputs) saves rebuilding
        the constant entries at every step.
        """
        p = self.params
        rows = self._rows
        rispa, scalar, _, _, channel_of = self._kernel_constants
        state = np.ascontiguousarray(y, dtype=float)
        n, c = self.layout.rispas, self.layout.channels
        # the plant's one set of slopes (plant_kernel.rispa_slopes, as the structured step's)
        k, rows_of_y = member_scalars(scalar, 0), state[None, :]
        dfdx, dfdv, area, dhdv, dhdh = np.array([
            rispa_slopes(k, 0, i, rows_of_y, rispa, channel_of, n, c) for i in range(n)]).T
        inv_m = 1.0 / p.mass_kg
        jac = (self.linear_jacobian(inputs) if linear_part is None else linear_part).copy()
        xs, vs, hs = self._x.start, self._v.start, self._h.start
        jac[vs + rows, xs + rows] += dfdx * inv_m
        jac[vs + rows, vs + rows] += dfdv * inv_m
        jac[vs + rows, self._pc.start + p.channel_of_rispa] = area * inv_m
        if p.friction_force_n > 0.0:
            jac[hs + rows, vs + rows] = dhdv
            jac[hs + rows, hs + rows] = dhdh
        if p.orifice:
            on = p.orifice_gain_per_s > 0.0
            line_pressure = inputs.line_is_pressure
            line = np.where(line_pressure, y[self._pp], y[self._pv])
            _, d_line, d_chamber = orifice_flow(line, y[self._pc], p.orifice_gain_per_s,
                                                p.orifice_critical_ratio)
            channels = np.arange(self.layout.channels)[on]
            pcs = self._pc.start
            jac[pcs + channels, pcs + channels] = (d_chamber - inputs.leak_rate_per_s)[on]
            jac[pcs + channels, self._pp.start + channels] = (d_line * line_pressure)[on]
            jac[pcs + channels, self._pv.start + channels] = (d_line * ~line_pressure)[on]
        return jac


def rosenbrock2_step(plant: TruthPlant, y: np.ndarray, inputs: PlantInputs,
                     h_s: float, *, linear_part: np.ndarray | None = None) -> np.ndarray:
    """One step of ROS2 (L-stable, order 2): inputs held constant over the step.

    (I - g h J) k1 = f(y);  (I - g h J) k2 = f(y + h k1) - 2 k1;  y+ = y + 1.5 h k1 + 0.5 h k2.
    """
    jac = plant.jacobian(y, inputs, linear_part)
    matrix = np.eye(len(y)) - (ROS2_GAMMA * h_s) * jac
    factors = scipy.linalg.lu_factor(matrix, check_finite=False)
    k1 = scipy.linalg.lu_solve(factors, plant.rhs(y, inputs), check_finite=False)
    k2 = scipy.linalg.lu_solve(factors, plant.rhs(y + h_s * k1, inputs) - 2.0 * k1,
                               check_finite=False)
    return y + 1.5 * h_s * k1 + 0.5 * h_s * k2
