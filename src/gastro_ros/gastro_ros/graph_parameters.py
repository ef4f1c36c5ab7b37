"""Checking a graph's parameter files whole, against what the graph's nodes declare.

A node checks the values addressed to it by name (:mod:`gastro_ros.parameter_files`), but three
mistakes pass every single node, because rcl ignores them without a word:

* a key under a section every node reads (``/**:``) that no node of the graph declares;
* a section that reaches no node at all, e.g. a misspelt ``/**/ctrller:``;
* a relative section, ``controller:``: rcl reads a name without a leading ``/`` from the root
  namespace, so it means ``/controller`` and never reaches ``/gastro/controller``.

Only the whole graph can tell, so ``scripts/launch.sh`` checks it: each node started through
:func:`gastro_ros.spin.spin_node` writes its fully qualified name and declared parameters into
the directory named by :data:`DECLARED_DIR_ENV` (:func:`write_declared`), and once every node of
the graph has, ``python -m gastro_ros.graph_parameters`` reads the parameter files with their line
numbers and prints one line per problem: the file, the line, the section and the nearest declared
name. It exits 2 on a problem (launch.sh then stops the graph with that code).

Pure module (no rclpy).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from gastro_description.yaml_files import nearest_name, read_yaml_file
from gastro_ros.parameter_files import node_pattern_regex

__all__ = [
    'DECLARED_DIR_ENV',
    'DeclaredParameters',
    'FileSection',
    'FileValue',
    'GraphParameterError',
    'graph_problems',
    'main',
    'read_declared',
    'read_sections',
    'write_declared',
]

#: the environment variable naming the directory where each node writes what it declares
DECLARED_DIR_ENV = 'GASTRO_DECLARED_PARAMETERS_DIR'


class GraphParameterError(ValueError):
    """A parameter file or a declared-names file that cannot be read (named in the message)."""


@dataclass(frozen=True)
class FileValue:
    """One parameter value in a file: its (dotted) name and the 1-based line it is on."""

    name: str
    line: int


@dataclass(frozen=True)
class FileSection:
    """One node section (``<pattern>: ros__parameters: ...``) of a parameter file."""

    path: str
    written: str          # the node name as the file spells it ('controller', '/**/sim')
    pattern: str          # as rcl resolves it: a leading '/' added ('/controller')
    line: int
    values: tuple[FileValue, ...]

    def reaches(self, node_fqn: str) -> bool:
        return node_pattern_regex(self.pattern).match(node_fqn) is not None


@dataclass(frozen=True)
class DeclaredParameters:
    """What one running node declares: its fully qualified name and its parameter names."""

    node_fqn: str
    names: frozenset[str]


def _flat_values(node: yaml.Node, prefix: str = '') -> Iterable[FileValue]:
    if not isinstance(node, yaml.MappingNode):
        return
    for key_node, value_node in node.value:
        name = f'{prefix}{key_node.value}'
        if isinstance(value_node, yaml.MappingNode):
            yield from _flat_values(value_node, f'{name}.')
        else:
            yield FileValue(name, key_node.start_mark.line + 1)


def _sections(path: str, node: yaml.Node, keys: tuple[str, ...], line: int
              ) -> Iterable[FileSection]:
    if not isinstance(node, yaml.MappingNode):
        return
    for key_node, value_node in node.value:
        key = str(key_node.value)
        if key == 'ros__parameters' and keys:
            # rcl joins nested node keys with '/' ('gastro: controller:' is /gastro/controller)
            written = '/'.join(keys).replace('//', '/')
            pattern = written if written.startswith('/') else '/' + written
            yield FileSection(path, written, pattern, line, tuple(_flat_values(value_node)))
        elif isinstance(value_node, yaml.MappingNode):
            yield from _sections(path, value_node, (*keys, key), key_node.start_mark.line + 1)


def read_sections(path: str | os.PathLike[str]) -> tuple[FileSection, ...]:
    """Every node section of a ROS 2 parameter file, with line numbers."""
    source = str(path)
    read_yaml_file(source, error=lambda file, key, problem: GraphParameterError(
        f'{file}: {problem}'))   # unreadable, or a syntax error with its line and column
    document = yaml.compose(Path(source).read_text(encoding='utf-8'),
                            Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))
    return tuple(_sections(source, document, (), 1)) if document is not None else ()


def _section_hint(section: FileSection, nodes: Sequence[DeclaredParameters]) -> str:
    names = sorted({node.node_fqn.rsplit('/', 1)[-1] for node in nodes})
    last = section.pattern.rsplit('/', 1)[-1]
    if not section.written.startswith('/'):
        meant = [node.node_fqn for node in nodes if node.node_fqn.endswith('/' + last)]
        if meant:
            return (f"rcl reads a section without a leading '/' from the root namespace, so "
                    f"'{section.written}' means '{section.pattern}': write '/**/{last}' "
                    f"(or '{meant[0]}')")
    suggestion = nearest_name(last, names)
    if suggestion and suggestion != last:
        return f"did you mean '{section.pattern[:-len(last)]}{suggestion}'?"
    return "check the node's name and namespace"


def graph_problems(sections: Iterable[FileSection],
                   nodes: Sequence[DeclaredParameters]) -> list[str]:
    """One line per value that reaches no node declaring it, and per section reaching none."""
    graph = ', '.join(sorted(node.node_fqn for node in nodes))
    problems = []
    for section in sections:
        reached = [node for node in nodes if section.reaches(node.node_fqn)]
        if not reached:
            problems.append(
                f"{section.path}:{section.line}: section '{section.written}' reaches no node "
                f'of this graph ({graph}); {_section_hint(section, nodes)}')
            continue
        declared = frozenset().union(*(node.names for node in reached))
        for value in section.values:
            if value.name in declared:
                continue
            suggestion = nearest_name(value.name, declared)
            whom = (reached[0].node_fqn if len(reached) == 1
                    else f'any of the {len(reached)} nodes it reaches')
            problems.append(
                f"{section.path}:{value.line}: {section.written}.ros__parameters.{value.name}: "
                f"no parameter '{value.name}' in {whom}"
                + (f" (did you mean '{suggestion}'?)" if suggestion else ' (typo?)'))
    return problems


def _declared_file(directory: Path, node_fqn: str) -> Path:
    return directory / (node_fqn.strip('/').replace('/', '.') + '.json')


def write_declared(directory: str | os.PathLike[str], node_fqn: str,
                   names: Iterable[str]) -> Path:
    """Write what a node declares for the graph check (atomically: a reader sees all or none)."""
    target = _declared_file(Path(directory), node_fqn)
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_suffix(f'.{os.getpid()}.partial')
    partial.write_text(json.dumps({'node': node_fqn, 'parameters': sorted(names)}),
                       encoding='utf-8')
    os.replace(partial, target)
    return target


def read_declared(directory: str | os.PathLike[str], node_fqn: str) -> DeclaredParameters | None:
    """What ``node_fqn`` wrote, or None when it has not (yet)."""
    path = _declared_file(Path(directory), node_fqn)
    try:
        record = json.loads(path.read_text(encoding='utf-8'))
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as exc:
        raise GraphParameterError(f'{path}: not a declared-parameters record ({exc})') from None
    if record.get('node') != node_fqn or not isinstance(record.get('parameters'), list):
        raise GraphParameterError(f'{path}: not the declared parameters of {node_fqn}')
    return DeclaredParameters(node_fqn, frozenset(map(str, record['parameters'])))


def main(args: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='python -m gastro_ros.graph_parameters',
        description="Check a graph's parameter files against what its running nodes declare.")
    parser.add_argument('files', nargs='*', help='the --params-file files, in order')
    parser.add_argument('--declared-dir', required=True,
                        help=f'where the nodes write what they declare (${DECLARED_DIR_ENV})')
    parser.add_argument('--node', action='append', default=[], required=True,
                        help="a node of the graph by its fully qualified name ('/gastro/sim')")
    parser.add_argument('--timeout', type=float, default=120.0,
                        help='how long to wait for every node to start (s)')
    options = parser.parse_args(args)
    # launch.sh stops this with SIGINT like any node: that is the end of the wait, not an error
    signal.signal(signal.SIGINT, lambda *_: sys.exit(0))
    try:
        sections = [section for path in options.files for section in read_sections(path)]
    except GraphParameterError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    deadline = time.monotonic() + options.timeout
    waiting = list(options.node)
    nodes: list[DeclaredParameters] = []
    while waiting:
        try:
            found = {fqn: read_declared(options.declared_dir, fqn) for fqn in waiting}
        except GraphParameterError as exc:
            print(f'error: {exc}', file=sys.stderr)
            return 2
        nodes += [record for record in found.values() if record is not None]
        waiting = [fqn for fqn, record in found.items() if record is None]
        if waiting and time.monotonic() > deadline:
            # No false alarm: a node that never started cannot be checked against, so nothing is
            # claimed about the values meant for it; launch.sh reports that node's failure.
            print(f'parameter check: not done, {", ".join(waiting)} did not start within '
                  f'{options.timeout:g} s', flush=True)
            return 0
        if waiting:
            time.sleep(0.1)
    problems = graph_problems(sections, nodes)
    for problem in problems:
        print(f'error: {problem}', file=sys.stderr)
    if problems:
        return 2
    print(f'parameter check: {len(options.files)} file(s), {len(sections)} section(s), '
          f'{sum(len(section.values) for section in sections)} value(s): each reaches a node '
          'that declares it', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
