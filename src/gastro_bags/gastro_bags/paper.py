"""The paper's published figures as data, for side-by-side tables (shared/DESIGN.md section 8).

Pure module. Table 4: sinusoid tracking (0.05 Hz, 4 mm amplitude, 6 mm offset) per controller,
per segment RMSE (mm) and control norm (the paper's unit-less "control norm"; its definition and
rate are not stated, so compare orders and rankings, not absolute values). Segment values are
the mean of 2 (PA), 2 (MA) and 3 (TA) RiSPAs; the "average of three segments" is the mean of the
three segment values. The sawtooth RMSE is the text's (one figure per controller). Fig. 10 is a
bar chart without printed numbers: only its finding is recorded.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

__all__ = [
    'ADMITTANCE_ANCHOR',
    'FOOD_VOLUMES_ML',
    'HUMAN_MRI',
    'LUMEN_VOLUME_ML',
    'PAPER_CONTROLLERS',
    'SAWTOOTH_RMSE_MM',
    'TABLE4',
    'ContactAnchor',
    'PaperRow',
    'controller_key',
]


@dataclass(frozen=True)
class PaperRow:
    """One controller's row of Table 4."""

    controller: str
    mean_rmse_mm: float
    mean_control_norm: float
    segment_rmse_mm: Mapping[str, float]
    segment_control_norm: Mapping[str, float]


TABLE4: Mapping[str, PaperRow] = {
    'fl': PaperRow('FL', 1.26, 506.86, {'pa': 0.69, 'ma': 1.17, 'ta': 1.94},
                   {'pa': 334.88, 'ma': 597.91, 'ta': 587.79}),
    'fh_sdre': PaperRow('FH-SDRE', 0.80, 411.39, {'pa': 0.64, 'ma': 0.98, 'ta': 0.77},
                        {'pa': 298.72, 'ma': 483.74, 'ta': 451.71}),
    'pd': PaperRow('PD', 2.10, 257.73, {'pa': 0.64, 'ma': 1.36, 'ta': 4.49},
                   {'pa': 135.04, 'ma': 293.11, 'ta': 345.06}),
}
PAPER_CONTROLLERS = tuple(TABLE4)
#: sawtooth of the same frequency and amplitude (text after Fig. 9), mean RMSE in mm
SAWTOOTH_RMSE_MM: Mapping[str, float] = {'fh_sdre': 0.79, 'fl': 1.41, 'pd': 1.92}
#: food content experiment (Fig. 10): honey-like balloons in the ~335.5 ml lumen; every
#: controller raised its effort with the volume and kept tracking (mean of ten repeats).
FOOD_VOLUMES_ML = (40.0, 60.0, 80.0)
LUMEN_VOLUME_ML = 335.5
#: human antral contraction waves (MRI, Kwiatek 2006; another study in brackets in the docs)
HUMAN_MRI: Mapping[str, float] = {
    'period_s': 23.0, 'period_sd_s': 2.0, 'speed_m_s': 0.0027, 'amplitude_m': 0.007,
    'occlusion_pct': 58.0,
}

_ALIASES = {'fh-sdre': 'fh_sdre', 'fhsdre': 'fh_sdre', 'sdre': 'fh_sdre', 'fh_sdre': 'fh_sdre',
            'fl': 'fl', 'fl_lqr': 'fl', 'fl-lqr': 'fl', 'feedback_linearization': 'fl',
            'pd': 'pd'}


def controller_key(name: str) -> str:
    """The paper's key for a controller name as gastro writes it ('fh_sdre', 'FH-SDRE', ...)."""
    return _ALIASES.get(name.strip().lower(), name.strip().lower())


@dataclass(frozen=True)
class ContactAnchor:
    """A published contact result: changes (%) against the same law without admittance."""

    source: str
    mean_force_change_pct: tuple[float, float]
    time_above_change_pct: tuple[float, float]

    def text(self) -> str:
        (f0, f1), (t0, t1) = self.mean_force_change_pct, self.time_above_change_pct
        return (f'anchor ({self.source}): mean contact force {f0:+g}..{f1:+g} %, '
                f'time above the threshold {t0:+g}..{t1:+g} %')


#: the anchor of issue 27: the same group's follow-up (Soft Robotics 2025, "admittance-controlled
#: FT-SDRE"), on an irregular gelatin sample, a regular gelatin sample and an air-filled latex
#: balloon, against the same FT-SDRE without admittance (no tracking figure published)
ADMITTANCE_ANCHOR = ContactAnchor(source='Soft Robotics 2025, admittance FT-SDRE against FT-SDRE',
                                  mean_force_change_pct=(-38.0, -11.0),
                                  time_above_change_pct=(-39.0, -35.0))
