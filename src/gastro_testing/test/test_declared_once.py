"""Each diagnostic status name, level constant, parameter and rig value is declared in one place.

Read from the runtime sources' syntax trees (``src/<pkg>/<pkg>/**/*.py``, not tests or
benchmarks) and the node parameter files:

* diagnostic levels exist only as :class:`gastro_description.diagnostics.Level`: no module
  defines its own ``LEVEL_OK = 0`` or reads ``DiagnosticStatus.OK``;
* every status a node sets is named by the vocabulary (:class:`Status` or a per-channel
  function), never by a string or an f-string at the call site, and no module spells one of the
  vocabulary's names itself;
* a node declares its parameters only through ``gastro_ros.parameters`` (one ``ParameterSpec``
  list per node, each name once); ``declare_parameter`` is called nowhere else but for the rig
  file;
* a node parameter file sets no value the rig description holds (limits, hardware).
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

from gastro_description.diagnostics import STATUS_NAMES, Status

ROOT = Path(__file__).resolve().parents[3]
VOCABULARY = ROOT / 'src/gastro_description/gastro_description/diagnostics.py'
#: where declare_parameter may be called: the spec declarations, and declare_rig (rig_file)
DECLARING_MODULES = {ROOT / 'src/gastro_ros/gastro_ros/parameters.py',
                     ROOT / 'src/gastro_ros/gastro_ros/spin.py'}
LEVEL_NAMES = {'OK', 'WARN', 'ERROR', 'STALE'}


def runtime_modules() -> list[Path]:
    modules = []
    for package_xml in sorted((ROOT / 'src').glob('*/package.xml')):
        package = package_xml.parent
        if package.name == 'gastro_testing':
            continue   # test-only: fakes and helpers, no node
        modules += sorted((package / package.name).rglob('*.py'))
    return modules


def _trees() -> Iterator[tuple[Path, ast.AST]]:
    for path in runtime_modules():
        yield path, ast.parse(path.read_text(encoding='utf-8'), filename=str(path))


def _where(path: Path, node: ast.AST) -> str:
    return f'{path.relative_to(ROOT)}:{getattr(node, "lineno", "?")}'


def test_the_sources_are_found() -> None:
    names = {path.name for path in runtime_modules()}
    assert {'actuation_node.py', 'controller_node.py', 'sim_node.py', 'recorder_node.py',
            'node.py', 'sequencer_node.py', 'console_node.py', 'diagnostics.py'} <= names


def test_diagnostic_levels_are_declared_only_in_the_vocabulary() -> None:
    problems = []
    for path, tree in _trees():
        if path == VOCABULARY:
            continue
        for node in ast.walk(tree):
            targets: list[ast.expr] = []
            if isinstance(node, ast.Assign):
                targets = node.targets
            elif isinstance(node, ast.AnnAssign):
                targets = [node.target]
            for target in targets:
                for name in ast.walk(target):
                    if isinstance(name, ast.Name) and (
                            name.id.lstrip('_') in LEVEL_NAMES or 'LEVEL' in name.id):
                        problems.append(f'{_where(path, node)}: defines {name.id}')
            if (isinstance(node, ast.Attribute) and node.attr in LEVEL_NAMES
                    and isinstance(node.value, ast.Name) and node.value.id == 'DiagnosticStatus'):
                problems.append(f'{_where(path, node)}: DiagnosticStatus.{node.attr} '
                                '(use gastro_description.diagnostics.Level)')
    assert not problems, '\n'.join(problems)


def _is_status_call(node: ast.AST) -> bool:
    """``<...>diagnostics.set(...)``: a DiagnosticsReporter's set."""
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
            and node.func.attr == 'set' and bool(node.args)
            and isinstance(node.func.value, (ast.Attribute, ast.Name))
            and (getattr(node.func.value, 'attr', None) or getattr(node.func.value, 'id', ''))
            .endswith('diagnostics'))


