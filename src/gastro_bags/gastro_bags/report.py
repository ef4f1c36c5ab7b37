"""Tables from analysed runs: the paper's Table 4 layout, comparisons, food volumes.

Pure module. Runs are grouped by (controller, reference shape, food volume) from their run
metadata; a group of repeats is printed as mean +/- sample standard deviation (n given). The
same tables render as terminal text, Markdown and CSV; :func:`to_json` keeps everything,
including per-channel figures and the definitions.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from gastro_bags.analysis import RunFigures
from gastro_bags.paper import ADMITTANCE_ANCHOR, SAWTOOTH_RMSE_MM, TABLE4, controller_key
from gastro_control.metrics import CONTROL_NORM_DEFINITION, RMSE_DEFINITION

__all__ = [
    'Group',
    'Table',
    'channel_windows',
    'contact_comparison_table',
    'contact_table',
    'definitions',
    'food_table',
    'group_runs',
    'health_table',
    'table4',
    'to_json',
    'window_shortfall',
]

SEGMENTS = ('pa', 'ma', 'ta')


@dataclass(frozen=True)
class Table:
    """A titled table of text cells."""

    title: str
    headers: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    def text(self) -> str:
        widths = [max(len(cell) for cell in column)
                  for column in zip(self.headers, *self.rows)]
        line = '  '.join('-' * width for width in widths)
        out = [self.title, line,
               '  '.join(h.ljust(w) for h, w in zip(self.headers, widths)), line]
        out += ['  '.join(cell.ljust(w) if i == 0 else cell.rjust(w)
                          for i, (cell, w) in enumerate(zip(row, widths))) for row in self.rows]
        out.append(line)
        return '\n'.join(out)

    def markdown(self) -> str:
        out = [f'**{self.title}**', '', '| ' + ' | '.join(self.headers) + ' |',
               '|' + '|'.join(['---'] + ['---:'] * (len(self.headers) - 1)) + '|']
        out += ['| ' + ' | '.join(row) + ' |' for row in self.rows]
        return '\n'.join(out)

    def csv(self) -> str:
        stream = io.StringIO()
        writer = csv.writer(stream, lineterminator='\n')
        writer.writerow(self.headers)
        writer.writerows(self.rows)
        return stream.getvalue()


@dataclass(frozen=True)
class Group:
    """Runs of one label (the controller unless labelled), reference shape and food volume."""

    controller: str
    reference_shape: str
    food_volume_ml: float | None
    runs: tuple[RunFigures, ...]
    name: str = ''

    @property
    def label(self) -> str:
        parts = [self.name or self.controller]
        if self.reference_shape:
            parts.append(self.reference_shape)
        if self.food_volume_ml is not None:
            parts.append(f'{self.food_volume_ml:g} ml')
        return ' '.join(parts)

    def values(self, figure: Callable[[RunFigures], float]) -> np.ndarray:
        return np.array([figure(run) for run in self.runs], dtype=float)

    def cell(self, figure: Callable[[RunFigures], float], digits: int = 2) -> str:
        return _cell(self.values(figure), digits)

    def stats(self, figure: Callable[[RunFigures], float]) -> tuple[float, float, int]:
        values = self.values(figure)
        values = values[np.isfinite(values)]
        if values.size == 0:
            return math.nan, math.nan, 0
        std = float(np.std(values, ddof=1)) if values.size > 1 else 0.0
        return float(np.mean(values)), std, int(values.size)


def _cell(values: np.ndarray, digits: int) -> str:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return '-'
    mean = float(np.mean(finite))
    if finite.size == 1:
        return f'{mean:.{digits}f}'
    return f'{mean:.{digits}f} ± {float(np.std(finite, ddof=1)):.{digits}f}'


def group_runs(runs: Sequence[RunFigures]) -> tuple[Group, ...]:
    """Group repeats by (label, reference shape, food volume), in first-seen order; a run's
    label is its controller unless the user labelled it."""
    groups: dict[tuple[str, str, str, float | None], list[RunFigures]] = {}
    for run in runs:
        key = (run.label, run.controller, run.reference_shape, run.food_volume_ml)
        groups.setdefault(key, []).append(run)
    return tuple(Group(k[1], k[2], k[3], tuple(v), name=k[0]) for k, v in groups.items())


def _segment_figure(kind: str, segment: str) -> Callable[[RunFigures], float]:
    if kind == 'rmse':
        return lambda run: run.segment_rmse_mm.get(segment, math.nan)
    if kind == 'norm':
        return lambda run: run.segment_control_norm.get(segment, math.nan)
    return lambda run: run.segment_peak_occlusion_pct.get(segment, math.nan)


def table4(runs: Sequence[RunFigures], *, with_paper: bool = True) -> Table:
    """The paper's Table 4 layout: rows = controllers (groups), mean and per segment."""
    headers = ('Controller', 'n', 'Mean RMSE (mm)', 'Mean control norm')
    for segment in SEGMENTS:
        headers += (f'{segment.upper()} RMSE (mm)', f'{segment.upper()} control norm')
    rows = []
    paper_rows = []
    for group in group_runs(runs):
        row = [group.label, str(len(group.runs)), group.cell(lambda r: r.mean_rmse_mm),
               group.cell(lambda r: r.mean_control_norm)]
        for segment in SEGMENTS:
            row += [group.cell(_segment_figure('rmse', segment)),
                    group.cell(_segment_figure('norm', segment))]
        rows.append(tuple(row))
        key = controller_key(group.controller)
        if with_paper and key in TABLE4 and group.food_volume_ml is None:
            paper = TABLE4[key]
            if group.reference_shape == 'sawtooth':
                paper_row = (f'paper {paper.controller} sawtooth', '-',
                             f'{SAWTOOTH_RMSE_MM[key]:.2f}', '-') + ('-',) * 6
            else:
                paper_row = (f'paper {paper.controller}', '-', f'{paper.mean_rmse_mm:.2f}',
                             f'{paper.mean_control_norm:.2f}')
                for segment in SEGMENTS:
                    paper_row += (f'{paper.segment_rmse_mm[segment]:.2f}',
                                  f'{paper.segment_control_norm[segment]:.2f}')
            if paper_row not in paper_rows:
                paper_rows.append(paper_row)
    return Table('Table 4 layout: tracking RMSE and control norm per segment '
                 '(segments = mean of their channels; mean = mean of the segments)',
                 headers, tuple(rows + paper_rows))


