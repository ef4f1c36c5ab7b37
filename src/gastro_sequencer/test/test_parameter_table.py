"""The README's parameter table is the one the node declares from (gastro_ros.parameters)."""

from __future__ import annotations

from pathlib import Path

import rclpy

from gastro_ros.parameters import file_problems, readme_table_problems
from gastro_sequencer.sequencer_node import PARAMETERS, SequencerNode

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
        # rclpy's own: use_sim_time, start_type_description_service; the rig: rig_file
        declared = set(node.list_parameters([], 0).names) - {
            'use_sim_time', 'start_type_description_service', 'rig_file'}
        assert declared == {spec.name for spec in PARAMETERS}
        for spec in PARAMETERS:
            value = node.get_parameter(spec.name).value
            assert list(value) == list(spec.default) if spec.array_type else value == spec.default
            descriptor = node.describe_parameter(spec.name)
            assert descriptor.description == spec.description
            assert descriptor.read_only == spec.read_only
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
