"""Closed loop on the nominal model, integrated here (scipy's ZOH / ODE solvers), not by the code.

Reference: the paper's ACW, 0.05 Hz, 4 mm amplitude around the 6 mm offset, each channel lagging
by its distance along the antrum at 2 mm/s (one PA -> TA pass in ~60 s). The plant of each
channel is its bellows' radial block m r'' + c_t r' + k_t r = u (all bellows of a channel are
identical, start together and get the same pressure, so one block per channel is the whole
radial state; the angles carry no input and never feed back).

RMSE bounds, derived (omega = 2 pi 0.05 1/s, A = 4 mm, dt the control step, tau_f the rate filter):

* open loop: the plant's slow time constant c/k = 1.5 s >> dt, so holding u_ff(t_k) over a
  step acts as a dt/2 delay: y(t) = r(t - dt/2) + O(dt^2), error amplitude A omega dt / 2,
  RMSE_ol = A omega dt / (2 sqrt 2). Asserted within 10 % (the O((omega dt)^2) terms are 1e-4).
* FH-SDRE and FL (force-weighted): the same hold error is the only excitation (the feedforward
  is exact on the nominal model); the loop divides it by |1 + L(j omega)|, with
  L = (K_p + K_v j omega / (1 + j omega tau_f)) / (k + j omega c) from the gains (computed here with
  scipy's ARE). Bound: RMSE <= 1.5 |S| RMSE_ol (margin for the sampled loop's phase).
* PD (no feedforward): e = -r / (1 + P C), P = 1 / (m s^2 + c s + k),
  C = kp + kd s / (1 + tau_f s): RMSE_pd = A |1 / (1 + P C)(j omega)| / sqrt 2 = 0.36 mm with the
  paper's kp = 5 N/mm, kd = 1 N.s/mm. Asserted within 3 % (the hold adds less than RMSE_ol).
"""

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp
from scipy.signal import cont2discrete

from gastro_control.config import ControllerConfig
from gastro_control.controllers import (
    CONTROLLER_NAMES,
    ControllerInputError,
    UnknownControllerError,
    make_controller,
)
from gastro_control.metrics import rmse
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
MASS, K_T, C_T = 1e-6, 0.65, 1.0                     # N.s^2/mm, N/mm, N.s/mm
OMEGA = 2.0 * math.pi * 0.05
AMPLITUDE_M = 0.004
OFFSET_M = 0.006
WAVE_SPEED_M_S = 0.002


@pytest.fixture(scope='module')
def rig():
    return load_rig(RIG_FILE)


def acw_reference(rig, t_s: float) -> ReferenceSample:
    lag = np.array([channel.position_m for channel in rig.channels]) / WAVE_SPEED_M_S
    phase = OMEGA * (t_s - lag)
    return ReferenceSample(
        t_s=t_s, position_m=OFFSET_M + AMPLITUDE_M * np.sin(phase),
        velocity_m_s=AMPLITUDE_M * OMEGA * np.cos(phase),
        acceleration_m_s2=-AMPLITUDE_M * OMEGA ** 2 * np.sin(phase))


def plant_step(dt_s: float):
    """Exact ZOH of the radial block in mm, N, s (scipy.signal, independent of the code)."""
    a = np.array([[0.0, 1.0], [-K_T / MASS, -C_T / MASS]])
    b = np.array([[0.0], [1.0 / MASS]])
    ad, bd, *_ = cont2discrete((a, b, np.eye(2), np.zeros((2, 1))), dt_s, method='zoh')
    return ad, bd[:, 0]


def run_closed_loop(rig, controller, *, duration_s: float, dt_s: float,
                    initial_offset_mm: float = 0.0):
    """Simulate all channels; returns times, measured (m), reference (m), force (N), pressures."""
    ad, bd = plant_step(dt_s)
    start = acw_reference(rig, 0.0)
    # state [r from neutral (mm), r_dot (mm/s)] per channel, starting on the reference
    state = np.vstack([(start.position_m - OFFSET_M) * 1000.0 + initial_offset_mm,
                       np.zeros(len(rig.channels))])
    steps = int(round(duration_s / dt_s))
    measured = np.empty((steps, len(rig.channels)))
    reference = np.empty_like(measured)
    force = np.empty_like(measured)
    pressure = np.empty_like(measured)
    vacuum = np.empty_like(measured)
    for k in range(steps):
        t = k * dt_s
        ref = acw_reference(rig, t)
        y = OFFSET_M + state[0] / 1000.0
        commands = controller.update(t, dt_s, y, ref)
        measured[k], reference[k] = y, ref.position_m
        force[k] = commands.force_n
        pressure[k], vacuum[k] = commands.pressure_cmd_pa, commands.vacuum_cmd_pa
        state = ad @ state + np.outer(bd, commands.force_n)
    return np.arange(steps) * dt_s, measured, reference, force, pressure, vacuum


