"""``tune``: controller gains for a rig file, chosen on an ensemble of its identified plants.

    ros2 run gastro_control tune --rig-file identified_rig.yaml --controller fh_sdre \
        --out tuned_fh_sdre.yaml

Pure module (no rclpy). The plant of each channel is the rig file's identified model
(:mod:`gastro_control.channel_model`: dead time, pneumatic lag, bellows compliance, time
constant and stiffening, the vacuum line's gain) with what the identifying run measured of its
sensor and timing (the ``identified`` sections' noise_sd_m, quantization_m, tick_jitter_s:
noise, rounding to the step, a late tick's extra delay) behind the sensors' low-pass (from
identify's header line in the rig file, or stated), and the force disturbance its residual
showed (disturbance_force_sd_n, disturbance_time_s: :mod:`gastro_control.disturbance`; a rig
file without them predicts without a disturbance, and ``tune`` says so). The ensemble is the
nominal plant plus ``--plants - 1`` plants drawn from the identified 95 % intervals (normal,
sigma = half-width / 1.96, one draw per channel and parameter, seeded). Every candidate gain set
runs the paper's sinusoid (the sequencer's ``paper`` preset, wave established) on every plant,
and each run is the real controller core, the node's
(:func:`gastro_control.controllers.make_controller`), ticking on :class:`IdentifiedPlants`, with
the actuation's interlock between them: no loop of tune's own. The before / after RMSE on the
nominal identified plant (the mean of ``--prediction-repeats`` runs) is the prediction ``tune``
prints: what the tuned gains should give on the rig (``src/gastro_sim/bench/tune_predict.py``
checks it against a plant identify identified).

Objective, minimised over a grid (then a finer grid around the best): the mean over the plants
of (mean segment RMSE in mm + ``lambda`` x mean segment control norm). Every candidate meets the
same noise, jitter and force draws on a plant (common random numbers), so candidates differ by
their gains, not their luck. Robustness constraint: a candidate counts only if on **every**
plant the loop stays stable and within the limits: its ringing (RMS of the bellows'
displacement above ``ringing_hz`` = 1 Hz, 4th-order Butterworth high-pass run forward and back,
max over channels; the loop's own: the same plant run without the noise, jitter and
disturbance) stays below ``--ringing-limit-mm``, no command saturates on more than 1 % of the
ticks, nothing reaches the interlock, and the error stays below 3 mm (these three with the
noise). **tune never recommends gains its own prediction says are worse than the starting
ones**: when the search's best predicts a higher mean RMSE or objective than the starting gains
on the identified plant (and the starting gains meet the constraint), it says so and keeps
them. Gains searched (``--points`` per gain, a coarse grid then a finer one): what
the law's class declares (``TUNABLE``, :class:`gastro_control.laws.Tunable`): any law of the
registry that declares some can be tuned (FH-SDRE and FL-LQR ``q_weight`` (Q = S = q I, R = I)
and the error-rate filter ``velocity_filter_s``; PD ``kp_n_per_mm`` and ``kd_ns_per_mm``; PID
those and ``ki_n_per_mm_s``); one that declares none is refused by name.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy import signal

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.disturbance import DisturbanceSource
from gastro_control.metrics import CONTROL_NORM_DEFINITION, RMSE_DEFINITION
from gastro_control.model import MM_PER_M
from gastro_control.registry import LAW_NAMES, check_law_name, law_class
from gastro_description.rig import (
    DISTURBANCE_KEYS,
    MEASURED_KEYS,
    IdentifiedModel,
    Rig,
    RigDescriptionError,
    load_rig,
)
from gastro_description.signals import ReferenceSample

__all__ = [
    'EnsemblePlants',
    'LoopFigures',
    'TuneError',
    'main',
    'reference_arrays',
    'judged_runs',
    'run_ensemble',
    'sample_plants',
    'tunable_laws',
    'tune_controller',
]

RINGING_HZ = 1.0
RINGING_DEFINITION = (f'ringing = RMS of the displacement above {RINGING_HZ:g} Hz (4th-order '
                      'Butterworth high-pass, forward and back) over the window, mm (tune: the '
                      "bellows' own in the loop without the sensor's noise, jitter and "
                      'disturbance; a bag: the measured one)')


class TuneError(ValueError):
    """A rig file without identified channels, or options that cannot be tuned."""


def tunable_laws() -> tuple[str, ...]:
    """The registry's laws that declare gains to tune (``TUNABLE``), in registry order."""
    return tuple(name for name in LAW_NAMES if getattr(law_class(name), 'TUNABLE', ()))


