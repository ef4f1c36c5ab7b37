"""The /diagnostics vocabulary, declared once: levels, status names, conditions and keys.

Pure module (no ROS): the nodes publish with it (``gastro_ros.diagnostics``) and the bag
analysis reads with it, so a condition is found by its key, never by searching message text.
A status's message is a stable sentence; everything that changes while the condition holds
(ages, counts, displacements) goes into its key-value pairs.
"""

from __future__ import annotations

from enum import IntEnum

__all__ = [
    'CONDITION_KEY',
    'CONDITIONS',
    'LOCKSTEP_TIMEOUTS_KEY',
    'PUBLISH_PERIOD_S',
    'WATCHDOG_TRIPS_KEY',
    'Condition',
    'Level',
    'status_name',
]


class Level(IntEnum):
    """diagnostic_msgs/DiagnosticStatus levels (bytes in rclpy's message, ints here)."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


class Condition:
    """Values of :data:`CONDITION_KEY`: what a status reports, machine-readable."""

    OK = 'ok'
    #: a measurement (or a channel's input) is older than allowed, or not arriving
    STALE = 'stale'
    #: the actuation watchdog put the channel safe (no fresh command)
    WATCHDOG = 'watchdog'
    #: a command or message refused (NaN, wrong sign, contradictory)
    REFUSED = 'refused'
    #: the displacement interlock cut pressure
    INTERLOCK = 'interlock'
    #: the emergency stop is latched
    EMERGENCY_STOP = 'emergency_stop'
    #: a device or bus fault
    HARDWARE_FAULT = 'hardware_fault'
    #: a reading outside the course or the calibration
    OUT_OF_RANGE = 'out_of_range'
    #: waiting for something needed to start (no reference yet, no sensor yet)
    WAITING = 'waiting'
    #: a reading the plant cannot produce (stuck counts, a jump beyond one period's travel)
    IMPLAUSIBLE = 'implausible'
    #: the health monitor's verdict on a channel (stuck, noise burst, no response, leak, ...)
    HEALTH = 'health'


CONDITIONS = frozenset(value for name, value in vars(Condition).items()
                       if not name.startswith('_'))
#: every status carries this key, one of :data:`CONDITIONS`
CONDITION_KEY = 'condition'
#: actuation channel statuses: watchdog trips since start (a counter)
WATCHDOG_TRIPS_KEY = 'watchdog_trips'
#: sim: lockstep steps that timed out waiting for commands (a counter)
LOCKSTEP_TIMEOUTS_KEY = 'lockstep_timeouts'
#: a node republishes all its statuses this often, and at once when a level changes
#: (diagnostic_updater's convention)
PUBLISH_PERIOD_S = 1.0


def status_name(node: str, subject: str | None = None) -> str:
    """``'sensors: pa1'``: the node, then what the status is about (channel, 'mux', ...)."""
    return node if not subject else f'{node}: {subject}'
