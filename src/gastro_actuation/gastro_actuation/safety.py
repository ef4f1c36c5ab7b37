"""The safety core: every rule between a command on the wire and a regulator (pure, no rclpy).

Time is passed in (``t_s``, the node clock: sim time aware). The rules run on arrays
(members, channels) in :mod:`gastro_actuation.safety_kernel`: the actuation node is one member,
the simulator (:class:`gastro_sim.ensemble.SimulatorEnsemble`) N, the same code. Per channel:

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
  A zero demand keeps the current line. **Line hysteresis** against chatter (a noisy sensor
  makes a controller's demand flip sign tens of times a second): the line is chosen on the net
  demand averaged over ``line_decision_time_s`` (a first-order filter; the first demand after
  rest is taken as it is), it leaves its line only for an average the other line's regulator
  can produce (``pressure_switch_min_pa`` / ``vacuum_switch_min_pa``, the regulators' lower
  ends) and only once it has held the line ``solenoid_min_dwell_s``; until then the channel
  gives the held line's part of the demand (the other part is dropped). From the rig: the dwell
  is the valve's switching time over ``gastro_description.rig.MAX_SWITCHING_SHARE`` and the
  average runs over that dwell (docs/safety.md). Going safe never waits and does not start a
  dwell, nor does the first switch from rest. Off unless configured
  (``SafetyConfig.from_rig(line_hysteresis=True)``, the actuation node's ``line_hysteresis``):
  it costs the sawtooth's tracking (docs/safety.md).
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

from gastro_actuation import safety_kernel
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
    'refusal_reason',
]

#: tolerance on time comparisons (sim steps accumulate float error)
_TIME_EPS_S = safety_kernel.TIME_EPS_S


class Line(enum.Enum):
    """The line a channel's 3/2-way solenoid connects its bellows to."""

    PRESSURE = 'pressure'
    VACUUM = 'vacuum'

    @property
    def other(self) -> Line:
        return Line.VACUUM if self is Line.PRESSURE else Line.PRESSURE


