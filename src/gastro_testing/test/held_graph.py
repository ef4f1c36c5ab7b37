"""The lockstep graph that ``test_no_orphans.py`` stops: started by it in a pytest run of its own.

Not collected by the suite (the name does not match ``test_*.py``; pytest collects a file named
on its command line whatever its name). The test starts the installed ``sim`` (lockstep, no end
of its own), ``controller`` and ``sequencer``, each its own process group, prints
:data:`MARKER` once every start returned, and then holds the graph running until a signal ends
the run. So the orphan test's signal always lands in the test's body with the three nodes
running: never in a node's start (where one could be lost) nor after a run that ended by itself.
A run that no signal ends fails after :data:`HOLD_S`; a node that exits while held fails it too.
"""

from __future__ import annotations

import contextlib
import time

import pytest

from gastro_testing.processes import NodeProcess, isolated_ros_env

MARKER = 'held graph: sim, controller and sequencer started'
HOLD_S = 300.0


def test_graph_held_until_a_signal(tmp_path) -> None:
    env = isolated_ros_env()
    ns = ('--ros-args', '-r', '__ns:=/gastro')
    nodes = [
        NodeProcess('gastro_sim', 'sim', *ns, '-p', 'mode:=lockstep', env=env,
                    log_path=tmp_path / 'sim.log'),
        NodeProcess('gastro_control', 'controller', *ns, '-p', 'use_sim_time:=true',
                    '-p', 'trigger:=measurements', env=env, log_path=tmp_path / 'ctl.log'),
        NodeProcess('gastro_sequencer', 'sequencer', *ns, '-p', 'use_sim_time:=true', env=env,
                    log_path=tmp_path / 'seq.log'),
    ]
    with contextlib.ExitStack() as stack:
        for node in nodes:
            stack.enter_context(node)
        print(MARKER, flush=True)
        deadline = time.monotonic() + HOLD_S
        while time.monotonic() < deadline:
            ended = [' '.join(node.command[2:4]) for node in nodes if not node.running()]
            assert not ended, f'{ended} exited while the graph was held'
            time.sleep(0.1)
    pytest.fail(f'no signal ended the run within {HOLD_S:.0f} s')
