"""The runaway check: a bellows driven toward a limit by more force than its commands can give.

Pure (no rclpy); the health monitor (:mod:`gastro_control.health`) runs it on each window.

A regulator that passes its supply (an unpowered ITV), or a line stuck open, drives the bellows
with a pressure the controller never asked for. The controller counters it within a tick and the
actuation's motion check may latch the channel onto its other line, so the excess force lasts a
few tenths of a second at a time (the law bangs between the lines) and then, with the other
regulator failed too, pulls the bellows to the opposite stop against the commands. The
monitor's half-second force check averages that away; this check looks at short windows.

Per channel, on each :data:`WINDOW_S` sub-window (ending every :data:`STEP_S`) of fresh
readings, at the readings' own stamps: the line fit's rate r' and mean r, and the band of force
the plant can need to move so, over its plausible parameters (:class:`ModelIntervals`: k and c
within their spread, food stiffening, the effective area within ``area_uncertainty``)::

    force_low  = c_lo r' (r' > 0) or c_hi r' ;  + k_lo/k F(r) (F > 0) or k_hi/k F(r)
    force_high = the other extremes

beside the band of force the commands can give, from the chamber pressure's envelope
(:class:`PressureEnvelope`: whatever the lag and delay, the pressure stays inside it; taken over
the sub-window)::

    push_high = A (1 +- u_A) max(high) ;  push_low = A (1 -+ u_A) min(low)

Evidence of a runaway **up**: ``force_low - push_high > F_0 + z sd`` while moving up beyond
``z sd(r')``; **down**: ``push_low - force_high > F_0 + z sd`` while moving down (a vacuum line
passing its supply against a pressure command). ``sd`` from the measured noise as the window
check has it (the larger of the tracked and the window's figure).

*Confirmation and false-alarm rate.* A runaway is raised when evidence is seen in two
sub-windows that share no sample, no more than :data:`SPAN_S` apart. The deterministic part of
both margins is bounded by construction (each parameter at its extreme, the pressure inside its
envelope); the benchmark prints how close clean runs come (``runaway peak``). What is left is
the noise: beyond z = 5 sd with probability 5.7e-7 in each of two independent windows,
3e-13 a pair; ~1.7e7 pairs a day (a sub-window every 0.05 s, ten partners each): 6e-6 false
runaways per channel-day from the noise.

*Detection time.* With the simulator's supply-passing regulator on ma1 (sim.yaml, FH-SDRE) the
first evidence comes ~0.2 s after the onset, the second ~0.35 s later: 0.5-0.75 s with the
monitor's 0.25 s hop (bench/results.md, "Health checks").
"""

from __future__ import annotations

import math

import numpy as np

from gastro_control.model_bounds import ModelIntervals

__all__ = ['SPAN_S', 'STEP_S', 'WINDOW_S', 'RunawayCheck']

#: a sub-window's length: long enough to fit a rate through the noise (40 readings at 200 Hz),
#: short enough to see one bang of a law fighting a passing regulator (~0.1-0.2 s)
WINDOW_S = 0.2
#: sub-windows end this often
STEP_S = 0.05
#: two pieces of evidence this far apart at most confirm a runaway (a law fighting a passing
#: regulator bangs every ~0.3-0.7 s)
SPAN_S = 1.0
#: fresh readings a sub-window needs
_LEAST_SAMPLES = 8


