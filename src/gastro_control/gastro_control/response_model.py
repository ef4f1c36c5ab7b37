"""Each channel's own healthy response, learned on line: the shortfall check (pure, no rclpy).

The health monitor's window check (:mod:`gastro_control.health`) bounds the force residual
``d = c r' + F_s(r) - A p`` by what any plant inside the envelope can give (stiffness and
damping +-30 %, food +28 % of k, the area +-15 %, ...). A fault that takes a share of the force
away therefore hides behind the envelope on a plant at its far side: a 50 ms leak on a bellows
30 % softer than Table 3 leaves a residual of -3.9 N against a bound of 4.5 N, the reply of a
healthy bellows 66 % stiffer with food (measured: bench region A, bench/results.md "Health
checks"). But one channel's plant is one plant: its stiffness, damping, area and food do not
jump within a minute. This model learns it from the channel's own healthy windows, and a
window short of *that* by more than its stated error is a shortfall (leak or no response) even
where the envelope's bound still covers it.

*Model.* Per channel, the residual of the healthy windows is fitted as
``d ~ b_1 (c r') + b_2 (A p)+ + b_3 (A p)- + b_4`` (the parameters' errors enter the residual
through these terms: ``c_true/c - 1`` through ``c r'``, the spring's and the area's through
``A p`` and ``F_s``, which the bellows' balance makes nearly collinear with the other two; the
pressure and the vacuum line apart, ``(A p)+ = max(A p, 0)``, ``(A p)- = min(A p, 0)``: the
stiffening acts above neutral only and the vacuum line has its own gain (measured: one gain
for both, region E's ta2 was 2.1 N short of its learned response on the vacuum half with a
scatter of 0.02 N learned on the pressure half: a false no response); ``b_4`` the rest offset)
by least squares with exponential forgetting over :data:`MEMORY_S` against a prior that is the
model within the envelope (each force coefficient 0 +- ``model_force_uncertainty``, the offset
0 +- ``unmodelled_force_n``): where the channel has not been driven (the vacuum half before
its first vacuum, a range of pressure never reached) the prior's width is the fit's
uncertainty there (measured: with a plain ridge instead, the first vacuum half of region E's
ta2 was judged against a scatter learned on the pressure half and held as no response).
Prequentially (each window against the fit before it) the scatter ``s`` of the fit's error is
tracked with the same memory.

*The learned bound* (per window, N):
``SPREAD (c |r'| + |F_s| + A |p|) + A dtau |p'| + z sd_force + z sqrt(s^2 + x' S x)``:
:data:`SPREAD` (10 %, the identified model's floor: what moves between learning and use, and
the lag of the fit's linear form over the operating points), the lag term and the measured noise
as the window check has them (without the unmeasured-noise floor: the noise is inside ``s``,
measured), and the scatter with the fit's own uncertainty at this window's regressors (``S`` the
covariance, inflated by :data:`CORRELATION_S` / hop for the windows' correlation), z =
``threshold_sigma`` (5).

*Teaching.* A window is taught only when the monitor judged it and found nothing (no finding of
any kind, inside the envelope's bound) and, once learned, when it lies inside the learned bound,
and only :data:`TEACH_DELAY_S` later, if no window of the channel was suspect (judged and not
healthy) in between: the first windows of a fault, before it shows beyond the bound, are never
taught (measured, region A: taught at once, the first 1.25 s of a leak bent the fit and raised
the scatter from 0.17 to 0.37 N, and the leak was missed). The fit stands after
:data:`LEARN_S` of taught windows, its scatter after :data:`LEARN_S` more; the check acts from
then on (~13 s of healthy running). A reset of the monitor (the operator looked at the rig, and
may have changed it) forgets the model.

*False-alarm rate.* The deterministic part of the error after the fit is bounded by the SPREAD
terms only as far as the plant stays within 10 % of what it was over the last minute; the rest
is the scatter ``s``, measured, correlated over ~:data:`CORRELATION_S`: beyond 5 s with
probability 5.7e-7 per correlation time (Gaussian), at most 86,400 a day, i.e. <= 0.05 false
shortfalls per channel-day, and a finding needs it for the whole confirmation (1 s). The
benchmark prints the largest learned |e| / bound of every region (``learned peak``).

*What it does not cover (stated).* A plant that changes by more than SPREAD faster than the
memory follows it (e.g. 80 ml of food added at once while running: +28 % of k) is short of its
learned response: reported as a leak unless the contact gate explains it. The check only
judges shortfalls (leak, no response); more force than learned is left to the runaway checks.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

__all__ = ['CORRELATION_S', 'LEARN_S', 'MEMORY_S', 'SPREAD', 'TEACH_DELAY_S',
           'ResponseModel']

#: the learned fit's memory (s): far longer than a fault needs to be caught (3 s), short against
#: the drift of a bellows (temperature, seating: minutes to hours)
MEMORY_S = 60.0
#: taught windows' time before the learned check acts (s): a quarter of a wave at 0.05 Hz
LEARN_S = 5.0
#: the learned model's relative error on each force term (the identified model's floor,
#: gastro_control.model_bounds.IDENTIFIED_FLOOR)
SPREAD = 0.1
#: the windows' residuals move together over about this long (overlapping windows, the rest
#: fluctuation of the paper's Fig. 8): the fit's covariance is inflated by it over the hop
CORRELATION_S = 1.0
#: the fit's regressors: c r', A p on the pressure line, A p on the vacuum line, 1
_TERMS = 4
#: a window is taught this long after it was seen, if its channel showed nothing suspect since:
#: the longest detection budget of a shortfall (leak, no response: 3 s)
TEACH_DELAY_S = 3.0


class ResponseModel:
    """Per channel, the learned healthy force residual and its bound (see the module doc)."""

    def __init__(self, count: int, *, hop_s: float, threshold_sigma: float,
                 prior_spread: float, prior_offset_n: float) -> None:
        self.count = int(count)
        self.hop_s = float(hop_s)
        self.z = float(threshold_sigma)
        #: the prior's precision: each force coefficient within prior_spread (the envelope's
        #: model_force_uncertainty), the offset within prior_offset_n (unmodelled_force_n)
        self._prior = np.diag([prior_spread ** -2] * (_TERMS - 1) + [prior_offset_n ** -2])
        self._forget = math.exp(-self.hop_s / MEMORY_S)
        #: the largest shortfall / bound seen per channel while learned, where a finding could
        #: be made (how close to one; kept through resets)
        self.peak = np.zeros(self.count)
        self.reset()

    def reset(self) -> None:
        """Forget everything (the monitor's reset: the plant may have been changed)."""
        count = self.count
        self._normal = np.zeros((count, _TERMS, _TERMS))
        self._moment = np.zeros((count, _TERMS))
        self._square = np.zeros(count)
        self._weight = np.zeros(count)
        self.taught_s = np.zeros(count)
        self._pending: deque[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = deque()
        self._last_suspect = np.full(count, -math.inf)
        #: the last window's learned residual error e = d - prediction, and its bound (N)
        self.error_n = np.full(count, math.nan)
        self.bound_n = np.full(count, math.nan)

    @property
    def learned(self) -> np.ndarray:
        """The check acts: the fit stands on LEARN_S of windows, its scatter on LEARN_S more."""
        return self._weight >= LEARN_S / self.hop_s - 1e-9

    @staticmethod
    def regressors(damper_n: np.ndarray, pressure_force_n: np.ndarray) -> np.ndarray:
        """(C, 4): the window's c r', A p on the pressure line (p > 0), on the vacuum line
        (p < 0), and 1, per channel."""
        damper = np.asarray(damper_n, dtype=float)
        pressure_force = np.asarray(pressure_force_n, dtype=float)
        return np.stack((damper, np.maximum(pressure_force, 0.0),
                         np.minimum(pressure_force, 0.0), np.ones_like(damper)), axis=1)

    def judge(self, x: np.ndarray, residual_n: np.ndarray, spring_n: np.ndarray,
              lag_term_n: np.ndarray, noise_term_n: np.ndarray, *, direction: np.ndarray,
              judged: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The window's learned error ``e = d - x b`` and bound per channel (NaN where not
        learned). ``x``: :meth:`regressors`; ``residual_n``: d; ``spring_n``: F_s(r_mean);
        ``lag_term_n``: A dtau |p'|; ``noise_term_n``: z sd of the window's force from the
        measured noise; ``direction``: the way the commands push (+1 / -1); ``judged``: the
        channels whose window could be found short (for :attr:`peak`)."""
        coefficients, covariance = self._fit()
        prediction = np.einsum('ci,ci->c', x, coefficients)
        spread2 = self._scatter2() + np.einsum('ci,cij,cj->c', x, covariance, x)
        error = np.asarray(residual_n, dtype=float) - prediction
        bound = (SPREAD * (np.abs(x[:, 0]) + np.abs(spring_n) + np.abs(x[:, 1] + x[:, 2]))
                 + np.asarray(lag_term_n, dtype=float) + np.asarray(noise_term_n, dtype=float)
                 + self.z * np.sqrt(spread2))
        learned = self.learned
        self.error_n = np.where(learned, error, math.nan)
        self.bound_n = np.where(learned, bound, math.nan)
        with np.errstate(invalid='ignore', divide='ignore'):
            # the shortfall's share of the bound, where a finding could be made (1: short)
            ratio = np.where(learned & np.isfinite(error) & np.asarray(judged, dtype=bool),
                             -np.asarray(direction) * error / bound, 0.0)
        self.peak = np.fmax(self.peak, ratio)
        return self.error_n, self.bound_n

    def observe(self, t_s: float, x: np.ndarray, residual_n: np.ndarray, healthy: np.ndarray,
                suspect: np.ndarray) -> None:
        """Take one window: ``healthy`` where it may be taught (judged, nothing found, inside
        both bounds), ``suspect`` where it was judged and is not healthy. Windows seen
        :data:`TEACH_DELAY_S` ago are taught where healthy and nothing suspect came since."""
        self._last_suspect = np.where(np.asarray(suspect, dtype=bool), t_s, self._last_suspect)
        self._pending.append((float(t_s), np.array(x, dtype=float),
                              np.array(residual_n, dtype=float),
                              np.array(healthy, dtype=bool)))
        while self._pending and self._pending[0][0] <= t_s - TEACH_DELAY_S + 1e-9:
            seen_t, x_then, residual_then, healthy_then = self._pending.popleft()
            self._teach(x_then, residual_then, healthy_then & (self._last_suspect < seen_t))

    def _teach(self, x: np.ndarray, residual_n: np.ndarray, use: np.ndarray) -> None:
        """Take the windows where ``use`` into the fit; the scatter is taken against the fit
        before it (prequential)."""
        use = np.asarray(use, dtype=bool) & np.all(np.isfinite(x), axis=1) & np.isfinite(
            residual_n)
        if not use.any():
            return
        coefficients, _ = self._fit()
        error = np.where(use, residual_n - np.einsum('ci,ci->c', x, coefficients), 0.0)
        keep = np.where(use, self._forget, 1.0)
        x_used = np.where(use[:, None], x, 0.0)
        self._normal = (keep[:, None, None] * self._normal
                        + np.einsum('ci,cj->cij', x_used, x_used))
        self._moment = keep[:, None] * self._moment + x_used * np.where(
            use, residual_n, 0.0)[:, None]
        # the scatter is counted once the fit stands on LEARN_S of windows (a fit on a few
        # windows errs more than the learned one will; the bound is not used before)
        counted = use & (self.taught_s >= LEARN_S - 1e-9)
        self._square = np.where(counted, keep * self._square + error ** 2, self._square)
        self._weight = np.where(counted, keep * self._weight + 1.0, self._weight)
        self.taught_s = self.taught_s + np.where(use, self.hop_s, 0.0)

    def _scatter2(self) -> np.ndarray:
        """The fit's error variance per window (N^2): measured once there is any, else the
        prior's offset."""
        prior = 1.0 / self._prior[-1, -1]
        return np.where(self._weight > 0.0, self._square / np.maximum(self._weight, 1e-12),
                        prior)

    def _fit(self) -> tuple[np.ndarray, np.ndarray]:
        """The coefficients and their covariance (N-free: per unit regressor): the data's
        normal equations over the error variance (inflated by CORRELATION_S / hop for the
        windows' correlation) and the prior (the model: every coefficient 0 within the
        envelope). Where the channel has not been driven the prior keeps the bound wide."""
        variance = self._scatter2() * max(CORRELATION_S / self.hop_s, 1.0)
        information = self._normal / variance[:, None, None] + self._prior
        covariance = np.linalg.inv(information)
        coefficients = np.einsum('cij,cj->ci', covariance, self._moment / variance[:, None])
        return coefficients, covariance
