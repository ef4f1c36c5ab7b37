"""``tune``: controller gains for a rig file, chosen on an ensemble of its identified plants.

    ros2 run gastro_control tune --rig-file identified_rig.yaml --controller fh_sdre \
        --out tuned_fh_sdre.yaml

Pure module (no rclpy). The plant of each channel is the rig file's identified model
(:mod:`gastro_control.channel_model`: dead time, second-order pneumatic lag, bellows compliance,
time constant and stiffening, the vacuum line's gain, the sensors' low-pass); the ensemble is the
nominal plant plus ``--plants - 1`` plants drawn from the identified 95 % intervals (normal,
sigma = half-width / 1.96, one draw per channel and parameter, seeded). Every candidate gain set
runs the paper's sinusoid (the sequencer's ``paper`` preset, wave established) on every plant at
once in one vectorised closed loop that does what the controller cores do each tick: error and
its filtered rate (:class:`gastro_control.estimation.ErrorRateEstimator`'s filter), the model
feedforward from the rig file's k_t and c_t, the law (FH-SDRE gain from
:class:`gastro_control.riccati.FiniteHorizonRiccati` at the tick's time to go, FL's LQR gain and
cancellation, PD), the force rule's line hysteresis and the limits' clamps, the interlock. A test
runs the real cores on the same plant and checks the two agree.

Objective, minimised over a grid (then a finer grid around the best): the mean over the plants
of (mean segment RMSE in mm + ``lambda`` x mean segment control norm). Robustness constraint: a
candidate counts only if on **every** plant the loop stays stable and within the limits: its
ringing (RMS of the measured displacement above ``ringing_hz`` = 1 Hz, 4th-order Butterworth
high-pass run forward and back, max over channels) stays below ``--ringing-limit-mm``, no
command saturates on more than 1 % of the ticks, nothing reaches the interlock, and the error
stays below 3 mm. Gains searched: FH-SDRE and FL-LQR ``q_weight`` (Q = S = q I, R = I) and the
error-rate filter ``velocity_filter_s``; PD ``kp_n_per_mm`` and ``kd_ns_per_mm``.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy import signal

from gastro_control.config import ControllerConfig
from gastro_control.laws import NominalPlant, ReferenceState, TrackingState, build_laws
from gastro_control.metrics import CONTROL_NORM_DEFINITION, RMSE_DEFINITION
from gastro_control.model import MM_PER_M
from gastro_description.rig import IdentifiedModel, Rig, RigDescriptionError, load_rig

__all__ = [
    'EnsemblePlants',
    'LoopFigures',
    'TuneError',
    'TUNED_CONTROLLERS',
    'main',
    'reference_arrays',
    'run_ensemble',
    'sample_plants',
    'tune_controller',
]

TUNED_CONTROLLERS = ('fh_sdre', 'fl_lqr', 'pd')
RINGING_HZ = 1.0
RINGING_DEFINITION = (f'ringing = RMS of the measured displacement above {RINGING_HZ:g} Hz '
                      '(4th-order Butterworth high-pass, forward and back) over the window, mm')
_TAU_POINTS = np.concatenate([[0.0], np.geomspace(0.01, 60.0, 48)])


class TuneError(ValueError):
    """A rig file without identified channels, or options that cannot be tuned."""


@dataclass(frozen=True)
class EnsemblePlants:
    """Per plant (P) and channel (C) arrays of the identified model's parameters, SI."""

    gain_m_per_pa: np.ndarray
    time_constant_s: np.ndarray
    dead_time_s: np.ndarray
    lag_s: np.ndarray
    lag_product_s2: np.ndarray
    vacuum_gain: np.ndarray
    offset_m: np.ndarray
    stiffening: np.ndarray
    viscoelastic_ratio: np.ndarray
    viscoelastic_time_constant_s: np.ndarray

    @property
    def count(self) -> int:
        return self.gain_m_per_pa.shape[0]

    def take(self, index: Sequence[int]) -> EnsemblePlants:
        return EnsemblePlants(*[getattr(self, f)[list(index)] for f in self.__dataclass_fields__])


