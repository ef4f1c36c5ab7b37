"""The health monitor's model intervals, the chamber pressure's envelope and the runaway check
(gastro_control.model_bounds, gastro_control.runaway; pure, no simulator).

* The intervals come from the rig file: without ci95 the envelope's (wide), with sharp ci95
  narrower, with wide ci95 wider than the envelope.
* The pressure envelope holds every first-order path inside the stated lag and delay (checked
  against scipy's exact integration of random paths), and is not trivially wide.
* The runaway check: a bellows obeying the model at its softest, least damped extreme, driven by
  the largest pressure the envelope allows, gives no evidence (the bound holds by construction);
  the same bellows with a passing regulator's pressure is confirmed after two disjoint windows.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gastro_control.health import HealthMonitor
from gastro_control.model_bounds import (
    CI_FACTOR,
    ENVELOPE_SPREAD,
    IDENTIFIED_FLOOR,
    POOR_FIT_FLOOR,
    PressureEnvelope,
    model_intervals,
)
from gastro_control.runaway import WINDOW_S, RunawayCheck
from gastro_description.rig import IdentifiedModel, load_rig

RIG = load_rig()


def _identified(ci95: dict[str, float] | None, quality: str = 'good') -> IdentifiedModel:
    rispa = RIG.rispa
    return IdentifiedModel(
        k_t_n_per_m=rispa.k_t_n_per_m, c_t_ns_per_m=rispa.c_t_ns_per_m,
        stiffening=RIG.bellows.stiffening, vacuum_gain=1.0, dead_time_s=0.015, lag_s=0.085,
        lag_product_s2=0.0, offset_m=0.0, viscoelastic_ratio=0.0,
        viscoelastic_time_constant_s=1.0, ci95=tuple((ci95 or {}).items()),
        noise_sd_m=1e-5, quantization_m=0.0, quality=quality)


def _rig_with(ci95: dict[str, float] | None, quality: str = 'good'):
    return dataclasses.replace(RIG, channels=tuple(
        dataclasses.replace(channel, identified=_identified(ci95, quality))
        for channel in RIG.channels))


def test_without_intervals_the_bounds_are_the_envelopes() -> None:
    u = RIG.health.model_force_uncertainty
    for rig in (RIG, _rig_with(None)):
        intervals = model_intervals(rig)
        assert np.all(intervals.stiffness_spread == ENVELOPE_SPREAD)
        assert np.all(intervals.damping_spread == ENVELOPE_SPREAD)
        assert np.all(intervals.area_uncertainty == RIG.health.area_uncertainty)
        assert np.all(intervals.lag_uncertainty_s == RIG.health.lag_uncertainty_s)
        u_k, u_c = intervals.force_uncertainty(u)
        assert np.allclose(u_k, u) and np.allclose(u_c, u)
        assert all(source.startswith('envelope') for source in intervals.source)


def test_identified_intervals_narrow_or_widen_the_bounds() -> None:
    k, c = RIG.rispa.k_t_n_per_m, RIG.rispa.c_t_ns_per_m
    u = RIG.health.model_force_uncertainty
    sharp = model_intervals(_rig_with({'k_t_n_per_m': 0.01 * k, 'c_t_ns_per_m': 0.03 * c,
                                       'lag_s': 0.002, 'dead_time_s': 0.001}))
    assert np.allclose(sharp.stiffness_spread, IDENTIFIED_FLOOR)
    assert np.allclose(sharp.damping_spread, IDENTIFIED_FLOOR)
    assert np.allclose(sharp.lag_uncertainty_s, 0.02)         # the floor, above 2 x 3 ms
    u_k, u_c = sharp.force_uncertainty(u)
    assert np.all(u_k < u) and np.all(u_c < u)
    assert np.allclose(u_k, u - ENVELOPE_SPREAD + IDENTIFIED_FLOOR)
    wide = model_intervals(_rig_with({'k_t_n_per_m': 0.25 * k, 'c_t_ns_per_m': 0.2 * c,
                                      'lag_s': 0.05, 'dead_time_s': 0.02}))
    assert np.allclose(wide.stiffness_spread, CI_FACTOR * 0.25)
    assert np.allclose(wide.damping_spread, CI_FACTOR * 0.2)
    assert np.allclose(wide.lag_uncertainty_s, CI_FACTOR * 0.07)
    u_k, u_c = wide.force_uncertainty(u)
    assert np.all(u_k > u) and np.all(u_c > u)
    # a fit identify calls poor narrows k and c to POOR_FIT_FLOOR only, and nothing else
    poor = model_intervals(_rig_with({'k_t_n_per_m': 0.01 * k, 'c_t_ns_per_m': 0.03 * c,
                                      'lag_s': 0.002, 'dead_time_s': 0.001}, quality='poor'))
    assert np.allclose(poor.stiffness_spread, POOR_FIT_FLOOR)
    assert np.allclose(poor.area_uncertainty, RIG.health.area_uncertainty)
    assert np.allclose(poor.lag_uncertainty_s, RIG.health.lag_uncertainty_s)
    # the monitor's bound takes them: a window's bound is narrower on the sharp rig
    assert np.allclose(HealthMonitor(_rig_with({'k_t_n_per_m': 0.01 * k,
                                                'c_t_ns_per_m': 0.03 * c})).u_k,
                       u - ENVELOPE_SPREAD + IDENTIFIED_FLOOR)
    assert np.allclose(HealthMonitor(RIG).u_k, u)


def _first_order(t: np.ndarray, command: np.ndarray, tau: float, delay: float,
                 p0: float) -> np.ndarray:
    """scipy's integration of tau p' = c(t - delay) - p, c held between ticks."""
    def rhs(time, p):
        index = max(int(np.searchsorted(t, time - delay, side='right')) - 1, 0)
        return [(command[index] - p[0]) / tau]
    solution = solve_ivp(rhs, (t[0], t[-1]), [p0], t_eval=t, max_step=0.002, rtol=1e-8,
                         atol=1.0)
    return solution.y[0]


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_the_pressure_envelope_holds_every_path_inside_its_lag_and_delay(seed: int) -> None:
    rng = np.random.default_rng(seed)
    dt = 0.005
    t = np.arange(0.0, 4.0, dt)
    # a law banging between the lines: random holds of 20-300 ms anywhere in the range
    command = np.empty_like(t)
    k = 0
    while k < len(t):
        hold = int(rng.integers(4, 60))
        command[k:k + hold] = rng.uniform(-80e3, 95e3)
        k += hold
    lag_max, delay = 0.18, 0.075
    envelope = PressureEnvelope(np.array([lag_max]), delay, low_pa=-80e3, high_pa=95e3)
    # fed in uneven blocks, as the node (one tick) and the batch runs (many) feed it
    highs, lows = [], []
    edges = np.unique(np.concatenate(([0, len(t)], rng.integers(1, len(t), 12))))
    for a, b in zip(edges[:-1], edges[1:]):
        high, low = envelope.update(t[a:b], command[a:b, None])
        highs.append(high[:, 0])
        lows.append(low[:, 0])
    high, low = np.concatenate(highs), np.concatenate(lows)
    for tau in (0.02, 0.05, 0.1, lag_max):
        for dead in (0.0, 0.03, delay):
            path = _first_order(t, command, tau, dead, p0=rng.uniform(-80e3, 95e3))
            assert np.all(path <= high + 1.0), (tau, dead)
            assert np.all(path >= low - 1.0), (tau, dead)
    # not trivially wide: a command held for 10 lags leaves a band of a few Pa around it
    held = PressureEnvelope(np.array([lag_max]), delay, low_pa=-80e3, high_pa=95e3)
    t_held = np.arange(0.0, 10 * lag_max + delay, dt)
    high, low = held.update(t_held, np.full((len(t_held), 1), 40e3))
    assert high[-1, 0] - low[-1, 0] < 175e3 * math.exp(-9.5)


def _check(rig=RIG) -> tuple[RunawayCheck, HealthMonitor]:
    monitor = HealthMonitor(rig, reaction='report')
    return monitor.runaway, monitor


def _bellows(t: np.ndarray, pressure: np.ndarray, *, k: float, c: float, area: float,
             r0: float = 0.0) -> np.ndarray:
    """c r' + F(r) = A(r) p with the rig's statics (stiffening above neutral, the area falling
    toward the stop), k, c, A scaled as given; explicit Euler at 0.1 ms."""
    span = RIG.course.max_m - RIG.course.neutral_m
    stiffening, slope = RIG.bellows.stiffening, RIG.bellows.area_slope
    fine = np.arange(t[0], t[-1] + 1e-12, 1e-4)
    p = np.interp(fine, t, pressure)
    r = np.empty_like(fine)
    r[0] = r0
    for i in range(1, len(fine)):
        x = r[i - 1]
        spring = k * (x + stiffening * max(x, 0.0) ** 3 / (3.0 * span ** 2))
        force = area * (1.0 - slope * min(max(x, 0.0), span) / span) * p[i - 1]
        r[i] = x + 1e-4 * (force - spring) / c
    return np.interp(t, fine, r)


def _run_check(check: RunawayCheck, t: np.ndarray, r: np.ndarray, command: np.ndarray,
               envelope: PressureEnvelope, noise_m: float) -> list[float]:
    """Feed the check hop by hop (0.25 s) over a 0.5 s window; the times it confirms."""
    high, low = envelope.update(t, command[:, None])
    confirmed_at = []
    for end in np.arange(0.5, t[-1] + 1e-9, 0.25):
        inside = (t > end - 0.5 - 1e-9) & (t <= end + 1e-9)
        stamps = t[inside][:, None]
        confirmed = check.evaluate(float(end), stamps, r[inside][:, None],
                                   np.ones_like(stamps, dtype=bool), t[inside],
                                   high[inside], low[inside], np.array([noise_m]), 4,
                                   np.array([True]), 0.25)
        if confirmed[0]:
            confirmed_at.append(float(end))
    return confirmed_at


def _one_channel(monitor: HealthMonitor) -> RunawayCheck:
    """The monitor's runaway check cut to its first channel."""
    check = monitor.runaway
    one = RunawayCheck.__new__(RunawayCheck)
    for name, value in vars(check).items():
        setattr(one, name, value[:1].copy() if isinstance(value, np.ndarray) else value)
    return one


