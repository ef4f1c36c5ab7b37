"""Checking a node's command line against what it declares: parameter files and ``-p``.

rcl reads ``--params-file`` and ``-p name:=value`` itself and silently ignores a value for a
parameter the node never declares, so ``controler:`` or ``rat_hz:`` would leave the node on its
default without a word. :func:`parameter_problems` lists, per file and key, every value meant
for this node (a section naming it, ``/**/sensors`` say, or a ``-p``) that names no declared
parameter, with the nearest declared name; a file rcl could not parse is named with the line
and column of its syntax error (:func:`syntax_problems`, run before rcl sees the file).

Pure module (no rclpy): the node side passes its fully qualified name and declared names.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from gastro_description.yaml_files import read_yaml_file, unknown_key_problem

__all__ = ['ParameterFileError', 'file_values', 'node_pattern_regex', 'override_names',
           'parameter_files', 'parameter_problems', 'syntax_problems', 'value_source']


class ParameterFileError(ValueError):
    """A parameter file or ``-p`` value that cannot be right: one line, file and key."""

    def __init__(self, source: str, key: str, problem: str) -> None:
        self.source = source
        self.key = key
        self.problem = problem
        super().__init__(f'{source}: {key}: {problem}' if key else f'{source}: {problem}')


def parameter_files(args: Sequence[str]) -> list[str]:
    """The ``--params-file`` arguments of a ROS command line, in order."""
    return [args[i + 1] for i, arg in enumerate(args[:-1]) if arg == '--params-file']


def override_names(args: Sequence[str]) -> list[str]:
    """The parameter names of the ``-p name:=value`` / ``--param`` arguments, in order."""
    names = []
    for index, arg in enumerate(args[:-1]):
        if arg in ('-p', '--param'):
            name, sep, _ = args[index + 1].partition(':=')
            if sep:
                names.append(name)
    return names


def syntax_problems(args: Sequence[str]) -> list[str]:
    """One line per ``--params-file`` that is not readable YAML (file, line, column)."""
    problems = []
    for path in parameter_files(args):
        try:
            read_yaml_file(path, error=ParameterFileError)
        except ParameterFileError as exc:
            problems.append(str(exc))
    return problems


def node_pattern_regex(pattern: str) -> re.Pattern[str]:
    """A parameter-file section's node pattern as rcl matches it (relative = from the root)."""
    # rcl's node-name patterns: '/**' any namespaces (or none), '*' one token.
    text = pattern if pattern.startswith('/') else '/' + pattern
    regex = ''
    for part in re.split(r'(/\*\*|\*)', text):
        if part == '/**':
            regex += '(?:/[^/]+)*'
        elif part == '*':
            regex += '[^/]*'
        else:
            regex += re.escape(part)
    return re.compile(regex + '$')


def _flat_items(mapping: Mapping[str, Any], prefix: str = '') -> Iterable[tuple[str, Any]]:
    for key, value in mapping.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            yield from _flat_items(value, f'{name}.')
        else:
            yield name, value


def _sections_for(document: Any, node_fqn: str, *, shared: bool = False
                  ) -> Iterable[tuple[str, Mapping[str, Any]]]:
    """(pattern, ros__parameters) of every section addressed to this node by its name
    (``shared``: also the sections every node reads, ``/**`` and the like)."""
    if not isinstance(document, Mapping):
        return
    node_name = node_fqn.rsplit('/', 1)[-1]
    for pattern, section in document.items():
        pattern = str(pattern)
        if not isinstance(section, Mapping) or 'ros__parameters' not in section:
            continue
        # '/**' alone (every node) carries shared values like use_sim_time: not checked.
        if pattern.rsplit('/', 1)[-1] != node_name and not shared:
            continue
        if node_pattern_regex(pattern).match(node_fqn):
            parameters = section['ros__parameters']
            if isinstance(parameters, Mapping):
                yield pattern, parameters


def parameter_problems(args: Sequence[str], *, node_fqn: str,
                       declared: Iterable[str]) -> list[str]:
    """One line per value on the command line meant for this node that it does not declare."""
    declared = sorted(set(declared))
    problems = []
    for path in parameter_files(args):
        try:
            document = read_yaml_file(path, error=ParameterFileError)
        except ParameterFileError as exc:
            problems.append(str(exc))
            continue
        for pattern, parameters in _sections_for(document, node_fqn):
            for name, _ in _flat_items(parameters):
                if name not in declared:
                    problems.append(str(ParameterFileError(
                        path, f'{pattern}.ros__parameters.{name}',
                        unknown_key_problem(name, declared).replace(
                            'unknown key', f'{node_fqn} has no parameter {name!r}'))))
    for name in override_names(args):
        if name not in declared and ':' not in name:   # 'node:name:=v' targets another node
            problems.append(str(ParameterFileError(
                f'-p {name}', '', unknown_key_problem(name, declared).replace(
                    'unknown key', f'{node_fqn} has no parameter {name!r}'))))
    return problems


def file_values(path: str, node_fqn: str) -> list[tuple[str, str, Any]]:
    """(key as written, parameter name, value) of every value a parameter file gives this node
    in a section naming it; raises :class:`ParameterFileError` for an unreadable file."""
    document = read_yaml_file(path, error=ParameterFileError)
    return [(f'{pattern}.ros__parameters.{name}', name, value)
            for pattern, parameters in _sections_for(document, node_fqn)
            for name, value in _flat_items(parameters)]


def value_source(args: Sequence[str], *, node_fqn: str, name: str) -> tuple[str, str] | None:
    """Where the start value of parameter ``name`` came from: ``(file, key)`` or
    ``('-p name:=value', '')``; None when the command line does not set it (its default).

    rcl applies ``--params-file`` and ``-p`` in command-line order, the last one winning; a
    file section addressed to every node (``/**``) counts as well.
    """
    source = None
    for index, arg in enumerate(args[:-1]):
        following = args[index + 1]
        if arg == '--params-file':
            try:
                document = read_yaml_file(following, error=ParameterFileError)
            except ParameterFileError:
                continue
            for pattern, parameters in _sections_for(document, node_fqn, shared=True):
                if any(key == name for key, _ in _flat_items(parameters)):
                    source = (following, f'{pattern}.ros__parameters.{name}')
        elif arg in ('-p', '--param'):
            key, sep, _ = following.partition(':=')
            if sep and key == name:
                source = (f'-p {following}', '')
    return source
