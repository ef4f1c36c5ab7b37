"""The simulated sensors' conversions of one integration step, element by element (pure).

:func:`convert_loops` is the one source of what the simulator's sensors convert (the VCNL4040's
counts curve and noise, as :class:`gastro_sim.sensor.SensorModel`, and the ``inverse_sqrt``
calibration): :class:`gastro_sim.ensemble.SimulatorEnsemble` calls it (compiled when numba is
there, else interpreted) and the fused step (:mod:`gastro_sim.step_kernel`) compiles it in.
"""

from __future__ import annotations

import numpy as np

__all__ = ['compiled_convert', 'convert_loops']


def convert_loops(t_start: float, t_end: float, tolerance_s: float, period_s: float,
                  x0: np.ndarray, x1: np.ndarray, next_conversion: np.ndarray,
                  sample_time: np.ndarray, counts: np.ndarray, sensor: np.ndarray,
                  extra_noise: np.ndarray, stuck: np.ndarray, cal_offset: np.ndarray,
                  cal_gain: np.ndarray, cal_ambient: np.ndarray, normals: np.ndarray,
                  used: int, calibrate: bool, measured: np.ndarray) -> int:
    """The sensor conversions of one integration step, element by element: the one source of
    what the ensemble and the fused step convert (``_read``'s arithmetic, and the
    ``inverse_sqrt`` calibration when ``calibrate``).

    Updates ``next_conversion``, ``sample_time`` and ``counts`` in place, writes the calibrated
    ``measured`` (when ``calibrate``) and returns how many normals of ``normals``
    (members, ...) are used up. ``sensor`` rows: offset, gain, exponent, ambient, noise, noise
    fraction, counts max (each per member).
    """
    members, channels = x0.shape
    span = t_end - t_start
    limit = t_end + tolerance_s
    due = np.zeros(channels, dtype=np.bool_)
    when = np.empty(channels)
    while next_conversion.min() <= limit:
        for j in range(channels):
            due[j] = next_conversion[j] <= limit
            when[j] = next_conversion[j] if due[j] else t_end
        for m in range(members):
            offset, gain, exponent = sensor[0, m], sensor[1, m], sensor[2, m]
            ambient, noise, fraction, top = sensor[3, m], sensor[4, m], sensor[5, m], sensor[6, m]
            for j in range(channels):
                if not due[j] or stuck[j]:
                    continue            # its normal is used up all the same (the stream)
                x = x0[m, j] + (x1[m, j] - x0[m, j]) * (when[j] - t_start) / span
                distance = max(x - offset, 1e-6)
                ideal = ambient + (gain / distance) ** exponent
                sd = noise + fraction * ideal + extra_noise[j]
                noisy = ideal + sd * normals[m, used + j]
                counts[m, j] = min(max(np.rint(noisy), 0.0), top)
        used += channels
        for j in range(channels):
            if due[j]:
                sample_time[j] = when[j]
                next_conversion[j] = next_conversion[j] + period_s
    if not calibrate:
        return used
    for m in range(members):
        for j in range(channels):
            signal = counts[m, j] - cal_ambient[j]
            if signal > 0.0:
                measured[m, j] = cal_offset[j] + cal_gain[j] / np.sqrt(signal)
            else:
                measured[m, j] = np.nan
    return used


def _compile_convert():
    from gastro_sim.fast_plant import compiled
    if not compiled():                   # numba off or not installed: the numpy path
        return None
    import numba
    convert = numba.njit(cache=True, fastmath=False, error_model='numpy')(convert_loops)
    # loaded at import, as the plant step (gastro_sim.fast_plant)
    convert.compile('i8(f8, f8, f8, f8, f8[:, ::1], f8[:, ::1], f8[::1], f8[::1], f8[:, ::1], '
                    'f8[:, ::1], f8[::1], b1[::1], f8[::1], f8[::1], f8[::1], f8[:, ::1], i8, '
                    'b1, f8[:, ::1])')
    return convert


_CONVERT = _compile_convert()


def compiled_convert():
    """The compiled :func:`convert_loops` (None when the kernels are off)."""
    return _CONVERT
