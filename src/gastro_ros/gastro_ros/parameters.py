"""One declaration per node parameter: the node declares from it, its README table is made from it.

A node lists its parameters once as :class:`ParameterSpec` values (type from the default,
description, allowed range, read-only or settable at run time); :func:`declare_parameters`
declares them with matching ROS descriptors, and :func:`markdown_table` renders the table its
README carries between ``<!-- parameters:NODE -->`` and ``<!-- /parameters -->`` (a test checks
the two agree, see :func:`readme_table_problems`), and :func:`file_problems` checks a parameter
file's values for the node against them (each package tests its ``config/<node>.yaml``).

A value that cannot be right (wrong type, outside the range, not one of the choices) raises
:class:`ParameterValueError` with the parameter's name; :func:`gastro_ros.spin.spin_node` turns
it into one line naming the file (or ``-p``) the value came from.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from gastro_ros.parameter_files import ParameterFileError, file_values
from gastro_ros.spin import NodeStartupError

__all__ = ['ParameterSpec', 'ParameterValueError', 'declare_parameters', 'file_problems',
           'markdown_table', 'readme_table_problems', 'readme_with_table', 'spec_named']


class ParameterValueError(NodeStartupError):
    """A parameter's start value cannot be right; ``name`` and ``problem`` say which and why."""

    def __init__(self, name: str, problem: str, *, node_fqn: str = '') -> None:
        self.name = name
        self.problem = problem
        self.node_fqn = node_fqn
        super().__init__(f'parameter {name}: {problem}')


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: name, default (its type), meaning, range, when it may change."""

    name: str
    default: object
    description: str
    #: human-readable allowed values, shown in the table and the descriptor
    constraints: str = ''
    #: numeric range enforced by ROS (both or neither)
    low: float | None = None
    high: float | None = None
    #: True: fixed at start; False: settable at run time (``ros2 param set``)
    read_only: bool = False
    #: for an empty-list default: the array type
    array_type: Parameter.Type | None = None
    #: a string parameter's allowed values (checked at start and by :meth:`problem`)
    choices: tuple[str, ...] = ()

    @property
    def allowed(self) -> str:
        """The allowed values as shown: ``constraints``, else the choices."""
        return self.constraints or ' | '.join(self.choices)

    @property
    def kind(self) -> str:
        """What a value must be, in words (from the default's type)."""
        default = self.default
        if isinstance(default, bool):
            return 'true or false'
        if isinstance(default, int):
            return 'an integer'
        if isinstance(default, float):
            return 'a floating-point number (200.0, not 200)'
        return 'a string' if isinstance(default, str) else 'a list'

    def problem(self, value: object) -> str:
        """Why ``value`` cannot be this parameter's ('' when it can): type, range, choices."""
        default = self.default
        if isinstance(default, bool):
            ok = isinstance(value, bool)
        elif isinstance(default, int):
            ok = isinstance(value, int) and not isinstance(value, bool)
        elif isinstance(default, float):
            ok = isinstance(value, float)
        elif isinstance(default, str):
            ok = isinstance(value, str)
        else:
            ok = isinstance(value, (list, tuple))
        if not ok:
            return f'must be {self.kind}, got {value!r}'
        if isinstance(value, float) and not math.isfinite(value):
            return f'must be finite, got {value!r}'
        if (self.low is not None and self.high is not None and isinstance(value, (int, float))
                and not isinstance(value, bool) and not self.low <= value <= self.high):
            return f'must be in {self.low:g} .. {self.high:g}, got {value!r}'
        if self.choices and value not in self.choices:
            return f'must be one of {", ".join(self.choices)}, got {value!r}'
        return ''

    def descriptor(self) -> ParameterDescriptor:
        descriptor = ParameterDescriptor(description=self.description,
                                         additional_constraints=self.allowed,
                                         read_only=self.read_only)
        if self.low is not None and self.high is not None:
            if isinstance(self.default, bool):
                pass
            elif isinstance(self.default, int):
                descriptor.integer_range = [IntegerRange(
                    from_value=int(self.low), to_value=int(self.high), step=1)]
            elif isinstance(self.default, float):
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(self.low), to_value=float(self.high), step=0.0)]
        return descriptor


def spec_named(specs: Sequence[ParameterSpec], name: str) -> ParameterSpec:
    """The spec of ``name`` (KeyError if none)."""
    for spec in specs:
        if spec.name == name:
            return spec
    raise KeyError(name)


