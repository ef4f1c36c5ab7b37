"""Sensor calibration models: VCNL4040 proximity counts <-> bellows displacement.

Pure module (no rclpy). Counts are not linear in distance: the reflected LED power falls off
roughly with the square of the distance to the target, so the default family is

    ``inverse_sqrt``:  displacement_m = c0 + c1 / sqrt(counts - c2)

(c2: ambient/crosstalk counts, c1: sqrt of the optical gain, c0: offset of the sensor face from the
bellows' zero). ``polynomial`` (displacement_m = sum c_i * counts**i) is offered for sensors whose
curve does not follow the inverse-square law.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ['CALIBRATION_MODELS', 'Calibration', 'CalibrationError', 'counts_to_displacement_m']

#: model name -> number of coefficients it takes (None: any number >= 1).
CALIBRATION_MODELS: dict[str, int | None] = {'inverse_sqrt': 3, 'polynomial': None}


class CalibrationError(ValueError):
    """A calibration that cannot be built or evaluated."""


@dataclass(frozen=True)
class Calibration:
    """One sensor's counts -> displacement curve."""

    model: str
    coefficients: tuple[float, ...]

    def __post_init__(self) -> None:
        if self.model not in CALIBRATION_MODELS:
            known = ', '.join(sorted(CALIBRATION_MODELS))
            raise CalibrationError(f'unknown calibration model {self.model!r} (known: {known})')
        expected = CALIBRATION_MODELS[self.model]
        count = len(self.coefficients)
        if expected is not None and count != expected:
            raise CalibrationError(
                f'model {self.model!r} takes {expected} coefficients, got {count}')
        if count == 0:
            raise CalibrationError(f'model {self.model!r} needs at least one coefficient')
        if not all(math.isfinite(c) for c in self.coefficients):
            raise CalibrationError('calibration coefficients must be finite')
        if self.model == 'inverse_sqrt' and self.coefficients[1] == 0.0:
            raise CalibrationError('inverse_sqrt gain c1 must be non-zero')

    def counts_to_displacement_m(self, counts: float) -> float:
        """Displacement in m for a raw proximity reading; NaN where the curve is undefined."""
        return float(self.counts_to_displacement_array(counts))

    def counts_to_displacement_array(self, counts) -> np.ndarray:
        """The same curve on an array of readings (the simulator's and the nodes' one code)."""
        counts = np.asarray(counts, dtype=float)
        if self.model == 'inverse_sqrt':
            return _inverse_sqrt(counts, *self.coefficients)
        value = np.zeros_like(counts)
        for coefficient in reversed(self.coefficients):
            value = value * counts + coefficient
        return value

    def displacement_to_counts(self, displacement_m: float) -> float:
        """Inverse curve (counts a perfect sensor would read); for simulation and checks."""
        if self.model == 'inverse_sqrt':
            offset_m, gain, ambient_counts = self.coefficients
            distance = displacement_m - offset_m
            if distance * gain <= 0.0:
                return math.nan
            return ambient_counts + (gain / distance) ** 2
        raise CalibrationError(f'model {self.model!r} has no closed-form inverse')


def _inverse_sqrt(counts: np.ndarray, offset_m, gain, ambient_counts) -> np.ndarray:
    """c0 + c1 / sqrt(counts - c2), NaN where counts <= c2 (scalars or per-channel rows)."""
    signal = counts - ambient_counts
    defined = signal > 0.0
    return np.where(defined, offset_m + gain / np.sqrt(np.where(defined, signal, 1.0)), np.nan)


@functools.lru_cache(maxsize=64)
def _inverse_sqrt_rows(calibrations: tuple[Calibration, ...]):
    inverse = tuple(cal.model == 'inverse_sqrt' for cal in calibrations)
    rows = [cal.coefficients if is_inverse else (0.0, 1.0, 0.0)
            for cal, is_inverse in zip(calibrations, inverse)]
    offset_m, gain, ambient_counts = (np.array(column, dtype=float) for column in zip(*rows))
    for array in (offset_m, gain, ambient_counts):
        array.setflags(write=False)
    return inverse, offset_m, gain, ambient_counts


def counts_to_displacement_m(calibrations: Sequence[Calibration], counts) -> np.ndarray:
    """Each channel's curve on ``counts`` of shape (..., channels), all channels at once.

    The inverse_sqrt channels share one vectorised evaluation (per-channel coefficient rows, the
    same arithmetic as :meth:`Calibration.counts_to_displacement_array`); others go one by one.
    """
    counts = np.asarray(counts, dtype=float)
    if counts.shape[-1:] != (len(calibrations),):
        raise CalibrationError(f'counts must end with {len(calibrations)} channels, got shape '
                               f'{counts.shape}')
    inverse, offset_m, gain, ambient_counts = _inverse_sqrt_rows(tuple(calibrations))
    out = _inverse_sqrt(counts, offset_m, gain, ambient_counts)
    for j, (cal, is_inverse) in enumerate(zip(calibrations, inverse)):
        if not is_inverse:
            out[..., j] = cal.counts_to_displacement_array(counts[..., j])
    return out
