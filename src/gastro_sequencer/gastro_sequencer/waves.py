"""Antral contraction waves: sinusoid and sawtooth, travelling PA -> TA with a per-channel lag.

Pure module (no rclpy), SI units. Time is always passed in explicitly as the *elapsed time* since
the experiment's phase zero (``elapsed_s``); the sequencer core maps node time onto it.

Conventions (what every consumer can rely on):

* Phase zero is the instant the wave starts at the first channel (pa1). Channel ``i`` lags by
  ``lag_i`` seconds: with a wave speed ``c`` that is ``(position_i - position_pa1) / c``, its
  distance along the central curve from pa1 over the speed (or an explicit lag per segment).
* Before the wave reaches a channel (``elapsed_s < lag_i``, also before the start) the channel
  *holds the offset*: position = offset, velocity = acceleration = 0. Both waves are phased so they
  pass through the offset at phase zero, so the position is continuous when the wave arrives; the
  velocity steps once from 0 to the wave's initial slope (``2 pi f A`` for the sinusoid, the ramp
  slope for the sawtooth), which is small (1.3 mm/s at the paper's 0.05 Hz, 4 mm) and bounded.
* Sinusoid: ``offset + A sin(2 pi f tau)``, rising first (a contraction extends the bellows);
  exact closed-form first and second derivatives.
* Sawtooth: rises linearly from ``offset - A`` to ``offset + A`` and falls back once per period;
  it passes the offset mid-ramp at phase zero. An ideal fall is a jump whose derivative is a Dirac
  impulse that no feedforward can use and no regulator can deliver, so the fall takes
  ``edge_s`` seconds (default set by the node, 0.5 s): a quintic Hermite blend that joins the ramps
  with equal position, velocity and acceleration, so the whole wave is C2 and its velocity and
  acceleration are the exact derivatives of the published position (bounded: about
  ``-1.9 * 2A / edge_s`` peak velocity). ``edge_s = 0`` gives the ideal sawtooth
  (``scipy.signal.sawtooth``): the position jumps by ``-2A`` and the derivatives are the one-sided
  ones of the ramp (slope ``2 A f``, zero acceleration), i.e. the impulse is dropped and the
  feedback alone handles the step.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from gastro_description.kernels import load_numba, numpy_rounding_jit
from gastro_description.rig import Course, Rig

__all__ = [
    'TrajectoryArrays',
    'TravellingWave',
    'WaveError',
    'WaveShape',
    'WaveSpec',
    'lags_from_segments',
    'lags_from_speed',
    'sample_kernel',
    'travelling_wave_loops',
    'waveform',
]


class WaveError(ValueError):
    """A wave that is ill-defined or would drive the bellows outside their course."""


class WaveShape(str, Enum):
    """The periodic shapes the sequencer can play."""

    SINUSOID = 'sinusoid'
    SAWTOOTH = 'sawtooth'


@dataclass(frozen=True)
class TrajectoryArrays:
    """Positions (m), velocities (m/s), accelerations (m/s^2), each shaped (times, channels)."""

    position_m: np.ndarray
    velocity_m_s: np.ndarray
    acceleration_m_s2: np.ndarray


@dataclass(frozen=True)
class WaveSpec:
    """One channel's periodic wave (the same for every channel; the lag is applied outside)."""

    shape: WaveShape
    frequency_hz: float
    amplitude_m: float
    offset_m: float
    edge_s: float = 0.0

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, 'shape', WaveShape(self.shape))
        except ValueError:
            choices = ', '.join(shape.value for shape in WaveShape)
            raise WaveError(f'wave must be one of {choices}, got {self.shape!r}') from None
        for name in ('frequency_hz', 'amplitude_m', 'offset_m', 'edge_s'):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise WaveError(f'{name} must be finite, got {value!r}')
        if self.frequency_hz <= 0.0:
            raise WaveError(f'frequency_hz must be > 0, got {self.frequency_hz}')
        if self.amplitude_m < 0.0:
            raise WaveError(f'amplitude_m must be >= 0, got {self.amplitude_m}')
        if self.edge_s < 0.0:
            raise WaveError(f'sawtooth edge_s must be >= 0, got {self.edge_s}')
        if self.shape is WaveShape.SAWTOOTH and self.edge_s > 0.5 * self.period_s:
            raise WaveError(
                f'sawtooth edge_s {self.edge_s:g} s must be at most half the period '
                f'({0.5 * self.period_s:g} s at {self.frequency_hz:g} Hz)')

    @property
    def period_s(self) -> float:
        return 1.0 / self.frequency_hz

    @property
    def ramp_slope_m_s(self) -> float:
        """The sawtooth's rising slope (2A over the ramp time)."""
        return 2.0 * self.amplitude_m / (self.period_s - self.edge_s)

    def bounds_m(self) -> tuple[float, float]:
        """Exact lowest and highest position the wave reaches (the sawtooth edge overshoots a
        little, by far less than a micrometre at the defaults, because it meets the ramps with
        their slope)."""
        low = self.offset_m - self.amplitude_m
        high = self.offset_m + self.amplitude_m
        if self.shape is WaveShape.SAWTOOTH and self.edge_s > 0.0 and self.amplitude_m > 0.0:
            overshoot = _edge_overshoot_m(self.ramp_slope_m_s, self.edge_s, self.amplitude_m)
            low, high = low - overshoot, high + overshoot
        return low, high

    def check_course(self, course: Course) -> None:
        """Refuse a wave that would leave the bellows course (beyond max_m the bellows may
        rupture; below min_m is more vacuum than exists)."""
        low, high = self.bounds_m()
        if high > course.max_m + 1e-12:
            raise WaveError(
                f'offset {self.offset_m * 1e3:g} mm + amplitude {self.amplitude_m * 1e3:g} mm '
                f'reaches {high * 1e3:.4g} mm, beyond the bellows course max '
                f'{course.max_m * 1e3:g} mm (rig course.max_m): the bellows may rupture')
        if low < course.min_m - 1e-12:
            raise WaveError(
                f'offset {self.offset_m * 1e3:g} mm - amplitude {self.amplitude_m * 1e3:g} mm '
                f'reaches {low * 1e3:.4g} mm, below the bellows course min '
                f'{course.min_m * 1e3:g} mm (rig course.min_m)')