def declare_parameters(node: Node, specs: Sequence[ParameterSpec]) -> dict[str, object]:
    """Declare every spec on ``node``; their values (start-up values from files and ``-p``).

    A value of the wrong type, outside its range or not one of its choices raises
    :class:`ParameterValueError` naming the parameter.
    """
    values = {}
    node_fqn = node.get_fully_qualified_name()
    for spec in specs:
        default = spec.array_type if spec.array_type is not None else spec.default
        try:
            parameter = node.declare_parameter(spec.name, default, spec.descriptor())
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            raise ParameterValueError(spec.name, _refusal(spec, exc),
                                      node_fqn=node_fqn) from None
        if parameter.type_ is Parameter.Type.NOT_SET and spec.array_type is not None:
            # An array declared by type only (ROS cannot type an empty list): start it as the
            # (empty) default; a read-only one cannot be set, its value is the default.
            if spec.read_only:
                values[spec.name] = list(spec.default)
                continue
            node.set_parameters([Parameter(spec.name, spec.array_type, list(spec.default))])
            parameter = node.get_parameter(spec.name)
        problem = spec.problem(parameter.value) if spec.array_type is None else ''
        if problem:
            raise ParameterValueError(spec.name, problem, node_fqn=node_fqn)
        values[spec.name] = parameter.value
    return values


def _refusal(spec: ParameterSpec, exc: Exception) -> str:
    """rclpy's refusal of a start value in the spec's words (rclpy's message as the fallback)."""
    text = str(exc)
    typed = re.search(r"to '(.*)' of type '(\w+)'", text)
    if isinstance(exc, InvalidParameterTypeException) and typed:
        return f'must be {spec.kind}, got {typed.group(1)} ({typed.group(2).lower()})'
    ranged = re.search(r'Invalid parameter value \((.*)\) for parameter', text)
    if ranged and spec.low is not None and spec.high is not None:
        return f'must be in {spec.low:g} .. {spec.high:g}, got {ranged.group(1)}'
    return text


def file_problems(path: str, specs: Sequence[ParameterSpec], *, node_fqn: str) -> list[str]:
    """One line (file, key, problem) per value ``path`` gives ``node_fqn`` that its specs refuse:
    unknown names (:func:`gastro_ros.parameter_files.parameter_problems` has the nearest one),
    wrong types, values out of range or not among the choices."""
    try:
        entries = file_values(path, node_fqn)
    except ParameterFileError as exc:
        return [str(exc)]
    known = {spec.name: spec for spec in specs}
    problems = []
    for key, name, value in entries:
        spec = known.get(name)
        if spec is None:
            problems.append(str(ParameterFileError(path, key, f'{node_fqn} has no such '
                                                              'parameter')))
        elif spec.problem(value):
            problems.append(str(ParameterFileError(path, key, spec.problem(value))))
    return problems


def _shown(value: object) -> str:
    if isinstance(value, bool):
        return f'`{str(value).lower()}`'
    if isinstance(value, str):
        return f"`'{value}'`"
    if isinstance(value, (list, tuple)):
        return '`[]`' if not value else f'`{list(value)}`'
    return f'`{value:g}`' if isinstance(value, float) else f'`{value}`'


def markdown_table(specs: Sequence[ParameterSpec]) -> str:
    """The README table of ``specs``: name, default, when settable, meaning (and range)."""
    lines = ['| name | default | set | meaning |', '|---|---|---|---|']
    for spec in specs:
        meaning = spec.description + (f' ({spec.allowed})' if spec.allowed else '')
        meaning = meaning.replace('|', '\\|')
        lines.append(f'| `{spec.name}` | {_shown(spec.default)} | '
                     f'{"at start" if spec.read_only else "any time"} | {meaning} |')
    return '\n'.join(lines)


def readme_table_problems(readme_text: str, node: str,
                          specs: Sequence[ParameterSpec]) -> list[str]:
    """Differences between the README's generated table for ``node`` and ``specs``."""
    start, end = f'<!-- parameters:{node} -->', '<!-- /parameters -->'
    if start not in readme_text:
        return [f'no {start} block']
    block = readme_text.split(start, 1)[1].split(end, 1)[0].strip()
    expected = markdown_table(specs)
    if block != expected:
        return [f'the {node} parameter table differs from its declaration; it should read:\n'
                f'{expected}']
    return []


def readme_with_table(readme_text: str, node: str, specs: Sequence[ParameterSpec]) -> str:
    """``readme_text`` with the generated table of ``node`` written into its block."""
    start, end = f'<!-- parameters:{node} -->', '<!-- /parameters -->'
    head, _, rest = readme_text.partition(start)
    _, _, tail = rest.partition(end)
    return f'{head}{start}\n{markdown_table(specs)}\n{end}{tail}'
