"""The worked example of docs/adding-a-law.md, the ``pid`` law (one module and one registry
line), runs in a compiled batch, in the per-step loop and in a sweep with the same numbers, and
does what an integral is for. (The node graph: test_lockstep_graph.py runs it too; tune:
gastro_control's test_tune.py.)"""

from __future__ import annotations

import numpy as np
import pytest

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.registry import LAW_NAMES
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.ensemble_batch import compiled_runs
from gastro_sim.sweep import SerialBackend, run_sweep
from gastro_sim.sweep_spec import parse_sweep_spec

RIG = load_rig()
SIM = load_sim_config()
CHANNELS = len(RIG.channels)
SERIES = ('measured_m', 'true_m', 'force_n', 'pressure_cmd_pa', 'vacuum_cmd_pa')


def hold(offset_m: float):
    """A reference that holds every channel ``offset_m`` above the neutral."""
    position = np.full(CHANNELS, RIG.course.neutral_m + offset_m)
    rest = np.zeros(CHANNELS)
    return lambda t_s: ReferenceSample(t_s, position, rest, rest)


def test_pid_is_in_the_registry() -> None:
    assert 'pid' in LAW_NAMES


@pytest.mark.skipif(not compiled_runs(), reason='compiled runs need numba')
def test_pid_runs_compiled_with_the_numbers_of_the_step_loop() -> None:
    reference = sequencer_reference(RIG, segment_lags_s=(0.0, 0.5, 1.0))
    config = ControllerConfig().with_changes(ki_n_per_mm_s=3.0)
    runs = {compiled: run_batch(RIG, SIM, make_controller('pid', RIG, config), reference,
                                duration_s=3.0, compiled=compiled) for compiled in (True, False)}
    for name in SERIES:
        np.testing.assert_array_equal(getattr(runs[True], name), getattr(runs[False], name),
                                      err_msg=name)
    # and the numpy path of the controller core (its update in Python) ticks the same
    numpy_core = run_batch(RIG, SIM, make_controller('pid', RIG, config, compiled=False),
                           reference, duration_s=3.0, compiled=False)
    for name in SERIES:
        np.testing.assert_array_equal(getattr(runs[True], name), getattr(numpy_core, name),
                                      err_msg=name)


def test_the_integral_removes_the_offset_pd_leaves() -> None:
    """Held 3 mm above neutral, PD balances the spring with a standing error (kp e = the spring
    force); the integral drives the error towards zero: after 12 s PID's mean error over the
    last 2 s is a fraction of PD's."""
    reference, offset = hold(0.003), 0.003
    errors = {}
    for name in ('pd', 'pid'):
        result = run_batch(RIG, SIM, make_controller(name, RIG), reference, duration_s=12.0)
        window = result.t_s >= result.t_s[-1] - 2.0
        errors[name] = np.mean(np.abs(result.measured_m[window] - result.reference_m[window]))
        assert np.all(np.isfinite(result.force_n))
    assert errors['pd'] > 2e-4                      # a standing error (0.2 mm of 3 mm)
    assert errors['pid'] < 0.5 * errors['pd'], errors
    assert offset > errors['pd']


def test_a_sweep_runs_pid_and_pid_without_integral_is_pd() -> None:
    document = {'name': 'pid', 'duration_s': 3.0, 'skip_s': 1.0,
                'base': {'reference.segment_lags_s': [0.0, 0.0, 0.0]},
                'runs': [{'controller': 'pd'}, {'controller': 'pid'},
                         {'controller': 'pid', 'gains.ki_n_per_mm_s': 0.0}]}
    table = run_sweep(parse_sweep_spec(document, rig=RIG, sim=SIM), backend=SerialBackend())
    pd_row, pid_row, no_integral = table.rows
    assert all(row.ok for row in table.rows), [row.error for row in table.rows]
    assert dict(no_integral.figures) == dict(pd_row.figures)
    assert dict(pid_row.figures) != dict(pd_row.figures)
    # the sweep's row is the batch run's
    reference = sequencer_reference(RIG, segment_lags_s=(0.0, 0.0, 0.0))
    alone = run_batch(RIG, SIM, make_controller('pid', RIG), reference, duration_s=3.0)
    assert pid_row.figure('mean_rmse_mm') == alone.figures(skip_s=1.0).mean_rmse_mm