def test_a_bellows_inside_the_model_gives_no_runaway_evidence() -> None:
    _, monitor = _check()
    check = _one_channel(monitor)
    dt = 0.005
    t = np.arange(0.0, 6.0, dt)
    command = np.where((t % 1.0) < 0.5, 95e3, -80e3)
    intervals = monitor.intervals
    envelope = PressureEnvelope(intervals.lag_max_s[:1], intervals.delay_max_s,
                                low_pa=-80e3, high_pa=95e3)
    # the fastest path the check allows: the softest, least damped bellows under the largest
    # pressure inside the envelope (the envelope's own upper edge, a path it must allow)
    probe = PressureEnvelope(intervals.lag_max_s[:1], intervals.delay_max_s,
                             low_pa=-80e3, high_pa=95e3)
    high, _ = probe.update(t, command[:, None])
    area = RIG.channels[0].effective_area_m2 * (1.0 + intervals.area_uncertainty[0])
    k = RIG.rispa.k_t_n_per_m * (1.0 - intervals.stiffness_spread[0])
    c = RIG.rispa.c_t_ns_per_m * (1.0 - intervals.damping_spread[0])
    r = _bellows(t, np.maximum(high[:, 0], 0.0), k=k, c=c, area=area)
    assert r.max() > 0.004 and np.abs(np.diff(r)).max() / dt > 0.01    # far and fast
    confirmed = _run_check(check, t, r, command, envelope, noise_m=5e-6)
    print(f'\nFIGURE runaway peak margin / threshold inside the model: {check.peak[0]:.2f}')
    assert confirmed == []
    assert check.peak[0] < 1.0


