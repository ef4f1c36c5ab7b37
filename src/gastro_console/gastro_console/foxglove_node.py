"""The ``foxglove`` executable: a Foxglove WebSocket server (foxglove-sdk) mirroring the contract
topics, for the Foxglove app, Lichtblick and PlotJuggler's Foxglove-bridge plugin.

Channels: the contract topics (:func:`~gastro_console.foxglove_schema.contract_topics`), schema
encoding ``ros2msg``, message encoding ``cdr`` (the bytes as the graph sent them). Read-only
unless ``services`` is true: then the console's allow-list as services and nothing else
(releasing the e-stop takes a second call within 10 s); never client publish, never parameters.
Subprotocol ``foxglove.sdk.v1`` (the SDK refuses ``foxglove.websocket.v1``).

Who may connect: the SDK's server listens only on loopback behind TLS no browser trusts; the
public ``host:port`` is :class:`~gastro_console.foxglove_gate.FoxgloveGate`, which checks Host and
Origin on every upgrade, and the per-start token when ``services`` is on or ``host`` is beyond
loopback (the start-up line prints the URL with it).

Like the console, it never slows the graph: subscriptions are best effort with short queues,
taken as bytes on a steady timer (what is not taken in time is dropped).

Parameters: :data:`PARAMETERS` (read at start; the package README's table is generated from
it) and ``rig_file``, the rig description (channel names).
"""

from __future__ import annotations

import importlib
import socket
import sys
import threading

import foxglove
from foxglove import Capability, MessageSchema, Schema, Service, ServiceSchema
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from gastro_console.actions import CONFIRM_FIRST, ActionReply
from gastro_console.foxglove_gate import FoxgloveGate, GateError, internal_tls
from gastro_console.foxglove_schema import (
    FoxgloveService,
    ServiceRequestError,
    console_typestore,
    contract_topics,
    foxglove_services,
    message_definition,
)
from gastro_console.ros_bridge import ConsoleBridge, PolledGroup
from gastro_console.security import (
    TOKEN_QUERY,
    AccessPolicy,
    ConfirmationBook,
    OriginError,
    is_loopback_host,
    operator_address,
)
from gastro_ros.parameters import ParameterSpec, declare_parameters
from gastro_ros.rclpy_private import take_messages
from gastro_ros.spin import NodeStartupError, declare_rig, spin_node

__all__ = ['PARAMETERS', 'FoxgloveNode', 'main']

#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('host', '127.0.0.1', 'bind address; beyond loopback every connection needs '
                  "this start's token (the start-up line prints the URL with it)",
                  read_only=True),
    ParameterSpec('port', 8765, 'WebSocket port; 0 picks a free one; the address is printed '
                  'once bound', '0 .. 65535', low=0, high=65535, read_only=True),
    ParameterSpec('poll_hz', 100.0, 'takes of the queued samples per second', '1 .. 1000',
                  low=1.0, high=1000.0, read_only=True),
    ParameterSpec('service_timeout_s', 5.0, 'how long a service call waits for the owning node '
                  '(s)', '0.001 .. 60', low=1e-3, high=60.0, read_only=True),
    ParameterSpec('services', False, "offer the console's allow-listed actions (e-stop, wave, "
                  'controller, recording) as services; then every connection needs the token',
                  read_only=True),
    ParameterSpec('allowed_origins', [], 'browser origins (scheme://host:port) allowed to '
                  'connect, e.g. https://app.foxglove.dev; clients that send no Origin are not '
                  'affected', read_only=True, array_type=Parameter.Type.STRING_ARRAY),
)

MIRROR_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=64,
                        reliability=ReliabilityPolicy.BEST_EFFORT)


