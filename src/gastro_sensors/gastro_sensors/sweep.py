"""The sensor sweep: read every channel's VCNL4040 in turn through the mux, with fault handling.

Pure core (no rclpy). Time comes from an injected ``clock`` (seconds, the node's clock in the
node), read right after each PS_Data transaction so every reading is stamped when it was taken.

Per sweep, in rig channel order: select the channel's mux port (verified by read-back), read
PS_Data, convert counts to displacement with the channel's calibration, check the range, low-pass
filter. At the end the mux is deselected, so nothing stays connected between sweeps.

Faults:

* An OSError/NACK on a sensor is retried ``retries`` times within the sweep; when all attempts
  fail the channel is **stale** (no reading this sweep, reported), the others go on. A stale
  channel is tried again every sweep: on the first successful re-initialisation (ID check +
  configuration) it comes back by itself, its filter restarted.
* A freshly configured sensor has no measurement until one sensor period (integration time x
  duty) has passed (PS_Data still holds 0 or a value from before): the channel is *warming up*
  and not read until then, which is neither a reading nor a failure.
* A sensor that reads 0 counts is checked for a power-on reset (PS_SD set again): then it is
  re-configured at once and warms up again.
* A mux that does not answer (or reads back a wrong mask) is re-initialised (deselect all,
  verified) and the selection retried, once per sweep; if that fails too, every channel not yet
  read this sweep fails.
* A reading outside the calibrated course (beyond ``range_tolerance_m``), or saturated (PS_Data
  at 4095 / 65535: the target is closer than the sensor resolves), is flagged, never clipped; a
  reading where the calibration is undefined (counts at or below its ambient term)
  has NaN displacement and is not filtered.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

from gastro_description.rig import Channel, Rig
from gastro_sensors.drivers import (
    I2CBus,
    MuxError,
    SensorBusError,
    SensorError,
    Tca9548a,
    Vcnl4040,
    ps_sample_period_s,
)
from gastro_sensors.filters import LowPassFilter

__all__ = [
    'ChannelHealth',
    'NoDeviceError',
    'Reading',
    'SensorSweep',
    'SweepOptions',
    'SweepOptionsError',
    'SweepResult',
    'SweepStatistics',
]


class SweepOptionsError(ValueError):
    """Sweep options that cannot work; ``field`` names the option, ``problem`` says why."""

    def __init__(self, field: str, problem: str) -> None:
        super().__init__(f'{field} {problem}')
        self.field = field
        self.problem = problem


class NoDeviceError(SensorBusError):
    """At start, the mux or one or more sensors do not answer."""


@dataclass(frozen=True)
class SweepOptions:
    """How the sweep runs. ``filter_cutoff_hz = 0`` disables the low-pass filter."""

    rate_hz: float = 100.0
    retries: int = 2
    filter_cutoff_hz: float = 10.0
    filter_order: int = 2
    range_tolerance_m: float = 0.0005
    verify_select: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rate_hz) and self.rate_hz > 0.0):
            raise SweepOptionsError('rate_hz', f'must be > 0, got {self.rate_hz}')
        if isinstance(self.retries, bool) or not isinstance(self.retries, int) \
                or not 0 <= self.retries <= 10:
            raise SweepOptionsError('retries', f'must be an integer 0..10, got {self.retries!r}')
        if not math.isfinite(self.filter_cutoff_hz) or self.filter_cutoff_hz < 0.0:
            raise SweepOptionsError('filter_cutoff_hz',
                                    f'must be >= 0 (0 = off), got {self.filter_cutoff_hz}')
        if self.filter_cutoff_hz >= 0.5 * self.rate_hz:
            raise SweepOptionsError(
                'filter_cutoff_hz', f'must be below half of rate_hz ({0.5 * self.rate_hz:g} Hz), '
                f'got {self.filter_cutoff_hz}')
        if isinstance(self.filter_order, bool) or not isinstance(self.filter_order, int) \
                or not 1 <= self.filter_order <= 8:
            raise SweepOptionsError('filter_order',
                                    f'must be an integer 1..8, got {self.filter_order!r}')
        if not math.isfinite(self.range_tolerance_m) or self.range_tolerance_m < 0.0:
            raise SweepOptionsError('range_tolerance_m',
                                    f'must be >= 0, got {self.range_tolerance_m}')


@dataclass(frozen=True)
class Reading:
    """One channel's measurement in one sweep."""

    channel: str
    stamp_s: float
    counts: int
    displacement_m: float   # calibrated, unfiltered; NaN where the calibration is undefined
    filtered_m: float       # what is published; NaN when displacement_m is NaN
    in_range: bool          # inside the course (+ tolerance) and not saturated
    saturated: bool = False  # PS_Data at full scale: closer than the sensor can resolve

    @property
    def valid(self) -> bool:
        return math.isfinite(self.filtered_m)


