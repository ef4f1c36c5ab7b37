"""The fused step (one compiled call, gastro_sim.step_kernel) against the numpy engine.

Both run the same rules on the same state; the numpy engine (``fused=False``) is the reference.
Every state array must be equal bit for bit after every call: commands that are refused (NaN,
wrong sign), clamped or repeated in one step, steps without a command (the watchdog), a stuck
sensor the motion check latches, every regulator failure mode, leaks, dropouts and noise bursts,
and commands faster than the dead-time queue's room.
"""

from __future__ import annotations

import os
import time
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_sim import ensemble as ensemble_module
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.ensemble import EnsembleError, SimulatorEnsemble
from gastro_sim.ensemble_batch import run_ensemble
from gastro_sim.faults import Faults
from gastro_sim.step_kernel import drop_stale_cache

RIG = load_rig()
CONFIG = load_sim_config()
NAMES = RIG.channel_names
C = len(NAMES)
DT = CONFIG.step_s

needs_kernels = pytest.mark.skipif(
    ensemble_module.fused_step() is None,
    reason='the fused step needs numba (installed by make; GASTRO_NUMBA=0 turns it off)')


def state(ensemble: SimulatorEnsemble) -> dict[str, np.ndarray]:
    measured = ensemble.measure()
    floats, ints, *_ = ensemble.safety.kernel_arguments()
    motion = ensemble.safety.motion_check
    truth = ensemble.true_state()
    return {
        'plant state': ensemble.state_vectors, 'position': measured.position_m,
        'counts': measured.counts, 'available': measured.available,
        'sample times': measured.sample_time_s, 'safety floats': floats.copy(),
        'safety ints': ints.copy(), 'regulator setpoints': ensemble._setpoints.copy(),
        'line': truth.line_is_pressure, 'motion floats': motion._floats.copy(),
        'motion ints': motion._integers.copy(), 'motion latched': motion.latched.copy(),
        'time': np.array([ensemble.t_s]),
        'wire positions': ensemble.wire_positions()[0],
        'wire available': ensemble.wire_positions()[1],
    }


def assert_same(fused: SimulatorEnsemble, reference: SimulatorEnsemble, when: str) -> None:
    left, right = state(fused), state(reference)
    for name in left:
        np.testing.assert_array_equal(left[name], right[name], err_msg=f'{name} {when}')


FAULTS = {
    150: Faults(stuck=frozenset({NAMES[1]})),
    300: Faults(regulator_failure=frozenset({NAMES[2]}), regulator_failure_mode='vent',
                leak=frozenset({NAMES[3]})),
    420: Faults(regulator_failure=frozenset({NAMES[0], NAMES[5]}),
                regulator_failure_mode='supply'),
    520: Faults(regulator_failure=frozenset({NAMES[6]}), regulator_failure_mode='stuck',
                dropout=frozenset({NAMES[4]}), noise_burst=frozenset({NAMES[0]})),
    640: Faults(),
}


@needs_kernels
def test_every_call_leaves_the_state_the_numpy_engine_leaves() -> None:
    configs = [CONFIG.with_seed(1), CONFIG.with_seed(2).with_food(6e-5), CONFIG.with_seed(3)]
    fused = SimulatorEnsemble(RIG, configs, fused=True)
    reference = SimulatorEnsemble(RIG, configs, fused=False)
    assert fused.fused and not reference.fused
    rng = np.random.default_rng(7)
    members = len(configs)
    for k in range(800):
        t_s = fused.t_s
        if k in FAULTS:
            for ensemble in (fused, reference):
                ensemble.set_faults(FAULTS[k])
        pressure = np.abs(rng.normal(4e4, 5e4, (members, C)))
        vacuum = -np.abs(rng.normal(2e4, 2e4, (members, C)))
        pressure[vacuum < -2.5e4] = 0.0
        if k % 37 == 5:
            pressure[0, 1] = np.nan                         # refused: the previous stays
        if k % 41 == 3:
            pressure[1, 2] = -5.0                           # refused: wrong sign
        if k % 23 == 7:
            pressure[2, 0] = 5e6                            # clamped to the limit
        if k % 29 == 11:
            vacuum[2, 3] = pressure[2, 3] = 3e4             # contradictory pair
            vacuum[2, 3] = -3e4
        for ensemble in (fused, reference):
            if 700 <= k < 760:                              # no commands: the watchdog
                ensemble.advance(t_s, DT)
            elif k % 11 == 3:                               # two commands in one step
                ensemble.command(t_s, pressure, vacuum)
                ensemble.command(t_s, 0.5 * pressure, vacuum)
                ensemble.advance(t_s, DT)
            elif k % 11 == 4:
                done = ensemble.command(t_s, pressure, vacuum)
                ensemble.advance(t_s, DT)
            else:
                ensemble.step(t_s, DT, pressure, vacuum)
        assert_same(fused, reference, f'after step {k}')
    # the run went through what it claims to test
    modes = set(np.unique(reference.safety.modes))
    assert reference.safety.motion_check.trips.sum() > 0             # the stuck sensor latched
    assert reference.safety.counts('refusals').sum() > 0
    assert reference.safety.counts('clamps').sum() > 0
    assert reference.safety.counts('watchdog_trips').sum() > 0
    assert len(modes) >= 2
    assert done.pressure_setpoint_pa.shape == (members, C)


