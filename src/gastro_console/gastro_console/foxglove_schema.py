"""What the Foxglove live server advertises, as plain data (pure: no rclpy, no server).

Channels carry the contract topics as ``ros2msg`` schemas (the message definition with its
dependencies, as rosbag2 writes it into MCAP) and ``cdr`` messages (the bytes rclpy takes with
``raw=True``). Services are the console's allow-list: each ROS service it may call is offered
under the same name and type (a SetBool's ``data`` picks the action, e.g. emergency stop or
release), and the controller choice as ``<ns>/controller/set_controller``
(``gastro_console/srv/SetController``: ``string controller`` -> ``bool success, string message``).
"""

from __future__ import annotations

from dataclasses import dataclass

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from gastro_console.actions import ALLOW_LIST, ParameterSet, ServiceCall

__all__ = ['FoxgloveService', 'ServiceRequestError', 'TopicSpec', 'contract_topics',
           'console_typestore', 'foxglove_services', 'message_definition', 'store_name']

#: service request / response definitions (rosbags' store holds messages only, so they are
#: registered as ``pkg/msg/Srv_Request`` there; Foxglove sees ``pkg/srv/Srv_Request``)
_SERVICE_DEFINITIONS = {
    'std_srvs/msg/SetBool_Request': 'bool data',
    'std_srvs/msg/SetBool_Response': 'bool success\nstring message',
    # rosidl gives an empty request this one placeholder member
    'std_srvs/msg/Trigger_Request': 'uint8 structure_needs_at_least_one_member',
    'std_srvs/msg/Trigger_Response': 'bool success\nstring message',
    'gastro_console/msg/SetController_Request': 'string controller',
    'gastro_console/msg/SetController_Response': 'bool success\nstring message',
}
SET_CONTROLLER = 'gastro_console/srv/SetController'


class ServiceRequestError(ValueError):
    """A Foxglove client sent a service request the console cannot read."""


@dataclass(frozen=True)
class TopicSpec:
    """One mirrored topic: its resolved name and ROS type."""

    topic: str
    msgtype: str


def console_typestore() -> Typestore:
    typestore = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for name, text in _SERVICE_DEFINITIONS.items():
        types.update(get_types_from_msg(text, name))
    typestore.register(types)
    return typestore


def store_name(typename: str) -> str:
    """``std_srvs/srv/SetBool_Request`` as the typestore knows it (``std_srvs/msg/...``)."""
    return typename.replace('/srv/', '/msg/')


def message_definition(typestore: Typestore, msgtype: str) -> bytes:
    """The ``ros2msg`` schema text of ``msgtype`` (a message or a service part) with its
    dependencies."""
    text, _ = typestore.generate_msgdef(store_name(msgtype), ros_version=2)
    return text.encode('utf-8')


def contract_topics(namespace: str, channel_names: tuple[str, ...]) -> tuple[TopicSpec, ...]:
    """The topic contract's topics in ``namespace`` (DESIGN section 3)."""
    ns = namespace.rstrip('/')
    topics = []
    for channel in channel_names:
        topics.append(TopicSpec(f'{ns}/{channel}/displacement', 'sensor_msgs/msg/Range'))
        topics.append(TopicSpec(f'{ns}/{channel}/pressure_cmd', 'sensor_msgs/msg/FluidPressure'))
        topics.append(TopicSpec(f'{ns}/{channel}/vacuum_cmd', 'sensor_msgs/msg/FluidPressure'))
    topics += [TopicSpec(f'{ns}/reference', 'trajectory_msgs/msg/JointTrajectory'),
               TopicSpec(f'{ns}/control/state', 'sensor_msgs/msg/JointState'),
               TopicSpec('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray'),
               TopicSpec('/clock', 'rosgraph_msgs/msg/Clock')]
    return tuple(topics)


@dataclass(frozen=True)
class FoxgloveService:
    """One offered service: ``request -> (action id, value)`` through the allow-list."""

    name: str
    srvtype: str
    #: SetBool data -> action id; or the one action of a Trigger / the controller's parameter
    actions: dict[bool | None, str]

    def action_for(self, typestore: Typestore, payload: bytes) -> tuple[str, str | None]:
        try:
            request = typestore.deserialize_cdr(payload, store_name(f'{self.srvtype}_Request'))
        except Exception as exc:  # noqa: BLE001 - whatever rosbags says, it is a bad request
            raise ServiceRequestError(
                f'{self.name}: request is not CDR of {self.srvtype}_Request ({exc})') from None
        if self.srvtype == 'std_srvs/srv/SetBool':
            return self.actions[bool(request.data)], None
        if self.srvtype == SET_CONTROLLER:
            return self.actions[None], str(request.controller)
        return self.actions[None], None

    def response(self, typestore: Typestore, success: bool, message: str) -> bytes:
        response_type = store_name(f'{self.srvtype}_Response')
        message_class = typestore.types[response_type]
        return bytes(typestore.serialize_cdr(message_class(success=success, message=message),
                                             response_type))


def foxglove_services(namespace: str) -> tuple[FoxgloveService, ...]:
    """The allow-list as Foxglove services (one per ROS service, SetBool data picks the action)."""
    ns = namespace.rstrip('/')
    grouped: dict[str, tuple[str, dict[bool | None, str]]] = {}
    for action in ALLOW_LIST:
        if isinstance(action, ParameterSet):
            name, srvtype, key = f'{ns}/{action.node}/set_{action.parameter}', SET_CONTROLLER, None
        else:
            assert isinstance(action, ServiceCall)
            name, srvtype, key = f'{ns}/{action.target}', action.service_type, action.data
        entry = grouped.setdefault(name, (srvtype, {}))
        entry[1][key] = action.action_id
    return tuple(FoxgloveService(name, srvtype, actions)
                 for name, (srvtype, actions) in grouped.items())
