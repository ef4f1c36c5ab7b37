"""``identify``: fit each channel's model to a recorded excitation run (works without ROS).

    ros2 run gastro_control identify BAG... --out identified_rig.yaml [--plot fit.png]

Pure module (no rclpy): rosbags + numpy + scipy. Per channel, from the recorded commands
(``<ch>/pressure_cmd`` + ``<ch>/vacuum_cmd``, stamped with the measurement they answer) and
displacements (``<ch>/displacement``), it fits by nonlinear least squares
(``scipy.optimize.least_squares``) the model of :mod:`gastro_control.channel_model`: bellows
compliance K = A g / k and time constant T = c / k, the vacuum line's relative gain, the
pneumatic dead time and second-order lag, the rest offset, and the stiffening when the data
support it. Definitions printed with the results:

* **fit / held-out**: the last ``holdout_fraction`` (default 20 %) of each run is left out of the
  fit; the model is simulated over the whole run (so the held-out part starts from the right
  state) and scored there.
* **NRMSE** = RMSE(measured - predicted) / std(measured), over the held-out part.
* **Confidence intervals** (95 %): the larger of +-1.96 sigma from the sandwich covariance
  (J^T J)^-1 J^T Omega J (J^T J)^-1 with Omega the residuals' autocovariance (Newey-West,
  Bartlett weights, bandwidth = the lag where the residuals' autocorrelation falls below 0.05)
  and the 2.5 / 97.5 % points of a moving-block bootstrap of the linearised fit (400
  replicates, circular blocks of twice that bandwidth): the residuals of a filtered sensor, a
  dead time and a lag are not white, and the plain s^2 (J^T J)^-1 would be several times too
  narrow. Where the fit is weighted (a material slow disturbance), the stated interval is at least
  the one the fit's own residual spectrum gives (its disturbance fit, through the weighting: a
  force correlated over seconds outlasts the Newey-West window and the bootstrap's blocks); the
  optional terms are chosen on the first two. The dead time stays in the covariance at its bound 0
  (its column a central difference over one sample); a second pneumatic lag is kept only when its
  interval excludes 0, else the path is refitted as a dead time and one lag (the two would trade).
* **Sensor chain**: the low-pass the readings went through is modelled as the run recorded it
  (the recorder's run info ``sensor_chain``), else estimated from the noise at rest, else the
  sensors node's defaults named as an assumption; ``--sensor-filter-hz`` states it
  (:func:`choose_sensor_chain`). It is printed, and written in the rig file's header.
* **Measured figures** (:mod:`gastro_control.sensor_figures`): per channel the noise sd at rest
  and while excited, the quantization step and the tick jitter; written as the identified
  section's ``noise_sd_m`` (the rest figure), ``quantization_m``, ``tick_jitter_s``.
* **Optional terms** (stiffening; a viscoelastic branch): kept when the fit with them lowers the
  fit's sum of squares by more than 2 % against the linear model and each term's interval
  excludes 0; a term that fails is dropped (written as 0) and the rest refitted.
* **Poor channel**: held-out NRMSE above ``poor_nrmse`` (default 0.10), or K's or T's half-width
  above 25 % of its value. Poor channels are listed and marked ``quality: poor`` in the file.

Output: the input rig file with each channel's ``identified`` section (k_t, c_t against the
channel's effective area, see :data:`gastro_description.rig.IDENTIFIED_KEYS`) and Table 3's
``rispa.k_t_n_per_m`` / ``c_t_ns_per_m`` replaced by the channels' means, so the controllers
(per channel) and the simulator (its nominal) load it with ``rig_file:=``. Its
``limits.pressure_max_pa`` is derived from the identified stiffness (:func:`derive_pressure_limit`:
the rig loader's rule and margin, per channel); a softer rig lowers it, and ``identify`` prints
one line per channel saying why. It never refuses because the limit moved.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import yaml
from scipy import optimize, signal

from gastro_control.channel_model import (
    PARAMETER_NAMES,
    ChannelModelParameters,
    ModelGrid,
    SensorFilter,
    simulate_channel,
)
from gastro_control.disturbance import (
    DISTURBANCE_DEFINITION,
    DisturbanceError,
    DisturbanceFit,
    displacement_sd_m,
    displacement_spectrum,
    estimate_disturbance,
    sensor_power_gain,
    whitening_filter,
)
from gastro_control.sensor_figures import (
    NoiseFigure,
    estimate_sensor_filter,
    noise_sd,
    quantization_step,
    tick_jitter_s,
)
from gastro_description.bellows import BellowsStatics
from gastro_description.rig import IDENTIFIED_KEYS, Rig, RigDescriptionError, load_rig

__all__ = [
    'ChannelFit',
    'ChannelRecord',
    'IdentifyError',
    'Identification',
    'PressureLimit',
    'derive_pressure_limit',
    'fit_channel',
    'identify_records',
    'main',
    'read_records',
    'write_rig_file',
]

Z95 = 1.959963984540054
NRMSE_DEFINITION = 'NRMSE = RMSE(measured - predicted) / std(measured) on the held-out part'


class IdentifyError(ValueError):
    """Input that cannot be identified (no such bag, no commands, too short, ...)."""


@dataclass(frozen=True)
class ChannelRecord:
    """One channel of one run on a uniform grid: signed command (Pa) and measurement (m)."""

    channel: str
    dt_s: float
    command_pa: np.ndarray
    measured_m: np.ndarray
    source: str = '<memory>'
    #: the readings as published (not resampled), for the quantization step; None: measured_m
    readings_m: np.ndarray | None = None
    #: per command, the delay from the stamp of the measurement it answers to its receipt (s)
    command_delays_s: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.command_pa.shape != self.measured_m.shape or self.command_pa.ndim != 1:
            raise IdentifyError(f'{self.source}: {self.channel}: command and measurement must '
                                'be 1-D arrays of one length')

    @property
    def rest_samples(self) -> int:
        """Samples at rest at the start: before the first command (the plant has not moved)."""
        moving = np.flatnonzero(self.command_pa != 0.0)
        return int(moving[0]) if moving.size else int(self.command_pa.size)

    def rest_readings_m(self) -> np.ndarray:
        """The published readings of the rest at the start."""
        if self.readings_m is None:
            return self.measured_m[:self.rest_samples]
        return self.readings_m[:max(1, int(round(self.rest_samples * self.dt_s
                                                 / self.reading_period_s)))]

    @property
    def reading_period_s(self) -> float:
        if self.readings_m is None:
            return self.dt_s
        return self.dt_s * self.measured_m.size / max(self.readings_m.size, 1)


@dataclass(frozen=True)
class ChannelFit:
    """What the fit found for one channel."""

    channel: str
    params: ChannelModelParameters
    half_width: dict[str, float]        # 95 % half-widths, keys = PARAMETER_NAMES
    heldout_nrmse: float
    fit_nrmse: float
    stiffening_supported: bool
    poor: bool
    reasons: tuple[str, ...]
    samples: int
    predicted_m: tuple[np.ndarray, ...]  # per record, the whole run
    records: tuple[ChannelRecord, ...]
    fit_samples: tuple[int, ...]         # per record, where the held-out part starts
    #: what the run measured (see gastro_control.sensor_figures); NaN: not measured
    noise_rest: NoiseFigure = NoiseFigure(math.nan, math.nan, 0)
    noise_excited: NoiseFigure = NoiseFigure(math.nan, math.nan, 0)
    quantization_m: float = math.nan
    tick_jitter_s: float = math.nan
    #: the force disturbance of the residual, in displacement (metres per 1 N/m: the force over
    #: k_t; see disturbance_values); None: the residual was too short
    disturbance: DisturbanceFit | None = None

    def disturbance_values(self, area_m2: float) -> tuple[dict[str, float], dict[str, float]]:
        """The rig file's DISTURBANCE_KEYS and their 95 % half-widths (none: empty)."""
        if self.disturbance is None:
            return {}, {}
        values, widths = self.rig_values(area_m2)
        k, dk = values['k_t_n_per_m'], widths['k_t_n_per_m']
        fit = self.disturbance
        sd = fit.disturbance.sd_n * k
        relative = fit.sd_half_width_n / fit.disturbance.sd_n if fit.disturbance.sd_n > 0 else 0.0
        return ({'disturbance_force_sd_n': sd, 'disturbance_time_s': fit.disturbance.time_s},
                {'disturbance_force_sd_n': sd * math.hypot(relative, dk / k),
                 'disturbance_time_s': fit.time_half_width_s})

    def measured_values(self) -> tuple[dict[str, float], dict[str, float]]:
        """The rig file's MEASURED_KEYS that this run measured, and their half-widths."""
        noise = self.noise_rest if math.isfinite(self.noise_rest.sd_m) else self.noise_excited
        values = {'noise_sd_m': noise.sd_m, 'quantization_m': self.quantization_m,
                  'tick_jitter_s': self.tick_jitter_s}
        widths = {'noise_sd_m': noise.half_width_m}
        return ({k: v for k, v in values.items() if math.isfinite(v)},
                {k: v for k, v in widths.items() if math.isfinite(v) and k in values
                 and math.isfinite(values[k])})

    def rig_values(self, area_m2: float) -> tuple[dict[str, float], dict[str, float]]:
        """The rig file's ``identified`` values and their 95 % half-widths (delta method)."""
        p = self.params
        gain = p.gain_mm_per_kpa * 1e-6           # m/Pa
        k = area_m2 / gain
        c = p.time_constant_s * k
        w = self.half_width
        dk = area_m2 * w['gain_mm_per_kpa'] * 1e-6 / gain ** 2
        dc = math.hypot(c * dk / k, k * w['time_constant_s'])
        values = {'k_t_n_per_m': k, 'c_t_ns_per_m': c, 'stiffening': p.stiffening,
                  'vacuum_gain': p.vacuum_gain, 'dead_time_s': p.dead_time_s, 'lag_s': p.lag_s,
                  'lag_product_s2': p.lag_product_s2, 'offset_m': p.offset_mm * 1e-3,
                  'viscoelastic_ratio': p.viscoelastic_ratio,
                  'viscoelastic_time_constant_s': p.viscoelastic_time_constant_s}
        widths = {'k_t_n_per_m': dk, 'c_t_ns_per_m': dc, 'stiffening': w['stiffening'],
                  'vacuum_gain': w['vacuum_gain'], 'dead_time_s': w['dead_time_s'],
                  'lag_s': w['lag_s'], 'lag_product_s2': w['lag_product_s2'],
                  'offset_m': w['offset_mm'] * 1e-3,
                  'viscoelastic_ratio': w['viscoelastic_ratio'],
                  'viscoelastic_time_constant_s': w['viscoelastic_time_constant_s']}
        return values, widths


