"""The safety core: every rule between a command on the wire and a regulator (pure, no rclpy).

Time is passed in (``t_s``, the node clock: sim time aware). Per channel:

* **Refusal**: a command that is NaN or infinite, has the wrong sign (pressure_cmd < 0,
  vacuum_cmd > 0), or contradicts the other line's command of the same stamp (both non-zero) is
  refused with a reason. Commands are paired by their header stamp (the controller sends both
  lines per measurement with its stamp), and a refusal refuses the whole stamp: its other half
  is refused too, or undone if it came first. The running state of the previous stamp is kept
  and a refused stamp does not feed the watchdog. A command newer than the other line's last
  command supersedes it (that line goes to zero); an older one is dropped as superseded.
  An unstamped command (stamp 0, against the contract) is stamped with its arrival time.
* **Clamp**: pressure to ``[0, pressure_max_pa]``, vacuum to ``[vacuum_min_pa, 0]``; counted.
* **Watchdog**: no accepted command for ``command_timeout_s`` -> regulators zero, solenoid to
  the safe line; recovers with the next accepted command.
* **Displacement interlock**: displacement above ``displacement_interlock_m`` cuts the pressure
  regulator until it falls below ``displacement_interlock_m - interlock_hysteresis_m``. The
  hysteresis keeps sensor noise near the limit from toggling the pressure faster than the
  regulator and bellows respond (which would pump the bellows around the limit); 0.5 mm is
  several times the VCNL4040 noise at full course, and still leaves 1 mm to the 18 mm rupture
  course. A missing, stale or non-finite displacement also cuts pressure (when required):
  without a measurement nothing bounds the course. Vacuum stays allowed: it only retracts.
* **Line switching** (state machine): SETTLED(line) -> the line's regulator follows the demand,
  the other is zero. A demand on the other line -> SWITCHING(to, since): both regulators zero,
  solenoid commanded to the new line; after ``solenoid_switch_time_s`` -> SETTLED(to). A demand
  that changes its mind while switching restarts the wait. So the old regulator is zeroed, the
  solenoid switched, its switching time waited, and only then the new regulator set; never both.
  A zero demand keeps the current line (no chatter).
* **Motion check** (:mod:`gastro_actuation.motion_check`, independent of the controller): a
  channel whose bellows does not move the way the pressure (or vacuum) applied to it must move
  it, or whose reading stays bit-identical while its commands change, is vented (regulators 0,
  safe line) and latched with a reason until :meth:`SafetyCore.release_motion_latch`; demands are
  cleared so nothing resumes from an old command.
* **Emergency stop**: latched until :meth:`SafetyCore.release`; every channel safe, demands
  cleared so nothing resumes from an old command.
* **Clock jumps back** (sim restarted, bag replay looped): every demand and measurement is
  forgotten and switching waits restart, since ages measured across the jump mean nothing.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from gastro_actuation.motion_check import MotionCheck, MotionCheckConfig

__all__ = [
    'ChannelOutput',
    'ChannelStatus',
    'CommandVerdict',
    'Line',
    'SafetyConfig',
    'SafetyConfigError',
    'SafetyCore',
    'SafetyFrame',
    'UnknownChannelError',
    'Verdict',
]

#: tolerance on time comparisons (sim steps accumulate float error)
_TIME_EPS_S = 1e-9


class Line(enum.Enum):
    """The line a channel's 3/2-way solenoid connects its bellows to."""

    PRESSURE = 'pressure'
    VACUUM = 'vacuum'

    @property
    def other(self) -> Line:
        return Line.VACUUM if self is Line.PRESSURE else Line.PRESSURE


class SafetyConfigError(ValueError):
    """A safety limit that makes no sense (names the field)."""


class UnknownChannelError(KeyError):
    """A command or measurement for a channel the rig does not have."""


