"""The simulated VCNL4040: true displacement -> counts -> the rig's calibration -> metres (pure).

The true counts curve (``counts = ambient + (gain / (x - offset)) ** exponent``) differs a little
from the fitted calibration in rig.yaml, the way a real sensor differs from its fit: the error
this leaves is systematic, position-dependent and of the order of 0.1 mm, as on the rig. Counts are
integers (quantisation), clipped to the 16-bit range, with read noise plus shot-like noise.
"""

from __future__ import annotations

import numpy as np

from gastro_description.calibration import Calibration, counts_to_displacement_m
from gastro_sim.config import SensorConfig

__all__ = ['SensorModel']


class SensorModel:
    """Counts from displacement for one kind of sensor, and back through each channel's fit."""

    def __init__(self, config: SensorConfig, calibrations: tuple[Calibration, ...]) -> None:
        self.config = config
        self.calibrations = calibrations

    def true_counts(self, displacement_m: np.ndarray) -> np.ndarray:
        """Noise-free counts (real-valued) of the true curve."""
        cfg = self.config
        distance = np.maximum(np.asarray(displacement_m, dtype=float) - cfg.offset_m, 1e-6)
        return cfg.ambient_counts + (cfg.gain / distance) ** cfg.exponent

    def read(self, displacement_m: np.ndarray, rng: np.random.Generator,
             extra_noise_counts: np.ndarray) -> np.ndarray:
        """Integer counts as the chip reports them: noisy, quantised, clipped to its range."""
        ideal = self.true_counts(displacement_m)
        sd = self.config.noise_counts + self.config.noise_fraction * ideal + extra_noise_counts
        noisy = ideal + sd * rng.standard_normal(ideal.shape)
        return np.clip(np.rint(noisy), 0, self.config.counts_max)

    def to_displacement_m(self, counts: np.ndarray) -> np.ndarray:
        """What the rig's calibration makes of the counts (NaN where its curve is undefined)."""
        return counts_to_displacement_m(self.calibrations, counts)