def window_rmse_mm(times, measured, reference, start_s: float) -> np.ndarray:
    chosen = times >= start_s
    return np.array([rmse(measured[chosen, i] * 1000.0, reference[chosen, i] * 1000.0)
                     for i in range(measured.shape[1])])


def sensitivity(kp: float, kv: float, tau_f: float) -> float:
    s = 1j * OMEGA
    plant = 1.0 / (MASS * s * s + C_T * s + K_T)
    loop = plant * (kp + kv * s / (1.0 + tau_f * s))
    return abs(1.0 / (1.0 + loop))


def lqr_radial_gain(q: float, r: float) -> np.ndarray:
    a = np.array([[0.0, 1.0], [-K_T / MASS, -C_T / MASS]])
    b = np.array([[0.0], [1.0 / MASS]])
    p = scipy.linalg.solve_continuous_are(a, b, q * np.eye(2), r * np.eye(1))
    return (b.T @ p)[0] / r


# 50 Hz keeps the suite quick; the rate filter is scaled with the step (dt / tau_f = 0.1, the
# sampled loop's margin is set by that ratio) and every bound below is derived for this dt.
DT = 0.02
TAU_F = 0.2
OPEN_LOOP_RMSE_MM = AMPLITUDE_M * 1000.0 * OMEGA * DT / (2.0 * math.sqrt(2.0))


def test_open_loop_rmse_is_the_hold_delay(rig) -> None:
    # (the line by the force's sign, as the derivation assumes: the default line rule holds
    # the line until the reference's force passes the other regulator's lower end, and this
    # ideal plant, unlike the rig, would take the force inside that band: +12 % here)
    controller = make_controller('open_loop', rig, ControllerConfig(switching_rule='force'))
    times, y, r, *_ = run_closed_loop(rig, controller, duration_s=60.0, dt_s=DT)
    errors = window_rmse_mm(times, y, r, 20.0)
    np.testing.assert_allclose(errors, OPEN_LOOP_RMSE_MM, rtol=0.10)


def test_fh_sdre_tracks_within_its_derived_bound(rig) -> None:
    config = ControllerConfig(velocity_filter_s=TAU_F)
    controller = make_controller('fh_sdre', rig, config)
    times, y, r, force, pressure, vacuum = run_closed_loop(rig, controller, duration_s=60.0,
                                                           dt_s=DT)
    kp, kv = lqr_radial_gain(config.q_weight, config.r_weight)
    bound = 1.5 * sensitivity(kp, kv, config.velocity_filter_s) * OPEN_LOOP_RMSE_MM
    errors = window_rmse_mm(times, y, r, 20.0)
    assert np.all(errors <= bound), (errors, bound)
    # It is feedback that brings it below the open loop's hold error.
    assert np.all(errors < 0.5 * OPEN_LOOP_RMSE_MM)
    assert np.all((pressure == 0.0) | (vacuum == 0.0))


def test_fl_lqr_tracks_within_its_derived_bound(rig) -> None:
    config = ControllerConfig(velocity_filter_s=TAU_F)
    controller = make_controller('fl_lqr', rig, config)
    times, y, r, *_ = run_closed_loop(rig, controller, duration_s=60.0, dt_s=DT)
    # FL's feedback force: M v + K e + C e_dot with v = -k [e, e_dot], k for R_v = m^2 r.
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    r_v = config.r_weight * MASS ** 2
    p = scipy.linalg.solve_continuous_are(a, b, config.q_weight * np.eye(2), r_v * np.eye(1))
    k = (b.T @ p)[0] / r_v
    kp, kv = MASS * k[0] - K_T, MASS * k[1] - C_T
    bound = 1.5 * sensitivity(kp, kv, config.velocity_filter_s) * OPEN_LOOP_RMSE_MM
    errors = window_rmse_mm(times, y, r, 20.0)
    assert np.all(errors <= bound), (errors, bound)


