"""Whether a running node declares exactly its ParameterSpec list (the parameter-table tests).

Duck-typed on rclpy's Node and gastro_ros' ParameterSpec, so this test-only package needs
neither at import.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence

__all__ = ['NOT_FROM_SPECS', 'assert_declares_exactly']

#: declared by rclpy itself (use_sim_time, start_type_description_service) or by the rig loader
NOT_FROM_SPECS = frozenset({'use_sim_time', 'start_type_description_service', 'rig_file'})


def assert_declares_exactly(node, specs: Sequence, *, check_defaults: bool = True,
                            skip: Collection[str] = ()) -> None:
    """The node's parameters are the specs' names; each has its spec's description and
    read-only flag and, with ``check_defaults``, its default (names in ``skip`` were set by the
    test: only their presence is checked)."""
    declared = set(node.list_parameters([], 0).names) - NOT_FROM_SPECS
    expected = {spec.name for spec in specs}
    assert declared == expected, (f'declared but not in the specs: {sorted(declared - expected)}; '
                                  f'in the specs but not declared: {sorted(expected - declared)}')
    for spec in specs:
        if spec.name in skip:
            continue
        if check_defaults:
            value = node.get_parameter(spec.name).value
            same = list(value) == list(spec.default) if spec.array_type else value == spec.default
            assert same, f'{spec.name}: declared default {value!r}, spec {spec.default!r}'
        descriptor = node.describe_parameter(spec.name)
        assert descriptor.description == spec.description, f'{spec.name}: description differs'
        assert descriptor.read_only == spec.read_only, f'{spec.name}: read_only differs'
