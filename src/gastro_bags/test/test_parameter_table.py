"""One declaration per parameter: the recorder's README table and its node agree."""

from __future__ import annotations

from pathlib import Path

from gastro_bags.recorder_node import PARAMETERS
from gastro_ros.parameters import readme_table_problems

README = Path(__file__).resolve().parents[1] / 'README.md'


def test_readme_table_matches_the_declarations() -> None:
    problems = readme_table_problems(README.read_text(encoding='utf-8'), 'recorder', PARAMETERS)
    assert not problems, problems[0]
