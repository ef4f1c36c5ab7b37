"""A stuck VCNL4040 on the register-level fakes (gastro_testing's fake buses) over DDS.

The sensors node (a process, bus:=fake:, the target still and no read noise: constant counts) and
the actuation node (fake PCA9685/MCP23017); pressure commanded on pa1 -> its regulator output
goes to 0 and the latch is reported.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import FluidPressure, Range
from std_srvs.srv import Trigger

from gastro_actuation.actuation_node import ActuationNode
from gastro_description.rig import load_rig
from gastro_ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, SENSOR_QOS
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros

RIG = load_rig()
PA1 = RIG.channel('pa1')
PRESSURE_PA = 60e3


def test_stuck_vcnl4040_under_pressure_is_vented_and_latched(tmp_path: Path) -> None:
    env = isolated_ros_env()
    sensors = NodeProcess(
        'gastro_sensors', 'sensors', '--ros-args', '-r', '__ns:=/gastro',
        '-p', 'bus:=fake:amplitude_m=0.0,noise_counts=0.0', env=env,
        log_path=tmp_path / 'sensors.log')
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = ActuationNode(namespace='gastro', context=context,
                         parameter_overrides=[Parameter('bus', value='fake')])
    driver = rclpy.create_node('stuck_test_driver', namespace='gastro', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    executor.add_node(driver)
    statuses: dict[str, DiagnosticArray] = {}
    driver.create_subscription(DiagnosticArray, '/diagnostics', lambda array: statuses.update(
        {status.name: status for status in array.status}), DIAGNOSTICS_QOS)
    ranges: list[float] = []
    driver.create_subscription(Range, 'pa1/displacement', lambda m: ranges.append(m.range),
                               SENSOR_QOS)
    pressure_pub = driver.create_publisher(FluidPressure, 'pa1/pressure_cmd', COMMAND_QOS)
    vacuum_pub = driver.create_publisher(FluidPressure, 'pa1/vacuum_cmd', COMMAND_QOS)
    release = driver.create_client(Trigger, 'actuation/release_latch')
    pwm = node.backend.bus.devices[RIG.hardware.pwm_address]

    def spin(timeout_s: float) -> None:
        executor.spin_once(timeout_sec=timeout_s)

    def command() -> None:
        stamp = driver.get_clock().now().to_msg()
        for pub, value in ((pressure_pub, PRESSURE_PA), (vacuum_pub, 0.0)):
            msg = FluidPressure(fluid_pressure=value)
            msg.header.stamp = stamp
            pub.publish(msg)

    def commanding_until(predicate, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        next_command = 0.0
        while time.monotonic() < deadline:
            if time.monotonic() >= next_command:
                command()
                next_command = time.monotonic() + 0.01
            spin(0.002)
            if predicate():
                return True
        return False

    try:
        sensors.start()
        assert wait_for(lambda: len(ranges) >= 20, timeout_s=20.0, spin=spin), sensors.output()
        assert len(set(ranges[-10:])) == 1, 'the fake sensor should read a constant'
        # Pressure reaches the register first (the sensor looks fine until the bellows must move).
        assert commanding_until(lambda: pwm.duty(PA1.pressure_regulator_pin) > 0, 10.0)
        started = time.monotonic()
        assert commanding_until(lambda: node.core.motion_latched == ('pa1',), 20.0)
        latched_after = time.monotonic() - started
        assert commanding_until(lambda: 'actuation: pa1' in statuses and statuses[
            'actuation: pa1'].message.startswith('vented and latched'), 10.0)
        # Commands keep coming; the output stays at 0, the other channels are untouched.
        commanding_until(lambda: False, 0.3)
        assert pwm.duty(PA1.pressure_regulator_pin) == 0
        status = statuses['actuation: pa1']
        level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
        assert level == 2, status.message
        values = {kv.key: kv.value for kv in status.values}
        print(f'\nstuck VCNL4040 (constant counts), {PRESSURE_PA / 1e3:.0f} kPa on pa1: latched '
              f'{latched_after:.2f} s (wall) after the pressure reached the register; '
              f'/diagnostics: {status.message}')
        assert values['motion_latch'] != 'none' and values['motion_trips'] == '1'
        # Released only by the explicit call.
        assert wait_for(release.service_is_ready, timeout_s=10.0, spin=spin)
        future = release.call_async(Trigger.Request())
        assert wait_for(future.done, timeout_s=10.0, spin=spin)
        assert future.result().success and 'pa1' in future.result().message
        assert node.core.motion_latched == ()
    finally:
        executor.shutdown()
        node.destroy_node()
        driver.destroy_node()
        rclpy.try_shutdown(context=context)
        sensors.stop()
