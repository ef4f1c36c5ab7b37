"""Figures of a recorded run: tracking, effort, occlusion, wave period and speed, health.

Pure module (no rclpy); input is a :class:`~gastro_bags.bagdata.BagData`. Definitions:

* **Time alignment**: the reference is evaluated at each measurement's header stamp from the
  latest /reference message stamped at or before it, by the controller's own quintic Hermite
  interpolation between its preview points (positions, velocities, accelerations;
  ``gastro_control.reference``). A measurement
  outside every message's preview is left out and counted (``uncovered_samples``).
* **Window**: the run's, from the later of the first reference and the first measurement,
  plus the transient skipped on request, to the last measurement (the wave period and speed,
  which compare channels sample by sample, and the contact figures use it). Each channel's
  tracking figures (RMSE, effort, occlusion) cover its own window, from where its wave is
  established (:func:`gastro_control.metrics.channel_windows`: the later of the run's start and
  the channel's wave onset, plus the transient) to the last measurement; a channel whose wave
  never began (while another's did) has none, and NaN figures.
* **RMSE** and **control norm**: :mod:`gastro_control.metrics` (its definitions are printed).
  The control force u is /control/state's effort; without that topic it is
  (pressure_cmd + vacuum_cmd) x the channel's effective area, paired by stamp.
* A **segment's** figure is the mean of its channels' figures; the **mean** row of Table 4 is
  the mean of the three segments' figures (that is how the paper's Table 4 adds up).
* **Peak occlusion**: the largest ``(y - neutral) / R`` over the window, in %: the part of the
  segment's resting lumen radius R (half its average diameter) closed by the bellows.
* **Wave period**: the first peak of the autocorrelation of the displacement (resampled on a
  uniform grid; at least two periods in the window, correlation >= 0.5), median over the
  channels where the reference itself shows a period in the window. **Wave speed**: the
  cross-correlation lag between
  adjacent channels, searched in [0, period) since the wave travels PA -> TA (valid while the
  wave needs less than one period between adjacent channels, i.e. speed > spacing x frequency,
  1 mm/s for the paper's wave), accumulated into arrival times; the speed is the least-squares
  slope of channel position against arrival time. The same is done on the reference, so the
  measured figure is printed beside the commanded one.
* **Watchdog trips**: from /diagnostics, the growth of a status' ``watchdog_trips`` value over
  the run, or else the number of times a status enters the ``condition`` ``watchdog``
  (keys from :mod:`gastro_description.diagnostics`, never the message text).
* **Contact** (where the bag has ``<ch>/contact_force``): the force held from each sample to
  the next (a hold capped at the gap threshold below); **mean contact force** is its time
  average over the window, with the force clipped at 0; **time above the threshold** sums the
  holds above ``contact_threshold_n``; **RMSE outside contact** takes the measurements whose
  latest recorded force sample is at or below the contact level ``contact_level_n``
  (:data:`gastro_control.metrics.OUTSIDE_CONTACT_MAX_N`, 0.05 N by default), against the recorded
  (unshaped) reference: the project's one definition (the admittance bench in batch and graph
  uses it too; :mod:`gastro_control.metrics` says why the recorded force and why not the
  threshold). ``samples_outside`` counts them.
* **Stale time**: from /diagnostics, the time a status spends in the ``condition`` ``stale``
  (summed over statuses); beside it the **sensor gap time** measured on the displacement
  stamps themselves: the time by which gaps between samples exceed a threshold, the larger of
  the rig's ``measurement_max_age_s`` and twice the median sample interval (so a slow but
  regular stream is not a gap).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from gastro_bags.bagdata import BagData, DiagnosticRecord, ReferenceMessages, Series
from gastro_control.metrics import (
    OUTSIDE_CONTACT_MAX_N,
    channel_windows,
    control_norm,
    control_rms,
    rmse,
    segment_means,
    wave_onset_s,
)
from gastro_control.reference import quintic_hermite
from gastro_description.diagnostics import (
    CONDITION_KEY,
    LOCKSTEP_TIMEOUTS_KEY,
    WATCHDOG_TRIPS_KEY,
    Condition,
)
from gastro_description.rig import Rig

__all__ = [
    'OUTSIDE_CONTACT_MAX_N',
    'AnalysisError',
    'ChannelFigures',
    'ContactFigures',
    'DiagnosticFigures',
    'RunAnalysis',
    'RunFigures',
    'RunTraces',
    'WaveFigures',
    'analyze_run',
    'autocorrelation_period',
    'evaluate_reference',
    'forward_lag',
    'wave_speed',
]



class AnalysisError(ValueError):
    """The run cannot be analysed (window empty after the transient, no aligned samples)."""


@dataclass(frozen=True)
class ContactFigures:
    """One channel's contact over the window (see the module docstring)."""

    threshold_n: float
    samples: int
    mean_force_n: float
    peak_force_n: float
    time_above_s: float
    rmse_outside_contact_mm: float
    #: the recorded force at or below which a measurement counts as outside contact (N)
    contact_level_n: float = math.nan
    #: the measurements outside contact (those the RMSE outside contact takes)
    samples_outside: int = 0


