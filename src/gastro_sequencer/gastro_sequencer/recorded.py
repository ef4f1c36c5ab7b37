"""A recorded per-person trajectory played from CSV as the reference.

Pure module (no rclpy), SI units inside.

CSV format (one header line, then one row per sample; blank lines and lines starting with ``#``
are ignored):

* first column: time, ``time_s`` or ``time_ms``, strictly increasing;
* then EITHER one column ``displacement_<unit>`` played on every channel with the channel's lag
  (as a travelling wave: the recording is what pa1 does),
  OR one column per rig channel, ``<channel>_<unit>`` (``pa1_mm,pa2_mm,...``), played as is;
* ``<unit>`` is ``m`` or ``mm``; every value finite and inside the rig's bellows course.

The samples are interpolated with a C2 cubic spline (``scipy.interpolate.CubicSpline``): its
velocity and acceleration (the spline's own derivatives) are continuous, so a controller's
feedforward gets no steps, and on smooth recordings they are accurate (a monotone PCHIP was
tried: it never overshoots but flattens every extremum, its slope error there is ~50x larger).
A spline can overshoot between samples, so its exact extremes (roots of its derivative) are
checked against the course too, and a recording whose *interpolation* would leave the course is
refused with the time and the line of the nearest sample.

Elapsed time 0 is the first sample. Before it (and before the wave reaches a lagged channel) the
channel holds the first sample. With ``end='hold'`` the spline is clamped (zero velocity at both
ends) so it joins the holds before and after with continuous velocity, and holds the last sample
after the end. With ``end='loop'`` the recording repeats with period ``t_last - t_first``; the
spline is periodic (C2 across the seam), which needs the last sample equal to the first (within
0.05 mm; the last sample is then set to the first exactly).
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

import numpy as np

from gastro_description.rig import Rig
from gastro_sequencer.waves import TrajectoryArrays

__all__ = [
    'LOOP_SEAM_TOLERANCE_M',
    'EndMode',
    'RecordedTrajectory',
    'RecordedTrajectoryError',
    'load_recorded_csv',
]

LOOP_SEAM_TOLERANCE_M = 5e-5
_TIME_UNITS = {'s': 1.0, 'ms': 1e-3}
_LENGTH_UNITS = {'m': 1.0, 'mm': 1e-3}


class RecordedTrajectoryError(ValueError):
    """A recorded trajectory file that cannot be played: names the file, line, column, problem."""

    def __init__(self, source: str, problem: str, *, line: int | None = None,
                 column: str | None = None) -> None:
        self.source = source
        self.line = line
        self.column = column
        self.problem = problem
        where = source + (f':{line}' if line is not None else '')
        what = f" column '{column}':" if column is not None else ''
        super().__init__(f'{where}:{what} {problem}')


class EndMode(str, Enum):
    """What the recording does after its last sample."""

    HOLD = 'hold'
    LOOP = 'loop'


@dataclass(frozen=True, eq=False)
class RecordedTrajectory:
    """An interpolated recording: a reference source like
    :class:`~gastro_sequencer.waves.TravellingWave`."""

    channel_names: tuple[str, ...]
    times_s: np.ndarray          # (samples,), starting at 0
    positions_m: np.ndarray      # (samples, columns): 1 column (lagged) or one per channel
    lags_s: np.ndarray           # (channels,), zero when one column per channel
    end: EndMode
    source: str = '<memory>'

    def __post_init__(self) -> None:
        # imported here: scipy.interpolate is ~40 MB and seconds of start-up that a sequencer
        # playing a wave never uses (issue 28: each node loads only what it runs)
        from scipy.interpolate import CubicSpline

        object.__setattr__(self, 'end', EndMode(self.end))
        positions = self.positions_m.reshape(len(self.times_s), -1)
        boundary = 'periodic' if self.end is EndMode.LOOP else 'clamped'
        splines = tuple(CubicSpline(self.times_s, positions[:, column], bc_type=boundary)
                        for column in range(positions.shape[1]))
        object.__setattr__(self, '_splines', splines)

    def extremes(self) -> list[tuple[float, float, float, float]]:
        """Per column (lowest m, its time s, highest m, its time s) of the interpolation."""
        result = []
        for spline in self._splines:
            times = np.concatenate([self.times_s[[0, -1]],
                                    spline.derivative().roots(extrapolate=False)])
            values = spline(times)
            low, high = int(np.argmin(values)), int(np.argmax(values))
            result.append((float(values[low]), float(times[low]),
                           float(values[high]), float(times[high])))
        return result

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1] - self.times_s[0])

    def hold_position_m(self) -> np.ndarray:
        """What each channel holds before the recording reaches it (and while stopped)."""
        first = self.positions_m.reshape(len(self.times_s), -1)[0]
        return np.broadcast_to(first, (len(self.channel_names),)).copy()

    def evaluate(self, elapsed_s: np.ndarray) -> TrajectoryArrays:
        """The reference at each of ``elapsed_s`` (1-D, since phase zero): (times, channels)."""
        elapsed = np.asarray(elapsed_s, dtype=float).reshape(-1, 1)
        local = elapsed - self.lags_s.reshape(1, -1)        # (times, channels)
        duration = self.duration_s
        before = local < 0.0
        after = local > duration
        if self.end is EndMode.LOOP:
            query = np.mod(local, duration)
            after = np.zeros_like(before)
        else:
            query = np.clip(local, 0.0, duration)
        position = np.empty_like(query)
        velocity = np.empty_like(query)
        acceleration = np.empty_like(query)
        for channel in range(query.shape[1]):
            spline = self._splines[0 if len(self._splines) == 1 else channel]
            times = query[:, channel]
            position[:, channel] = spline(times)
            velocity[:, channel] = spline(times, 1)
            acceleration[:, channel] = spline(times, 2)
        hold_first = self.hold_position_m().reshape(1, -1)
        last = self.positions_m.reshape(len(self.times_s), -1)[-1]
        hold_last = np.broadcast_to(last, (len(self.channel_names),)).reshape(1, -1)
        position = np.where(before, hold_first, np.where(after, hold_last, position))
        still = before | after
        velocity = np.where(still, 0.0, velocity)
        acceleration = np.where(still, 0.0, acceleration)
        return TrajectoryArrays(position, velocity, acceleration)

    def describe(self) -> str:
        columns = self.positions_m.reshape(len(self.times_s), -1).shape[1]
        kind = 'one column, lagged per channel' if columns == 1 else 'one column per channel'
        return (f'recorded {Path(self.source).name}: {len(self.times_s)} samples over '
                f'{self.duration_s:g} s ({kind}), {self.end.value} at the end')


def _parse_header_name(name: str, units: dict[str, float]) -> tuple[str, float] | None:
    stem, _, unit = name.rpartition('_')
    if not stem or unit not in units:
        return None
    return stem, units[unit]


def load_recorded_csv(path: str | os.PathLike[str], *, rig: Rig, lags_s: np.ndarray,
                      end: EndMode | str = EndMode.HOLD) -> RecordedTrajectory:
    """Read, validate and interpolate a recorded trajectory CSV for ``rig``.

    ``lags_s`` (one per channel) applies when the file has a single displacement column.
    Raises :class:`RecordedTrajectoryError` naming the file, line, column and problem.
    """
    source = str(path)
    try:
        end_mode = EndMode(end)
    except ValueError:
        raise RecordedTrajectoryError(
            source, f"end must be 'hold' or 'loop', got {end!r}") from None
    rows = _read_rows(path, source)
    columns = _parse_header(rows[0], rig.channel_names, source)
    times, samples = _read_samples(rows[1:], columns, rig, source)
    minimum = 3 if end_mode is EndMode.LOOP else 2
    if len(times) < minimum:
        raise RecordedTrajectoryError(
            source, f'too short: {len(times)} sample(s), at least {minimum} needed'
            f'{" to loop" if end_mode is EndMode.LOOP else ""}')
    positions, lags = _channel_positions(np.array(samples), columns, lags_s, rig, source)
    if end_mode is EndMode.LOOP:
        _close_loop(positions, columns, rows[-1][0], source)
    times_array = np.array(times) - times[0]
    if not columns.channels:
        positions = positions[:, :1]
    recording = RecordedTrajectory(rig.channel_names, times_array, positions, lags, end_mode,
                                   source)
    _check_interpolation(recording, columns, rows, rig, source)
    return recording


@dataclass(frozen=True)
class _Columns:
    """The header, read: names as written, the time scale, each displacement column's stem
    ('displacement' or a channel) and scale; ``channels`` empty for one displacement column."""

    line: int
    names: list[str]
    time_scale: float
    stems: list[str]
    scales: list[float]
    channels: list[str]

    def name_of(self, channel_index: int, channel_names: tuple[str, ...]) -> str:
        """The column a channel's values come from."""
        if not self.channels:
            return self.names[1]
        return self.names[1 + self.channels.index(channel_names[channel_index])]