def test_pd_rmse_matches_its_frequency_response(rig) -> None:
    config = ControllerConfig(velocity_filter_s=TAU_F)
    controller = make_controller('pd', rig, config)
    times, y, r, *_ = run_closed_loop(rig, controller, duration_s=60.0, dt_s=DT)
    s = 1j * OMEGA
    plant = 1.0 / (MASS * s * s + C_T * s + K_T)
    pd = config.kp_n_per_mm + config.kd_ns_per_mm * s / (1.0 + config.velocity_filter_s * s)
    expected = AMPLITUDE_M * 1000.0 * abs(1.0 / (1.0 + plant * pd)) / math.sqrt(2.0)
    assert expected == pytest.approx(0.36, abs=0.01)
    errors = window_rmse_mm(times, y, r, 20.0)
    np.testing.assert_allclose(errors, expected, rtol=0.03)


def test_literal_fl_holds_an_error_the_force_weighted_one_removes(rig) -> None:
    # R on v literally: the outer loop's force is M v ~ 1e-5 N/mm, nothing pulls an error back;
    # it wanders with the hold errors instead of decaying.
    # (the line by the force's sign: the laws' own forces reach this ideal plant, whatever the
    # reference's force says of the line)
    results = {}
    rule = {'velocity_filter_s': TAU_F, 'switching_rule': 'force'}
    for name, config in (
            ('literal', ControllerConfig(fl_input_weight='acceleration', **rule)),
            ('force', ControllerConfig(**rule)),
            ('sdre', ControllerConfig(**rule))):
        controller = make_controller('fh_sdre' if name == 'sdre' else 'fl_lqr', rig, config)
        times, y, r, *_ = run_closed_loop(rig, controller, duration_s=10.0, dt_s=DT,
                                          initial_offset_mm=1.0)
        late = times >= 8.0
        results[name] = np.max(np.abs(y[late] - r[late]), axis=0) * 1000.0
    assert np.all(results['literal'] > 0.2), results['literal']
    # the closed-loop slow pole is ~ -1 1/s: after 8 s e^-8 of the 1 mm is left
    assert np.all(results['force'] < 0.01), results['force']
    assert np.all(results['sdre'] < 0.01), results['sdre']


def test_feedback_linearization_cancels_the_model_exactly(rig) -> None:
    # Continuous time, true state: with u from the FL law the error must obey e'' = v = -k e.
    config = ControllerConfig(fl_input_weight='acceleration')
    controller = make_controller('fl_lqr', rig, config)
    gain = controller.active_law.lqr_gain
    channels = len(rig.channels)
    e0 = np.linspace(-1.0, 1.5, channels)            # mm

    def rhs(t, flat):
        r_mm, v_mm_s = flat[:channels], flat[channels:]
        ref = acw_reference(rig, t)
        force, valid = controller.compute_demand(
            t, 0.0, OFFSET_M + r_mm / 1000.0, ref, velocity_m_s=v_mm_s / 1000.0)
        assert valid.all()
        accel = (force - C_T * v_mm_s - K_T * r_mm) / MASS
        return np.concatenate([v_mm_s, accel])

    start = acw_reference(rig, 0.0)
    r0 = (start.position_m - OFFSET_M) * 1000.0 + e0
    v0 = start.velocity_m_s * 1000.0
    # Once the model is cancelled the closed loop is not stiff (poles -1, -10 1/s), so an
    # explicit high-order solver fits; Radau's finite-difference Jacobian of (u - c v - k r) / m
    # would be rounding noise divided by m = 1e-6.
    solution = solve_ivp(rhs, (0.0, 4.0), np.concatenate([r0, v0]), method='DOP853',
                         t_eval=np.linspace(0.0, 4.0, 9), rtol=1e-10, atol=1e-12)
    assert solution.success
    closed = np.array([[0.0, 1.0], [-gain[0], -gain[1]]])
    for index, t in enumerate(solution.t):
        ref = acw_reference(rig, t)
        error = solution.y[:channels, index] - (ref.position_m - OFFSET_M) * 1000.0
        expected = (scipy.linalg.expm(closed * t) @ np.vstack([e0, np.zeros(channels)]))[0]
        np.testing.assert_allclose(error, expected, atol=1e-8)