class RunawayCheck:
    """Per channel, the runaway evidence of each sub-window and its confirmation."""

    def __init__(self, *, k_n_per_m: np.ndarray, c_ns_per_m: np.ndarray,
                 stiffening: np.ndarray, span_m: float, area_m2: np.ndarray,
                 area_slope: float, intervals: ModelIntervals, u_k: np.ndarray,
                 u_c: np.ndarray, area_uncertainty: np.ndarray, unmodelled_force_n: float,
                 threshold_sigma: float) -> None:
        self.k = np.asarray(k_n_per_m, dtype=float)
        self.c = np.asarray(c_ns_per_m, dtype=float)
        self.stiffening = np.asarray(stiffening, dtype=float)
        self.span_m = float(span_m)
        self.area_m2 = np.asarray(area_m2, dtype=float)
        self.area_slope = float(area_slope)
        self.k_low = 1.0 - intervals.stiffness_spread
        self.k_high = 1.0 + np.asarray(u_k, dtype=float)
        self.c_low = 1.0 - intervals.damping_spread
        self.c_high = 1.0 + np.asarray(u_c, dtype=float)
        self.area_uncertainty = np.asarray(area_uncertainty, dtype=float)
        self.unmodelled_force_n = float(unmodelled_force_n)
        self.z = float(threshold_sigma)
        count = len(self.k)
        self._first_end = np.full(count, math.nan)
        self._last_end = np.full(count, math.nan)
        self._last_checked = -math.inf
        #: the largest margin / threshold seen per channel (1 = evidence)
        self.peak = np.zeros(count)
        #: the figures of the last evidence per channel (force needed, force given, N)
        self.needed_n = np.full(count, math.nan)
        self.given_n = np.full(count, math.nan)
        self.direction = np.zeros(count)
        self.at_m = np.full(count, math.nan)

    def reset(self) -> None:
        self._first_end[:] = math.nan
        self._last_end[:] = math.nan
        self._last_checked = -math.inf

    def evaluate(self, t_now: float, stamps: np.ndarray, r: np.ndarray, fresh: np.ndarray,
                 t: np.ndarray, high_pa: np.ndarray, low_pa: np.ndarray, noise_m: np.ndarray,
                 lag: int, use: np.ndarray, hop_s: float) -> np.ndarray:
        """The channels with a confirmed runaway after the sub-windows ending in
        (last call, ``t_now``]. ``stamps``, ``r`` (from neutral), ``fresh``: the window's
        readings (n, C); ``t``: its ticks (n,); ``high_pa``/``low_pa``: the pressure envelope
        at each tick; ``noise_m``: each channel's noise sd; ``lag``: the noise's correlation in
        samples; ``use``: the channels to judge; ``hop_s``: how far back a first call looks."""
        confirmed = np.zeros(len(self.k), dtype=bool)
        ends = np.arange(t_now, max(self._last_checked, t_now - hop_s - 1e-9) + 1e-9, -STEP_S)
        self._last_checked = t_now
        for end in ends[::-1]:
            if end - WINDOW_S < t[0] - 1e-9:
                continue
            evidence = self._evidence(end, stamps, r, fresh, t, high_pa, low_pa, noise_m,
                                      lag) & use
            start_new = evidence & (np.isnan(self._first_end)
                                    | (end - self._last_end > SPAN_S + 1e-9))
            self._first_end = np.where(start_new, end, self._first_end)
            self._last_end = np.where(evidence, end, self._last_end)
            confirmed |= evidence & (end - self._first_end >= WINDOW_S - 1e-9)
            stale = end - self._last_end > SPAN_S + 1e-9
            self._first_end = np.where(stale, math.nan, self._first_end)
        return confirmed

    def _evidence(self, end: float, stamps: np.ndarray, r: np.ndarray, fresh: np.ndarray,
                  t: np.ndarray, high_pa: np.ndarray, low_pa: np.ndarray,
                  noise_m: np.ndarray, lag: int) -> np.ndarray:
        inside = fresh & (stamps > end - WINDOW_S - 1e-9) & (stamps <= end + 1e-9)
        ticks = (t > end - WINDOW_S - 1e-9) & (t <= end + 1e-9)
        samples = inside.sum(axis=0)
        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
            s_mean = np.where(inside, stamps, 0.0).sum(axis=0) / samples
            r_mean = np.where(inside, r, 0.0).sum(axis=0) / samples
            sc = np.where(inside, stamps - s_mean, 0.0)
            spread = (sc ** 2).sum(axis=0)
            slope = (sc * np.where(inside, r - r_mean, 0.0)).sum(axis=0) / spread
            sd_slope = noise_m * np.sqrt(lag / spread)
            sd_mean = noise_m * np.sqrt(lag / samples)
        ok = (samples >= _LEAST_SAMPLES) & (spread > 0.0) & ticks.any()
        if not ok.any():
            return ok
        # the line fit's rate is the rate averaged with parabolic weights over the sub-window:
        # the pressure that drove it is the envelope averaged with the same weights
        weight = np.where(ticks, np.maximum((0.5 * WINDOW_S) ** 2
                                            - (t - (end - 0.5 * WINDOW_S)) ** 2, 0.0), 0.0)
        weight = weight / max(float(weight.sum()), 1e-300)
        # never less than a vented chamber gives (0 Pa), at every tick: a regulator or a line
        # that loses its pressure faster than the lag allows is no response, not a runaway
        high = weight @ np.where(ticks[:, None], np.maximum(high_pa, 0.0), 0.0)
        low = weight @ np.where(ticks[:, None], np.minimum(low_pa, 0.0), 0.0)
        d = np.maximum(r_mean, 0.0)
        spring = self.k * (r_mean + self.stiffening * d ** 3 / (3.0 * self.span_m ** 2))
        area = self.area_m2 * (1.0 - self.area_slope * np.clip(r_mean, 0.0, self.span_m)
                               / self.span_m)
        damper = self.c * slope
        force_low = (damper * np.where(slope > 0.0, self.c_low, self.c_high)
                     + spring * np.where(spring > 0.0, self.k_low, self.k_high))
        force_high = (damper * np.where(slope > 0.0, self.c_high, self.c_low)
                      + spring * np.where(spring > 0.0, self.k_high, self.k_low))
        u_a = self.area_uncertainty
        push_high = area * (1.0 + u_a) * high
        push_low = area * (1.0 + u_a) * low
        # each margin's sd from the noise, through the factors its own extreme took
        spring_sd = self.k * (1.0 + self.stiffening) * sd_mean
        sd_low = np.hypot(self.c * np.where(slope > 0.0, self.c_low, self.c_high) * sd_slope,
                          spring_sd * np.where(spring > 0.0, self.k_low, self.k_high))
        sd_high = np.hypot(self.c * np.where(slope > 0.0, self.c_high, self.c_low) * sd_slope,
                           spring_sd * np.where(spring > 0.0, self.k_high, self.k_low))
        up_threshold = self.unmodelled_force_n + self.z * sd_low
        down_threshold = self.unmodelled_force_n + self.z * sd_high
        up = force_low - push_high
        down = push_low - force_high
        moving = self.z * sd_slope
        up_evidence = ok & (up > up_threshold) & (slope > moving)
        down_evidence = ok & (down > down_threshold) & (slope < -moving)
        with np.errstate(invalid='ignore', divide='ignore'):
            ratio = np.where(ok, np.maximum(up / up_threshold, down / down_threshold), 0.0)
        self.peak = np.fmax(self.peak, ratio)
        evidence = up_evidence | down_evidence
        self.at_m = np.where(evidence, r_mean, self.at_m)
        self.needed_n = np.where(up_evidence, force_low,
                                 np.where(down_evidence, force_high, self.needed_n))
        self.given_n = np.where(up_evidence, push_high,
                                np.where(down_evidence, push_low, self.given_n))
        self.direction = np.where(up_evidence, 1.0, np.where(down_evidence, -1.0,
                                                             self.direction))
        return evidence
