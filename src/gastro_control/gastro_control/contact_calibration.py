"""Free-motion calibration of the contact-force estimate (pure, no rclpy).

With the lumen empty the true contact force is 0, so whatever the estimate of
:mod:`gastro_control.contact_force` reads in a run of the wave is its own error. A lab records
such a run (the law it will use, the wave it will run, nothing in the lumen) and fits, per
channel, what the identified model got wrong along that wave: an offset, a stiffness, a
stiffening, a damping and a timing of the pressure path (:data:`FEATURES`, each through the
balance's own two low-pass stages, so the fit is linear and exact in the estimator). On the
identified simulated rig the error is a stiffness 12-18 % off along the wave (the
identification's steps and chirp do not hold the wave's shape) and a damping; the fit takes
the free-motion sd from 0.09-0.42 N to 0.02-0.05 N, also on a run of another law.

Honesty: the fit uses the first :data:`HELD_OUT_SHARE` of the run after ``skip_s``; the rest is
held out, and the stated residual sd of each channel is the larger of the held-out and the
fitted sd. What a free-motion run can never fix is the force scale (pressure and displacement
fix ``A / k``, never ``A``): the estimator keeps the rig file's ``health.area_uncertainty`` on
the contact force.

The calibration is a file of its own (``write_calibration`` / ``load_calibration``, YAML),
checked against the rig file's channels; ``contact_force_models(rig, calibration=...)`` applies
it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from gastro_control.channel_model import SensorFilter
from gastro_control.contact_force import FEATURES, ContactForceEstimator, ContactForceModel
from gastro_description.rig import Rig

__all__ = [
    'HELD_OUT_SHARE',
    'CalibrationError',
    'ChannelCalibration',
    'ContactCalibration',
    'calibrate',
    'load_calibration',
    'write_calibration',
]

#: the last share of the run (after ``skip_s``) that the fit does not see
HELD_OUT_SHARE = 0.3
#: the corrections' names in the file and in ContactForceModel, in FEATURES' order
_FIELDS = ('offset_correction_n', 'stiffness_correction_n_per_m',
           'stiffening_correction_n_per_m', 'damping_correction_ns_per_m',
           'timing_correction_s')
#: fewer fitted samples than this per channel is no calibration (5 s at 200 Hz)
_MIN_SAMPLES = 1000


class CalibrationError(ValueError):
    """A calibration record or file that cannot be used (named: key, file, channel)."""


@dataclass(frozen=True)
class ChannelCalibration:
    """One channel's corrections (see ``_FIELDS``' units) and what they leave (N)."""

    corrections: tuple[float, ...]
    residual_sd_n: float          # the larger of held-out and fitted sd after the corrections
    held_out_sd_n: float
    fit_sd_n: float
    uncorrected_sd_n: float       # the free-motion sd before (the whole fitted window)
    samples: int


@dataclass(frozen=True)
class ContactCalibration:
    """Per channel, by name; ``source`` says what run it came from."""

    channel_names: tuple[str, ...]
    channels: tuple[ChannelCalibration, ...]
    bandwidth_hz: float
    source: str = ''

    def model_fields(self, name: str) -> dict[str, object]:
        """The ContactForceModel fields of channel ``name`` ({} where not calibrated)."""
        if name not in self.channel_names:
            return {}
        found = self.channels[self.channel_names.index(name)]
        fields: dict[str, object] = dict(zip(_FIELDS, found.corrections))
        fields.update(calibrated=True, residual_sd_n=found.residual_sd_n)
        return fields


def calibrate(models: tuple[ContactForceModel, ...], channel_names: tuple[str, ...], *,
              t_s: np.ndarray, command_pa: np.ndarray, measured_m: np.ndarray,
              sensor: SensorFilter, bandwidth_hz: float = 2.0, skip_s: float = 5.0,
              source: str = '') -> ContactCalibration:
    """Fit each channel's corrections on a free-motion run (module doc).

    ``models``: the estimate's uncalibrated models (:func:`contact_force_models` of the rig),
    ``channel_names`` theirs.

    ``t_s`` (steps,), ``command_pa`` and ``measured_m`` (steps, channels, rig order): the
    signed command answering each measurement and the measured displacement (NaN: missing),
    as the recorder keeps them; the estimator is fed, as in the loop, each measurement with
    the command sent before it. Nothing may lie in the lumen during the run."""
    t = np.asarray(t_s, dtype=float)
    command = np.asarray(command_pa, dtype=float)
    measured = np.asarray(measured_m, dtype=float)
    count = len(models)
    if len(channel_names) != count:
        raise CalibrationError(f'{count} models for {len(channel_names)} channel names')
    if any(m.calibrated for m in models):
        raise CalibrationError('the models are calibrated already: calibrate the rig file\'s '
                               'own (contact_force_models without a calibration)')
    if t.ndim != 1 or command.shape != (t.size, count) or measured.shape != command.shape:
        raise CalibrationError(f'expected {count} channels over {t.size} steps, got commands '
                               f'{command.shape} and displacements {measured.shape}')
    if t.size < 3 or not np.all(np.diff(t) > 0.0):
        raise CalibrationError('the run\'s times must increase, with at least 3 steps')
    dt = float(np.median(np.diff(t)))
    estimator = ContactForceEstimator(models, nominal_dt_s=dt, sensor=sensor,
                                      bandwidth_hz=bandwidth_hz, track_features=True)
    forces = np.empty_like(measured)
    features = np.empty((t.size, count, len(FEATURES)))
    previous = np.zeros(count)
    for i in range(t.size):
        step = t[i] - t[i - 1] if i else dt
        forces[i] = estimator.update(float(t[i]), float(step), previous, measured[i]).force_n
        features[i] = estimator.features
        previous = np.where(np.isfinite(command[i]), command[i], 0.0)
    after = t >= t[0] + skip_s
    split = t[after][0] + (1.0 - HELD_OUT_SHARE) * (t[-1] - t[after][0]) if after.any() else 0.0
    channels = []
    for j, name in enumerate(channel_names):
        good = after & np.isfinite(forces[:, j]) & np.isfinite(features[:, j]).all(axis=1)
        fit = good & (t < split)
        held = good & (t >= split)
        if fit.sum() < _MIN_SAMPLES or held.sum() < _MIN_SAMPLES * HELD_OUT_SHARE:
            raise CalibrationError(f'channel {name}: {int(fit.sum())} samples to fit and '
                                   f'{int(held.sum())} held out; a calibration needs at least '
                                   f'{_MIN_SAMPLES} (run the wave longer)')
        # scaled columns: the features span N, m and m/s
        x, y = features[:, j], forces[:, j]
        scale = np.std(x[fit], axis=0)
        scale[0] = 1.0
        if not scale[1] > 0.0:
            raise CalibrationError(f'channel {name}: its ring did not move in the run: run '
                                   'the wave')
        # a feature that stays 0 has nothing to fit (a ring that never extends past neutral,
        # a pressure force that never moves): its correction stays 0
        used = scale > 0.0
        solution, *_ = np.linalg.lstsq(x[fit][:, used] / scale[used], y[fit], rcond=None)
        corrections = np.zeros(len(FEATURES))
        corrections[used] = solution / scale[used]
        residual = y - x @ corrections
        fit_sd = float(np.std(residual[fit]))
        held_sd = float(np.sqrt(np.mean(residual[held] ** 2)))
        channels.append(ChannelCalibration(
            corrections=tuple(float(value) for value in corrections),
            residual_sd_n=max(fit_sd, held_sd), held_out_sd_n=held_sd, fit_sd_n=fit_sd,
            uncorrected_sd_n=float(np.sqrt(np.mean(y[fit] ** 2))), samples=int(fit.sum())))
    return ContactCalibration(channel_names=tuple(channel_names), channels=tuple(channels),
                              bandwidth_hz=float(bandwidth_hz), source=source)


def write_calibration(calibration: ContactCalibration, path: str | Path) -> Path:
    """The calibration as YAML (one section per channel)."""
    out = Path(path)
    channels = {}
    for name, found in zip(calibration.channel_names, calibration.channels):
        entry = {key: float(value) for key, value in zip(_FIELDS, found.corrections)}
        entry.update(residual_sd_n=found.residual_sd_n, held_out_sd_n=found.held_out_sd_n,
                     fit_sd_n=found.fit_sd_n, uncorrected_sd_n=found.uncorrected_sd_n,
                     samples=found.samples)
        channels[name] = entry
    text = yaml.safe_dump({'contact_calibration': {
        'source': calibration.source, 'bandwidth_hz': calibration.bandwidth_hz,
        'channels': channels}}, sort_keys=False)
    out.write_text('# Free-motion calibration of the contact-force estimate '
                   '(gastro_control.contact_calibration, docs/contact.md)\n' + text,
                   encoding='utf-8')
    return out


def load_calibration(path: str | Path, rig: Rig) -> ContactCalibration:
    """Read a calibration file, checked against ``rig``'s channels (errors name key and file)."""
    source = Path(path)
    try:
        data = yaml.safe_load(source.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as error:
        raise CalibrationError(f'{source}: cannot read: {error}') from error
    root = data.get('contact_calibration') if isinstance(data, dict) else None
    if not isinstance(root, dict) or not isinstance(root.get('channels'), dict):
        raise CalibrationError(f'{source}: key contact_calibration.channels: missing')
    bandwidth = _number(root, 'bandwidth_hz', source, 'contact_calibration')
    names, channels = [], []
    for name, entry in root['channels'].items():
        where = f'contact_calibration.channels.{name}'
        if name not in rig.channel_names:
            raise CalibrationError(f'{source}: key {where}: no such channel in the rig file '
                                   f'{rig.source}')
        if not isinstance(entry, dict):
            raise CalibrationError(f'{source}: key {where}: expected a mapping')
        corrections = tuple(_number(entry, key, source, where) for key in _FIELDS)
        residual = _number(entry, 'residual_sd_n', source, where)
        if residual <= 0.0:
            raise CalibrationError(f'{source}: key {where}.residual_sd_n: must be > 0 N, got '
                                   f'{residual!r}')
        names.append(name)
        channels.append(ChannelCalibration(
            corrections=corrections, residual_sd_n=residual,
            held_out_sd_n=_number(entry, 'held_out_sd_n', source, where),
            fit_sd_n=_number(entry, 'fit_sd_n', source, where),
            uncorrected_sd_n=_number(entry, 'uncorrected_sd_n', source, where),
            samples=int(_number(entry, 'samples', source, where))))
    return ContactCalibration(channel_names=tuple(names), channels=tuple(channels),
                              bandwidth_hz=bandwidth, source=str(root.get('source', '')))


def _number(entry: dict, key: str, source: Path, where: str) -> float:
    value = entry.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CalibrationError(f'{source}: key {where}.{key}: expected a finite number, got '
                               f'{value!r}')
    return float(value)