def test_status_names_come_from_the_vocabulary() -> None:
    problems = []
    calls = 0
    for path, tree in _trees():
        for node in ast.walk(tree):
            if _is_status_call(node):
                calls += 1
                name = node.args[0]
                if isinstance(name, (ast.Constant, ast.JoinedStr, ast.BinOp)):
                    problems.append(f'{_where(path, node)}: status name written at the call '
                                    f'site ({ast.unparse(name)})')
            # one-word names ('controller', 'sim') are ordinary words too: the call-site
            # check covers them
            if path != VOCABULARY and isinstance(node, ast.Constant) and \
                    node.value in STATUS_NAMES and ': ' in node.value:
                problems.append(f'{_where(path, node)}: spells the status name {node.value!r}')
    assert calls >= 20, f'only {calls} diagnostics.set calls found: is the pattern stale?'
    assert not problems, '\n'.join(problems)


def test_the_vocabulary_declares_each_status_name_once() -> None:
    declared = [value for name, value in vars(Status).items() if not name.startswith('_')]
    assert len(declared) == len(set(declared)) == len(STATUS_NAMES)


def test_parameters_are_declared_through_their_specs_only() -> None:
    problems = []
    for path, tree in _trees():
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ('declare_parameter', 'declare_parameters')
                    and path not in DECLARING_MODULES):
                problems.append(f'{_where(path, node)}: {node.func.attr} outside '
                                'gastro_ros.parameters (declare from a ParameterSpec list)')
    assert not problems, '\n'.join(problems)


NODE_MODULES = [
    'gastro_actuation.actuation_node', 'gastro_bags.recorder_node',
    'gastro_console.console_node', 'gastro_console.foxglove_node',
    'gastro_control.controller_node', 'gastro_control.exciter_node', 'gastro_sensors.node',
    'gastro_sequencer.sequencer_node', 'gastro_sim.sim_node',
]


@pytest.mark.parametrize('module_name', NODE_MODULES)
def test_each_node_declares_each_parameter_once(module_name: str) -> None:
    import importlib
    names = [spec.name for spec in importlib.import_module(module_name).PARAMETERS]
    duplicates = sorted({name for name in names if names.count(name) > 1})
    assert not duplicates, f'{module_name}: declared more than once: {duplicates}'
    assert 'rig_file' not in names      # declare_rig declares it, for every node


def _leaves(mapping: object, prefix: str = '') -> Iterator[tuple[str, object]]:
    if isinstance(mapping, dict):
        for key, value in mapping.items():
            yield from _leaves(value, f'{prefix}{key}.')
    else:
        yield prefix.rstrip('.'), mapping


#: known repeats still to remove, each as (file name, key) with who and why; a new repeat fails
#: the test, and so does an entry here that no file holds any more
KNOWN_REPEATS: set[tuple[str, str]] = set()


def test_node_parameter_files_repeat_no_rig_value() -> None:
    rig = yaml.safe_load((ROOT / 'src/gastro_description/config/rig.yaml').read_text())
    rig = rig['/**']['ros__parameters']['rig']
    # named values (with a unit or a qualifier); 'gain' or 'duty' alone mean other things
    rig_keys = {path.rsplit('.', 1)[-1] for section in ('limits', 'hardware')
                for path, _ in _leaves(rig[section]) if '_' in path.rsplit('.', 1)[-1]}
    assert {'command_timeout_s', 'measurement_max_age_s', 'i2c_bus',
            'field_of_view_rad'} <= rig_keys
    problems = []
    seen_known = set()
    for path in sorted((ROOT / 'src').glob('*/config/*.yaml')):
        if path.name == 'rig.yaml':
            continue
        document = yaml.safe_load(path.read_text(encoding='utf-8')) or {}
        for key, _ in _leaves(document):
            leaf = key.rsplit('.', 1)[-1]
            if (path.name, leaf) in KNOWN_REPEATS:
                seen_known.add((path.name, leaf))
            elif leaf in rig_keys:
                problems.append(f'{path.relative_to(ROOT)}: {key} is a rig value '
                                '(it lives in rig.yaml only)')
    assert not problems, '\n'.join(problems)
    assert seen_known == KNOWN_REPEATS, \
        f'fixed, remove from KNOWN_REPEATS: {sorted(KNOWN_REPEATS - seen_known)}'
