"""Riccati solutions against scipy: the ARE solver, Radau on Eq. 6, closed forms."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.model import build_channel_models
from gastro_control.riccati import (
    FiniteHorizonRiccati,
    RiccatiError,
    lqr_gain,
)
from gastro_description.rig import load_rig


def naive_hamiltonian_solution(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray,
                               s: np.ndarray, time_to_go_s: float) -> np.ndarray:
    """The textbook STM formula with exp(-H tau): correct for mild problems, overflows here.

    The reference that shows the stiffness trap the solver avoids.
    """
    a, b, q, r, s = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (a, b, q, r, s))
    n = a.shape[0]
    g = b @ np.linalg.solve(r, b.T)
    hamiltonian = np.block([[a, -g], [-q, -a.T]])
    with np.errstate(all='ignore'):
        phi = scipy.linalg.expm(-hamiltonian * time_to_go_s)
        top = phi[:n, :n] + phi[:n, n:] @ s
        bottom = phi[n:, :n] + phi[n:, n:] @ s
        if not (np.all(np.isfinite(top)) and np.all(np.isfinite(bottom))):
            return np.full((n, n), np.nan)
        try:
            return np.linalg.solve(top.T, bottom.T).T
        except np.linalg.LinAlgError:
            return np.full((n, n), np.nan)



RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
MASS, K_T, C_T = 1e-6, 0.65, 1.0
RADIAL_A = np.array([[0.0, 1.0], [-K_T / MASS, -C_T / MASS]])
RADIAL_B = np.array([[0.0], [1.0 / MASS]])


@pytest.fixture(scope='module')
def rig():
    return load_rig(RIG_FILE)


def backward_dre(a, b, q, r, s, horizon_s, taus, *, rtol=1e-11, atol=1e-15):
    """Eq. 6 integrated backward from P(t_f) = S with Radau (tau = t_f - t runs forward)."""
    g = b @ np.linalg.solve(r, b.T)
    n = a.shape[0]

    def rhs(_tau, flat):
        p = flat.reshape(n, n)
        return (a.T @ p + p @ a - p @ g @ p + q).ravel()

    identity = np.eye(n)

    def jacobian(_tau, flat):
        # d/dP of A^T P + P A - P G P, row-major vec: kron(X, I) vec(D) = vec(X D) etc.
        p = flat.reshape(n, n)
        return np.kron(a.T - p @ g, identity) + np.kron(identity, (a - g @ p).T)

    solution = solve_ivp(rhs, (0.0, horizon_s), s.ravel(), method='Radau', t_eval=taus,
                         jac=jacobian, rtol=rtol, atol=atol)
    assert solution.success, solution.message
    return [solution.y[:, i].reshape(n, n) for i in range(len(taus))]


def test_lqr_gain_equals_scipy_are_and_the_closed_form() -> None:
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    q, r = 100.0, 1.0
    gain, p = lqr_gain(a, b, q * np.eye(2), r * np.eye(1))
    p_scipy = scipy.linalg.solve_continuous_are(a, b, q * np.eye(2), r * np.eye(1))
    np.testing.assert_allclose(p, p_scipy, rtol=1e-12)
    np.testing.assert_allclose(gain, (b.T @ p_scipy) / r, rtol=1e-12)
    # Double integrator, Q = q I, R = r: k1 = sqrt(q/r), k2 = sqrt(q/r + 2 k1).
    k1 = math.sqrt(q / r)
    np.testing.assert_allclose(gain[0], [k1, math.sqrt(q / r + 2.0 * k1)], rtol=1e-12)


def test_fl_controller_uses_the_are_gain(rig) -> None:
    for weight, r_v in (('acceleration', 1.0), ('force', MASS ** 2)):
        controller = make_controller('fl_lqr', rig,
                                     ControllerConfig(fl_input_weight=weight))
        a = np.array([[0.0, 1.0], [0.0, 0.0]])
        b = np.array([[0.0], [1.0]])
        p = scipy.linalg.solve_continuous_are(a, b, 100.0 * np.eye(2), r_v * np.eye(1))
        np.testing.assert_allclose(controller.active_law.lqr_gain, (b.T @ p)[0] / r_v, rtol=1e-9)


def test_stm_riccati_matches_backward_integration_of_eq6_over_the_horizon() -> None:
    q, r, s = 100.0 * np.eye(2), np.eye(1), 100.0 * np.eye(2)
    horizon = 20.0
    taus = np.array([0.0, 1e-8, 1e-7, 1e-6, 1e-4, 5e-3, 0.05, 0.3, 1.0, 2.5, 5.0, 10.0, 20.0])
    reference = backward_dre(RADIAL_A, RADIAL_B, q, r, s, horizon, taus)
    solver = FiniteHorizonRiccati(RADIAL_A, RADIAL_B, q, r, s)
    for tau, p_ref in zip(taus, reference):
        p = solver.solution(tau)
        # entry by entry, relative to each entry (they span 1e2 .. 1e-6)
        np.testing.assert_allclose(p, p_ref, rtol=1e-8, atol=0.0, err_msg=f'tau={tau}')


def test_stm_riccati_matches_radau_for_a_non_stiff_problem_with_singular_terminal_weight() -> None:
    # Non-stiff, S = 0 (D0 = -P_inf), a different structure than the rig's.
    a = np.array([[0.0, 1.0, 0.0], [-2.0, -0.3, 1.0], [0.0, 0.0, -1.0]])
    b = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]])
    q, r, s = np.diag([3.0, 1.0, 0.5]), np.diag([1.0, 4.0]), np.zeros((3, 3))
    taus = np.array([0.0, 0.01, 0.5, 2.0, 8.0])
    reference = backward_dre(a, b, q, r, s, 8.0, taus)
    solver = FiniteHorizonRiccati(a, b, q, r, s)
    for tau, p_ref in zip(taus, reference):
        np.testing.assert_allclose(solver.solution(tau), p_ref, rtol=1e-8, atol=1e-12)


def test_the_naive_hamiltonian_exponential_overflows_where_the_stable_form_does_not() -> None:
    q, r, s = 100.0 * np.eye(2), np.eye(1), 100.0 * np.eye(2)
    solver = FiniteHorizonRiccati(RADIAL_A, RADIAL_B, q, r, s)
    tau = 0.005                                  # one control step
    naive = naive_hamiltonian_solution(RADIAL_A, RADIAL_B, q, r, s, tau)
    stable = solver.solution(tau)
    assert np.all(np.isfinite(stable))
    assert not (np.all(np.isfinite(naive)) and np.allclose(naive, stable, rtol=1e-3))
    # ...while the naive formula is right for a tiny tau, so the trap is the stiffness.
    np.testing.assert_allclose(
        naive_hamiltonian_solution(RADIAL_A, RADIAL_B, q, r, s, 1e-8), solver.solution(1e-8),
        rtol=1e-6)


def test_gains_vary_as_the_horizon_runs_out() -> None:
    q, r, s = 100.0 * np.eye(2), np.eye(1), 100.0 * np.eye(2)
    solver = FiniteHorizonRiccati(RADIAL_A, RADIAL_B, q, r, s)
    taus = np.linspace(20.0, 0.05, 50)
    gains = np.array([solver.gain(tau)[0] for tau in taus])
    steady = (RADIAL_B.T @ solver.steady_state)[0]
    np.testing.assert_allclose(gains[0], steady, rtol=1e-8)    # far from the end: LQR
    # The position gain falls monotonically as the end approaches (S11 = 100 < P_inf11): by
    # 0.06 % over the last seconds with the paper's weights (the slow pole is ~1 1/s) ...
    assert np.all(np.diff(gains[:, 0]) <= 0.0)
    assert np.all(np.diff(gains[-20:, 0]) < 0.0)
    assert gains[0, 0] - gains[-1, 0] > 4e-4 * gains[0, 0]
    # ... and in the last microseconds it swings away entirely (the velocity weight S22).
    assert abs(solver.gain(1e-7)[0, 1] - steady[1]) > 0.2 * steady[1]
    # At the very end the gain is R^-1 B^T S: the terminal weight on velocity takes over.
    np.testing.assert_allclose(solver.gain(0.0)[0], (RADIAL_B.T @ s)[0], rtol=1e-12)


def test_fh_sdre_controller_gain_follows_its_horizon(rig) -> None:
    config = ControllerConfig(sdre_horizon_s=2.0, sdre_rearm_s=0.1)
    controller = make_controller('fh_sdre', rig, config).active_law
    solver = FiniteHorizonRiccati(RADIAL_A, RADIAL_B, 100.0 * np.eye(2), np.eye(1),
                                  100.0 * np.eye(2))
    assert controller.time_to_go(10.0) == pytest.approx(2.0)      # armed at t = 10 s
    assert controller.time_to_go(11.5) == pytest.approx(0.5)
    assert controller.time_to_go(11.95) == pytest.approx(2.0)     # < 0.1 s left: re-armed
    assert controller.horizon_end_s == pytest.approx(13.95)
    expected = solver.gain(1.25)[0]
    controller.time_to_go(11.95)
    tau = controller.horizon_end_s - 12.7
    np.testing.assert_allclose(solver.gain(tau)[0], expected, rtol=1e-9)


@pytest.mark.parametrize('channel', ['ta2', 'pa1'])
def test_full_size_dense_problem_gives_the_block_gain(rig, channel) -> None:
    # The whole Eq. 1 model of the channel (4n states, angular inertia at a non-neutral state),
    # one shared input with the paper's R = I_n (n equal bellows inputs -> weight n r), solved
    # densely; for the channel's symmetric state it must command what the 2x2 block commands.
    model = next(m for m in build_channel_models(rig) if m.name == channel)
    n = model.bellows
    x = np.zeros(4 * n)
    x[:n] = 3.0
    x[n:2 * n] = 0.02
    a, b = model.state_matrices(x)
    dense = FiniteHorizonRiccati(a, b, 100.0 * np.eye(4 * n), n * np.eye(1),
                                 100.0 * np.eye(4 * n))
    block = FiniteHorizonRiccati(RADIAL_A, RADIAL_B, 100.0 * np.eye(2), np.eye(1),
                                 100.0 * np.eye(2))
    error = np.zeros(4 * n)
    error[:n] = 0.7
    error[2 * n:3 * n] = -0.4
    error[n:2 * n] = 0.3                                    # angles never reach u
    error[3 * n:] = 2.0
    for tau in (0.005, 0.5, 5.0):
        u_dense = -(dense.gain(tau) @ error)[0]
        u_block = -(block.gain(tau) @ np.array([0.7, -0.4]))[0]
        assert u_dense == pytest.approx(u_block, rel=1e-6)


def test_dense_full_size_stm_matches_radau_on_a_full_channel_model(rig) -> None:
    # The full Eq. 1 model (radial and angular rows, state-dependent I_p, frozen at a non-neutral
    # state) of a 2-bellows RiSPA in ta's geometry: 8 states, a 64-entry DRE for Radau (kept
    # small so Radau's dense Jacobian stays cheap). The rig's own channels have 24..48 states;
    # their dense solution is checked against the block gain above; the structure is the same.
    template = next(m for m in build_channel_models(rig) if m.name == 'ta2')
    model = dataclasses.replace(template, bellows_per_rispa=(2,))
    n = model.bellows
    x = np.zeros(4 * n)
    x[:n] = -2.0
    a, b = model.state_matrices(x)
    q, r, s = 100.0 * np.eye(4 * n), n * np.eye(1), 100.0 * np.eye(4 * n)
    taus = np.array([0.0, 1e-6, 0.01, 0.3, 1.0])
    reference = backward_dre(a, b, q, r, s, 1.0, taus, rtol=1e-9, atol=1e-12)
    solver = FiniteHorizonRiccati(a, b, q, r, s)
    for tau, p_ref in zip(taus, reference):
        p = solver.solution(tau)
        scale = np.sqrt(np.outer(np.abs(np.diag(p_ref)), np.abs(np.diag(p_ref))))
        assert np.all(np.abs(p - p_ref) <= 1e-6 * scale + 1e-12), f'tau={tau}'


def test_bad_problems_raise() -> None:
    with pytest.raises(RiccatiError, match='positive definite'):
        FiniteHorizonRiccati(RADIAL_A, RADIAL_B, np.eye(2), np.zeros((1, 1)), np.eye(2))
    with pytest.raises(RiccatiError, match='semi-definite'):
        FiniteHorizonRiccati(RADIAL_A, RADIAL_B, -np.eye(2), np.eye(1), np.eye(2))
    with pytest.raises(RiccatiError, match='S must'):
        FiniteHorizonRiccati(RADIAL_A, RADIAL_B, np.eye(2), np.eye(1), -np.eye(2))
    with pytest.raises(RiccatiError, match='shapes'):
        lqr_gain(RADIAL_A, RADIAL_B, np.eye(3), np.eye(1))
    # An unstable mode the input cannot reach: no stabilizing solution.
    with pytest.raises(RiccatiError):
        lqr_gain(np.diag([1.0, -1.0]), np.array([[0.0], [1.0]]), np.eye(2), np.eye(1))
    solver = FiniteHorizonRiccati(RADIAL_A, RADIAL_B, np.eye(2), np.eye(1), np.eye(2))
    with pytest.raises(RiccatiError, match='time to go'):
        solver.solution(-1.0)
