"""What a batch run returns, and what it needs of a controller (pure, no rclpy).

:func:`gastro_sim.batch.run_batch` (one rig) and :func:`gastro_sim.ensemble_batch.run_ensemble`
(N rigs) both return :class:`BatchResult` and run a :class:`ControllerCore`; they share these
from here, so neither imports the other for them. :mod:`gastro_sim.batch` re-exports every name.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from gastro_control.metrics import (
    OUTSIDE_CONTACT_MAX_N,
    channel_windows,
    control_norm,
    control_rms,
    rmse,
    segment_means,
    wave_onset_s,
)
from gastro_description.signals import ChannelCommands, ReferenceSample
from gastro_ros.stamps import ns_to_s, s_to_ns

__all__ = ['BatchError', 'BatchResult', 'ControllerCore', 'Figures', 'wire_time_s']


class BatchError(ValueError):
    """A batch run that cannot be done as asked (bad duration, controller output shape, ...)."""


class ControllerCore(Protocol):
    """What the batch runner needs of a controller: :class:`gastro_control.controllers.Controller`,
    the core the controller node runs, is this."""

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample, *,
               sample_times_s: np.ndarray | None = None) -> ChannelCommands: ...


@dataclass(frozen=True)
class Figures:
    """Per-channel and per-segment figures of one run over its analysed window."""

    rmse_mm: dict[str, float]
    control_norm: dict[str, float]
    control_rms_n: dict[str, float]
    segment_rmse_mm: dict[str, float]
    segment_control_norm: dict[str, float]
    window_s: tuple[float, float]
    samples: int
    rate_hz: float
    #: each channel's window (where its wave is established), None: its wave never began
    channel_window_s: dict[str, tuple[float, float] | None] = field(default_factory=dict)

    @property
    def mean_rmse_mm(self) -> float:
        return float(np.mean(list(self.segment_rmse_mm.values())))

    @property
    def mean_control_norm(self) -> float:
        return float(np.mean(list(self.segment_control_norm.values())))


@dataclass(frozen=True)
class BatchResult:
    """Time series of one run, arrays (steps, channels) in rig channel order."""

    channel_names: tuple[str, ...]
    channel_segments: tuple[str, ...]
    t_s: np.ndarray
    reference_m: np.ndarray
    measured_m: np.ndarray
    true_m: np.ndarray
    force_n: np.ndarray
    pressure_cmd_pa: np.ndarray
    vacuum_cmd_pa: np.ndarray
    chamber_pressure_pa: np.ndarray
    metadata: dict[str, str] = field(default_factory=dict)
    #: per step and channel: the contact sample's push on the channel's sensed RiSPA (N,
    #: outward; the simulator's truth, 0 without a sample; None: not recorded)
    contact_force_n: np.ndarray | None = None

    def contact_figures(self, *, threshold_n: float, skip_s: float = 0.0,
                        contact_level_n: float = OUTSIDE_CONTACT_MAX_N,
                        channels: Sequence[str] | None = None
                        ) -> dict[str, tuple[float, float, float]]:
        """Per channel the sample touches (or each of ``channels``), over the window after
        ``skip_s``: (mean contact force (N, time average), time above ``threshold_n`` (s),
        tracking RMSE outside contact (mm, against the unshaped reference)), from
        :attr:`contact_force_n` (what a force sensor on the sensed RiSPA measures).

        Outside contact is where the force is at or below ``contact_level_n``: the definition
        of :mod:`gastro_bags.analysis` (its docstring says why; an operator's analysis has
        only the recorded force, never a true zero to test against)."""
        if self.contact_force_n is None:
            raise BatchError('this run recorded no contact force')
        inside = self.t_s >= self.t_s[0] + skip_s - 1e-9
        dt = float(np.median(np.diff(self.t_s))) if len(self.t_s) > 1 else math.nan
        found = {}
        for j, name in enumerate(self.channel_names):
            force = np.maximum(self.contact_force_n[inside, j], 0.0)
            if (name not in channels) if channels is not None else not (force > 0.0).any():
                continue
            outside = force <= contact_level_n
            error = (self.measured_m[inside, j] - self.reference_m[inside, j])[outside]
            found[name] = (float(np.mean(force)), float(np.sum(force > threshold_n) * dt),
                           float(np.sqrt(np.mean(error ** 2)) * 1e3) if error.size
                           else math.nan)
        return found

    def figures(self, *, skip_s: float = 0.0, established: bool = True) -> Figures:
        """RMSE (measured vs reference, mm) and control norm per channel over its window.

        A channel's window starts ``skip_s`` after the later of the run's start and the onset of
        its wave (:func:`gastro_control.metrics.channel_windows`): a wave started in PA reaches
        TA tens of seconds later, and a channel still at its hold is not tracking a wave. A
        channel whose wave never began (while another's did) has NaN figures and no window.
        ``established=False``: every channel over the run's window after ``skip_s`` (a sweep
        compares settings on one common window).
        """
        start = self.t_s[0] + skip_s
        window = self.t_s >= start - 1e-9
        if not window.any():
            raise BatchError(f'skip_s={skip_s} leaves no sample of a {self.duration_s:g} s run')
        per_rmse, per_norm, per_rms = {}, {}, {}
        onsets = {name: (wave_onset_s(self.t_s, self.reference_m[:, j]) if established
                         else math.nan) for j, name in enumerate(self.channel_names)}
        windows = channel_windows(onsets, start_s=float(self.t_s[0]), end_s=float(self.t_s[-1]),
                                  transient_s=skip_s)
        for j, name in enumerate(self.channel_names):
            if windows[name] is None:
                per_rmse[name] = per_norm[name] = per_rms[name] = math.nan
                continue
            inside = self.t_s >= windows[name][0] - 1e-9
            measured = self.measured_m[inside, j]
            ok = np.isfinite(measured)
            per_rmse[name] = rmse(measured[ok] * 1e3, self.reference_m[inside, j][ok] * 1e3)
            per_norm[name] = control_norm(self.force_n[inside, j])
            per_rms[name] = control_rms(self.force_n[inside, j])
        segments = dict(zip(self.channel_names, self.channel_segments))
        dt = float(np.median(np.diff(self.t_s))) if len(self.t_s) > 1 else math.nan
        return Figures(per_rmse, per_norm, per_rms, segment_means(per_rmse, segments),
                       segment_means(per_norm, segments),
                       (float(self.t_s[window][0]), float(self.t_s[window][-1])),
                       int(window.sum()), 1.0 / dt, windows)

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0]) if len(self.t_s) else 0.0

    def columns(self) -> dict[str, np.ndarray]:
        """Flat named columns (the CSV's)."""
        columns = {'t_s': self.t_s}
        for j, name in enumerate(self.channel_names):
            columns[f'{name}_reference_m'] = self.reference_m[:, j]
            columns[f'{name}_measured_m'] = self.measured_m[:, j]
            columns[f'{name}_true_m'] = self.true_m[:, j]
            columns[f'{name}_force_n'] = self.force_n[:, j]
            columns[f'{name}_pressure_cmd_pa'] = self.pressure_cmd_pa[:, j]
            columns[f'{name}_vacuum_cmd_pa'] = self.vacuum_cmd_pa[:, j]
            columns[f'{name}_chamber_pa'] = self.chamber_pressure_pa[:, j]
        return columns

    def write_csv(self, path: str | os.PathLike[str]) -> Path:
        """One row per step; the metadata as leading ``# key: value`` lines."""
        out = Path(path)
        columns = self.columns()
        with out.open('w', newline='', encoding='utf-8') as handle:
            for key, value in self.metadata.items():
                handle.write(f'# {key}: {value}\n')
            writer = csv.writer(handle)
            writer.writerow(columns)
            for row in zip(*columns.values()):
                writer.writerow([repr(float(value)) for value in row])
        return out



def wire_time_s(t_s: float) -> float:
    """``t_s`` as a message stamp carries it (integer ns, sec + nanosec) read back as seconds."""
    return ns_to_s(s_to_ns(t_s))
