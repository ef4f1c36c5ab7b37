"""Which test files exercise pure cores only: the set ``make test-fast`` runs.

A test file is *pure* when it imports nothing that reaches the middleware or other processes:
no ``rclpy`` (nor a package's ``*_node`` module, which maps rclpy onto a core), no
``gastro_testing.processes`` (node processes, isolated domains), no ``subprocess``, no browser
driver. Those are the graph tests; everything else tests a pure core in-process (explicit time,
no sleeping on the wall clock), which is what a developer reruns after each edit. The rule reads
the file's imports (its syntax tree, not text), so a new test file is sorted without a list to
keep.

The longest pure tests (:data:`SLOW`: integration against Radau, identification of whole
plants, compiled kernels against their numpy paths over long runs) stay in ``make test`` only,
so that ``make test-fast`` keeps under a minute; each names why it is slow.

``python -m gastro_testing.selection [ROOT]`` prints pytest's arguments for the fast set: the
pure test files under ``ROOT/src`` and a ``--deselect`` for each slow test.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterator
from pathlib import Path

__all__ = ['GRAPH_MODULES', 'SLOW', 'fast_arguments', 'imported_modules', 'is_pure',
           'pure_test_files']

#: imports that make a test a graph test (a module or any of its submodules)
GRAPH_MODULES = ('rclpy', 'subprocess', 'selenium', 'gastro_testing.processes',
                 'gastro_testing.netns', 'multiprocessing')


#: pure tests left to ``make test`` (node id prefixes: every parametrization), and why
SLOW = {
    'src/gastro_sim/test/test_identify_truth.py::test_identification_recovers_the_true_plant':
        'identifies three seeded plants end to end',
    'src/gastro_sim/test/test_identify_truth.py::test_linear_plant_reports_no_stiffening':
        'identifies a whole plant',
    'src/gastro_sim/test/test_plant.py::test_rosenbrock_matches_radau_and_converges_with_order_two':
        'integrates against Radau at several step sizes',
    'src/gastro_sim/test/test_plant.py::test_rate_independent_hysteresis_from_friction':
        'slow sweeps at several rates',
    'src/gastro_sim/test/test_plant.py::test_static_equilibrium_matches_a_hand_written_force_balance':
        'integrates to equilibrium',
    'src/gastro_sim/test/test_plant.py::test_food_loads_most_where_the_lumen_is_narrowest':
        'long runs with food',
    'src/gastro_sim/test/test_plant.py::test_creep_under_a_constant_pressure':
        'integrates a long creep',
    'src/gastro_sim/test/test_rig_effects.py::test_rosenbrock_with_effects_matches_radau':
        'integrates against Radau',
    'src/gastro_sim/test/test_rig_effects.py::'
    'test_rig_like_bellows_cross_neutral_and_fig5c_mostly_unlatches':
        'a long rig-like run',
    'src/gastro_sim/test/test_motion_safety.py::test_a_clean_minute_latches_nothing':
        'a simulated minute per wave',
    'src/gastro_sim/test/test_health_faults.py::test_each_fault_is_flagged_by_name_in_time':
        'one run per fault',
    'src/gastro_control/test/test_composition.py::'
    'test_the_compiled_tick_and_the_numpy_path_give_the_same_numbers':
        'the compiled tick against numpy over long runs',
    'src/gastro_control/test/test_fast_tick.py::test_the_fast_tick_is_the_numpy_path_bit_for_bit':
        'the fast tick against numpy over long runs',
    'src/gastro_control/test/test_paper_profile.py::'
    'test_fh_sdre_is_eq5_with_p_from_eq6_integrated_backward':
        'integrates the Riccati equation backward',
    'src/gastro_control/test/test_riccati.py::'
    'test_stm_riccati_matches_backward_integration_of_eq6_over_the_horizon':
        'integrates the Riccati equation over the horizon',
    # measured 2026-12-22 (make test-fast, --durations): the longest pure tests left
    'src/gastro_control/test/test_tune.py::'
    'test_tuning_removes_the_ringing_and_improves_the_objective':
        'tunes fh_sdre over a grid on three plants',
    'src/gastro_control/test/test_tune.py::'
    'test_any_registry_law_with_tunable_gains_is_tuned_pid_included':
        'tunes pid over a grid',
    'src/gastro_sim/test/test_fidelity.py::test_model_based_laws_track_better_than_pd':
        'closed-loop runs of every law on the rig-like plant',
    'src/gastro_sim/test/test_ensemble.py::test_each_member_equals_its_run_alone':
        'every ensemble member run again alone',
    'src/gastro_sim/test/test_contact.py::'
    'test_a_sample_in_the_simulated_lumen_pushes_back_and_the_estimate_sees_it':
        'a closed-loop run with a sample in the lumen',
    'src/gastro_control/test/test_identify.py::test_intervals_cover_the_truth_over_seeds':
        'identifies plants over many seeds',
    'src/gastro_control/test/test_tune.py::test_identified_plant_matches_a_plain_loop':
        'a closed-loop run per law against a plain loop',
    'src/gastro_bags/test/test_contact_analysis.py::'
    'test_contact_force_time_above_threshold_and_rmse_outside_contact':
        'simulates and analyses a run with contact',
    'src/gastro_sim/test/test_fit_paper.py::test_shipped_parameters_reproduce_the_shipped_residuals':
        'reruns the shipped fit',
    'src/gastro_sim/test/test_sweep.py::test_pool_and_local_cluster_give_the_serial_table':
        'starts a process pool and a dask cluster',
    # measured 2026-12-22 15:00-16:20 (per-test CPU time, the whole suite): 8-23 s of CPU each
    'src/gastro_control/test/test_tune.py::test_the_prediction_carries_the_identified_disturbance':
        '600 simulated seconds of the identified plant stepped from Python',
    'src/gastro_sim/test/test_health_faults.py::test_a_clean_60_s_run_raises_no_flag':
        'a simulated minute per law and wave',
    'src/gastro_sim/test/test_health_faults.py::'
    'test_hold_zeroes_the_flagged_channel_and_stop_zeroes_all':
        'closed-loop runs with a fault, held and stopped',
    'src/gastro_actuation/test/test_motion_check.py::'
    'test_a_bellows_at_the_envelopes_corners_never_latches':
        'a simulated run per corner of the envelope',
    'src/gastro_control/test/test_fast_tick.py::'
    'test_the_fast_tick_is_the_numpy_path_on_an_ensembles_wide_rig':
        'every law compiled against numpy on a wide rig',
    'src/gastro_control/test/test_health_bounds.py::'
    'test_the_pressure_envelope_holds_every_path_inside_its_lag_and_delay':
        'every path of the pressure envelope, per seed',
    'src/gastro_sim/test/test_contact_health.py::test_squeezing_a_sample_holds_no_channel':
        'closed-loop runs squeezing a sample',
    'src/gastro_sim/test/test_health_adaptation.py::'
    'test_a_mismatch_notice_lowers_the_gains_and_the_law_keeps_tracking':
        'closed-loop runs with a mismatched plant, per law',
    'src/gastro_sim/test/test_health_design.py::'
    'test_a_quantized_noisy_plant_in_an_envelope_corner_raises_nothing_for_minutes':
        'simulated minutes in an envelope corner',
}


def imported_modules(source: str, *, filename: str = '<test>') -> Iterator[str]:
    """Every module a file imports (``from a.b import c`` gives ``a.b`` and ``a.b.c``)."""
    for node in ast.walk(ast.parse(source, filename=filename)):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            yield node.module
            yield from (f'{node.module}.{alias.name}' for alias in node.names)


def _is_graph_module(name: str) -> bool:
    if name.rsplit('.', 1)[-1].endswith('_node'):
        return True
    return any(name == graph or name.startswith(f'{graph}.') for graph in GRAPH_MODULES)


def is_pure(path: Path) -> bool:
    """Whether the test file at ``path`` imports no graph module (see the module's doc)."""
    source = path.read_text(encoding='utf-8')
    return not any(_is_graph_module(name) for name in imported_modules(source,
                                                                       filename=str(path)))


def pure_test_files(root: Path) -> list[Path]:
    """The pure test files of every package under ``root/src``, sorted."""
    return sorted(path for path in (root / 'src').glob('*/test/test_*.py') if is_pure(path))


def fast_arguments(root: Path) -> list[str]:
    """pytest's arguments for ``make test-fast``: the pure files, the slow tests deselected."""
    files = [path.relative_to(root).as_posix() for path in pure_test_files(root)]
    return files + [f'--deselect={node}' for node in SLOW if node.split('::')[0] in files]


def main(argv: list[str]) -> int:
    root = Path(argv[0]) if argv else Path.cwd()
    print('\n'.join(fast_arguments(root)))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
