"""The README's parameter table is the one the node declares from (gastro_ros.parameters)."""

from __future__ import annotations

from pathlib import Path

import rclpy

from gastro_ros.parameters import file_problems, readme_table_problems
from gastro_sequencer.sequencer_node import PARAMETERS, SequencerNode
from gastro_testing.declarations import assert_declares_exactly

README = Path(__file__).resolve().parents[1] / 'README.md'


def test_readme_table_matches_the_declarations() -> None:
    problems = readme_table_problems(README.read_text(encoding='utf-8'), 'sequencer', PARAMETERS)
    assert not problems, problems[0]


def test_the_parameter_file_holds_only_declared_values_of_the_right_type() -> None:
    path = str(README.parent / 'config' / 'sequencer.yaml')
    assert file_problems(path, PARAMETERS, node_fqn='/gastro/sequencer') == []


def test_the_node_declares_exactly_these_with_their_defaults() -> None:
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = SequencerNode(context=context)
        assert_declares_exactly(node, PARAMETERS)
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