def health_table(runs: Sequence[RunFigures]) -> Table:
    """Wave period / speed (measured and commanded), peak occlusion, watchdog, stale time."""
    headers = ('Run', 'n', 'Period (s)', 'Ref. period (s)', 'Speed (mm/s)', 'Ref. speed (mm/s)',
               'PA occl. (%)', 'MA occl. (%)', 'TA occl. (%)', 'Watchdog trips',
               'Stale (s)', 'Sensor gaps (s)', 'Ctrl rate (Hz)', 'Window (s)')
    rows = []
    for group in group_runs(runs):
        rows.append((
            group.label, str(len(group.runs)),
            group.cell(lambda r: r.wave.period_s),
            group.cell(lambda r: r.wave.reference_period_s),
            group.cell(lambda r: r.wave.speed_m_s * 1e3),
            group.cell(lambda r: r.wave.reference_speed_m_s * 1e3),
            *(group.cell(_segment_figure('occl', s), 1) for s in SEGMENTS),
            group.cell(lambda r: float(r.diagnostics.watchdog_trips), 0),
            group.cell(lambda r: r.diagnostics.stale_time_s),
            group.cell(lambda r: float(sum(c.sensor_gap_s for c in r.channels))),
            group.cell(lambda r: float(np.nanmean([c.control_rate_hz for c in r.channels])), 1),
            group.cell(lambda r: r.duration_s, 1)))
    return Table('Wave, occlusion and health', headers, tuple(rows))


def food_table(runs: Sequence[RunFigures]) -> Table | None:
    """Control norm and RMSE against food volume (Fig. 10), mean ± std over repeats."""
    volumes = sorted({run.food_volume_ml for run in runs if run.food_volume_ml is not None})
    if not volumes:
        return None
    controllers = list(dict.fromkeys(run.label for run in runs
                                     if run.food_volume_ml is not None))
    headers = ('Controller',) + tuple(f'{v:g} ml control norm' for v in volumes) + tuple(
        f'{v:g} ml RMSE (mm)' for v in volumes)
    rows = []
    for controller in controllers:
        norms, errors = [], []
        for volume in volumes:
            chosen = [r for r in runs if r.label == controller and
                      r.food_volume_ml == volume]
            norms.append(_cell(np.array([r.mean_control_norm for r in chosen]), 2))
            errors.append(_cell(np.array([r.mean_rmse_mm for r in chosen]), 2))
        rows.append((controller, *norms, *errors))
    return Table('Effort against food volume (Fig. 10): mean ± std over repeats',
                 headers, tuple(rows))