def _read_rows(path: str | os.PathLike[str], source: str) -> list[tuple[int, list[str]]]:
    """(line number, cells) of every row that is not blank or a ``#`` comment."""
    try:
        with open(path, newline='', encoding='utf-8') as handle:
            rows = [(number, row) for number, row in enumerate(csv.reader(handle), start=1)
                    if row and any(cell.strip() for cell in row)
                    and not row[0].lstrip().startswith('#')]
    except OSError as exc:
        raise RecordedTrajectoryError(source, f'cannot read file ({exc.strerror})') from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise RecordedTrajectoryError(source, f'not a readable CSV text file ({exc})') from None
    if not rows:
        raise RecordedTrajectoryError(source, 'empty file: needs a header and samples')
    return rows


def _parse_header(row: tuple[int, list[str]], channel_names: tuple[str, ...],
                  source: str) -> _Columns:
    header_line, cells = row
    header = [cell.strip() for cell in cells]
    time_unit = _parse_header_name(header[0], _TIME_UNITS)
    if time_unit is None or time_unit[0] != 'time':
        raise RecordedTrajectoryError(
            source, "first column must be time_s or time_ms (time with its unit)",
            line=header_line, column=header[0])
    if len(header) < 2:
        raise RecordedTrajectoryError(source, 'no displacement column after the time column',
                                      line=header_line)
    scales: list[float] = []
    stems: list[str] = []
    for name in header[1:]:
        parsed = _parse_header_name(name, _LENGTH_UNITS)
        if parsed is None:
            raise RecordedTrajectoryError(
                source, "unknown unit: displacement columns end in _m or _mm",
                line=header_line, column=name)
        stem, scale = parsed
        if stem != 'displacement' and stem not in channel_names:
            raise RecordedTrajectoryError(
                source, f"unknown column: expected 'displacement' or a channel "
                f"({', '.join(channel_names)}) with a unit", line=header_line, column=name)
        if stem in stems:
            raise RecordedTrajectoryError(source, 'duplicate column', line=header_line,
                                          column=name)
        stems.append(stem)
        scales.append(scale)
    if 'displacement' in stems:
        if len(stems) != 1:
            raise RecordedTrajectoryError(
                source, "use either one 'displacement' column or one column per channel, "
                "not both", line=header_line, column=header[1 + stems.index('displacement')])
        channels: list[str] = []
    else:
        missing = [name for name in channel_names if name not in stems]
        if missing:
            raise RecordedTrajectoryError(
                source, f"missing column(s) for channel(s) {', '.join(missing)}",
                line=header_line)
        channels = stems
    return _Columns(header_line, header, time_unit[1], stems, scales, channels)


