"""Compiled runs of steps (gastro_sim.run_kernel) against the per-step loop, bit for bit.

run_ensemble runs the steps of a block in compiled runs when one controller core and one
reference serve every member; the per-step loop (``compiled=False``) is the reference. Checked:

* every recorded array equal (``==``, NaN where NaN) for each law, with sensor and regulator
  faults, the motion check on, and in thread shards; each member equal to its run alone;
* the calls that stop early (the dead-time queue full, the normals used up) and resume give
  the steps the loop gives, across short chunks;
* a state that becomes non-finite raises the loop's error at the loop's step; a run that
  cannot be compiled is refused when asked for, and falls back by default.
"""

from __future__ import annotations

from dataclasses import replace
from functools import partial

import numpy as np
import pytest

from gastro_control.controllers import ControllerInputError, make_controller
from gastro_control.registry import LAW_NAMES
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample
from gastro_sim import ensemble_batch, run_kernel
from gastro_sim.batch import BatchError, run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.ensemble import EnsembleError, SimulatorEnsemble
from gastro_sim.ensemble_batch import run_ensemble, wide_rig
from gastro_sim.faults import Faults

RIG = load_rig()
CONFIG = load_sim_config()
SERIES = ('t_s', 'reference_m', 'measured_m', 'true_m', 'force_n', 'pressure_cmd_pa',
          'vacuum_cmd_pa', 'chamber_pressure_pa')
REFERENCE = sequencer_reference(RIG)

needs_compiled_runs = pytest.mark.skipif(
    not ensemble_batch.compiled_runs(),
    reason='compiled runs need numba (installed by make; GASTRO_NUMBA=0 turns it off)')
pytestmark = needs_compiled_runs


def members(count: int = 3):
    stiffer = replace(CONFIG, mismatch=replace(CONFIG.mismatch, stiffness_scale=1.2))
    configs = [CONFIG.with_seed(11), CONFIG.with_seed(12).with_food(6e-5),
               stiffer.with_seed(13), CONFIG.with_seed(14).with_food(2e-5)]
    return configs[:count]


def assert_same_runs(compiled, stepwise) -> None:
    assert len(compiled) == len(stepwise)
    for m, (a, b) in enumerate(zip(compiled, stepwise)):
        for name in SERIES:
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name),
                                          err_msg=f'member {m}: {name}')
        assert a.metadata == b.metadata


class StopCodes:
    """Every compiled run loop ensemble_batch gets (``_run_of``), recording why each call
    returned."""

    def __init__(self, monkeypatch) -> None:
        self.codes: list[int] = []
        real_run_of = ensemble_batch._run_of

        def run_of(tick):
            run = real_run_of(tick)

            def recorded(*arguments):
                y = run(*arguments)
                self.codes.append(int(arguments[-1][run_kernel.R_CODE]))
                return y
            return recorded
        monkeypatch.setattr(ensemble_batch, '_run_of', run_of)


@pytest.mark.parametrize('law', LAW_NAMES)
def test_compiled_runs_record_what_the_step_loop_records(law: str, monkeypatch) -> None:
    spy = StopCodes(monkeypatch)
    factory = partial(make_controller, law)
    compiled = run_ensemble(RIG, members(), factory, REFERENCE, duration_s=3.0, compiled=True)
    assert spy.codes and spy.codes[-1] == run_kernel.STOP_DONE      # it did run compiled
    stepwise = run_ensemble(RIG, members(), factory, REFERENCE, duration_s=3.0, compiled=False)
    assert_same_runs(compiled, stepwise)
    # the members differ: not one run recorded three times
    assert np.abs(compiled[0].measured_m - compiled[2].measured_m).max() > 1e-5


def test_each_member_of_a_compiled_run_equals_its_run_alone() -> None:
    factory = partial(make_controller, 'fh_sdre')
    together = run_ensemble(RIG, members(4), factory, REFERENCE, duration_s=2.0)
    for config, result in zip(members(4), together):
        alone = run_batch(RIG, config, factory(RIG), REFERENCE, duration_s=2.0)
        for name in SERIES:
            np.testing.assert_allclose(getattr(result, name), getattr(alone, name),
                                       rtol=0.0, atol=1e-12, err_msg=name)


def test_faults_and_shards_give_the_same_numbers() -> None:
    # a dead sensor (NaN on the wire, no sample time), a stuck one, a noisy one, a failed
    # regulator, a leak
    faults = Faults(dropout=frozenset({'ma2'}), stuck=frozenset({'ta1'}),
                    noise_burst=frozenset({'pa1'}), regulator_failure=frozenset({'pa2'}),
                    regulator_failure_mode='vent', leak=frozenset({'ta3'}))
    factory = partial(make_controller, 'fh_sdre')
    compiled = run_ensemble(RIG, members(4), factory, REFERENCE, duration_s=2.0, faults=faults,
                            threads=2)
    stepwise = run_ensemble(RIG, members(4), factory, REFERENCE, duration_s=2.0, faults=faults,
                            compiled=False)
    assert_same_runs(compiled, stepwise)
    assert np.isnan(compiled[0].measured_m[:, RIG.channel_names.index('ma2')]).all()


