"""Start-up and spinning: the body of every gastro node's ``main()``."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from typing import TypeVar

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from gastro_description.rig import Rig, RigDescriptionError, default_rig_file, load_rig
from gastro_ros.graph_parameters import DECLARED_DIR_ENV, write_declared
from gastro_ros.parameter_files import parameter_problems, syntax_problems, value_source
from gastro_ros.rclpy_private import RCLError

__all__ = ['NodeStartupError', 'check_command_line', 'declare_rig', 'spin_node',
           'startup_error_line']

NodeT = TypeVar('NodeT', bound=Node)


class NodeStartupError(RuntimeError):
    """A node cannot start (bad parameter, bad rig file, no device): one line, no traceback."""


def startup_error_line(exc: Exception, argv: Sequence[str], node_fqn: str = '') -> str:
    """A node's start failure as one line; a refused start value names where it came from:
    the parameter file and key, or the ``-p``.

    ``exc`` carries the parameter's name (``name`` of gastro_ros.parameters'
    ParameterValueError, the second argument of rclpy's parameter exceptions).
    """
    if isinstance(exc, NodeStartupError) and not hasattr(exc, 'name'):
        return str(exc)
    name = getattr(exc, 'name', None) or (exc.args[1] if len(exc.args) > 1 else None)
    problem = getattr(exc, 'problem', None) or str(exc)
    node_fqn = getattr(exc, 'node_fqn', '') or node_fqn
    source = value_source(argv, node_fqn=node_fqn, name=name) if name and node_fqn else None
    if source is None:
        return f'parameter {name}: {problem}' if name else str(exc)
    where, key = source
    return f'{where}: {key}: {problem}' if key else f'{where}: {problem}'


def declare_rig(node: Node) -> Rig:
    """Declare ``rig_file`` and load the rig, or raise :class:`NodeStartupError`."""
    path = node.declare_parameter('rig_file', str(default_rig_file())).value
    try:
        return load_rig(path or None)
    except RigDescriptionError as exc:
        raise NodeStartupError(str(exc)) from None


def check_command_line(node: Node, argv: Sequence[str]) -> None:
    """Refuse a value on the command line that ``node`` does not declare (rcl would ignore it),
    then write what it declares where the graph's parameter check reads it: launch.sh names the
    directory in ``GASTRO_DECLARED_PARAMETERS_DIR`` (a node started alone writes nothing)."""
    declared = node.list_parameters([], 0).names
    problems = parameter_problems(argv, node_fqn=node.get_fully_qualified_name(),
                                  declared=declared)
    if problems:
        raise NodeStartupError('; '.join(problems))
    directory = os.environ.get(DECLARED_DIR_ENV)
    if directory:
        write_declared(directory, node.get_fully_qualified_name(), declared)


def spin_node(node_factory: Callable[[], NodeT], args: Sequence[str] | None = None,
              *, on_shutdown: Callable[[NodeT], None] | None = None) -> int:
    """Init, build the node, spin until Ctrl-C / shutdown, clean up; the body of every main().

    Anything wrong at start prints one line to stderr and returns 2, never a traceback: a
    parameter file that is not YAML (file, line, column; checked before rcl reads it), ROS
    arguments rcl cannot parse, a :class:`NodeStartupError` while building the node, a value of
    the wrong type, and a value on the command line for a parameter the node does not declare
    (file, key and the nearest declared name: rcl would ignore it silently).
    ``on_shutdown`` runs before the node is destroyed (actuation puts outputs safe there).
    """
    argv = list(sys.argv if args is None else args)
    problems = syntax_problems(argv)
    if problems:
        print(f'error: {"; ".join(problems)}', file=sys.stderr)
        return 2
    try:
        rclpy.init(args=args)
    except RCLError as exc:
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f'error: cannot parse the ROS arguments ({detail})', file=sys.stderr)
        return 2
    node = None
    try:
        node = node_factory()
        check_command_line(node, argv)
        rclpy.spin(node)
    except (NodeStartupError, InvalidParameterTypeException,
            InvalidParameterValueException) as exc:
        # A refused start value (gastro_ros.parameters' ParameterValueError, or rclpy's own
        # from a bare declare_parameter): the file and key it came from, or the -p.
        message = startup_error_line(
            exc, argv, node.get_fully_qualified_name() if node is not None else '')
        print(f'error: {message}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        # A signal that lands while rclpy prepares its next wait surfaces as an RCLError
        # ("context is not valid") instead of ExternalShutdownException: that is a shutdown too.
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            if on_shutdown is not None:
                on_shutdown(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