@dataclass(frozen=True)
class ChannelFigures:
    """One channel's figures over the window (SI unless the name says mm / %)."""

    channel: str
    segment: str
    samples: int
    uncovered_samples: int
    rmse_mm: float
    control_norm: float
    control_rms_n: float
    control_samples: int
    control_rate_hz: float
    peak_displacement_mm: float
    peak_occlusion_pct: float
    period_s: float
    reference_period_s: float
    sensor_gap_s: float
    contact: ContactFigures | None = None
    #: the channel's window (its wave established, gastro_control.metrics.channel_windows);
    #: None: its wave never began in the run, and its figures are NaN
    window_s: tuple[float, float] | None = None
    #: when its reference left its hold (NaN: never)
    wave_onset_s: float = math.nan


@dataclass(frozen=True)
class WaveFigures:
    """Measured and commanded wave period (s), speed (m/s) and arrival times (s) per channel."""

    period_s: float
    reference_period_s: float
    speed_m_s: float
    reference_speed_m_s: float
    arrival_s: tuple[float, ...]
    reference_arrival_s: tuple[float, ...]


@dataclass(frozen=True)
class DiagnosticFigures:
    """Health figures from /diagnostics."""

    watchdog_trips: int
    watchdog_by_status: Mapping[str, int]
    stale_time_s: float
    stale_by_status: Mapping[str, float]
    lockstep_timeouts: int


@dataclass(frozen=True)
class RunFigures:
    """Everything the tables print about one run."""

    label: str
    path: str
    controller: str
    reference_shape: str
    food_volume_ml: float | None
    seed: int | None
    window_s: tuple[float, float]
    transient_s: float
    control_source: str
    channels: tuple[ChannelFigures, ...]
    segment_rmse_mm: Mapping[str, float]
    segment_control_norm: Mapping[str, float]
    segment_peak_occlusion_pct: Mapping[str, float]
    mean_rmse_mm: float
    mean_control_norm: float
    wave: WaveFigures
    diagnostics: DiagnosticFigures
    run_info: Mapping[str, object] = field(default_factory=dict)
    #: per segment with a contact force on every channel: the mean of its channels' contact
    #: figures (as the tracking figures add up; threshold, level and counts as the channels')
    segment_contact: Mapping[str, ContactFigures] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        return self.window_s[1] - self.window_s[0]


@dataclass(frozen=True)
class RunTraces:
    """Aligned series for the plots: per channel measured y and reference r at y's stamps."""

    stamps_s: Mapping[str, np.ndarray]
    measured_m: Mapping[str, np.ndarray]
    reference_m: Mapping[str, np.ndarray]
    effort_stamps_s: Mapping[str, np.ndarray]
    effort_n: Mapping[str, np.ndarray]
    #: per channel with ``<ch>/contact_force``: the recorded force's stamps (s) and values (N)
    #: over the window
    contact_stamps_s: Mapping[str, np.ndarray] = field(default_factory=dict)
    contact_force_n: Mapping[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True)
