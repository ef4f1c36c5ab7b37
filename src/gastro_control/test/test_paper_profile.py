"""The ``paper`` profile against its equations, each evaluated here by hand (scipy, not the code).

For every law the test picks a state (error, its rate, the measured position and velocity) and a
reference, hands the controller the true velocity (so no estimate enters) and compares the force
it asks with the paper's formula evaluated in this file:

* FH-SDRE, Eq. 5 with P from Eq. 6: the differential Riccati equation integrated backward from
  P(t_f) = S with scipy's ``solve_ivp`` (Radau), u = -R^-1 B^T P(tau) [e, e_dot];
* FL, Eqs. 7-11: k from scipy's ``solve_continuous_are`` on the double integrator (Eq. 9) with R
  on v (Eq. 10), v = -k [e, e_dot], u = M v + K q + C q_dot;
* PD: u = -kp e - kd e_dot;

in both readings of u: N per bellows, and kPa of chamber pressure acting through the bellows'
effective area A (force = 1e3 A u, and the model's input matrix is 1e3 A B). Table 3 in mm, N,
s: m = 1 g = 1e-6 N.s^2/mm, k_t = 0.65 N/mm, c_t = 1 N.s/mm. The paper's weights: Q = S = 100 I,
R = I, kp = 5, kd = 1. And the Fig. 5c line rule: pressure line above 6 mm, vacuum below, with a
deadband.
"""

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from gastro_control.allocation import LINE_PRESSURE, LINE_VACUUM
from gastro_control.config import ControllerConfig
from gastro_control.controllers import Controller
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
MASS, K_T, C_T = 1e-6, 0.65, 1.0                     # N.s^2/mm, N/mm, N.s/mm (Table 3)
Q, S, R = 100.0, 100.0, 1.0                          # Q = S = 100 I, R = I
KP, KD = 5.0, 1.0
NEUTRAL_M = 0.006
HORIZON_S = 20.0


@pytest.fixture(scope='module')
def rig():
    return load_rig(RIG_FILE)


def newtons_per_unit(rig, u_unit: str) -> np.ndarray:
    if u_unit == 'newton':
        return np.ones(len(rig.channels))
    return np.array([channel.effective_area_m2 for channel in rig.channels]) * 1e3


def a_state(rig, t_s: float):
    """Measured positions / velocities off a reference: (measured m, velocity m/s, reference)."""
    channels = len(rig.channels)
    reference = ReferenceSample(
        t_s, NEUTRAL_M + np.linspace(-0.003, 0.004, channels),
        np.linspace(0.001, -0.002, channels), np.linspace(-0.0004, 0.0003, channels))
    measured = reference.position_m + np.linspace(0.0008, -0.0011, channels)
    velocity = reference.velocity_m_s + np.linspace(-0.0015, 0.0009, channels)
    return measured, velocity, reference


def errors_mm(measured, velocity, reference):
    return ((measured - reference.position_m) * 1e3, (velocity - reference.velocity_m_s) * 1e3)


def backward_riccati(b_scale: float, taus: list[float]) -> list[np.ndarray]:
    """Eq. 6 for the radial block, dP/dtau = A^T P + P A - P B R^-1 B^T P + Q, P(0) = S."""
    a = np.array([[0.0, 1.0], [-K_T / MASS, -C_T / MASS]])
    b = np.array([[0.0], [b_scale / MASS]])
    g = b @ b.T / R

    def rhs(_tau, flat):
        p = flat.reshape(2, 2)
        return (a.T @ p + p @ a - p @ g @ p + Q * np.eye(2)).ravel()

    solution = solve_ivp(rhs, (0.0, max(taus)), (S * np.eye(2)).ravel(), method='Radau',
                         t_eval=sorted(taus), rtol=1e-10, atol=1e-12)
    assert solution.success, solution.message
    by_tau = {tau: solution.y[:, i].reshape(2, 2) for i, tau in enumerate(solution.t)}
    return [by_tau[tau] for tau in taus], b


def paper(rig, name: str, u_unit: str) -> Controller:
    return Controller(rig, ControllerConfig(profile='paper', u_unit=u_unit), active=name)