def _smoothstep5(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """h(u) = 10u^3 - 15u^4 + 6u^5 and its first two derivatives: 0 -> 1 with h', h'' = 0 at
    both ends."""
    h = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
    dh = 30.0 * u * u * (1.0 - u) ** 2
    ddh = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return h, dh, ddh


def _edge_overshoot_m(slope_m_s: float, edge_s: float, amplitude_m: float) -> float:
    # On the edge p(sigma) = high + s*sigma + D*h(sigma/e), D = -(2A + s*e). p' = 0 where
    # h'(u) = 30 u^2 (1-u)^2 = s*e / -D, whose small root is the maximum above `high` (the
    # minimum below `low` mirrors it).
    drop = 2.0 * amplitude_m + slope_m_s * edge_s
    ratio = slope_m_s * edge_s / drop
    root = math.sqrt(ratio / 30.0)  # u (1 - u)
    u = 0.5 * (1.0 - math.sqrt(max(0.0, 1.0 - 4.0 * root)))
    h, _, _ = _smoothstep5(np.array(u))
    return max(0.0, slope_m_s * u * edge_s - drop * float(h))


def waveform(spec: WaveSpec, elapsed_s: np.ndarray) -> TrajectoryArrays:
    """The wave at ``elapsed_s`` (any shape) after its own phase zero; holds the offset before."""
    tau = np.asarray(elapsed_s, dtype=float)
    started = tau >= 0.0
    amplitude = spec.amplitude_m
    if spec.shape is WaveShape.SINUSOID:
        omega = 2.0 * math.pi * spec.frequency_hz
        angle = omega * tau
        sin, cos = np.sin(angle), np.cos(angle)
        deviation = amplitude * sin
        velocity = amplitude * omega * cos
        acceleration = -amplitude * omega * omega * sin
    else:
        deviation, velocity, acceleration = _sawtooth(spec, tau)
    position = np.where(started, spec.offset_m + deviation, spec.offset_m)
    velocity = np.where(started, velocity, 0.0)
    acceleration = np.where(started, acceleration, 0.0)
    return TrajectoryArrays(position, velocity, acceleration)


def _sawtooth(spec: WaveSpec, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    period = spec.period_s
    amplitude = spec.amplitude_m
    ramp_fraction = (period - spec.edge_s) / period
    slope = spec.ramp_slope_m_s
    # psi: position in the cycle measured from the bottom of the ramp; phase zero is mid-ramp.
    psi = np.mod(tau * spec.frequency_hz + 0.5 * ramp_fraction, 1.0)
    on_ramp = psi < ramp_fraction
    deviation = -amplitude + slope * psi * period
    velocity = np.full_like(tau, slope)
    acceleration = np.zeros_like(tau)
    if spec.edge_s > 0.0:
        sigma = np.clip((psi - ramp_fraction) * period, 0.0, spec.edge_s)
        drop = -(2.0 * amplitude + slope * spec.edge_s)
        h, dh, ddh = _smoothstep5(sigma / spec.edge_s)
        edge_deviation = amplitude + slope * sigma + drop * h
        edge_velocity = slope + drop * dh / spec.edge_s
        edge_acceleration = drop * ddh / spec.edge_s ** 2
        deviation = np.where(on_ramp, deviation, edge_deviation)
        velocity = np.where(on_ramp, velocity, edge_velocity)
        acceleration = np.where(on_ramp, acceleration, edge_acceleration)
    return deviation, velocity, acceleration


def lags_from_speed(rig: Rig, wave_speed_m_s: float) -> np.ndarray:
    """Per-channel lag (s): distance along the central curve from the first channel / speed."""
    if not math.isfinite(wave_speed_m_s) or wave_speed_m_s <= 0.0:
        raise WaveError(f'wave_speed_m_s must be > 0, got {wave_speed_m_s!r}')
    positions = np.array([channel.position_m for channel in rig.channels])
    return (positions - positions[0]) / wave_speed_m_s


def lags_from_segments(rig: Rig, segment_lags_s: Mapping[str, float] | Sequence[float]
                       ) -> np.ndarray:
    """Per-channel lag (s) from one lag per segment (a mapping by name, or a list in rig order);
    every channel of a segment gets its segment's lag."""
    names = [segment.name for segment in rig.segments]
    if isinstance(segment_lags_s, Mapping):
        unknown = sorted(set(segment_lags_s) - set(names))
        if unknown:
            raise WaveError(f'unknown segment(s) {unknown}; the rig has {names}')
        missing = [name for name in names if name not in segment_lags_s]
        if missing:
            raise WaveError(f'segment lags missing for {missing}')
        by_name = {name: float(segment_lags_s[name]) for name in names}
    else:
        values = [float(value) for value in segment_lags_s]
        if len(values) != len(names):
            raise WaveError(f'need one lag per segment ({len(names)}: {", ".join(names)}), '
                            f'got {len(values)}')
        by_name = dict(zip(names, values))
    for name, lag in by_name.items():
        if not math.isfinite(lag) or lag < 0.0:
            raise WaveError(f'lag of segment {name!r} must be finite and >= 0, got {lag!r}')
    return np.array([by_name[channel.segment] for channel in rig.channels])


@dataclass(frozen=True, eq=False)
class TravellingWave:
    """A :class:`WaveSpec` played on every channel with its own lag: a reference source."""

    spec: WaveSpec
    channel_names: tuple[str, ...]
    lags_s: np.ndarray
    #: False: a channel holds the offset until the wave reaches it (a first wave after a start).
    #: True: the wave is established, as in a stomach that has been contracting for a while:
    #: from phase zero every channel plays the periodic wave at its own lag at once (a channel
    #: the wave has "not reached yet" plays the previous period), so a run of one period set
    #: exercises every channel over its whole duration. The price is a position step at phase
    #: zero on every lagging channel (at most the amplitude), which the transient absorbs.
    established: bool = False

    def __post_init__(self) -> None:
        lags = np.asarray(self.lags_s, dtype=float).reshape(-1)
        if lags.shape != (len(self.channel_names),):
            raise WaveError(f'need one lag per channel ({len(self.channel_names)}), '
                            f'got {lags.size}')
        if not np.all(np.isfinite(lags)) or np.any(lags < 0.0):
            raise WaveError(f'lags must be finite and >= 0, got {lags.tolist()}')
        lags.setflags(write=False)
        object.__setattr__(self, 'lags_s', lags)
        # what travelling_wave_loops reads of the spec, packed once (not a field: a frozen
        # value's derived constant, made again by dataclasses.replace)
        spec = self.spec
        constants = np.array([
            1.0 if spec.shape is WaveShape.SINUSOID else 0.0, 1.0 if self.established else 0.0,
            spec.offset_m, spec.amplitude_m, spec.frequency_hz, spec.period_s, spec.edge_s,
            spec.ramp_slope_m_s])
        constants.setflags(write=False)
        object.__setattr__(self, '_kernel_constants', constants)

    @classmethod
    def on_rig(cls, rig: Rig, spec: WaveSpec, *, wave_speed_m_s: float | None = None,
               segment_lags_s: Mapping[str, float] | Sequence[float] | None = None
               ) -> TravellingWave:
        """The wave on ``rig``'s channels, checked against its course; lags from the wave speed
        or, when given, from explicit per-segment lags."""
        spec.check_course(rig.course)
        if segment_lags_s is not None and len(segment_lags_s) > 0:
            lags = lags_from_segments(rig, segment_lags_s)
        elif wave_speed_m_s is not None:
            lags = lags_from_speed(rig, wave_speed_m_s)
        else:
            raise WaveError('a travelling wave needs wave_speed_m_s or segment lags')
        return cls(spec, rig.channel_names, lags)

    def hold_position_m(self) -> np.ndarray:
        """What each channel holds before the wave reaches it (and while stopped)."""
        return np.full(len(self.channel_names), self.spec.offset_m)

    def evaluate(self, elapsed_s: np.ndarray) -> TrajectoryArrays:
        """The reference at each of ``elapsed_s`` (1-D, since phase zero): (times, channels)."""
        elapsed = np.asarray(elapsed_s, dtype=float).reshape(-1, 1)
        tau = elapsed - self.lags_s.reshape(1, -1)
        if self.established:
            # the wave is periodic from its phase zero on, so tau mod period is the same wave
            tau = np.where((elapsed >= 0.0) & (tau < 0.0), np.mod(tau, self.spec.period_s), tau)
        return waveform(self.spec, tau)

    def sample(self, elapsed_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position, velocity, acceleration) of every channel at one ``elapsed_s``: row 0 of
        :meth:`evaluate`, the same numbers, by :func:`travelling_wave_loops` (the sequencer's
        per-tick sample; see :func:`sample_kernel` for which form runs)."""
        out = np.empty((3, self.lags_s.shape[0]))
        sample_kernel()(self._kernel_constants, float(elapsed_s), self.lags_s, out)
        return out[0], out[1], out[2]

    def describe(self) -> str:
        spec = self.spec
        text = (f'{spec.shape.value} {spec.frequency_hz:g} Hz, amplitude '
                f'{spec.amplitude_m * 1e3:g} mm, offset {spec.offset_m * 1e3:g} mm')
        if spec.shape is WaveShape.SAWTOOTH:
            text += f', edge {spec.edge_s:g} s'
        if self.established:
            text += ', established (no hold before the wave arrives)'
        return text


def travelling_wave_loops(constants: np.ndarray, elapsed_s: float, lags_s: np.ndarray,
                          out: np.ndarray) -> None:
    """:meth:`TravellingWave.evaluate` at one instant, channel by channel.

    The same expressions in the same order as :func:`waveform` (sin and cos are the C
    library's in both), so the same numbers, plain or compiled (:func:`sample_kernel`);
    ``constants``: sinusoid (1/0),
    established (1/0), offset (m), amplitude (m), frequency (Hz), period (s), sawtooth edge
    (s), ramp slope (m/s); ``out`` rows: position, velocity, acceleration.
    """
    sinusoid, established = constants[0] != 0.0, constants[1] != 0.0
    offset_m, amplitude_m, frequency_hz = constants[2], constants[3], constants[4]
    period_s, edge_s, slope_m_s = constants[5], constants[6], constants[7]
    omega = 2.0 * math.pi * frequency_hz
    ramp_fraction = (period_s - edge_s) / period_s
    for j in range(lags_s.shape[0]):
        tau = elapsed_s - lags_s[j]
        if established and elapsed_s >= 0.0 and tau < 0.0:
            tau = tau % period_s
        if sinusoid:
            angle = omega * tau
            sin, cos = math.sin(angle), math.cos(angle)
            deviation = amplitude_m * sin
            velocity = amplitude_m * omega * cos
            acceleration = -amplitude_m * omega * omega * sin
        else:
            psi = (tau * frequency_hz + 0.5 * ramp_fraction) % 1.0
            deviation = -amplitude_m + slope_m_s * psi * period_s
            velocity = slope_m_s
            acceleration = 0.0
            if edge_s > 0.0 and not psi < ramp_fraction:
                sigma = min(max((psi - ramp_fraction) * period_s, 0.0), edge_s)
                drop = -(2.0 * amplitude_m + slope_m_s * edge_s)
                u = sigma / edge_s
                h = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
                dh = 30.0 * u * u * ((1.0 - u) * (1.0 - u))
                ddh = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
                deviation = amplitude_m + slope_m_s * sigma + drop * h
                velocity = slope_m_s + drop * dh / edge_s
                acceleration = drop * ddh / edge_s ** 2
        if tau >= 0.0:
            out[0, j] = offset_m + deviation
            out[1, j] = velocity
            out[2, j] = acceleration
        else:
            out[0, j] = offset_m
            out[1, j] = 0.0
            out[2, j] = 0.0


#: the form of travelling_wave_loops that sample() runs, decided at the first sample
_KERNEL: Callable[..., None] | None = None


def sample_kernel() -> Callable[..., None]:
    """The compiled :func:`travelling_wave_loops` where this process already loaded numba (it
    steps compiled cores: the batch runners, the sim; from numba's cache), else the plain
    Python loops (the sequencer node: ~10 us a sample at 50 Hz, where loading numba and LLVM
    for it cost ~145 MB and seconds of start-up, issue 28). The same numbers either way (the
    tests check both); decided once, at the first sample."""
    global _KERNEL
    if _KERNEL is None:
        numba = load_numba() if 'numba' in sys.modules else None
        if numba is None:
            _KERNEL = travelling_wave_loops
        else:
            kernel = numpy_rounding_jit(numba)(travelling_wave_loops)
            # TravellingWave's constants and lags are read-only (a frozen value): that type
            frozen = numba.types.Array(numba.types.float64, 1, 'C', readonly=True)
            kernel.compile((frozen, numba.types.float64, frozen, numba.types.float64[:, ::1]))
            _KERNEL = kernel
    return _KERNEL
