"""The simulated rig's whole step as one compiled call: the rig's kernels composed (pure).

What :class:`gastro_sim.ensemble.SimulatorEnsemble` does in ``command`` and ``advance``, on the
same state arrays and in the same order, by calling the very kernels the rig and the simulator
run one by one: gastro_actuation's safety rules (:mod:`~gastro_actuation.safety_kernel`) and
motion check (:func:`~gastro_actuation.motion_check.motion_check_loops`), the plant step
(:func:`~gastro_sim.fast_plant.ros2_step_members_loops`), the sensor conversions
(:func:`~gastro_sim.sensor_conversion.convert_loops`) and gastro_sensors' low-pass
(:func:`~gastro_sensors.filters.lowpass_loops`). Only the glue between them is written here:
the regulators' set-points, the dead-time queue, the solenoids' switching, the plant's inputs,
what the motion check is handed, and the next step's wire positions, each the element-by-element
form of the ensemble's (and the safety core's) numpy expressions.

Why one call: stepped piece by piece from Python, one 5 ms step of one rig costs ~100 us of
interpreter and dispatch around ~10 us of arithmetic (measured, ``bench/step_rate.py``). The
numpy path stays the reference: ``test_step_kernel.py`` checks both give every state array bit
for bit, faults, refusals, the watchdog and the motion latch included.

Used when numba is installed and wanted (``GASTRO_NUMBA=0`` turns it off with every other
kernel) and the rig-like effects are off (their signal paths run in numpy).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from gastro_actuation.safety_kernel import (
    F_APPLIED,
    F_DISPLACEMENT_M,
    F_DISPLACEMENT_T,
    F_OUT_P,
    F_OUT_V,
    I_LINE_IS_PRESSURE,
    I_SAMPLES,
    P_DISPLACEMENT_TIMEOUT,
    TIME_EPS_S,
)
from gastro_description import kernels

__all__ = [
    'C_DEAD_TIME',
    'C_FAILURE_MODE',
    'C_FILTER_ON',
    'C_MOTION_ON',
    'C_PERIOD',
    'C_SWITCH_TIME',
    'C_TOLERANCE',
    'CONSTANTS',
    'FAILURE_MODES',
    'M_PRESSURE_MIN',
    'M_PRESSURE_SUPPLY',
    'M_RESOLUTION',
    'M_VACUUM_MIN',
    'M_VACUUM_SUPPLY',
    'MEMBER_ROWS',
    'PARTS',
    'S_BAD_MEMBER',
    'S_BAD_SUBSTEP',
    'S_NOISE_USED',
    'apply_due_events_loops',
    'drop_stale_cache',
    'part_sources',
    'KERNEL_NAMES',
    'step_loops',
]

# the constants vector (one per ensemble)
(C_TOLERANCE, C_DEAD_TIME, C_SWITCH_TIME, C_PERIOD, C_FAILURE_MODE, C_MOTION_ON,
 C_FILTER_ON) = range(7)
CONSTANTS = 7
# the regulators' rows (members,): PWM resolution, lower ends, supplies
M_RESOLUTION, M_PRESSURE_MIN, M_VACUUM_MIN, M_PRESSURE_SUPPLY, M_VACUUM_SUPPLY = range(5)
MEMBER_ROWS = 5
# the status vector the step returns through: normals used, first non-finite member, its substep
S_NOISE_USED, S_BAD_MEMBER, S_BAD_SUBSTEP = range(3)
#: ``Faults.regulator_failure_mode`` as the constant ``C_FAILURE_MODE`` codes it
FAILURE_MODES = ('stuck', 'vent', 'supply')


def apply_due_events_loops(due, ring_t, ring_pv, ring, setpoints, line, line_wanted,
                     line_switch_at, schedule):
    """SimulatorEnsemble._apply_due_events without the rig-like switching transient."""
    capacity = ring_t.shape[0]
    while ring[1] > 0 and ring_t[ring[0]] <= due:
        setpoints[0] = ring_pv[ring[0], 0]
        setpoints[1] = ring_pv[ring[0], 1]
        ring[0] = (ring[0] + 1) % capacity
        ring[1] -= 1
    if due < schedule[0]:
        return
    members, channels = line.shape
    earliest = math.inf
    for m in range(members):
        for c in range(channels):
            if line_switch_at[m, c] <= due:
                line[m, c] = line_wanted[m, c]
                line_switch_at[m, c] = math.inf
            earliest = min(earliest, line_switch_at[m, c])
    schedule[0] = earliest


# The kernels the step calls, given to its compiled copy by
# :func:`gastro_description.kernels.with_globals` (see :data:`KERNEL_NAMES`).
_submit_pairs = _submit_displacements = _motion_check = _tick = None
_plant_step = _convert = _lowpass = _apply_due_events = None
#: the names :func:`step_loops` calls, and what each must be (compiled)
KERNEL_NAMES = {
    '_submit_pairs': 'gastro_actuation.safety_kernel.submit_pairs_loops',
    '_submit_displacements': 'gastro_actuation.safety_kernel.submit_displacements_loops',
    '_motion_check': 'gastro_actuation.motion_check.motion_check_loops',
    '_tick': 'gastro_actuation.safety_kernel.tick_loops',
    '_plant_step': 'gastro_sim.fast_plant.ros2_step_members_loops',
    '_convert': 'gastro_sim.sensor_conversion.convert_loops',
    '_lowpass': 'gastro_sensors.filters.lowpass_loops',
    '_apply_due_events': 'apply_due_events_loops (this module)',
}


def step_loops(submit, actuate, advance, t_s, dt_s, substeps, follow, motion_enabled,
               constants, member_rows,
               safety_f, safety_i, safety_params, estop, verdicts, pressure_cmd,
               vacuum_cmd, samples_seen, valid, new_sample,
               not_latched, motion_constants, motion_area, motion_span, motion_floats,
               motion_integers, motion_latched, motion_fault, motion_newly,
               ring_t, ring_pv, ring, setpoints, line, line_wanted, line_switch_at,
               schedule, regulator_rate, available, stuck, extra_noise, failed, leak_rate,
               y, rispa, scalar, fill, orifice, channel_of, inputs,
               sensed, next_conversion, sample_time, counts, sensor_rows, calibration,
               normals, x0, x1, last_measured,
               sos, zi_unit, filter_state, primed, published, wire, wire_available, status):
    """One call of ``command`` (``submit`` and ``actuate``) and/or ``advance``
    (``advance``; ``actuate`` too when no command came at ``t_s``) of every member.

    Returns the plant state after it (a new array, as the plant step makes one);
    ``status``: normals used (in), normals used (out), and the first member whose state
    became non-finite and at which substep (-1: none; the step stops there).
    """
    members, channels = pressure_cmd.shape
    tolerance = constants[C_TOLERANCE]
    if submit:
        _submit_pairs(safety_f, safety_i, safety_params, t_s, pressure_cmd, vacuum_cmd,
                     estop, verdicts)
    if actuate:
        # what the sensors publish, as the actuation node receives it (Range: float32): the
        # wire positions the last advance (or fault change) left
        _submit_displacements(safety_f, safety_i, t_s, wire, wire_available)
        latched = not_latched
        if constants[C_MOTION_ON] != 0.0:
            timeout = safety_params[P_DISPLACEMENT_TIMEOUT] + TIME_EPS_S
            for m in range(members):
                for c in range(channels):
                    stamp = safety_f[F_DISPLACEMENT_T, m, c]
                    valid[m, c] = not math.isnan(stamp) and t_s - stamp <= timeout
                    samples = safety_i[I_SAMPLES, m, c]
                    new_sample[m, c] = samples != samples_seen[m, c]
                    samples_seen[m, c] = samples
            size = members * channels
            _motion_check(t_s, follow, motion_enabled, motion_constants, motion_area,
                         motion_span, safety_f[F_APPLIED].reshape(size),
                         safety_f[F_DISPLACEMENT_M].reshape(size), valid.reshape(size),
                         new_sample.reshape(size), motion_floats, motion_integers,
                         motion_latched, motion_fault, motion_newly)
            latched = motion_latched.reshape((members, channels))
        _tick(safety_f, safety_i, safety_params, t_s, estop, latched)
        # regulator_setpoints, then the dead-time queue and the solenoids
        capacity = ring_t.shape[0]
        slot = (ring[0] + ring[1]) % capacity
        ring_t[slot] = t_s + constants[C_DEAD_TIME]
        ring[1] += 1
        switch_at = t_s + constants[C_SWITCH_TIME]
        changed = False
        for m in range(members):
            resolution = member_rows[M_RESOLUTION, m]
            for c in range(channels):
                pressure = safety_f[F_OUT_P, m, c]
                vacuum = safety_f[F_OUT_V, m, c]
                if resolution > 0.0:
                    pressure = np.rint(pressure / resolution) * resolution
                    vacuum = np.rint(vacuum / resolution) * resolution
                if pressure < member_rows[M_PRESSURE_MIN, m]:
                    pressure = 0.0
                else:
                    pressure = min(pressure, member_rows[M_PRESSURE_SUPPLY, m])
                if vacuum > member_rows[M_VACUUM_MIN, m]:
                    vacuum = 0.0
                else:
                    vacuum = max(vacuum, member_rows[M_VACUUM_SUPPLY, m])
                ring_pv[slot, 0, m, c] = pressure
                ring_pv[slot, 1, m, c] = vacuum
                wanted = safety_i[I_LINE_IS_PRESSURE, m, c] == 1
                if wanted != line_wanted[m, c]:
                    line_switch_at[m, c] = switch_at
                    line_wanted[m, c] = wanted
                    changed = True
        if changed:
            earliest = math.inf
            for m in range(members):
                for c in range(channels):
                    earliest = min(earliest, line_switch_at[m, c])
            schedule[0] = earliest
    if not advance:
        return y
    h = dt_s / substeps
    mode = constants[C_FAILURE_MODE]
    used = status[S_NOISE_USED]
    status[S_BAD_MEMBER] = -1
    for k in range(substeps):
        t_start = t_s + k * h
        _apply_due_events(t_start + tolerance, ring_t, ring_pv, ring, setpoints, line,
                         line_wanted, line_switch_at, schedule)
        for m in range(members):
            for c in range(channels):
                setpoint, setpoint_vac = setpoints[0, m, c], setpoints[1, m, c]
                rate_p = rate_v = regulator_rate[m, c]
                if failed[c]:
                    if mode == 0.0:
                        rate_p = rate_v = 0.0
                    elif mode == 1.0:
                        setpoint = setpoint_vac = 0.0
                    else:
                        setpoint = member_rows[M_PRESSURE_SUPPLY, m]
                        setpoint_vac = member_rows[M_VACUUM_SUPPLY, m]
                inputs[0, m, c] = setpoint
                inputs[1, m, c] = setpoint_vac
                inputs[2, m, c] = rate_p
                inputs[3, m, c] = rate_v
                inputs[4, m, c] = 1.0 if line[m, c] else 0.0
                inputs[5, m, c] = leak_rate[c]
        y_start = y
        y = _plant_step(y_start, h, rispa, scalar, fill, orifice, channel_of, inputs)
        for m in range(members):
            finite = True
            for q in range(y.shape[1]):
                if not math.isfinite(y[m, q]):
                    finite = False
                    break
            if not finite:
                status[S_BAD_MEMBER] = m
                status[S_BAD_SUBSTEP] = k
                status[S_NOISE_USED] = used
                return y
        t_end = t_start + h
        if schedule[1] <= t_end + tolerance:
            for m in range(members):
                for c in range(channels):
                    x0[m, c] = y_start[m, sensed[c]]
                    x1[m, c] = y[m, sensed[c]]
            used = _convert(t_start, t_end, tolerance, constants[C_PERIOD], x0, x1,
                           next_conversion, sample_time, counts, sensor_rows, extra_noise,
                           stuck, calibration[0], calibration[1], calibration[2], normals,
                           used, True, last_measured)
            earliest = math.inf
            for c in range(channels):
                earliest = min(earliest, next_conversion[c])
            schedule[1] = earliest
    status[S_NOISE_USED] = used
    _apply_due_events(t_s + dt_s + tolerance, ring_t, ring_pv, ring, setpoints, line,
                     line_wanted, line_switch_at, schedule)
    size = members * channels
    if constants[C_FILTER_ON] != 0.0:
        _lowpass(sos, zi_unit, last_measured.reshape(size), filter_state, primed,
                published.reshape(size))
    else:
        for m in range(members):
            for c in range(channels):
                published[m, c] = last_measured[m, c]
    # what the next step's controller reads (SimulatorEnsemble.wire_positions)
    for m in range(members):
        for c in range(channels):
            value = published[m, c]
            seen = available[c] and math.isfinite(value)
            wire_available[m, c] = seen
            wire[m, c] = np.float64(np.float32(value if seen else math.nan))
    return y



#: the modules whose kernels the fused step compiles in (numba's cache of a function looks only
#: at its own file's stamp: a change in these must not leave a stale fused step behind)
PARTS = ('gastro_actuation.safety_kernel', 'gastro_actuation.motion_check',
         'gastro_sim.fast_plant', 'gastro_sim.plant_kernel', 'gastro_sim.sensor_conversion',
         'gastro_sensors.filters',
         'gastro_description.bellows', __name__)


def part_sources(modules: Sequence[str] = PARTS) -> list[Path]:
    """The source files of ``modules`` (those imported)."""
    return [Path(module.__file__) for module in map(sys.modules.get, modules)
            if module is not None and getattr(module, '__file__', None)]


def drop_stale_cache(dispatcher, *, sources: Sequence[Path] | None = None) -> bool:
    """Empty ``dispatcher``'s on-disk cache when a source it compiles in (default: the modules
    of :data:`PARTS`) changed after the cache was written
    (:func:`gastro_description.kernels.drop_stale_cache`). Returns whether it did."""
    return kernels.drop_stale_cache(dispatcher, sources=part_sources() if sources is None
                                    else sources)