@dataclass(frozen=True)
class SafetyConfig:
    """Limits and timings of the safety core, SI units."""

    pressure_max_pa: float
    vacuum_min_pa: float
    command_timeout_s: float
    displacement_interlock_m: float
    interlock_hysteresis_m: float
    displacement_timeout_s: float
    solenoid_switch_time_s: float
    safe_line: Line
    require_displacement: bool = True
    #: the motion check's expectations (None: no motion check)
    motion_check: MotionCheckConfig | None = None

    def __post_init__(self) -> None:
        checks = [
            ('pressure_max_pa', self.pressure_max_pa > 0.0, 'must be > 0'),
            ('vacuum_min_pa', self.vacuum_min_pa < 0.0, 'must be < 0'),
            ('command_timeout_s', self.command_timeout_s > 0.0, 'must be > 0'),
            ('displacement_interlock_m', self.displacement_interlock_m > 0.0, 'must be > 0'),
            ('interlock_hysteresis_m',
             0.0 <= self.interlock_hysteresis_m < self.displacement_interlock_m,
             'must be >= 0 and below the interlock limit'),
            ('displacement_timeout_s', self.displacement_timeout_s > 0.0, 'must be > 0'),
            ('solenoid_switch_time_s', self.solenoid_switch_time_s >= 0.0, 'must be >= 0'),
        ]
        for name in ('pressure_max_pa', 'vacuum_min_pa', 'command_timeout_s',
                     'displacement_interlock_m', 'interlock_hysteresis_m',
                     'displacement_timeout_s', 'solenoid_switch_time_s'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                    not math.isfinite(value):
                raise SafetyConfigError(f'{name} must be a finite number, got {value!r}')
        for name, ok, problem in checks:
            if not ok:
                raise SafetyConfigError(f'{name} {problem}, got {getattr(self, name)!r}')
        if not isinstance(self.safe_line, Line):
            raise SafetyConfigError(f'safe_line must be a Line, got {self.safe_line!r}')

    @classmethod
    def from_rig(cls, rig, *, interlock_hysteresis_m: float = 0.0005,
                 displacement_timeout_s: float = 0.2, command_timeout_s: float | None = None,
                 require_displacement: bool = True, motion_check: bool = True) -> SafetyConfig:
        """Limits from the rig description; the safe line is the solenoid's de-energized line."""
        energized = Line(rig.pneumatics.solenoid_energized_line)
        return cls(
            pressure_max_pa=rig.limits.pressure_max_pa,
            vacuum_min_pa=rig.limits.vacuum_min_pa,
            command_timeout_s=(rig.limits.command_timeout_s if command_timeout_s is None
                               else command_timeout_s),
            displacement_interlock_m=rig.limits.displacement_interlock_m,
            interlock_hysteresis_m=interlock_hysteresis_m,
            displacement_timeout_s=displacement_timeout_s,
            solenoid_switch_time_s=rig.pneumatics.solenoid_switch_time_s,
            safe_line=energized.other,
            require_displacement=require_displacement,
            motion_check=MotionCheckConfig.from_rig(rig) if motion_check else None,
        )


class Verdict(enum.Enum):
    ACCEPTED = 'accepted'
    CLAMPED = 'clamped'
    REFUSED = 'refused'
    SUPERSEDED = 'superseded'


@dataclass(frozen=True)
class CommandVerdict:
    """What happened to one command message."""

    verdict: Verdict
    reason: str = ''

    @property
    def applied(self) -> bool:
        return self.verdict in (Verdict.ACCEPTED, Verdict.CLAMPED)


@dataclass(frozen=True)
class ChannelOutput:
    """Safe setpoints of one channel: regulators (Pa, gauge) and the solenoid's line."""

    channel: str
    pressure_pa: float
    vacuum_pa: float
    solenoid_line: Line
    switching: bool = False


@dataclass(frozen=True)
class ChannelStatus:
    """Everything /diagnostics reports about one channel."""

    channel: str
    output: ChannelOutput
    mode: str
    pressure_inhibit: str
    displacement_m: float
    watchdog_trips: int
    interlock_trips: int
    clamps: int
    refusals: int
    last_refusal: str
    line_switches: int
    motion_latch: str = ''
    motion_trips: int = 0


@dataclass(frozen=True)
class SafetyFrame:
    """The result of one :meth:`SafetyCore.update`."""

    t_s: float
    outputs: tuple[ChannelOutput, ...]
    statuses: tuple[ChannelStatus, ...]
    emergency_stop: bool
    emergency_reason: str


@dataclass
class _Part:
    value: float
    stamp_s: float


class _Channel:
    """Mutable per-channel state; only :class:`SafetyCore` touches it."""

    def __init__(self, name: str, safe_line: Line) -> None:
        self.name = name
        self.pressure: _Part | None = None
        self.vacuum: _Part | None = None
        self.demand_pressure_pa = 0.0
        self.demand_vacuum_pa = 0.0
        self.last_command_t: float | None = None
        self.tick_stamp: float | None = None
        self.before_tick: tuple | None = None
        self.refused_stamp: float | None = None
        self.displacement_m = math.nan
        self.displacement_t: float | None = None
        self.displacement_samples = 0
        self.line = safe_line
        self.switch_since: float | None = None  # None: settled on self.line
        self.watchdog_tripped = False
        self.interlocked = False
        self.watchdog_trips = 0
        self.interlock_trips = 0
        self.clamps = 0
        self.refusals = 0
        self.last_refusal = ''
        self.line_switches = 0

    def clear_demand(self) -> None:
        self.pressure = self.vacuum = None
        self.demand_pressure_pa = self.demand_vacuum_pa = 0.0
        self.last_command_t = None
        self.tick_stamp = self.before_tick = None


class SafetyCore:
    """Per-channel safety state; feed it commands and displacements, call :meth:`update`."""

    def __init__(self, channel_names: Sequence[str], config: SafetyConfig) -> None:
        if not channel_names or len(set(channel_names)) != len(channel_names):
            raise SafetyConfigError(f'channel names must be unique and non-empty, '
                                    f'got {list(channel_names)}')
        self.config = config
        self._channels = {name: _Channel(name, config.safe_line) for name in channel_names}
        self._order = tuple(channel_names)
        self._estop_reason = ''
        self._last_t: float | None = None
        self.clock_resets = 0
        self._motion: MotionCheck | None = None
        self._applied_pa = np.zeros(len(self._order))
        self._samples_seen = np.zeros(len(self._order), dtype=np.int64)
        if config.motion_check is not None:
            if config.motion_check.channels != len(self._order):
                raise SafetyConfigError(f'motion_check has {config.motion_check.channels} '
                                        f'channels for {len(self._order)} channel names')
            self._motion = MotionCheck(config.motion_check)

    # ----------------------------------------------------------------- configuration at run time
    def reconfigure(self, config: SafetyConfig) -> None:
        """New limits/timings (already validated by SafetyConfig); the safe line cannot change."""
        if config.safe_line is not self.config.safe_line:
            raise SafetyConfigError('safe_line cannot change while running')
        if (config.motion_check is None) != (self.config.motion_check is None):
            raise SafetyConfigError('the motion check cannot be switched on or off while running')
        self.config = config

    # ------------------------------------------------------------------------- inputs
    def submit_pressure(self, channel: str, t_s: float, stamp_s: float,
                        pressure_pa: float) -> CommandVerdict:
        """A pressure_cmd (Pa, >= 0) stamped ``stamp_s`` arrived at ``t_s``."""
        return self._submit(self._channel(channel), Line.PRESSURE, t_s, stamp_s, pressure_pa)

    def submit_vacuum(self, channel: str, t_s: float, stamp_s: float,
                      vacuum_pa: float) -> CommandVerdict:
        """A vacuum_cmd (Pa, <= 0) stamped ``stamp_s`` arrived at ``t_s``."""
        return self._submit(self._channel(channel), Line.VACUUM, t_s, stamp_s, vacuum_pa)

    def submit_displacement(self, channel: str, t_s: float, displacement_m: float) -> None:
        """A displacement measurement (m) arrived at ``t_s``; non-finite counts as invalid."""
        state = self._channel(channel)
        state.displacement_m = float(displacement_m)
        state.displacement_t = t_s
        state.displacement_samples += 1

    def emergency_stop(self, reason: str = 'emergency stop') -> None:
        """Latch the emergency stop: every channel safe until :meth:`release`."""
        if not self._estop_reason:
            self._estop_reason = reason or 'emergency stop'
        for state in self._channels.values():
            state.clear_demand()

    def release(self) -> None:
        """Release the emergency stop; channels resume with the next fresh command."""
        self._estop_reason = ''
        for state in self._channels.values():
            state.clear_demand()

    @property
    def emergency_stopped(self) -> bool:
        return bool(self._estop_reason)

    def release_motion_latch(self, channels: Iterable[str] | None = None) -> tuple[str, ...]:
        """Release the motion check's latch on ``channels`` (default: all); returns those released.

        The released channels resume with the next fresh command (old demands are cleared).
        """
        names = self._order if channels is None else tuple(channels)
        for name in names:
            self._channel(name)
        if self._motion is None:
            return ()
        mask = np.array([name in names for name in self._order])
        released = self._motion.release(mask)
        for name, was in zip(self._order, released):
            if was:
                self._channels[name].clear_demand()
        return tuple(name for name, was in zip(self._order, released) if was)

    @property
    def motion_latched(self) -> tuple[str, ...]:
        """The channels the motion check holds vented."""
        if self._motion is None:
            return ()
        return tuple(name for name, latched in zip(self._order, self._motion.latched) if latched)

    # ------------------------------------------------------------------------- the tick
    def update(self, t_s: float) -> SafetyFrame:
        """Outputs and statuses at ``t_s``."""
        if self._last_t is not None and t_s < self._last_t - _TIME_EPS_S:
            self.clock_resets += 1
            for state in self._channels.values():
                state.clear_demand()
                state.displacement_t = None
                if state.switch_since is not None:
                    state.switch_since = t_s
        self._last_t = t_s
        latched = self._check_motion(t_s)
        outputs = []
        statuses = []
        for index, name in enumerate(self._order):
            state = self._channels[name]
            mode, inhibit = self._evaluate(state, t_s)
            reason = ''
            if latched[index]:
                reason = self._motion.reason(index)
                state.clear_demand()
                if mode != 'emergency_stop':
                    mode = 'motion_latch'
            output = self._step_line(state, t_s, mode)
            if output.switching and mode == 'active':
                mode = 'switching'
            outputs.append(output)
            statuses.append(ChannelStatus(
                channel=name, output=output, mode=mode, pressure_inhibit=inhibit,
                displacement_m=state.displacement_m, watchdog_trips=state.watchdog_trips,
                interlock_trips=state.interlock_trips, clamps=state.clamps,
                refusals=state.refusals, last_refusal=state.last_refusal,
                line_switches=state.line_switches, motion_latch=reason,
                motion_trips=0 if self._motion is None else int(self._motion.trips[index])))
        self._applied_pa = np.array([
            output.pressure_pa if output.solenoid_line is Line.PRESSURE else output.vacuum_pa
            for output in outputs])
        return SafetyFrame(t_s, tuple(outputs), tuple(statuses), self.emergency_stopped,
                           self._estop_reason)

    def safe_outputs(self) -> tuple[ChannelOutput, ...]:
        """What every channel looks like fully safe (for shutdown)."""
        return tuple(ChannelOutput(name, 0.0, 0.0, self.config.safe_line) for name in self._order)

    # ------------------------------------------------------------------------- internals
    def _check_motion(self, t_s: float) -> np.ndarray:
        """Run the motion check on what was applied since the last tick; the latched mask."""
        if self._motion is None:
            return np.zeros(len(self._order), dtype=bool)
        config = self.config
        states = [self._channels[name] for name in self._order]
        reading = np.array([state.displacement_m for state in states])
        valid = np.array([state.displacement_t is not None and
                          t_s - state.displacement_t <= config.displacement_timeout_s + _TIME_EPS_S
                          for state in states])
        samples = np.array([state.displacement_samples for state in states])
        new_sample = samples != self._samples_seen
        self._samples_seen = samples
        self._motion.update(t_s, self._applied_pa, reading, valid, new_sample)
        return self._motion.latched

    def _channel(self, name: str) -> _Channel:
        try:
            return self._channels[name]
        except KeyError:
            raise UnknownChannelError(f'no channel {name!r}') from None

    def _refuse(self, state: _Channel, stamp_s: float, reason: str) -> CommandVerdict:
        """Refuse the whole stamp: undo its other half if already applied, count, remember."""
        if state.tick_stamp == stamp_s and state.before_tick is not None:
            (state.pressure, state.vacuum, state.demand_pressure_pa, state.demand_vacuum_pa,
             state.last_command_t) = state.before_tick
            state.before_tick = None
        state.tick_stamp = None
        state.refused_stamp = stamp_s
        state.refusals += 1
        state.last_refusal = reason
        return CommandVerdict(Verdict.REFUSED, reason)

    def _submit(self, state: _Channel, line: Line, t_s: float, stamp_s: float,
                value: float) -> CommandVerdict:
        topic = 'pressure_cmd' if line is Line.PRESSURE else 'vacuum_cmd'
        value = float(value)
        if stamp_s == 0.0:
            # Unstamped (against the contract): no pairing possible; the newer message wins.
            stamp_s = t_s
        if not math.isfinite(value):
            return self._refuse(state, stamp_s, f'{topic} is {value} (not finite)')
        if line is Line.PRESSURE and value < 0.0:
            return self._refuse(state, stamp_s,
                                f'{topic} {value:.0f} Pa is negative (must be >= 0)')
        if line is Line.VACUUM and value > 0.0:
            return self._refuse(state, stamp_s,
                                f'{topic} {value:.0f} Pa is positive (must be <= 0)')
        if self.emergency_stopped:
            return CommandVerdict(Verdict.REFUSED, 'emergency stop latched')
        other = state.vacuum if line is Line.PRESSURE else state.pressure
        if other is not None and stamp_s < other.stamp_s:
            return CommandVerdict(Verdict.SUPERSEDED,
                                  f'{topic} stamped {stamp_s:.3f} s is older than the other line')
        if stamp_s == state.refused_stamp:
            return CommandVerdict(Verdict.REFUSED,
                                  f'{topic}: the other command of stamp {stamp_s:.3f} s '
                                  'was refused')
        same_tick = other is not None and stamp_s == other.stamp_s
        if same_tick and value != 0.0 and other.value != 0.0:
            return self._refuse(
                state, stamp_s, f'contradictory: {topic} {value:.0f} Pa while the other line '
                f'asks {other.value:.0f} Pa at the same stamp {stamp_s:.3f} s')
        verdict = Verdict.ACCEPTED
        if line is Line.PRESSURE and value > self.config.pressure_max_pa:
            value, verdict = self.config.pressure_max_pa, Verdict.CLAMPED
        if line is Line.VACUUM and value < self.config.vacuum_min_pa:
            value, verdict = self.config.vacuum_min_pa, Verdict.CLAMPED
        if verdict is Verdict.CLAMPED:
            state.clamps += 1
        if state.tick_stamp != stamp_s:
            # First half of a new stamp: remember what to restore if its other half is refused.
            state.tick_stamp = stamp_s
            state.before_tick = (state.pressure, state.vacuum, state.demand_pressure_pa,
                                 state.demand_vacuum_pa, state.last_command_t)
        part = _Part(value, stamp_s)
        other_value = other.value if same_tick else 0.0
        if line is Line.PRESSURE:
            state.pressure = part
            state.demand_pressure_pa, state.demand_vacuum_pa = value, other_value
        else:
            state.vacuum = part
            state.demand_pressure_pa, state.demand_vacuum_pa = other_value, value
        state.last_command_t = t_s
        state.watchdog_tripped = False
        clamped = verdict is Verdict.CLAMPED
        return CommandVerdict(verdict, 'clamped to the limit' if clamped else '')

    def _evaluate(self, state: _Channel, t_s: float) -> tuple[str, str]:
        """Decide the mode; leaves the allowed demand in the state's demand fields."""
        config = self.config
        # Interlock first: its hysteresis state must follow the measurement in every mode.
        inhibit = ''
        d = state.displacement_m
        if state.displacement_t is None:
            inhibit = 'no displacement' if config.require_displacement else ''
        elif t_s - state.displacement_t > config.displacement_timeout_s + _TIME_EPS_S:
            inhibit = 'displacement stale' if config.require_displacement else ''
        elif not math.isfinite(d):
            inhibit = 'displacement invalid'
        if math.isfinite(d) and state.displacement_t is not None:
            if d > config.displacement_interlock_m:
                if not state.interlocked:
                    state.interlock_trips += 1
                state.interlocked = True
            elif d < config.displacement_interlock_m - config.interlock_hysteresis_m:
                state.interlocked = False
        if state.interlocked:
            inhibit = self._interlock_message(d)
        if self.emergency_stopped:
            return 'emergency_stop', inhibit
        if state.last_command_t is None:
            return ('watchdog' if state.watchdog_tripped else 'idle'), inhibit
        if t_s - state.last_command_t > config.command_timeout_s + _TIME_EPS_S:
            state.watchdog_trips += 1
            state.watchdog_tripped = True
            state.clear_demand()
            return 'watchdog', inhibit
        if inhibit:
            return ('interlock' if state.interlocked else 'pressure_inhibited'), inhibit
        return 'active', inhibit

    def _interlock_message(self, d: float) -> str:
        """Why the interlock holds, true in every band (above the limit, inside the hysteresis)."""
        limit_mm = self.config.displacement_interlock_m * 1e3
        release_mm = limit_mm - self.config.interlock_hysteresis_m * 1e3
        if not math.isfinite(d):
            return (f'interlock: displacement invalid, held until a reading below '
                    f'{release_mm:.2f} mm')
        if d * 1e3 > limit_mm:
            return f'interlock: displacement {d * 1e3:.2f} mm above {limit_mm:.2f} mm'
        return (f'interlock: displacement {d * 1e3:.2f} mm, not yet below the {release_mm:.2f} mm '
                f'release (tripped above {limit_mm:.2f} mm)')

    def _step_line(self, state: _Channel, t_s: float, mode: str) -> ChannelOutput:
        config = self.config
        pressure_pa = state.demand_pressure_pa
        vacuum_pa = state.demand_vacuum_pa
        if mode in ('emergency_stop', 'idle', 'watchdog', 'motion_latch'):
            pressure_pa = vacuum_pa = 0.0
            target = config.safe_line
        else:
            if mode in ('interlock', 'pressure_inhibited'):
                pressure_pa = 0.0
            if pressure_pa > 0.0:
                target = Line.PRESSURE
            elif vacuum_pa < 0.0:
                target = Line.VACUUM
            else:
                target = state.line  # nothing asked: stay, do not chatter
        if target is not state.line:
            state.line = target
            state.switch_since = t_s
            state.line_switches += 1
        if state.switch_since is not None:
            if t_s - state.switch_since + _TIME_EPS_S >= config.solenoid_switch_time_s:
                state.switch_since = None
            else:
                return ChannelOutput(state.name, 0.0, 0.0, state.line, switching=True)
        if state.line is Line.PRESSURE:
            return ChannelOutput(state.name, pressure_pa, 0.0, Line.PRESSURE)
        return ChannelOutput(state.name, 0.0, vacuum_pa, Line.VACUUM)