@pytest.mark.parametrize('u_unit', ['newton', 'kilopascal'])
def test_fh_sdre_is_eq5_with_p_from_eq6_integrated_backward(rig, u_unit) -> None:
    # re-armed only 1e-8 s before the end, so the last microseconds, where P swings to S, are
    # reached (on this model that is where the gain moves; far from the end it is the LQR's)
    controller = Controller(rig, ControllerConfig(profile='paper', u_unit=u_unit,
                                                  sdre_rearm_s=1e-8), active='fh_sdre')
    scale = newtons_per_unit(rig, u_unit)
    assert np.all(scale == scale[0])       # one effective area on this rig: one Riccati
    # the first tick arms the horizon (tau = 20 s); then 12.5 s and 20 s - 1e-7 s later
    times = [100.0, 112.5, 100.0 + HORIZON_S - 1e-7]
    taus = [HORIZON_S - (t - times[0]) for t in times]
    solutions, b = backward_riccati(scale[0], taus)
    asked = []
    for t, p in zip(times, solutions):
        measured, velocity, reference = a_state(rig, t)
        e, e_dot = errors_mm(measured, velocity, reference)
        u = -(b.T @ p / R) @ np.vstack([e, e_dot])        # Eq. 5, in u_unit
        force, valid = controller.compute_demand(t, 0.005, measured, reference,
                                                 velocity_m_s=velocity)
        assert valid.all()
        np.testing.assert_allclose(force, scale * u[0], rtol=1e-6, atol=1e-9)
        asked.append(force)
    # the same state asks another force near the horizon's end: tau really enters
    assert np.max(np.abs(asked[2] - asked[0]) / np.abs(asked[0])) > 0.05


@pytest.mark.parametrize('u_unit', ['newton', 'kilopascal'])
def test_fl_is_eq7_with_the_lqr_of_eqs_9_to_11_weighting_v(rig, u_unit) -> None:
    controller = paper(rig, 'fl_lqr', u_unit)
    a_star = np.array([[0.0, 1.0], [0.0, 0.0]])
    b_star = np.array([[0.0], [1.0]])
    p = scipy.linalg.solve_continuous_are(a_star, b_star, Q * np.eye(2), R * np.eye(1))
    k = (b_star.T @ p / R)[0]                            # v = -k x (Eq. 10's R on v)
    measured, velocity, reference = a_state(rig, 3.0)
    e, e_dot = errors_mm(measured, velocity, reference)
    v = -(k[0] * e + k[1] * e_dot)
    q = (measured - NEUTRAL_M) * 1e3                     # from the neutral, where K rests
    q_dot = velocity * 1e3
    expected = MASS * v + K_T * q + C_T * q_dot          # Eq. 7, force (N) in either unit
    force, valid = controller.compute_demand(3.0, 0.005, measured, reference,
                                             velocity_m_s=velocity)
    assert valid.all()
    np.testing.assert_allclose(force, expected, rtol=1e-12, atol=1e-15)
    # R on v: k is the double integrator's sqrt(Q/R) closed form, not the force-weighted one
    np.testing.assert_allclose(k, [math.sqrt(Q / R), math.sqrt(Q / R + 2.0 * math.sqrt(Q / R))],
                               rtol=1e-12)


@pytest.mark.parametrize('u_unit', ['newton', 'kilopascal'])
def test_pd_is_kp_e_plus_kd_e_dot(rig, u_unit) -> None:
    controller = paper(rig, 'pd', u_unit)
    measured, velocity, reference = a_state(rig, 2.0)
    e, e_dot = errors_mm(measured, velocity, reference)
    expected = newtons_per_unit(rig, u_unit) * (-KP * e - KD * e_dot)
    force, _ = controller.compute_demand(2.0, 0.005, measured, reference, velocity_m_s=velocity)
    np.testing.assert_allclose(force, expected, rtol=1e-12, atol=1e-15)
    if u_unit == 'kilopascal':
        # 5 kPa/mm on 79 mm^2 is 0.40 N/mm
        np.testing.assert_allclose(5.0 * newtons_per_unit(rig, u_unit), 0.395, rtol=1e-12)