class SafetyConfigError(ValueError):
    """A safety limit that makes no sense; ``field`` names it (when one field is to blame)."""

    def __init__(self, message: str, *, field: str = '') -> None:
        super().__init__(message)
        self.field = field
        self.problem = message[len(field):].lstrip() if field and message.startswith(field) \
            else message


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
    #: line hysteresis: the solenoid leaves its line only after holding it this long
    #: (rig: Pneumatics.solenoid_min_dwell_s, derived from the switching time) ...
    solenoid_min_dwell_s: float = 0.0
    #: ... and only for an average demand the other line's regulator can produce (its lower end)
    pressure_switch_min_pa: float = 0.0
    vacuum_switch_min_pa: float = 0.0
    #: ... averaged over this long (s, a first-order filter; 0: the demand of the tick)
    line_decision_time_s: float = 0.0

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
            ('solenoid_min_dwell_s', self.solenoid_min_dwell_s >= 0.0, 'must be >= 0'),
            ('line_decision_time_s', self.line_decision_time_s >= 0.0, 'must be >= 0'),
            ('pressure_switch_min_pa',
             0.0 <= self.pressure_switch_min_pa <= self.pressure_max_pa,
             'must be in [0, pressure_max_pa]'),
            ('vacuum_switch_min_pa', self.vacuum_min_pa <= self.vacuum_switch_min_pa <= 0.0,
             'must be in [vacuum_min_pa, 0]'),
        ]
        for name in ('pressure_max_pa', 'vacuum_min_pa', 'command_timeout_s',
                     'displacement_interlock_m', 'interlock_hysteresis_m',
                     'displacement_timeout_s', 'solenoid_switch_time_s', 'solenoid_min_dwell_s',
                     'pressure_switch_min_pa', 'vacuum_switch_min_pa', 'line_decision_time_s'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                    not math.isfinite(value):
                raise SafetyConfigError(f'{name} must be a finite number, got {value!r}',
                                        field=name)
        for name, ok, problem in checks:
            if not ok:
                raise SafetyConfigError(f'{name} {problem}, got {getattr(self, name)!r}',
                                        field=name)
        if not isinstance(self.safe_line, Line):
            raise SafetyConfigError(f'safe_line must be a Line, got {self.safe_line!r}')

    @classmethod
    def from_rig(cls, rig, *, interlock_hysteresis_m: float = 0.0005,
                 displacement_timeout_s: float = 0.2, command_timeout_s: float | None = None,
                 require_displacement: bool = True, motion_check: bool = True,
                 line_hysteresis: bool = False) -> SafetyConfig:
        """Limits from the rig description; the safe line is the solenoid's de-energized line.

        ``line_hysteresis``: the rig's line hysteresis (dwell from the valve's switching time,
        decision over that dwell, the regulators' lower ends); off, every demand switches at
        once. Off by default: on, it ends a noisy sensor's chatter and keeps the sinusoid's
        tracking, but costs the paper's sawtooth ~40 % of RMSE (docs/safety.md).
        """
        energized = Line(rig.pneumatics.solenoid_energized_line)
        pneumatics = rig.pneumatics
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
            solenoid_min_dwell_s=pneumatics.solenoid_min_dwell_s if line_hysteresis else 0.0,
            pressure_switch_min_pa=(pneumatics.pressure_regulator_min_pa if line_hysteresis
                                    else 0.0),
            vacuum_switch_min_pa=pneumatics.vacuum_regulator_min_pa if line_hysteresis else 0.0,
            line_decision_time_s=pneumatics.solenoid_min_dwell_s if line_hysteresis else 0.0,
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


_K = safety_kernel


def _topic(is_pressure: bool) -> str:
    return 'pressure_cmd' if is_pressure else 'vacuum_cmd'


def refusal_reason(code: int) -> str:
    """A refusal's reason without the values (the array path; the node's carries them)."""
    return {
        _K.R_NONE: '',
        _K.R_PRESSURE_NOT_FINITE: 'pressure_cmd is not finite',
        _K.R_VACUUM_NOT_FINITE: 'vacuum_cmd is not finite',
        _K.R_PRESSURE_NEGATIVE: 'pressure_cmd is negative (must be >= 0)',
        _K.R_VACUUM_POSITIVE: 'vacuum_cmd is positive (must be <= 0)',
        _K.R_CONTRADICTORY_PRESSURE: 'contradictory: pressure_cmd while the other line asks '
                                     'vacuum at the same stamp',
        _K.R_CONTRADICTORY_VACUUM: 'contradictory: vacuum_cmd while the other line asks '
                                   'pressure at the same stamp',
    }[int(code)]


class SafetyCore:
    """The safety state of ``members`` rigs x their channels; feed it commands and
    displacements, call :meth:`update` (one rig: frames) or :meth:`tick` (arrays).

    The rules run in :mod:`gastro_actuation.safety_kernel` on arrays (members, channels): the
    actuation node is one member, a simulated ensemble N.
    """

    def __init__(self, channel_names: Sequence[str], config: SafetyConfig, *,
                 members: int = 1) -> None:
        if not channel_names or len(set(channel_names)) != len(channel_names):
            raise SafetyConfigError(f'channel names must be unique and non-empty, '
                                    f'got {list(channel_names)}')
        if members < 1:
            raise SafetyConfigError(f'members must be >= 1, got {members!r}')
        self.config = config
        self._params = _K.config_vector(config)
        self._order = tuple(channel_names)
        self._index = {name: index for index, name in enumerate(self._order)}
        self.members = members
        shape = (members, len(self._order))
        self._shape = shape
        self._f, self._i = _K.new_state(members, len(self._order),
                                        config.safe_line is Line.PRESSURE)
        self._estop = np.zeros(members, dtype=bool)
        self._estop_reason = [''] * members
        self._last_refusal = [[''] * len(self._order) for _ in range(members)]
        self._verdicts = np.zeros((2, *shape), dtype=np.int64)
        self._last_t: float | None = None
        self.clock_resets = 0
        self._motion: MotionCheck | None = None
        self._samples_seen = np.zeros(shape, dtype=np.int64)
        self._not_latched = np.zeros(shape, dtype=bool)
        if config.motion_check is not None:
            if config.motion_check.channels != len(self._order):
                raise SafetyConfigError(f'motion_check has {config.motion_check.channels} '
                                        f'channels for {len(self._order)} channel names')
            self._motion = MotionCheck(config.motion_check, shape=shape)

    # ----------------------------------------------------------------- configuration at run time
    def reconfigure(self, config: SafetyConfig) -> None:
        """New limits/timings (already validated by SafetyConfig); the safe line cannot change."""
        if config.safe_line is not self.config.safe_line:
            raise SafetyConfigError('safe_line cannot change while running')
        if (config.motion_check is None) != (self.config.motion_check is None):
            raise SafetyConfigError('the motion check cannot be switched on or off while running')
        self.config = config
        # in place: a compiled caller holding the vector (the simulator's fused step) sees it
        self._params[:] = _K.config_vector(config)

    @property
    def channel_names(self) -> tuple[str, ...]:
        return self._order

    @property
    def motion_check(self) -> MotionCheck | None:
        """The motion check (arrays (members, channels)), None when configured off."""
        return self._motion

    # ------------------------------------------------------------------------- inputs
    def submit_pressure(self, channel: str, t_s: float, stamp_s: float,
                        pressure_pa: float, *, member: int = 0) -> CommandVerdict:
        """A pressure_cmd (Pa, >= 0) stamped ``stamp_s`` arrived at ``t_s``."""
        return self._submit(member, self._channel(channel), True, t_s, stamp_s, pressure_pa)

    def submit_vacuum(self, channel: str, t_s: float, stamp_s: float,
                      vacuum_pa: float, *, member: int = 0) -> CommandVerdict:
        """A vacuum_cmd (Pa, <= 0) stamped ``stamp_s`` arrived at ``t_s``."""
        return self._submit(member, self._channel(channel), False, t_s, stamp_s, vacuum_pa)

    def submit_commands(self, t_s: float, pressure_pa: np.ndarray,
                        vacuum_pa: np.ndarray) -> np.ndarray:
        """Both commands of every member and channel, stamped and arrived at ``t_s`` (arrays
        (members, channels)): the pressure_cmd then the vacuum_cmd of each, as the node takes
        them. Returns the verdict codes (2, members, channels) (``safety_kernel.V_*``)."""
        _K.submit_pairs(self._f, self._i, self._params, float(t_s),
                        np.ascontiguousarray(pressure_pa, dtype=float),
                        np.ascontiguousarray(vacuum_pa, dtype=float), self._estop,
                        self._verdicts)
        return self._verdicts

    def submit_displacement(self, channel: str, t_s: float, displacement_m: float, *,
                            member: int = 0) -> None:
        """A displacement measurement (m) arrived at ``t_s``; non-finite counts as invalid."""
        index = self._channel(channel)
        self._f[_K.F_DISPLACEMENT_M, member, index] = float(displacement_m)
        self._f[_K.F_DISPLACEMENT_T, member, index] = t_s
        self._i[_K.I_SAMPLES, member, index] += 1

    def submit_displacements(self, t_s: float, displacement_m: np.ndarray,
                             arrived: np.ndarray) -> None:
        """The displacements that ``arrived`` at ``t_s`` (arrays (members, channels))."""
        _K.submit_displacements(self._f, self._i, float(t_s),
                                np.ascontiguousarray(displacement_m, dtype=float),
                                np.ascontiguousarray(arrived, dtype=bool))

    def emergency_stop(self, reason: str = 'emergency stop', *,
                       members: np.ndarray | None = None) -> None:
        """Latch the emergency stop: every channel safe until :meth:`release`."""
        chosen = np.ones(self.members, dtype=bool) if members is None else \
            np.asarray(members, dtype=bool)
        for member in np.flatnonzero(chosen):
            if not self._estop_reason[member]:
                self._estop_reason[member] = reason or 'emergency stop'
        self._estop |= chosen
        self._clear_demand(np.broadcast_to(chosen[:, None], self._shape))

    def release(self, *, members: np.ndarray | None = None) -> None:
        """Release the emergency stop (of ``members``, default all); their channels resume with
        the next fresh command."""
        chosen = np.ones(self.members, dtype=bool) if members is None else \
            np.asarray(members, dtype=bool)
        for member in np.flatnonzero(chosen):
            self._estop_reason[member] = ''
        self._estop &= ~chosen
        self._clear_demand(np.broadcast_to(chosen[:, None], self._shape))

    @property
    def emergency_stopped(self) -> bool:
        return bool(self._estop[0])

    def release_motion_latch(self, channels: Iterable[str] | None = None) -> tuple[str, ...]:
        """Release the motion check's latch on ``channels`` (default: all) of member 0;
        returns those released. They resume with the next fresh command (demands cleared)."""
        names = self._order if channels is None else tuple(channels)
        for name in names:
            self._channel(name)
        if self._motion is None:
            return ()
        mask = np.zeros(self._shape, dtype=bool)
        mask[0] = [name in names for name in self._order]
        released = self.release_latches(mask)
        return tuple(name for name, was in zip(self._order, released[0]) if was)

    def release_latches(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Release the motion latch where ``mask`` (members, channels); the released mask."""
        if self._motion is None:
            return np.zeros(self._shape, dtype=bool)
        released = self._motion.release(mask)
        self._clear_demand(released)
        return released

    @property
    def motion_latched(self) -> tuple[str, ...]:
        """The channels of member 0 the motion check holds vented."""
        if self._motion is None:
            return ()
        return tuple(name for name, latched in zip(self._order, self._motion.latched[0])
                     if latched)

    # ------------------------------------------------------------------------- the tick
    def tick(self, t_s: float) -> None:
        """Every rule at ``t_s`` on every member; outputs in :meth:`output_arrays`."""
        self.advance_clock(t_s)
        latched = self._check_motion(t_s)
        _K.tick(self._f, self._i, self._params, float(t_s), self._estop, latched)

    def advance_clock(self, t_s: float) -> None:
        """The part of :meth:`tick` before the rules: a clock that jumped back voids every age.
        (A caller that runs the kernels itself, the simulator's fused step, calls it first.)"""
        if self._last_t is not None and t_s < self._last_t - _TIME_EPS_S:
            # The clock jumped back: ages measured across the jump mean nothing.
            f = self._f
            self.clock_resets += 1
            self._clear_demand(np.ones(self._shape, dtype=bool))
            f[_K.F_DISPLACEMENT_T] = math.nan
            for row in (_K.F_SWITCH_SINCE, _K.F_LINE_SINCE):
                since = f[row]
                f[row] = np.where(np.isnan(since), since, t_s)
            f[_K.F_DECISION_T] = math.nan
        self._last_t = t_s

    def kernel_arguments(self) -> tuple:
        """The arrays the rules run on, for a caller that runs the kernels itself (the
        simulator's fused step): state floats and ints, the config vector, the emergency stops
        (members,), the verdicts (2, members, channels), the motion check's sample counts seen,
        the motion check (or None)."""
        return (self._f, self._i, self._params, self._estop, self._verdicts,
                self._samples_seen, self._motion)

    def output_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(pressure Pa, vacuum Pa, line is pressure, switching) of the last tick, views
        (members, channels)."""
        i = self._i
        return (self._f[_K.F_OUT_P], self._f[_K.F_OUT_V], i[_K.I_LINE_IS_PRESSURE] == 1,
                i[_K.I_SWITCHING] == 1)

    @property
    def modes(self) -> np.ndarray:
        """The mode codes of the last tick (members, channels), ``safety_kernel.M_*``."""
        return self._i[_K.I_MODE]

    @property
    def interlocked(self) -> np.ndarray:
        return self._i[_K.I_INTERLOCKED] == 1

    def counts(self, name: str) -> np.ndarray:
        """A counter (members, channels): watchdog_trips, interlock_trips, clamps, refusals,
        line_switches."""
        row = {'watchdog_trips': _K.I_WATCHDOG_TRIPS, 'interlock_trips': _K.I_INTERLOCK_TRIPS,
               'clamps': _K.I_CLAMPS, 'refusals': _K.I_REFUSALS,
               'line_switches': _K.I_LINE_SWITCHES}[name]
        return self._i[row]

    @property
    def last_refusal_codes(self) -> np.ndarray:
        return self._i[_K.I_LAST_REFUSAL]

    def update(self, t_s: float) -> SafetyFrame:
        """Outputs and statuses of member 0 at ``t_s`` (the node's tick)."""
        self.tick(t_s)
        f, i = self._f, self._i
        latched = None if self._motion is None else self._motion.latched[0]
        outputs = []
        statuses = []
        for index, name in enumerate(self._order):
            line = Line.PRESSURE if i[_K.I_LINE_IS_PRESSURE, 0, index] == 1 else Line.VACUUM
            output = ChannelOutput(name, float(f[_K.F_OUT_P, 0, index]),
                                   float(f[_K.F_OUT_V, 0, index]), line,
                                   switching=bool(i[_K.I_SWITCHING, 0, index]))
            outputs.append(output)
            displacement = float(f[_K.F_DISPLACEMENT_M, 0, index])
            statuses.append(ChannelStatus(
                channel=name, output=output, mode=_K.MODE_NAMES[i[_K.I_MODE, 0, index]],
                pressure_inhibit=self._inhibit_message(int(i[_K.I_INHIBIT, 0, index]),
                                                       displacement),
                displacement_m=displacement,
                watchdog_trips=int(i[_K.I_WATCHDOG_TRIPS, 0, index]),
                interlock_trips=int(i[_K.I_INTERLOCK_TRIPS, 0, index]),
                clamps=int(i[_K.I_CLAMPS, 0, index]),
                refusals=int(i[_K.I_REFUSALS, 0, index]),
                last_refusal=self._last_refusal[0][index] or refusal_reason(
                    i[_K.I_LAST_REFUSAL, 0, index]),
                line_switches=int(i[_K.I_LINE_SWITCHES, 0, index]),
                motion_latch=(self._motion.reason((0, index))
                              if latched is not None and latched[index] else ''),
                motion_trips=0 if self._motion is None else int(self._motion.trips[0, index])))
        return SafetyFrame(t_s, tuple(outputs), tuple(statuses), self.emergency_stopped,
                           self._estop_reason[0])

    def safe_outputs(self) -> tuple[ChannelOutput, ...]:
        """What every channel looks like fully safe (for shutdown)."""
        return tuple(ChannelOutput(name, 0.0, 0.0, self.config.safe_line) for name in self._order)

    # ------------------------------------------------------------------------- internals
    def _clear_demand(self, mask: np.ndarray) -> None:
        safety_kernel.clear_demand(self._f, self._i, mask)

    def _check_motion(self, t_s: float) -> np.ndarray:
        """Run the motion check on what was applied since the last tick; the latched mask."""
        if self._motion is None:
            return self._not_latched
        f = self._f
        displacement_t = f[_K.F_DISPLACEMENT_T]
        valid = ~np.isnan(displacement_t) & (
            t_s - displacement_t <= self.config.displacement_timeout_s + _TIME_EPS_S)
        samples = self._i[_K.I_SAMPLES]
        new_sample = samples != self._samples_seen
        self._samples_seen[...] = samples
        self._motion.update(t_s, f[_K.F_APPLIED].copy(), f[_K.F_DISPLACEMENT_M].copy(), valid,
                            new_sample)
        return np.ascontiguousarray(self._motion.latched)

    def _channel(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise UnknownChannelError(f'no channel {name!r}') from None

    def _submit(self, member: int, index: int, is_pressure: bool, t_s: float, stamp_s: float,
                value: float) -> CommandVerdict:
        value = float(value)
        stamp = t_s if stamp_s == 0.0 else stamp_s
        other_value = float(self._f[_K.F_V_VALUE if is_pressure else _K.F_P_VALUE, member,
                                    index])
        code = _K.submit_half_fast(self._f, self._i, self._params, member, index, is_pressure,
                                   t_s, stamp_s, value, bool(self._estop[member]))
        topic = _topic(is_pressure)
        if code == _K.V_ACCEPTED:
            return CommandVerdict(Verdict.ACCEPTED)
        if code == _K.V_CLAMPED:
            return CommandVerdict(Verdict.CLAMPED, 'clamped to the limit')
        if code == _K.V_SUPERSEDED:
            return CommandVerdict(Verdict.SUPERSEDED,
                                  f'{topic} stamped {stamp:.3f} s is older than the other line')
        if code == _K.V_REFUSED_ESTOP:
            return CommandVerdict(Verdict.REFUSED, 'emergency stop latched')
        if code == _K.V_REFUSED_STAMP:
            return CommandVerdict(Verdict.REFUSED, f'{topic}: the other command of stamp '
                                  f'{stamp:.3f} s was refused')
        reason_code = int(self._i[_K.I_LAST_REFUSAL, member, index])
        if reason_code in (_K.R_PRESSURE_NOT_FINITE, _K.R_VACUUM_NOT_FINITE):
            reason = f'{topic} is {value} (not finite)'
        elif reason_code == _K.R_PRESSURE_NEGATIVE:
            reason = f'{topic} {value:.0f} Pa is negative (must be >= 0)'
        elif reason_code == _K.R_VACUUM_POSITIVE:
            reason = f'{topic} {value:.0f} Pa is positive (must be <= 0)'
        else:
            reason = (f'contradictory: {topic} {value:.0f} Pa while the other line asks '
                      f'{other_value:.0f} Pa at the same stamp {stamp:.3f} s')
        self._last_refusal[member][index] = reason
        return CommandVerdict(Verdict.REFUSED, reason)

    def _inhibit_message(self, code: int, d: float) -> str:
        if code == _K.H_NONE:
            return ''
        if code == _K.H_NO_DISPLACEMENT:
            return 'no displacement'
        if code == _K.H_STALE:
            return 'displacement stale'
        if code == _K.H_INVALID:
            return 'displacement invalid'
        return self._interlock_message(d)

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
