"""The allow-list: every UI action is exactly one service call or one parameter set of the node
that owns it (pure: no rclpy).

The console never publishes a command topic and never sets a parameter of the actuation node:
:func:`check_allow_list` refuses such an entry when the module loads, and a test checks it. A
value a control sends is checked for form here (a parameter takes a short identifier); whether
it is *valid* is the owning node's decision, whose reply or refusal the operator sees.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from gastro_control.registry import LAW_NAMES

__all__ = [
    'ALLOW_LIST', 'ActionRefused', 'ActionReply', 'AllowListError', 'CONFIRM_FIRST',
    'CONTROLLER_CHOICES',
    'ParameterSet', 'ServiceCall', 'action_by_id', 'check_allow_list', 'resolve',
]

TRIGGER = 'std_srvs/srv/Trigger'
SET_BOOL = 'std_srvs/srv/SetBool'
#: nodes whose parameters the console must never set (they act on the air)
NO_PARAMETER_NODES = ('actuation',)
#: the laws the controller node offers: the law registry's names (the node is still the
#: authority and refuses anything else)
CONTROLLER_CHOICES = LAW_NAMES
_IDENTIFIER = re.compile(r'[a-z][a-z0-9_]{0,31}')


class AllowListError(ValueError):
    """An allow-list entry would break a rule the console promises (it is a programming error)."""


class ActionRefused(ValueError):
    """The console itself refuses a request: not on the allow-list, or a value of the wrong form."""


@dataclass(frozen=True)
class ServiceCall:
    """Call ``<namespace>/<node>/<service>``; SetBool sends ``data``."""

    action_id: str
    label: str
    node: str
    service: str
    service_type: str
    data: bool | None = None

    @property
    def target(self) -> str:
        return f'{self.node}/{self.service}'


@dataclass(frozen=True)
class ParameterSet:
    """Set the string parameter ``parameter`` of ``node`` (its SetParameters service)."""

    action_id: str
    label: str
    node: str
    parameter: str
    choices: tuple[str, ...] = ()
    value: str = ''

    @property
    def target(self) -> str:
        return f'{self.node}/set_parameters ({self.parameter})'


Action = ServiceCall | ParameterSet

ALLOW_LIST: tuple[Action, ...] = (
    ServiceCall('wave_start', 'start wave', 'sequencer', 'start', TRIGGER),
    ServiceCall('wave_stop', 'stop wave', 'sequencer', 'stop', TRIGGER),
    ServiceCall('wave_restart', 'restart wave', 'sequencer', 'restart', TRIGGER),
    ParameterSet('controller', 'controller', 'controller', 'controller', CONTROLLER_CHOICES),
    # clears the health monitor's latched dangers (held channels resume): docs/health.md
    ServiceCall('health_reset', 'reset health', 'controller', 'reset_health', TRIGGER),
    ServiceCall('record_start', 'start recording', 'recorder', 'record', SET_BOOL, True),
    ServiceCall('record_stop', 'stop recording', 'recorder', 'record', SET_BOOL, False),
    ServiceCall('record_acknowledge', 'acknowledge', 'recorder', 'acknowledge', TRIGGER),
    ServiceCall('estop', 'emergency stop', 'actuation', 'emergency_stop', SET_BOOL, True),
    ServiceCall('estop_release', 'release e-stop', 'actuation', 'emergency_stop', SET_BOOL,
                False),
)

#: actions a page must ask for twice: the first request gets a short-lived nonce, the second
#: echoes it (releasing an e-stop re-arms the air; it must never be one stray request)
CONFIRM_FIRST = frozenset({'estop_release'})


def check_allow_list(actions: tuple[Action, ...]) -> None:
    """Refuse entries that would set an actuation parameter or repeat an id."""
    seen: set[str] = set()
    for action in actions:
        if action.action_id in seen:
            raise AllowListError(f'action id {action.action_id!r} appears twice')
        seen.add(action.action_id)
        if isinstance(action, ParameterSet) and action.node in NO_PARAMETER_NODES:
            raise AllowListError(
                f'action {action.action_id!r} would set parameter {action.parameter!r} of '
                f'{action.node}: the console never sets an actuation parameter')
        if isinstance(action, ServiceCall) and action.service_type not in (TRIGGER, SET_BOOL):
            raise AllowListError(
                f'action {action.action_id!r}: service type {action.service_type} not supported')


check_allow_list(ALLOW_LIST)


def action_by_id(action_id: str) -> Action:
    for action in ALLOW_LIST:
        if action.action_id == action_id:
            return action
    raise ActionRefused(f'{action_id!r} is not an allowed action')


def resolve(action_id: object, value: object = None) -> Action:
    """The one call an allowed request maps to, or :class:`ActionRefused` saying why not."""
    if not isinstance(action_id, str):
        raise ActionRefused(f'action must be a string, got {type(action_id).__name__}')
    action = action_by_id(action_id)
    if isinstance(action, ParameterSet):
        if not isinstance(value, str) or not _IDENTIFIER.fullmatch(value):
            raise ActionRefused(
                f'{action_id}: value must be a short lower-case identifier, got {value!r}')
        return ParameterSet(action.action_id, action.label, action.node, action.parameter,
                            action.choices, value)
    if value is not None:
        raise ActionRefused(f'{action_id} takes no value, got {value!r}')
    return action


@dataclass(frozen=True)
class ActionReply:
    """What became of a request; ``outcome`` says who decided.

    ``done``: the owning node did it; ``refused``: the owning node refused (its reason);
    ``rejected``: the console refused (not allowed, bad value); ``absent``: the owning node or
    its service is not there; ``timeout``: no reply in time.
    """

    action_id: str
    outcome: str
    message: str
    target: str = ''

    def as_dict(self) -> dict[str, object]:
        return {'action': self.action_id, 'outcome': self.outcome, 'message': self.message,
                'target': self.target, 'success': self.outcome == 'done'}