def _identified(rig: Rig) -> list[IdentifiedModel]:
    models = []
    for channel in rig.channels:
        if channel.identified is None:
            raise TuneError(f'{rig.source}: rig.channels.{channel.name}.identified: missing '
                            '(run `identify` on an excitation run first)')
        models.append(channel.identified)
    return models


#: a half-width above this fraction of its value says "not identified": it is capped there
UNIDENTIFIED_FRACTION = 0.5


def unidentified(rig: Rig) -> list[str]:
    """``channel.key`` of every identified value whose interval is wider than the cap."""
    names = []
    for channel, model in zip(rig.channels, _identified(rig)):
        for key, width in model.ci95:
            value = abs(getattr(model, key))
            if value > 0.0 and width > UNIDENTIFIED_FRACTION * value:
                names.append(f'{channel.name}.{key}')
    return names


def sample_plants(rig: Rig, count: int, *, seed: int = 0) -> EnsemblePlants:
    """Plant 0 = the identified values; the others drawn from their 95 % intervals.

    An interval wider than :data:`UNIDENTIFIED_FRACTION` of its value (a parameter the run did
    not pin down, e.g. a dead time traded against a lag) is capped there, and ``tune`` names it.
    """
    models = _identified(rig)
    area = np.array([channel.effective_area_m2 for channel in rig.channels])
    rng = np.random.default_rng(seed)

    def draw(key: str, low: float) -> np.ndarray:
        value = np.array([getattr(m, key) for m in models])
        width = np.minimum([m.half_width(key) for m in models],
                           UNIDENTIFIED_FRACTION * np.abs(value))
        sigma = width / 1.959964
        out = np.tile(value, (count, 1))
        if count > 1:
            out[1:] += sigma * rng.standard_normal((count - 1, len(models)))
        return np.maximum(out, low)

    k = draw('k_t_n_per_m', 1.0)
    c = draw('c_t_ns_per_m', 1.0)
    lag = draw('lag_s', 1e-3)
    return EnsemblePlants(gain_m_per_pa=area / k, time_constant_s=c / k,
                          dead_time_s=draw('dead_time_s', 0.0), lag_s=lag,
                          lag_product_s2=np.minimum(draw('lag_product_s2', 1e-7), lag ** 2),
                          vacuum_gain=draw('vacuum_gain', 0.05), offset_m=draw('offset_m', -1.0),
                          stiffening=draw('stiffening', 0.0),
                          viscoelastic_ratio=draw('viscoelastic_ratio', 0.0),
                          viscoelastic_time_constant_s=draw('viscoelastic_time_constant_s', 0.1))


def reference_arrays(rig: Rig, t_s: np.ndarray, *, preset: str = 'paper',
                     wave: str = '') -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sequencer's reference (position m, velocity, acceleration; (T, C)) at ``t_s``."""
    from gastro_sequencer.sequencer import Sequencer
    from gastro_sequencer.settings import SequencerSettings, build_source

    sequencer = Sequencer(build_source(rig, SequencerSettings(preset=preset, wave=wave,
                                                              wave_established=True)))
    sequencer.start(0.0)
    samples = [sequencer.sample(float(t)) for t in t_s]
    return (np.array([s.position_m for s in samples]), np.array([s.velocity_m_s for s in samples]),
            np.array([s.acceleration_m_s2 for s in samples]))


@dataclass(frozen=True)
class LoopFigures:
    """Per run (candidate x plant) and channel figures over the window."""

    rmse_mm: np.ndarray            # (N, C)
    control_norm: np.ndarray       # (N, C)
    ringing_mm: np.ndarray         # (N, C)
    saturated_fraction: np.ndarray  # (N, C)
    interlocked: np.ndarray        # (N, C) bool
    max_error_mm: np.ndarray       # (N, C)
    measured_m: np.ndarray | None = None   # (T, N, C) when asked


