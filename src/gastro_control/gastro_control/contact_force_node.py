"""The ``contact_force`` node: each channel's contact force, estimated without a force sensor.

Thin shell over :class:`gastro_control.contact_force.ContactForceEstimator`. Subscribes (relative,
the graph runs in ``/gastro``) ``<ch>/displacement`` (sensor_msgs/Range), ``<ch>/pressure_cmd``
and ``<ch>/vacuum_cmd`` (sensor_msgs/FluidPressure); publishes (geometry_msgs/WrenchStamped:
``wrench.force.x`` = the force the contents push the ring back with, outward, N; header.stamp =
the measurement's stamp, frame_id = the channel):

* ``<ch>/contact_force/estimated`` for every channel;
* ``<ch>/contact_force``, the channel's one contact force that consumers (admittance, console,
  analysis) read, only for a channel the rig file gives no ``force_sensor``: where it gives one,
  the sensors node publishes the measured force there, and this node refuses to be a second
  publisher of it (one topic, one source; docs/contact.md). Should another node publish a
  ``<ch>/contact_force`` this node publishes too, /diagnostics says so (ERROR);

and ``/diagnostics`` (per channel: the estimate, its standard deviation, whether it reads as
contact; which channels run on Table 3 because the rig file has not identified them; which are
measured elsewhere).

It ticks at ``rate_hz`` on the node clock (sim time aware) with the latest measurement and
command of each channel; a channel whose measurement is older than the rig's
``limits.measurement_max_age_s`` restarts when it comes back. The sensors node's low-pass is a
parameter here (the estimate aligns its pneumatic side to it); the start-up line and
/diagnostics say which one is assumed.
"""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Range

from gastro_control.channel_model import SensorFilter
from gastro_control.contact_calibration import load_calibration
from gastro_control.contact_force import CONTACT_Z, ContactForceEstimator, contact_force_models
from gastro_description.diagnostics import Condition, Level, Status
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.parameters import ParameterSpec, declare_parameters
from gastro_ros.qos import COMMAND_QOS, SENSOR_QOS
from gastro_ros.spin import declare_rig, spin_node
from gastro_ros.stamps import ns_to_sec_nanosec, stamp_to_ns
from gastro_ros.topics import (
    contact_force_estimated_topic,
    contact_force_topic,
    displacement_topic,
    pressure_cmd_topic,
    vacuum_cmd_topic,
)

__all__ = ['PARAMETERS', 'ContactForceNode', 'main']

PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('rate_hz', 100.0, 'estimate rate on the node clock (Hz)', '1 .. 1000',
                  low=1.0, high=1000.0, read_only=True),
    ParameterSpec('bandwidth_hz', 2.0, "the estimate's low-pass (Hz): higher follows faster "
                  'and is noisier', '0.05 .. 20', low=0.05, high=20.0, read_only=True),
    ParameterSpec('sensor_filter_cutoff_hz', 10.0, "the sensors node's low-pass cutoff (Hz; "
                  '0 = unfiltered readings): set it to what the sensors node runs', '0 .. 100',
                  low=0.0, high=100.0, read_only=True),
    ParameterSpec('sensor_filter_order', 2, "the sensors node's low-pass order", '1 .. 8',
                  low=1, high=8, read_only=True),
    ParameterSpec('default_noise_sd_m', 1.0e-4, "displacement noise (m) assumed for a channel "
                  'whose rig file section gives no measured noise_sd_m', '1e-7 .. 1e-3',
                  low=1e-7, high=1e-3, read_only=True),
    ParameterSpec('calibration_file', '', "the estimate's free-motion calibration "
                  '(gastro_control.contact_calibration; empty: none, the estimate is wide)',
                  'a path', read_only=True),
)