class RunAnalysis:
    figures: RunFigures
    traces: RunTraces


# --------------------------------------------------------------------------- reference
def evaluate_reference(reference: ReferenceMessages, stamps_s: np.ndarray,
                       column: int) -> np.ndarray:
    """Reference of channel ``column`` at ``stamps_s``, as the controller evaluates it.

    Each stamp takes the latest message at or before it and the quintic Hermite between the
    preview points around it (:func:`gastro_control.reference.quintic_hermite`, the
    controller's own interpolation: position, velocity and acceleration matched at both ends; a
    point without velocities or accelerations counts them as 0). NaN before the first message
    and beyond the last point of the message (where the controller's preview is exhausted and
    it holds: not the wave any more, so not judged).
    """
    t = np.asarray(stamps_s, dtype=float)
    result = np.full(t.shape, np.nan)
    if len(reference) == 0 or t.size == 0:
        return result
    message = np.searchsorted(reference.stamps_s, t, side='right') - 1
    valid = message >= 0
    if not np.any(valid):
        return result
    rows = message[valid]
    local = t[valid] - reference.stamps_s[rows]
    offsets = reference.offsets_s[rows]                      # (M, P), +inf padding
    points = offsets.shape[1]

    def column_of(values: np.ndarray | None) -> np.ndarray:
        if values is None:
            return np.zeros(offsets.shape)
        return np.nan_to_num(values[rows, :, column], nan=0.0)
    positions = reference.positions_m[rows, :, column]
    velocities = column_of(reference.velocities_m_s)
    accelerations = column_of(reference.accelerations_m_s2)
    segment = np.clip(np.sum(offsets <= local[:, None], axis=1) - 1, 0, points - 1)
    following = np.minimum(segment + 1, points - 1)
    index = np.arange(rows.size)
    o0, o1 = offsets[index, segment], offsets[index, following]
    at_point = local == o0
    inside = (following > segment) & np.isfinite(o1) & (local <= o1)
    o1 = np.where(inside, o1, o0 + 1.0)     # keeps the division finite where not used
    value, _, _ = quintic_hermite(
        local, o0, o1,
        (positions[index, segment], velocities[index, segment], accelerations[index, segment]),
        (positions[index, following], velocities[index, following],
         accelerations[index, following]))
    value = np.where(at_point, positions[index, segment], value)
    result[valid] = np.where(inside | at_point, value, np.nan)
    return result


