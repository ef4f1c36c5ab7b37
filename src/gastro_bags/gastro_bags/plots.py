"""The paper's figures from analysed runs (matplotlib, Agg backend, PNG).

* :func:`tracking_figure` - Fig. 8: per segment (PA, MA, TA) and the whole antrum, measured
  displacement of every channel against the reference (dashed), one colour per run.
* :func:`sawtooth_figure` - Fig. 9: one panel per run, every channel against the reference.
* :func:`contact_figure` - the recorded contact force of every channel with
  ``<ch>/contact_force``, one panel per segment, one colour per run, the threshold dashed.
* :func:`effort_figure` - Fig. 10(b): mean control norm against food volume per controller,
  error bars = sample standard deviation over the repeats.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gastro_bags.analysis import RunAnalysis, RunFigures  # noqa: E402
from gastro_bags.report import group_runs  # noqa: E402
from gastro_control.metrics import CONTROL_NORM_DEFINITION  # noqa: E402
from gastro_description.rig import Rig  # noqa: E402

__all__ = ['contact_figure', 'effort_figure', 'sawtooth_figure', 'tracking_figure']

COLOURS = ('tab:blue', 'tab:green', 'black', 'tab:orange', 'tab:purple', 'tab:brown')


def _relative(analysis: RunAnalysis, channel: str) -> np.ndarray:
    return analysis.traces.stamps_s[channel] - analysis.figures.window_s[0]


def tracking_figure(analyses: Sequence[RunAnalysis], rig: Rig, path: str | Path) -> Path:
    """Fig. 8 layout: (a-c) one panel per segment, (d) the whole antrum."""
    segments = [segment.name for segment in rig.segments]
    figure, axes = plt.subplots(len(segments) + 1, 1, figsize=(10, 2.6 * (len(segments) + 1)),
                                sharex=True)
    panels = [(axis, [c.name for c in rig.channels if c.segment == segment],
               rig.segment(segment).label) for axis, segment in zip(axes, segments)]
    panels.append((axes[-1], list(rig.channel_names), 'whole antrum'))
    for letter, (axis, channels, title) in zip('abcdefgh', panels):
        for colour, analysis in zip(COLOURS * 10, analyses):
            for index, channel in enumerate(channels):
                if channel not in analysis.traces.stamps_s:
                    continue
                t = _relative(analysis, channel)
                axis.plot(t, analysis.traces.measured_m[channel] * 1e3, color=colour,
                          linewidth=0.9, label=analysis.figures.label if index == 0 else None)
        reference = analyses[0]
        for index, channel in enumerate(channels):
            if channel in reference.traces.stamps_s:
                axis.plot(_relative(reference, channel), reference.traces.reference_m[channel]
                          * 1e3, 'r--', linewidth=0.8, label='reference' if index == 0 else None)
        axis.set_title(f'({letter}) {title}', loc='left', fontsize=10)
        axis.set_ylabel('displacement (mm)')
        axis.grid(alpha=0.3)
    axes[0].legend(loc='upper right', fontsize=8, ncol=len(analyses) + 1)
    axes[-1].set_xlabel('time in the analysed window (s)')
    figure.tight_layout()
    return _save(figure, path)


def sawtooth_figure(analyses: Sequence[RunAnalysis], path: str | Path) -> Path:
    """Fig. 9 layout: one panel per run (controller), all channels against the reference."""
    figure, axes = plt.subplots(len(analyses), 1, figsize=(10, 2.8 * len(analyses)),
                                sharex=True, squeeze=False)
    for axis, colour, analysis in zip(axes[:, 0], COLOURS * 10, analyses):
        for index, channel in enumerate(analysis.traces.stamps_s):
            t = _relative(analysis, channel)
            axis.plot(t, analysis.traces.reference_m[channel] * 1e3, 'r--', linewidth=0.8,
                      label='reference' if index == 0 else None)
            axis.plot(t, analysis.traces.measured_m[channel] * 1e3, color=colour,
                      linewidth=0.9, label='measured' if index == 0 else None)
        figures = analysis.figures
        axis.set_title(f'{figures.label}: mean RMSE {figures.mean_rmse_mm:.2f} mm',
                       loc='left', fontsize=10)
        axis.set_ylabel('displacement (mm)')
        axis.grid(alpha=0.3)
        axis.legend(loc='upper right', fontsize=8)
    axes[-1, 0].set_xlabel('time in the analysed window (s)')
    figure.tight_layout()
    return _save(figure, path)


def effort_figure(runs: Sequence[RunFigures], path: str | Path) -> Path:
    """Fig. 10(b): bars of mean control norm per food volume and controller, std whiskers."""
    groups = [group for group in group_runs(runs) if group.food_volume_ml is not None]
    volumes = sorted({group.food_volume_ml for group in groups})
    controllers = list(dict.fromkeys(group.name or group.controller for group in groups))
    figure, axis = plt.subplots(figsize=(8, 4.5))
    width = 0.8 / max(len(controllers), 1)
    for offset, (controller, colour) in enumerate(zip(controllers, COLOURS * 10)):
        means, stds = [], []
        for volume in volumes:
            chosen = [g for g in groups if (g.name or g.controller) == controller and
                      g.food_volume_ml == volume]
            mean, std, _ = chosen[0].stats(lambda r: r.mean_control_norm) if chosen else \
                (np.nan, np.nan, 0)
            means.append(mean)
            stds.append(std)
        x = np.arange(len(volumes)) + (offset - (len(controllers) - 1) / 2) * width
        axis.bar(x, means, width, yerr=stds, capsize=4, color=colour, label=controller)
    axis.set_xticks(np.arange(len(volumes)), [f'{v:g} ml' for v in volumes])
    axis.set_xlabel('food content volume')
    axis.set_ylabel('mean control norm (N)')
    axis.set_title('Control effort against food volume (mean ± std over repeats)', fontsize=10)
    axis.legend(fontsize=8)
    axis.grid(alpha=0.3, axis='y')
    figure.text(0.01, 0.01, CONTROL_NORM_DEFINITION, fontsize=7)
    figure.tight_layout(rect=(0, 0.04, 1, 1))
    return _save(figure, path)


def contact_figure(analyses: Sequence[RunAnalysis], rig: Rig, path: str | Path) -> Path | None:
    """The contact force traces: one panel per segment with a recorded contact force, every
    run's channels in the run's colour (line style per channel), the threshold dashed; None
    when no run recorded a contact force."""
    segments = [segment.name for segment in rig.segments
                if any(c.segment == segment.name and c.name in a.traces.contact_stamps_s
                       for a in analyses for c in rig.channels)]
    if not segments:
        return None
    figure, axes = plt.subplots(len(segments), 1, figsize=(10, 2.6 * len(segments)),
                                sharex=True, squeeze=False)
    styles = ('-', '--', ':', '-.')
    for axis, segment in zip(axes[:, 0], segments):
        channels = [c.name for c in rig.channels if c.segment == segment]
        threshold = None
        for colour, analysis in zip(COLOURS * 10, analyses):
            start = analysis.figures.window_s[0]
            for style, channel in zip(styles * 4, channels):
                if channel not in analysis.traces.contact_stamps_s:
                    continue
                axis.step(analysis.traces.contact_stamps_s[channel] - start,
                          analysis.traces.contact_force_n[channel], where='post', color=colour,
                          linestyle=style, linewidth=0.9,
                          label=f'{analysis.figures.label} {channel}')
                contact = next(c.contact for c in analysis.figures.channels
                               if c.channel == channel)
                threshold = contact.threshold_n if contact is not None else threshold
        if threshold is not None:
            axis.axhline(threshold, color='r', linestyle='--', linewidth=0.8,
                         label=f'threshold {threshold:g} N')
        axis.set_title(rig.segment(segment).label, loc='left', fontsize=10)
        axis.set_ylabel('contact force (N)')
        axis.grid(alpha=0.3)
        axis.legend(loc='upper right', fontsize=7, ncol=2)
    axes[-1, 0].set_xlabel('time in the analysed window (s)')
    figure.tight_layout()
    return _save(figure, path)


def _save(figure: plt.Figure, path: str | Path) -> Path:
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, dpi=110)
    plt.close(figure)
    return target