@dataclass(frozen=True)
class SweepResult:
    """What one sweep produced."""

    started_s: float
    finished_s: float
    readings: tuple[Reading, ...]
    failed: tuple[str, ...]
    mux_ok: bool
    warming_up: tuple[str, ...] = ()

    @property
    def duration_s(self) -> float:
        return self.finished_s - self.started_s


@dataclass(frozen=True)
class ChannelHealth:
    """Counters and state of one channel, for diagnostics."""

    channel: str
    port: int
    stale: bool
    reads: int
    errors: int
    retries: int
    recoveries: int
    resets_detected: int
    out_of_range: int
    invalid: int
    last_counts: int | None
    last_displacement_m: float
    last_error: str
    saturated: int = 0
    last_saturated: bool = False


@dataclass(frozen=True)
class SweepStatistics:
    """Sweep timing on the injected clock, over the sweeps since the start."""

    sweeps: int
    last_s: float
    mean_s: float
    max_s: float
    mux_reinitialisations: int
    mux_failures: int
    mux_ok: bool
    last_mux_error: str


@dataclass
class _ChannelState:
    """Mutable per-channel bookkeeping of the sweep (health is replaced, never mutated)."""

    channel: Channel
    sensor: Vcnl4040
    filter: LowPassFilter | None
    health: ChannelHealth
    needs_init: bool = True
    ready_at_s: float = -math.inf
    warming_up: bool = False


