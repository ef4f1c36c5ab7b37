"""Contact force per channel from the pressure path and the displacement (pure, no rclpy).

A pneumatic RiSPA needs no force sensor to feel contact: the pressure it was sent and the
displacement it reached, held against its identified model, leave the external force. Per
channel (the sensed RiSPA), the model of :mod:`gastro_control.channel_model` with an outward
external force ``F`` added:

    A (1 - a d+ / D) p  =  k (d + beta d+^3 / (3 D^2)) + k_ve (d - s) + c dd/dt + F
    p = 1 / (P s^2 + S s + 1)  u_eff(t - T_d)            u_eff = u (u >= 0), g_v u (u < 0)

so ``F`` is the pneumatic force less the bellows' own. Three things make that usable online:

* **The sensor's filter.** The displacement arrives through the sensors node's Butterworth
  low-pass ``H``; the pneumatic force is passed through the same ``H`` so that both sides carry
  the same lag (the nonlinear terms are small and taken on the filtered displacement).
* **Noise.** Every term of the balance passes two first-order low-pass stages
  (``bandwidth_hz``): the rate ``dd/dt`` is the backward difference under the first, the
  pressure and spring terms pass the first as well, and their difference the second. So the
  rate's noise falls as 1/f beyond the bandwidth, and every term carries the same lag: a rate
  term one stage behind the others reads the ring's own motion as force (``0.6 c |dd/dt|`` at
  1.5 Hz, where FH-SDRE chatters on the identified simulated rig: 0.2-0.7 N).
* **Honesty.** Every estimate comes with its standard deviation: the measured displacement
  noise through the estimator's own filters (their noise gain for white noise, an upper bound
  for the filtered readings the sensors node publishes), the identified model's 95 %
  intervals (k, c, the pneumatic timing) at the present operating point, and, for a channel
  without an identified model, the envelope's +-30 % on k and c. And the **force scale**:
  pressure and displacement alone fix ``A / k`` and ``A / c``, never ``A`` (``identify``
  writes ``k`` for the rig file's nominal area), so every force here is the true one times
  ``A_nominal / A_true``; the pneumatic force's relative error is the rig file's
  ``health.area_uncertainty`` (a 95 % bound, so 1.96 sigma), a term no identification
  narrows; only a force reference (a force sensor, a weight on the ring) would. Those
  intervals do not state the model's error along a wave (on the identified simulated rig a
  stiffness 12-18 % off there, while identify's k interval is 1 %): a channel without a
  free-motion calibration adds the rig file's ``health.model_force_uncertainty`` on its spring
  and damper forces (wide, honest); a calibrated one (:mod:`gastro_control.contact_calibration`)
  gets the calibration's corrections in its balance and states the residual sd the calibration
  measured, with the force scale on the contact force alone. ``in_contact`` is
  ``F > z sd`` with ``z`` = 5: one-sided Gaussian false-alarm probability 2.9e-7 per
  independent estimate; with the low-pass's correlation (about ``1 / (2 bandwidth)`` = 0.25 s)
  that is ~0.1 false contact per channel per day of running on a model inside its intervals.

The pneumatic lag ``1 / (P s^2 + S s + 1)`` is run as two first-order stages with the roots'
time constants (a complex pair, which a pneumatic line does not have, is taken as a double
root), integrated over each tick's real length, so a tick that comes late does not skew it.
The dead time holds the command issued at or before ``t - T_d`` (the regulators receive a held
command).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy import signal

from gastro_control.channel_model import SensorFilter
from gastro_description.rig import Rig

__all__ = [
    'CONTACT_Z',
    'FEATURES',
    'ContactForceEstimate',
    'ContactForceEstimator',
    'ContactForceModel',
    'contact_force_models',
]

#: ``in_contact`` when the estimate exceeds this many standard deviations (see the module doc)
CONTACT_Z = 5.0
#: samples per cutoff period below which the sensor filter model runs substeps per tick
FILTER_SAMPLES_PER_CUTOFF = 2.5
#: the envelope's spread on Table 3's k and c for a channel the rig file has not identified
_NOMINAL_SPREAD = 0.30
#: what a free-motion calibration fits (each through the balance's two low-pass stages): an
#: offset (N), the displacement d (m), the stiffening's d+^3 / D^2 (m), the rate (m/s), the
#: pressure force's rate (N/s: a timing of the pressure path off by the coefficient, s);
#: :attr:`ContactForceEstimator.features`. Not the pressure force itself: along a free wave it
#: moves with k d, so a share of it is not told from a stiffness there, and under contact it
#: would scale the contact force (the force scale no free run can fix)
FEATURES = ('offset', 'displacement', 'stiffening', 'rate', 'pressure_force_rate')


@dataclass(frozen=True)
class ContactForceModel:
    """One channel's force balance (the sensed RiSPA), SI, with its 1-sigma uncertainties."""

    stiffness_n_per_m: float
    damping_ns_per_m: float
    area_m2: float
    area_slope: float
    stiffening: float
    neutral_m: float
    span_m: float                       # max_m - neutral_m
    vacuum_gain: float = 1.0
    dead_time_s: float = 0.0
    lag_s: float = 0.0                  # S of 1 / (P s^2 + S s + 1)
    lag_product_s2: float = 0.0         # P
    viscoelastic_ratio: float = 0.0
    viscoelastic_time_constant_s: float = 5.0
    stiffness_sd_n_per_m: float = 0.0
    damping_sd_ns_per_m: float = 0.0
    lag_sd_s: float = 0.0               # the pneumatic timing's 1 sigma (lag and dead time)
    noise_sd_m: float = math.nan        # measured displacement noise (NaN: not measured)
    identified: bool = False
    area_sd_ratio: float = 0.0          # 1 sigma relative error of A p (the force scale)
    #: 1 sigma relative error of the spring and damper forces where no free-motion calibration
    #: measured the model's error (the rig file's health.model_force_uncertainty / 1.96)
    model_sd_ratio: float = 0.0
    #: the free-motion calibration (:mod:`gastro_control.contact_calibration`): corrections to
    #: the balance, fitted where the true force is 0, and the held-out sd they leave
    calibrated: bool = False
    offset_correction_n: float = 0.0
    stiffness_correction_n_per_m: float = 0.0
    stiffening_correction_n_per_m: float = 0.0  # on d+^3 / D^2
    damping_correction_ns_per_m: float = 0.0
    timing_correction_s: float = 0.0            # on the rate of H[A p]
    residual_sd_n: float = math.nan


