"""Contact is not a fault: does a ring pressing on the contents explain a health finding? (pure)

A ring that closes on a sample (gelatin, a balloon, a tablet) shows less motion for its
pressure than its model says: to the health monitor's force balance (docs/health.md) that is a
force short of the commanded one, the signature of a leak or of no response. This module
decides, per channel and per health window, whether the shortfall is contact.

Why the decision cannot rest on the force alone: quasi-statically, a sample of stiffness
``k_s`` under a ring and a leak that loses ``k_s / (k + k_s)`` of the pressure give the same
window (the same shortfall for the same displacement). What tells them apart is *where* the
shortfall starts. Contents sit in the lumen at a gap and push only once touched: below the
touch the model holds, at the touch the contact force is zero, and it grows as the ring
presses deeper (a sample pushes and never pulls; gastro_sim.contact's three phases: after a
squeeze the release curve lies below the loading one and meets zero at the dent, deeper
than the touch, so the rule below holds on release too). A leak's or a dead line's shortfall is
a share of the pressure, at any depth, and appears at once where the fault began.

A health finding of the short kind (``no_response`` or ``leak``) is **explained by contact**
when all of these hold in its window:

1. the ring is on its pressure line and closing past neutral (contents resist closing only);
2. the independent contact-force estimate (:mod:`gastro_control.contact_force`: the identified
   model with the full pneumatic path and the sensor filter aligned, run on every tick) pushes
   back, and the window's shortfall matches its mean within the two models' stated
   uncertainties: ``|shortfall - F_est| <= bound + z sd_est`` (``bound`` the monitor's own);
3. the shortfall follows a touch. The gate keeps per channel a reference: the last window that
   the monitor did not find short and in which the estimate read no contact
   (``F_est <= z sd_est``: the ring was free there; neutral before any), moved along each
   consistent deeper window. Against it, with ``dF`` and ``dr`` the change of shortfall and
   depth since the reference:
   ``dF <= k_max max(dr, 0) + tol``. So the shortfall may grow only as the ring presses deeper,
   by at most ``k_max`` = :data:`CONTACT_STIFFNESS_RATIO` x the bellows' stiffness (the stiffest
   sample taken as contact) per metre, and it may not grow while the ring stands or retracts
   (a sample's force falls on release: the release curve lies below the loading one and both
   rise with depth). ``tol`` is what the monitor's model leaves uncertain in a *change*:
   ``unmodelled_force_n + 2 z sd_force + area_uncertainty |dA p| + model_force_uncertainty k |dr|``.

4. the ring is held, not drifting: since the episode began (the first window so explained),
   it has not retracted by more than the noise and what the commands' fall explains,
   ``r_start - r_now <= z sd_depth + max(F_cmd,start - F_cmd, 0) / ((1 - u) k)``: a ring
   pressing on contents under a held or rising command stays or goes deeper; a leaking or
   vented one retracts while its commands hold (``u`` = ``model_force_uncertainty``);
5. the ring presses deeper than it was seen free within :data:`FREE_MEMORY_S` (a window the
   monitor did not find short and the estimate read no contact): contents cannot lie where the
   ring closed freely a wave ago. A leak or a dead line that begins while the ring closes to
   where it went before is held as before.

Dangers of other kinds are never gated: a **stuck sensor** is judged before (its reading shows
no variation; contact does not freeze the noise, so a stuck sensor under contact is still a
stuck sensor), a **runaway** is more force than commanded, which contents never give.

**The trade-off, stated.** *False alarm* (contact held as a fault) where a sample's stiffness
exceeds ``k_max`` (5 x k_t: 3.25 N/mm on Table 3; the presets' secant from the touch at 3 mm is
1.4 N/mm for the regular gelatin, 2.7 N/mm for the stiffest RiSPA of the irregular piece, under
0.5 N/mm for the balloon), where a sample is put in the lumen while the rig runs at a depth the
ring closed to freely within :data:`FREE_MEMORY_S`, where a ring starts a run already pressed
on contents, or where the estimate does not confirm the push; otherwise the monitor's own rate
holds (docs/health.md: at most one false danger per channel-day) because the gate only ever
removes findings. *Miss* (a fault reported as contact, a notice, not held): a fault that begins
while the ring closes deeper than it has been free within :data:`FREE_MEMORY_S` and whose
shortfall grows no faster than a sample of ``k_max`` would, i.e. a slow leak during a closing
past the depths of the waves before. It is held once the ring stands or retracts with the
shortfall still there, at the latest after the closing ends (half a wave period, 10 s at the
paper's 0.05 Hz). A fast leak or a vented regulator makes the ring retract under held commands
(rule 4) and is held as before; a stuck regulator holds the ring still while the commands rise
(rule 3); one that sticks at the top of a squeeze, where the commands then fall, is no short
finding at all (the health monitor's runaway and excess checks are what judge it). Outside a
closing on the pressure line nothing changes: the vacuum half of every wave, a ring at rest.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from gastro_control.channel_model import SensorFilter
from gastro_control.contact_force import ContactForceEstimator, contact_force_models
from gastro_description.rig import Rig

__all__ = [
    'CONTACT_STIFFNESS_RATIO',
    'CONTACT_Z',
    'FREE_MEMORY_S',
    'ContactGate',
    'ContactJudgement',
]

#: the stiffest sample taken as contact: its secant stiffness from the touch, in bellows k_t
CONTACT_STIFFNESS_RATIO = 5.0
#: how long a depth where the ring was free counts against contact there (three waves at the
#: paper's 0.05 Hz: contents lie where they lay, and their dent heals within seconds)
FREE_MEMORY_S = 60.0
#: the estimate's sd counts this many times in the match of shortfall and estimate (the
#: monitor's own threshold_sigma)
CONTACT_Z = 5.0
#: the sensors node's default low-pass (what the estimate aligns to unless told otherwise)
DEFAULT_SENSOR = SensorFilter(10.0, 2)


@dataclass(frozen=True)
class ContactJudgement:
    """One window's decision per channel, with the figures behind it (N, m)."""

    explained: np.ndarray          # the short finding is contact
    force_n: np.ndarray            # the estimate's mean over the window
    sd_n: np.ndarray               # its mean stated sd
    allowance_n: np.ndarray        # k_max max(dr, 0) + tol: the growth a touch can give
    free_depth_m: np.ndarray       # the reference's depth (free, or the touch followed)


