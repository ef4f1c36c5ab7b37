"""One declaration per parameter: the README table, config/actuation.yaml and the node agree."""

from __future__ import annotations

from pathlib import Path

import rclpy
from rclpy.parameter import Parameter

from gastro_actuation.actuation_node import PARAMETERS, ActuationNode
from gastro_ros.parameters import file_problems, readme_table_problems
from gastro_testing.declarations import assert_declares_exactly

PACKAGE = Path(__file__).resolve().parents[1]


def test_readme_table_matches_the_declarations() -> None:
    problems = readme_table_problems((PACKAGE / 'README.md').read_text(encoding='utf-8'),
                                     'actuation', PARAMETERS)
    assert not problems, problems[0]


def test_the_parameter_file_holds_only_declared_values_of_the_right_type() -> None:
    path = str(PACKAGE / 'config' / 'actuation.yaml')
    assert file_problems(path, PARAMETERS, node_fqn='/gastro/actuation') == []


def test_the_node_declares_exactly_these_with_their_descriptions() -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = ActuationNode(context=context,
                             parameter_overrides=[Parameter('backend', value='dry_run')])
        assert_declares_exactly(node, PARAMETERS, check_defaults=False)
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