def _tunables(controller: str) -> tuple:
    """Law ``controller``'s :class:`~gastro_control.laws.Tunable` gains; TuneError naming it
    when it is not in the registry or declares none."""
    try:
        check_law_name(controller)
    except ValueError as exc:
        raise TuneError(str(exc)) from None
    tunables = tuple(getattr(law_class(controller), 'TUNABLE', ()))
    if not tunables:
        raise TuneError(f'controller {controller!r} declares no gains to tune (TUNABLE of '
                        f'{law_class(controller).__name__}); tunable: '
                        f'{", ".join(tunable_laws())}')
    return tunables


def _tuned_names(controller: str) -> list[str]:
    """The options tune sets for ``controller``: its tunable gains and what is tied to them."""
    names: list[str] = []
    for tunable in _tunables(controller):
        for name in (tunable.name, *tunable.tied):
            if name not in names:
                names.append(name)
    return names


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
    #: what the identifying run measured (0 where it did not: see sample_plants)
    noise_sd_m: np.ndarray
    quantization_m: np.ndarray
    tick_jitter_s: np.ndarray
    #: the force disturbance the identifying run's residual showed (sd 0 where the rig file
    #: gives none: the prediction then omits disturbances, see omitted_disturbances)
    disturbance_sd_n: np.ndarray
    disturbance_time_s: np.ndarray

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

    def measured(key: str) -> np.ndarray:
        # the same figure on every plant: what the run measured (its interval is narrow
        # beside the model's); not measured: 0 here, and tune names it (unmeasured)
        value = np.array([getattr(m, key) if m.measured(key) else 0.0 for m in models])
        return np.tile(value, (count, 1))

    k = draw('k_t_n_per_m', 1.0)
    c = draw('c_t_ns_per_m', 1.0)
    lag = draw('lag_s', 1e-3)
    return EnsemblePlants(gain_m_per_pa=area / k, time_constant_s=c / k,
                          dead_time_s=draw('dead_time_s', 0.0), lag_s=lag,
                          lag_product_s2=np.minimum(draw('lag_product_s2', 1e-7), lag ** 2),
                          vacuum_gain=draw('vacuum_gain', 0.05), offset_m=draw('offset_m', -1.0),
                          stiffening=draw('stiffening', 0.0),
                          viscoelastic_ratio=draw('viscoelastic_ratio', 0.0),
                          viscoelastic_time_constant_s=draw('viscoelastic_time_constant_s', 0.1),
                          noise_sd_m=measured('noise_sd_m'),
                          quantization_m=measured('quantization_m'),
                          tick_jitter_s=measured('tick_jitter_s'),
                          disturbance_sd_n=measured('disturbance_force_sd_n'),
                          disturbance_time_s=np.where(measured('disturbance_time_s') > 0.0,
                                                      measured('disturbance_time_s'), 1.0))


def omitted_disturbances(rig: Rig) -> list[str]:
    """The channels whose rig file section gives no disturbance (the prediction omits it)."""
    return [channel.name for channel, model in zip(rig.channels, _identified(rig))
            if not all(model.measured(key) for key in DISTURBANCE_KEYS)]


def unmeasured(rig: Rig) -> list[str]:
    """``channel.key`` of every measured figure (MEASURED_KEYS) the rig file does not give."""
    return [f'{channel.name}.{key}' for channel, model in zip(rig.channels, _identified(rig))
            for key in MEASURED_KEYS if not model.measured(key)]


def _sequencer(rig: Rig, *, preset: str = 'paper', wave: str = ''):
    from gastro_sequencer.sequencer import Sequencer
    from gastro_sequencer.settings import SequencerSettings, build_source

    sequencer = Sequencer(build_source(rig, SequencerSettings(preset=preset, wave=wave,
                                                              wave_established=True)))
    sequencer.start(0.0)
    return sequencer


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