def contact_force_models(rig: Rig, *, default_noise_sd_m: float = 1.0e-4,
                         calibration: object | None = None) -> tuple[ContactForceModel, ...]:
    """Each channel's model from the rig file: its identified section where it has one, with
    the 95 % half-widths as 1.96 sigma; else Table 3 with the envelope's +-30 %. A channel with
    no measured noise takes ``default_noise_sd_m`` (the envelope's top, 0.1 mm: wide, safe).
    ``calibration``: a :class:`gastro_control.contact_calibration.ContactCalibration` of this
    rig (a free-motion run): its channels get their corrections and measured residual sd."""
    models = []
    span = rig.course.max_m - rig.course.neutral_m
    for channel in rig.channels:
        common = dict(area_m2=channel.effective_area_m2, area_slope=rig.bellows.area_slope,
                      neutral_m=rig.course.neutral_m, span_m=span,
                      area_sd_ratio=rig.health.area_uncertainty / 1.96,
                      model_sd_ratio=rig.health.model_force_uncertainty / 1.96)
        if calibration is not None:
            common.update(calibration.model_fields(channel.name))
        found = channel.identified
        if found is None:
            k, c = rig.rispa.k_t_n_per_m, rig.rispa.c_t_ns_per_m
            models.append(ContactForceModel(
                stiffness_n_per_m=k, damping_ns_per_m=c, stiffening=rig.bellows.stiffening,
                stiffness_sd_n_per_m=_NOMINAL_SPREAD * k, damping_sd_ns_per_m=_NOMINAL_SPREAD * c,
                noise_sd_m=default_noise_sd_m, **common))
            continue
        noise = found.noise_sd_m if found.measured('noise_sd_m') else default_noise_sd_m
        timing = math.hypot(found.half_width('lag_s'), found.half_width('dead_time_s')) / 1.96
        models.append(ContactForceModel(
            stiffness_n_per_m=found.k_t_n_per_m, damping_ns_per_m=found.c_t_ns_per_m,
            stiffening=found.stiffening, vacuum_gain=found.vacuum_gain,
            dead_time_s=found.dead_time_s, lag_s=found.lag_s,
            lag_product_s2=found.lag_product_s2, viscoelastic_ratio=found.viscoelastic_ratio,
            viscoelastic_time_constant_s=found.viscoelastic_time_constant_s,
            stiffness_sd_n_per_m=found.half_width('k_t_n_per_m') / 1.96,
            damping_sd_ns_per_m=found.half_width('c_t_ns_per_m') / 1.96,
            lag_sd_s=timing, noise_sd_m=noise, identified=True, **common))
    return tuple(models)


