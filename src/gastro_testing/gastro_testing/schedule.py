"""Which test files start first: the longest, so that the last file to finish is a short one.

pytest-xdist's ``--dist loadfile`` hands whole files to its workers in collection order (once
``--no-loadscope-reorder`` stops it from sorting them by their number of tests, which put the
one-test browser file, the longest, last: a worker ran it alone for its last 4 minutes).
:data:`LONGEST_FIRST` lists the files whose tests took longest, longest first; the pytest
plugin moves them to the front of the collection, every other file keeping its place after them.
A file missing from the list only starts later; a test checks that every listed file exists.

Measured on 2026-12-22 12:13-12:49 UTC (the whole suite, 2 workers, ``--durations=100``, at
load average 17-41 on the 2 cores: the seconds are a loaded machine's, their order is what counts).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import PurePosixPath

__all__ = ['LONGEST_FIRST', 'longest_first']

#: test files (paths from the repository root), longest first, with their loaded seconds
LONGEST_FIRST = (
    'src/gastro_sim/test/test_identify_truth.py',          # 464 s
    'src/gastro_control/test/test_tune.py',                # 270 s
    'src/gastro_console/test/test_browser.py',             # 261 s
    'src/gastro_sim/test/test_plant.py',                   # 217 s
    'src/gastro_bags/test/test_recorder.py',               # 165 s
    'src/gastro_bags/test/test_play.py',                   # 152 s
    'src/gastro_sequencer/test/test_waves.py',             # 110 s
    'src/gastro_bags/test/test_launch_recorder.py',        # 98 s
    'src/gastro_control/test/test_health_realtime_load.py',  # 88 s
    'src/gastro_sensors/test/test_node.py',                # 80 s
    'src/gastro_sim/test/test_lockstep_graph.py',          # 78 s
    'src/gastro_testing/test/test_no_orphans.py',          # 75 s
    'src/gastro_sim/test/test_rig_effects.py',             # 72 s
    'src/gastro_sim/test/test_sim_node.py',                # 70 s
    'src/gastro_control/test/test_identify.py',            # 58 s
    'src/gastro_sim/test/test_graph_node.py',              # 58 s
    'src/gastro_sim/test/test_motion_safety.py',           # 55 s
    'src/gastro_sim/test/test_batch.py',                   # 41 s
    'src/gastro_sim/test/test_health_graph.py',            # 41 s
    'src/gastro_bags/test/test_analysis.py',               # 41 s
    'src/gastro_actuation/test/test_two_hosts.py',         # 40 s
    'src/gastro_control/test/test_riccati.py',             # 40 s
    'src/gastro_bags/test/test_reference_bags.py',         # 35 s
    'src/gastro_sim/test/test_health_faults.py',           # 34 s
    'src/gastro_console/test/test_web_api.py',             # 28 s
    'src/gastro_control/test/test_contact_force.py',       # 26 s
    'src/gastro_sim/test/test_fit_paper.py',               # 26 s
)


def longest_first(paths: Sequence[str]) -> list[int]:
    """Indices that put ``paths`` (one per collected test: its file, from the repository root)
    in :data:`LONGEST_FIRST` order, every other file after them in its collected order; tests of
    one file stay together and in their order (the sort is stable)."""
    rank = {PurePosixPath(path).as_posix(): place for place, path in enumerate(LONGEST_FIRST)}
    last = len(LONGEST_FIRST)
    return sorted(range(len(paths)), key=lambda index: rank.get(paths[index], last))