def test_calls_that_stop_early_resume_where_the_loop_would_be(monkeypatch) -> None:
    # short chunks (not a divisor of the run), a dead-time queue of one slot (it must grow
    # at once) and a run long enough to fetch the normals again
    monkeypatch.setattr(ensemble_batch, '_CHUNK_STEPS', 37)
    original_init = SimulatorEnsemble.__init__

    def small_queue(self, *arguments, **options):
        original_init(self, *arguments, **options)
        self._ring_t = np.zeros(1)
        self._ring_pv = np.zeros((1, *self._ring_pv.shape[1:]))

    monkeypatch.setattr(SimulatorEnsemble, '__init__', small_queue)
    spy = StopCodes(monkeypatch)
    factory = partial(make_controller, 'pd')
    compiled = run_ensemble(RIG, members(2), factory, REFERENCE, duration_s=6.0, compiled=True)
    assert run_kernel.STOP_RING in spy.codes and run_kernel.STOP_NOISE in spy.codes
    monkeypatch.setattr(SimulatorEnsemble, '__init__', original_init)
    stepwise = run_ensemble(RIG, members(2), factory, REFERENCE, duration_s=6.0, compiled=False)
    assert_same_runs(compiled, stepwise)


def test_a_state_gone_non_finite_raises_where_the_loop_raises(monkeypatch) -> None:
    # chunks of 5 steps: the compiled run samples the reference of steps 20..24 just before
    # step 20, the loop samples step 20's just before it too
    monkeypatch.setattr(ensemble_batch, '_CHUNK_STEPS', 5)

    def run(compiled: bool):
        ensemble = SimulatorEnsemble(RIG, members(2))
        steps, dt, channels = 40, CONFIG.step_s, len(RIG.channels)
        core = make_controller('pd', wide_rig(RIG, 2))
        t = np.empty(steps)
        arrays = {name: np.full((2, steps, channels), -1.0) for name in (
            'reference', 'measured', 'true', 'force', 'pressure', 'vacuum', 'chamber')}

        def poisoned(stamp_s: float):
            if stamp_s > 0.0999:             # from step 20 on, member 1's stiffness is NaN
                ensemble._arrays.rispa[1, 1, 3] = np.nan
            return REFERENCE(stamp_s)

        groups, references = [(core, slice(0, 2))], [(poisoned, slice(0, 2))]
        with pytest.raises(FloatingPointError) as error:
            if compiled:
                plan, refusal = ensemble_batch._compiled_plan(ensemble, groups, references, 2)
                assert plan is not None, refusal
                ensemble_batch._run_compiled(ensemble, plan, poisoned, steps, dt, t, arrays)
            else:
                ensemble_batch._run_stepwise(ensemble, groups, references, steps, dt, t, arrays)
        return str(error.value), ensemble.t_s, ensemble.state_vectors, arrays

    message, t_s, state, arrays = run(True)
    message_loop, t_loop, state_loop, arrays_loop = run(False)
    assert 'non-finite at t=0.1' in message and 'member 1' in message
    assert message == message_loop and t_s == t_loop
    np.testing.assert_array_equal(state, state_loop)
    for name in arrays:      # recorded up to and with the step that failed, nothing after
        np.testing.assert_array_equal(arrays[name], arrays_loop[name], err_msg=name)
        assert (arrays[name][:, 21:] == -1.0).all() and (arrays[name][:, 20] != -1.0).any()


def test_members_of_several_laws_and_references_run_compiled_in_ensembles_of_their_own(
        monkeypatch) -> None:
    spy = StopCodes(monkeypatch)
    fh_sdre, pd = partial(make_controller, 'fh_sdre'), partial(make_controller, 'pd')
    sawtooth = sequencer_reference(RIG, wave='sawtooth')
    factories, references = [pd, fh_sdre, pd, pd], [REFERENCE, REFERENCE, sawtooth, REFERENCE]
    compiled = run_ensemble(RIG, members(4), factories, references, duration_s=1.0,
                            threads=2)
    # three (law, reference) pairs: three ensembles, each in compiled runs
    assert spy.codes.count(run_kernel.STOP_DONE) == 3
    stepwise = run_ensemble(RIG, members(4), factories, references, duration_s=1.0,
                            compiled=False)
    assert_same_runs(compiled, stepwise)
    # members in separate ensembles still share one schedule, as one ensemble would require
    other_step = replace(CONFIG, step_s=0.004)
    with pytest.raises(EnsembleError, match='member 1: step_s'):
        run_ensemble(RIG, [CONFIG, other_step], [pd, fh_sdre], REFERENCE, duration_s=0.1)


