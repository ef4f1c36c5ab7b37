"""Excitation signals for system identification, inside the rig limits (pure, no rclpy).

An :class:`Exciter` commands pressure and vacuum directly (no controller in the loop) so that a
recorded run shows how each channel answers its commands. Per excited channel the plan plays,
from the channel's start time:

1. ``settle_s`` at 0 Pa (the fit starts from rest),
2. a pressure step to ``step_pressure_pa`` for ``step_hold_s``, then 0 Pa for ``step_hold_s``,
3. a vacuum step to ``step_vacuum_pa`` for ``step_hold_s``, then 0 Pa for ``step_hold_s``,
4. a logarithmic chirp ``bias_pa + amplitude_pa sin(phi(t))`` from ``chirp_start_hz`` to
   ``chirp_end_hz`` over ``chirp_s`` (the regulators stay above their lower end: bias > amplitude),
5. a PRBS between ``bias_pa - amplitude_pa`` and ``bias_pa + amplitude_pa`` (maximum-length 9-bit
   LFSR, one bit per ``prbs_bit_s``, a different phase per channel) for ``prbs_s``:
   ``identify`` holds this last part out of the fit and scores the model on it,
6. 0 Pa to the end.

``mode='all'`` plays the plan on every channel at once; ``mode='each'`` plays it on one channel
after the other (the others rest at 0 Pa), so a channel's answer carries no neighbour's motion.

Safety (besides the actuation node's own rules, which stay in force): levels are checked against
``rig.limits`` when the plan is built (an :class:`ExcitationError` names the option), commands
are clamped to the limits, and a channel whose measured displacement passes
``interlock_margin_m`` below the rig's displacement interlock commands 0 Pa until it falls back
below the margin's twice (hysteresis): the exciter never drives a bellows into the interlock.
A missing (NaN) measurement also commands 0 Pa on that channel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

from gastro_description.rig import Rig
from gastro_description.signals import ChannelCommands, ReferenceSample

__all__ = [
    'EXCITATION_MODES',
    'ExcitationError',
    'ExcitationPlan',
    'Exciter',
    'prbs_bits',
]

EXCITATION_MODES = ('all', 'each')


def _option(default: object, description: str) -> object:
    """A plan field with its parameter description (the exciter node declares from it)."""
    return field(default=default, metadata={'description': description})


class ExcitationError(ValueError):
    """An excitation plan that is impossible or unsafe for the rig; ``option`` names the field."""

    def __init__(self, option: str, problem: str) -> None:
        self.option = option
        self.problem = problem
        super().__init__(f'{option}: {problem}')


@dataclass(frozen=True)
class ExcitationPlan:
    """What the exciter plays per channel (SI: Pa, s, Hz, m)."""

    mode: str = _option('all', 'all: every channel at once; each: one channel after the other')
    settle_s: float = _option(2.0, 'rest at 0 Pa before the plan (s)')
    step_pressure_pa: float = _option(40000.0, 'pressure step level (Pa)')
    step_vacuum_pa: float = _option(-30000.0, 'vacuum step level (Pa)')
    step_hold_s: float = _option(8.0, 'each step is held, then 0 Pa, this long (s)')
    bias_pa: float = _option(35000.0, 'chirp and PRBS centre (Pa)')
    amplitude_pa: float = _option(25000.0, 'chirp and PRBS amplitude (Pa), below bias_pa')
    chirp_start_hz: float = _option(0.01, 'chirp start frequency (Hz)')
    chirp_end_hz: float = _option(2.0, 'chirp end frequency (Hz)')
    chirp_s: float = _option(100.0, 'chirp duration (s)')
    prbs_bit_s: float = _option(0.4, 'PRBS bit length (s)')
    prbs_s: float = _option(30.0, 'PRBS duration (s), held out of the fit')
    interlock_margin_m: float = _option(
        0.0015, 'commands 0 Pa this far below the rig displacement interlock (m)')

    def __post_init__(self) -> None:
        if self.mode not in EXCITATION_MODES:
            raise ExcitationError('mode', f'must be one of {", ".join(EXCITATION_MODES)}, '
                                  f'got {self.mode!r}')
        for item in fields(self):
            if item.name == 'mode':
                continue
            value = getattr(self, item.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                    not math.isfinite(value):
                raise ExcitationError(item.name, f'must be a finite number, got {value!r}')
        for name in ('step_hold_s', 'chirp_s', 'prbs_s', 'prbs_bit_s', 'chirp_start_hz',
                     'chirp_end_hz', 'interlock_margin_m'):
            if getattr(self, name) <= 0.0:
                raise ExcitationError(name, f'must be > 0, got {getattr(self, name)}')
        if self.settle_s < 0.0:
            raise ExcitationError('settle_s', f'must be >= 0, got {self.settle_s}')
        if self.step_pressure_pa <= 0.0:
            raise ExcitationError('step_pressure_pa', 'must be > 0 (a pressure step)')
        if self.step_vacuum_pa >= 0.0:
            raise ExcitationError('step_vacuum_pa', 'must be < 0 (a vacuum step)')
        if not 0.0 < self.amplitude_pa < self.bias_pa:
            raise ExcitationError('amplitude_pa', f'must lie in (0, bias_pa={self.bias_pa}) so '
                                  'the chirp and PRBS stay on the pressure line')
        if self.chirp_end_hz <= self.chirp_start_hz:
            raise ExcitationError('chirp_end_hz', 'must exceed chirp_start_hz')

    @property
    def chirp_start_s(self) -> float:
        return self.settle_s + 4.0 * self.step_hold_s

    @property
    def prbs_start_s(self) -> float:
        return self.chirp_start_s + self.chirp_s

    @property
    def channel_duration_s(self) -> float:
        """How long one channel's plan lasts."""
        return self.prbs_start_s + self.prbs_s

    def duration_s(self, channels: int) -> float:
        """The whole run: once (``all``) or once per channel (``each``)."""
        return self.channel_duration_s * (channels if self.mode == 'each' else 1)

    def check_against(self, rig: Rig) -> ExcitationPlan:
        """Return self, or raise if a level passes the rig's limits."""
        limits = rig.limits
        highest = max(self.step_pressure_pa, self.bias_pa + self.amplitude_pa)
        if highest > limits.pressure_max_pa:
            raise ExcitationError(
                'step_pressure_pa' if self.step_pressure_pa >= highest else 'amplitude_pa',
                f'{highest:g} Pa exceeds the rig limit pressure_max_pa '
                f'{limits.pressure_max_pa:g} Pa ({rig.source})')
        if self.step_vacuum_pa < limits.vacuum_min_pa:
            raise ExcitationError('step_vacuum_pa', f'{self.step_vacuum_pa:g} Pa is below the '
                                  f'rig limit vacuum_min_pa {limits.vacuum_min_pa:g} Pa')
        span = limits.displacement_interlock_m - rig.course.neutral_m
        if self.interlock_margin_m >= span:
            raise ExcitationError('interlock_margin_m', f'must be below {span:g} m (the '
                                  'interlock above neutral)')
        return self

    def with_changes(self, **changes: object) -> ExcitationPlan:
        known = {item.name for item in fields(self)}
        for name in changes:
            if name not in known:
                raise ExcitationError(name, 'no such excitation option')
        return replace(self, **changes)

    def command_pa(self, t_s: np.ndarray | float, channel: int) -> np.ndarray:
        """The signed command (Pa: > 0 pressure, < 0 vacuum) of ``channel`` at plan time(s)."""
        t = np.asarray(t_s, dtype=float)
        local = t - (channel * self.channel_duration_s if self.mode == 'each' else 0.0)
        out = np.zeros(t.shape)
        hold = self.step_hold_s
        step_p = (local >= self.settle_s) & (local < self.settle_s + hold)
        step_v = (local >= self.settle_s + 2 * hold) & (local < self.settle_s + 3 * hold)
        out[step_p] = self.step_pressure_pa
        out[step_v] = self.step_vacuum_pa
        in_chirp = (local >= self.chirp_start_s) & (local < self.prbs_start_s)
        if np.any(in_chirp):
            tau = local[in_chirp] - self.chirp_start_s
            ratio = self.chirp_end_hz / self.chirp_start_hz
            rate = math.log(ratio) / self.chirp_s
            # phi(t) = 2 pi f0 (exp(rate t) - 1) / rate: instantaneous frequency f0 exp(rate t).
            phase = 2.0 * math.pi * self.chirp_start_hz * np.expm1(rate * tau) / rate
            out[in_chirp] = self.bias_pa + self.amplitude_pa * np.sin(phase)
        in_prbs = (local >= self.prbs_start_s) & (local < self.channel_duration_s)
        if np.any(in_prbs):
            bits = prbs_bits(9)
            index = ((local[in_prbs] - self.prbs_start_s) // self.prbs_bit_s).astype(int)
            offset = 37 * channel
            level = bits[(index + offset) % bits.size]
            out[in_prbs] = self.bias_pa + self.amplitude_pa * np.where(level, 1.0, -1.0)
        return out


def prbs_bits(order: int) -> np.ndarray:
    """One period (2^order - 1 bits) of a maximum-length LFSR sequence (Fibonacci form)."""
    taps = {5: (5, 3), 7: (7, 6), 9: (9, 5), 11: (11, 9)}
    if order not in taps:
        raise ExcitationError('prbs order', f'must be one of {sorted(taps)}, got {order}')
    a, b = taps[order]
    state = [1] * order
    bits = []
    for _ in range(2 ** order - 1):
        bits.append(state[-1])
        feedback = state[a - 1] ^ state[b - 1]
        state = [feedback] + state[:-1]
    return np.array(bits, dtype=bool)


class Exciter:
    """The plan as a controller core: ``update(t, dt, measured, reference)`` -> commands.

    Plan time starts at the first update (or at ``start(t)``); the reference is not used (the
    argument exists so the batch runner and the node treat the exciter like a controller).
    """

    name = 'exciter'

    def __init__(self, rig: Rig, plan: ExcitationPlan | None = None) -> None:
        self.rig = rig
        self.plan = (plan or ExcitationPlan()).check_against(rig)
        self.channels = len(rig.channels)
        self.area_m2 = np.array([channel.effective_area_m2 for channel in rig.channels])
        self._start_s: float | None = None
        self._cut = np.zeros(self.channels, dtype=bool)
        self.interlock_events = np.zeros(self.channels, dtype=int)

    @property
    def start_s(self) -> float | None:
        return self._start_s

    def start(self, t_s: float) -> None:
        self._start_s = float(t_s)

    def finished(self, t_s: float) -> bool:
        """Whether the plan has been played to its end at ``t_s``."""
        return self._start_s is not None and \
            t_s - self._start_s >= self.plan.duration_s(self.channels)

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample | None = None, *,
               sample_times_s: np.ndarray | None = None) -> ChannelCommands:
        if self._start_s is None:
            self.start(t_s)
        measured = np.asarray(measured_position_m, dtype=float)
        if measured.shape != (self.channels,):
            raise ExcitationError('measured_position_m', f'must have {self.channels} entries, '
                                  f'got shape {measured.shape}')
        local = float(t_s) - self._start_s
        command = np.array([float(self.plan.command_pa(local, j)) for j in range(self.channels)])
        limits = self.rig.limits
        command = np.clip(command, limits.vacuum_min_pa, limits.pressure_max_pa)
        valid = np.isfinite(measured)
        margin = self.plan.interlock_margin_m
        cut_at = limits.displacement_interlock_m - margin
        with np.errstate(invalid='ignore'):
            newly = valid & ~self._cut & (measured > cut_at)
            released = valid & self._cut & (measured < cut_at - margin)
        self.interlock_events += newly
        self._cut = (self._cut | newly) & ~released
        command = np.where(valid & ~(self._cut & (command > 0.0)), command, 0.0)
        pressure = np.maximum(command, 0.0) + 0.0
        vacuum = np.minimum(command, 0.0) + 0.0
        return ChannelCommands(t_s=float(t_s), force_n=(pressure + vacuum) * self.area_m2,
                               pressure_cmd_pa=pressure, vacuum_cmd_pa=vacuum, valid=valid)
