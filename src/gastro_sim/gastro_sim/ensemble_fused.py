"""The simulator ensemble's fused step: each step as one compiled call (pure).

:class:`FusedStep` is the part of :class:`gastro_sim.ensemble.SimulatorEnsemble` that runs a
``command``, an ``advance`` or a ``step`` as one call of :func:`gastro_sim.step_kernel.step_loops`
bound to the rig's compiled kernels (:func:`fused_step`), and hands a compiled caller
(:mod:`gastro_sim.run_kernel`) the state arguments to step the ensemble itself
(:meth:`FusedStep.fused_run_arguments`, :meth:`FusedStep.fused_done`). It works on the
ensemble's own state arrays (set up by SimulatorEnsemble's ``__init__``): a mixin, not an
object of its own, so that the state has one owner.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from gastro_actuation import safety_kernel
from gastro_description.rig import Rig
from gastro_sim import step_kernel
from gastro_sim.config import SimConfig
from gastro_sim.ensemble_types import TIME_TOLERANCE_S, EnsembleError
from gastro_sim.sensor_conversion import compiled_convert

__all__ = ['FusedStep', 'fused_possible', 'fused_step']


class FusedStep:
    """SimulatorEnsemble's fused step (see the module docstring)."""

    def _init_fused(self, fused: bool | None, members: int, channels: int) -> None:
        """Whether steps run as one compiled call (:mod:`gastro_sim.step_kernel`), and its
        constant arguments and scratch arrays."""
        motion = self.safety.motion_check
        lowpass = self._lowpass
        possible = (fused_possible(self.rig, self.configs)
                    and (lowpass is None or lowpass.compiled)
                    and (motion is None or motion.compiled))
        if fused and not possible:
            raise EnsembleError(
                'fused=True, but the fused step cannot run here: it needs the compiled kernels '
                '(numba installed, GASTRO_NUMBA not 0), every calibration inverse_sqrt and the '
                'rig-like effects off and no contact sample')
        self.fused = possible if fused is None else bool(fused)
        if not self.fused:
            return
        shape = (members, channels)
        regulators = self.regulators
        self._fused_members = np.ascontiguousarray(np.concatenate([
            regulators.command_resolution_pa, regulators.pressure_regulator_min_pa,
            regulators.vacuum_regulator_min_pa, regulators.pressure_supply_pa,
            regulators.vacuum_supply_pa], axis=1).T)
        self._fused_calibration = np.ascontiguousarray(np.stack(self._inverse_sqrt_rows))
        self._fused_scratch = tuple(np.zeros(shape, dtype=dtype) for dtype in (
            bool, bool, bool, float, float))
        self._fused_status = np.zeros(3, dtype=np.int64)
        self._no_commands = np.zeros(shape)
        self._fused_dt_s = math.nan
        if motion is None:
            self._fused_motion = (np.zeros(0), np.zeros(0), np.zeros(0), np.zeros((0, 0)),
                                  np.zeros((0, 0), dtype=np.int64), np.zeros(0, dtype=bool),
                                  np.zeros(0, dtype=np.int8), np.zeros(0, dtype=bool))
        else:
            self._fused_motion = (*motion.kernel_arguments(),
                                  np.zeros(members * channels, dtype=bool))
        if lowpass is None:
            self._fused_sos = np.zeros((0, 6))
            self._fused_zi = np.zeros((0, 2))
            # the filter's state arguments when there is none (the kernel does not touch them)
            self._fused_no_filter = (np.zeros((0, 0, 2)), np.zeros(0, dtype=bool))
        else:
            self._fused_sos = np.ascontiguousarray(lowpass.sos)
            self._fused_zi = np.ascontiguousarray(lowpass.zi_unit)
        self._fused_faults()

    def _fused_faults(self) -> None:
        """The constants that depend on the faults (set again by :meth:`set_faults`)."""
        masks = self._masks
        self._fused_constants = np.array([
            TIME_TOLERANCE_S, self._dead_time_s, self._switch_time_s, self._period_s,
            float(step_kernel.FAILURE_MODES.index(self._faults.regulator_failure_mode)),
            0.0 if self.safety.motion_check is None else 1.0,
            0.0 if self._lowpass is None else 1.0])
        self._fused_masks = tuple(np.ascontiguousarray(masks[name], dtype=dtype) for name, dtype
                                  in (('available', bool), ('stuck', bool),
                                      ('extra_noise', float), ('regulator_failure', bool),
                                      ('leak_rate', float)))

    def fused_plan(self, dt_s: float) -> tuple[int, int]:
        """(substeps, normals a step may use at most per member) of a fused step of ``dt_s``."""
        if dt_s != self._fused_dt_s:
            self._fused_dt_s = dt_s
            substeps = max(1, math.ceil(dt_s / self._h_nominal - 1e-9))
            # at most this many normals per step: span / period + 2 conversions per substep
            self._fused_reads = (substeps, len(self.channel_names) * substeps * (
                int(dt_s / substeps / self._period_s) + 3))
        return self._fused_reads

    def fused_make_room(self, reads: int, *, command: bool) -> None:
        """Before a fused call: room in the dead-time queue for one more command (when it
        takes one), and ``reads`` normals fetched (every conversion of the step draws from the
        normals fetched now; the stream is the same as fetched conversion by conversion)."""
        if command and self._ring[1] == self._ring_t.shape[0]:
            self._grow_ring()
        if self._noise_used + reads > self._noise.shape[1]:
            self._normal(reads)
            self._noise_used -= reads

    @property
    def fused_plant_state(self) -> np.ndarray:
        """The plant state array (members, state) :func:`gastro_sim.step_kernel.step_loops`
        takes after the middle arguments of :meth:`fused_run_arguments` (not a copy: for a
        compiled caller, which hands the array the step returns to :meth:`fused_done`)."""
        return self._y

    def fused_run_arguments(self) -> tuple[tuple, tuple, tuple]:
        """:func:`gastro_sim.step_kernel.step_loops`' state arguments as :meth:`step` passes
        them: those between ``motion_enabled`` and the commands, those between the commands and
        the plant state, and those after it. For a compiled caller that steps the ensemble
        itself (:mod:`gastro_sim.run_kernel`); valid until the next step from Python (the
        dead-time queue and the normals may be replaced then)."""
        f, i, params, estop, verdicts, samples_seen, _ = self.safety.kernel_arguments()
        lowpass = self._lowpass
        filter_state, primed = (self._fused_no_filter if lowpass is None
                                else lowpass.kernel_state())
        valid, new_sample, not_latched, x0, x1 = self._fused_scratch
        available, stuck, extra_noise, failed, leak_rate = self._fused_masks
        arrays = self._arrays
        self._fused_status[step_kernel.S_NOISE_USED] = self._noise_used
        return ((self._fused_constants, self._fused_members, f, i, params, estop, verdicts),
                (samples_seen, valid, new_sample, not_latched, *self._fused_motion,
                 self._ring_t, self._ring_pv, self._ring, self._setpoints, self._line,
                 self._line_wanted, self._line_switch_at, self._schedule,
                 self._regulator_rate, available, stuck, extra_noise, failed, leak_rate),
                (arrays.rispa, arrays.scalar, arrays.fill_rate_per_s,
                 arrays.orifice_gain_per_s, arrays.channel_of_rispa, self._inputs,
                 self._sensed, self._next_conversion, self._sample_time, self._counts,
                 self._sensor_rows, self._fused_calibration, self._noise, x0, x1,
                 self._last_measured, self._fused_sos, self._fused_zi, filter_state, primed,
                 self._published, self._wire, self._wire_available, self._fused_status))

    def fused_done(self, y: np.ndarray, t_s: float, dt_s: float, substeps: int, *,
                    actuated: bool = True) -> None:
        """After fused steps up to the one at ``t_s``: the state, the normals used, the clock
        (or the error of a state that became non-finite in that step)."""
        status = self._fused_status
        self._y = y
        self._noise_used = int(status[step_kernel.S_NOISE_USED])
        if actuated:
            self._ticked_at_s = t_s
        bad = int(status[step_kernel.S_BAD_MEMBER])
        if bad >= 0:
            # the clock stands where a step-by-step run stands when that step raises: at its
            # start (a compiled caller's run of steps may have begun earlier)
            self._t = t_s
            t_start = t_s + int(status[step_kernel.S_BAD_SUBSTEP]) * (dt_s / substeps)
            raise FloatingPointError(
                f'the plant state became non-finite at t={t_start} s (member {bad})')
        self._t = t_s + dt_s

    def _fused_call(self, submit: bool, actuate: bool, t_s: float, dt_s: float,
                    pressure: np.ndarray, vacuum: np.ndarray) -> None:
        """``command`` (``dt_s`` 0) and/or ``advance`` (``dt_s`` > 0) as one compiled call."""
        safety = self.safety
        motion = safety.motion_check
        follow, enabled = 0.0, False
        substeps, reads = self.fused_plan(dt_s) if dt_s > 0.0 else (0, 0)
        if actuate:
            safety.advance_clock(t_s)
            if motion is not None:
                follow, enabled = motion.advance_clock(t_s), bool(motion.enabled)
        self.fused_make_room(reads, command=actuate)
        head, middle, tail = self.fused_run_arguments()
        y = _STEP(submit, actuate, substeps > 0, float(t_s), float(dt_s), substeps, follow,
                  enabled, *head, pressure, vacuum, *middle, self._y, *tail)
        if substeps:
            self.fused_done(y, t_s, dt_s, substeps, actuated=actuate)
            return
        self._y = y
        self._noise_used = int(self._fused_status[step_kernel.S_NOISE_USED])
        if actuate:
            self._ticked_at_s = t_s


