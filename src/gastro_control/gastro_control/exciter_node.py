"""The ``exciter`` node: measurements in, identification commands out (no controller).

Thin shell over :class:`gastro_control.excitation.Exciter`. Topics as the ``controller`` node's
(relative, the graph runs in ``/gastro``): subscribes ``<ch>/displacement`` (sensor_msgs/Range,
sensor QoS); publishes ``<ch>/pressure_cmd`` and ``<ch>/vacuum_cmd`` (sensor_msgs/FluidPressure,
Pa; header.stamp = the stamp of the measurement the command answers) and ``/diagnostics``.

Parameters: :data:`PARAMETERS`: ``trigger`` (``measurements``: tick on each new set of
measurements, for the lockstep simulator; ``timer``: tick at ``rate_hz`` on the node clock with
the latest ones, for the rig), ``rate_hz``, ``measurement_max_age_s``, and every field of
:class:`gastro_control.excitation.ExcitationPlan` under its own name, declared from the field.
The plan starts at the first tick; after its end every channel commands 0 Pa and /diagnostics
says the run is done.
A channel whose measurement is missing, NaN or stale commands 0 Pa.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Range

from gastro_control.excitation import EXCITATION_MODES, ExcitationError, ExcitationPlan, Exciter
from gastro_description.diagnostics import Condition, Level, Status
from gastro_ros.bursts import BurstSubscriptions
from gastro_ros.cdr import CdrError, decode_range_ns, encode_fluid_pressure
from gastro_ros.diagnostics import DiagnosticsReporter
from gastro_ros.parameters import ParameterSpec, ParameterValueError, declare_parameters
from gastro_ros.qos import COMMAND_QOS, SENSOR_QOS, publisher_events
from gastro_ros.spin import declare_rig, spin_node
from gastro_ros.topics import displacement_topic, pressure_cmd_topic, vacuum_cmd_topic

__all__ = ['PARAMETERS', 'ExciterNode', 'main']

TRIGGERS = ('measurements', 'timer')
_PLAN = ExcitationPlan()
#: every parameter of the node, declared once (README table generated from it)
PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec('trigger', 'measurements', 'measurements (lockstep: tick on each new set) or '
                  'timer (tick at rate_hz)', choices=TRIGGERS, read_only=True),
    ParameterSpec('rate_hz', 200.0, 'tick rate in timer mode (Hz)', '0.1 .. 5000', low=0.1,
                  high=5000.0, read_only=True),
    ParameterSpec('measurement_max_age_s', 0.0, 'a measurement older than this commands 0 Pa '
                  "on its channel (s); 0 = the rig's limits.measurement_max_age_s", '0 .. 10',
                  low=0.0, high=10.0, read_only=True),
) + tuple(
    ParameterSpec(item.name, getattr(_PLAN, item.name), item.metadata['description'],
                  choices=EXCITATION_MODES if item.name == 'mode' else (), read_only=True)
    for item in fields(ExcitationPlan))


class ExciterNode(Node):
    """Maps parameters, messages and timers onto the excitation core."""

    def __init__(self, *, node_name: str = 'exciter') -> None:
        super().__init__(node_name)
        self.rig = declare_rig(self)
        self.channel_names = self.rig.channel_names
        values = declare_parameters(self, PARAMETERS)
        try:
            self.exciter = Exciter(self.rig, ExcitationPlan(
                **{item.name: values[item.name] for item in fields(ExcitationPlan)}))
        except ExcitationError as exc:
            raise ParameterValueError(exc.option, exc.problem,
                                      node_fqn=self.get_fully_qualified_name()) from None
        self._trigger = str(values['trigger'])
        rate_hz = float(values['rate_hz'])
        # 0: the rig's limit (the value lives in rig.yaml only)
        self._max_age_s = (float(values['measurement_max_age_s'])
                           or self.rig.limits.measurement_max_age_s)
        count = len(self.channel_names)
        self._stamp_ns: list[int | None] = [None] * count
        self._values = np.full(count, np.nan)
        self._last_tick_ns: int | None = None
        self._done_reported = False
        self.diagnostics = DiagnosticsReporter(self)
        self._pressure_pubs = [
            self.create_publisher(FluidPressure, pressure_cmd_topic(name), COMMAND_QOS,
                                  event_callbacks=publisher_events(index))
            for index, name in enumerate(self.channel_names)]
        self._vacuum_pubs = [
            self.create_publisher(FluidPressure, vacuum_cmd_topic(name), COMMAND_QOS,
                                  event_callbacks=publisher_events(index))
            for index, name in enumerate(self.channel_names)]
        self._measurements = BurstSubscriptions(
            self, awaiting=lambda: self._trigger == 'measurements', linger_s=0.02)
        for index, name in enumerate(self.channel_names):
            self._measurements.create(
                Range, displacement_topic(name),
                lambda data, index=index: self._on_displacement(index, data), SENSOR_QOS,
                channel_index=index, raw=True)
        if self._trigger == 'timer':
            self.create_timer(1.0 / float(rate_hz), self._on_timer)
        plan = self.exciter.plan
        self.diagnostics.set(Status.EXCITER, Level.OK, 'waiting for measurements', [
            ('trigger', self._trigger), ('mode', plan.mode),
            ('duration_s', plan.duration_s(count))], condition=Condition.WAITING)

    def _on_displacement(self, index: int, data: bytes) -> None:
        try:
            stamp_ns, value = decode_range_ns(data)
        except CdrError as exc:
            self.get_logger().warning(
                f'{self.channel_names[index]}: malformed displacement ignored ({exc})',
                throttle_duration_sec=1.0)
            return
        self._stamp_ns[index] = stamp_ns
        self._values[index] = value
        if self._trigger == 'measurements':
            self._try_lockstep_tick(stamp_ns)

    def _try_lockstep_tick(self, stamp_ns: int) -> None:
        if self._last_tick_ns is not None and stamp_ns <= self._last_tick_ns:
            return
        max_age_ns = self._max_age_s * 1e9
        live = []
        for seen in self._stamp_ns:
            if seen == stamp_ns:
                live.append(True)
            elif seen is not None and stamp_ns - seen > max_age_ns:
                live.append(False)     # dead channel: do not stall the others
            else:
                return                 # still awaited
        self._tick(stamp_ns, np.array(live))

    def _on_timer(self) -> None:
        now_ns = self.get_clock().now().nanoseconds
        live = np.array([seen is not None and now_ns - seen <= self._max_age_s * 1e9
                         for seen in self._stamp_ns])
        self._tick(now_ns, live)

    def _tick(self, tick_ns: int, live: np.ndarray) -> None:
        self._last_tick_ns = tick_ns
        t_s = tick_ns * 1e-9
        measured = np.where(live, self._values, np.nan)
        commands = self.exciter.update(t_s, 0.0, measured)
        for index, name in enumerate(self.channel_names):
            stamp_ns = self._stamp_ns[index] if live[index] else tick_ns
            self._pressure_pubs[index].publish(encode_fluid_pressure(
                stamp_ns, name, float(commands.pressure_cmd_pa[index])))
            self._vacuum_pubs[index].publish(encode_fluid_pressure(
                stamp_ns, name, float(commands.vacuum_cmd_pa[index])))
        if self.exciter.finished(t_s) and not self._done_reported:
            self._done_reported = True
            self.diagnostics.set(Status.EXCITER, Level.OK,
                                 'plan played to its end: 0 Pa everywhere')
        events = self.exciter.interlock_events
        if events.any():
            self.diagnostics.set(
                Status.EXCITER_INTERLOCK_MARGIN, Level.WARN,
                'pressure cut near the interlock (events per channel)',
                [(n, e) for n, e in zip(self.channel_names, events) if e],
                condition=Condition.INTERLOCK)


def main(args: list[str] | None = None) -> int:
    return spin_node(ExciterNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
