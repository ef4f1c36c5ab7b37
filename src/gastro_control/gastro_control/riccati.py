"""Riccati solutions: infinite-horizon LQR and the finite-horizon DRE by the STM method.

Pure module (no rclpy).

Finite horizon (Eq. 6), time-to-go tau = t_f - t:

    dP/dtau = A^T P + P A - P G P + Q,   P(tau = 0) = S,   G = B R^-1 B^T

State-transition-matrix method (Nekoo 2019). The costate lambda = P x obeys the Hamiltonian
system [x; lambda]' = H [x; lambda], H = [[A, -G], [-Q, -A^T]], and the textbook formula
P = (Phi21 + Phi22 S)(Phi11 + Phi12 S)^-1 with Phi = exp(-H tau) needs the exponential of H,
whose eigenvalues come in pairs +-lambda_i. With this model's stiff pole (|lambda| ~ 1e7 1/s)
exp(-H tau) overflows after a microsecond (test_riccati.py's ``naive_hamiltonian_solution``
shows it).

The same STM is used here in its block-triangular form: the similarity transform
T = [[I, 0], [P_inf, I]] (P_inf the stabilizing ARE solution) turns H into
[[A_c, -G], [0, -A_c^T]] with A_c = A - G P_inf stable, and the DRE solution becomes

    P(tau) = P_inf + E^T D0 (I + X(tau) D0)^-1 E,    E = exp(A_c tau),   D0 = S - P_inf,
    X(tau) = W - E W E^T,   A_c W + W A_c^T + G = 0

which is exact and only ever exponentiates the stable A_c (E is the closed-loop STM): every
term is bounded for all tau >= 0, so P stays finite at any horizon. ``test_riccati.py`` checks it
against backward integration of Eq. 6 with Radau at rtol 1e-11.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

__all__ = [
    'FiniteHorizonRiccati',
    'RiccatiError',
    'lqr_gain',
    'solution_2x2_entries',
]


class RiccatiError(ValueError):
    """A Riccati problem without a stabilizing solution or with malformed weights."""


def _check_weights(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray) -> None:
    n, m = b.shape
    if a.shape != (n, n) or q.shape != (n, n) or r.shape != (m, m):
        raise RiccatiError(f'shapes do not match: A {a.shape}, B {b.shape}, Q {q.shape}, '
                           f'R {r.shape}')
    tolerance = -1e-12 * max(1.0, float(np.abs(q).max()))
    if not np.allclose(q, q.T) or np.min(np.linalg.eigvalsh(q)) < tolerance:
        raise RiccatiError('Q must be symmetric positive semi-definite')
    if not np.allclose(r, r.T) or np.min(np.linalg.eigvalsh(r)) <= 0.0:
        raise RiccatiError('R must be symmetric positive definite')


def _solve_are(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    try:
        p = scipy.linalg.solve_continuous_are(a, b, q, r)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise RiccatiError(f'no stabilizing ARE solution ({exc})') from None
    if not np.all(np.isfinite(p)):
        raise RiccatiError('the ARE solution is not finite')
    return 0.5 * (p + p.T)


def lqr_gain(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """Infinite-horizon LQR (Eqs. 10-11): gain K = R^-1 B^T P (u = -K x) and P."""
    a, b, q, r = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (a, b, q, r))
    _check_weights(a, b, q, r)
    p = _solve_are(a, b, q, r)
    return np.linalg.solve(r, b.T @ p), p


class FiniteHorizonRiccati:
    """P(tau) of the finite-horizon DRE (Eq. 6) at frozen A, B, by the stable STM form."""

    def __init__(self, a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray,
                 s: np.ndarray) -> None:
        a, b, q, r, s = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (a, b, q, r, s))
        _check_weights(a, b, q, r)
        if s.shape != a.shape or not np.allclose(s, s.T):
            raise RiccatiError('S must be symmetric and the size of A')
        if np.min(np.linalg.eigvalsh(s)) < -1e-12 * max(1.0, np.abs(s).max()):
            raise RiccatiError('S must be positive semi-definite')
        self.a, self.b, self.q, self.r, self.s = a, b, q, r, s
        self._r_inv_bt = np.linalg.solve(r, b.T)
        g = b @ self._r_inv_bt
        self.steady_state = _solve_are(a, b, q, r)
        self.closed_loop = a - g @ self.steady_state
        if np.max(np.linalg.eigvals(self.closed_loop).real) >= 0.0:
            raise RiccatiError('the ARE solution does not stabilize A - G P')
        try:
            w = scipy.linalg.solve_continuous_lyapunov(self.closed_loop, -g)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise RiccatiError(f'closed-loop Gramian failed ({exc})') from None
        self._gramian = 0.5 * (w + w.T)
        self._terminal_offset = s - self.steady_state
        self._identity = np.eye(a.shape[0])
        self._projectors = self._spectral_projectors(self.closed_loop)
        self._scalar_terms = None
        if self._projectors is not None:
            # plain floats for the per-tick scalar path (numpy scalars are ~3x slower there)
            (l1, z1), (l2, z2) = self._projectors
            self._scalar_terms = (float(l1), float(l2), *map(float, z1.ravel()),
                                  *map(float, z2.ravel()), *map(float, self._gramian.ravel()),
                                  *map(float, self._terminal_offset.ravel()),
                                  *map(float, self.steady_state.ravel()))
        self._r_inv_bt_row = (tuple(map(float, self._r_inv_bt[0]))
                              if self._r_inv_bt.shape == (1, 2) else None)

    @staticmethod
    def _spectral_projectors(closed_loop: np.ndarray
                             ) -> tuple[tuple[float, np.ndarray], ...] | None:
        """For a 2x2 A_c with real distinct eigenvalues: exp(A_c t) = sum e^(l_i t) Z_i.

        Sylvester's formula, Z_1 = (A_c - l_2 I) / (l_1 - l_2): exact algebra, no eigenvector
        matrix to invert (whose condition number would be |l_2 / l_1| ~ 1e7 here), and it turns
        the per-tick exponential into two scalar exponentials. Other sizes use scipy's expm.
        """
        if closed_loop.shape != (2, 2):
            return None
        trace = np.trace(closed_loop)
        det = np.linalg.det(closed_loop)
        discriminant = trace * trace - 4.0 * det
        if discriminant <= (1e-6 * trace) ** 2:
            return None
        root = np.sqrt(discriminant)
        # the larger-magnitude root first, the other from the product: no cancellation.
        big = 0.5 * (trace - np.copysign(root, trace))
        small = det / big
        identity = np.eye(2)
        return ((small, (closed_loop - big * identity) / (small - big)),
                (big, (closed_loop - small * identity) / (big - small)))

    def transition(self, time_to_go_s: float) -> np.ndarray:
        """E = exp(A_c tau): the optimal closed loop's state-transition matrix."""
        if time_to_go_s < 0.0 or not np.isfinite(time_to_go_s):
            raise RiccatiError(f'time to go must be finite and >= 0, got {time_to_go_s}')
        if self._projectors is not None:
            (l1, z1), (l2, z2) = self._projectors
            return np.exp(l1 * time_to_go_s) * z1 + np.exp(l2 * time_to_go_s) * z2
        return scipy.linalg.expm(self.closed_loop * time_to_go_s)

    def solution(self, time_to_go_s: float) -> np.ndarray:
        """P at ``time_to_go_s`` before the horizon's end (P(0) = S)."""
        if self._projectors is not None:
            return self._solution_2x2(time_to_go_s)
        e = self.transition(time_to_go_s)
        x = self._gramian - e @ self._gramian @ e.T
        d0 = self._terminal_offset
        p = self.steady_state + e.T @ d0 @ np.linalg.solve(self._identity + x @ d0, e)
        return 0.5 * (p + p.T)

    def _solution_2x2(self, tau: float) -> np.ndarray:
        """The same formula in scalar arithmetic: a control tick is ~20 numpy calls cheaper."""
        p00, p01, p11 = self._solution_2x2_entries(tau)
        return np.array([[p00, p01], [p01, p11]])

    def gain_row(self, time_to_go_s: float) -> tuple[float, float] | None:
        """K(tau) of a 2-state, 1-input problem as two floats (the control tick's gains), or
        None for other sizes (use :meth:`gain`). Scalar arithmetic throughout: no array is
        made, which is most of the cost of :meth:`gain` on a 2x2."""
        if self._scalar_terms is None or self._r_inv_bt_row is None:
            return None
        p00, p01, p11 = self._solution_2x2_entries(time_to_go_s)
        r0, r1 = self._r_inv_bt_row
        return r0 * p00 + r1 * p01, r0 * p01 + r1 * p11

    def _solution_2x2_entries(self, tau: float) -> tuple[float, float, float]:
        if tau < 0.0 or not math.isfinite(tau):
            raise RiccatiError(f'time to go must be finite and >= 0, got {tau}')
        (l1, l2, z1_00, z1_01, z1_10, z1_11, z2_00, z2_01, z2_10, z2_11, w00, w01, _, w11,
         d00, d01, _, d11, p_00, p_01, _, p_11) = self._scalar_terms
        return solution_2x2_entries(tau, l1, l2, z1_00, z1_01, z1_10, z1_11, z2_00, z2_01,
                                    z2_10, z2_11, w00, w01, w11, d00, d01, d11, p_00, p_01,
                                    p_11)

    def gain(self, time_to_go_s: float) -> np.ndarray:
        """K(tau) = R^-1 B^T P(tau); the control is u = -K x."""
        return self._r_inv_bt @ self.solution(time_to_go_s)


