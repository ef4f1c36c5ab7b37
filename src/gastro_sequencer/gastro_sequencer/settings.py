"""The sequencer's settings (the node's parameters) and the reference source they describe.

Pure module (no rclpy). A preset gives every wave value; a parameter set to a negative number
(the default, -1) takes the preset's value, any other value overrides it. ``wave`` empty means
the preset's shape, or the recording when ``csv_file`` is set; a set ``csv_file`` is always
validated, even while a sinusoid or sawtooth plays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gastro_description.rig import Rig
from gastro_sequencer.presets import PRESETS, preset
from gastro_sequencer.recorded import (
    EndMode,
    RecordedTrajectory,
    RecordedTrajectoryError,
    load_recorded_csv,
)
from gastro_sequencer.waves import (
    TravellingWave,
    WaveError,
    WaveShape,
    WaveSpec,
    lags_from_segments,
    lags_from_speed,
)

__all__ = [
    'FROM_PRESET',
    'RECORDED',
    'SettingsError',
    'SequencerSettings',
    'build_source',
]

#: parameter value meaning "the preset's value".
FROM_PRESET = -1.0
RECORDED = 'recorded'
WAVES = ('', WaveShape.SINUSOID.value, WaveShape.SAWTOOTH.value, RECORDED)


class SettingsError(ValueError):
    """A setting that does not make a playable reference: names the parameter and the problem."""

    def __init__(self, parameter: str, problem: str) -> None:
        self.parameter = parameter
        self.problem = problem
        super().__init__(f'parameter {parameter}: {problem}')


@dataclass(frozen=True)
class SequencerSettings:
    """What the reference is (the wave parameters of the node)."""

    preset: str = 'paper'
    wave: str = ''
    frequency_hz: float = FROM_PRESET
    amplitude_m: float = FROM_PRESET
    offset_m: float = FROM_PRESET
    wave_speed_m_s: float = FROM_PRESET
    segment_lags_s: tuple[float, ...] = ()
    sawtooth_edge_s: float = 0.5
    csv_file: str = ''
    csv_end: str = EndMode.HOLD.value
    wave_established: bool = False

    def effective_wave(self) -> str:
        if self.wave:
            return self.wave
        return RECORDED if self.csv_file else preset(self.preset).shape.value

    def resolved(self, name: str) -> float:
        """A wave value after applying the preset (for display and for building the wave)."""
        value = float(getattr(self, name))
        if math.isnan(value):
            raise SettingsError(name, 'must be a number, got NaN')
        return getattr(preset(self.preset), name) if value < 0.0 else value


def build_source(rig: Rig, settings: SequencerSettings) -> TravellingWave | RecordedTrajectory:
    """The reference source the settings describe on ``rig``, validated (course included)."""
    if settings.preset not in PRESETS:
        raise SettingsError('preset', f'unknown preset {settings.preset!r}; choose one of '
                            f'{", ".join(PRESETS)}')
    if settings.wave not in WAVES:
        raise SettingsError('wave', f'must be one of {", ".join(repr(w) for w in WAVES)}, '
                            f'got {settings.wave!r}')
    wave = settings.effective_wave()
    for name in ('frequency_hz', 'amplitude_m', 'offset_m', 'wave_speed_m_s',
                 'sawtooth_edge_s'):
        if not math.isfinite(getattr(settings, name)):
            raise SettingsError(name, f'must be finite, got {getattr(settings, name)!r}')
    lags = _lags(rig, settings)
    if settings.csv_end not in (mode.value for mode in EndMode):
        raise SettingsError('csv_end', f"must be 'hold' or 'loop', got {settings.csv_end!r}")
    recording = None
    if settings.csv_file:
        # validated whenever set, even while another wave plays: a bad file is refused at once
        try:
            recording = load_recorded_csv(settings.csv_file, rig=rig, lags_s=lags,
                                          end=settings.csv_end)
        except RecordedTrajectoryError as exc:
            raise SettingsError('csv_file', str(exc)) from None
    if wave == RECORDED:
        if recording is None:
            raise SettingsError('csv_file', "wave 'recorded' needs a csv_file")
        return recording
    if settings.sawtooth_edge_s < 0.0:
        raise SettingsError('sawtooth_edge_s', f'must be >= 0, got {settings.sawtooth_edge_s}')
    frequency = settings.resolved('frequency_hz')
    if frequency == 0.0:
        raise SettingsError('frequency_hz', 'must be > 0 (negative: the preset\'s)')
    amplitude = settings.resolved('amplitude_m')
    offset = settings.resolved('offset_m')
    try:
        spec = WaveSpec(WaveShape(wave), frequency, amplitude, offset,
                        settings.sawtooth_edge_s if wave == WaveShape.SAWTOOTH.value else 0.0)
    except WaveError as exc:
        raise SettingsError('sawtooth_edge_s' if 'edge' in str(exc) else 'frequency_hz',
                            str(exc)) from None
    try:
        spec.check_course(rig.course)
    except WaveError as exc:
        parameter = 'amplitude_m' if settings.amplitude_m >= 0.0 or settings.offset_m < 0.0 \
            else 'offset_m'
        raise SettingsError(parameter, str(exc)) from None
    if not isinstance(settings.wave_established, bool):
        raise SettingsError('wave_established',
                            f'must be true or false, got {settings.wave_established!r}')
    return TravellingWave(spec, rig.channel_names, lags, established=settings.wave_established)


def _lags(rig: Rig, settings: SequencerSettings) -> np.ndarray:
    if settings.segment_lags_s:
        try:
            return lags_from_segments(rig, settings.segment_lags_s)
        except WaveError as exc:
            raise SettingsError('segment_lags_s', str(exc)) from None
    speed = settings.resolved('wave_speed_m_s')
    if speed == 0.0:
        raise SettingsError('wave_speed_m_s', 'must be > 0 (negative: the preset\'s)')
    return lags_from_speed(rig, speed)