def _law_tables(controller: str, rig: Rig,
                configs: Sequence[ControllerConfig]) -> tuple[np.ndarray, np.ndarray]:
    """Each config's law as linear coefficients, read by probing the law itself.

    Every law is linear in the error, its rate and the reference (FL's paper form through the
    measured position q = r + e and its rate): force = F . [r, r', r''] - G(tau) . [e, e'].
    Returns G (K, C, T, 2) at every :data:`_TAU_POINTS` (FH-SDRE's time to go; the others do
    not depend on it) and F (K, C, 3).
    """
    gains = np.zeros((len(configs), len(rig.channels), _TAU_POINTS.size, 2))
    feedforward = np.zeros((len(configs), len(rig.channels), 3))
    channels = len(rig.channels)
    zero = np.zeros(channels)
    one = np.ones(channels)
    for i, config in enumerate(configs):
        plant = NominalPlant.from_rig(rig, u_unit=config.u_unit)
        law = build_laws(plant, config)[controller]

        def probe(tau: float, e=zero, rate=zero, pos=zero, vel=zero, acc=zero) -> np.ndarray:
            law.reset()
            if controller == 'fh_sdre':
                # the law re-arms below sdre_rearm_s, as it does when running
                law.horizon_end_s = 100.0 + tau
            state = TrackingState(error_mm=e, error_rate_mm_s=rate, position_mm=pos + e,
                                  velocity_mm_s=vel + rate)
            return law.update(100.0, 0.005, state, ReferenceState(pos, vel, acc))

        feedforward[i] = np.stack([probe(1.0, pos=one), probe(1.0, vel=one),
                                   probe(1.0, acc=one)], axis=-1)
        taus = _TAU_POINTS if controller == 'fh_sdre' else _TAU_POINTS[:1]
        for t_index, tau in enumerate(taus):
            gains[i, :, t_index, 0] = -probe(float(tau), e=one)
            gains[i, :, t_index, 1] = -probe(float(tau), rate=one)
        if controller != 'fh_sdre':
            gains[i] = gains[i, :, :1, :]
    return gains, feedforward