def test_ten_minutes_without_nan_or_blow_up(rig) -> None:
    # Coarse step: 0.1 s still samples the 20 s period 200 times and stays well inside the
    # sampled loop's limit for the LQR gain (~9 N/mm on c_t = 1 N.s/mm: K dt / c_t ~ 1); the rate
    # filter is scaled with it (dt / tau_f = 0.1) to keep its margin.
    dt = 0.1
    config = ControllerConfig(velocity_filter_s=1.0)
    hold_error_mm = AMPLITUDE_M * 1000.0 * OMEGA * dt / 2.0          # peak, open loop
    s = 1j * OMEGA
    pd = config.kp_n_per_mm + config.kd_ns_per_mm * s / (1.0 + config.velocity_filter_s * s)
    plant = MASS * s * s + C_T * s + K_T
    pd_peak_mm = AMPLITUDE_M * 1000.0 * abs(1.0 / (1.0 + pd / plant))
    # pid: PD plus ki / s (the error's peak from the loop's frequency response, as for PD)
    pid = pd + config.law_parameter('ki_n_per_mm_s') / s
    pid_peak_mm = AMPLITUDE_M * 1000.0 * abs(1.0 / (1.0 + pid / plant))
    bounds = {'pd': 1.1 * pd_peak_mm + hold_error_mm, 'pid': 1.1 * pid_peak_mm + hold_error_mm}
    for name in CONTROLLER_NAMES:
        controller = make_controller(name, rig, config)
        times, y, r, force, pressure, vacuum = run_closed_loop(
            rig, controller, duration_s=600.0, dt_s=dt)
        assert np.all(np.isfinite(y)) and np.all(np.isfinite(force)), name
        late = times > 60.0
        worst = np.max(np.abs(y[late] - r[late])) * 1000.0
        # an admittance law with no contact force computes what its inner law computes
        bound = bounds.get(name.removeprefix('admittance_'), 1.5 * hold_error_mm)
        assert worst < bound, (name, worst)
        assert np.all(pressure <= rig.limits.pressure_max_pa) and np.all(pressure >= 0.0)
        assert np.all(vacuum >= rig.limits.vacuum_min_pa) and np.all(vacuum <= 0.0)
        # and the error is periodic, not creeping: last period like the one 8 minutes earlier
        last = window_rmse_mm(times, y, r, 580.0)
        early = window_rmse_mm(times[(times >= 100.0) & (times < 120.0)],
                               y[(times >= 100.0) & (times < 120.0)],
                               r[(times >= 100.0) & (times < 120.0)], 100.0)
        np.testing.assert_allclose(last, early, rtol=0.05, atol=1e-4)


def test_a_nan_channel_is_zeroed_and_the_others_do_not_notice(rig) -> None:
    reference = acw_reference(rig, 3.0)
    measured = reference.position_m + 0.0005
    clean = make_controller('fh_sdre', rig)
    faulty = make_controller('fh_sdre', rig)
    for k in range(5):
        t = 3.0 + 0.005 * k
        ok = clean.update(t, 0.005, measured, reference)
        broken = measured.copy()
        broken[2] = np.nan
        out = faulty.update(t, 0.005, broken, reference)
    assert not out.valid[2] and out.valid[[0, 1, 3, 4, 5, 6]].all()
    assert out.pressure_cmd_pa[2] == 0.0 and out.vacuum_cmd_pa[2] == 0.0 and out.force_n[2] == 0.0
    assert np.isnan(faulty.velocity_estimate_m_s[2])
    others = [0, 1, 3, 4, 5, 6]
    np.testing.assert_array_equal(out.pressure_cmd_pa[others], ok.pressure_cmd_pa[others])
    np.testing.assert_array_equal(out.vacuum_cmd_pa[others], ok.vacuum_cmd_pa[others])
    # back with a good value: valid again at once, rate restarting from zero
    out = faulty.update(3.03, 0.005, measured, reference)
    assert out.valid.all()


def test_velocity_estimate_follows_a_ramp(rig) -> None:
    controller = make_controller('pd', rig, ControllerConfig(velocity_filter_s=0.1))
    zero = np.zeros(len(rig.channels))
    reference = ReferenceSample(0.0, np.full(len(rig.channels), OFFSET_M), zero, zero)
    speed = 0.002                                   # 2 mm/s
    for k in range(400):                            # 2 s = 20 filter time constants
        t = 0.005 * k
        controller.update(t, 0.005, np.full(len(rig.channels), OFFSET_M + speed * t), reference)
    np.testing.assert_allclose(controller.velocity_estimate_m_s, speed, rtol=1e-6)


def test_inputs_are_checked(rig) -> None:
    controller = make_controller('pd', rig)
    reference = acw_reference(rig, 0.0)
    with pytest.raises(ControllerInputError, match='one value per channel'):
        controller.update(0.0, 0.005, np.zeros(3), reference)
    with pytest.raises(UnknownControllerError, match='known: fh_sdre'):
        make_controller('lqg', rig)
