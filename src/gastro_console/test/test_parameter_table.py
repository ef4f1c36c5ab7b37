"""One declaration per parameter: the console's README tables and its nodes agree."""

from __future__ import annotations

from pathlib import Path

import pytest

from gastro_console import console_node, foxglove_node
from gastro_ros.parameters import readme_table_problems

README = Path(__file__).resolve().parents[1] / 'README.md'


@pytest.mark.parametrize('node, module', [('console', console_node),
                                          ('foxglove', foxglove_node)])
def test_readme_table_matches_the_declarations(node: str, module: object) -> None:
    problems = readme_table_problems(README.read_text(encoding='utf-8'), node, module.PARAMETERS)
    assert not problems, problems[0]
