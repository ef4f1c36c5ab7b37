"""The longest test files are collected first, each file's tests together and in order."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from gastro_testing.schedule import LONGEST_FIRST, longest_first

ROOT = Path(__file__).resolve().parents[3]


def test_every_listed_file_exists_once() -> None:
    assert len(set(LONGEST_FIRST)) == len(LONGEST_FIRST)
    missing = [path for path in LONGEST_FIRST if not (ROOT / path).is_file()]
    assert not missing, f'schedule.LONGEST_FIRST names files that are gone: {missing}'


def test_listed_files_go_first_in_list_order_and_the_rest_keep_theirs() -> None:
    first, second = LONGEST_FIRST[0], LONGEST_FIRST[1]
    paths = ['src/a/test/test_x.py', second, 'src/a/test/test_x.py', first, second,
             'src/b/test/test_y.py', first]
    order = longest_first(paths)
    assert [paths[index] for index in order] == [first, first, second, second,
                                                 'src/a/test/test_x.py', 'src/a/test/test_x.py',
                                                 'src/b/test/test_y.py']
    # within one file the collected order is kept
    assert order == [3, 6, 1, 4, 0, 2, 5]


def test_pytest_collects_the_longest_file_first() -> None:
    short = 'src/gastro_testing/test/test_selection.py'
    listed = 'src/gastro_sim/test/test_fit_paper.py'
    assert short not in LONGEST_FIRST and listed in LONGEST_FIRST
    collected = subprocess.run(
        [sys.executable, '-m', 'pytest', '--collect-only', '-q', short, listed],
        cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert collected.returncode == 0, collected.stdout + collected.stderr
    files = [line.split('::')[0] for line in collected.stdout.splitlines() if '::' in line]
    assert files and files[0] == listed and files[-1] == short, files