def _message_class(msgtype: str) -> type:
    package, _, name = msgtype.partition('/msg/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


class FoxgloveNode(Node):
    """Mirrors the contract topics onto a Foxglove server; offers the allow-listed services."""

    def __init__(self, *, node_name: str = 'foxglove', **kwargs: object) -> None:
        super().__init__(node_name, **kwargs)
        rig = declare_rig(self)
        values = declare_parameters(self, PARAMETERS)
        host = str(values['host'])
        port = int(values['port'])
        poll_hz = float(values['poll_hz'])
        timeout_s = float(values['service_timeout_s'])
        self.services_on = bool(values['services'])
        beyond_loopback = not is_loopback_host(host)
        try:
            self.policy = AccessPolicy.create(
                allowed_origins=tuple(values['allowed_origins']),
                hostnames=(socket.gethostname(), socket.getfqdn()) if beyond_loopback else (),
                token_for_reads=beyond_loopback)
        except OriginError as exc:
            raise NodeStartupError(f"parameter 'allowed_origins': {exc}") from None
        # a second call from the same client within the time confirms a CONFIRM_FIRST action
        self._confirmations = ConfirmationBook()
        self._confirm_nonce: dict[tuple[int, str], str] = {}
        self._confirm_lock = threading.Lock()
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._typestore = console_typestore()
        # the bridge gives the services their allow-list, presence checks and replies
        self.bridge = ConsoleBridge(self, rig, service_timeout_s=float(timeout_s))
        self._foxglove_context = foxglove.Context()
        self._polled = PolledGroup()
        self._mirrors: list[tuple[object, foxglove.Channel]] = []
        for spec in contract_topics(self.get_namespace(), tuple(rig.channel_names)):
            channel = foxglove.Channel(
                spec.topic, message_encoding='cdr', context=self._foxglove_context,
                schema=Schema(name=spec.msgtype, encoding='ros2msg',
                              data=message_definition(self._typestore, spec.msgtype)))
            subscription = self.create_subscription(
                _message_class(spec.msgtype), spec.topic, _never_called, MIRROR_QOS, raw=True,
                callback_group=self._polled)
            self._mirrors.append((subscription, channel))
        services = ([self._service(spec) for spec in foxglove_services(self.get_namespace())]
                    if self.services_on else [])
        self.server = None
        self.gate = None
        try:
            tls = internal_tls()
            # the SDK's server: loopback, TLS with this start's certificate (no browser trusts
            # it), reached only through the gate
            self.server = foxglove.start_server(
                name='gastro', host='127.0.0.1', port=0, context=self._foxglove_context,
                capabilities=[Capability.Services] if services else [],
                supported_encodings=['cdr'], services=services or None,
                tls_cert=tls.cert_pem, tls_key=tls.key_pem)
            self.gate = FoxgloveGate(
                policy=self.policy, host=host, port=port, upstream_port=self.server.port,
                upstream_sha256=tls.sha256, token_required=self.services_on or beyond_loopback,
                on_refused=self._log_refusal)
            bound = self.gate.start()
            self.get_logger().info(f'foxglove: internal server wss://127.0.0.1:{self.server.port} '
                                   "(this start's certificate; reached through the gate only)")
        except GateError as exc:
            self.close()
            raise NodeStartupError(f'foxglove: {exc}') from None
        except Exception as exc:  # noqa: BLE001 - the SDK raises its own RuntimeError kinds
            self.close()
            raise NodeStartupError(f'foxglove: cannot serve on {host}:{port}: {exc}') from None
        self.url = f'ws://{host if ":" not in host else f"[{host}]"}:{bound}'
        self.create_timer(1.0 / poll_hz, self._mirror, clock=self._steady)
        if not self.gate.token_required:
            line = f'foxglove: serving {self.url} (read-only; services:=true offers the actions)'
        elif not beyond_loopback:
            line = (f'foxglove: serving {self.url}/?{TOKEN_QUERY}={self.policy.token} (services '
                    'on: every connection needs the token)')
        else:
            where = operator_address(host, socket.gethostname())
            line = (f'foxglove: serving {self.url} beyond 127.0.0.1 '
                    f'({"services on" if self.services_on else "read-only"}): every connection '
                    f'needs the token; connect to ws://{where}:{bound}/?{TOKEN_QUERY}='
                    f'{self.policy.token}')
        self.get_logger().info(f'{line}; {len(self._mirrors)} topics, {len(services)} services')
        print(line, flush=True)

    def _log_refusal(self, message: str) -> None:
        self.get_logger().warning(f'foxglove: refused a connection: {message}',
                                  throttle_duration_sec=5.0)

    def _confirmed(self, client_id: int, action_id: str) -> bool:
        """True on a client's second call within the time; the first gets a nonce kept here."""
        now_s = self._steady.now().nanoseconds * 1e-9
        key = (client_id, action_id)
        with self._confirm_lock:
            nonce = self._confirm_nonce.pop(key, None)
            if nonce is not None and self._confirmations.redeem(action_id, nonce, now_s):
                return True
            self._confirm_nonce[key] = self._confirmations.issue(action_id, now_s)
            # a client that never comes back leaves no more than the book's capacity behind
            if len(self._confirm_nonce) > self._confirmations.capacity:
                self._confirm_nonce.pop(next(iter(self._confirm_nonce)))
            return False

    def _service(self, spec: FoxgloveService) -> Service:
        def part(suffix: str) -> MessageSchema:
            name = f'{spec.srvtype}_{suffix}'
            return MessageSchema(encoding='cdr', schema=Schema(
                name=name, encoding='ros2msg', data=message_definition(self._typestore, name)))

        def handle(request: foxglove.ServiceRequest) -> bytes:
            if request.encoding != 'cdr':
                raise ServiceRequestError(f'{spec.name}: encoding must be cdr, '
                                          f'got {request.encoding!r}')
            action_id, value = spec.action_for(self._typestore, bytes(request.payload))
            if action_id in CONFIRM_FIRST and not self._confirmed(request.client_id, action_id):
                ttl_s = self._confirmations.ttl_s
                return spec.response(self._typestore, False, f'confirm: {action_id} is done '
                                     f'only when called again within {ttl_s:g} s')
            reply: ActionReply = self.bridge.perform_blocking(action_id, value)
            text = reply.message if reply.outcome in ('done', 'refused') else \
                f'{reply.outcome}: {reply.message}'
            return spec.response(self._typestore, reply.outcome == 'done', text)

        return Service(spec.name, schema=ServiceSchema(
            spec.srvtype, request=part('Request'), response=part('Response')), handler=handle)

    def _mirror(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        for subscription, channel in self._mirrors:
            for data, _ in take_messages(subscription, MIRROR_QOS.depth):
                channel.log(bytes(data), log_time=now_ns)

    def close(self) -> None:
        if self.gate is not None:
            self.gate.stop()
        if self.server is not None:
            self.server.stop()


def _never_called(message: object) -> None:
    """The callback of a polled subscription (its group never runs)."""


def main(args: list[str] | None = None) -> int:
    return spin_node(FoxgloveNode, args, on_shutdown=lambda node: node.close())


if __name__ == '__main__':
    sys.exit(main())