@needs_kernels
def test_the_command_report_is_the_numpy_engines() -> None:
    fused = SimulatorEnsemble(RIG, [CONFIG], fused=True)
    reference = SimulatorEnsemble(RIG, [CONFIG], fused=False)
    for k in range(60):
        pressure = np.full((1, C), 2e4 + 1e3 * k)
        pressure[0, 3] = np.nan if k % 7 == 0 else 0.0
        vacuum = np.where(pressure == 0.0, -1.5e4, 0.0)
        a, b = (e.command(e.t_s, pressure, vacuum) for e in (fused, reference))
        for name in ('pressure_setpoint_pa', 'vacuum_setpoint_pa', 'clamped', 'interlocked',
                     'refused', 'refusal', 'mode', 'motion_latched'):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        for e in (fused, reference):
            e.advance(e.t_s, DT)


@needs_kernels
def test_commands_faster_than_the_queue_has_room_for() -> None:
    # a free-running sim node takes every command message: many per step must not be lost
    fused = SimulatorEnsemble(RIG, [CONFIG], fused=True)
    reference = SimulatorEnsemble(RIG, [CONFIG], fused=False)
    room = fused._ring_t.shape[0]
    for k in range(3 * room):
        for e in (fused, reference):
            e.command(e.t_s, np.full((1, C), 1e3 * (k + 1)), np.zeros((1, C)))
    for _ in range(40):
        for e in (fused, reference):
            e.advance(e.t_s, DT)
        assert_same(fused, reference, 'draining the queue')
    assert fused._ring_t.shape[0] > room


@needs_kernels
def test_batch_and_ensemble_runs_are_the_numpy_engines(monkeypatch) -> None:
    reference = sequencer_reference(RIG)
    schedule = [(0.6, Faults(stuck=frozenset({NAMES[2]}))), (1.2, Faults())]
    fused = run_batch(RIG, CONFIG, make_controller('fh_sdre', RIG), reference, duration_s=2.0,
                      fault_schedule=schedule)
    configs = [CONFIG.with_seed(s) for s in (4, 5)]
    together = run_ensemble(RIG, configs, partial(make_controller, 'pd'), reference,
                            duration_s=1.0)
    original = SimulatorEnsemble.__init__

    def numpy_engine(self, *args, **kwargs):
        kwargs['fused'] = False
        original(self, *args, **kwargs)

    monkeypatch.setattr(SimulatorEnsemble, '__init__', numpy_engine)
    alone = run_batch(RIG, CONFIG, make_controller('fh_sdre', RIG), reference, duration_s=2.0,
                      fault_schedule=schedule)
    apart = run_ensemble(RIG, configs, partial(make_controller, 'pd'), reference,
                         duration_s=1.0)
    for name in ('measured_m', 'true_m', 'force_n', 'pressure_cmd_pa', 'vacuum_cmd_pa',
                 'chamber_pressure_pa'):
        np.testing.assert_array_equal(getattr(fused, name), getattr(alone, name), name)
        for a, b in zip(together, apart):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), name)


def test_fused_is_refused_where_it_cannot_run() -> None:
    rig_like = load_sim_config(plant='rig_like')
    with pytest.raises(EnsembleError, match='rig-like effects'):
        SimulatorEnsemble(RIG, [rig_like], fused=True)
    assert not SimulatorEnsemble(RIG, [rig_like]).fused      # the default falls back