@dataclass(frozen=True)
class ContactForceEstimate:
    """Per channel: the outward external force (N), its 1-sigma (N), and ``force > z sd``."""

    force_n: np.ndarray
    sd_n: np.ndarray
    in_contact: np.ndarray


def _stage_time_constants(lag_s: float, lag_product_s2: float) -> tuple[float, float]:
    """The two first-order time constants of 1 / (P s^2 + S s + 1) (0 = no stage)."""
    if lag_product_s2 <= 0.0:
        return max(lag_s, 0.0), 0.0
    discriminant = lag_s * lag_s - 4.0 * lag_product_s2
    if discriminant < 0.0:
        root = math.sqrt(lag_product_s2)
        return root, root
    wide = 0.5 * (lag_s + math.sqrt(discriminant))
    return wide, lag_product_s2 / wide


def _stage_gain(time_constant_s: np.ndarray, dt: float) -> np.ndarray:
    """How far a first-order stage moves toward its input in ``dt`` (1 for no stage)."""
    safe = np.maximum(time_constant_s, 1e-12)
    return np.where(time_constant_s > 0.0, -np.expm1(-dt / safe), 1.0)


class ContactForceEstimator:
    """The contact force of every channel, fed one tick at a time."""

    def __init__(self, models: tuple[ContactForceModel, ...], *, nominal_dt_s: float,
                 sensor: SensorFilter, bandwidth_hz: float = 2.0,
                 max_gap_s: float = 1.0, track_features: bool = False) -> None:
        if not models:
            raise ValueError('no channel to estimate')
        if not (nominal_dt_s > 0.0 and bandwidth_hz > 0.0):
            raise ValueError(f'nominal_dt_s and bandwidth_hz must be > 0, got {nominal_dt_s!r}, '
                             f'{bandwidth_hz!r}')
        self._models = models
        self._count = len(models)
        self._dt = float(nominal_dt_s)
        self._bandwidth_time_s = 1.0 / (2.0 * math.pi * bandwidth_hz)
        self._max_gap_s = float(max_gap_s)
        field = lambda name: np.array([getattr(m, name) for m in models], dtype=float)  # noqa: E731
        self._k = field('stiffness_n_per_m')
        self._c = field('damping_ns_per_m')
        self._area = field('area_m2')
        self._area_slope = field('area_slope')
        self._stiffening = field('stiffening')
        self._neutral = field('neutral_m')
        self._span = field('span_m')
        self._vacuum_gain = field('vacuum_gain')
        self._dead_time = field('dead_time_s')
        self._no_dead_time = bool((self._dead_time <= 0.0).all())
        self._gain_dt = math.nan
        self._gains = (np.ones(len(models)), np.ones(len(models)))
        self._ve_ratio = field('viscoelastic_ratio')
        self._ve_time = field('viscoelastic_time_constant_s')
        stages = [_stage_time_constants(m.lag_s, m.lag_product_s2) for m in models]
        self._stage1 = np.array([s[0] for s in stages])
        self._stage2 = np.array([s[1] for s in stages])
        self._k_sd = field('stiffness_sd_n_per_m')
        self._c_sd = field('damping_sd_ns_per_m')
        self._lag_sd = field('lag_sd_s')
        self._noise = field('noise_sd_m')
        self._area_sd = field('area_sd_ratio')
        # The sensor filters at its own rate, which can be far above a slow tick's: where the
        # tick cannot represent the cutoff (fewer than FILTER_SAMPLES_PER_CUTOFF samples per
        # cutoff period; at or past Nyquist there is no digital filter at all), the model
        # filter runs that many substeps per tick on the tick's value.
        self._filter_substeps = max(1, math.ceil(FILTER_SAMPLES_PER_CUTOFF * sensor.cutoff_hz
                                                 * self._dt))
        self._model_sd = field('model_sd_ratio')
        self._calibrated = np.array([m.calibrated for m in models], dtype=bool)
        self._residual_sd = np.where(self._calibrated, field('residual_sd_n'), 0.0)
        self._offset_fix = field('offset_correction_n')
        self._stiffness_fix = field('stiffness_correction_n_per_m')
        self._stiffening_fix = field('stiffening_correction_n_per_m')
        self._c_balance = self._c + field('damping_correction_ns_per_m')
        self._timing_fix = field('timing_correction_s')
        #: keep the calibration's features (:attr:`features`), each through the balance's
        #: two stages
        self._track = bool(track_features)
        if sensor.cutoff_hz > 0.0:
            self._sos = signal.butter(sensor.order, sensor.cutoff_hz,
                                      fs=self._filter_substeps / self._dt, output='sos')
        else:
            self._sos = None
        self._noise_gain_position, self._noise_gain_rate = self._noise_gains()
        self.reset()

    def reset(self) -> None:
        """Forget every channel's history (the next tick starts each one afresh)."""
        n = self._count
        self._history = [deque() for _ in range(n)]
        self._pressure1 = np.zeros(n)
        self._pressure2 = np.zeros(n)
        self._pressure_rate = np.zeros(n)
        self._viscoelastic = np.full(n, np.nan)
        self._last_y = np.full(n, np.nan)
        self._last_valid_t = np.full(n, -np.inf)
        self._rate = np.zeros(n)
        self._static = np.zeros(n)
        self._last_pneumatic = np.zeros(n)
        self._force = np.zeros(n)
        self._sos_state = (None if self._sos is None
                           else np.zeros((n, self._sos.shape[0], 2)))
        self._started = np.zeros(n, dtype=bool)
        self._feature1 = np.zeros((n, len(FEATURES)))
        self._feature2 = np.zeros((n, len(FEATURES)))
        #: with ``track_features``: each channel's features after the last tick (NaN: none)
        self.features = np.full((n, len(FEATURES)), np.nan)

    # --- the pieces ---------------------------------------------------------------------

    def _held_command(self, t: float) -> np.ndarray:
        held = np.zeros(self._count)
        for j, history in enumerate(self._history):
            cutoff = t - self._dead_time[j] + 1e-9
            # keep one entry at or before the cutoff: it is the command the regulator holds now
            while len(history) > 1 and history[1][0] <= cutoff:
                history.popleft()
            if history and history[0][0] <= cutoff:
                held[j] = history[0][1]
        return held

    def _sensor_filtered(self, value: np.ndarray) -> np.ndarray:
        if self._sos is None:
            return value
        # each biquad in transposed direct form II, every channel at once
        for _substep in range(self._filter_substeps):
            signal_in = value
            for section, (b0, b1, b2, _, a1, a2) in enumerate(self._sos):
                z1, z2 = self._sos_state[:, section, 0], self._sos_state[:, section, 1]
                out = b0 * signal_in + z1
                self._sos_state[:, section, 0] = b1 * signal_in - a1 * out + z2
                self._sos_state[:, section, 1] = b2 * signal_in - a2 * out
                signal_in = out
        return signal_in

    def _noise_gains(self) -> tuple[float, float]:
        """sd of the position term and of the rate term of the force per unit white sensor
        noise at the nominal step (the root sum of squares of each one's impulse response)."""
        keep = math.exp(-self._dt / self._bandwidth_time_s)
        steps = int(20 * self._bandwidth_time_s / self._dt) + 50
        impulse = np.zeros(steps)
        impulse[0] = 1.0
        low_pass = ([1.0 - keep], [1.0, -keep])
        position = signal.lfilter(*low_pass, signal.lfilter(*low_pass, impulse))
        # the rate is low-passed, and then again inside the force balance: two stages
        rate = signal.lfilter(*low_pass, signal.lfilter(
            *low_pass, np.diff(impulse, prepend=0.0) / self._dt))
        return float(np.sqrt(np.sum(position ** 2))), float(np.sqrt(np.sum(rate ** 2)))

    # --- one tick -------------------------------------------------------------------------

    def update(self, t: float, dt: float, command_pa: np.ndarray,
               displacement_m: np.ndarray) -> ContactForceEstimate:
        """Feed the command sent at ``t`` and the displacement measured for ``t`` (NaN:
        missing; a channel back within ``max_gap_s`` goes on over the gap, after a longer one
        it restarts); ``dt`` is the real time since the previous tick."""
        command = np.asarray(command_pa, dtype=float)
        y = np.asarray(displacement_m, dtype=float)
        if command.shape != (self._count,) or y.shape != (self._count,):
            raise ValueError(f'expected {self._count} commands and displacements, got '
                             f'{command.shape} and {y.shape}')
        if not (math.isfinite(t) and math.isfinite(dt) and dt >= 0.0):
            raise ValueError(f'time must be finite and dt >= 0, got t={t!r}, dt={dt!r}')
        effective = np.where(command >= 0.0, command, self._vacuum_gain * command)
        effective = np.where(np.isfinite(effective), effective, 0.0)
        if self._no_dead_time:
            held = effective              # the regulator holds the command issued now
        else:
            for j in range(self._count):
                self._history[j].append((t, effective[j]))
            held = self._held_command(t)
        # the pneumatic lag over this tick's real length: the first stage exact under the held
        # command, the second fed the first's new value (an error of order dt / tau)
        previous_pressure = self._pressure2.copy()
        if dt != self._gain_dt:           # most ticks share one length: reuse its gains
            self._gain_dt = dt
            self._gains = (_stage_gain(self._stage1, dt), _stage_gain(self._stage2, dt))
        self._pressure1 = self._pressure1 + self._gains[0] * (held - self._pressure1)
        self._pressure2 = self._pressure2 + self._gains[1] * (self._pressure1 - self._pressure2)
        if dt > 0.0:
            self._pressure_rate = (self._pressure2 - previous_pressure) / dt

        valid = np.isfinite(y)
        d = np.where(valid, y - self._neutral, 0.0)
        extension = np.maximum(d, 0.0)
        pneumatic = self._area * (1.0 - self._area_slope * extension / self._span) * self._pressure2
        pneumatic_seen = self._sensor_filtered(pneumatic)
        # a channel's own time since its last good sample: a short gap (a late sample, a
        # loaded machine) is integrated over; only a long one restarts the channel
        elapsed = np.where(self._started, t - self._last_valid_t, np.inf)
        resumes = valid & (elapsed <= self._max_gap_s)
        fresh = valid & ~resumes
        advancing = resumes & (elapsed > 0.0)
        step = np.where(advancing, elapsed, 0.0)
        self._viscoelastic = np.where(fresh, d, self._viscoelastic)
        ve_keep = np.exp(-step / self._ve_time)
        self._viscoelastic = np.where(valid, d + (self._viscoelastic - d) * ve_keep,
                                      self._viscoelastic)
        cubic = extension ** 3 / self._span ** 2
        spring = self._k * (d + self._stiffening * cubic / 3.0) \
            + self._ve_ratio * self._k * (d - self._viscoelastic) \
            + self._offset_fix + self._stiffness_fix * d + self._stiffening_fix * cubic
        keep = np.exp(-step / self._bandwidth_time_s)
        raw_rate = np.where(advancing, (y - self._last_y) / np.maximum(step, 1e-12), 0.0)
        self._rate = np.where(advancing, keep * self._rate + (1.0 - keep) * raw_rate,
                              np.where(fresh, 0.0, self._rate))
        # the static terms pass the first low-pass too, so that every term of the balance has
        # passed the same two stages (the rate's first stage is its own): a rate term one stage
        # behind the pressure and the spring reads the ring's motion as force
        pneumatic_rate = np.where(advancing, (pneumatic_seen - self._last_pneumatic)
                                  / np.maximum(step, 1e-12), 0.0)
        self._last_pneumatic = np.where(valid, pneumatic_seen, self._last_pneumatic)
        self._static = np.where(advancing, keep * self._static + (1.0 - keep) * (
            pneumatic_seen - spring - self._timing_fix * pneumatic_rate),
            np.where(fresh, 0.0, self._static))
        balance = self._static - self._c_balance * self._rate
        self._force = np.where(advancing, keep * self._force + (1.0 - keep) * balance,
                               np.where(fresh, 0.0, self._force))
        if self._track:
            raw = np.column_stack([np.ones(self._count), d, cubic, self._rate, pneumatic_rate])
            first = self._feature1 + (1.0 - keep)[:, None] * (raw - self._feature1)
            first[:, 3] = self._rate          # the rate has passed its first stage already
            go, restart = advancing[:, None], fresh[:, None]
            self._feature1 = np.where(go, first, np.where(restart, 0.0, self._feature1))
            self._feature2 = np.where(go, keep[:, None] * self._feature2 + (1.0 - keep)[:, None]
                                      * self._feature1,
                                      np.where(restart, 0.0, self._feature2))
        self._started = self._started | valid
        self._last_y = np.where(valid, y, self._last_y)
        self._last_valid_t = np.where(valid, t, self._last_valid_t)

        # the model's own error: measured by a free-motion calibration where there is one
        # (its held-out sd; the force scale then counts on the contact force alone: in free
        # motion identify's k carries the same area); else a share of the spring and damper
        # forces and the scale on the whole pressure force (wide: no run measured it)
        # (the identified intervals of k, c and the timing are inside what it measured)
        uncalibrated = ~self._calibrated
        sd = np.sqrt(
            (self._k * self._noise * self._noise_gain_position) ** 2
            + (self._c * self._noise * self._noise_gain_rate) ** 2
            + uncalibrated * ((self._k_sd * d) ** 2 + (self._c_sd * self._rate) ** 2
                              + (self._area * self._lag_sd * self._pressure_rate) ** 2)
            + self._residual_sd ** 2
            + (self._area_sd * np.where(uncalibrated, pneumatic_seen,
                                        np.maximum(self._force, 0.0))) ** 2
            + uncalibrated * self._model_sd ** 2 * ((self._k * d) ** 2
                                                    + (self._c * self._rate) ** 2))
        force = np.where(valid, self._force, np.nan)
        if self._track:
            self.features = np.where(valid[:, None], self._feature2, np.nan)
        return ContactForceEstimate(force_n=force, sd_n=np.where(valid, sd, np.nan),
                                    in_contact=valid & (self._force > CONTACT_Z * sd))