class IdentifiedPlants:
    """The identified model of every (run, channel) with its sensor chain, stepped tick by tick.

    Per run (N) and channel (C): the command (Pa, signed) waits the dead time (linear between
    ticks) plus, when the run measured a tick jitter, a random extra delay of |normal| x that
    sd; then the second-order pneumatic lag and the bellows (exact ZOH of the linear parts,
    the stiffening explicit), offset, the sensors' low-pass, normal noise of the measured sd,
    rounding to the measured quantization step, and the float32 of ``sensor_msgs/Range``.
    When the rig file gives a channel's disturbance, its force (an Ornstein-Uhlenbeck process,
    :class:`gastro_control.disturbance.DisturbanceSource`, its own random stream) drives the
    bellows beside the pressure: force / k_t, k_t against the channel's effective area. The
    random draws are per plant: the ``repeats`` copies of a plant (one per candidate) meet the
    same noise, jitter and force.
    """

    def __init__(self, rig: Rig, plants: EnsemblePlants, repeats: int, *, dt_s: float,
                 sensor_filter_hz: float, sensor_filter_order: int, noise: bool,
                 seed: int = 0) -> None:
        def per_plant(values: np.ndarray) -> np.ndarray:
            return np.tile(values, (repeats, 1))

        self.rig = rig
        self.dt_s = dt_s
        neutral = rig.course.neutral_m
        span = rig.course.max_m - neutral
        self.neutral = neutral
        self.gain = per_plant(plants.gain_m_per_pa)
        shape = self.gain.shape
        big_t = per_plant(plants.time_constant_s)
        rho = per_plant(plants.viscoelastic_ratio)
        tau_ve = per_plant(plants.viscoelastic_time_constant_s)
        self.stiff = per_plant(plants.stiffening) / (3.0 * span ** 2)
        self.vac_gain = per_plant(plants.vacuum_gain)
        self.offset = per_plant(plants.offset_m)
        self.delay = per_plant(plants.dead_time_s) / dt_s
        zero = np.zeros(shape)
        self.noise_sd = per_plant(plants.noise_sd_m) if noise else zero
        self.quantization = per_plant(plants.quantization_m) if noise else zero
        self.jitter = per_plant(plants.tick_jitter_s) / dt_s if noise else zero
        self.max_delay = int(np.ceil((self.delay + 4.0 * self.jitter).max())) + 2
        self.ad = np.zeros(shape + (2, 2))
        self.bd = np.zeros(shape + (2,))
        self.am = np.zeros(shape + (2, 2))
        self.bm = np.zeros(shape + (2,))
        lag, product = per_plant(plants.lag_s), per_plant(plants.lag_product_s2)
        for index in np.ndindex(*shape):
            a_cont = np.array([[0.0, 1.0], [-1.0 / product[index],
                                            -lag[index] / product[index]]])
            b_cont = np.array([[0.0], [1.0 / product[index]]])
            a_disc, b_disc, *_ = signal.cont2discrete(
                (a_cont, b_cont, np.eye(2), np.zeros((2, 1))), dt_s, method='zoh')
            self.ad[index] = a_disc
            self.bd[index] = b_disc[:, 0]
            a_cont = np.array([[-(1.0 + rho[index]) / big_t[index], rho[index] / big_t[index]],
                               [1.0 / tau_ve[index], -1.0 / tau_ve[index]]])
            b_cont = np.array([[1.0 / big_t[index]], [0.0]])
            a_disc, b_disc, *_ = signal.cont2discrete(
                (a_cont, b_cont, np.eye(2), np.zeros((2, 1))), dt_s, method='zoh')
            self.am[index] = a_disc
            self.bm[index] = b_disc[:, 0]
        self.sos = (signal.butter(sensor_filter_order, sensor_filter_hz, btype='lowpass',
                                  fs=1.0 / dt_s, output='sos') if sensor_filter_hz > 0.0 else None)
        self.history = np.zeros((self.max_delay + 2,) + shape)   # newest first, Pa
        self.lag_state = np.zeros(shape + (2,))
        self.mech_state = np.zeros(shape + (2,))
        self.d = np.zeros(shape)
        y0 = neutral + self.offset
        self.filter_state = None
        if self.sos is not None:
            self.filter_state = (signal.sosfilt_zi(self.sos)[None, None, :, :]
                                 * y0[:, :, None, None])
        self.rng = np.random.default_rng(seed)
        #: the random draws are made per plant and shared by its repeats (common random
        #: numbers): every candidate gain set meets the same noise, jitter and force on a
        #: plant, so two candidates' figures differ by their gains, not by their luck
        self._repeats = repeats
        self._per_plant_shape = plants.gain_m_per_pa.shape
        area = np.array([channel.effective_area_m2 for channel in rig.channels])
        #: metres of displacement per newton of force (1 / k_t)
        self.compliance_m_per_n = self.gain / area
        sd = plants.disturbance_sd_n if noise else np.zeros(self._per_plant_shape)
        self.disturbance = (DisturbanceSource(sd, plants.disturbance_time_s,
                                              dt_s=dt_s, rng=np.random.default_rng([seed, 1]))
                            if np.any(sd > 0.0) else None)
        #: the bellows' true position (before the sensor chain)
        self.position_m = y0.copy()
        self.measured = self.publish(y0)

    def _normal(self) -> np.ndarray:
        """One standard normal per plant and channel, the same for each repeat (N, C)."""
        return np.tile(self.rng.standard_normal(self._per_plant_shape), (self._repeats, 1))

    def publish(self, position_m: np.ndarray) -> np.ndarray:
        """The reading of ``position_m`` through the sensor chain (advances its filter)."""
        x = position_m
        if self.sos is not None:
            for section in range(self.sos.shape[0]):
                b0, b1, b2, _a0, a1, a2 = self.sos[section]
                z = self.filter_state[:, :, section, :]
                out = b0 * x + z[..., 0]
                z0 = b1 * x - a1 * out + z[..., 1]
                z1 = b2 * x - a2 * out
                self.filter_state[:, :, section, 0] = z0
                self.filter_state[:, :, section, 1] = z1
                x = out
        x = x + self.noise_sd * self._normal()
        step = self.quantization
        x = np.where(step > 0.0, np.round(x / np.where(step > 0.0, step, 1.0)) * step, x)
        return x.astype(np.float32).astype(float)

    def step(self, pressure_pa: np.ndarray, vacuum_pa: np.ndarray) -> np.ndarray:
        """Apply one tick's commands, advance one tick; the next reading."""
        command = pressure_pa + self.vac_gain * vacuum_pa
        self.history = np.roll(self.history, 1, axis=0)
        self.history[0] = command
        delay = self.delay + np.abs(self._normal()) * self.jitter
        delay = np.minimum(delay, self.max_delay)
        whole = np.floor(delay).astype(int)
        frac = delay - whole
        delayed = ((1.0 - frac) * np.take_along_axis(self.history, whole[None], 0)[0]
                   + frac * np.take_along_axis(self.history, whole[None] + 1, 0)[0])
        # the lag first: the bellows is driven by the pressure's mean over the step
        # (gastro_control.channel_model.simulate_channel's rule)
        pressure_start = self.lag_state[..., 0]
        self.lag_state = (np.einsum('ncij,ncj->nci', self.ad, self.lag_state)
                          + self.bd * delayed[..., None])
        pressure_mean = 0.5 * (pressure_start + self.lag_state[..., 0])
        drive = self.gain * pressure_mean - self.stiff * np.maximum(self.d, 0.0) ** 3
        if self.disturbance is not None:
            drive = drive + self.compliance_m_per_n * np.tile(self.disturbance.step(),
                                                              (self._repeats, 1))
        self.mech_state = (np.einsum('ncij,ncj->nci', self.am, self.mech_state)
                           + self.bm * drive[..., None])
        self.d = self.mech_state[..., 0]
        self.position_m = self.neutral + self.offset + self.d
        measured = self.publish(self.position_m)
        if not np.all(np.isfinite(measured)):
            measured = np.nan_to_num(measured, nan=self.rig.limits.displacement_interlock_m)
        self.measured = measured
        return measured


