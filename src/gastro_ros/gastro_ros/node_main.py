"""The entry point of every node executable: stopped during start-up, a node exits quietly.

The console script setuptools writes for an entry point imports the function it names, then
calls it. A node module imports rclpy, numpy, its messages and the rest: a second or more on a
loaded machine, and a SIGINT in that time (Ctrl-C, or scripts/launch.sh stopping a graph that
is still starting) printed a 40-line KeyboardInterrupt traceback. The entry points name the
functions here instead: this module imports nothing but the standard library, and imports the
node's module inside ``try``. Interrupted before the node ran, the process prints nothing and
exits 130 (128 + SIGINT, as a shell reports it); once the node spins, :func:`gastro_ros.spin.
spin_node` handles Ctrl-C as before (exit 0). What remains unguarded is the interpreter's own
start and the console script's first lines (tens of milliseconds).
"""

from __future__ import annotations

import importlib

__all__ = ['INTERRUPTED_EXIT_CODE', 'NODE_MODULES', 'run_node_main']

#: exit code of a node interrupted before it ran (128 + SIGINT)
INTERRUPTED_EXIT_CODE = 130
#: every node executable (entry point name) and the module whose ``main`` it runs
NODE_MODULES = {
    'actuation': 'gastro_actuation.actuation_node',
    'recorder': 'gastro_bags.recorder_node',
    'play': 'gastro_bags.play_node',
    'console': 'gastro_console.console_node',
    'foxglove': 'gastro_console.foxglove_node',
    'contact_force': 'gastro_control.contact_force_node',
    'controller': 'gastro_control.controller_node',
    'exciter': 'gastro_control.exciter_node',
    'sensors': 'gastro_sensors.node',
    'sequencer': 'gastro_sequencer.sequencer_node',
    'sim': 'gastro_sim.sim_node',
    'graph': 'gastro_sim.graph_node',
}


def run_node_main(executable: str) -> int:
    """Import the node's module and run its ``main()``; a KeyboardInterrupt on the way is a
    quiet exit (130)."""
    try:
        module = importlib.import_module(NODE_MODULES[executable])
        return module.main()
    except KeyboardInterrupt:
        return INTERRUPTED_EXIT_CODE


def actuation() -> int:
    return run_node_main('actuation')


def recorder() -> int:
    return run_node_main('recorder')


def play() -> int:
    return run_node_main('play')


def console() -> int:
    return run_node_main('console')


def foxglove() -> int:
    return run_node_main('foxglove')


def contact_force() -> int:
    return run_node_main('contact_force')


def controller() -> int:
    return run_node_main('controller')


def exciter() -> int:
    return run_node_main('exciter')


def sensors() -> int:
    return run_node_main('sensors')


def sequencer() -> int:
    return run_node_main('sequencer')


def sim() -> int:
    return run_node_main('sim')


def graph() -> int:
    return run_node_main('graph')
