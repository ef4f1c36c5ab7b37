"""Start-up and spinning: the body of every gastro node's ``main()``."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import TypeVar

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from gastro_description.rig import Rig, RigDescriptionError, default_rig_file, load_rig

__all__ = ['NodeStartupError', 'declare_rig', 'parameter_files', 'spin_node']

NodeT = TypeVar('NodeT', bound=Node)


class NodeStartupError(RuntimeError):
    """A node cannot start (bad parameter, bad rig file, no device): one line, no traceback."""


def declare_rig(node: Node) -> Rig:
    """Declare ``rig_file`` and load the rig, or raise :class:`NodeStartupError`."""
    path = node.declare_parameter('rig_file', str(default_rig_file())).value
    try:
        return load_rig(path or None)
    except RigDescriptionError as exc:
        raise NodeStartupError(str(exc)) from None


def parameter_files(args: Sequence[str]) -> list[str]:
    """The ``--params-file`` arguments of a ROS command line, in order."""
    return [args[i + 1] for i, arg in enumerate(args[:-1]) if arg == '--params-file']


def spin_node(node_factory: Callable[[], NodeT], args: Sequence[str] | None = None,
              *, on_shutdown: Callable[[NodeT], None] | None = None) -> int:
    """Init, build the node, spin until Ctrl-C / shutdown, clean up; the body of every main().

    A :class:`NodeStartupError` while building the node prints one line to stderr and returns 2.
    ``on_shutdown`` runs before the node is destroyed (actuation puts outputs safe there).
    """
    rclpy.init(args=args)
    node = None
    try:
        node = node_factory()
        rclpy.spin(node)
    except (NodeStartupError, InvalidParameterTypeException,
            InvalidParameterValueException) as exc:
        # rclpy's own exceptions come from declare_parameter (a value of the wrong type, say
        # 30 for a double, in a parameter file): name the file too, not only the key.
        message = str(exc) if isinstance(exc, NodeStartupError) else f'parameter: {exc}'
        files = parameter_files(sys.argv if args is None else args)
        if files and 'parameter' in message:
            message += f' (parameter files given: {", ".join(files)})'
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