def run_ensemble(rig: Rig, controller: str, configs: Sequence[ControllerConfig],
                 plants: EnsemblePlants, *, duration_s: float = 50.0, skip_s: float = 10.0,
                 dt_s: float = 0.005, sensor_filter_hz: float = 10.0, sensor_filter_order: int = 2,
                 noise: bool = True, seed: int = 0, keep_traces: bool = False) -> LoopFigures:
    """Every config on every plant; runs ordered config-major (index = config * P + plant).

    Each run is the real controller core (:func:`gastro_control.controllers.make_controller`,
    the node's) ticking on :class:`IdentifiedPlants` (``noise``: with the measured noise,
    quantization and tick jitter; without them, the model alone).
    """
    try:
        check_law_name(controller)
    except ValueError as exc:
        raise TuneError(str(exc)) from None
    steps = int(round(duration_s / dt_s))
    t = np.arange(steps) * dt_s
    sequencer = _sequencer(rig)
    n_cfg, n_plant = len(configs), plants.count
    shape = (n_cfg * n_plant, len(rig.channels))
    # One core per candidate, over the channels of all the plants side by side (as the
    # simulator's ensembles run one core over many rigs): the same arithmetic per channel.
    wide = dataclasses.replace(rig, channels=tuple(
        dataclasses.replace(channel, name=f'{channel.name}@{m}')
        for m in range(n_plant) for channel in rig.channels))
    cores = [make_controller(controller, wide, config) for config in configs]
    plant = IdentifiedPlants(rig, plants, n_cfg, dt_s=dt_s, sensor_filter_hz=sensor_filter_hz,
                             sensor_filter_order=sensor_filter_order, noise=noise, seed=seed)
    area = np.array([ch.effective_area_m2 for ch in rig.channels])
    limits = rig.limits
    window = t >= skip_s - 1e-9
    n_win = int(window.sum())
    sq_err = np.zeros(shape)
    sq_force = np.zeros(shape)
    saturated = np.zeros(shape)
    interlocked = np.zeros(shape, dtype=bool)
    max_error = np.zeros(shape)
    measured_trace = np.zeros((n_win,) + shape, dtype=np.float32)
    position_trace = np.zeros((n_win,) + shape, dtype=np.float32)
    pressure = np.zeros(shape)
    vacuum = np.zeros(shape)
    force = np.zeros(shape)
    row = 0
    measured = plant.measured
    for k in range(steps):
        tk = float(t[k])
        reference = sequencer.sample(tk)
        wide_reference = ReferenceSample(
            tk, np.tile(reference.position_m, n_plant), np.tile(reference.velocity_m_s, n_plant),
            np.tile(reference.acceleration_m_s2, n_plant))
        tick_dt = dt_s if k else 0.0
        for index, core in enumerate(cores):
            rows = slice(index * n_plant, (index + 1) * n_plant)
            out = core.update(tk, tick_dt, measured[rows].reshape(-1), wide_reference)
            force[rows] = out.force_n.reshape(n_plant, -1)
            pressure[rows] = out.pressure_cmd_pa.reshape(n_plant, -1)
            vacuum[rows] = out.vacuum_cmd_pa.reshape(n_plant, -1)
        demand = force / area
        is_saturated = (((demand > limits.pressure_max_pa) & (pressure > 0.0))
                        | ((demand < limits.vacuum_min_pa) & (vacuum < 0.0)))
        # -- actuation's interlock, then the plant
        cut = measured > limits.displacement_interlock_m
        applied_pressure = np.where(cut, 0.0, pressure)
        if window[k]:
            error = (measured - np.asarray(reference.position_m)) * MM_PER_M
            sq_err += error ** 2
            sq_force += ((pressure + vacuum) * area) ** 2
            saturated += is_saturated
            interlocked |= cut
            max_error = np.maximum(max_error, np.abs(error))
            measured_trace[row] = measured
            position_trace[row] = plant.position_m
            row += 1
        measured = plant.step(applied_pressure, vacuum)
    highpass = signal.butter(4, RINGING_HZ, btype='highpass', fs=1.0 / dt_s, output='sos')
    # ringing of the bellows itself: the sensor's noise is not the loop's ringing
    highpassed = signal.sosfiltfilt(highpass, position_trace.astype(float), axis=0)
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
    #: the prediction: per channel, the mean RMSE (mm) of ``before`` / ``after`` over
    #: ``prediction_repeats`` runs on plant 0 (the identified values), each with its own draw
    #: of noise, jitter and disturbance; and the runs' sd around it
    predicted_before_mm: np.ndarray | None = None
    predicted_after_mm: np.ndarray | None = None
    predicted_before_sd_mm: np.ndarray | None = None
    predicted_after_sd_mm: np.ndarray | None = None
    #: non-empty when the search's best was predicted worse than the starting gains, which
    #: are then kept (``after`` is ``before``): says why
    kept_start: str = ''


