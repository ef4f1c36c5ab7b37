"""One declaration per node parameter: the node declares from it, its README table is made from it.

A node lists its parameters once as :class:`ParameterSpec` values (type from the default,
description, allowed range, read-only or settable at run time); :func:`declare_parameters`
declares them with matching ROS descriptors, and :func:`markdown_table` renders the table its
README carries between ``<!-- parameters:NODE -->`` and ``<!-- /parameters -->`` (a test checks
the two agree, see :func:`readme_table_problems`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from gastro_ros.spin import NodeStartupError

__all__ = ['ParameterSpec', 'declare_parameters', 'markdown_table', 'readme_table_problems']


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

    def descriptor(self) -> ParameterDescriptor:
        descriptor = ParameterDescriptor(description=self.description,
                                         additional_constraints=self.constraints,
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


def declare_parameters(node: Node, specs: Sequence[ParameterSpec]) -> dict[str, object]:
    """Declare every spec on ``node``; their values (start-up values from files and ``-p``).

    A value of the wrong type or outside its range raises :class:`NodeStartupError` naming
    the parameter.
    """
    values = {}
    for spec in specs:
        default = spec.array_type if spec.array_type is not None else spec.default
        try:
            parameter = node.declare_parameter(spec.name, default, spec.descriptor())
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            raise NodeStartupError(f'parameter {spec.name}: {exc}') from None
        if parameter.type_ is Parameter.Type.NOT_SET and spec.array_type is not None:
            # an array declared by type only: start it as the (empty) default
            node.set_parameters([Parameter(spec.name, spec.array_type, list(spec.default))])
            parameter = node.get_parameter(spec.name)
        values[spec.name] = parameter.value
    return values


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
        meaning = spec.description + (f' ({spec.constraints})' if spec.constraints else '')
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