@needs_kernels
def test_a_stale_cache_is_emptied_when_a_part_changed(tmp_path: Path, monkeypatch) -> None:
    # a real numba-cached function in a module of its own, and a "part" it depends on
    (tmp_path / 'fusedlike.py').write_text(
        'import numba\n\n\n@numba.njit(cache=True)\ndef step_loops(x):\n    return x + 1.0\n')
    part = tmp_path / 'part.py'
    part.write_text('# a kernel the step compiles in\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    import importlib
    step_loops = importlib.import_module('fusedlike').step_loops
    assert step_loops(1.0) == 2.0                                   # compiled and cached
    indexes = list((tmp_path / '__pycache__').glob('fusedlike.step_loops-*.nbi'))
    assert len(indexes) == 1
    now = time.time()
    os.utime(part, (now - 100, now - 100))
    os.utime(indexes[0], (now - 50, now - 50))
    assert not drop_stale_cache(step_loops, sources=[part])         # the cache is newer
    assert indexes[0].stat().st_mtime == pytest.approx(now - 50)
    os.utime(part, (now, now))                                      # the part was edited
    assert drop_stale_cache(step_loops, sources=[part])
    assert indexes[0].stat().st_mtime > now - 50                     # the index was emptied
    # an index the function left when it started at another line (an edit above it) is not
    # its cache: were it counted, the cache would be emptied in every process from then on
    other_line = indexes[0].with_name(indexes[0].name.replace(
        f'step_loops-{step_loops.py_func.__code__.co_firstlineno}.', 'step_loops-1.'))
    other_line.write_bytes(indexes[0].read_bytes())
    os.utime(other_line, (now - 200, now - 200))
    os.utime(indexes[0], (now + 50, now + 50))
    assert not drop_stale_cache(step_loops, sources=[part])


def test_threads_step_the_same_numbers_and_leave_no_thread_behind() -> None:
    import threading

    from gastro_sim.batch import BatchError

    configs = [CONFIG.with_seed(seed) for seed in range(5)]
    reference = sequencer_reference(RIG)
    factory = partial(make_controller, 'fh_sdre')
    alone = run_ensemble(RIG, configs, factory, reference, duration_s=0.5)
    sharded = run_ensemble(RIG, configs, factory, reference, duration_s=0.5, threads=3)
    for a, b in zip(alone, sharded):
        for name in ('measured_m', 'true_m', 'force_n', 'pressure_cmd_pa', 'chamber_pressure_pa'):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), name)

    class WrongShape:
        """A controller core whose commands have the wrong shape: the run stops with an error."""

        def __init__(self, rig) -> None:
            self.core = make_controller('pd', rig)

        def update(self, *args, **kwargs):
            out = self.core.update(*args, **kwargs)
            return type(out)(t_s=out.t_s, force_n=out.force_n[:-1],
                             pressure_cmd_pa=out.pressure_cmd_pa, vacuum_cmd_pa=out.vacuum_cmd_pa,
                             valid=out.valid)

    with pytest.raises(BatchError, match='force_n'):
        run_ensemble(RIG, configs, WrongShape, reference, duration_s=0.5, threads=3)
    assert not [t for t in threading.enumerate() if t.name.startswith('ensemble-shard')]
    with pytest.raises(BatchError, match='threads'):
        run_ensemble(RIG, configs, factory, reference, duration_s=0.5, threads=0)


@pytest.mark.parametrize('fused', [False, pytest.param(True, marks=needs_kernels)])
def test_wire_positions_are_the_measurement_as_range_carries_it(fused: bool) -> None:
    ensemble = SimulatorEnsemble(RIG, [CONFIG.with_seed(8), CONFIG.with_seed(9)], fused=fused)

    def check() -> None:
        measured = ensemble.measure()
        position, available = ensemble.wire_positions()
        np.testing.assert_array_equal(available, measured.available)
        np.testing.assert_array_equal(
            position, measured.position_m.astype(np.float32).astype(np.float64))

    check()                                                   # before the first step
    for k in range(30):
        if k == 10:
            ensemble.set_faults(Faults(dropout=frozenset({NAMES[3]})))
            check()                                           # a fault shows at once
            assert not ensemble.wire_positions()[1][:, 3].any()
        ensemble.step(ensemble.t_s, DT, np.full((2, C), 3e4), np.zeros((2, C)))
        check()


@needs_kernels
def test_without_the_low_pass_too() -> None:
    from dataclasses import replace

    unfiltered = replace(CONFIG, sensor=replace(CONFIG.sensor, filter_cutoff_hz=0.0))
    fused = SimulatorEnsemble(RIG, [unfiltered], fused=True)
    reference = SimulatorEnsemble(RIG, [unfiltered], fused=False)
    for k in range(200):
        for ensemble in (fused, reference):
            ensemble.step(ensemble.t_s, DT, np.full((1, C), 3e4 + 100.0 * k), np.zeros((1, C)))
        assert_same(fused, reference, f'after step {k}')
