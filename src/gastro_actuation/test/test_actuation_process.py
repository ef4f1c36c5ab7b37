"""The installed ``actuation`` executable: safe registers after SIGINT/SIGTERM, startup errors.

The node runs the real drivers against the register-level fakes (``bus:=fake``, from
gastro_testing) and the fake
bus writes the chips' register state to a file; the file after the process ended is what the
chips would hold.
"""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import FluidPressure

from gastro_description.rig import load_rig
from gastro_ros.qos import COMMAND_QOS
from gastro_testing.processes import NodeProcess, isolated_ros_env, run_to_completion, wait_for

pytestmark = pytest.mark.ros

RIG = load_rig()
PA1 = RIG.channel('pa1')
PWM_KEY = f'0x{RIG.hardware.pwm_address:02X}'
GPIO_KEY = f'0x{RIG.hardware.gpio_address:02X}'


def read_state(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT], ids=['SIGTERM', 'SIGINT'])
def test_outputs_are_safe_after_the_process_is_signalled(tmp_path: Path, sig: int) -> None:
    state_file = tmp_path / 'fake_registers.json'
    env = isolated_ros_env()
    node = NodeProcess(
        'gastro_actuation', 'actuation', '--ros-args', '-r', '__ns:=/gastro',
        '-p', f'bus:=fake:state_file={state_file}',
        '-p', 'require_displacement:=false', env=env, log_path=tmp_path / 'node.log')
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    driver = rclpy.create_node('actuation_signal_test', namespace='gastro', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(driver)
    pressure = driver.create_publisher(FluidPressure, 'pa1/pressure_cmd', COMMAND_QOS)
    vacuum = driver.create_publisher(FluidPressure, 'pa1/vacuum_cmd', COMMAND_QOS)

    def pressurized() -> bool:
        stamp = driver.get_clock().now().to_msg()
        for pub, value in ((pressure, 100e3), (vacuum, 0.0)):
            msg = FluidPressure(fluid_pressure=value)
            msg.header.stamp = stamp
            pub.publish(msg)
        state = read_state(state_file)
        return bool(state) and state[PWM_KEY]['duty'][PA1.pressure_regulator_pin] > 0.0

    try:
        node.start()
        assert wait_for(lambda: pressure.get_subscription_count() > 0, timeout_s=20.0,
                        spin=lambda s: executor.spin_once(timeout_sec=s)), node.output()
        assert wait_for(pressurized, timeout_s=20.0, poll_s=0.02,
                        spin=lambda s: executor.spin_once(timeout_sec=s)), node.output()
        state = read_state(state_file)
        assert state[GPIO_KEY]['driven_high'][PA1.solenoid_pin]
        signalled = time.monotonic()
        returncode = node.stop(sig)
        exit_ms = (time.monotonic() - signalled) * 1e3
    finally:
        node.stop(signal.SIGKILL)
        executor.shutdown()
        driver.destroy_node()
        rclpy.try_shutdown(context=context)
    output = node.output()
    # spin_node treats rclpy's shutdown race (an RCLError once the context is gone) as the
    # shutdown it is, so a signalled node exits 0 without a traceback.
    assert returncode == 0, output
    assert 'Traceback' not in output, output
    state = read_state(state_file)
    assert all(duty == 0.0 for duty in state[PWM_KEY]['duty'])
    assert state[PWM_KEY]['leds'][PA1.pressure_regulator_pin][3] & 0x10  # full OFF
    assert not any(state[GPIO_KEY]['driven_high'])
    print(f'\nFIGURE actuation {signal.Signals(sig).name}: registers safe and exit 0 within '
          f'{exit_ms:.0f} ms of the signal')


@pytest.mark.parametrize('arguments, message', [
    (['-p', 'bus:=fake', '-p', 'rate_hz:=0.0'], '-p rate_hz:=0.0: must be in 1 .. 1000'),
    (['-p', 'backend:=bogus'], '-p backend:=bogus: must be one of pca9685, mcp4728, dry_run'),
    (['-p', 'bus:=fake', '-p', 'command_timeout_s:=-1.0'], 'command_timeout_s'),
    (['-p', 'bus:=fake', '-p', 'rate_hz:=10.0', '-p', 'command_timeout_s:=0.1'],
     'shorter than two ticks'),
    (['-p', 'backend:=pca9685', '-p', 'bus:=/dev/i2c-x'], "parameter 'bus'"),
    (['-p', 'bus:=fake:state_file=/nonexistent/dir/state.json'], 'backend pca9685'),
    (['-p', 'bus:=fake:no_such_option=1'], "unknown fake bus option 'no_such_option'"),
    (['-p', 'bus:=nothing'], "no bus provider 'nothing'"),
])
def test_bad_parameters_at_start_give_one_line_and_exit_2(arguments: list[str],
                                                          message: str) -> None:
    result = run_to_completion(
        ['ros2', 'run', 'gastro_actuation', 'actuation', '--ros-args', *arguments],
        env=isolated_ros_env(), timeout_s=60.0)
    assert result.returncode == 2, result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith('error:')]
    assert len(errors) == 1 and message in errors[0], result.stderr
    assert 'Traceback' not in result.stderr


def test_a_wrong_type_in_a_parameter_file_names_that_file_and_key_only(tmp_path: Path) -> None:
    good = tmp_path / 'good.yaml'
    good.write_text('/**/actuation:\n  ros__parameters:\n    bus: "fake"\n')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**/actuation:\n  ros__parameters:\n    rate_hz: 200\n')
    result = run_to_completion(
        ['ros2', 'run', 'gastro_actuation', 'actuation', '--ros-args', '--params-file',
         str(good), '--params-file', str(bad)], env=isolated_ros_env(), timeout_s=60.0)
    assert result.returncode == 2, result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith('error:')]
    assert errors == [f'error: {bad}: /**/actuation.ros__parameters.rate_hz: must be a '
                      'floating-point number (200.0, not 200), got 200 (integer)'], result.stderr
    assert 'Traceback' not in result.stderr


def test_a_value_the_safety_core_refuses_names_its_file_and_key(tmp_path: Path) -> None:
    # Right type, wrong value: the safety core refuses it (shorter than two ticks); the error
    # still says which file and key it came from, like a type error.
    bad = tmp_path / 'timeout.yaml'
    bad.write_text('/**/actuation:\n  ros__parameters:\n    command_timeout_s: 0.004\n')
    result = run_to_completion(
        ['ros2', 'run', 'gastro_actuation', 'actuation', '--ros-args', '-p', 'bus:=fake',
         '--params-file', str(bad)], env=isolated_ros_env(), timeout_s=60.0)
    assert result.returncode == 2, result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith('error:')]
    assert errors == [f'error: {bad}: /**/actuation.ros__parameters.command_timeout_s: 0.004 s '
                      'is shorter than two ticks at rate_hz 200 (0.01 s)'], result.stderr
