"""One declaration per parameter: the sim node's README table and its declarations agree."""

from __future__ import annotations

from pathlib import Path

from gastro_ros.parameters import readme_table_problems
from gastro_sim.sim_node import PARAMETERS

README = Path(__file__).resolve().parents[1] / 'README.md'


def test_readme_table_matches_the_declarations() -> None:
    problems = readme_table_problems(README.read_text(encoding='utf-8'), 'sim', PARAMETERS)
    assert not problems, problems[0]