def window_shortfall(run: RunFigures) -> str:
    """Why a run's window is shorter than its run (empty when it is whole).

    The run's planned duration is its run info's ``duration_s`` (the demo writes it); the
    measurements should span it. What is missing is told as where: before the first measurement
    (the first reference, from which the run is counted, came earlier) or after the last.
    """
    extra = run.run_info.get('extra', {}) if isinstance(run.run_info, Mapping) else {}
    try:
        planned = float(extra.get('duration_s', ''))
    except ValueError:
        return ''
    start = run.window_s[0] - run.transient_s
    span = run.window_s[1] - start
    short = planned - span
    # the last sample lands up to one sample interval before the run's end: not a shortfall
    timed = [c for c in run.channels if c.window_s is not None and c.samples > 1]
    interval = ((timed[0].window_s[1] - timed[0].window_s[0]) / (timed[0].samples - 1)
                if timed else 0.0)
    if not math.isfinite(short) or short <= max(0.05, 1.5 * interval):
        return ''
    return (f'; the window is {short:.1f} s short of the {planned - run.transient_s:g} s planned: '
            f'the bag\'s measurements span {span:.1f} s of the {planned:g} s run ({short:.1f} s '
            'of the run are not in the bag: it stopped early, or its end never reached the '
            'recorder)')


def channel_windows(run: RunFigures) -> str:
    """Which window each channel's figures cover (times from the run's window start)."""
    t0 = run.window_s[0]
    whole = [c.channel for c in run.channels if c.window_s is not None and
             abs(c.window_s[0] - run.window_s[0]) < 1e-6]
    parts = [f'{", ".join(whole)}: the whole window'] if whole else []
    for c in run.channels:
        if c.channel in whole:
            continue
        if c.window_s is None:
            parts.append(f'{c.channel}: no wave in the run (no figures)')
        else:
            parts.append(f'{c.channel}: {c.window_s[1] - c.window_s[0]:.1f} s from '
                         f'+{c.window_s[0] - t0:.1f} s (its wave began at '
                         f'+{c.wave_onset_s - t0 + run.transient_s:.1f} s of the run)')
    return 'channel windows: ' + '; '.join(parts)



def contact_table(runs: Sequence[RunFigures]) -> Table | None:
    """Per run, segment (the mean of its channels, as Table 4 adds up) and channel with a
    contact_force topic: mean and peak force, time above the threshold, RMSE outside contact
    beside the whole window's."""
    headers = ('Run', 'Segment / channel', 'Mean force (N)', 'Peak (N)', 'Threshold (N)',
               'Time above (s)', 'RMSE outside contact (mm)', 'RMSE (mm)')
    rows = []
    for run in runs:
        for segment, contact in run.segment_contact.items():
            rows.append((run.label, segment.upper(), *_contact_cells(contact),
                         f'{run.segment_rmse_mm.get(segment, math.nan):.3f}'))
        for channel in run.channels:
            if channel.contact is not None:
                rows.append((run.label, channel.channel, *_contact_cells(channel.contact),
                             f'{channel.rmse_mm:.3f}'))
    if not rows:
        return None
    return Table('Contact (channels with <ch>/contact_force)', headers, tuple(rows))


def _contact_cells(contact) -> tuple[str, ...]:
    return (f'{contact.mean_force_n:.3f}', f'{contact.peak_force_n:.3f}',
            f'{contact.threshold_n:g}', f'{contact.time_above_s:.2f}',
            f'{contact.rmse_outside_contact_mm:.3f}')


def _change_pct(base: float, value: float) -> str:
    if not (math.isfinite(base) and math.isfinite(value)) or base == 0.0:
        return 'n/a'
    return f'{(value - base) / base * 100:+.0f} %'


