"""``graph``: the simulated graph's nodes in one process, as a ROS 2 component container does.

The very node classes that ``scripts/sim_graph.sh`` starts as four processes (``sim``,
``sequencer``, ``controller``, ``recorder``), unchanged, built in one process on one rcl
context. Every topic is still published and subscribed over DDS (Fast DDS hands a sample to a
reader of the same process without the network or shared memory), so any other node (the
console, Foxglove, a probe, the rig's actuation node) sees the topic contract as ever. What one
process saves: one Python, numpy, numba and rclpy in memory instead of four; no process switch
(on a loaded machine: no wait for the scheduler) between the sim's measurement and the
controller's command; one start-up instead of four.

Executors (:func:`executor_groups`, ``--executor-threads``): the sim, the sequencer and the
controller share one rclpy EventsExecutor on one thread (:func:`gastro_ros.spin.make_executor`),
so a lockstep step goes sim -> controller -> sim without waking another thread; the recorder,
whose polled subscriptions the events executor would run, has a SingleThreadedExecutor and a
thread of its own. The burst groups (:class:`gastro_ros.bursts.BurstSubscriptions`) do not
linger then: the peer's messages come from the same thread. ``--executor-threads per-node``, or
``GASTRO_EXECUTOR=single`` (rclpy's SingleThreadedExecutor everywhere), gives each node an
executor and a thread of its own, the sim and the controller lingering for their next messages
inside their callbacks (GIL released while waiting). The log names each executor.

Command line, as a node's: ``ros2 run gastro_sim graph [--nodes LIST] [--executor-threads
shared|per-node] --ros-args -r __ns:=/gastro --params-file FILE ...``. Sections address the
nodes by their names (``/**/sim``, ...). A ``-r __node:=NAME`` (``scripts/launch.sh`` adds one)
is dropped: the nodes keep their own names. The parameter files are checked whole at start, as
``scripts/launch.sh`` checks a graph of processes (:mod:`gastro_ros.graph_parameters`): a value
that no node here declares, or a section that reaches none, stops the process with exit 2, one
line per problem naming file and line. The process ends when the sim ends its run
(``max_duration_s``), on Ctrl-C / SIGTERM, or when a node fails; the recorder closes its bag.
Exit code: 0, 2 for a start-up error, 1 when the recorder had to stop recording.
"""

from __future__ import annotations

import argparse
import sys
import threading
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.node import Node

from gastro_ros.bursts import set_lingering_allowed
from gastro_ros.graph_parameters import DeclaredParameters, graph_problems, read_sections
from gastro_ros.parameter_files import override_names, parameter_files
from gastro_ros.spin import (
    ExecutorChoiceError,
    NodeStartupError,
    begin_spinning,
    executor_choice,
    init_or_exit,
    make_executor,
    never_run_entities,
    spin_executor,
    startup_error_line,
)

__all__ = ['NODES', 'executor_groups', 'main', 'without_node_remap', 'without_ros_arguments']

#: the nodes this process can hold, in the order they are built (the recorder first: it
#: subscribes to the graph's topics before anything is published on them)
NODES = ('recorder', 'sim', 'sequencer', 'controller')


def without_node_remap(argv: Sequence[str]) -> list[str]:
    """``argv`` without ``-r/--remap __node:=NAME`` (it would give every node one name)."""
    out: list[str] = []
    skip = False
    for index, arg in enumerate(argv):
        if skip:
            skip = False
            continue
        following = argv[index + 1] if index + 1 < len(argv) else ''
        if arg in ('-r', '--remap') and following.startswith(('__node:=', '__name:=')):
            skip = True
            continue
        out.append(arg)
    return out


def without_ros_arguments(argv: Sequence[str]) -> list[str]:
    """``argv`` without its ``--ros-args ... [--]`` blocks, split as rcl splits them but not
    parsed: rclpy's ``remove_ros_args`` parses them and raises a traceback on a parameter file
    that is not YAML, before :func:`gastro_ros.spin.init_or_exit` could say it in one line."""
    out: list[str] = []
    inside = False
    for arg in argv:
        if inside:
            inside = arg != '--'
        elif arg == '--ros-args':
            inside = True
        else:
            out.append(arg)
    return out


def _factories(failure: list[str]) -> dict[str, Callable[[], Node]]:
    # imported here: a node class pulls in its package (the recorder: rosbags, mcap)
    from gastro_bags.recorder_node import RecorderNode
    from gastro_control.controller_node import ControllerNode
    from gastro_sequencer.sequencer_node import SequencerNode
    from gastro_sim.sim_node import SimNode
    return {'recorder': lambda: RecorderNode(failure=failure), 'sim': SimNode,
            'sequencer': SequencerNode, 'controller': ControllerNode}


def _command_line_problems(argv: Sequence[str], nodes: Sequence[Node]) -> list[str]:
    declared = [DeclaredParameters(node.get_fully_qualified_name(),
                                   frozenset(node.list_parameters([], 0).names))
                for node in nodes]
    sections = [section for path in parameter_files(argv) for section in read_sections(path)]
    problems = graph_problems(sections, declared)
    every_name = frozenset().union(*(record.names for record in declared))
    problems += [f'-p {name}: no node of this process declares it' for name in
                 override_names(argv) if name not in every_name]
    return problems