# --------------------------------------------------------------------------- wave
def _uniform(stamps: np.ndarray, values: np.ndarray, t0: float, t1: float,
             rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    grid = np.arange(t0, t1, 1.0 / rate_hz)
    finite = np.isfinite(values)
    if finite.sum() < 2 or grid.size < 4:
        return grid, np.full(grid.shape, np.nan)
    return grid, np.interp(grid, stamps[finite], values[finite])


def autocorrelation_period(signal: np.ndarray, rate_hz: float, *,
                           min_correlation: float = 0.5, min_std: float = 1e-6) -> float:
    """Period (s) of a periodic signal, NaN when it shows none.

    The period is the first local maximum, after the first zero crossing, of the unbiased
    normalized autocorrelation, searched up to half the signal (so at least two periods must be
    in the window) and accepted only when that correlation reaches ``min_correlation`` (a noise
    floor or a wave that has not reached the channel yet does not). A signal whose standard
    deviation is below ``min_std`` (1 um for displacements in m) is flat: NaN.
    """
    x = np.asarray(signal, dtype=float)
    if x.size < 8 or not np.all(np.isfinite(x)):
        return math.nan
    x = x - x.mean()
    if float(np.std(x)) < min_std:
        return math.nan
    n = x.size
    spectrum = np.fft.rfft(x, 2 * n)
    ac = np.fft.irfft(spectrum * np.conj(spectrum))[:n]
    ac = ac / ac[0] * n / (n - np.arange(n))
    below = np.nonzero(ac < 0)[0]
    if below.size == 0:
        return math.nan
    start, stop = int(below[0]), n // 2
    for peak in range(max(start, 1), stop - 1):
        if ac[peak] >= ac[peak - 1] and ac[peak] >= ac[peak + 1] and ac[peak] > 0:
            if ac[peak] < min_correlation:
                return math.nan
            return _refine(ac, peak) / rate_hz
    return math.nan


def forward_lag(leading: np.ndarray, trailing: np.ndarray, rate_hz: float,
                max_lag_s: float) -> float:
    """Delay (s) in [0, max_lag_s) of ``trailing`` behind ``leading`` (cross-correlation)."""
    a = np.asarray(leading, dtype=float)
    b = np.asarray(trailing, dtype=float)
    if a.size < 8 or a.size != b.size or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        return math.nan
    a = a - a.mean()
    b = b - b.mean()
    n = a.size
    max_lag = min(int(math.ceil(max_lag_s * rate_hz)), n - 2)
    if max_lag < 2:
        return math.nan
    # cc[k] = sum_n a[n] b[n + k], unbiased (divided by the overlap) so long lags are not
    # penalised against short ones.
    cc = np.fft.irfft(np.conj(np.fft.rfft(a, 2 * n)) * np.fft.rfft(b, 2 * n))[:max_lag + 2]
    cc = cc / (n - np.arange(cc.size))
    peak = int(np.argmax(cc[:max_lag]))
    return _refine(cc, peak) / rate_hz


def _refine(values: np.ndarray, peak: int) -> float:
    """Sub-sample peak position by a parabola through the peak and its neighbours."""
    if 0 < peak < values.size - 1:
        left, centre, right = values[peak - 1], values[peak], values[peak + 1]
        denominator = left - 2 * centre + right
        if denominator < 0:
            return peak + 0.5 * (left - right) / denominator
    return float(peak)


def wave_speed(positions_m: Sequence[float], arrivals_s: Sequence[float]) -> float:
    """Least-squares slope of position against arrival time (m/s); NaN when undetermined."""
    x = np.asarray(arrivals_s, dtype=float)
    y = np.asarray(positions_m, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    if keep.sum() < 2 or np.ptp(x[keep]) <= 0:
        return math.nan
    return float(np.polyfit(x[keep], y[keep], 1)[0])


def _wave(grids: Sequence[np.ndarray], positions: Sequence[float], rate_hz: float,
          commanded: Sequence[bool] | None = None
          ) -> tuple[float, float, tuple[float, ...], list[float]]:
    """Period, speed, arrivals and per-channel periods; only channels where ``commanded``."""
    periods = [autocorrelation_period(signal, rate_hz)
               if commanded is None or commanded[index] else math.nan
               for index, signal in enumerate(grids)]
    finite = [p for p in periods if math.isfinite(p)]
    period = float(np.median(finite)) if finite else math.nan
    arrivals = [0.0 if grids and math.isfinite(periods[0]) else math.nan]
    for index in range(1, len(grids)):
        # only between two channels that both show the wave; the chain stops at the first
        # channel that does not (the wave has not reached it in the window)
        lag = math.nan
        if math.isfinite(period) and math.isfinite(periods[index]) and \
                math.isfinite(arrivals[-1]):
            lag = forward_lag(grids[index - 1], grids[index], rate_hz, period)
        arrivals.append(arrivals[-1] + lag)
    return period, wave_speed(positions, arrivals), tuple(arrivals), periods


# --------------------------------------------------------------------------- diagnostics
def _diagnostic_figures(records: Sequence[DiagnosticRecord], end_s: float
                        ) -> DiagnosticFigures:
    by_name: dict[str, list[DiagnosticRecord]] = {}
    for record in records:
        by_name.setdefault(record.name, []).append(record)
    watchdog: dict[str, int] = {}
    stale: dict[str, float] = {}
    timeouts = 0
    for name, history in by_name.items():
        counters = [_as_int(r.values.get(WATCHDOG_TRIPS_KEY)) for r in history]
        counters = [c for c in counters if c is not None]
        if counters:
            trips = max(counters) - counters[0]
            if trips:
                watchdog[name] = trips
        else:
            entered, previous = 0, False
            for record in history:
                now = record.values.get(CONDITION_KEY) == Condition.WATCHDOG
                entered += int(now and not previous)
                previous = now
            if entered:
                watchdog[name] = entered
        since: float | None = None
        total = 0.0
        for record in history:
            is_stale = record.values.get(CONDITION_KEY) == Condition.STALE
            if is_stale and since is None:
                since = record.stamp_s
            elif not is_stale and since is not None:
                total += record.stamp_s - since
                since = None
        if since is not None:
            total += max(0.0, end_s - since)
        if total > 0:
            stale[name] = total
        for key in (LOCKSTEP_TIMEOUTS_KEY, 'timeouts'):
            values = [_as_int(r.values.get(key)) for r in history]
            values = [v for v in values if v is not None]
            if values:
                timeouts = max(timeouts, max(values))
    return DiagnosticFigures(sum(watchdog.values()), watchdog, float(sum(stale.values())),
                             stale, timeouts)


def _as_int(text: str | None) -> int | None:
    if text is None:
        return None
    try:
        return int(float(text))
    except ValueError:
        return None


def _diagnostic_value(records: Sequence[DiagnosticRecord], key: str) -> str | None:
    for record in reversed(records):
        if key in record.values and record.values[key] not in ('', 'None'):
            return record.values[key]
    return None


# --------------------------------------------------------------------------- run
def _command_force(commands: Series, vacuum: Series, area_m2: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    stamps = np.union1d(commands.stamps_s, vacuum.stamps_s)
    force = np.zeros(stamps.shape)
    for series in (commands, vacuum):
        if len(series):
            index = np.searchsorted(stamps, series.stamps_s)
            force[index] += series.values * area_m2
    return stamps, force


def analyze_run(data: BagData, rig: Rig, *, transient_s: float = 0.0,
                resample_hz: float = 20.0, label: str | None = None,
                contact_threshold_n: float = 0.5,
                contact_level_n: float = OUTSIDE_CONTACT_MAX_N) -> RunAnalysis:
    """All figures of one run (see the module docstring for every definition)."""
    if not 0.0 <= contact_level_n <= contact_threshold_n:
        raise AnalysisError(f'contact level {contact_level_n!r} N: must lie in 0 .. the '
                            f'threshold ({contact_threshold_n!r} N)')
    present, start_s, t0, t1 = _analysis_window(data, rig.channel_names, transient_s)
    onsets = {name: _wave_onset(data, name, start_s, t1) for name in present}
    windows = channel_windows(onsets, start_s=start_s, end_s=t1, transient_s=transient_s)
    state = data.state
    use_state = state is not None and len(state) > 0 and all(name in state.names
                                                             for name in present)
    channel_figures: list[ChannelFigures] = []
    traces: dict[str, dict[str, np.ndarray]] = {k: {} for k in ('t', 'y', 'r', 'ut', 'u')}
    measured_grids, reference_grids, positions = [], [], []
    for name in present:
        figures, grids, trace = _analyze_channel(data, rig, name, t0, t1, resample_hz,
                                                 use_state=use_state,
                                                 contact_threshold_n=contact_threshold_n,
                                                 contact_level_n=contact_level_n,
                                                 onset_s=onsets[name], window=windows[name])
        channel_figures.append(figures)
        measured_grids.append(grids[0])
        reference_grids.append(grids[1])
        positions.append(rig.channel(name).position_m)
        for key, values in zip(('t', 'y', 'r', 'ut', 'u'), trace):
            traces[key][name] = values
    # the measured wave is looked for only where the reference shows one in the window, so
    # that a controller's chatter on a channel the wave has not reached is not a "wave period"
    ref_period, ref_speed, ref_arrivals, ref_periods = _wave(reference_grids, positions,
                                                             resample_hz)
    period, speed, arrivals, periods = _wave(measured_grids, positions, resample_hz,
                                             [math.isfinite(p) for p in ref_periods])
    channel_figures = [replace(figures, period_s=measured, reference_period_s=commanded)
                       for figures, measured, commanded in zip(channel_figures, periods,
                                                               ref_periods)]
    segments = {channel.name: channel.segment for channel in rig.channels}
    seg_rmse = segment_means({c.channel: c.rmse_mm for c in channel_figures}, segments)
    seg_norm = segment_means({c.channel: c.control_norm for c in channel_figures}, segments)
    seg_occl = segment_means({c.channel: c.peak_occlusion_pct for c in channel_figures},
                             segments)
    info = data.run_info
    figures = RunFigures(
        label=label or info.controller or data.path.rstrip('/').split('/')[-1],
        path=data.path, controller=info.controller or 'unknown',
        reference_shape=info.reference or info.get('reference_shape') or info.preset,
        food_volume_ml=_food_volume_ml(data), seed=_seed(data), window_s=(t0, t1),
        transient_s=transient_s,
        control_source='control/state effort' if use_state
        else 'pressure_cmd + vacuum_cmd x effective area',
        channels=tuple(channel_figures), segment_rmse_mm=seg_rmse,
        segment_control_norm=seg_norm, segment_peak_occlusion_pct=seg_occl,
        mean_rmse_mm=float(np.mean(list(seg_rmse.values()))),
        mean_control_norm=float(np.mean(list(seg_norm.values()))),
        wave=WaveFigures(period, ref_period, speed, ref_speed, arrivals, ref_arrivals),
        diagnostics=_diagnostic_figures(data.diagnostics, t1),
        run_info={'controller': info.controller, 'preset': info.preset,
                  'reference': info.reference, 'seed': info.seed,
                  'git_revision': info.git_revision, 'started_at': info.started_at,
                  'parameters': dict(info.parameters), 'extra': dict(info.extra)},
        segment_contact=_segment_contact(channel_figures, rig))
    contact_t, contact_f = {}, {}
    for name in present:
        force = data.contact_force.get(name)
        if force is not None:
            inside = (force.stamps_s >= t0) & (force.stamps_s <= t1)
            contact_t[name], contact_f[name] = force.stamps_s[inside], force.values[inside]
    return RunAnalysis(figures, RunTraces(traces['t'], traces['y'], traces['r'],
                                          traces['ut'], traces['u'], contact_t, contact_f))


def _segment_contact(channels: Sequence[ChannelFigures], rig: Rig
                     ) -> dict[str, ContactFigures]:
    """Per segment whose every channel has contact figures: their means."""
    found = {}
    for segment in rig.segments:
        mine = [c.contact for c in channels if c.segment == segment.name]
        if not mine or any(contact is None for contact in mine):
            continue

        def mean(key: str, mine=mine) -> float:
            values = [getattr(contact, key) for contact in mine]
            return float(np.mean(values)) if all(map(math.isfinite, values)) else math.nan
        found[segment.name] = ContactFigures(
            threshold_n=mine[0].threshold_n, samples=sum(c.samples for c in mine),
            mean_force_n=mean('mean_force_n'), peak_force_n=max(c.peak_force_n for c in mine),
            time_above_s=mean('time_above_s'),
            rmse_outside_contact_mm=mean('rmse_outside_contact_mm'),
            contact_level_n=mine[0].contact_level_n,
            samples_outside=sum(c.samples_outside for c in mine))
    return found


def _wave_onset(data: BagData, name: str, start_s: float, end_s: float) -> float:
    """When the channel's reference leaves its hold, at its measurements' stamps in the run."""
    stamps = data.displacement[name].stamps_s
    stamps = stamps[(stamps >= start_s) & (stamps <= end_s)]
    return wave_onset_s(stamps, evaluate_reference(data.reference, stamps,
                                                   data.reference.joint_names.index(name)))


def _analysis_window(data: BagData, names: Sequence[str],
                     transient_s: float) -> tuple[list[str], float, float, float]:
    """(channels with measurements, run start, window start, window end): the run starts at
    the later of the first reference and the first measurement, the window the transient after
    it, and both end at the last measurement."""
    if not math.isfinite(transient_s) or transient_s < 0:
        raise AnalysisError(f'transient must be >= 0 s, got {transient_s!r}')
    present = [name for name in names if len(data.displacement.get(name, ())) > 0]
    first_measurement = min(data.displacement[name].stamps_s[0] for name in present)
    last_measurement = max(data.displacement[name].stamps_s[-1] for name in present)
    start = max(float(data.reference.stamps_s[0]), float(first_measurement))
    t0 = start + transient_s
    t1 = float(last_measurement)
    if t1 <= t0:
        raise AnalysisError(
            f'{data.path}: nothing left to analyse: the run spans '
            f'{last_measurement - first_measurement:.1f} s and the transient skips '
            f'{transient_s:.1f} s')
    return present, start, t0, t1


def _channel_effort(data: BagData, name: str, area_m2: float, t0: float, t1: float, *,
                    use_state: bool) -> tuple[np.ndarray, np.ndarray]:
    """(stamps, control force N) of a channel in the window: /control/state's effort, else
    the commands times the effective area."""
    state = data.state
    if use_state:
        assert state is not None
        in_window = (state.stamps_s >= t0) & (state.stamps_s <= t1)
        return state.stamps_s[in_window], state.effort_n[in_window, state.names.index(name)]
    command = data.commands[name]
    stamps, effort = _command_force(command.pressure, command.vacuum, area_m2)
    in_window = (stamps >= t0) & (stamps <= t1)
    return stamps[in_window], effort[in_window]


def _analyze_channel(data: BagData, rig: Rig, name: str, t0: float, t1: float,
                     resample_hz: float, *, use_state: bool, contact_threshold_n: float = 0.5,
                     contact_level_n: float = OUTSIDE_CONTACT_MAX_N,
                     onset_s: float = math.nan, window: tuple[float, float] | None = None
                     ) -> tuple[ChannelFigures, tuple[np.ndarray, np.ndarray], tuple]:
    """One channel's figures, its (measured, reference) grids for the wave, its traces.

    The grids, the traces and the contact figures cover the run's window ``t0..t1``; the
    tracking figures the channel's own ``window`` (None: its wave never began: NaN).
    """
    channel = rig.channel(name)
    series = data.displacement[name]
    inside = (series.stamps_s >= t0) & (series.stamps_s <= t1)
    stamps = series.stamps_s[inside]
    measured = series.values[inside]
    reference = evaluate_reference(data.reference, stamps,
                                   data.reference.joint_names.index(name))
    covered = np.isfinite(reference) & np.isfinite(measured)
    if not np.any(covered):
        raise AnalysisError(f'{data.path}: channel {name}: no measurement lies inside '
                            'the reference preview in the window')
    mine = stamps >= (window[0] if window is not None else math.inf)
    effort_stamps, effort = _channel_effort(data, name, channel.effective_area_m2,
                                            window[0] if window is not None else t1, t1,
                                            use_state=use_state)
    if window is None:
        effort_stamps, effort = effort_stamps[:0], effort[:0]
    effort = effort[np.isfinite(effort)] if effort.size else effort
    has_effort = effort.size > 0
    max_age = rig.limits.measurement_max_age_s
    gaps = np.diff(stamps)
    gap_threshold = max(max_age, 2.0 * float(np.median(gaps))) if gaps.size else max_age
    radius = rig.segment(channel.segment).radius_m
    _, measured_grid = _uniform(stamps, measured, t0, t1, resample_hz)
    _, reference_grid = _uniform(stamps, reference, t0, t1, resample_hz)
    rate = ((effort_stamps.size - 1) / (effort_stamps[-1] - effort_stamps[0])
            if effort_stamps.size > 1 and effort_stamps[-1] > effort_stamps[0] else math.nan)
    tracked = covered & mine
    peak = float(np.nanmax(measured[mine])) if mine.any() else None
    figures = ChannelFigures(
        channel=name, segment=channel.segment, samples=int(tracked.sum()),
        uncovered_samples=int((mine & ~covered).sum()),
        rmse_mm=rmse(measured[tracked], reference[tracked]) * 1e3 if tracked.any() else math.nan,
        control_norm=control_norm(effort) if has_effort else math.nan,
        control_rms_n=control_rms(effort) if has_effort else math.nan,
        control_samples=int(effort.size), control_rate_hz=float(rate),
        peak_displacement_mm=peak * 1e3 if peak is not None else math.nan,
        peak_occlusion_pct=(float((peak - rig.course.neutral_m) / radius * 100.0)
                            if peak is not None else math.nan),
        period_s=math.nan, reference_period_s=math.nan, window_s=window, wave_onset_s=onset_s,
        sensor_gap_s=float(np.sum(np.clip(gaps - gap_threshold, 0.0, None))),
        contact=_contact_figures(data.contact_force.get(name), t0, t1, gap_threshold,
                                 contact_threshold_n, contact_level_n, stamps[covered],
                                 measured[covered], reference[covered]))
    trace = (stamps, measured, reference, effort_stamps, effort if has_effort else np.zeros(0))
    return figures, (measured_grid, reference_grid), trace


def _contact_figures(force: Series | None, t0: float, t1: float, gap_threshold_s: float,
                     threshold_n: float, level_n: float, stamps: np.ndarray,
                     measured: np.ndarray, reference: np.ndarray) -> ContactFigures | None:
    if force is None:
        return None
    inside = (force.stamps_s >= t0) & (force.stamps_s <= t1) & np.isfinite(force.values)
    times, values = force.stamps_s[inside], np.maximum(force.values[inside], 0.0)
    if times.size < 2:
        return None
    hold = np.minimum(np.diff(np.append(times, t1)), gap_threshold_s)
    latest = np.searchsorted(times, stamps, side='right') - 1
    outside = (latest >= 0) & (values[np.maximum(latest, 0)] <= level_n)
    return ContactFigures(
        threshold_n=threshold_n, samples=int(times.size),
        mean_force_n=float(np.sum(values * hold) / np.sum(hold)),
        peak_force_n=float(values.max()),
        time_above_s=float(np.sum(hold[values > threshold_n])),
        rmse_outside_contact_mm=(rmse(measured[outside], reference[outside]) * 1e3
                                 if outside.any() else math.nan),
        contact_level_n=level_n, samples_outside=int(outside.sum()))


def _food_volume_ml(data: BagData) -> float | None:
    """Food content in ml from the run metadata (either key), else from the simulator's
    diagnostics; None for no food (0 ml: the paper's Table 4 condition)."""
    info = data.run_info
    food_ml = _as_float(info.get('food_volume_ml') or info.get('food_ml'))
    if food_ml is None:
        sim_food = _as_float(_diagnostic_value(data.diagnostics, 'food_volume_m3'))
        food_ml = None if sim_food is None else sim_food * 1e6
    return None if food_ml is not None and food_ml <= 0.0 else food_ml


def _seed(data: BagData) -> int | None:
    seed = data.run_info.seed
    return seed if seed is not None else _as_int(_diagnostic_value(data.diagnostics, 'seed'))


def _as_float(text: object) -> float | None:
    if text is None or text == '':
        return None
    try:
        value = float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None
