"""The installed ``contact_force`` executable over DDS: a squeeze read from the contract topics.

The test node plays the graph: displacements and commands per channel. One channel is held at
1 mm above neutral under 40 kPa, which free bellows would turn into ~4.8 mm: the rest is the
contents pushing back, A (1 - a d / D) p - k (d + beta d^3 / (3 D^2)) = 2.48 N with the rig
file's Table 3 numbers (worked out here, not by the node's code). One channel goes silent.

The topic contract (docs/contact.md): the rig file gives one channel a force sensor, so the node
publishes that channel's estimate on ``<ch>/contact_force/estimated`` only and never a second
``<ch>/contact_force``; another channel's ``<ch>/contact_force`` gets a second publisher (the
test node's), which /diagnostics reports as an ERROR.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import FluidPressure, Range

from gastro_description.rig import default_rig_file, load_rig
from gastro_ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, SENSOR_QOS
from gastro_ros.stamps import stamp_to_ns
from gastro_testing.processes import NodeProcess, isolated_ros_env

pytestmark = pytest.mark.ros
RIG = load_rig()
CHANNELS = RIG.channel_names
SQUEEZED, SILENT = CHANNELS[2], CHANNELS[5]
MEASURED, DOUBLED = CHANNELS[0], CHANNELS[1]     # a force sensor; a second publisher


def _rig_file_with_force_sensor(tmp_path: Path) -> Path:
    document = yaml.safe_load(Path(default_rig_file()).read_text())
    document['/**']['ros__parameters']['rig']['channels'][MEASURED]['force_sensor'] = {
        'adc_address': 72, 'positive': 'ain0', 'negative': 'gnd', 'full_scale_v': 4.096,
        'rate_sps': 860, 'newtons_per_volt': 2.0, 'zero_v': 0.5}
    path = tmp_path / 'rig_with_force_sensor.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def _expected_force_n() -> float:
    channel = RIG.channels[2]
    d, span = 0.001, RIG.course.max_m - RIG.course.neutral_m
    pneumatic = channel.effective_area_m2 * (1 - RIG.bellows.area_slope * d / span) * 40000.0
    spring = RIG.rispa.k_t_n_per_m * (d + RIG.bellows.stiffening * d ** 3 / (3 * span ** 2))
    return pneumatic - spring


def test_a_held_squeeze_reads_as_its_force_and_a_silent_channel_stops(tmp_path) -> None:
    rig_file = _rig_file_with_force_sensor(tmp_path)
    env = isolated_ros_env()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('contact_force_test', namespace='/gastro', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    received: dict[str, list[WrenchStamped]] = {ch: [] for ch in CHANNELS}
    estimated: dict[str, list[WrenchStamped]] = {ch: [] for ch in CHANNELS}
    # a second source of DOUBLED's contact force (it never publishes: being there is enough)
    node.create_publisher(WrenchStamped, f'{DOUBLED}/contact_force', SENSOR_QOS)
    diagnostics: list[DiagnosticArray] = []
    displacement = {ch: node.create_publisher(Range, f'{ch}/displacement', SENSOR_QOS)
                    for ch in CHANNELS}
    pressure = {ch: node.create_publisher(FluidPressure, f'{ch}/pressure_cmd', COMMAND_QOS)
                for ch in CHANNELS}
    vacuum = {ch: node.create_publisher(FluidPressure, f'{ch}/vacuum_cmd', COMMAND_QOS)
              for ch in CHANNELS}
    for ch in CHANNELS:
        node.create_subscription(WrenchStamped, f'{ch}/contact_force',
                                 lambda msg, ch=ch: received[ch].append(msg), SENSOR_QOS)
        node.create_subscription(WrenchStamped, f'{ch}/contact_force/estimated',
                                 lambda msg, ch=ch: estimated[ch].append(msg), SENSOR_QOS)
    node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append,
                             DIAGNOSTICS_QOS)
    sent_stamps: set[int] = set()
    silent_after: list[float] = []

    def publish_all(silence: bool) -> None:
        stamp = node.get_clock().now().to_msg()
        sent_stamps.add(stamp_to_ns(stamp))
        for index, ch in enumerate(CHANNELS):
            if silence and ch == SILENT:
                continue
            squeezed = ch == SQUEEZED
            reading = Range(range=RIG.course.neutral_m + (0.001 if squeezed else 0.0))
            reading.header.stamp = stamp
            reading.header.frame_id = ch
            displacement[ch].publish(reading)
            command = FluidPressure(fluid_pressure=40000.0 if squeezed else 0.0)
            command.header.stamp = stamp
            pressure[ch].publish(command)
            vacuum[ch].publish(FluidPressure(fluid_pressure=0.0))

    process = NodeProcess('gastro_control', 'contact_force', '--ros-args', '-r',
                          '__ns:=/gastro', '-p', 'rate_hz:=50.0', '-p', f'rig_file:={rig_file}',
                          env=env)
    try:
        with process:
            deadline = time.monotonic() + 60.0
            started = None
            while time.monotonic() < deadline:
                silence = started is not None and time.monotonic() - started > 6.0
                if silence and not silent_after:
                    silent_after.append(time.monotonic())
                publish_all(silence)
                executor.spin_once(timeout_sec=0.02)
                if started is None and all(estimated[ch] for ch in CHANNELS) and all(
                        received[ch] for ch in CHANNELS if ch != MEASURED):
                    started = time.monotonic()
                if silent_after and time.monotonic() - silent_after[0] > 3.0:
                    break
            assert process.running(), process.output()
            # the node never became a publisher of the measured channel's contact force
            assert node.count_publishers(f'{MEASURED}/contact_force') == 0
            assert node.count_publishers(f'{MEASURED}/contact_force/estimated') == 1
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)
    assert started is not None, 'no contact_force on some channel'
    assert received[MEASURED] == []
    assert estimated[SQUEEZED][-1].wrench.force.x == pytest.approx(_expected_force_n(), abs=0.02)
    squeezed = received[SQUEEZED]
    assert squeezed[-1].header.frame_id == SQUEEZED
    assert stamp_to_ns(squeezed[-1].header.stamp) in sent_stamps   # the measurement's stamp
    assert squeezed[-1].wrench.force.x == pytest.approx(_expected_force_n(), abs=0.02)
    for ch in CHANNELS:
        if ch not in (SQUEEZED, SILENT):
            assert abs(estimated[ch][-1].wrench.force.x) < 0.02, ch
    # the silent channel stopped within the rig's measurement age; the others kept going
    last_silent = stamp_to_ns(received[SILENT][-1].header.stamp) * 1e-9
    last_other = stamp_to_ns(received[DOUBLED][-1].header.stamp) * 1e-9
    assert last_other - last_silent > 1.0
    statuses = [status for array in diagnostics for status in array.status
                if status.name.startswith('contact_force')]
    assert statuses, 'no contact_force status on /diagnostics'
    # a status of the silent period (a loaded machine may age a live sample past the rig's
    # limit at one tick: look at all of them, not only the last)
    seen = [{item.key: item.value for item in status.values} for status in statuses]
    assert any(values.get(SILENT) == 'stale' and 'contact' in values.get(SQUEEZED, '')
               for values in seen), seen[-3:]
    # the second publisher of DOUBLED's contact force is an error; the measured channel is named
    last = statuses[-1]
    assert last.level == DiagnosticStatus.ERROR and DOUBLED in last.message, last.message
    assert seen[-1]['measured_channels'] == MEASURED
    assert seen[-1]['table3_channels']        # the shipped rig file identifies no channel