def contact_comparison_table(runs: Sequence[RunFigures]) -> Table | None:
    """Each later run's contact figures per segment as changes against the first run's (the
    law alone, say, against it with admittance), beside the anchor's published changes; None
    unless two runs have contact figures on a common segment."""
    with_contact = [run for run in runs if run.segment_contact]
    if len(with_contact) < 2:
        return None
    base = with_contact[0]
    anchor = ADMITTANCE_ANCHOR
    (f0, f1), (t0, t1) = anchor.mean_force_change_pct, anchor.time_above_change_pct
    headers = ('Run', f'against {base.label}', 'Segment', 'Mean force', 'Time above',
               'RMSE outside contact', 'Anchor: mean force', 'Anchor: time above')
    rows = []
    for run in with_contact[1:]:
        for segment, contact in run.segment_contact.items():
            before = base.segment_contact.get(segment)
            if before is None:
                continue
            rows.append((run.label, base.label, segment.upper(),
                         _change_pct(before.mean_force_n, contact.mean_force_n),
                         _change_pct(before.time_above_s, contact.time_above_s),
                         _change_pct(before.rmse_outside_contact_mm,
                                     contact.rmse_outside_contact_mm),
                         f'{f0:+g}..{f1:+g} %', f'{t0:+g}..{t1:+g} %'))
    if not rows:
        return None
    return Table(f'Contact against the first run ({anchor.text()})', headers, tuple(rows))


def definitions(runs: Sequence[RunFigures]) -> list[str]:
    """The lines printed under every table: what each figure means, rate and window."""
    lines = [RMSE_DEFINITION + ' (mm)', CONTROL_NORM_DEFINITION]
    for run in runs:
        rates = [c.control_rate_hz for c in run.channels if math.isfinite(c.control_rate_hz)]
        rate = f'{np.mean(rates):.1f} Hz' if rates else 'unknown rate'
        lines.append(f'{run.label}: {run.path}: window {run.duration_s:.1f} s after a '
                     f'{run.transient_s:g} s transient, u from {run.control_source}, '
                     f'{rate}; {channel_windows(run)}{window_shortfall(run)}')
    lines.append('peak occlusion = max (y - 6 mm neutral) / segment radius; wave speed from '
                 'adjacent-channel cross-correlation (see gastro_bags.analysis)')
    contacts = [c.contact for run in runs for c in run.channels if c.contact is not None]
    if contacts:
        lines.append(f'contact: mean force = the recorded <ch>/contact_force held sample to '
                     f'sample, clipped at 0, time-averaged; time above = held time over '
                     f'{contacts[0].threshold_n:g} N; outside contact = measurements whose latest '
                     f'recorded force is at or below {contacts[0].contact_level_n:g} N (see '
                     f'gastro_bags.analysis); a segment = the mean of its channels')
    return lines


def _jsonable(value: object) -> object:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, (np.floating, np.integer)):
        return _jsonable(value.item())
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    return value


def to_json(runs: Sequence[RunFigures]) -> str:
    """Every run's figures, the groups' mean/std/n and the definitions, as JSON."""
    groups = []
    figures = {
        'mean_rmse_mm': lambda r: r.mean_rmse_mm,
        'mean_control_norm': lambda r: r.mean_control_norm,
        'wave_period_s': lambda r: r.wave.period_s,
        'wave_speed_m_s': lambda r: r.wave.speed_m_s,
        'watchdog_trips': lambda r: float(r.diagnostics.watchdog_trips),
        'stale_time_s': lambda r: r.diagnostics.stale_time_s,
    }
    for segment in SEGMENTS:
        figures[f'{segment}_rmse_mm'] = _segment_figure('rmse', segment)
        figures[f'{segment}_control_norm'] = _segment_figure('norm', segment)
        figures[f'{segment}_peak_occlusion_pct'] = _segment_figure('occl', segment)
    for group in group_runs(runs):
        stats = {}
        for name, figure in figures.items():
            mean, std, count = group.stats(figure)
            stats[name] = {'mean': mean, 'std': std, 'n': count}
        groups.append({'label': group.label, 'controller': group.controller,
                       'reference_shape': group.reference_shape,
                       'food_volume_ml': group.food_volume_ml,
                       'runs': [run.path for run in group.runs], 'figures': stats})
    document = {
        'definitions': definitions(runs),
        'runs': [asdict(run) for run in runs],
        'groups': groups,
        'paper': {'table4': {k: asdict(v) for k, v in TABLE4.items()},
                  'sawtooth_rmse_mm': dict(SAWTOOTH_RMSE_MM)},
    }
    return json.dumps(_jsonable(document), indent=2, sort_keys=False)
