"""The /diagnostics vocabulary, declared once: levels, status names, conditions and keys.

Pure module (no ROS): the nodes publish with it (``gastro_ros.diagnostics``), and the bag
analysis and the console's alarms read with it, so a condition is found by its key, never by
searching message text. A status's message is a stable sentence; everything that changes while
the condition holds (ages, counts, displacements, the reason of a refusal) goes into its
key-value pairs. Every status name is built here (:class:`Status` and the per-channel
functions); ``test_declared_once.py`` fails when a node spells one, or a level, itself.
"""

from __future__ import annotations

from enum import IntEnum

__all__ = [
    'AGE_S_KEY',
    'CONDITION_KEY',
    'CONSOLE_RECORDER',
    'CONDITIONS',
    'DETAIL_KEY',
    'FOOD_VOLUME_KEY',
    'LOCKSTEP_TIMEOUTS_KEY',
    'MISSING_KEY',
    'PUBLISH_PERIOD_S',
    'SEED_KEY',
    'STATUS_NAMES',
    'WATCHDOG_TRIPS_KEY',
    'Condition',
    'Level',
    'Status',
    'actuation_channel',
    'console_displacement',
    'controller_channel',
    'controller_health',
    'level_name',
    'sensors_channel',
    'status_name',
]


class Level(IntEnum):
    """diagnostic_msgs/DiagnosticStatus levels (bytes in rclpy's message, ints here)."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


def level_name(level: int | bytes) -> str:
    """``'ok'``, ``'warn'``, ``'error'``, ``'stale'`` (the number itself if unknown)."""
    value = level[0] if isinstance(level, (bytes, bytearray)) else int(level)
    try:
        return Level(value).name.lower()
    except ValueError:
        return str(value)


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
    #: the recorder writes nothing (a failure, a restart), or did not for a while (unacknowledged)
    NOT_RECORDING = 'not_recording'


CONDITIONS = frozenset(value for name, value in vars(Condition).items()
                       if not name.startswith('_'))
#: every status carries this key, one of :data:`CONDITIONS`
CONDITION_KEY = 'condition'
#: actuation channel statuses: watchdog trips since start (a counter)
WATCHDOG_TRIPS_KEY = 'watchdog_trips'
#: sim: lockstep steps that timed out waiting for commands (a counter)
LOCKSTEP_TIMEOUTS_KEY = 'lockstep_timeouts'
#: how old the data behind a status is (s): a stale measurement, a late step
AGE_S_KEY = 'age_s'
#: what exactly went wrong, in words (a refusal's reason, a device's error): live, not the message
DETAIL_KEY = 'detail'
#: the channels (space-separated) a status is waiting for
MISSING_KEY = 'missing'
#: sim: the plant's seed, and the food volume (m^3), for the analysis's run description
SEED_KEY = 'seed'
FOOD_VOLUME_KEY = 'food_volume_m3'
#: a node republishes all its statuses this often, and at once when a level changes
#: (diagnostic_updater's convention)
PUBLISH_PERIOD_S = 1.0


def status_name(node: str, subject: str | None = None) -> str:
    """``'sensors: pa1'``: the node, then what the status is about (channel, 'mux', ...)."""
    return node if not subject else f'{node}: {subject}'


class Status:
    """The name of every status that is not one per channel (see the functions below)."""

    SENSORS_SWEEP = status_name('sensors', 'sweep')
    SENSORS_MUX = status_name('sensors', 'mux')
    ACTUATION_EMERGENCY_STOP = status_name('actuation', 'emergency stop')
    ACTUATION_BACKEND = status_name('actuation', 'backend')
    ACTUATION_SAFETY_LIMITS = status_name('actuation', 'safety limits')
    CONTROLLER = status_name('controller')
    CONTROLLER_REFERENCE = status_name('controller', 'reference')
    CONTACT_FORCE = status_name('contact_force')
    EXCITER = status_name('exciter')
    EXCITER_INTERLOCK_MARGIN = status_name('exciter', 'interlock margin')
    SEQUENCER = status_name('sequencer')
    SIM = status_name('sim')
    SIM_LOCKSTEP = status_name('sim', 'lockstep')
    SIM_MOTION_CHECK = status_name('sim', 'motion check')
    RECORDER = status_name('recorder')
    RECORDER_LOST_MESSAGES = status_name('recorder', 'lost messages')
    #: ERROR from an interruption of recording until the operator acknowledges it
    RECORDER_INTERRUPTION = status_name('recorder', 'interruption')


STATUS_NAMES = frozenset(value for name, value in vars(Status).items()
                         if not name.startswith('_'))


def sensors_channel(channel: str) -> str:
    """The sensors node's status of one channel's sensor."""
    return status_name('sensors', channel)


def actuation_channel(channel: str) -> str:
    """The actuation node's status of one channel's outputs."""
    return status_name('actuation', channel)


def controller_channel(channel: str) -> str:
    """The controller's status of one channel's control."""
    return status_name('controller', channel)


def controller_health(channel: str) -> str:
    """The controller's health monitor verdict on one channel."""
    return status_name('controller', f'{channel} health')


#: the console's own alarm: the recorder's status not heard (the recorder is gone)
CONSOLE_RECORDER = status_name('console', 'recorder')


def console_displacement(channel: str) -> str:
    """The console's own alarm: one channel's displacement not heard."""
    return status_name('console', f'{channel} displacement')