class ContactGate:
    """Runs the contact-force estimate beside the health monitor and judges its short findings.

    Feed every tick with :meth:`observe`; call :meth:`judge` once per health window. The
    estimator is built at the second tick from the measured tick period (never assumed).
    """

    def __init__(self, rig: Rig, *, window_s: float, sensor: SensorFilter = DEFAULT_SENSOR,
                 stiffness_ratio_max: float = CONTACT_STIFFNESS_RATIO,
                 z: float = CONTACT_Z, free_memory_s: float = FREE_MEMORY_S) -> None:
        if not (window_s > 0.0 and stiffness_ratio_max > 0.0 and z > 0.0):
            raise ValueError(f'window_s, stiffness_ratio_max and z must be > 0, got '
                             f'{window_s!r}, {stiffness_ratio_max!r}, {z!r}')
        self._models = contact_force_models(rig, default_noise_sd_m=rig.health.unmeasured_noise_m)
        self._sensor = sensor
        self._window_s = float(window_s)
        self._memory_s = float(free_memory_s)
        self._z = float(z)
        self._k = np.array([m.stiffness_n_per_m for m in self._models])
        self._stiffness_max = stiffness_ratio_max * self._k
        health = rig.health
        self._unmodelled_n = health.unmodelled_force_n
        self._area_u = health.area_uncertainty
        self._model_u = health.model_force_uncertainty
        #: the softest plausible bellows: what turns a fall of the commands into a retraction
        self._k_min = max(1.0 - self._model_u, 0.05) * self._k
        self.estimator: ContactForceEstimator | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the history (the estimate restarts; every ring counts as free at neutral)."""
        count = len(self._models)
        self._first_t: float | None = None
        self._first_tick: tuple[np.ndarray, np.ndarray] | None = None
        self._last_t: float | None = None
        self._ticks: deque[tuple[float, np.ndarray, np.ndarray]] = deque()
        # the reference point of each channel's touch (see the module doc): free at neutral
        self._ref_depth = np.zeros(count)
        self._ref_shortfall = np.zeros(count)
        self._ref_commanded = np.zeros(count)
        self._ref_noise = np.zeros(count)
        # the ring's depth and commanded force where the present contact episode began
        self._episode_depth = np.full(count, np.nan)
        self._episode_commanded = np.full(count, np.nan)
        #: (time, depth where free or NaN) of the recent windows (rule 5)
        self._free_history: deque[tuple[float, np.ndarray]] = deque()
        if self.estimator is not None:
            self.estimator.reset()

    def observe(self, t_s: float, command_pa: np.ndarray, measured_m: np.ndarray) -> None:
        """One tick: the signed command sent at ``t_s`` and the displacement measured for it
        (NaN: missing). A tick at or before the last one is ignored."""
        t_s = float(t_s)
        command = np.asarray(command_pa, dtype=float)
        measured = np.asarray(measured_m, dtype=float)
        if self._last_t is not None and t_s <= self._last_t:
            return
        if self.estimator is None:
            if self._first_t is None:
                self._first_t, self._first_tick = t_s, (command.copy(), measured.copy())
                self._last_t = t_s
                return
            # the tick period measured at the second tick sizes the estimator's filters
            self.estimator = ContactForceEstimator(self._models,
                                                   nominal_dt_s=t_s - self._first_t,
                                                   sensor=self._sensor)
            first_command, first_measured = self._first_tick
            self._record(self._first_t, self.estimator.update(self._first_t, 0.0,
                                                              first_command, first_measured))
        estimate = self.estimator.update(t_s, t_s - self._last_t, command, measured)
        self._last_t = t_s
        self._record(t_s, estimate)

    def _record(self, t_s: float, estimate) -> None:
        self._ticks.append((t_s, estimate.force_n, estimate.sd_n))
        while self._ticks and self._ticks[0][0] <= t_s - self._window_s - 1e-9:
            self._ticks.popleft()

    def judge(self, *, short: np.ndarray, evaluable: np.ndarray, shortfall_n: np.ndarray,
              bound_n: np.ndarray, commanded_n: np.ndarray, depth_m: np.ndarray,
              noise_n: np.ndarray, depth_noise_m: np.ndarray) -> ContactJudgement:
        """Decide one window (see the module doc), per channel.

        ``short``: the monitor found less force than commanded beyond its bound; ``evaluable``:
        it judged the window; ``shortfall_n``: commanded less shown force (N); ``bound_n``: what
        its model explains; ``commanded_n``: the pressure force (N); ``depth_m``: the ring's
        displacement from neutral over the window (its mean, m); ``noise_n``: z sd of the
        window's force from the measured noise alone (N); ``depth_noise_m``: z sd of the depth
        (m)."""
        force, sd = self._window_estimate()
        depth = np.asarray(depth_m, dtype=float)
        shortfall = np.asarray(shortfall_n, dtype=float)
        commanded = np.asarray(commanded_n, dtype=float)
        deeper = depth - self._ref_depth
        tol = (self._unmodelled_n + np.asarray(noise_n, dtype=float) + self._ref_noise
               + self._area_u * np.abs(commanded - self._ref_commanded)
               + self._model_u * self._k * np.abs(deeper))
        allowance = self._stiffness_max * np.maximum(deeper, 0.0)
        with np.errstate(invalid='ignore'):
            closing = (commanded > 0.0) & (depth > 0.0)
            pushes = force > 0.0
            matches = np.abs(shortfall - force) <= bound_n + self._z * sd
            touch = shortfall - self._ref_shortfall <= allowance + tol
            # free: judged, not short, and the estimate reads no contact (a short window is
            # never a reference: it would follow a growing shortfall wherever it goes)
            free = evaluable & ~np.asarray(short, dtype=bool) & np.isfinite(force) & ~(
                force > self._z * sd)
        # rule 5: deeper than the ring has been free lately (contents cannot sit where it was
        # free a wave ago); the free windows' depths are kept for FREE_MEMORY_S
        now = self._last_t if self._last_t is not None else 0.0
        while self._free_history and self._free_history[0][0] < now - self._memory_s:
            self._free_history.popleft()
        if self._free_history:
            free_deepest = np.fmax.reduce(np.array([entry[1] for entry in self._free_history]),
                                          axis=0)
        else:
            free_deepest = np.full(len(depth), np.nan)
        with np.errstate(invalid='ignore'):
            beyond_free = ~(depth < np.asarray(free_deepest) - np.asarray(depth_noise_m))
        self._free_history.append((now, np.where(free & np.isfinite(depth), depth, np.nan)))
        candidate = short & closing & pushes & matches & touch & beyond_free
        # rule 4: an episode starts at its first explained window; the ring may not retract
        # from there by more than the noise and the commands' fall explain
        starts = candidate & np.isnan(self._episode_depth)
        self._episode_depth = np.where(starts, depth, self._episode_depth)
        self._episode_commanded = np.where(starts, commanded, self._episode_commanded)
        with np.errstate(invalid='ignore'):
            explained_fall = np.maximum(self._episode_commanded - commanded, 0.0) / self._k_min
            held = self._episode_depth - depth <= (np.asarray(depth_noise_m, dtype=float)
                                                   + explained_fall)
        explained = candidate & held
        # the episode lasts while the monitor finds the channel short (explained or not)
        ends = ~(np.asarray(short, dtype=bool) & np.asarray(evaluable, dtype=bool))
        self._episode_depth = np.where(ends, np.nan, self._episode_depth)
        self._episode_commanded = np.where(ends, np.nan, self._episode_commanded)
        judgement = ContactJudgement(explained=explained, force_n=force, sd_n=sd,
                                     allowance_n=allowance + tol,
                                     free_depth_m=self._ref_depth.copy())
        # the reference: a free window restarts it; a consistent deeper one moves it along the
        # stiffest curve allowed (never by more than k_max dr: the tolerance does not add up)
        along = evaluable & closing & touch & (deeper > 0.0) & ~free
        new_shortfall = np.where(free, np.maximum(shortfall, 0.0), np.where(
            along, np.minimum(shortfall, self._ref_shortfall + allowance), self._ref_shortfall))
        moved = free | along
        self._ref_shortfall = np.where(np.isfinite(new_shortfall), new_shortfall,
                                       self._ref_shortfall)
        self._ref_depth = np.where(moved & np.isfinite(depth), depth, self._ref_depth)
        self._ref_commanded = np.where(moved, commanded, self._ref_commanded)
        self._ref_noise = np.where(moved, np.asarray(noise_n, dtype=float), self._ref_noise)
        return judgement

    def _window_estimate(self) -> tuple[np.ndarray, np.ndarray]:
        """The estimate's mean force and mean sd over the window (NaN where none)."""
        count = len(self._models)
        if not self._ticks:
            return np.full(count, np.nan), np.full(count, np.nan)
        forces = np.array([tick[1] for tick in self._ticks])
        sds = np.array([tick[2] for tick in self._ticks])
        valid = np.isfinite(forces) & np.isfinite(sds)
        samples = valid.sum(axis=0)
        with np.errstate(invalid='ignore', divide='ignore'):
            force = np.where(valid, forces, 0.0).sum(axis=0) / samples
            sd = np.where(valid, sds, 0.0).sum(axis=0) / samples
        return np.where(samples > 0, force, np.nan), np.where(samples > 0, sd, np.nan)

    @staticmethod
    def describe(judgement: ContactJudgement, j: int) -> str:
        """The /diagnostics detail of channel ``j``'s contact notice."""
        force, sd = judgement.force_n[j], judgement.sd_n[j]
        estimate = (f'{force:.2f} +- {sd:.2f} N' if math.isfinite(force) and math.isfinite(sd)
                    else 'n/a')
        return (f'ring pressing on contents: estimated contact force {estimate}, followed from '
                f'{judgement.free_depth_m[j] * 1e3:.2f} mm past neutral')
