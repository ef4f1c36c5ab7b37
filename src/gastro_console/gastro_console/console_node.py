"""The ``console`` executable: the operator console, one page served on ``host:port``.

Parameters: :data:`PARAMETERS` (read at start; the package README's table is generated from
it) and ``rig_file``, the rig description (channels, limits).

The console is never in the control loop: it publishes nothing, and the rig runs on if it dies.
Who may use it: :mod:`gastro_console.security` (Host and Origin checked on every request, a
per-start token in every action; beyond loopback, in every request).
"""

from __future__ import annotations

import asyncio
import signal
import socket
import sys
import threading

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from gastro_console.ros_bridge import ConsoleBridge
from gastro_console.security import (
    TOKEN_QUERY,
    AccessPolicy,
    OriginError,
    is_loopback_host,
    operator_address,
)
from gastro_console.web import make_app, serve
from gastro_ros.parameters import ParameterSpec, declare_parameters
from gastro_ros.spin import NodeStartupError, check_command_line, declare_rig, startup_error_line

__all__ = ['PARAMETERS', 'ConsoleNode', 'main']

#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('host', '127.0.0.1', "address to bind; beyond loopback ('0.0.0.0' or the "
                  "board's address) every request needs this start's token, which the start-up "
                  'line prints in the URL to open', read_only=True),
    ParameterSpec('allowed_origins', [], 'origins (scheme://host:port) allowed besides the '
                  "console's own, e.g. a reverse proxy's; their pages still need the token",
                  read_only=True, array_type=Parameter.Type.STRING_ARRAY),
    ParameterSpec('port', 8080, 'TCP port; 0 picks a free one (tests); the address is printed '
                  'once bound (console: serving URL)', '0 .. 65535', low=0, high=65535,
                  read_only=True),
    ParameterSpec('window_s', 60.0, 'seconds of history per plot', '0.001 .. 3600', low=1e-3,
                  high=3600.0, read_only=True),
    ParameterSpec('display_hz', 30.0, 'display samples per second per line, and frames per '
                  'second per client', '0.1 .. 200', low=0.1, high=200.0, read_only=True),
    ParameterSpec('service_timeout_s', 5.0, "how long a control waits for the owning node's "
                  'reply (s)', '0.001 .. 60', low=1e-3, high=60.0, read_only=True),
)


class ConsoleNode(Node):
    """Parameters and the bridge; the web server runs beside it (see :func:`main`)."""

    def __init__(self, *, node_name: str = 'console', **kwargs: object) -> None:
        super().__init__(node_name, **kwargs)
        rig = declare_rig(self)
        values = declare_parameters(self, PARAMETERS)
        self.host = str(values['host'])
        self.port = int(values['port'])
        window_s = float(values['window_s'])
        self.display_hz = float(values['display_hz'])
        timeout_s = float(values['service_timeout_s'])
        if not self.host:
            raise NodeStartupError("parameter 'host': must not be empty")
        #: listening beyond loopback: other machines reach it without a browser's Origin
        self.beyond_loopback = not is_loopback_host(self.host)
        hostnames = (socket.gethostname(), socket.getfqdn()) if self.beyond_loopback else ()
        try:
            self.policy = AccessPolicy.create(
                allowed_origins=tuple(values['allowed_origins']), hostnames=hostnames,
                token_for_reads=self.beyond_loopback)
        except OriginError as exc:
            raise NodeStartupError(f"parameter 'allowed_origins': {exc}") from None
        self.bridge = ConsoleBridge(self, rig, window_s=window_s, display_hz=self.display_hz,
                                    service_timeout_s=timeout_s)


def _spin(executor: SingleThreadedExecutor) -> None:
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise


async def _serve_until_shutdown(node: ConsoleNode) -> None:
    loop = asyncio.get_running_loop()
    stopped = asyncio.Event()
    # Ctrl-C and SIGTERM stop the web server first; the ROS side is shut down after it (main)
    for signum in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(signum, stopped.set)

    def on_shutdown() -> None:
        # an rclpy shutdown from elsewhere stops the server too
        if not loop.is_closed():
            try:
                loop.call_soon_threadsafe(stopped.set)
            except RuntimeError:
                pass
    node.context.on_shutdown(on_shutdown)

    def ready(url: str, port: int) -> None:
        if node.beyond_loopback:
            # the operator needs the token: it is in the URL to open (the page keeps it)
            where = operator_address(node.host, socket.gethostname())
            open_url = f'http://{where}:{port}/?{TOKEN_QUERY}={node.policy.token}'
            line = (f'console: serving {url} beyond 127.0.0.1: every request needs the token; '
                    f'open {open_url}')
        else:
            line = f'console: serving {url} (loopback; actions need the token the page carries)'
        node.get_logger().info(f'{line} (the browser e-stop does not replace the hardware '
                               'e-stop)')
        print(line, flush=True)

    def refused(line: str) -> None:
        # what a foreign page (or a page of an earlier start) tried; throttled against a flood
        node.get_logger().warning(f'console: refused {line}', throttle_duration_sec=5.0)

    await serve(make_app(node.bridge, policy=node.policy, display_hz=node.display_hz,
                         on_refused=refused),
                host=node.host, port=node.port, stopped=stopped, on_ready=ready)


def main(args: list[str] | None = None) -> int:
    # the web loop owns the signals (see _serve_until_shutdown), so rclpy installs none
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    executor = None
    spinner = None
    try:
        node = ConsoleNode()
        check_command_line(node, sys.argv if args is None else args)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        spinner = threading.Thread(target=_spin, args=(executor,), name='ros')
        spinner.start()
        asyncio.run(_serve_until_shutdown(node))
    except NodeStartupError as exc:
        print(f'error: {startup_error_line(exc, sys.argv if args is None else args)}',
              file=sys.stderr)
        return 2
    except OSError as exc:
        print(f'error: cannot serve on {node.host}:{node.port}: {exc.strerror or exc}',
              file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if executor is not None:
            executor.shutdown(timeout_sec=2.0)
        if spinner is not None:
            spinner.join(timeout=5.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