class ContactForceNode(Node):
    """Maps parameters, messages and a timer onto the contact-force estimate."""

    def __init__(self, *, node_name: str = 'contact_force') -> None:
        super().__init__(node_name)
        self.rig = declare_rig(self)
        self.channel_names = self.rig.channel_names
        values = declare_parameters(self, PARAMETERS)
        self._period_s = 1.0 / float(values['rate_hz'])
        sensor = SensorFilter(float(values['sensor_filter_cutoff_hz']),
                              int(values['sensor_filter_order']))
        calibration = (load_calibration(values['calibration_file'], self.rig)
                       if values['calibration_file'] else None)
        if calibration is not None and calibration.bandwidth_hz != float(values['bandwidth_hz']):
            raise ValueError(f"{values['calibration_file']}: fitted at bandwidth_hz "
                             f'{calibration.bandwidth_hz:g}, the node runs at '
                             f"{values['bandwidth_hz']:g} Hz: calibrate again at that bandwidth")
        models = contact_force_models(self.rig,
                                      default_noise_sd_m=float(values['default_noise_sd_m']),
                                      calibration=calibration)
        self.estimator = ContactForceEstimator(models, nominal_dt_s=self._period_s,
                                               sensor=sensor,
                                               bandwidth_hz=float(values['bandwidth_hz']))
        count = len(self.channel_names)
        self._max_age_ns = int(self.rig.limits.measurement_max_age_s * 1e9)
        self._stamp_ns = np.zeros(count, dtype=np.int64)
        self._seen = np.zeros(count, dtype=bool)
        self._displacement = np.full(count, np.nan)
        self._pressure = np.zeros(count)
        self._vacuum = np.zeros(count)
        self._last_tick_ns: int | None = None
        self.diagnostics = DiagnosticsReporter(self)
        #: channels whose <ch>/contact_force the sensors node publishes from a force sensor
        self.measured_channels = tuple(channel.name for channel in self.rig.channels
                                       if channel.force_sensor is not None)
        self._estimated_publishers = [
            self.create_publisher(WrenchStamped, contact_force_estimated_topic(name), SENSOR_QOS)
            for name in self.channel_names]
        # the channel's contact force only where nothing measures it: never a second source
        self._publishers = [
            None if name in self.measured_channels
            else self.create_publisher(WrenchStamped, contact_force_topic(name), SENSOR_QOS)
            for name in self.channel_names]
        self._duplicates: tuple[str, ...] = ()
        self._last_graph_check_ns: int | None = None
        for index, name in enumerate(self.channel_names):
            self.create_subscription(Range, displacement_topic(name),
                                     lambda msg, i=index: self._on_displacement(i, msg),
                                     SENSOR_QOS)
            self.create_subscription(FluidPressure, pressure_cmd_topic(name),
                                     lambda msg, i=index: self._on_command(self._pressure, i, msg),
                                     COMMAND_QOS)
            self.create_subscription(FluidPressure, vacuum_cmd_topic(name),
                                     lambda msg, i=index: self._on_command(self._vacuum, i, msg),
                                     COMMAND_QOS)
        self.create_timer(self._period_s, self._on_timer)
        nominal = [name for name, model in zip(self.channel_names, models)
                   if not model.identified]
        self._nominal = nominal
        assumed = (f'sensor low-pass assumed {sensor.cutoff_hz:g} Hz order {sensor.order}'
                   if sensor.cutoff_hz > 0 else 'sensor readings assumed unfiltered')
        self.get_logger().info(f'contact force for {count} channels at {values["rate_hz"]:g} Hz; '
                               f'{assumed}')
        if self.measured_channels:
            self.get_logger().info(
                f'{", ".join(self.measured_channels)}: measured by a force sensor (rig file '
                f'{self.rig.source}): its contact_force comes from the sensors node; the '
                'estimate goes to <ch>/contact_force/estimated only')
        if nominal:
            self.get_logger().warning(
                f'{", ".join(nominal)}: no identified model in the rig file, so the estimate '
                "uses Table 3 with the envelope's +-30 % and is wide: identify the rig "
                '(docs/identification.md) to narrow it')
        self.diagnostics.set(Status.CONTACT_FORCE, Level.WARN if nominal else Level.OK,
                             'waiting for measurements', [
                                 ('sensor_filter', assumed),
                                 ('table3_channels', ', '.join(nominal) or 'none'),
                                 ('measured_channels',
                                  ', '.join(self.measured_channels) or 'none'),
                                 ('contact_z', CONTACT_Z)], condition=Condition.WAITING)

    def _on_displacement(self, index: int, msg: Range) -> None:
        self._stamp_ns[index] = stamp_to_ns(msg.header.stamp)
        self._seen[index] = True
        self._displacement[index] = float(msg.range)

    def _on_command(self, target: np.ndarray, index: int, msg: FluidPressure) -> None:
        target[index] = float(msg.fluid_pressure)

    def _on_timer(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        if self._last_tick_ns is not None and now_ns <= self._last_tick_ns:
            return                    # sim time paused or went back: nothing new to integrate
        dt_s = 0.0 if self._last_tick_ns is None else (now_ns - self._last_tick_ns) * 1e-9
        self._last_tick_ns = now_ns
        live = self._seen & (now_ns - self._stamp_ns <= self._max_age_ns)
        measured = np.where(live, self._displacement, np.nan)
        # the line in use: at most one of the two commands is non-zero (topic contract)
        command = np.where(self._pressure > 0.0, self._pressure, self._vacuum)
        estimate = self.estimator.update(now_ns * 1e-9, dt_s, command, measured)
        for index, name in enumerate(self.channel_names):
            if not live[index]:
                continue
            msg = WrenchStamped()
            msg.header.stamp.sec, msg.header.stamp.nanosec = ns_to_sec_nanosec(
                int(self._stamp_ns[index]))
            msg.header.frame_id = name
            msg.wrench.force.x = float(estimate.force_n[index])
            self._estimated_publishers[index].publish(msg)
            if self._publishers[index] is not None:
                self._publishers[index].publish(msg)
        self._check_duplicates(now_ns)
        wide = (f'estimating ({", ".join(self._nominal)} on Table 3: wide until identified)'
                if self._nominal else 'estimating')
        level = Level.WARN if self._nominal else Level.OK
        if self._duplicates:
            level = Level.ERROR
            wide = (f'{", ".join(self._duplicates)}: another node publishes the contact force '
                    'this node estimates (two sources for one channel): give the channel its '
                    'force_sensor in the rig file, or stop the other publisher')
        self.diagnostics.set(
            Status.CONTACT_FORCE, level, wide, [
                (name, f'{force:.3f} +- {sd:.3f} N{" contact" if contact else ""}'
                 if np.isfinite(force) else 'stale')
                for name, force, sd, contact in zip(self.channel_names, estimate.force_n,
                                                    estimate.sd_n, estimate.in_contact)]
            + [('measured_channels', ', '.join(self.measured_channels) or 'none'),
               ('table3_channels', ', '.join(self._nominal) or 'none')],
            condition=Condition.OK)


    def _check_duplicates(self, now_ns: int) -> None:
        """Once a second (node clock): channels whose <ch>/contact_force has a publisher
        besides this node's (the graph, not the rig file, says so)."""
        if self._last_graph_check_ns is not None and now_ns - self._last_graph_check_ns < 1e9:
            return
        self._last_graph_check_ns = now_ns
        duplicates = tuple(name for name, publisher in zip(self.channel_names, self._publishers)
                           if publisher is not None
                           and self.count_publishers(contact_force_topic(name)) > 1)
        if duplicates and duplicates != self._duplicates:
            self.get_logger().error(
                f'{", ".join(duplicates)}: another node publishes <ch>/contact_force beside '
                'this estimate; give the channel its force_sensor in the rig file (the '
                'estimate then stays on <ch>/contact_force/estimated) or stop the other one')
        self._duplicates = duplicates


def main(args: list[str] | None = None) -> int:
    return spin_node(ContactForceNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