@pytest.mark.parametrize('name', ['fh_sdre', 'pd'])
def test_no_feedforward_on_the_reference(rig, name) -> None:
    # On the reference (e = 0, e_dot = 0) the paper's FH-SDRE and PD ask nothing at all, however
    # the reference moves; the engineered FH-SDRE asks the model's feedforward.
    measured, velocity, reference = a_state(rig, 1.0)
    force, _ = paper(rig, name, 'newton').compute_demand(
        1.0, 0.005, reference.position_m, reference, velocity_m_s=reference.velocity_m_s)
    np.testing.assert_array_equal(force, 0.0)
    if name == 'fh_sdre':
        engineered = Controller(rig, ControllerConfig(), active=name)
        force, _ = engineered.compute_demand(1.0, 0.005, reference.position_m, reference,
                                             velocity_m_s=reference.velocity_m_s)
        r = (reference.position_m - NEUTRAL_M) * 1e3
        feedforward = (MASS * reference.acceleration_m_s2 * 1e3
                       + C_T * reference.velocity_m_s * 1e3 + K_T * r)
        np.testing.assert_allclose(force, feedforward, rtol=1e-12)


def test_fig_5c_line_rule_with_its_deadband(rig) -> None:
    controller = paper(rig, 'pd', 'newton')
    assert controller.allocator.rule == 'measurement'
    band = controller.config.measurement_deadband_m
    channels = len(rig.channels)
    zero = np.zeros(channels)

    def tick(t, measured_m, reference_m):
        reference = ReferenceSample(t, np.full(channels, reference_m), zero, zero)
        out = controller.update(t, 0.005, np.full(channels, measured_m), reference)
        return out, controller.allocator.line

    # (ticks further apart than the rig's minimum dwell, 1 s, unless the dwell is the point)
    dwell = rig.pneumatics.solenoid_min_dwell_s
    assert controller.allocator.min_dwell_s == dwell == pytest.approx(1.0)
    # above 6 mm + band: the pressure line, even while the law asks to pull (commands 0 Pa)
    out, line = tick(0.0, NEUTRAL_M + 2 * band, NEUTRAL_M - 0.002)
    assert np.all(line == LINE_PRESSURE)
    assert np.all(out.pressure_cmd_pa == 0.0) and np.all(out.vacuum_cmd_pa == 0.0)
    # inside the deadband the line holds
    out, line = tick(0.5, NEUTRAL_M - 0.5 * band, NEUTRAL_M - 0.002)
    assert np.all(line == LINE_PRESSURE)
    # below 6 mm - band, but the pressure line is held for less than the dwell: it stays
    out, line = tick(0.995 * dwell, NEUTRAL_M - 2 * band, NEUTRAL_M - 0.002)
    assert np.all(line == LINE_PRESSURE) and np.all(out.vacuum_cmd_pa == 0.0)
    # once held the dwell: the vacuum line, pulling toward a lower reference
    out, line = tick(dwell, NEUTRAL_M - 2 * band, NEUTRAL_M - 0.002)
    assert np.all(line == LINE_VACUUM) and np.all(out.vacuum_cmd_pa < 0.0)
    # and it holds inside the band on the way back up
    out, line = tick(dwell + 1.5, NEUTRAL_M + 0.5 * band, NEUTRAL_M + 0.002)
    assert np.all(line == LINE_VACUUM) and np.all(out.pressure_cmd_pa == 0.0)
    out, line = tick(dwell + 2.0, NEUTRAL_M + 2 * band, NEUTRAL_M + 0.002)
    assert np.all(line == LINE_PRESSURE) and np.all(out.pressure_cmd_pa > 0.0)


def test_one_parameter_selects_the_profile(rig) -> None:
    engineered, literal = ControllerConfig(), ControllerConfig(profile='paper')
    assert (engineered.line_rule, engineered.fl_weighting, engineered.feedforward) == (
        'feedforward', 'force', True)
    assert (literal.line_rule, literal.fl_weighting, literal.feedforward) == (
        'measurement', 'acceleration', False)
