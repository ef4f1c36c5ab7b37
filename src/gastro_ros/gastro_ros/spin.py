"""Start-up and spinning: the body of every gastro node's ``main()``, and the executor choice.

The executor: rclpy's ``SingleThreadedExecutor`` rebuilds its wait set over every entity of
its nodes at each spin (measured: about half of a gastro node's CPU at 200 Hz). The C++
``rclpy.experimental.EventsExecutor`` (rclpy >= 7.1.4) is told by the middleware which entity is
ready and keeps its timers in C++: no rebuild. :func:`make_executor` picks it where it runs
every callback right, and the ``SingleThreadedExecutor`` otherwise:

* the events executor ignores callback groups: a subscription in a group that never runs it
  (:class:`gastro_ros.polled.PolledGroup`: its node takes the samples itself, the recorder,
  actuation, the console) would have its samples taken and handed to its callback, so a node
  holding one gets the ``SingleThreadedExecutor``;
* the import fails (rclpy < 7.1.4, e.g. an older apt-installed Jazzy);
* ``GASTRO_EXECUTOR=single`` in the environment (``events`` asks for the events executor; unset
  or ``auto``: the events executor where it is right).

Its ``spin()`` without a timeout never gives the GIL back in the PyPI rclpy 7.1.6 (measured:
one timer callback, then 100 % of a core and no other thread runs), so :func:`spin_executor`
spins either executor in slices of :data:`EVENTS_SPIN_SLICE_S`, as its
``spin_until_future_complete`` with a timeout, which serves timers (wall and sim time),
subscriptions, services and guard conditions; it raises ``ExternalShutdownException`` at
shutdown as ``Executor.spin`` does.

Stopping (Ctrl-C, SIGTERM): rclpy's own signal handler shuts the context down at once, from
the signal, and Python raises KeyboardInterrupt in the main thread, both in the middle of
whatever callback runs: a timer that publishes then fails ("publisher's context is invalid", or
the KeyboardInterrupt itself), and the events executor logs ``[FATAL] Exception in 'timers'
callback`` with a traceback (the exit code was right). :func:`init_or_exit` therefore starts
rclpy without its signal handler and installs :func:`_on_stop_signal`: while the nodes spin
(:func:`begin_spinning`) a signal only asks for the stop, which :func:`spin_executor` sees
between callbacks (within :data:`EVENTS_SPIN_SLICE_S`); the nodes then shut down on a valid
context (a node's ``on_shutdown`` can still publish). Before that (a node still being built) it
raises KeyboardInterrupt as Python's handler does. A third signal ends the process at once.
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable, Sequence
from typing import TypeVar

import rclpy
from rclpy.context import Context
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from gastro_description.rig import Rig, RigDescriptionError, default_rig_file, load_rig
from gastro_ros.graph_parameters import DECLARED_DIR_ENV, write_declared
from gastro_ros.parameter_files import parameter_problems, syntax_problems, value_source
from gastro_ros.rclpy_private import RCLError

__all__ = ['EVENTS_SPIN_SLICE_S', 'EXECUTOR_CHOICES', 'EXECUTOR_ENV', 'STOP_SIGNALS',
           'ExecutorChoiceError', 'NodeStartupError', 'begin_spinning', 'check_command_line',
           'declare_rig', 'executor_choice', 'init_or_exit', 'stop_requested',
           'make_executor', 'never_run_entities', 'spin_executor', 'spin_node',
           'startup_error_line']

#: environment variable that picks the executor of every gastro node (see the module docstring)
EXECUTOR_ENV = 'GASTRO_EXECUTOR'
#: its values: ``auto`` (the events executor where it runs every callback right), ``events``
#: (the same, said on purpose), ``single`` (rclpy's SingleThreadedExecutor everywhere)
EXECUTOR_CHOICES = ('auto', 'events', 'single')
#: wall time of one slice of a spin (s): how often it checks the context and a stop request
EVENTS_SPIN_SLICE_S = 0.1
#: the signals that stop a node (see the module docstring)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: this process's stop state: whether its nodes spin, the stop signals received (appended by
#: the handler: no lock a signal could find held)
_stop_state: dict[str, object] = {'spinning': False, 'signals': []}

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


class ExecutorChoiceError(ValueError):
    """``GASTRO_EXECUTOR`` holds a value that is not one of :data:`EXECUTOR_CHOICES`."""


def executor_choice(environ: dict[str, str] | None = None) -> str:
    """The executor asked for in ``GASTRO_EXECUTOR`` (``auto`` when unset or empty)."""
    value = (os.environ if environ is None else environ).get(EXECUTOR_ENV, '').strip().lower()
    value = value or 'auto'
    if value not in EXECUTOR_CHOICES:
        raise ExecutorChoiceError(f'{EXECUTOR_ENV}={value!r}: expected one of '
                                  f'{", ".join(EXECUTOR_CHOICES)}')
    return value


def never_run_entities(node: Node) -> list[str]:
    """The subscriptions and timers of ``node`` whose callback group refuses to run them.

    Asked before the node spins (nothing runs yet, so a mutually exclusive group says yes): a
    refusal then means a group that never runs its entities, a polled group.
    """
    refused = [f'subscription {entity.topic_name}' for entity in node.subscriptions
               if not entity.callback_group.can_execute(entity)]
    refused += ['timer' for entity in node.timers
                if not entity.callback_group.can_execute(entity)]
    return refused


def _events_executor_class() -> tuple[Callable[..., object] | None, str]:
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError as exc:
        return None, f'rclpy.experimental.EventsExecutor cannot be imported ({exc})'
    return EventsExecutor, ''


def make_executor(nodes: Sequence[Node], *, context: Context | None = None,
                  choice: str | None = None) -> tuple[Executor, str]:
    """An executor for ``nodes`` (added to it), and one line saying which and why.

    ``choice`` is one of :data:`EXECUTOR_CHOICES` (None: :func:`executor_choice`).
    """
    choice = executor_choice() if choice is None else choice
    if choice not in EXECUTOR_CHOICES:
        raise ExecutorChoiceError(f'executor {choice!r}: expected one of '
                                  f'{", ".join(EXECUTOR_CHOICES)}')
    reason = f'{EXECUTOR_ENV}=single'
    events = None
    if choice != 'single':
        refused = [f'{node.get_name()}: {what}' for node in nodes
                   for what in never_run_entities(node)]
        if refused:
            reason = (f'polled entities, which the events executor would run ({refused[0]}'
                      f'{f" and {len(refused) - 1} more" if len(refused) > 1 else ""})')
        else:
            events, reason = _events_executor_class()
    if events is not None:
        executor = events(context=context)
        line = 'executor: events (rclpy.experimental.EventsExecutor)'
    else:
        executor = SingleThreadedExecutor(context=context)
        line = f'executor: single-threaded (rclpy SingleThreadedExecutor: {reason})'
    for node in nodes:
        executor.add_node(node)
    return executor, line


def stop_requested() -> bool:
    """Whether a stop signal arrived since :func:`init_or_exit` installed the handler."""
    return bool(_stop_state['signals'])


def begin_spinning() -> None:
    """From now on a stop signal asks :func:`spin_executor` to return instead of raising
    KeyboardInterrupt (see the module docstring)."""
    _stop_state['spinning'] = True


def _on_stop_signal(signum: int, _frame: object) -> None:
    signals = _stop_state['signals']
    signals.append(signum)
    if len(signals) >= 3:
        # asked three times: the stop hangs; end the process as the signal's default does
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
    if not _stop_state['spinning']:
        raise KeyboardInterrupt(signal.Signals(signum).name)


def _install_stop_handlers() -> bool:
    """Install :func:`_on_stop_signal` for :data:`STOP_SIGNALS`; False off the main thread
    (Python allows handlers only there: rclpy's own then stay)."""
    try:
        for signum in STOP_SIGNALS:
            signal.signal(signum, _on_stop_signal)
    except ValueError:
        return False
    _stop_state['signals'] = []
    _stop_state['spinning'] = False
    return True


def spin_executor(executor: Executor, context: Context | None = None) -> None:
    """Spin ``executor`` until a stop signal (returns) or until its context shuts down (raises
    ``ExternalShutdownException`` then, as ``Executor.spin`` does)."""
    context = context or rclpy.get_default_context()
    while not stop_requested():
        if not context.ok():
            raise ExternalShutdownException()
        # a fresh future each slice: rclpy's executor adds a done-callback to it every call
        executor.spin_until_future_complete(Future(), timeout_sec=EVENTS_SPIN_SLICE_S)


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


def init_or_exit(argv: Sequence[str]) -> int | None:
    """``rclpy.init(args=argv)`` after checking the parameter files' syntax; None once it is
    initialised, else the exit code (2) after one ``error:`` line on stderr, never a traceback.

    It also installs the stop-signal handlers (see the module docstring). Refused: a
    parameter file that is not YAML (file, line, column: checked before rcl reads it,
    which would raise an RCLError naming neither), and ROS arguments rcl cannot parse (its
    message's first line). The start-up of :func:`spin_node` and of a process holding several
    nodes (``gastro_sim graph``).
    """
    problems = syntax_problems(argv)
    if problems:
        print(f'error: {"; ".join(problems)}', file=sys.stderr)
        return 2
    own_handlers = _install_stop_handlers()
    try:
        rclpy.init(args=list(argv), signal_handler_options=(
            SignalHandlerOptions.NO if own_handlers else None))
    except RCLError as exc:
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f'error: cannot parse the ROS arguments ({detail})', file=sys.stderr)
        return 2
    return None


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
    refused = init_or_exit(argv)
    if refused is not None:
        return refused
    node = None
    executor = None
    try:
        node = node_factory()
        check_command_line(node, argv)
        executor, line = make_executor([node], context=node.context)
        node.get_logger().info(line)
        begin_spinning()
        spin_executor(executor, node.context)
    except (NodeStartupError, ExecutorChoiceError, InvalidParameterTypeException,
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
            if executor is not None:
                # the events executor holds the node's entities: let go before they are
                # destroyed
                executor.remove_node(node)
                executor.shutdown(timeout_sec=1.0)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