@dataclass(frozen=True)
class Identification:
    fits: tuple[ChannelFit, ...]
    holdout_fraction: float
    sensor_chain: SensorChain | None = None

    @property
    def poor_channels(self) -> tuple[str, ...]:
        return tuple(fit.channel for fit in self.fits if fit.poor)


# --------------------------------------------------------------------------- reading bags
def read_records(paths: Sequence[str | Path], rig: Rig, *,
                 namespace: str = '/gastro') -> dict[str, list[ChannelRecord]]:
    """Every channel's record from each bag (rosbag2 directory, MCAP or sqlite3)."""
    from rosbags.highlevel import AnyReader

    from gastro_ros.cdr import decode_fluid_pressure_ns, decode_range_ns

    records: dict[str, list[ChannelRecord]] = {name: [] for name in rig.channel_names}
    ns = namespace.rstrip('/')
    for path in paths:
        bag = Path(path)
        if not bag.exists():
            raise IdentifyError(f'{bag}: no such bag')
        streams: dict[str, list[tuple[int, float]]] = {}
        try:
            with AnyReader([bag]) as reader:
                wanted = [c for c in reader.connections if c.topic.startswith(f'{ns}/') and
                          c.topic.rsplit('/', 1)[-1] in ('displacement', 'pressure_cmd',
                                                         'vacuum_cmd')]
                for connection, log_ns, raw in reader.messages(connections=wanted):
                    decode = (decode_range_ns if connection.topic.endswith('/displacement')
                              else decode_fluid_pressure_ns)
                    streams.setdefault(connection.topic, []).append(
                        (*decode(bytes(raw)), log_ns))
        except IdentifyError:
            raise
        except Exception as exc:  # noqa: BLE001 rosbags raises many kinds
            detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise IdentifyError(f'{bag}: not a readable rosbag2 bag ({detail})') from None
        for name in rig.channel_names:
            topics = [f'{ns}/{name}/{kind}' for kind in ('displacement', 'pressure_cmd',
                                                         'vacuum_cmd')]
            missing = [topic for topic in topics if not streams.get(topic)]
            if missing:
                raise IdentifyError(f'{bag}: no messages on {", ".join(missing)}')
            records[name].append(_record(name, *(streams[t] for t in topics), source=str(bag)))
    return records


def _record(name: str, displacement: list, pressure: list, vacuum: list, *,
            source: str) -> ChannelRecord:
    y = np.array(sorted(displacement), dtype=float)
    stamps = y[:, 0] * 1e-9
    values = y[:, 1]
    command_stamps = []
    command_values = []
    delays = []
    for series in (pressure, vacuum):
        array = np.array(sorted(series), dtype=float)
        command_stamps.append(array[:, 0] * 1e-9)
        command_values.append(array[:, 1])
        # (stamp, value, log time): the recorder's receipt minus the measurement's stamp
        delays.append((array[:, 2] - array[:, 0]) * 1e-9)
    if stamps.size < 100:
        raise IdentifyError(f'{source}: {name}: only {stamps.size} measurements')
    dt = float(np.median(np.diff(stamps)))
    if not dt > 0.0:
        raise IdentifyError(f'{source}: {name}: measurement stamps do not advance')
    # Commands are stamped with the measurement they answer: the command of grid time t is the
    # latest one stamped at or before t (held, as a regulator holds its input).
    first = max(stamps[0], command_stamps[0][0], command_stamps[1][0])
    last = min(stamps[-1], command_stamps[0][-1], command_stamps[1][-1])
    grid = np.arange(first, last, dt)
    if grid.size < 100:
        raise IdentifyError(f'{source}: {name}: commands and measurements overlap for only '
                            f'{grid.size} samples')
    ok = np.isfinite(values)
    measured = np.interp(grid, stamps[ok], values[ok])
    command = np.zeros(grid.size)
    for times, series in zip(command_stamps, command_values):
        index = np.searchsorted(times, grid + 1e-9, side='right') - 1
        command += np.where(index >= 0, series[np.clip(index, 0, None)], 0.0)
    inside = ok & (stamps >= first) & (stamps < last)
    return ChannelRecord(name, dt, command, measured, source, readings_m=values[inside],
                         command_delays_s=delays[0])