def _read_samples(rows: list[tuple[int, list[str]]], columns: _Columns, rig: Rig,
                  source: str) -> tuple[list[float], list[list[float]]]:
    """Times (s) and displacements (m) of every sample row, each checked."""
    header = columns.names
    times: list[float] = []
    samples: list[list[float]] = []
    course = rig.course
    for number, row in rows:
        if len(row) != len(header):
            raise RecordedTrajectoryError(
                source, f'has {len(row)} fields, the header has {len(header)}', line=number)
        values = [_finite_cell(cell, source, number, name) for name, cell in zip(header, row)]
        time_s = values[0] * columns.time_scale
        if times and time_s <= times[-1]:
            raise RecordedTrajectoryError(
                source, f'time must increase strictly: {values[0]:g} after '
                f'{times[-1] / columns.time_scale:g}', line=number, column=header[0])
        displacement = [value * scale for value, scale in zip(values[1:], columns.scales)]
        for name, value, raw in zip(header[1:], displacement, values[1:]):
            if not course.min_m - 1e-12 <= value <= course.max_m + 1e-12:
                raise RecordedTrajectoryError(
                    source, f'{raw:g} is {value * 1e3:g} mm, outside the bellows course '
                    f'{course.min_m * 1e3:g}..{course.max_m * 1e3:g} mm', line=number,
                    column=name)
        times.append(time_s)
        samples.append(displacement)
    return times, samples