def test_a_passing_regulator_is_confirmed_after_two_disjoint_windows() -> None:
    _, monitor = _check()
    check = _one_channel(monitor)
    dt = 0.005
    t = np.arange(0.0, 3.0, dt)
    command = np.full_like(t, 20e3)
    intervals = monitor.intervals
    envelope = PressureEnvelope(intervals.lag_max_s[:1], intervals.delay_max_s,
                                low_pa=-80e3, high_pa=95e3)
    # from 1.5 s the chamber sits at a 300 kPa supply while 20 kPa is commanded
    chamber = np.where(t < 1.5, 20e3, 300e3)
    r = _bellows(t, chamber, k=RIG.rispa.k_t_n_per_m, c=RIG.rispa.c_t_ns_per_m,
                 area=RIG.channels[0].effective_area_m2,
                 r0=RIG.channels[0].effective_area_m2 * 20e3 / RIG.rispa.k_t_n_per_m)
    confirmed_at = _run_check(check, t, r, command, envelope, noise_m=5e-6)
    print(f'\nFIGURE runaway confirmed at {confirmed_at[:1]} (onset 1.5 s); '
          f'needs {check.needed_n[0]:.2f} N, given {check.given_n[0]:.2f} N')
    assert confirmed_at and 1.5 + WINDOW_S <= confirmed_at[0] <= 2.5
    assert check.direction[0] == 1.0 and check.needed_n[0] > check.given_n[0]