def read_sensor_chain(paths: Sequence[str | Path]) -> tuple[SensorFilter, str] | None:
    """The sensor chain the recorded run(s) stored (the recorder's run info), or None.

    The recorder stores the sensors node's parameters in the run info's ``sensor_chain``
    section (``filter_cutoff_hz``, ``filter_order``, ``rate_hz``, ``source``); a run whose section
    is missing or says "not recorded" says nothing. Several runs must agree.
    """
    found: list[tuple[SensorFilter, str]] = []
    for path in paths:
        chain = _recorded_sensor_chain(Path(path))
        if chain is None:
            return None
        found.append(chain)
    filters = {chain[0] for chain in found}
    if len(filters) > 1:
        raise IdentifyError('the runs went through different sensor filters: ' + '; '.join(
            f'{p}: {c[1]}' for p, c in zip(paths, found)))
    return found[0] if found else None


def _recorded_sensor_chain(bag: Path) -> tuple[SensorFilter, str] | None:
    import json

    texts = []
    metadata = bag / 'metadata.yaml'
    if metadata.is_file():
        try:
            document = yaml.safe_load(metadata.read_text(encoding='utf-8')) or {}
        except (OSError, yaml.YAMLError):
            document = {}
        info = document.get('rosbag2_bagfile_information', {}) if isinstance(document,
                                                                             dict) else {}
        custom = info.get('custom_data') if isinstance(info, dict) else None
        if isinstance(custom, dict) and isinstance(custom.get('gastro.run_info'), str):
            texts.append(custom['gastro.run_info'])
    if not texts:
        # a bare storage file: the run info's messages (the last is the complete one)
        try:
            from rosbags.highlevel import AnyReader

            with AnyReader([bag]) as reader:
                wanted = [c for c in reader.connections if c.topic.endswith('/run_info')]
                for connection, _t, raw in reader.messages(connections=wanted):
                    texts.insert(0, reader.deserialize(raw, connection.msgtype).data)
        except Exception:  # noqa: BLE001 no run info is what this says, not an error
            texts = []
    for text in texts:
        try:
            data = json.loads(text)
        except json.JSONDecodeError:
            continue
        chain = data.get('sensor_chain') if isinstance(data, dict) else None
        if not isinstance(chain, dict) or 'filter_cutoff_hz' not in chain:
            continue
        try:
            cutoff = float(chain['filter_cutoff_hz'])
            order = int(chain.get('filter_order', 2))
        except (TypeError, ValueError):
            raise IdentifyError(f'{bag}: run info sensor_chain: filter_cutoff_hz / filter_order '
                                f'are not numbers ({chain!r})') from None
        rate = chain.get('rate_hz')
        where = chain.get('node', 'the sensors node')
        detail = (f'{cutoff:g} Hz order-{order} Butterworth' if cutoff > 0.0
                  else 'no low-pass') + (f', {float(rate):g} Hz' if rate is not None else '')
        return SensorFilter(cutoff, order), f'{detail} (recorded in the run: {where})'
    return None


# --------------------------------------------------------------------------- fitting
@dataclass(frozen=True)
class FitOptions:
    holdout_fraction: float = 0.2
    poor_nrmse: float = 0.10
    sensor: SensorFilter = SensorFilter()


_LOWER = np.array([1e-4, 0.02, 0.0, 1e-3, 1e-7, 0.2, -5.0, 0.0, 0.0, 0.3])
_UPPER = np.array([1e2, 50.0, 0.3, 1.0, 0.1, 5.0, 5.0, 5.0, 3.0, 60.0])
#: how close to a bound a parameter counts as held there (units of PARAMETER_NAMES)
_AT_BOUND = np.array([1e-6, 1e-4, 1e-4, 1e-4, 1e-7, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3])
#: the optional terms: index of the term's size in the vector, its start, what else it frees
_OPTIONAL = {'stiffening': (7, 0.3, ()), 'viscoelastic': (8, 0.2, (9,))}


def _initial_guess(records: Sequence[ChannelRecord], grid: ModelGrid) -> np.ndarray:
    """Compliance and time constant from a coarse scan of first-order responses."""
    best = (math.inf, 0.1, 1.0)
    for tau in (0.3, 0.7, 1.5, 3.0, 6.0):
        theta = ChannelModelParameters(1.0, tau, 0.02, 0.1, 0.0025, 1.0, 0.0, 0.0)
        unit = np.concatenate([simulate_channel(theta, r.command_pa, grid) - grid.neutral_m
                               for r in records])
        measured = np.concatenate([r.measured_m - grid.neutral_m for r in records])
        design = np.column_stack([unit, np.ones_like(unit)])
        coef, *_ = np.linalg.lstsq(design, measured, rcond=None)
        cost = float(np.sum((design @ coef - measured) ** 2))
        if cost < best[0] and coef[0] > 0:
            best = (cost, float(coef[0]), tau)
    offset = float(np.median(np.concatenate([r.measured_m[:20] for r in records]))
                   - grid.neutral_m) * 1e3
    return np.array([best[1], best[2], 0.02, 0.1, 0.0025, 1.0, offset, 0.0, 0.0, 5.0])


def _bandwidth(residuals: np.ndarray, cap: int) -> int:
    r = residuals - residuals.mean()
    n = r.size
    spectrum = np.fft.rfft(r, 2 * n)
    acov = np.fft.irfft(spectrum * np.conj(spectrum))[:n]
    rho = acov / acov[0]
    below = np.nonzero(np.abs(rho[1:]) < 0.05)[0]
    lag = int(below[0]) + 1 if below.size else cap
    return max(1, min(lag, cap))


#: the displacement sd of the first pass's disturbance over the record's, above which the fit
#: is weighted (a slow disturbance of that size moves the unweighted fit; the rig-like plant's
#: is ~25-45 %)
MATERIAL_DISTURBANCE = 0.05
#: a second lag with complex poles below this damping ratio is refitted as one lag
RESONANT_DAMPING = 0.8

#: replicates of the moving-block bootstrap (the 2.5 / 97.5 % points of 400 are within about
#: +-10 % of their limit)
BOOTSTRAP_REPLICATES = 400