def main(args: Sequence[str] | None = None) -> int:
    """``ros2 run gastro_sim graph``."""
    argv = without_node_remap(sys.argv if args is None else args)
    own = without_ros_arguments(argv)[1:]
    parser = argparse.ArgumentParser(prog='graph', description=__doc__.split('\n\n')[0])
    parser.add_argument('--nodes', default=','.join(NODES),
                        help=f'which nodes, comma-separated (default {",".join(NODES)})')
    parser.add_argument('--executor-threads', choices=('shared', 'per-node'), default='shared',
                        help='shared (default): the nodes the events executor can run share '
                        'one executor and thread; per-node: an executor and a thread each')
    options = parser.parse_args(own)
    chosen = [name.strip() for name in options.nodes.split(',') if name.strip()]
    unknown = sorted(set(chosen) - set(NODES))
    if unknown or 'sim' not in chosen:
        print(f'error: --nodes: {", ".join(unknown) or "sim missing"} (from {", ".join(NODES)};'
              ' the sim ends the run)', file=sys.stderr)
        return 2
    refused = init_or_exit(argv)
    if refused is not None:
        return refused
    failure: list[str] = []
    nodes: list[Node] = []
    code = 0
    try:
        factories = _factories(failure)
        for name in NODES:
            if name in chosen:
                nodes.append(factories[name]())
        problems = _command_line_problems(argv, nodes)
        if problems:
            raise NodeStartupError('; '.join(problems))
        code = _spin_each(nodes, shared=options.executor_threads == 'shared')
    except (NodeStartupError, ExecutorChoiceError) as exc:
        print(f'error: {startup_error_line(exc, argv)}', file=sys.stderr)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            if hasattr(node, 'close_bag'):
                node.close_bag()
            node.destroy_node()
        rclpy.try_shutdown()
    if failure:
        print(f'error: {failure[0]}', file=sys.stderr)
        return 1
    return code


def executor_groups(nodes: Sequence[Node], *, shared: bool) -> list[list[Node]]:
    """Which nodes share an executor: with ``shared``, every node the events executor can run
    (no polled entity, :func:`gastro_ros.spin.never_run_entities`) on one, each other node on
    one of its own; without, one per node."""
    if not shared:
        return [[node] for node in nodes]
    runnable = [node for node in nodes if not never_run_entities(node)]
    groups = [runnable] if runnable else []
    return groups + [[node] for node in nodes if node not in runnable]


def _spin_each(nodes: Sequence[Node], *, shared: bool = True) -> int:
    """Spin the nodes, an executor and a thread per group (:func:`executor_groups`), until the
    context shuts down.

    Sharing needs the events executor (``GASTRO_EXECUTOR`` not ``single``): under it a message
    published in a callback is delivered by the middleware in the publishing call and queued
    for the same executor, so the lockstep loop (sim -> controller -> sim) runs on one thread
    with no hand-over between threads (each waits for the scheduler and the GIL: most of a
    step's wall time on a loaded machine, measured). The burst groups' lingering is forbidden
    then (:func:`gastro_ros.bursts.set_lingering_allowed`): a node waiting inside its callback
    for its peer's messages would wait for itself.
    """
    errors: list[BaseException] = []

    def spin(executor: Executor, node: Node) -> None:
        try:
            spin_executor(executor, node.context)
        except ExternalShutdownException:
            pass
        except BaseException as exc:  # noqa: BLE001 - reported below, and the graph stops
            if rclpy.ok():
                errors.append(exc)
                rclpy.try_shutdown()
    shared = shared and executor_choice() != 'single'
    executors: list[tuple[Executor, list[Node]]] = []
    threads = []
    for group in executor_groups(nodes, shared=shared):
        executor, line = make_executor(group, context=group[0].context)
        names = ', '.join(node.get_name() for node in group)
        if len(group) > 1:
            if isinstance(executor, Executor):
                # not the events executor after all (its import failed): one thread per node
                executor.shutdown()
                return _spin_each(nodes, shared=False)
            set_lingering_allowed(False)
        group[0].get_logger().info(f'{line}, thread of {names}')
        executors.append((executor, group))
        threads.append(threading.Thread(target=spin, args=(executor, group[0]),
                                        name=names, daemon=True))
    # a stop signal now asks each spin to return (gastro_ros.spin); the context is shut down
    # below, once no callback runs
    begin_spinning()
    for thread in threads:
        thread.start()
    try:
        while any(thread.is_alive() for thread in threads):
            for thread in threads:
                thread.join(timeout=0.2)   # short joins: the main thread takes the signal
    finally:
        rclpy.try_shutdown()
        for thread in threads:
            thread.join(timeout=10.0)
        for executor, group in executors:
            executor.shutdown(timeout_sec=1.0)
            # the events executor holds the nodes' entities: let go before they are destroyed
            for node in group:
                executor.remove_node(node)
    if errors:
        raise errors[0]
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