def solution_2x2_entries(tau: float, l1: float, l2: float, z1_00: float, z1_01: float,
                         z1_10: float, z1_11: float, z2_00: float, z2_01: float, z2_10: float,
                         z2_11: float, w00: float, w01: float, w11: float, d00: float,
                         d01: float, d11: float, p_00: float, p_01: float, p_11: float
                         ) -> tuple[float, float, float]:
    """(P00, P01, P11) of the 2x2 finite-horizon solution at time to go ``tau``, from its
    precomputed scalar terms (eigenvalues, eigenvector blocks, W, D0 and the steady P): scalars
    only, so the controller's compiled tick calls it too (the same arithmetic in both)."""
    f1, f2 = math.exp(l1 * tau), math.exp(l2 * tau)
    e00 = f1 * z1_00 + f2 * z2_00
    e01 = f1 * z1_01 + f2 * z2_01
    e10 = f1 * z1_10 + f2 * z2_10
    e11 = f1 * z1_11 + f2 * z2_11
    # E W E^T (symmetric)
    a0, a1 = e00 * w00 + e01 * w01, e00 * w01 + e01 * w11
    b0, b1 = e10 * w00 + e11 * w01, e10 * w01 + e11 * w11
    x00 = w00 - (a0 * e00 + a1 * e01)
    x01 = w01 - (a0 * e10 + a1 * e11)
    x11 = w11 - (b0 * e10 + b1 * e11)
    # M = I + X D0, then M^-1 E
    m00, m01 = 1.0 + x00 * d00 + x01 * d01, x00 * d01 + x01 * d11
    m10, m11 = x01 * d00 + x11 * d01, 1.0 + x01 * d01 + x11 * d11
    det = m00 * m11 - m01 * m10
    n00 = (m11 * e00 - m01 * e10) / det
    n01 = (m11 * e01 - m01 * e11) / det
    n10 = (m00 * e10 - m10 * e00) / det
    n11 = (m00 * e11 - m10 * e01) / det
    # D0 N, then E^T (D0 N)
    g00, g01 = d00 * n00 + d01 * n10, d00 * n01 + d01 * n11
    g10, g11 = d01 * n00 + d11 * n10, d01 * n01 + d11 * n11
    p00 = p_00 + e00 * g00 + e10 * g10
    p01 = p_01 + 0.5 * ((e00 * g01 + e10 * g11) + (e01 * g00 + e11 * g10))
    p11 = p_11 + e01 * g01 + e11 * g11
    return p00, p01, p11