def _block_bootstrap_half_widths(jac: np.ndarray, residuals: np.ndarray, block: int,
                                 seed: int = 0) -> np.ndarray:
    """95 % half-widths from a moving-block bootstrap of the linearised fit.

    Each replicate is the fit's one Gauss-Newton step from the estimate on residuals resampled
    in circular blocks of ``block`` samples: blocks keep what the dead time, the lags, the
    sensor's filter and the model's errors correlate over, so the spread is that of a fit to
    a record with this run's noise and timing.
    """
    n = residuals.size
    step = np.linalg.pinv(jac.T @ jac) @ jac.T                 # (p, n)
    rng = np.random.default_rng(seed)
    blocks = -(-n // block)
    index = (rng.integers(0, n, size=(BOOTSTRAP_REPLICATES, blocks))[:, :, None]
             + np.arange(block)[None, None, :]).reshape(BOOTSTRAP_REPLICATES, -1)[:, :n] % n
    centred = residuals - residuals.mean()
    deltas = np.stack([step @ centred[row] for row in index])  # (B, p)
    low, high = np.percentile(deltas, [2.5, 97.5], axis=0)
    return 0.5 * (high - low)


def _sandwich_half_widths(jac: np.ndarray, residuals: np.ndarray) -> np.ndarray:
    """The larger of the Newey-West sandwich's and a moving-block bootstrap's half-widths."""
    n, p = jac.shape
    bread = np.linalg.pinv(jac.T @ jac)
    scores = jac * residuals[:, None]
    bandwidth = _bandwidth(residuals, cap=max(10, n // 20))
    meat = scores.T @ scores
    for lag in range(1, bandwidth + 1):
        weight = 1.0 - lag / (bandwidth + 1.0)
        gamma = scores[lag:].T @ scores[:-lag]
        meat += weight * (gamma + gamma.T)
    cov = bread @ meat @ bread
    # A small-sample correction (n / (n - p)) like the plain estimate's.
    cov *= n / max(n - p, 1)
    sandwich = Z95 * np.sqrt(np.clip(np.diag(cov), 0.0, None))
    bootstrap = _block_bootstrap_half_widths(jac, residuals, block=min(2 * bandwidth, n // 10))
    return np.maximum(sandwich, bootstrap)


def _residual_psd(fit: DisturbanceFit, *, time_constant_s: float, sensor: SensorFilter,
                  whitening: tuple[np.ndarray, np.ndarray] | None, dt_s: float,
                  frequency_hz: np.ndarray) -> np.ndarray:
    """Two-sided PSD (mm^2/Hz) of the fit's residual as the disturbance fit describes it: the
    force through the bellows and the noise floor, both behind the sensor's low-pass, then
    through the fit's weighting filter (when the fit is weighted)."""
    psd = (displacement_spectrum(frequency_hz, fit.disturbance, k_n_per_m=1.0,
                                 time_constant_s=time_constant_s, sensor=sensor)
           + fit.noise_floor_m2_per_hz * sensor_power_gain(frequency_hz, sensor)) * 1e6
    if whitening is not None:
        _, response = signal.freqz(*whitening, worN=frequency_hz, fs=1.0 / dt_s)
        psd = psd * np.abs(response) ** 2
    return psd


def _spectral_half_widths(jac: np.ndarray, parts: Sequence[tuple[int, int, object]],
                          dt_s: float) -> np.ndarray:
    """95 % half-widths from the residual's modelled spectrum (a parametric sandwich).

    cov = (J^T J)^-1 J^T Sigma J (J^T J)^-1 with Sigma the residual's covariance as its
    spectrum S says: J^T Sigma J = integral of conj(J(f)) J(f)^T S(f) df over the two-sided
    band, J(f) each column's transform (zero-padded to twice its length). Where a slow
    disturbance is correlated over seconds, the Newey-West window and the bootstrap's blocks
    (a few seconds of a one-minute record) cut its long-run variance short: the static gain,
    which the low frequencies carry, then gets an interval too narrow. ``parts``: per record
    (first row, row after the last, its PSD function of frequency or None: left out).
    """
    p = jac.shape[1]
    meat = np.zeros((p, p))
    for start, stop, psd in parts:
        if psd is None:
            continue
        block = jac[start:stop]
        nfft = 2 * block.shape[0]
        transform = np.fft.rfft(block, n=nfft, axis=0)
        frequency = np.fft.rfftfreq(nfft, dt_s)
        weight = np.full(frequency.size, 2.0)
        weight[0] = 1.0
        weight[-1] = 1.0            # nfft is even: the last ordinate is Nyquist's
        scaled = transform * (weight * psd(frequency))[:, None]
        meat += np.real(np.conj(transform).T @ scaled) / (nfft * dt_s)
    bread = np.linalg.pinv(jac.T @ jac)
    cov = bread @ meat @ bread
    return Z95 * np.sqrt(np.clip(np.diag(cov), 0.0, None))


def fit_channel(records: Sequence[ChannelRecord], grid: ModelGrid, *,
                options: FitOptions = FitOptions()) -> ChannelFit:
    """Fit one channel over one or more runs (see the module docstring)."""
    name = records[0].channel
    splits = [int(round(r.command_pa.size * (1.0 - options.holdout_fraction))) for r in records]

    # per record, the filter that whitens its residual (set after the first pass; None: none)
    whitening: list[tuple[np.ndarray, np.ndarray] | None] = [None] * len(records)
    # whether the fit is weighted (a material slow disturbance: then the stated intervals are
    # at least the residual's modelled spectrum's; set after the first pass)
    weighted_fit = [False]

    def weighted(error: np.ndarray, index: int) -> np.ndarray:
        chosen = whitening[index]
        if chosen is None:
            return error
        b, a = chosen
        return signal.lfilter(b, a, error, zi=signal.lfilter_zi(b, a) * error[0])[0]

    def residual(theta: np.ndarray, free: np.ndarray, fixed: np.ndarray) -> np.ndarray:
        full = fixed.copy()
        full[free] = theta
        params = ChannelModelParameters.from_vector(full)
        parts = [weighted((simulate_channel(params, r.command_pa, grid)[:s]
                           - r.measured_m[:s]) * 1e3, i)
                 for i, (r, s) in enumerate(zip(records, splits))]
        return np.concatenate(parts)

    x0 = _initial_guess(records, grid)

    def residual_disturbance(params: ChannelModelParameters, record):
        """The slow disturbance in ``record``'s residual under ``params``
        (:mod:`gastro_control.disturbance`); None where the residual cannot tell one."""
        error = record.measured_m - simulate_channel(params, record.command_pa, grid)
        try:
            return estimate_disturbance(error, grid.dt_s, k_n_per_m=1.0,
                                        time_constant_s=params.time_constant_s,
                                        sensor=grid.sensor)
        except DisturbanceError:
            return None

    def solve(terms: tuple[str, ...], start: np.ndarray, *, second_lag: bool = True):
        free = np.array([True] * 7 + [False] * 3)
        if not second_lag:
            free[4] = False
            start = start.copy()
            start[4] = _LOWER[4]
        start = start.copy()
        for term in terms:
            index, initial, also = _OPTIONAL[term]
            free[index] = True
            free[list(also)] = True
            if start[index] == 0.0:
                start[index] = initial
        theta0 = np.clip(start[free], _LOWER[free] + 1e-9, _UPPER[free] - 1e-9)
        result = optimize.least_squares(
            residual, theta0, bounds=(_LOWER[free], _UPPER[free]), args=(free, start),
            x_scale='jac', method='trf', xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=300)
        full = start.copy()
        full[free] = result.x
        widths = np.zeros(full.size)
        # A parameter held at a bound is fixed there for the covariance (its column would make
        # J^T J singular and spill into the others' intervals); its half-width is written as 0.
        x_full = start.copy()
        x_full[free] = result.x
        at_bound = (x_full - _LOWER < _AT_BOUND) | (_UPPER - x_full < _AT_BOUND)
        # ... but not a dead time at 0: its column (the response to a little delay) is well
        # defined there, and a 0 +- 0 would claim the run proves there is none
        at_bound[2] = False
        # (A second lag shorter than a sample stays in: it trades against the dead time, and
        # fixing it would hand the dead time an interval that ignores the trade.)
        active = at_bound[free]
        inner = np.flatnonzero(free)[~active]
        jac = np.array(result.jac)
        # The dead time enters through a delay interpolated linearly between samples: the sum
        # of squares has a kink at every whole sample, and the solver's tiny-step difference
        # there sees one side only. Its column for the intervals is the central difference
        # over one sample, the resolution the record has.
        dead = int(np.flatnonzero(np.flatnonzero(free) == 2)[0])
        half = 0.5 * grid.dt_s
        plus, minus = result.x.copy(), result.x.copy()
        plus[dead] += half
        minus[dead] = max(minus[dead] - half, 0.0)
        jac[:, dead] = ((residual(plus, free, start) - residual(minus, free, start))
                        / (plus[dead] - minus[dead]))
        widths[inner] = _sandwich_half_widths(jac[:, ~active], result.fun)
        # the stated intervals: also at least the residual's modelled spectrum's (the terms'
        # choice above stays on the empirical ones: widened, the 95 % test dropped a
        # viscoelastic branch that the held-out part wanted, NRMSE 0.74 -> 0.98 on the
        # rig-like plant's ma1)
        stated = widths.copy()
        if weighted_fit[0]:
            # the spectrum of this fit's own residual (the first pass's carries what that
            # linear fit missed: on a plant without a random force its misfit read as one and
            # widened the stiffness's interval 27-fold)
            fitted = ChannelModelParameters.from_vector(full)
            parts = []
            bounds = np.concatenate([[0], np.cumsum(splits)])
            for i, record in enumerate(records):
                found = residual_disturbance(fitted, record)
                if found is None:
                    parts.append((int(bounds[i]), int(bounds[i + 1]), None))
                    continue
                parts.append((int(bounds[i]), int(bounds[i + 1]), lambda f, found=found, i=i: (
                    _residual_psd(found, time_constant_s=fitted.time_constant_s,
                                  sensor=grid.sensor, whitening=whitening[i], dt_s=grid.dt_s,
                                  frequency_hz=f))))
            stated[inner] = np.maximum(widths[inner], _spectral_half_widths(
                jac[:, ~active], parts, grid.dt_s))
        return full, widths, float(np.sum(result.fun ** 2)), stated

    # A first pass without weights, then the fit's residual says how much slow disturbance the
    # record carries (gastro_control.disturbance): every fit after it weights the residual
    # with the filter that whitens that disturbance and the noise (a prediction-error fit).
    # Unweighted, a rig's slow random force dominates the sum of squares and the fast timing
    # (dead time, lag) is fitted to it; weighted, each frequency counts by its signal over
    # its disturbance.
    first = solve((), x0)
    first_params = ChannelModelParameters.from_vector(first[0])
    for index, record in enumerate(records):
        found = residual_disturbance(first_params, record)
        if found is None:
            continue
        slow = displacement_sd_m(found.disturbance, k_n_per_m=1.0,
                                 time_constant_s=first_params.time_constant_s)
        if slow > MATERIAL_DISTURBANCE * np.std(record.measured_m):
            whitening[index] = whitening_filter(found, k_n_per_m=1.0,
                                                time_constant_s=first_params.time_constant_s,
                                                dt_s=grid.dt_s)
            weighted_fit[0] = True
        # (a slow residual below that leaves the unweighted fit's sum of squares to the
        # signal: weighting would only hand the fit to the high frequencies, where the
        # model's small structural errors live; the sensor's white noise does not count)
    linear = solve((), first[0])
    # An optional term is kept when its fit lowers the sum of squares by > 2 % against the
    # linear model and its interval excludes 0; the terms that fail are dropped and the rest
    # refitted once.
    terms = tuple(_OPTIONAL)
    chosen = linear
    for _ in range(2):
        if not terms:
            break
        trial = solve(terms, linear[0])
        kept = tuple(term for term in terms
                     if trial[0][_OPTIONAL[term][0]] - trial[1][_OPTIONAL[term][0]] > 0.0)
        if kept == terms and trial[2] < 0.98 * linear[2]:
            chosen = trial
            break
        if kept == terms:
            break
        terms = kept
    # The second lag is kept only when its interval excludes 0: a second lag the record
    # cannot tell from a little more dead time would leave both intervals as wide as the
    # trade between them. Without it the pneumatic path is a dead time and one lag, which a
    # step tells apart.
    # A second lag whose poles come out complex beyond its interval (lag_product - its
    # half-width > lag^2 / 4) is not the chain of first-order stages (regulator, tubing,
    # chamber) the path is: it is refitted the same way. (A slow random force left the
    # rig-like plant's fit a resonance near 2 Hz, damping ratio 0.5-0.7, that made the
    # paper's gains ring in tune's prediction and not on the plant.)
    # ... and clearly resonant: damping ratio below RESONANT_DAMPING (a near-critical pair, as
    # a regulator and a chamber of similar time constants give, stays)
    complex_poles = (chosen[0][4] - chosen[1][4] > 0.25 * chosen[0][3] ** 2
                     and chosen[0][3] < 2.0 * RESONANT_DAMPING * math.sqrt(chosen[0][4]))
    if not chosen[0][4] - chosen[1][4] > 0.0 or complex_poles:
        kept = tuple(term for term in _OPTIONAL if chosen[0][_OPTIONAL[term][0]] > 0.0)
        chosen = solve(kept, chosen[0], second_lag=False)
    full, _, _, widths = chosen
    supported = bool(full[7] > 0.0)
    params = ChannelModelParameters.from_vector(full)
    predicted = tuple(simulate_channel(params, r.command_pa, grid) for r in records)
    held_err = np.concatenate([(p[s:] - r.measured_m[s:]) for p, r, s in
                               zip(predicted, records, splits)])
    held_y = np.concatenate([r.measured_m[s:] for r, s in zip(records, splits)])
    fit_err = np.concatenate([(p[:s] - r.measured_m[:s]) for p, r, s in
                              zip(predicted, records, splits)])
    fit_y = np.concatenate([r.measured_m[:s] for r, s in zip(records, splits)])
    heldout = float(np.sqrt(np.mean(held_err ** 2)) / max(np.std(held_y), 1e-12))
    fit_nrmse = float(np.sqrt(np.mean(fit_err ** 2)) / max(np.std(fit_y), 1e-12))
    half_width = dict(zip(PARAMETER_NAMES, widths.tolist()))
    rest = [r.measured_m[:r.rest_samples] for r in records]
    longest = int(np.argmax([segment.size for segment in rest]))
    noise_rest = noise_sd(rest[longest], grid.dt_s)
    excited = np.concatenate([(r.measured_m - p)[r.rest_samples:s]
                              for p, r, s in zip(predicted, records, splits)])
    noise_excited = noise_sd(excited, grid.dt_s)
    quantization = quantization_step(records[longest].rest_readings_m())
    if not math.isfinite(quantization):
        # no two distinct readings at rest: the noise is below the step; the whole run shows it
        quantization = quantization_step(np.concatenate(
            [r.readings_m if r.readings_m is not None else r.measured_m for r in records]))
    # The force disturbance: the residual of the longest run, the fit's own bellows (k = 1 N/m
    # here: the force in metres of displacement; rig_values' k_t turns it into newtons)
    whole = int(np.argmax([r.measured_m.size for r in records]))
    try:
        disturbance = estimate_disturbance(
            records[whole].measured_m - predicted[whole], grid.dt_s, k_n_per_m=1.0,
            time_constant_s=params.time_constant_s, sensor=grid.sensor)
    except DisturbanceError:
        disturbance = None
    delays = [r.command_delays_s for r in records if r.command_delays_s is not None]
    jitter = tick_jitter_s(np.concatenate(delays)) if delays else math.nan
    reasons = []
    if not heldout <= options.poor_nrmse:
        reasons.append(f'held-out NRMSE {heldout:.3f} > {options.poor_nrmse:g}')
    for key in ('gain_mm_per_kpa', 'time_constant_s'):
        value = getattr(params, key)
        if half_width[key] > 0.25 * value:
            reasons.append(f'{key} +-{half_width[key]:.3g} is over 25 % of {value:.3g}')
    return ChannelFit(channel=name, params=params, half_width=half_width,
                      heldout_nrmse=heldout, fit_nrmse=fit_nrmse,
                      stiffening_supported=bool(supported), poor=bool(reasons),
                      reasons=tuple(reasons), samples=int(sum(splits)), predicted_m=predicted,
                      records=tuple(records), fit_samples=tuple(splits),
                      noise_rest=noise_rest, noise_excited=noise_excited,
                      quantization_m=quantization, tick_jitter_s=jitter,
                      disturbance=disturbance)


@dataclass(frozen=True)
class SensorChain:
    """The low-pass the fit models the readings through, and where that came from."""

    sensor: SensorFilter
    #: 'stated' (the command line), 'recorded' (the run's run info), 'estimated' (the noise
    #: at rest) or 'assumed' (none of those: the sensors node's defaults, named as such)
    basis: str
    detail: str

    def describe(self) -> str:
        return f'sensor chain ({self.basis}): {self.detail}'


#: what is assumed when neither the command line, nor the run, nor its noise says (the sensors
#: node's defaults); ``identify`` says so in its output and in the rig file
ASSUMED_SENSOR = SensorFilter(10.0, 2)


def _filter_name(sensor: SensorFilter) -> str:
    return (f'{sensor.cutoff_hz:g} Hz order-{sensor.order} Butterworth'
            if sensor.cutoff_hz > 0.0 else 'no low-pass')


def choose_sensor_chain(records: dict[str, list[ChannelRecord]], *,
                        stated: SensorFilter | None = None,
                        recorded: tuple[SensorFilter, str] | None = None) -> SensorChain:
    """The sensor chain: stated > recorded in the run > estimated from its noise > assumed."""
    if stated is not None:
        return SensorChain(stated, 'stated', f'{_filter_name(stated)} (--sensor-filter-hz)')
    if recorded is not None:
        return SensorChain(recorded[0], 'recorded', recorded[1])
    runs = [run for runs in records.values() for run in runs]
    dts = {round(run.dt_s, 6) for run in runs}
    if runs and len(dts) == 1:
        quantization = np.array([quantization_step(run.rest_readings_m()) for run in runs])
        step = float(np.nanmax(quantization)) if np.isfinite(quantization).any() else 0.0
        estimate = estimate_sensor_filter([run.measured_m[:run.rest_samples] for run in runs],
                                          runs[0].dt_s, quantization_m=step)
        if estimate is not None:
            return SensorChain(
                estimate.sensor, 'estimated',
                f'{_filter_name(estimate.sensor)} (estimated: the best match of the noise at '
                f'rest, autocorrelation mismatch {estimate.mismatch:.3f} against '
                f'{estimate.unfiltered_mismatch:.3f} unfiltered; the run does not record its '
                'sensor chain: state it with --sensor-filter-hz if known)')
    return SensorChain(ASSUMED_SENSOR, 'assumed',
                       f'{_filter_name(ASSUMED_SENSOR)} ASSUMED (the sensors node\'s defaults): '
                       'the run does not record its sensor chain and its rest shows no noise to '
                       'estimate it from; state it with --sensor-filter-hz')


def model_grid(rig: Rig, dt_s: float, sensor: SensorFilter = SensorFilter()) -> ModelGrid:
    return ModelGrid(dt_s=dt_s, neutral_m=rig.course.neutral_m,
                     span_m=rig.course.max_m - rig.course.neutral_m, sensor=sensor)


def identify_records(rig: Rig, records: dict[str, list[ChannelRecord]], *,
                     channels: Sequence[str] | None = None,
                     options: FitOptions = FitOptions(),
                     sensor_chain: SensorChain | None = None) -> Identification:
    """Fit every channel (or ``channels``) of the rig.

    ``sensor_chain``: the readings' low-pass (see :func:`choose_sensor_chain`); when given it
    replaces ``options.sensor``.
    """
    if sensor_chain is not None:
        options = replace(options, sensor=sensor_chain.sensor)
    fits = []
    for name in channels or rig.channel_names:
        runs = records[name]
        if not runs:
            raise IdentifyError(f'{name}: no record')
        dts = {round(run.dt_s, 6) for run in runs}
        if len(dts) != 1:
            raise IdentifyError(f'{name}: runs sampled at different rates {sorted(dts)}')
        fits.append(fit_channel(runs, model_grid(rig, runs[0].dt_s, options.sensor),
                                options=options))
    return Identification(tuple(fits), options.holdout_fraction, sensor_chain)


# --------------------------------------------------------------------------- output
@dataclass(frozen=True)
class PressureLimit:
    """The pressure limit the identified stiffness allows, and why (one line per channel)."""

    before_pa: float
    after_pa: float
    lines: tuple[str, ...]

    @property
    def changed(self) -> bool:
        return self.after_pa != self.before_pa


#: the derived limit is rounded down to this step, Pa (below the regulators' resolution matters
#: nothing; a round figure reads as what it is, a bound)
PRESSURE_LIMIT_STEP_PA = 100.0


def derive_pressure_limit(rig: Rig, identification: Identification) -> PressureLimit:
    """The largest ``limits.pressure_max_pa`` that keeps every identified bellows inside.

    The rig loader's rule (gastro_description.rig, ``_check_pressure_limit``), with today's
    ``limits.stiffness_margin``: a bellows that margin softer than its stiffness, held at the
    limit by a controller reading a stuck sensor, must stay below the displacement interlock.
    Here the stiffness is each channel's identified k_t (not only the channels' mean, which the
    loader checks): the softest channel sets the limit. The limit is never raised above the one
    the rig file gave: a stiffer rig does not widen what the lab chose.
    """
    limits = rig.limits
    statics = rig.bellows_statics()
    softer = 1.0 - limits.stiffness_margin
    interlock_d = limits.displacement_interlock_m - rig.course.neutral_m
    fits = {fit.channel: fit for fit in identification.fits}
    ks = []
    safe = {}
    for channel in rig.channels:
        fit = fits.get(channel.name)
        if fit is None:
            continue
        k = fit.rig_values(channel.effective_area_m2)[0]['k_t_n_per_m']
        ks.append(k)
        own = BellowsStatics(k, statics.stiffening, statics.area_slope, statics.min_m,
                             statics.neutral_m, statics.max_m)
        safe[channel.name] = (k, float(own.pressure_for_displacement_pa(
            interlock_d, channel.effective_area_m2, stiffness_scale=softer)))
    if ks:
        # what the loader will check of the file written: the channels' mean k_t, every area
        mean = BellowsStatics(float(np.mean(ks)), statics.stiffening, statics.area_slope,
                              statics.min_m, statics.neutral_m, statics.max_m)
        loader_safe = min(float(mean.pressure_for_displacement_pa(
            interlock_d, channel.effective_area_m2, stiffness_scale=softer))
            for channel in rig.channels)
    else:
        loader_safe = math.inf
    lowest = min([loader_safe] + [value for _, value in safe.values()])
    bound = math.floor(lowest / PRESSURE_LIMIT_STEP_PA) * PRESSURE_LIMIT_STEP_PA
    after = min(limits.pressure_max_pa, bound)
    interlock_mm = limits.displacement_interlock_m * 1e3
    lines = []
    for name, (k, value) in safe.items():
        lines.append(f'{name}: k_t {rig.rispa.k_t_n_per_m:.0f} -> {k:.0f} N/m identified; a '
                     f'bellows {limits.stiffness_margin:.0%} softer ({k * softer:.0f} N/m) '
                     f'reaches the {interlock_mm:.2f} mm interlock at {value / 1e3:.1f} kPa'
                     + ('  <- sets the limit' if after < limits.pressure_max_pa and
                        value == lowest else ''))
    if after < limits.pressure_max_pa:
        lines.append(f'limits.pressure_max_pa: {limits.pressure_max_pa:.0f} -> {after:.0f} Pa '
                     '(lowered so that no identified bellows, softer by the stiffness margin, '
                     'can be held past the interlock)')
    else:
        lines.append(f'limits.pressure_max_pa: {limits.pressure_max_pa:.0f} Pa unchanged (every '
                     f'identified bellows allows at least {lowest / 1e3:.1f} kPa; the limit is '
                     'never raised above the rig file\'s)')
    return PressureLimit(limits.pressure_max_pa, after, tuple(lines))


def write_rig_file(rig: Rig, identification: Identification, out: str | Path) -> Path:
    """The rig file at ``rig.source`` with the identified sections (see module docstring).

    ``limits.pressure_max_pa`` is written as :func:`derive_pressure_limit` derives it.
    """
    source = Path(rig.source)
    try:
        document = yaml.safe_load(source.read_text(encoding='utf-8'))
    except OSError as exc:
        raise IdentifyError(f'{source}: cannot read the rig file ({exc.strerror})') from None
    rig_map = _rig_mapping(document)
    ks, cs = [], []
    for fit in identification.fits:
        area = rig.channel(fit.channel).effective_area_m2
        values, widths = fit.rig_values(area)
        ks.append(values['k_t_n_per_m'])
        cs.append(values['c_t_ns_per_m'])
        section = {key: _clean(values[key]) for key in IDENTIFIED_KEYS}
        measured, measured_widths = fit.measured_values()
        section.update({key: _clean(value) for key, value in measured.items()})
        disturbance, disturbance_widths = fit.disturbance_values(area)
        section.update({key: _clean(value) for key, value in disturbance.items()})
        section['ci95'] = {key: _clean(widths[key]) for key in IDENTIFIED_KEYS}
        section['ci95'].update({key: _clean(value) for key, value in measured_widths.items()})
        section['ci95'].update({key: _clean(value) for key, value in disturbance_widths.items()})
        section['heldout_nrmse'] = _clean(fit.heldout_nrmse)
        section['quality'] = 'poor' if fit.poor else 'good'
        rig_map['channels'][fit.channel]['identified'] = section
    if ks:
        rig_map['rispa']['k_t_n_per_m'] = _clean(float(np.mean(ks)))
        rig_map['rispa']['c_t_ns_per_m'] = _clean(float(np.mean(cs)))
    limit = derive_pressure_limit(rig, identification)
    rig_map['limits']['pressure_max_pa'] = float(limit.after_pa)
    rig_map['name'] = f'{rig.name} (identified)'
    header = (f'# Identified by gastro_control identify from {source.name}: every channel\'s\n'
              '# `identified` section holds its fitted model and 95 % half-widths (ci95);\n'
              '# rispa.k_t_n_per_m / c_t_ns_per_m are the channels\' means. Load it with\n'
              '# rig_file:=<this file>.\n')
    if identification.sensor_chain is not None:
        header += f'# {identification.sensor_chain.describe()}\n'
    header += ''.join(f'# {line}\n' for line in limit.lines)
    path = Path(out)
    path.write_text(header + yaml.safe_dump(document, sort_keys=False, width=100),
                    encoding='utf-8')
    load_rig(path)  # what we wrote must load: fail here, not in a node
    return path


def _clean(value: float) -> float:
    return float(f'{value:.6g}')


def _rig_mapping(document: object) -> dict:
    if isinstance(document, dict):
        if isinstance(document.get('rig'), dict):
            return document['rig']
        for value in document.values():
            if isinstance(value, dict) and isinstance(value.get('ros__parameters'), dict) and \
                    isinstance(value['ros__parameters'].get('rig'), dict):
                return value['ros__parameters']['rig']
    raise IdentifyError('the rig file has no rig mapping')


def write_plot(identification: Identification, out: str | Path) -> Path:
    """Measured vs predicted per channel, the held-out part shaded."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fits = identification.fits
    figure, axes = plt.subplots(len(fits), 1, figsize=(11, 1.9 * len(fits) + 0.6), sharex=True,
                                squeeze=False)
    for axis, fit in zip(axes[:, 0], fits):
        record, predicted, split = fit.records[0], fit.predicted_m[0], fit.fit_samples[0]
        t = np.arange(record.measured_m.size) * record.dt_s
        axis.plot(t, record.measured_m * 1e3, lw=0.8, label='measured')
        axis.plot(t, predicted * 1e3, lw=0.8, label='predicted')
        axis.axvspan(t[split], t[-1], color='0.9', zorder=0)
        axis.set_ylabel(f'{fit.channel}\nmm')
        axis.set_title(f'{fit.channel}: held-out NRMSE {fit.heldout_nrmse:.3f}'
                       + (' (POOR)' if fit.poor else ''), fontsize=9, loc='left')
    axes[0, 0].legend(loc='upper right', fontsize=8)
    axes[-1, 0].set_xlabel('time in the run (s); shaded: held out of the fit')
    figure.tight_layout()
    path = Path(out)
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return path


def format_report(rig: Rig, identification: Identification) -> str:
    lines = [f'{"channel":<7} {"k_t N/m":>16} {"c_t N.s/m":>17} {"dead ms":>11} '
             f'{"lag ms":>11} {"lag2 ms^2":>12} {"vac gain":>11} {"stiffening":>13} '
             f'{"visco ratio / s":>22} {"NRMSE":>6}']
    for fit in identification.fits:
        values, widths = fit.rig_values(rig.channel(fit.channel).effective_area_m2)

        def pm(key: str, scale: float = 1.0, digits: int = 1) -> str:
            return f'{values[key] * scale:.{digits}f}+-{widths[key] * scale:.{digits}f}'
        stiff = pm('stiffening', 1.0, 2) if fit.stiffening_supported else 'not supported'
        visco = (f'{pm("viscoelastic_ratio", 1.0, 2)} / '
                 f'{pm("viscoelastic_time_constant_s", 1.0, 1)}'
                 if values['viscoelastic_ratio'] > 0.0 else 'not supported')
        lines.append(f'{fit.channel:<7} {pm("k_t_n_per_m"):>16} {pm("c_t_ns_per_m"):>17} '
                     f'{pm("dead_time_s", 1e3):>11} {pm("lag_s", 1e3):>11} '
                     f'{pm("lag_product_s2", 1e6, 0):>12} {pm("vacuum_gain", 1.0, 3):>11} '
                     f'{stiff:>13} {visco:>22} {fit.heldout_nrmse:>6.3f}'
                     + ('  POOR' if fit.poor else ''))
    lines.append(f'+- = 95 % interval (the largest of Newey-West, a block bootstrap and the '
                 f'residual\'s modelled spectrum); k_t, '
                 f'c_t against each channel\'s effective area; held out: last '
                 f'{identification.holdout_fraction:.0%} of each run; {NRMSE_DEFINITION}')
    lines.append(f'{"channel":<7} {"noise rest um":>15} {"noise excited um":>17} '
                 f'{"quantization um":>16} {"tick jitter ms":>15} {"disturbance N":>15} '
                 f'{"its time s":>13}')
    for fit in identification.fits:
        def um(figure: NoiseFigure) -> str:
            return (f'{figure.sd_m * 1e6:.2f}+-{figure.half_width_m * 1e6:.2f}'
                    if math.isfinite(figure.sd_m) else 'not measured')
        quantization = (f'{fit.quantization_m * 1e6:.2f}' if math.isfinite(fit.quantization_m)
                        else 'not measured')
        jitter = (f'{fit.tick_jitter_s * 1e3:.3f}' if math.isfinite(fit.tick_jitter_s)
                  else 'not measured')
        disturbance, widths = fit.disturbance_values(rig.channel(fit.channel).effective_area_m2)
        force = (f'{disturbance["disturbance_force_sd_n"]:.3f}+-'
                 f'{widths["disturbance_force_sd_n"]:.3f}' if disturbance else 'not measured')
        time_s = (f'{disturbance["disturbance_time_s"]:.2f}+-{widths["disturbance_time_s"]:.2f}'
                  if disturbance else 'not measured')
        lines.append(f'{fit.channel:<7} {um(fit.noise_rest):>15} {um(fit.noise_excited):>17} '
                     f'{quantization:>16} {jitter:>15} {force:>15} {time_s:>13}')
    lines.append('noise = 1.4826 x MAD of the residual above 1 Hz (rest: the readings before the '
                 'first command; excited: readings minus the model); quantization = spacing of '
                 'the distinct readings at rest (0: none seen); tick jitter = sd of the delay '
                 'from a measurement\'s stamp to the recorded command answering it; '
                 + DISTURBANCE_DEFINITION)
    if identification.sensor_chain is not None:
        lines.append(identification.sensor_chain.describe())
    poor = [f for f in identification.fits if f.poor]
    if poor:
        lines.append('poor fits: ' + '; '.join(f'{f.channel} ({", ".join(f.reasons)})'
                                                for f in poor))
    else:
        lines.append('poor fits: none')
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """``identify``: fit each channel's model to recorded excitation runs."""
    parser = argparse.ArgumentParser(prog='identify', description=main.__doc__)
    parser.add_argument('bags', nargs='+', metavar='BAG', help='recorded excitation run(s)')
    parser.add_argument('--out', required=True, help='identified rig file to write (YAML)')
    parser.add_argument('--rig-file', default=None, help='the rig file the run used')
    parser.add_argument('--plot', default=None, help='overlay plot (PNG) to write')
    parser.add_argument('--channels', default=None, help='comma-separated subset')
    parser.add_argument('--namespace', default='/gastro')
    parser.add_argument('--holdout', type=float, default=0.2,
                        help='fraction of each run held out of the fit (default 0.2)')
    parser.add_argument('--poor-nrmse', type=float, default=0.10)
    parser.add_argument('--sensor-filter-hz', type=float, default=None,
                        help="the sensors' low-pass cutoff the run went through (0 = none). "
                             'Default: what the run recorded; else estimated from the noise at '
                             'rest; else the sensors node defaults, named as an assumption')
    parser.add_argument('--sensor-filter-order', type=int, default=2)
    args = parser.parse_args(argv)
    if not 0.05 <= args.holdout <= 0.5:
        print('error: --holdout must be in 0.05..0.5', file=sys.stderr)
        return 2
    try:
        rig = load_rig(args.rig_file)
        channels = args.channels.split(',') if args.channels else None
        for name in channels or ():
            if name not in rig.channel_names:
                raise IdentifyError(f'--channels: no channel {name!r} in {rig.source}')
        records = read_records(args.bags, rig, namespace=args.namespace)
        if args.sensor_filter_hz is not None and not (
                args.sensor_filter_hz >= 0.0 and 1 <= args.sensor_filter_order <= 8):
            raise IdentifyError('--sensor-filter-hz must be >= 0, --sensor-filter-order 1..8')
        stated = (None if args.sensor_filter_hz is None
                  else SensorFilter(args.sensor_filter_hz, args.sensor_filter_order))
        chain = choose_sensor_chain(records, stated=stated,
                                    recorded=read_sensor_chain(args.bags))
        print(chain.describe())
        options = FitOptions(holdout_fraction=args.holdout, poor_nrmse=args.poor_nrmse)
        identification = identify_records(rig, records, channels=channels, options=options,
                                          sensor_chain=chain)
        out = write_rig_file(rig, identification, args.out)
    except (IdentifyError, RigDescriptionError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    print(format_report(rig, identification))
    print('\n'.join(derive_pressure_limit(rig, identification).lines))
    print(f'wrote {out}')
    if args.plot:
        print(f'wrote {write_plot(identification, args.plot)}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