def _finite_cell(cell: str, source: str, line: int, column: str) -> float:
    try:
        value = float(cell)
    except ValueError:
        raise RecordedTrajectoryError(source, f'not a number: {cell.strip()!r}',
                                      line=line, column=column) from None
    if not math.isfinite(value):
        raise RecordedTrajectoryError(source, f'not a finite number: {cell.strip()!r}',
                                      line=line, column=column)
    return value


def _channel_positions(positions: np.ndarray, columns: _Columns, lags_s: np.ndarray, rig: Rig,
                       source: str) -> tuple[np.ndarray, np.ndarray]:
    """Positions in rig channel order and each channel's lag (none for per-channel columns)."""
    channel_names = rig.channel_names
    if columns.channels:
        order = [columns.channels.index(name) for name in channel_names]
        return positions[:, order], np.zeros(len(channel_names))
    lags = np.asarray(lags_s, dtype=float).reshape(-1)
    if lags.shape != (len(channel_names),):
        raise RecordedTrajectoryError(source, f'need {len(channel_names)} channel lags, '
                                      f'got {lags.size}')
    return positions, lags


def _close_loop(positions: np.ndarray, columns: _Columns, last_line: int, source: str) -> None:
    """A looped recording must end where it starts; the last sample is then set to the first."""
    seam = np.abs(positions[-1] - positions[0])
    worst = int(np.argmax(seam))
    if seam[worst] > LOOP_SEAM_TOLERANCE_M:
        column = columns.names[1 + (worst if columns.channels else 0)]
        raise RecordedTrajectoryError(
            source, f'cannot loop: the last sample differs from the first by '
            f'{seam[worst] * 1e3:.3g} mm (at most {LOOP_SEAM_TOLERANCE_M * 1e3:g} mm); '
            "close the cycle or use end 'hold'", line=last_line, column=column)
    positions[-1] = positions[0]


def _check_interpolation(recording: RecordedTrajectory, columns: _Columns,
                         rows: list[tuple[int, list[str]]], rig: Rig, source: str) -> None:
    """The spline's exact extremes stay inside the course (it can overshoot between samples)."""
    course = rig.course
    times_array = recording.times_s
    for column, (low, t_low, high, t_high) in enumerate(recording.extremes()):
        for value, at_s in ((low, t_low), (high, t_high)):
            if not course.min_m - 1e-12 <= value <= course.max_m + 1e-12:
                nearest = int(np.argmin(np.abs(times_array - at_s)))
                raise RecordedTrajectoryError(
                    source, f'the smooth interpolation between samples reaches '
                    f'{value * 1e3:.4g} mm at {at_s:.4g} s, outside the bellows course '
                    f'{course.min_m * 1e3:g}..{course.max_m * 1e3:g} mm (samples too close '
                    'to the limit for a smooth trajectory)', line=rows[1 + nearest][0],
                    column=columns.name_of(column, rig.channel_names))