class SensorSweep:
    """Reads the rig's sensors through one TCA9548A on ``bus``."""

    def __init__(self, bus: I2CBus, rig: Rig, *, clock: Callable[[], float],
                 options: SweepOptions = SweepOptions()) -> None:
        self._bus = bus
        self._rig = rig
        self._clock = clock
        self._options = options
        self._mux = Tca9548a(bus, address=rig.hardware.mux_address,
                             verify=options.verify_select)
        self._course = rig.course
        self._states: list[_ChannelState] = []
        for channel in rig.channels:
            sensor = Vcnl4040(bus, rig.hardware.vcnl4040, address=rig.hardware.sensor_address)
            health = ChannelHealth(
                channel=channel.name, port=channel.mux_port, stale=True, reads=0, errors=0,
                retries=0, recoveries=0, resets_detected=0, out_of_range=0, invalid=0,
                last_counts=None, last_displacement_m=math.nan, last_error='not initialised')
            self._states.append(_ChannelState(channel, sensor, self._make_filter(options),
                                              health))
        self._sweeps = 0
        self._last_s = 0.0
        self._total_s = 0.0
        self._max_s = 0.0
        self._mux_reinitialisations = 0
        self._mux_failures = 0
        self._mux_ok = True
        self._last_mux_error = ''

    # --- configuration ----------------------------------------------------------------------
    @property
    def options(self) -> SweepOptions:
        return self._options

    @property
    def sensor_period_s(self) -> float:
        """The sensor's own sample period (integration time x duty)."""
        return ps_sample_period_s(self._rig.hardware.vcnl4040)

    def _make_filter(self, options: SweepOptions) -> LowPassFilter | None:
        if options.filter_cutoff_hz == 0.0:
            return None
        return LowPassFilter(cutoff_hz=options.filter_cutoff_hz, sample_rate_hz=options.rate_hz,
                             order=options.filter_order)

    def set_options(self, options: SweepOptions) -> None:
        """Apply new options; a filter change (or rate change) restarts the filters."""
        old = self._options
        self._options = options
        self._mux.verify = options.verify_select
        if (old.rate_hz, old.filter_cutoff_hz, old.filter_order) != (
                options.rate_hz, options.filter_cutoff_hz, options.filter_order):
            for state in self._states:
                state.filter = self._make_filter(options)

    # --- start ------------------------------------------------------------------------------
    def initialise(self, *, require_all: bool) -> tuple[str, ...]:
        """Reset the mux, check and configure every sensor.

        Returns the channels that failed (they stay stale and are retried every sweep). With
        ``require_all`` any failure raises :class:`NoDeviceError` instead, naming what is
        missing.
        """
        try:
            self._mux.reinitialise()
        except MuxError as exc:
            self._note_mux_failure(str(exc))
            if require_all:
                raise NoDeviceError(f'no multiplexer: {exc}') from None
            for state in self._states:
                self._fail(state, f'mux: {exc}', stale=True)
            return tuple(state.channel.name for state in self._states)
        failed = []
        problems = []
        for state in self._states:
            try:
                self._mux.select(state.channel.mux_port)
                state.sensor.initialise()
                state.needs_init = False
                state.ready_at_s = self._clock() + self.sensor_period_s
                state.health = replace(state.health, stale=False, last_error='')
            except SensorBusError as exc:
                failed.append(state.channel.name)
                problems.append(f'{state.channel.name} (mux port {state.channel.mux_port}): '
                                f'{exc}')
                self._fail(state, str(exc), stale=True)
        self._deselect_quietly()
        if failed and require_all:
            raise NoDeviceError('no sensor answers on ' + '; '.join(problems))
        return tuple(failed)

    # --- running ----------------------------------------------------------------------------
    def sweep(self) -> SweepResult:
        """Read every channel once."""
        started_s = self._clock()
        readings: list[Reading] = []
        failed: list[str] = []
        warming_up: list[str] = []
        mux_retry_left = True
        mux_ok = True
        for state in self._states:
            if not mux_ok:
                self._fail(state, f'mux: {self._last_mux_error}', stale=True)
                failed.append(state.channel.name)
                continue
            try:
                reading = self._read_channel(state)
            except MuxError as exc:
                recovered = False
                reading = None
                if mux_retry_left:
                    mux_retry_left = False
                    recovered, reading = self._recover_mux_then_read(state, exc)
                else:
                    self._note_mux_failure(str(exc))
                if not recovered:
                    mux_ok = False
                    self._fail(state, f'mux: {self._last_mux_error}', stale=True)
                    failed.append(state.channel.name)
                    continue
            if reading is not None:
                readings.append(reading)
            elif state.warming_up:
                warming_up.append(state.channel.name)
            else:
                failed.append(state.channel.name)
        self._mux_ok = mux_ok
        if mux_ok:
            self._deselect_quietly()
        finished_s = self._clock()
        duration_s = max(0.0, finished_s - started_s)
        self._sweeps += 1
        self._last_s = duration_s
        self._total_s += duration_s
        self._max_s = max(self._max_s, duration_s)
        return SweepResult(started_s, finished_s, tuple(readings), tuple(failed), mux_ok,
                           tuple(warming_up))

    def _recover_mux_then_read(self, state: _ChannelState,
                               error: MuxError) -> tuple[bool, Reading | None]:
        """(mux recovered, the channel's reading or None when the sensor itself failed)."""
        self._mux_reinitialisations += 1
        try:
            self._mux.reinitialise()
            return True, self._read_channel(state)
        except MuxError as exc:
            self._note_mux_failure(f'{exc} (after re-initialisation; first: {error})')
            return False, None

    def _read_channel(self, state: _ChannelState) -> Reading | None:
        """One channel: select, (re)initialise if needed, read with retries. MuxError escapes.

        None: no reading this sweep, either failed or (``state.warming_up``) not measuring yet.
        """
        attempts = 1 + self._options.retries
        last_error = ''
        was_stale = state.health.stale
        state.warming_up = False
        for attempt in range(attempts):
            self._mux.select(state.channel.mux_port)
            try:
                if state.needs_init:
                    state.sensor.initialise()
                    state.needs_init = False
                    state.ready_at_s = self._clock() + self.sensor_period_s
                if self._clock() < state.ready_at_s:
                    state.warming_up = True
                    return None
                counts = state.sensor.read_counts()
                stamp_s = self._clock()
                if counts == 0 and not state.sensor.is_measuring():
                    # A brown-out puts the sensor back to its power-up state (PS_SD = 1): it
                    # then reads a frozen 0. Re-configure; data after one sensor period.
                    state.health = replace(state.health,
                                           resets_detected=state.health.resets_detected + 1)
                    state.sensor.configure()
                    state.ready_at_s = self._clock() + self.sensor_period_s
                    state.warming_up = True
                    return None
            except SensorError as exc:
                last_error = str(exc)
                if attempt + 1 < attempts:
                    state.health = replace(state.health, retries=state.health.retries + 1)
                continue
            if was_stale:
                state.health = replace(state.health, recoveries=state.health.recoveries + 1)
                if state.filter is not None:
                    state.filter.reset()
            return self._convert(state, counts, stamp_s)
        state.needs_init = True
        self._fail(state, last_error, stale=True)
        return None

    def _convert(self, state: _ChannelState, counts: int, stamp_s: float) -> Reading:
        displacement_m = state.channel.calibration.counts_to_displacement_m(float(counts))
        tolerance = self._options.range_tolerance_m
        finite = math.isfinite(displacement_m)
        saturated = counts >= state.sensor.counts_mask
        in_range = finite and not saturated and (
            self._course.min_m - tolerance <= displacement_m <= self._course.max_m + tolerance)
        if not finite:
            filtered_m = math.nan
        elif state.filter is not None:
            filtered_m = state.filter.update(displacement_m)
        else:
            filtered_m = displacement_m
        health = state.health
        state.health = replace(
            health, stale=False, reads=health.reads + 1, last_error='', last_counts=counts,
            last_displacement_m=displacement_m,
            out_of_range=health.out_of_range + (0 if in_range or not finite else 1),
            invalid=health.invalid + (0 if finite else 1),
            saturated=health.saturated + (1 if saturated else 0), last_saturated=saturated)
        return Reading(state.channel.name, stamp_s, counts, displacement_m, filtered_m, in_range,
                       saturated)

    def _fail(self, state: _ChannelState, message: str, *, stale: bool) -> None:
        health = state.health
        state.health = replace(health, stale=stale or health.stale, errors=health.errors + 1,
                               last_error=message)

    def _note_mux_failure(self, message: str) -> None:
        self._mux_failures += 1
        self._mux_ok = False
        self._last_mux_error = message

    def _deselect_quietly(self) -> None:
        try:
            self._mux.deselect()
        except MuxError as exc:
            # The next sweep's select overwrites the mask anyway; remember it for diagnostics.
            self._note_mux_failure(str(exc))

    # --- reporting --------------------------------------------------------------------------
    def health(self) -> tuple[ChannelHealth, ...]:
        return tuple(state.health for state in self._states)

    def statistics(self) -> SweepStatistics:
        mean_s = self._total_s / self._sweeps if self._sweeps else 0.0
        return SweepStatistics(self._sweeps, self._last_s, mean_s, self._max_s,
                               self._mux_reinitialisations, self._mux_failures, self._mux_ok,
                               self._last_mux_error)

    def close(self) -> None:
        """Shut the sensors down (IRED off) and deselect the mux; errors are ignored."""
        for state in self._states:
            if state.needs_init:
                continue
            try:
                self._mux.select(state.channel.mux_port)
                state.sensor.shutdown()
            except SensorBusError:
                pass
        self._deselect_quietly()
