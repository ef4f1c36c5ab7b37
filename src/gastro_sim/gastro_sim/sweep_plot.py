"""The sweep's main figure against the swept variable, as a PNG (matplotlib, Agg).

One line per combination of the other varied settings; when the seed varies too (and is not the
x axis) the points are the mean over seeds with a bar of +/- one standard deviation. A failed
run leaves a gap and is counted in the title: nothing is dropped silently.
"""

from __future__ import annotations

import math
import os
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from gastro_sim.sweep import DEFINITIONS, SweepTable

__all__ = ['plot_sweep', 'plot_series']

_UNITS = {'rmse_mm': 'RMSE (mm)', 'control_norm': 'control norm (N)'}


def plot_series(table: SweepTable, *, figure: str | None = None,
                against: str | None = None) -> dict[str, Any]:
    """What :func:`plot_sweep` draws: x values (categories as strings) and, per line, the
    mean, sd and count of finite values at each x (pure, for tests and other plots)."""
    figure = figure or table.main_figure
    against = against or table.plot_against
    if against is None:
        raise ValueError('nothing varies in this sweep: no variable to plot against')
    records = table.records()
    varied = [name for name in table.variables
              if len({_key(record[name]) for record in records}) > 1]
    grouping = [name for name in varied if name not in (against, 'seed')]
    xs: list[Any] = []
    for record in records:
        if _key(record[against]) not in [_key(x) for x in xs]:
            xs.append(record[against])
    values: dict[str, dict[Any, list[float]]] = defaultdict(lambda: defaultdict(list))
    for record in records:
        label = ', '.join(f'{name}={_text(record[name])}' for name in grouping) or figure
        value = record[figure]
        bucket = values[label][_key(record[against])]
        if value is not None and math.isfinite(value):
            bucket.append(value)
    lines = {}
    for label, by_x in values.items():
        stats = [by_x.get(_key(x), []) for x in xs]
        lines[label] = {
            'mean': [float(np.mean(v)) if v else math.nan for v in stats],
            'sd': [float(np.std(v)) if len(v) > 1 else 0.0 for v in stats],
            'count': [len(v) for v in stats]}
    return {'figure': figure, 'against': against, 'x': xs, 'lines': lines,
            'over_seeds': 'seed' in varied and against != 'seed'}


def plot_sweep(table: SweepTable, path: str | os.PathLike[str], *, figure: str | None = None,
               against: str | None = None) -> Path:
    """Write the plot to ``path`` (PNG) and return it."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    series = plot_series(table, figure=figure, against=against)
    xs = series['x']
    numeric = all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in xs)
    positions = [float(x) for x in xs] if numeric else list(range(len(xs)))
    order = np.argsort(positions)
    fig, ax = plt.subplots(figsize=(7.0, 4.2), dpi=110)
    for label, line in series['lines'].items():
        mean = np.array(line['mean'])[order]
        sd = np.array(line['sd'])[order]
        ax.errorbar(np.array(positions)[order], mean, yerr=sd if series['over_seeds'] else None,
                    marker='o', capsize=3, label=label)
    if not numeric:
        ax.set_xticks(positions, [_text(x) for x in xs])
    base = next((b for b in _UNITS if series['figure'].endswith(b)), '')
    ax.set_xlabel(series['against'])
    ax.set_ylabel(f'{series["figure"]}' + (f' - {_UNITS[base]}' if base else ''))
    failed = len(table.failed)
    title = f'{table.name}: {series["figure"]} vs {series["against"]}'
    if series['over_seeds']:
        title += ' (mean +/- sd over seeds)'
    if failed:
        title += f'; {failed} failed run{"s" if failed > 1 else ""} not shown'
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    if len(series['lines']) > 1:
        ax.legend(fontsize=7)
    note = DEFINITIONS.get(base, '')
    if note:
        fig.text(0.01, 0.01, note, fontsize=6, wrap=True)
        fig.subplots_adjust(bottom=0.2)
    out = Path(path)
    fig.savefig(out)
    plt.close(fig)
    return out


def _key(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def _text(value: Any) -> str:
    if value is None:
        return 'default'
    if isinstance(value, float):
        return f'{value:g}'
    if isinstance(value, list):
        return '[' + ' '.join(f'{v:g}' for v in value) + ']'
    return str(value) if value != '' else "''"