def run_ensemble(rig: Rig, controller: str, configs: Sequence[ControllerConfig],
                 plants: EnsemblePlants, *, duration_s: float = 50.0, skip_s: float = 10.0,
                 dt_s: float = 0.005, sensor_filter_hz: float = 10.0, sensor_filter_order: int = 2,
                 keep_traces: bool = False) -> LoopFigures:
    """Every config on every plant; runs ordered config-major (index = config * P + plant)."""
    if controller not in TUNED_CONTROLLERS:
        raise TuneError(f'controller must be one of {", ".join(TUNED_CONTROLLERS)}, '
                        f'got {controller!r}')
    steps = int(round(duration_s / dt_s))
    t = np.arange(steps) * dt_s
    ref_m, ref_v, ref_a = reference_arrays(rig, t)
    channels = len(rig.channels)
    n_cfg, n_plant = len(configs), plants.count
    shape = (n_cfg * n_plant, channels)

    def per_plant(values: np.ndarray) -> np.ndarray:
        return np.tile(values, (n_cfg, 1))

    tables, feedforward = _law_tables(controller, rig, configs)   # (K, C, T, 2), (K, C, 3)
    tables = np.repeat(tables, n_plant, axis=0)                 # (N, C, T, 2)
    feedforward = np.repeat(feedforward, n_plant, axis=0)       # (N, C, 3)
    measurement_rule = [c.line_rule for c in configs]
    if len(set(measurement_rule)) != 1:
        raise TuneError('every candidate must use one switching rule')
    measurement_rule = measurement_rule[0] == 'measurement'
    band = configs[0].measurement_deadband_m
    filter_tau = np.repeat(np.array([c.velocity_filter_s for c in configs]), n_plant)[:, None]
    keep_rate = np.exp(-dt_s / filter_tau) if np.all(filter_tau > 0) else np.zeros_like(filter_tau)
    horizon = configs[0].sdre_horizon_s
    rearm = configs[0].sdre_rearm_s
    deadband = np.repeat(np.array([c.force_deadband_n for c in configs]), n_plant)[:, None]
    area = np.array([ch.effective_area_m2 for ch in rig.channels])
    limits = rig.limits
    neutral = rig.course.neutral_m
    span = rig.course.max_m - neutral
    # plant arrays (N, C)
    gain = per_plant(plants.gain_m_per_pa)
    big_t = per_plant(plants.time_constant_s)
    rho = per_plant(plants.viscoelastic_ratio)
    tau_ve = per_plant(plants.viscoelastic_time_constant_s)
    stiff = per_plant(plants.stiffening) / (3.0 * span ** 2)
    vac_gain = per_plant(plants.vacuum_gain)
    offset = per_plant(plants.offset_m)
    delay = per_plant(plants.dead_time_s) / dt_s
    whole = np.floor(delay).astype(int)
    frac = delay - whole
    max_delay = int(whole.max()) + 2
    # second-order lag, exact ZOH, as x+ = Ad x + Bd u per element
    ad = np.zeros(shape + (2, 2))
    bd = np.zeros(shape + (2,))
    lag, product = per_plant(plants.lag_s), per_plant(plants.lag_product_s2)
    # bellows [d, s] (s: the viscoelastic branch's dashpot): T d' = F - d - rho (d - s),
    # tau s' = d - s, F = K p - stiffening term, exact ZOH per element
    am = np.zeros(shape + (2, 2))
    bm = np.zeros(shape + (2,))
    for index in np.ndindex(*shape):
        a_cont = np.array([[0.0, 1.0], [-1.0 / product[index], -lag[index] / product[index]]])
        b_cont = np.array([[0.0], [1.0 / product[index]]])
        a_disc, b_disc, *_ = signal.cont2discrete((a_cont, b_cont, np.eye(2), np.zeros((2, 1))),
                                                  dt_s, method='zoh')
        ad[index] = a_disc
        bd[index] = b_disc[:, 0]
        a_cont = np.array([[-(1.0 + rho[index]) / big_t[index], rho[index] / big_t[index]],
                           [1.0 / tau_ve[index], -1.0 / tau_ve[index]]])
        b_cont = np.array([[1.0 / big_t[index]], [0.0]])
        a_disc, b_disc, *_ = signal.cont2discrete((a_cont, b_cont, np.eye(2), np.zeros((2, 1))),
                                                  dt_s, method='zoh')
        am[index] = a_disc
        bm[index] = b_disc[:, 0]
    sos = None
    if sensor_filter_hz > 0.0:
        sos = signal.butter(sensor_filter_order, sensor_filter_hz, btype='lowpass',
                            fs=1.0 / dt_s, output='sos')
    # states
    history = np.zeros((max_delay + 1,) + shape)     # ring of effective commands (Pa)
    lag_state = np.zeros(shape + (2,))
    mech_state = np.zeros(shape + (2,))
    d = np.zeros(shape)
    y0 = neutral + offset
    filter_state = None
    if sos is not None:
        zi = signal.sosfilt_zi(sos)
        filter_state = zi[None, None, :, :] * y0[:, :, None, None]
    rate = np.zeros(shape)
    last_error = np.full(shape, np.nan)
    line = np.zeros(shape, dtype=int)
    horizon_end: float | None = None
    window = t >= skip_s - 1e-9
    n_win = int(window.sum())
    sq_err = np.zeros(shape)
    sq_force = np.zeros(shape)
    saturated = np.zeros(shape)
    interlocked = np.zeros(shape, dtype=bool)
    max_error = np.zeros(shape)
    measured_trace = np.zeros((n_win,) + shape, dtype=np.float32)
    row = 0
    measured = y0.copy()
    for k in range(steps):
        tk = t[k]
        # -- controller: the cores' prepare / law / allocate
        ref_mm = (ref_m[k] - neutral) * MM_PER_M
        error = (measured - neutral) * MM_PER_M - ref_mm
        if k == 0:
            rate = np.zeros(shape)
        else:
            rate = keep_rate * rate + (1.0 - keep_rate) * (error - last_error) / dt_s
        last_error = error
        if controller == 'fh_sdre':
            if horizon_end is None or horizon_end - tk < rearm:
                horizon_end = tk + horizon
            tau = horizon_end - tk
        else:
            tau = 0.0
        position = np.searchsorted(_TAU_POINTS, tau) - 1
        position = min(max(position, 0), _TAU_POINTS.size - 2)
        w = (tau - _TAU_POINTS[position]) / (_TAU_POINTS[position + 1] - _TAU_POINTS[position])
        w = min(max(w, 0.0), 1.0)
        g = (1.0 - w) * tables[:, :, position, :] + w * tables[:, :, position + 1, :]
        force = (feedforward[..., 0] * ref_mm + feedforward[..., 1] * ref_v[k] * MM_PER_M
                 + feedforward[..., 2] * ref_a[k] * MM_PER_M
                 - (g[..., 0] * error + g[..., 1] * rate))
        by_force = np.where(force > deadband, 1, np.where(force < -deadband, -1, line))
        if measurement_rule:
            above = measured > neutral + band
            below = measured < neutral - band
            line = np.where(above, 1, np.where(below, -1, np.where(line == 0, by_force, line)))
        else:
            line = by_force
        demand = force / area
        pressure = np.where(line == 1, np.clip(demand, 0.0, limits.pressure_max_pa), 0.0)
        vacuum = np.where(line == -1, np.clip(demand, limits.vacuum_min_pa, 0.0), 0.0)
        is_saturated = ((demand > limits.pressure_max_pa) & (line == 1)) | \
            ((demand < limits.vacuum_min_pa) & (line == -1))
        applied = (pressure + vacuum) * area
        # -- actuation's interlock, then the plant
        cut = measured > limits.displacement_interlock_m
        pressure = np.where(cut, 0.0, pressure)
        command = pressure + vac_gain * vacuum
        history = np.roll(history, 1, axis=0)
        history[0] = command
        index_now = np.minimum(whole, max_delay)
        delayed = (1.0 - frac) * np.take_along_axis(history, index_now[None], 0)[0] + \
            frac * np.take_along_axis(history, np.minimum(index_now + 1, max_delay)[None], 0)[0]
        if window[k]:
            sq_err += error ** 2
            sq_force += applied ** 2
            saturated += is_saturated
            interlocked |= cut
            max_error = np.maximum(max_error, np.abs(error))
            measured_trace[row] = measured
            row += 1
        # advance one step: lag (ZOH), bellows (exact linear part, stiffening explicit)
        pressure_out = lag_state[..., 0]
        drive = gain * pressure_out - stiff * np.maximum(d, 0.0) ** 3
        mech_state = np.einsum('ncij,ncj->nci', am, mech_state) + bm * drive[..., None]
        d = mech_state[..., 0]
        lag_state = np.einsum('ncij,ncj->nci', ad, lag_state) + bd * delayed[..., None]
        position_m = neutral + offset + d
        if sos is not None:
            x = position_m
            for section in range(sos.shape[0]):
                b0, b1, b2, _a0, a1, a2 = sos[section]
                z = filter_state[:, :, section, :]
                out = b0 * x + z[..., 0]
                z0 = b1 * x - a1 * out + z[..., 1]
                z1 = b2 * x - a2 * out
                filter_state[:, :, section, 0] = z0
                filter_state[:, :, section, 1] = z1
                x = out
            measured = x
        else:
            measured = position_m
        if not np.all(np.isfinite(measured)):
            measured = np.nan_to_num(measured, nan=limits.displacement_interlock_m)
    highpass = signal.butter(4, RINGING_HZ, btype='highpass', fs=1.0 / dt_s, output='sos')
    highpassed = signal.sosfiltfilt(highpass, measured_trace.astype(float), axis=0)
    ringing = np.sqrt(np.mean(highpassed ** 2,
                              axis=0)) * MM_PER_M
    return LoopFigures(rmse_mm=np.sqrt(sq_err / n_win), control_norm=np.sqrt(sq_force),
                       ringing_mm=ringing, saturated_fraction=saturated / n_win,
                       interlocked=interlocked, max_error_mm=max_error,
                       measured_m=measured_trace if keep_traces else None)


