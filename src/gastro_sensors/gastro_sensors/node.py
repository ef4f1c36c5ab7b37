"""The ``sensors`` node: sweeps the VCNL4040s on a timer and publishes displacement + raw counts.

Thin shell over :class:`gastro_sensors.sweep.SensorSweep`: parameters, messages, timers and
/diagnostics only. Topics (relative, the graph runs in ``/gastro``):

* ``<ch>/displacement`` sensor_msgs/Range (m, sensor-data QoS), stamped when PS_Data was read,
  radiation_type INFRARED, min/max range = the rig's bellows course. The value is the filtered
  calibrated displacement; a reading outside the course is published as it is (consumers see it
  is outside [min_range, max_range]) and flagged on /diagnostics, never clipped.
* ``<ch>/contact_force`` geometry_msgs/WrenchStamped, for a channel with a ``force_sensor`` in
  the rig file (an ADS1115 input): ``wrench.force.x`` the measured contact force (N, outward),
  stamped at the end of its conversion, frame ``<ch>_force``. An ADC error is logged and on
  /diagnostics; that chip is retried at the next sweep.
* ``<ch>/raw_counts`` std_msgs/UInt16: the PS_Data register exactly as read (12 or 16 bits),
  published right after the displacement of the same reading. A bare UInt16 because it is what
  the chip gives (lossless, no unit to invent) and the calibration holds each displacement for
  seconds, so the bag's receive time locates it; the stamped stream is ``displacement``.

``bus:=fake:<options>`` runs this same code against the register-level fakes of the whole rig,
provided by the test package gastro_testing through the ``gastro_sensors.buses`` entry point
(see :mod:`gastro_description.bus_providers`); never the default.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import (
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import Range
from std_msgs.msg import UInt16

from gastro_description.bus_providers import (
    BusProviderError,
    open_provided_bus,
    split_provider_spec,
)
from gastro_description.diagnostics import Condition, Level, Status, sensors_channel
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.parameters import ParameterSpec, ParameterValueError, declare_parameters
from gastro_ros.qos import SENSOR_QOS
from gastro_ros.spin import NodeStartupError, declare_rig, spin_node
from gastro_ros.stamps import ns_to_s, seconds_to_stamp
from gastro_ros.topics import contact_force_topic, displacement_topic, raw_counts_topic
from gastro_sensors.ads1115 import AdcError
from gastro_sensors.drivers import BusOpenError, I2CBus, open_bus, parse_bus_spec
from gastro_sensors.force import ForceChannels, ForceReading
from gastro_sensors.plausibility import PlausibilityCheck
from gastro_sensors.sweep import (
    ChannelHealth,
    NoDeviceError,
    SensorSweep,
    SweepOptions,
    SweepOptionsError,
    SweepResult,
)

__all__ = ['BUS_PROVIDER_GROUP', 'PARAMETERS', 'SensorsNode', 'main']

#: entry-point group of the ``<provider>:<options>`` buses (gastro_testing provides ``fake``)
BUS_PROVIDER_GROUP = 'gastro_sensors.buses'
MISSING_DEVICE_POLICIES = ('error', 'retry')
#: Sweep options that can change while running (bus and policy are read-only).
_SWEEP_PARAMETERS = ('rate_hz', 'retries', 'filter_cutoff_hz', 'filter_order',
                     'range_tolerance_m', 'verify_select')


#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('bus', '', "I2C bus: number (1) or device (/dev/i2c-1); '' = the rig's "
                  "hardware.i2c_bus; '<provider>:<options>' = a bus from an installed provider "
                  "(gastro_testing's 'fake:' = register-level fakes of the rig)", read_only=True),
    ParameterSpec('on_missing_device', 'error',
                  "a mux or sensor missing at start: 'error' (exit with one line) or 'retry' "
                  '(start, mark it stale, retry every sweep)', read_only=True),
    ParameterSpec('rate_hz', 100.0, 'sweep rate (all channels read once per sweep), Hz',
                  '0.1 .. 1000', low=0.1, high=1000.0),
    ParameterSpec('retries', 2, 'extra attempts on an I2C error before a channel is marked '
                  'stale', '0 .. 10', low=0, high=10),
    ParameterSpec('filter_cutoff_hz', 10.0, 'Butterworth low-pass cutoff, Hz (0 = off); below '
                  'rate_hz / 2', '0 .. 500', low=0.0, high=500.0),
    ParameterSpec('filter_order', 2, 'Butterworth low-pass order', '1 .. 8', low=1, high=8),
    ParameterSpec('range_tolerance_m', 0.0005, 'a reading beyond the course by more than this '
                  'is flagged, m', '0 .. 0.01', low=0.0, high=0.01),
    ParameterSpec('verify_select', True, 'read the mux control register back after every '
                  'select'),
)


class SensorsNode(Node):
    """Reads the sensors in turn at ``rate_hz`` and publishes every channel."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__('sensors', **kwargs)
        self._rig = declare_rig(self)
        declare_parameters(self, PARAMETERS)
        self._bus_spec = self._read_bus_spec()
        policy = self.get_parameter('on_missing_device').value
        if policy not in MISSING_DEVICE_POLICIES:
            raise NodeStartupError(f"parameter on_missing_device must be one of "
                                   f"{', '.join(MISSING_DEVICE_POLICIES)}, got {policy!r}")
        try:
            options = self._options_from({name: self.get_parameter(name).value
                                          for name in _SWEEP_PARAMETERS})
        except SweepOptionsError as exc:
            # names the file and key (or -p) the value came from, as a type error does
            raise ParameterValueError(exc.field, exc.problem,
                                      node_fqn=self.get_fully_qualified_name()) from None

        self._bus = self._open_bus()
        self._sweep = SensorSweep(self._bus, self._rig, clock=self._now_s, options=options)
        try:
            missing = self._sweep.initialise(require_all=policy == 'error')
        except NoDeviceError as exc:
            self._sweep.close()     # the sensors configured before the failure: IRED off
            self._bus.close()
            raise NodeStartupError(f'{self._bus_name}: {exc} '
                                   '(on_missing_device:=retry starts anyway)') from None
        if missing:
            self.get_logger().warning(
                f'starting without {", ".join(missing)}: retried every sweep')
        self._answered_at_start = len(self._rig.channels) - len(missing)
        self._plausibility = PlausibilityCheck(self._rig)
        self._field_of_view_rad = self._rig.hardware.vcnl4040.field_of_view_rad

        self._forces = ForceChannels(self._bus, self._rig)
        self._force_errors = 0
        if self._forces.channel_names:
            try:
                self._forces.check()
            except AdcError as exc:
                self._sweep.close()
                self._bus.close()
                raise NodeStartupError(f'{self._bus_name}: {exc}') from None
        self._force_publishers = {
            name: self.create_publisher(WrenchStamped, contact_force_topic(name), SENSOR_QOS)
            for name in self._forces.channel_names}
        self._displacement_publishers = {}
        self._counts_publishers = {}
        for channel in self._rig.channels:
            self._displacement_publishers[channel.name] = self.create_publisher(
                Range, displacement_topic(channel.name), SENSOR_QOS)
            self._counts_publishers[channel.name] = self.create_publisher(
                UInt16, raw_counts_topic(channel.name), SENSOR_QOS)
        self._diagnostics = DiagnosticsReporter(self)
        self._overruns = 0
        self._reported_levels: dict[str, tuple[object, ...]] = {}
        self._timer = self.create_timer(1.0 / options.rate_hz, self._on_timer)
        self._diagnostics_timer = self.create_timer(1.0, self._refresh_diagnostics)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._refresh_diagnostics()
        self.get_logger().info(
            f'{self._answered_at_start} of {len(self._rig.channels)} sensors answered on '
            f'{self._bus_name} via TCA9548A at '
            f'0x{self._rig.hardware.mux_address:02X}, sweep at {options.rate_hz:g} Hz '
            f'(sensor period {self._sweep.sensor_period_s * 1e3:.2f} ms)')

    # --- parameters -------------------------------------------------------------------------
    def _read_bus_spec(self) -> str:
        spec = str(self.get_parameter('bus').value).strip()
        if not spec:
            return f'/dev/i2c-{self._rig.hardware.i2c_bus}'
        if split_provider_spec(spec) is not None:
            return spec
        try:
            parse_bus_spec(spec)
        except BusOpenError as exc:
            raise NodeStartupError(f'parameter bus: {exc}') from None
        return spec

    @staticmethod
    def _options_from(values: dict[str, object]) -> SweepOptions:
        return SweepOptions(
            rate_hz=float(values['rate_hz']), retries=int(values['retries']),
            filter_cutoff_hz=float(values['filter_cutoff_hz']),
            filter_order=int(values['filter_order']),
            range_tolerance_m=float(values['range_tolerance_m']),
            verify_select=bool(values['verify_select']))

    def _on_set_parameters(self, parameters: Sequence[Parameter]) -> SetParametersResult:
        values = {name: self.get_parameter(name).value for name in _SWEEP_PARAMETERS}
        for parameter in parameters:
            if parameter.name in values:
                values[parameter.name] = parameter.value
        try:
            options = self._options_from(values)
        except SweepOptionsError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        old_rate = self._sweep.options.rate_hz
        self._sweep.set_options(options)
        if options.rate_hz != old_rate:
            self._timer.cancel()
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(1.0 / options.rate_hz, self._on_timer)
        return SetParametersResult(successful=True)

    # --- bus --------------------------------------------------------------------------------
    def _open_bus(self) -> I2CBus:
        self._bus_name = self._bus_spec
        if split_provider_spec(self._bus_spec) is not None:
            try:
                return open_provided_bus(BUS_PROVIDER_GROUP, self._bus_spec, rig=self._rig,
                                         clock=self._now_s)
            except BusProviderError as exc:
                raise NodeStartupError(f'parameter bus: {exc}') from None
        try:
            return open_bus(self._bus_spec)
        except BusOpenError as exc:
            raise NodeStartupError(str(exc)) from None

    # --- running ----------------------------------------------------------------------------
    def _now_s(self) -> float:
        return ns_to_s(self.get_clock().now().nanoseconds)

    def _on_timer(self) -> None:
        result = self._sweep.sweep()
        if result.duration_s > 1.0 / self._sweep.options.rate_hz:
            self._overruns += 1
        try:
            self._publish(result)
            if self._force_publishers:
                self._publish_forces(self._forces.poll(self._now_s()))
            self._report_changes()
        except Exception:
            # A SIGINT/SIGTERM shuts the context down while this callback may be publishing:
            # that is the end of the run, not an error.
            if self.context.ok():
                raise

    def _publish(self, result: SweepResult) -> None:
        for reading in result.readings:
            self._plausibility.update(reading.channel, reading.stamp_s, int(reading.counts),
                                      reading.displacement_m)
            if reading.valid:
                message = Range(radiation_type=Range.INFRARED,
                                field_of_view=self._field_of_view_rad,
                                min_range=self._rig.course.min_m,
                                max_range=self._rig.course.max_m,
                                range=float(reading.filtered_m))
                message.header.stamp = seconds_to_stamp(reading.stamp_s)
                message.header.frame_id = f'{reading.channel}_proximity'
                self._displacement_publishers[reading.channel].publish(message)
            self._counts_publishers[reading.channel].publish(UInt16(data=int(reading.counts)))

    def _publish_forces(self, readings: list[ForceReading]) -> None:
        for reading in readings:
            if reading.error:
                self._force_errors += 1
                self.get_logger().warning(f'{reading.channel}: force sensor: {reading.error}',
                                          throttle_duration_sec=5.0)
                continue
            message = WrenchStamped()
            message.header.stamp = seconds_to_stamp(reading.stamp_s)
            message.header.frame_id = f'{reading.channel}_force'
            message.wrench.force.x = float(reading.force_n)
            self._force_publishers[reading.channel].publish(message)

    def _channel_status(self, health: ChannelHealth) -> tuple[int, str]:
        if health.stale:
            return Level.STALE, 'stale: not answering, retried every sweep (last_error)'
        if health.reads == 0:
            return Level.STALE, 'not read yet'
        plausibility = self._plausibility.verdict(health.channel)
        if plausibility.problem:
            # the problem's name only: its figures change every sweep (in the log, throttled)
            self.get_logger().warning(f'{health.channel}: {plausibility.problem}: '
                                      f'{plausibility.detail}', throttle_duration_sec=5.0)
            return Level.ERROR, plausibility.problem
        # Messages carry no live numbers (those are in the values): a change of message means a
        # change of state and is published at once, a moving value is not.
        if health.last_saturated:
            return Level.WARN, 'saturated: counts at full scale, closer than the sensor resolves'
        if not math.isfinite(health.last_displacement_m):
            return Level.WARN, 'counts outside the calibration (no displacement)'
        course = self._rig.course
        tolerance = self._sweep.options.range_tolerance_m
        if not course.min_m - tolerance <= health.last_displacement_m <= course.max_m + tolerance:
            return Level.WARN, (f'outside the calibrated course {course.min_m * 1e3:g}..'
                                f'{course.max_m * 1e3:g} mm')
        return Level.OK, 'ok'

    def _report_changes(self) -> None:
        """Publish at once when a channel's level or message changes (stale, back, range)."""
        for health in self._sweep.health():
            status = self._channel_status(health)
            if self._reported_levels.get(health.channel) != status:
                self._reported_levels[health.channel] = status
                self._set_channel_diagnostics(health, status, publish_now=None)
        statistics = self._sweep.statistics()
        mux_status = ('mux', statistics.mux_ok)
        if self._reported_levels.get('mux') != mux_status:
            self._reported_levels['mux'] = mux_status
            self._set_mux_diagnostics(publish_now=None)

    def _set_channel_diagnostics(self, health: ChannelHealth, status: tuple[int, str], *,
                                 publish_now: bool | None = False) -> None:
        level, message = status
        if health.stale:
            condition = Condition.STALE
        elif health.reads == 0:
            condition = Condition.WAITING
        elif level == Level.ERROR:
            condition = Condition.IMPLAUSIBLE      # the plausibility check's problem
        elif level != Level.OK:
            condition = Condition.OUT_OF_RANGE
        else:
            condition = Condition.OK
        self._diagnostics.set(sensors_channel(health.channel), level, message, (
            ('mux_port', health.port), ('counts', health.last_counts),
            ('displacement_mm', f'{health.last_displacement_m * 1e3:.4f}'),
            ('reads', health.reads), ('errors', health.errors), ('retries', health.retries),
            ('recoveries', health.recoveries), ('resets_detected', health.resets_detected),
            ('out_of_range', health.out_of_range), ('invalid', health.invalid),
            ('saturated', health.saturated),
            ('last_error', health.last_error)), condition=condition, publish_now=publish_now)

    def _set_mux_diagnostics(self, *, publish_now: bool | None = False) -> None:
        statistics = self._sweep.statistics()
        level = Level.OK if statistics.mux_ok else Level.ERROR
        message = 'ok' if statistics.mux_ok else 'not answering (last_error)'
        self._diagnostics.set(Status.SENSORS_MUX, level, message, (
            ('address', f'0x{self._rig.hardware.mux_address:02X}'), ('bus', self._bus_name),
            ('reinitialisations', statistics.mux_reinitialisations),
            ('failures', statistics.mux_failures), ('last_error', statistics.last_mux_error)),
            publish_now=publish_now)

    def _refresh_diagnostics(self) -> None:
        statistics = self._sweep.statistics()
        options = self._sweep.options
        period_s = 1.0 / options.rate_hz
        sensor_period_s = self._sweep.sensor_period_s
        level = Level.OK
        message = 'sweeping'
        if statistics.sweeps and statistics.max_s > period_s:
            level = Level.WARN
            message = 'a sweep took longer than the period (max_ms, period_ms)'
        self._diagnostics.set(Status.SENSORS_SWEEP, level, message, (
            ('period_ms', f'{period_s * 1e3:g}'),
            ('sweeps', statistics.sweeps), ('last_ms', f'{statistics.last_s * 1e3:.3f}'),
            ('mean_ms', f'{statistics.mean_s * 1e3:.3f}'),
            ('max_ms', f'{statistics.max_s * 1e3:.3f}'), ('rate_hz', f'{options.rate_hz:g}'),
            ('sensor_period_ms', f'{sensor_period_s * 1e3:.3f}'),
            ('duplicate_samples', 'yes' if period_s < sensor_period_s else 'no'),
            ('overruns', self._overruns), ('bus', self._bus_name),
            ('force_sensors', ', '.join(self._forces.channel_names) or 'none'),
            ('force_errors', self._force_errors)), publish_now=False)
        for health in self._sweep.health():
            status = self._channel_status(health)
            self._reported_levels[health.channel] = status
            self._set_channel_diagnostics(health, status)
        self._reported_levels['mux'] = ('mux', statistics.mux_ok)
        self._set_mux_diagnostics()
        self._diagnostics.publish()

    def shutdown(self) -> None:
        """Turn the sensors' IREDs off and release the bus."""
        self._sweep.close()
        self._bus.close()


def main(args: list[str] | None = None) -> int:
    return spin_node(SensorsNode, args, on_shutdown=lambda node: node.shutdown())


if __name__ == '__main__':
    raise SystemExit(main())
