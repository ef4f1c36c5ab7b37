"""The ``foxglove`` executable: a Foxglove WebSocket server (foxglove-sdk) mirroring the contract
topics, for the Foxglove app, Lichtblick and PlotJuggler's Foxglove-bridge plugin.

Channels: the contract topics (:func:`~gastro_console.foxglove_schema.contract_topics`), schema
encoding ``ros2msg``, message encoding ``cdr`` (the bytes as the graph sent them). Services: the
console's allow-list and nothing else; no client publish, no parameters. Subprotocol
``foxglove.sdk.v1`` (the SDK refuses ``foxglove.websocket.v1``).

Like the console, it never slows the graph: subscriptions are best effort with short queues,
taken as bytes on a steady timer (what is not taken in time is dropped).

Parameters: :data:`PARAMETERS` (read at start; the package README's table is generated from
it) and ``rig_file``, the rig description (channel names).
"""

from __future__ import annotations

import importlib
import sys

import foxglove
from foxglove import Capability, MessageSchema, Schema, Service, ServiceSchema
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from gastro_console.actions import ActionReply
from gastro_console.foxglove_schema import (
    FoxgloveService,
    ServiceRequestError,
    console_typestore,
    contract_topics,
    foxglove_services,
    message_definition,
)
from gastro_console.ros_bridge import ConsoleBridge, PolledGroup
from gastro_ros.parameters import ParameterSpec, declare_parameters
from gastro_ros.rclpy_private import take_messages
from gastro_ros.spin import NodeStartupError, declare_rig, spin_node

__all__ = ['PARAMETERS', 'FoxgloveNode', 'main']

#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('host', '127.0.0.1', 'bind address (the lab network is an explicit choice)',
                  read_only=True),
    ParameterSpec('port', 8765, 'WebSocket port; 0 picks a free one; the address is printed '
                  'once bound', '0 .. 65535', low=0, high=65535, read_only=True),
    ParameterSpec('poll_hz', 100.0, 'takes of the queued samples per second', '1 .. 1000',
                  low=1.0, high=1000.0, read_only=True),
    ParameterSpec('service_timeout_s', 5.0, 'how long a service call waits for the owning node '
                  '(s)', '0.001 .. 60', low=1e-3, high=60.0, read_only=True),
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
        services = [self._service(spec) for spec in foxglove_services(self.get_namespace())]
        try:
            self.server = foxglove.start_server(
                name='gastro', host=host, port=port, context=self._foxglove_context,
                capabilities=[Capability.Services], supported_encodings=['cdr'],
                services=services)
        except Exception as exc:  # noqa: BLE001 - the SDK raises its own RuntimeError kinds
            raise NodeStartupError(f'foxglove: cannot serve on {host}:{port}: {exc}') from None
        self.url = f'ws://{host}:{self.server.port}'
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0 / poll_hz, self._mirror, clock=steady)
        self.get_logger().info(f'foxglove: serving {self.url} ({len(self._mirrors)} topics, '
                               f'{len(services)} services)')
        print(f'foxglove: serving {self.url}', flush=True)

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
        self.server.stop()


def _never_called(message: object) -> None:
    """The callback of a polled subscription (its group never runs)."""


def main(args: list[str] | None = None) -> int:
    return spin_node(FoxgloveNode, args, on_shutdown=lambda node: node.close())


if __name__ == '__main__':
    sys.exit(main())
