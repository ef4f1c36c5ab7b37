"""Many steps of an ensemble batch run as one compiled call: controller tick, rig step, record.

Pure module (no rclpy). What :func:`gastro_sim.ensemble_batch.run_ensemble`'s loop does for one
step, for a run of steps: hand the controller core the wire positions and the reference, tick
it (:func:`gastro_control.controllers.controller_tick_loops`, the core's own compiled tick),
record the step, and step the rigs (:func:`gastro_sim.step_kernel.step_loops`, the fused rig
step). Both are the very kernels the per-step loop calls one by one from Python; only the glue
between them is here: the per-channel sample times, the reference laid out once per member, the
recording. What the Python side still does per step, before the call and for a whole run of
steps at once: the step times, the message stamps, the reference samples (the reference is a
Python callable) and the safety core's and motion check's clocks (see
``ensemble_batch._run_compiled``).

Why: with 64 rigs a step's arithmetic is ~110 us, and the per-step loop spends as much again
calling it from Python (measured, ``bench/step_rate.py``). The per-step loop stays the
reference: ``test_run_kernel.py`` checks both give every recorded array bit for bit.

The call stops early, before step ``k``, and says why (:data:`STOP_NAMES`) when Python has to act
first: the dead-time queue is full (it grows it), the normals run out (it fetches more), the
state became non-finite or the controller refused its tick (it raises). It then calls again
from ``k``: the steps come out as if the loop had never stopped.
"""

from __future__ import annotations

import math

from gastro_sim.step_kernel import S_BAD_MEMBER, S_NOISE_USED

__all__ = [
    'KERNEL_NAMES',
    'R_CODE',
    'R_CONTROLLER_STATUS',
    'R_STOPPED_AT',
    'STOP_BAD_STATE',
    'STOP_CONTROLLER',
    'STOP_DONE',
    'STOP_NAMES',
    'STOP_NOISE',
    'STOP_RING',
    'run_loops',
]

#: why a call returned (``result[R_CODE]``)
STOP_DONE, STOP_RING, STOP_NOISE, STOP_BAD_STATE, STOP_CONTROLLER = range(5)
STOP_NAMES = ('done', 'dead-time queue full', 'normals used up', 'state not finite',
              'controller tick refused')
#: the result vector: the step it stopped before (the next to run), why, the controller's status
R_STOPPED_AT, R_CODE, R_CONTROLLER_STATUS = range(3)

# The kernels the loop calls, given to its compiled copy by
# :func:`gastro_description.kernels.with_globals`.
_tick = _step = None
#: the names :func:`run_loops` calls, and what each must be (compiled)
KERNEL_NAMES = {
    '_tick': "gastro_control.controllers.controller_tick_loops (one law's, compiled_tick)",
    '_step': 'gastro_sim.step_kernel.step_loops (bound to its kernels)',
}


