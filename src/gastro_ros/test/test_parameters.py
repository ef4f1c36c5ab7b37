"""ParameterSpec: one declaration checks types, ranges and choices, files and the README table."""

from __future__ import annotations

from pathlib import Path

import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from gastro_ros.parameter_files import value_source
from gastro_ros.parameters import (
    ParameterSpec,
    ParameterValueError,
    declare_parameters,
    file_problems,
    markdown_table,
    readme_table_problems,
    readme_with_table,
)
from gastro_ros.spin import startup_error_line

SPECS = (
    ParameterSpec('mode', 'fast', 'how', choices=('fast', 'slow'), read_only=True),
    ParameterSpec('rate_hz', 100.0, 'rate', '1 .. 1000', low=1.0, high=1000.0),
    ParameterSpec('retries', 2, 'retries', low=0, high=10),
    ParameterSpec('verify', True, 'check'),
    ParameterSpec('topics', [], 'names', array_type=Parameter.Type.STRING_ARRAY),
)


def test_problem_names_type_range_and_choices() -> None:
    mode, rate, retries, verify, topics = SPECS
    assert mode.problem('slow') == '' and rate.problem(5.0) == '' and retries.problem(3) == ''
    assert mode.problem('medium') == "must be one of fast, slow, got 'medium'"
    assert rate.problem(200) == ('must be a floating-point number (200.0, not 200), got 200')
    assert rate.problem(0.5) == 'must be in 1 .. 1000, got 0.5'
    assert rate.problem(float('nan')) == 'must be finite, got nan'
    assert retries.problem(True) == 'must be an integer, got True'
    assert verify.problem('yes') == "must be true or false, got 'yes'"
    assert topics.problem(['/a']) == ''


def test_parameter_file_is_checked_against_the_specs(tmp_path: Path) -> None:
    path = tmp_path / 'node.yaml'
    path.write_text('/**/node:\n  ros__parameters:\n    mode: medium\n    rate_hz: 200\n'
                    '    retries: 3\n    nonsense: 1\n/**/other:\n  ros__parameters:\n'
                    '    rate_hz: 1\n')
    assert file_problems(str(path), SPECS, node_fqn='/gastro/node') == [
        f"{path}: /**/node.ros__parameters.mode: must be one of fast, slow, got 'medium'",
        f'{path}: /**/node.ros__parameters.rate_hz: must be a floating-point number (200.0, '
        'not 200), got 200',
        f'{path}: /**/node.ros__parameters.nonsense: /gastro/node has no such parameter']


def test_the_readme_table_is_generated_and_drift_is_found() -> None:
    text = 'intro\n<!-- parameters:node -->\nold\n<!-- /parameters -->\nrest\n'
    assert readme_table_problems(text, 'node', SPECS)
    fixed = readme_with_table(text, 'node', SPECS)
    assert readme_table_problems(fixed, 'node', SPECS) == []
    assert fixed.startswith('intro\n') and fixed.endswith('rest\n')
    assert '| `mode` | `\'fast\'` | at start | how (fast \\| slow) |' in markdown_table(SPECS)
    drifted = SPECS[:1] + (ParameterSpec('rate_hz', 50.0, 'rate', '1 .. 1000'),) + SPECS[2:]
    assert readme_table_problems(fixed, 'node', drifted)


def test_the_value_comes_from_the_last_file_or_override_setting_it(tmp_path: Path) -> None:
    first, second = tmp_path / 'a.yaml', tmp_path / 'b.yaml'
    first.write_text('/**:\n  ros__parameters:\n    rate_hz: 5\n')
    second.write_text('/**/node:\n  ros__parameters:\n    retries: 1\n')
    args = ['--ros-args', '--params-file', str(first), '--params-file', str(second)]
    assert value_source(args, node_fqn='/gastro/node', name='rate_hz') == (
        str(first), '/**.ros__parameters.rate_hz')
    assert value_source(args, node_fqn='/gastro/node', name='retries') == (
        str(second), '/**/node.ros__parameters.retries')
    assert value_source(args, node_fqn='/gastro/node', name='mode') is None
    assert value_source([*args, '-p', 'rate_hz:=7.0'], node_fqn='/gastro/node',
                        name='rate_hz') == ('-p rate_hz:=7.0', '')


@pytest.mark.parametrize('override, line', [
    (Parameter('rate_hz', value=200), 'parameter rate_hz: must be a floating-point number '
     '(200.0, not 200), got 200 (integer)'),
    (Parameter('rate_hz', value=5000.0), 'parameter rate_hz: must be in 1 .. 1000, got 5000.0'),
    (Parameter('mode', value='medium'), "parameter mode: must be one of fast, slow, got "
     "'medium'"),
])
def test_a_refused_start_value_names_the_parameter(override: Parameter, line: str) -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = Node('node', context=context, parameter_overrides=[override])
        with pytest.raises(ParameterValueError) as caught:
            declare_parameters(node, SPECS)
        assert caught.value.name == override.name
        assert startup_error_line(caught.value, []) == line
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_defaults_and_read_only_empty_arrays_are_declared() -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = Node('node', context=context)
        values = declare_parameters(node, SPECS + (ParameterSpec(
            'fixed', [], 'names', array_type=Parameter.Type.STRING_ARRAY, read_only=True),))
        assert values == {'mode': 'fast', 'rate_hz': 100.0, 'retries': 2, 'verify': True,
                          'topics': [], 'fixed': []}
        assert node.describe_parameter('mode').read_only
        assert node.describe_parameter('mode').additional_constraints == 'fast | slow'
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