def test_members_that_step_from_python_stay_one_ensemble(monkeypatch) -> None:
    # (the rig-like effects: no fused step, so one numpy step serves every core at once)
    built = []
    original_init = SimulatorEnsemble.__init__

    def counted(self, rig, configs, **options):
        built.append(len(configs))
        original_init(self, rig, configs, **options)

    monkeypatch.setattr(SimulatorEnsemble, '__init__', counted)
    rig_like = [load_sim_config(plant='rig_like').with_seed(seed) for seed in (1, 2, 3)]
    pd = partial(make_controller, 'pd')
    two_laws = [pd, partial(make_controller, 'fh_sdre'), pd]
    run_ensemble(RIG, rig_like, two_laws, REFERENCE, duration_s=0.1)
    assert built == [3]
    built.clear()
    run_ensemble(RIG, members(3), two_laws, REFERENCE, duration_s=0.1)  # fused: one per pair
    assert sorted(built) == [1, 2]


def test_a_run_that_cannot_be_compiled_is_refused_or_stepped() -> None:
    rig_like = [load_sim_config(plant='rig_like').with_seed(seed) for seed in (1, 2)]
    factory = partial(make_controller, 'pd')
    with pytest.raises(BatchError, match='cannot be compiled'):
        run_ensemble(RIG, rig_like, factory, REFERENCE, duration_s=0.1, compiled=True)
    # by default it runs step by step, with the same numbers as asked for explicitly
    assert_same_runs(run_ensemble(RIG, rig_like, factory, REFERENCE, duration_s=0.5),
                     run_ensemble(RIG, rig_like, factory, REFERENCE, duration_s=0.5,
                                  compiled=False))


@pytest.mark.parametrize('law', ['fh_sdre', 'pd'])
def test_a_single_batch_run_compiled_is_the_step_loop(law: str) -> None:
    config = members(2)[1]
    runs, cores = [], []
    for compiled in (True, False):
        core = make_controller(law, RIG)
        runs.append(run_batch(RIG, config, core, REFERENCE, duration_s=3.0, compiled=compiled))
        cores.append(core)
    assert_same_runs([runs[0]], [runs[1]])
    # the core is left as the loop leaves it: its next tick is the same
    np.testing.assert_array_equal(cores[0].velocity_estimate_m_s,
                                  cores[1].velocity_estimate_m_s)
    np.testing.assert_array_equal(cores[0].last_allocation.pressure_cmd_pa,
                                  cores[1].last_allocation.pressure_cmd_pa)
    stamp = float(runs[0].t_s[-1]) + CONFIG.step_s
    ticks = [core.update(stamp, CONFIG.step_s, runs[0].measured_m[-1], REFERENCE(stamp))
             for core in cores]
    np.testing.assert_array_equal(ticks[0].force_n, ticks[1].force_n)


def test_a_batch_run_with_a_fault_schedule_steps_from_python() -> None:
    core = make_controller('pd', RIG)
    schedule = [(1.0, Faults(dropout=frozenset({'pa1'})))]
    with pytest.raises(BatchError, match='cannot be compiled'):
        run_batch(RIG, CONFIG, core, REFERENCE, duration_s=0.1, fault_schedule=schedule,
                  compiled=True)
    result = run_batch(RIG, CONFIG, make_controller('pd', RIG), REFERENCE, duration_s=2.0,
                       fault_schedule=schedule)
    after = result.t_s >= 1.0 - 1e-9           # from the step it is applied at
    assert np.isnan(result.measured_m[after, 0]).all()
    assert np.isfinite(result.measured_m[~after, 0]).all()


def test_a_reference_that_fails_mid_run_fails_both_runners_after_the_same_steps() -> None:
    def failing(stamp_s: float):
        sample = REFERENCE(stamp_s)
        if stamp_s > 0.3 - 1e-9:                  # step 60: one value short
            return ReferenceSample(stamp_s, sample.position_m[:-1], sample.velocity_m_s[:-1],
                                   sample.acceleration_m_s2[:-1])
        return sample

    cores = []
    for compiled in (True, False):
        core = make_controller('fh_sdre', RIG)
        with pytest.raises(ControllerInputError, match='reference position must have one value'):
            run_batch(RIG, CONFIG, core, failing, duration_s=1.0, compiled=compiled)
        cores.append(core)
    # the 60 steps before it ran in both: the cores stand at the same tick
    np.testing.assert_array_equal(cores[0].velocity_estimate_m_s, cores[1].velocity_estimate_m_s)
    assert np.isfinite(cores[0].velocity_estimate_m_s).all()
    for compiled in (True, False):
        with pytest.raises(ControllerInputError, match='reference position'):
            run_ensemble(RIG, members(2), partial(make_controller, 'pd'), failing,
                         duration_s=1.0, compiled=compiled)


def test_metadata_follows_each_member_across_ensembles() -> None:
    pd, fh_sdre = partial(make_controller, 'pd'), partial(make_controller, 'fh_sdre')
    results = run_ensemble(RIG, members(3), [pd, fh_sdre, pd], REFERENCE, duration_s=0.1,
                           metadata=[{'run': 'a'}, {'run': 'b'}, {'run': 'c'}])
    assert [r.metadata['run'] for r in results] == ['a', 'b', 'c']
    assert [r.metadata['seed'] for r in results] == [str(c.seed) for c in members(3)]
    shared = run_ensemble(RIG, members(2), pd, REFERENCE, duration_s=0.1,
                          metadata={'run': 'z'})
    assert [r.metadata['run'] for r in shared] == ['z', 'z']