def run_loops(start, stop, first_row, dt_s, substeps, normals_per_step, motion_enabled,
              t_s, stamp_s, follow, ref_position, ref_velocity, ref_acceleration,
              controller, rig_head, rig_middle, y, rig_tail, record, result):
    """Steps ``start`` .. ``stop - 1`` of a run (indices into the per-step inputs ``t_s``,
    ``stamp_s``, ``follow`` and the reference rows (steps, channels): one reference for every
    member); recorded at rows ``first_row + k`` of ``record``. Returns the plant state after.

    ``controller``: (controller_tick_loops' arguments from ``settings`` to ``line_since_s``, its
    ``out`` and ``flags``, and scratch arrays for the sample times and the three
    reference rows laid out per member (members x channels)). ``rig_head``, ``rig_middle``,
    ``rig_tail``: step_loops' arguments around the commands and around the plant state.
    ``record``: the time (steps,) and the reference, measured, true, force, pressure, vacuum
    and chamber arrays (members, steps, channels). ``result``: see ``R_*``.
    """
    (settings, params, vector, clock, gains, gain_index, law_params, law_state, last_error,
     last_time, rate_state, offset_n, line_state, line_since_s, out, flags, times, wide_position,
     wide_velocity, wide_acceleration) = controller
    (constants, member_rows, safety_f, safety_i, safety_params, estop, verdicts) = rig_head
    (samples_seen, valid, new_sample, not_latched, motion_constants, motion_area, motion_span,
     motion_floats, motion_integers, motion_latched, motion_fault, motion_newly, ring_t,
     ring_pv, ring, setpoints, line, line_wanted, line_switch_at, schedule, regulator_rate,
     available, stuck, extra_noise, failed, leak_rate) = rig_middle
    (rispa, scalar, fill, orifice, channel_of, inputs, sensed, next_conversion, sample_time,
     counts, sensor_rows, calibration, normals, x0, x1, last_measured, sos, zi_unit,
     filter_state, primed, published, wire, wire_available, status) = rig_tail
    (t_record, reference_record, measured_record, true_record, force_record, pressure_record,
     vacuum_record, chamber_record) = record
    members, channels = wire.shape
    size = members * channels
    chamber_start = y.shape[1] - channels
    result[R_CONTROLLER_STATUS] = 0
    for k in range(start, stop):
        result[R_STOPPED_AT] = k
        # what SimulatorEnsemble._fused_call sees to first, before this step's call
        if ring[1] == ring_t.shape[0]:
            result[R_CODE] = STOP_RING
            return y
        if status[S_NOISE_USED] + normals_per_step > normals.shape[1]:
            result[R_CODE] = STOP_NOISE
            return y
        stamp = stamp_s[k]
        for m in range(members):
            for c in range(channels):
                index = m * channels + c
                times[index] = stamp if wire_available[m, c] else math.nan
                wide_position[index] = ref_position[k, c]
                wide_velocity[index] = ref_velocity[k, c]
                wide_acceleration[index] = ref_acceleration[k, c]
        tick = _tick(stamp, True, False, 0.0, settings, params, vector, clock, gains,
                     gain_index, law_params, law_state, last_error, last_time, rate_state,
                     offset_n, line_state, line_since_s, wire.reshape(size), wide_position,
                     wide_velocity, wide_acceleration, times, out, flags)
        if tick != 0:
            result[R_CODE] = STOP_CONTROLLER
            result[R_CONTROLLER_STATUS] = tick
            return y
        row = first_row + k
        t_record[row] = t_s[k]
        for m in range(members):
            for c in range(channels):
                index = m * channels + c
                reference_record[m, row, c] = wide_position[index]
                measured_record[m, row, c] = wire[m, c]
                true_record[m, row, c] = y[m, sensed[c]]
                chamber_record[m, row, c] = y[m, chamber_start + c]
                force_record[m, row, c] = out[2, index]
                pressure_record[m, row, c] = out[0, index]
                vacuum_record[m, row, c] = out[1, index]
        y = _step(True, True, True, t_s[k], dt_s, substeps, follow[k], motion_enabled,
                  constants, member_rows, safety_f, safety_i, safety_params, estop, verdicts,
                  out[0].reshape((members, channels)), out[1].reshape((members, channels)),
                  samples_seen, valid, new_sample, not_latched, motion_constants,
                  motion_area, motion_span, motion_floats, motion_integers, motion_latched,
                  motion_fault, motion_newly, ring_t, ring_pv, ring, setpoints, line,
                  line_wanted, line_switch_at, schedule, regulator_rate, available, stuck,
                  extra_noise, failed, leak_rate, y, rispa, scalar, fill, orifice, channel_of,
                  inputs, sensed, next_conversion, sample_time, counts, sensor_rows,
                  calibration, normals, x0, x1, last_measured, sos, zi_unit, filter_state,
                  primed, published, wire, wire_available, status)
        if status[S_BAD_MEMBER] >= 0:
            result[R_CODE] = STOP_BAD_STATE
            return y
    result[R_STOPPED_AT] = stop
    result[R_CODE] = STOP_DONE
    return y