def _compile_step():
    """The fused step over the compiled kernels (:mod:`gastro_sim.step_kernel`), or None."""
    from gastro_actuation import motion_check
    from gastro_sensors import filters
    from gastro_sim import fast_plant

    rules = safety_kernel.compiled_kernels()
    parts = (motion_check.compiled_kernel(), fast_plant.compiled_step(), compiled_convert(),
             filters.compiled_kernel())
    if rules is None or any(part is None for part in parts):
        return None
    from gastro_description.kernels import load_numba, numpy_rounding_jit, with_globals
    submit_pairs, submit_displacements, tick = rules
    motion, plant, convert, lowpass = parts
    jit = numpy_rounding_jit(load_numba())
    # nogil: run_ensemble's shards step in threads at once
    step = numpy_rounding_jit(load_numba(), nogil=True)(with_globals(
        step_kernel.step_loops, _submit_pairs=submit_pairs,
        _submit_displacements=submit_displacements, _motion_check=motion, _tick=tick,
        _plant_step=plant, _convert=convert, _lowpass=lowpass,
        _apply_due_events=jit(step_kernel.apply_due_events_loops)))
    step_kernel.drop_stale_cache(step)
    return step


_STEP = _compile_step()


def fused_possible(rig: Rig, configs: Sequence[SimConfig]) -> bool:
    """Whether an ensemble of ``configs`` on ``rig`` steps fused by default (the compiled
    kernels there, every calibration ``inverse_sqrt``, the rig-like effects off, no contact
    sample in the lumen)."""
    return (_STEP is not None and not any(config.effects.active for config in configs)
            and all(config.contact.selected() is None for config in configs)
            and all(channel.calibration.model == 'inverse_sqrt' for channel in rig.channels))


def fused_step():
    """The compiled fused step (:func:`gastro_sim.step_kernel.step_loops` bound to its kernels;
    None when off), for a compiled caller (:mod:`gastro_sim.run_kernel`)."""
    return _STEP
