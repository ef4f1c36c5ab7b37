"""One declaration per parameter: README tables, config/controller.yaml and the nodes agree."""

from __future__ import annotations

from pathlib import Path

import pytest

from gastro_control import contact_force_node, controller_node, exciter_node
from gastro_ros.parameters import file_problems, readme_table_problems

PACKAGE = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize('node, module', [('controller', controller_node),
                                          ('exciter', exciter_node),
                                          ('contact_force', contact_force_node)])
def test_readme_table_matches_the_declarations(node: str, module: object) -> None:
    problems = readme_table_problems((PACKAGE / 'README.md').read_text(encoding='utf-8'),
                                     node, module.PARAMETERS)
    assert not problems, problems[0]


def test_the_parameter_file_holds_only_declared_values_of_the_right_type() -> None:
    path = str(PACKAGE / 'config' / 'controller.yaml')
    assert file_problems(path, controller_node.PARAMETERS,
                         node_fqn='/gastro/controller') == []


def test_every_config_option_is_a_parameter_with_its_default() -> None:
    from gastro_control.config import ControllerConfig, law_parameters
    specs = {spec.name: spec for spec in controller_node.PARAMETERS}
    defaults = ControllerConfig()
    for name in ControllerConfig.field_names():           # the fields and the laws' own
        assert specs[name].default == getattr(defaults, name)
    for name, spec in law_parameters().items():
        assert specs[name].default == spec.default