def _segment_mean(rig: Rig, per_channel: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Per segment means (…, C) -> {segment: (…)} and the mean of the segments."""
    segments = {}
    for segment in rig.segments:
        columns = [j for j, ch in enumerate(rig.channels) if ch.segment == segment.name]
        segments[segment.name] = per_channel[..., columns].mean(axis=-1)
    return segments, np.mean(np.stack(list(segments.values())), axis=0)


@dataclass(frozen=True)
class TuneResult:
    controller: str
    before: ControllerConfig
    after: ControllerConfig
    before_figures: LoopFigures
    after_figures: LoopFigures
    objective_before: float
    objective_after: float
    feasible_before: bool
    candidates: int
    feasible_candidates: int


def _score(rig: Rig, figures: LoopFigures, n_cfg: int, n_plant: int, lam: float,
           ringing_limit_mm: float) -> tuple[np.ndarray, np.ndarray]:
    _, mean_rmse = _segment_mean(rig, figures.rmse_mm)
    _, mean_norm = _segment_mean(rig, figures.control_norm)
    objective = (mean_rmse + lam * mean_norm).reshape(n_cfg, n_plant).mean(axis=1)
    ok = ((figures.ringing_mm.max(axis=1) < ringing_limit_mm)
          & (figures.saturated_fraction.max(axis=1) <= 0.01)
          & ~figures.interlocked.any(axis=1)
          & (figures.max_error_mm.max(axis=1) < 3.0)
          & np.isfinite(mean_rmse))
    feasible = ok.reshape(n_cfg, n_plant).all(axis=1)
    return objective, feasible


def _candidates(controller: str, base: ControllerConfig, centre: tuple[float, float] | None,
                width_decades: float, points: int) -> list[ControllerConfig]:
    if controller == 'pd':
        names = ('kp_n_per_mm', 'kd_ns_per_mm')
        default = (base.kp_n_per_mm, base.kd_ns_per_mm)
    else:
        names = ('q_weight', 'velocity_filter_s')
        default = (base.q_weight, base.velocity_filter_s)
    centre = centre or default
    spans = [np.geomspace(c * 10 ** -width_decades, c * 10 ** width_decades, points)
             for c in centre]
    if controller != 'pd':
        spans[1] = np.clip(spans[1], 0.05, 5.0)
    configs = []
    for a in spans[0]:
        for b in spans[1]:
            changes = {names[0]: float(a), names[1]: float(b)}
            if controller != 'pd':
                changes['s_weight'] = float(a)
            configs.append(base.with_changes(**changes))
    return configs


def tune_controller(rig: Rig, controller: str, *, plants: EnsemblePlants,
                    base: ControllerConfig = ControllerConfig(), lam: float = 5e-4,
                    ringing_limit_mm: float = 0.02, duration_s: float = 50.0,
                    skip_s: float = 10.0, points: int = 7) -> TuneResult:
    """Grid search (coarse, then fine around the best) under the robustness constraint."""
    n_plant = plants.count
    before = run_ensemble(rig, controller, [base], plants, duration_s=duration_s, skip_s=skip_s)
    objective_before, feasible_before = _score(rig, before, 1, n_plant, lam, ringing_limit_mm)
    best_config, best_value = None, math.inf
    total = feasible_total = 0
    centre = None
    for width in (2.0 if controller != 'pd' else 1.0, 0.4):
        configs = _candidates(controller, base, centre, width, points)
        figures = run_ensemble(rig, controller, configs, plants, duration_s=duration_s,
                               skip_s=skip_s)
        objective, feasible = _score(rig, figures, len(configs), n_plant, lam, ringing_limit_mm)
        total += len(configs)
        feasible_total += int(feasible.sum())
        for config, value, ok in zip(configs, objective, feasible):
            if ok and value < best_value:
                best_config, best_value = config, float(value)
        if best_config is None:
            break
        centre = ((best_config.kp_n_per_mm, best_config.kd_ns_per_mm) if controller == 'pd'
                  else (best_config.q_weight, best_config.velocity_filter_s))
    if best_config is None:
        raise TuneError(f'{controller}: no candidate keeps every sampled plant stable and within '
                        'the limits (widen the grid or relax --ringing-limit-mm)')
    after = run_ensemble(rig, controller, [best_config], plants, duration_s=duration_s,
                         skip_s=skip_s)
    return TuneResult(controller, base, best_config, before, after, float(objective_before[0]),
                      best_value, bool(feasible_before[0]), total, feasible_total)


def format_result(rig: Rig, result: TuneResult, lam: float) -> str:
    lines = [f'{result.controller}: {result.feasible_candidates} of {result.candidates} '
             'candidates stable and within limits on every plant']
    names = ([('kp_n_per_mm', 'kp'), ('kd_ns_per_mm', 'kd')] if result.controller == 'pd'
             else [('q_weight', 'q (= s)'), ('r_weight', 'r'),
                   ('velocity_filter_s', 'rate filter s')])
    header = f'{"":<7}' + ''.join(f' {label:>14}' for _, label in names) + \
        f' {"objective":>10}' + ''.join(
            f' {s.name.upper() + " RMSE":>9} {s.name.upper() + " norm":>9}'
            f' {s.name.upper() + " ring":>9}' for s in rig.segments)
    lines.append(header)
    for label, config, figures, value in (
            ('before', result.before, result.before_figures, result.objective_before),
            ('after', result.after, result.after_figures, result.objective_after)):
        rmse, _ = _segment_mean(rig, figures.rmse_mm[:1])
        norm, _ = _segment_mean(rig, figures.control_norm[:1])
        ring, _ = _segment_mean(rig, figures.ringing_mm[:1])
        lines.append(f'{label:<7}' + ''.join(f' {getattr(config, n):>14.4g}' for n, _ in names)
                     + f' {value:>10.4f}' + ''.join(
                         f' {rmse[s.name][0]:>9.3f} {norm[s.name][0]:>9.1f} {ring[s.name][0]:>9.4f}'
                         for s in rig.segments))
    if not result.feasible_before:
        lines.append('before: NOT stable and within limits on every sampled plant')
    lines.append(f'segment figures on the nominal identified plant; objective = mean over the '
                 f'plants of (mean segment RMSE mm + {lam:g} x mean segment control norm)')
    return '\n'.join(lines)


def write_parameter_file(result: TuneResult, rig: Rig, out: str | Path) -> Path:
    """A controller parameter file (ROS 2 form) with the tuned gains and the rig file."""
    config = result.after
    names = (('kp_n_per_mm', 'kd_ns_per_mm') if result.controller == 'pd'
             else ('q_weight', 's_weight', 'r_weight', 'velocity_filter_s'))
    params = {'controller': result.controller, 'rig_file': str(Path(rig.source).resolve())}
    params.update({name: float(f'{getattr(config, name):.6g}') for name in names})
    document = {'/**/controller': {'ros__parameters': params}}
    path = Path(out)
    path.write_text(f'# Tuned by gastro_control tune for {rig.source}\n'
                    f'# objective {result.objective_before:.4f} -> {result.objective_after:.4f}\n'
                    + yaml.safe_dump(document, sort_keys=False), encoding='utf-8')
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """``tune``: controller gains for an identified rig file, robust over its uncertainty."""
    parser = argparse.ArgumentParser(prog='tune', description=main.__doc__)
    parser.add_argument('--rig-file', required=True, help='identified rig file (from identify)')
    parser.add_argument('--controller', default='fh_sdre',
                        help=f'{" | ".join(TUNED_CONTROLLERS)} | all (default fh_sdre)')
    parser.add_argument('--out', required=True,
                        help='controller parameter file to write (with all: <stem>_<ctrl>.yaml)')
    parser.add_argument('--plants', type=int, default=6, help='ensemble size (default 6)')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--lambda', dest='lam', type=float, default=5e-4,
                        help='weight of the control norm (default 5e-4)')
    parser.add_argument('--ringing-limit-mm', type=float, default=0.02)
    parser.add_argument('--duration', type=float, default=50.0)
    parser.add_argument('--skip', type=float, default=10.0)
    args = parser.parse_args(argv)
    names = list(TUNED_CONTROLLERS) if args.controller == 'all' else [args.controller]
    try:
        if any(name not in TUNED_CONTROLLERS for name in names):
            raise TuneError(f'--controller: must be one of {", ".join(TUNED_CONTROLLERS)} or all')
        if args.plants < 1 or args.duration <= args.skip + 5.0:
            raise TuneError('--plants must be >= 1 and --duration exceed --skip by 5 s')
        rig = load_rig(args.rig_file)
        plants = sample_plants(rig, args.plants, seed=args.seed)
        poor = [ch.name for ch in rig.channels if ch.identified.quality == 'poor']
        if poor:
            print(f'note: identify marked {", ".join(poor)} poor: their plants are the best fit, '
                  'not a good one')
        loose = unidentified(rig)
        if loose:
            print(f'note: intervals capped at {UNIDENTIFIED_FRACTION:.0%} of the value (not '
                  f'identified): {", ".join(loose)}')
        out = Path(args.out)
        for name in names:
            result = tune_controller(rig, name, plants=plants, lam=args.lam,
                                     ringing_limit_mm=args.ringing_limit_mm,
                                     duration_s=args.duration, skip_s=args.skip)
            print(format_result(rig, result, args.lam))
            target = out if len(names) == 1 else out.with_name(f'{out.stem}_{name}{out.suffix}')
            print(f'wrote {write_parameter_file(result, rig, target)}')
    except (TuneError, RigDescriptionError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    print(f'RMSE in mm: {RMSE_DEFINITION}; norm: {CONTROL_NORM_DEFINITION}; {RINGING_DEFINITION}; '
          f'{args.plants} plants, {args.duration:g} s at 200 Hz, first {args.skip:g} s left out')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())


def bag_ringing_mm(path: str | Path, rig: Rig, *, skip_s: float = 10.0,
                   namespace: str = '/gastro') -> dict[str, float]:
    """Per segment, the ringing (see RINGING_DEFINITION) of a recorded run's displacements."""
    from gastro_control.identify import read_records

    records = read_records([path], rig, namespace=namespace)
    per_channel = []
    for channel in rig.channels:
        record = records[channel.name][0]
        start = int(round(skip_s / record.dt_s))
        highpass = signal.butter(4, RINGING_HZ, btype='highpass', fs=1.0 / record.dt_s,
                                 output='sos')
        filtered = signal.sosfiltfilt(highpass, record.measured_m[start:])
        per_channel.append(float(np.sqrt(np.mean(filtered ** 2))) * MM_PER_M)
    segments, _ = _segment_mean(rig, np.array(per_channel))
    return {name: float(value) for name, value in segments.items()}
