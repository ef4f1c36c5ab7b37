"""`make test-fast` takes the pure test files: graph tests stay out, pure cores go in."""

from __future__ import annotations

import ast
from pathlib import Path

from gastro_testing.selection import (
    SLOW,
    fast_arguments,
    imported_modules,
    is_pure,
    pure_test_files,
)

ROOT = Path(__file__).resolve().parents[3]


def test_imports_are_read_from_the_syntax_tree() -> None:
    source = ('import numpy as np\nfrom gastro_sim.batch import run_batch\n'
              'from . import sibling\n"import rclpy"  # a string, not an import\n')
    assert sorted(imported_modules(source)) == ['gastro_sim.batch', 'gastro_sim.batch.run_batch',
                                                'numpy']


def test_a_file_that_reaches_the_middleware_or_a_process_is_not_pure(tmp_path) -> None:
    cases = {
        'import rclpy': False,
        'from rclpy.executors import SingleThreadedExecutor': False,
        'from gastro_testing.processes import NodeProcess': False,
        'from gastro_testing import processes': False,
        'import subprocess': False,
        'from gastro_control.controller_node import ControllerNode': False,
        'from gastro_control.controllers import Controller': True,
        'import numpy as np': True,
    }
    for number, (line, pure) in enumerate(cases.items()):
        path = tmp_path / f'test_{number}.py'
        path.write_text(f'{line}\n\ndef test_x():\n    pass\n')
        assert is_pure(path) is pure, line


def test_the_fast_set_holds_pure_cores_and_no_graph_test() -> None:
    fast = {path.relative_to(ROOT).as_posix() for path in pure_test_files(ROOT)}
    # graph tests: real nodes over DDS, the browser, subprocesses
    for graph in ('src/gastro_sim/test/test_lockstep_graph.py',
                  'src/gastro_console/test/test_browser.py',
                  'src/gastro_bags/test/test_recorder.py',
                  'src/gastro_actuation/test/test_two_hosts.py'):
        assert graph not in fast
    for pure in ('src/gastro_control/test/test_controllers.py',
                 'src/gastro_sim/test/test_plant.py',
                 'src/gastro_sequencer/test/test_waves.py'):
        assert pure in fast


def test_every_slow_entry_names_a_pure_test_that_exists() -> None:
    # a renamed test would silently come back into the fast set: each entry must name one
    fast = fast_arguments(ROOT)
    for node, reason in SLOW.items():
        path, _, name = node.partition('::')
        assert reason and (ROOT / path).exists(), node
        tree = ast.parse((ROOT / path).read_text())
        assert name in {f.name for f in ast.walk(tree) if isinstance(f, ast.FunctionDef)}, node
        assert f'--deselect={node}' in fast, node