def _without_noise(plants: EnsemblePlants) -> EnsemblePlants:
    """The same plants without the measured noise, quantization, jitter and disturbance (what
    ``run_ensemble(..., noise=False)`` runs)."""
    zero = np.zeros_like(plants.noise_sd_m)
    return dataclasses.replace(plants, noise_sd_m=zero, quantization_m=zero, tick_jitter_s=zero,
                               disturbance_sd_n=zero)


def _joined(first: EnsemblePlants, second: EnsemblePlants) -> EnsemblePlants:
    return EnsemblePlants(*[np.concatenate([getattr(first, name), getattr(second, name)])
                            for name in first.__dataclass_fields__])


def _score(rig: Rig, figures: LoopFigures, n_cfg: int, n_plant: int, lam: float,
           ringing_limit_mm: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    _, mean_rmse = _segment_mean(rig, figures.rmse_mm)
    _, mean_norm = _segment_mean(rig, figures.control_norm)
    objective = (mean_rmse + lam * mean_norm).reshape(n_cfg, n_plant).mean(axis=1)
    limit = np.asarray(ringing_limit_mm, dtype=float)
    if limit.ndim == 2:
        limit = np.tile(limit, (n_cfg, 1))
    ok = (np.all(figures.ringing_mm < limit, axis=1)
          & (figures.saturated_fraction.max(axis=1) <= 0.01)
          & ~figures.interlocked.any(axis=1)
          & (figures.max_error_mm.max(axis=1) < 3.0)
          & np.isfinite(mean_rmse))
    feasible = ok.reshape(n_cfg, n_plant).all(axis=1)
    return objective, feasible


def _candidates(controller: str, base: ControllerConfig, centre: tuple[float, ...] | None,
                coarse: bool, points: int) -> list[ControllerConfig]:
    """The grid over the law's tunable gains: geometric, each gain's ``decades`` either side of
    ``centre`` (default: ``base``'s values) on the coarse pass, 0.4 decades on the fine one."""
    tunables = _tunables(controller)
    centre = centre or tuple(float(getattr(base, t.name)) for t in tunables)
    spans = [np.clip(np.geomspace(c * 10 ** -(t.decades if coarse else 0.4),
                                  c * 10 ** (t.decades if coarse else 0.4), points),
                     t.low, t.high)
             for t, c in zip(tunables, centre)]
    configs = []
    for values in itertools.product(*spans):
        changes = {}
        for tunable, value in zip(tunables, values):
            for name in (tunable.name, *tunable.tied):
                changes[name] = float(value)
        configs.append(base.with_changes(**changes))
    return configs


def judged_runs(rig: Rig, controller: str, configs: Sequence[ControllerConfig],
                plants: EnsemblePlants, **loop) -> LoopFigures:
    """:func:`run_ensemble`'s figures with the noise, but the ringing of the same plants
    without the noise, jitter and disturbance (run beside them in one ensemble).

    Ringing is the loop's own (RINGING_DEFINITION). Measured with the noise, the sensor's
    noise the law passes to the bellows and the force's motion above 1 Hz counted as ringing:
    under the identified rig-like plant's noise and force every gain set that tracked better
    than a soft one (q 10, rate filter 3 s) failed the limit, some of which rang at 0.6-0.9 of
    it without them. That cost is in the RMSE, which the objective weighs.
    """
    n_plant, channels = plants.count, len(rig.channels)
    figures = run_ensemble(rig, controller, configs, _joined(plants, _without_noise(plants)),
                           **loop)

    def part(values: np.ndarray, quiet: bool) -> np.ndarray:
        grouped = values.reshape(len(configs), 2, n_plant, channels)
        return grouped[:, int(quiet)].reshape(len(configs) * n_plant, channels)

    return LoopFigures(rmse_mm=part(figures.rmse_mm, False),
                       control_norm=part(figures.control_norm, False),
                       ringing_mm=part(figures.ringing_mm, True),
                       saturated_fraction=part(figures.saturated_fraction, False),
                       interlocked=part(figures.interlocked, False),
                       max_error_mm=part(figures.max_error_mm, False))


def tune_controller(rig: Rig, controller: str, *, plants: EnsemblePlants,
                    base: ControllerConfig = ControllerConfig(), lam: float = 5e-4,
                    ringing_limit_mm: float = 0.02, duration_s: float = 50.0,
                    skip_s: float = 10.0, points: int = 5, sensor_filter_hz: float = 10.0,
                    sensor_filter_order: int = 2, seed: int = 0,
                    prediction_repeats: int = 8) -> TuneResult:
    """Grid search (coarse, then fine around the best) under the robustness constraint.

    Every candidate runs the real controller core on the identified plants with their measured
    noise, quantization, tick jitter and disturbance (:func:`run_ensemble`), and once without
    them for its ringing. The prediction ``tune`` prints is the mean RMSE of ``before`` and
    ``after`` over ``prediction_repeats`` runs on plant 0 (the identified values), each with
    its own random draws (the same for both gain sets): a disturbance of a correlation time
    near 1 s moves one 40 s window's RMSE by several per cent. When that prediction says the
    search's best is worse than ``base`` (mean segment RMSE or objective not lower) and ``base``
    meets the constraint, ``base`` is kept and ``kept_start`` says why.
    """
    n_plant = plants.count
    loop = dict(duration_s=duration_s, skip_s=skip_s, sensor_filter_hz=sensor_filter_hz,
                sensor_filter_order=sensor_filter_order, seed=seed)

    before = judged_runs(rig, controller, [base], plants, **loop)
    objective_before, feasible_before = _score(rig, before, 1, n_plant, lam, ringing_limit_mm)
    best_config, best_value = None, math.inf
    total = feasible_total = 0
    centre = None
    tunables = _tunables(controller)
    for coarse in (True, False):
        configs = _candidates(controller, base, centre, coarse, points)
        figures = judged_runs(rig, controller, configs, plants, **loop)
        objective, feasible = _score(rig, figures, len(configs), n_plant, lam, ringing_limit_mm)
        total += len(configs)
        feasible_total += int(feasible.sum())
        for config, value, ok in zip(configs, objective, feasible):
            if ok and value < best_value:
                best_config, best_value = config, float(value)
        if best_config is None:
            break
        centre = tuple(float(getattr(best_config, t.name)) for t in tunables)
    if best_config is None:
        raise TuneError(f'{controller}: no candidate keeps every sampled plant stable and within '
                        'the limits (widen the grid or relax --ringing-limit-mm)')
    after = judged_runs(rig, controller, [best_config], plants, **loop)
    repeats = max(1, int(prediction_repeats))
    # The prediction: both gain sets on plant 0 (the identified values), the same draws for
    # both (common random numbers), fresh ones beside the search's. (The mean over the
    # ensemble's plants instead was measured too, on the rig-like plant: it over-predicted the
    # paper's gains on TA, 0.142 against 0.102 mm, where the intervals' widest plants ring.)
    predicted = run_ensemble(rig, controller, [base, best_config], plants.take([0] * repeats),
                             **{**loop, 'seed': seed + 1})
    prediction = predicted.rmse_mm
    predicted_objective, _ = _score(rig, predicted, 2, repeats, lam, np.inf)
    _, predicted_rmse = _segment_mean(rig, prediction.reshape(2, repeats, -1).mean(axis=1))
    kept = ''
    if best_config != base and feasible_before[0] and (
            predicted_rmse[1] >= predicted_rmse[0]
            or predicted_objective[1] >= predicted_objective[0]):
        # never recommend what the prediction itself says is worse than the start
        kept = (f'the starting gains are best: the prediction gives the search\'s best '
                f'({_gain_text(controller, best_config)}) mean RMSE {predicted_rmse[1]:.4f} mm '
                f'and objective {predicted_objective[1]:.4f} against the starting gains\' '
                f'{predicted_rmse[0]:.4f} mm and {predicted_objective[0]:.4f}: kept')
        best_config, best_value, after = base, float(objective_before[0]), before
        prediction = np.concatenate([prediction[:repeats], prediction[:repeats]])
    return TuneResult(controller, base, best_config, before, after, float(objective_before[0]),
                      best_value, bool(feasible_before[0]), total, feasible_total,
                      predicted_before_mm=prediction[:repeats].mean(axis=0),
                      predicted_after_mm=prediction[repeats:].mean(axis=0),
                      predicted_before_sd_mm=prediction[:repeats].std(axis=0),
                      predicted_after_sd_mm=prediction[repeats:].std(axis=0),
                      kept_start=kept)


def _gain_text(controller: str, config: ControllerConfig) -> str:
    return ', '.join(f'{name} {getattr(config, name):.4g}' for name in _tuned_names(controller))


def _sensor_filter(rig: Rig, cutoff_hz: float | None,
                   order: int | None) -> tuple[tuple[float, int], str]:
    """The sensor low-pass for the prediction: stated, else identify's header line, else 10 Hz."""
    import re

    if cutoff_hz is not None:
        return (cutoff_hz, order or 2), f'{cutoff_hz:g} Hz order {order or 2} (stated)'
    try:
        header = Path(rig.source).read_text(encoding='utf-8').split('\n', 40)[:40]
    except OSError:
        header = []
    for line in header:
        match = re.match(r'# sensor chain \((\w+)\): (no low-pass|([0-9.]+) Hz order-(\d+))',
                         line)
        if match:
            value = (0.0, 2) if match.group(2) == 'no low-pass' else (
                float(match.group(3)), int(match.group(4)))
            return value, f'{line[2:]} (from the rig file {Path(rig.source).name})'
    return (10.0, 2), ('10 Hz order 2 ASSUMED (the sensors node\'s defaults: the rig file does '
                       'not say; state it with --sensor-filter-hz)')


def format_result(rig: Rig, result: TuneResult, lam: float) -> str:
    lines = [f'{result.controller}: {result.feasible_candidates} of {result.candidates} '
             'candidates stable and within limits on every plant']
    names = [(name, name) for name in _tuned_names(result.controller)]
    header = f'{"":<7}' + ''.join(f' {label:>14}' for _, label in names) + \
        f' {"objective":>10}' + ''.join(
            f' {s.name.upper() + " RMSE":>9} {s.name.upper() + " norm":>9}'
            f' {s.name.upper() + " ring":>9}' for s in rig.segments)
    lines.append(header)
    for label, config, figures, value, predicted in (
            ('before', result.before, result.before_figures, result.objective_before,
             result.predicted_before_mm),
            ('after', result.after, result.after_figures, result.objective_after,
             result.predicted_after_mm)):
        rmse, _ = _segment_mean(rig, figures.rmse_mm[:1] if predicted is None
                                else predicted[None, :])
        norm, _ = _segment_mean(rig, figures.control_norm[:1])
        ring, _ = _segment_mean(rig, figures.ringing_mm[:1])
        lines.append(f'{label:<7}' + ''.join(f' {getattr(config, n):>14.4g}' for n, _ in names)
                     + f' {value:>10.4f}' + ''.join(
                         f' {rmse[s.name][0]:>9.3f} {norm[s.name][0]:>9.1f} {ring[s.name][0]:>9.4f}'
                         for s in rig.segments))
    if not result.feasible_before:
        lines.append('before: NOT stable and within limits on every sampled plant')
    if result.kept_start:
        lines.append(result.kept_start)
    lines.append('segment figures: RMSE the prediction (the mean of the prediction runs on the '
                 'nominal identified plant, with the measured noise, quantization, jitter and '
                 'disturbance where the rig file gives them, the real controller core in the '
                 'loop); norm and ring on the nominal identified plant (ring without the noise); '
                 f'objective = mean over the plants of (mean segment RMSE mm + {lam:g} x mean '
                 'segment control norm)')
    return '\n'.join(lines)


def write_parameter_file(result: TuneResult, rig: Rig, out: str | Path) -> Path:
    """A controller parameter file (ROS 2 form) with the tuned gains and the rig file."""
    config = result.after
    names = _tuned_names(result.controller)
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
                        help=f'{" | ".join(tunable_laws())} | all (default fh_sdre)')
    parser.add_argument('--out', required=True,
                        help='controller parameter file to write (with all: <stem>_<ctrl>.yaml)')
    parser.add_argument('--plants', type=int, default=4, help='ensemble size (default 4)')
    parser.add_argument('--points', type=int, default=5,
                        help='grid points per gain and stage (default 5)')
    parser.add_argument('--sensor-filter-hz', type=float, default=None,
                        help="the sensors' low-pass (0 = none); default: what identify wrote in "
                             "the rig file's header, else the sensors node's 10 Hz (named)")
    parser.add_argument('--sensor-filter-order', type=int, default=None)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--prediction-repeats', type=int, default=8,
                        help='runs the predicted RMSE is the mean of (default 8)')
    parser.add_argument('--lambda', dest='lam', type=float, default=5e-4,
                        help='weight of the control norm (default 5e-4)')
    parser.add_argument('--ringing-limit-mm', type=float, default=0.02)
    parser.add_argument('--duration', type=float, default=50.0)
    parser.add_argument('--skip', type=float, default=10.0)
    args = parser.parse_args(argv)
    names = list(tunable_laws()) if args.controller == 'all' else [args.controller]
    try:
        for name in names:
            _tunables(name)                  # refused by name before any run
        if args.plants < 1 or args.duration <= args.skip + 5.0:
            raise TuneError('--plants must be >= 1 and --duration exceed --skip by 5 s')
        rig = load_rig(args.rig_file)
        plants = sample_plants(rig, args.plants, seed=args.seed)
        poor = [ch.name for ch in rig.channels if ch.identified.quality == 'poor']
        if poor:
            print(f'note: identify marked {", ".join(poor)} poor: their plants are the best fit, '
                  'not a good one')
        no_disturbance = omitted_disturbances(rig)
        if no_disturbance:
            print('note: the prediction omits disturbances on '
                  f'{", ".join(no_disturbance)} (the rig file gives no disturbance_force_sd_n / '
                  'disturbance_time_s: run identify again to measure them); it counts the '
                  'identified model, noise and timing only')
        missing = unmeasured(rig)
        if missing:
            print('note: not measured, so left out of the prediction (run identify on a run '
                  f'with a rest at its start): {", ".join(missing)}')
        sensor, basis = _sensor_filter(rig, args.sensor_filter_hz, args.sensor_filter_order)
        print(f'sensor chain in the prediction: {basis}')
        loose = unidentified(rig)
        if loose:
            print(f'note: intervals capped at {UNIDENTIFIED_FRACTION:.0%} of the value (not '
                  f'identified): {", ".join(loose)}')
        out = Path(args.out)
        for name in names:
            result = tune_controller(rig, name, plants=plants, lam=args.lam,
                                     ringing_limit_mm=args.ringing_limit_mm,
                                     duration_s=args.duration, skip_s=args.skip,
                                     points=args.points, sensor_filter_hz=sensor[0],
                                     sensor_filter_order=sensor[1], seed=args.seed,
                                     prediction_repeats=args.prediction_repeats)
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
