"""gastro_sim's modules import each other without a circle, and none writes another object's
private fields: read from the source (ast), not from what the modules do when imported, so a
function-level import counts as much as a top-level one."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = 'gastro_sim'
SOURCE = Path(__file__).resolve().parents[1] / PACKAGE


def imports_of(source: str, modules: set[str]) -> set[str]:
    """The modules of ``modules`` (names inside the package) that ``source`` imports anywhere."""
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module] + [f'{node.module}.{alias.name}' for alias in node.names]
        else:
            continue
        for name in names:
            head, _, rest = name.partition('.')
            if head == PACKAGE and rest.split('.')[0] in modules:
                found.add(rest.split('.')[0])
    return found


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every import circle of ``graph`` (module -> what it imports), each once, as a path that
    starts and ends at its smallest module name."""
    found = set()
    for start in graph:
        stack = [(start, [start])]
        while stack:
            node, path = stack.pop()
            for target in graph.get(node, ()):
                if target == start:
                    found.add(tuple(path + [start]))
                elif target not in path and target > start:
                    stack.append((target, path + [target]))
    return sorted(list(circle) for circle in found)


def private_writes(source: str) -> list[str]:
    """Assignments to another object's private attribute (``other._name = ...``; ``self`` and
    ``cls`` are the object's own)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, (ast.AugAssign, ast.AnnAssign)):
            targets = [node.target]
        else:
            continue
        for target in targets:
            for part in ast.walk(target):
                if (isinstance(part, ast.Attribute) and part.attr.startswith('_')
                        and not part.attr.startswith('__')
                        and not (isinstance(part.value, ast.Name)
                                 and part.value.id in ('self', 'cls'))):
                    found.append(f'line {node.lineno}: {ast.unparse(target)}')
    return found


def package_graph() -> dict[str, set[str]]:
    modules = {path.stem for path in SOURCE.glob('*.py')}
    return {path.stem: imports_of(path.read_text(), modules) - {path.stem}
            for path in SOURCE.glob('*.py')}


def test_the_checks_find_what_they_look_for() -> None:
    modules = {'a', 'b', 'c', 'd'}
    source = ('import gastro_sim.a\nfrom gastro_sim import b\n'
              'def f():\n    from gastro_sim.c import x\n'
              'from gastro_control import d\n')
    assert imports_of(source, modules) == {'a', 'b', 'c'}
    assert circles({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': {'a'}}) == [['a', 'b', 'c', 'a']]
    assert circles({'a': {'b'}, 'b': {'a'}}) == [['a', 'b', 'a']]
    assert circles({'a': {'b', 'c'}, 'b': {'c'}, 'c': set()}) == []
    assert private_writes('self._t = 1\nensemble._t = 2\nx.y._z += 1\nx.public = 3\n') == [
        'line 2: ensemble._t', 'line 3: x.y._z']


def test_gastro_sim_has_no_import_circle() -> None:
    graph = package_graph()
    assert {'batch', 'ensemble', 'ensemble_batch', 'simulator', 'sweep'} <= set(graph)
    assert 'ensemble_batch' in graph['batch']          # (the graph really has edges)
    assert circles(graph) == []


def test_no_gastro_sim_module_writes_another_objects_private_fields() -> None:
    offenders = {path.name: writes for path in sorted(SOURCE.glob('*.py'))
                 if (writes := private_writes(path.read_text()))}
    assert offenders == {}
