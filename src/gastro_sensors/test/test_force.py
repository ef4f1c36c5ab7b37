"""Measured contact force: the rig file's force_sensor sections, the turn-taking core on the
register-level fake ADS1115s, and the sensors node publishing it over DDS on the fake bus."""

from __future__ import annotations

import json
import math
import signal
from collections import defaultdict
from pathlib import Path

import pytest
import rclpy
import yaml
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import SingleThreadedExecutor

from gastro_description.rig import RigDescriptionError, default_rig_file, load_rig
from gastro_ros.qos import SENSOR_QOS
from gastro_ros.stamps import stamp_to_seconds
from gastro_sensors.force import ForceChannels
from gastro_testing.fake_adc import FakeAds1115
from gastro_testing.fake_sensor_bus import FakeI2CBus
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

SENSORS = {   # ma1 and ta1 share the chip at 0x48; ma2 has its own at 0x49
    'ma1': {'adc_address': 72, 'positive': 'ain0', 'negative': 'gnd', 'full_scale_v': 4.096,
            'rate_sps': 860, 'newtons_per_volt': 2.0, 'zero_v': 0.5},
    'ta1': {'adc_address': 72, 'positive': 'ain1', 'negative': 'ain3', 'full_scale_v': 2.048,
            'rate_sps': 475, 'newtons_per_volt': 5.0, 'zero_v': 0.0},
    'ma2': {'adc_address': 73, 'positive': 'ain2', 'negative': 'gnd', 'full_scale_v': 4.096,
            'rate_sps': 860, 'newtons_per_volt': 2.0, 'zero_v': 0.5},
}


def _rig_file(tmp_path: Path, sensors=SENSORS) -> Path:
    document = yaml.safe_load(Path(default_rig_file()).read_text())
    channels = document['/**']['ros__parameters']['rig']['channels']
    for name, sensor in sensors.items():
        channels[name]['force_sensor'] = dict(sensor)
    path = tmp_path / 'rig_with_force.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def test_the_rig_file_holds_each_channels_force_sensor(tmp_path) -> None:
    rig = load_rig(_rig_file(tmp_path))
    sensor = rig.channel('ta1').force_sensor
    assert (sensor.adc_address, sensor.positive, sensor.negative) == (0x48, 'ain1', 'ain3')
    assert rig.channel('pa1').force_sensor is None


@pytest.mark.parametrize('change, key, words', [
    ({'full_scale_v': 5.0}, 'force_sensor.full_scale_v', 'no 5 V range'),
    ({'negative': 'ain2'}, 'force_sensor.negative', 'no input pair ain0-ain2'),
    ({'rate_sps': 100}, 'force_sensor.rate_sps', 'no 100 SPS'),
    ({'adc_address': 80}, 'force_sensor.adc_address', 'must be in 72..75'),
    ({'newtons_per_volt': 0.002}, 'force_sensor.newtons_per_volt', 'N/mV'),  # 2 N/V in N/mV
])
def test_a_wrong_force_sensor_names_the_file_and_key(tmp_path, change, key, words) -> None:
    path = _rig_file(tmp_path, {'ma1': {**SENSORS['ma1'], **change}})
    with pytest.raises(RigDescriptionError) as caught:
        load_rig(path)
    message = str(caught.value)
    assert str(path) in message and f'channels.ma1.{key}' in message, message
    assert words in message, message


class Clock:
    now_s = 0.0

    def __call__(self) -> float:
        return self.now_s


def test_the_inputs_of_one_chip_take_turns_and_each_reading_is_in_newtons(tmp_path) -> None:
    rig = load_rig(_rig_file(tmp_path))
    clock = Clock()
    chip48, chip49 = FakeAds1115(address=0x48, clock=clock), FakeAds1115(address=0x49,
                                                                         clock=clock)
    chip48.inputs.update({'ain0': 0.5 + 1.5 / 2.0, 'ain1': 0.6, 'ain3': 0.2})   # 1.5 N, 2 N
    chip49.inputs['ain2'] = 0.5                                                  # 0 N
    forces = ForceChannels(FakeI2CBus([chip48, chip49]), rig)
    forces.check()
    seen = defaultdict(list)
    for _ in range(40):                     # 200 Hz polls for 0.2 s
        for reading in forces.poll(clock.now_s):
            assert not reading.error
            seen[reading.channel].append((reading.stamp_s, reading.force_n))
        clock.now_s += 0.005
    assert seen['ma1'][0][1] == pytest.approx(1.5, abs=2 * 4.096 / 32768 * 2.0)
    assert seen['ta1'][0][1] == pytest.approx(2.0, abs=2 * 2.048 / 32768 * 5.0)
    assert seen['ma2'][0][1] == pytest.approx(0.0, abs=1e-3)
    # 0x48 alternates ma1 and ta1: each is read every other poll; 0x49 every poll
    assert abs(len(seen['ma1']) - len(seen['ta1'])) <= 1
    assert len(seen['ma2']) > 1.8 * len(seen['ma1'])
    stamps = [stamp for stamp, _ in seen['ma2']]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))


def test_a_silent_chip_is_reported_and_the_other_goes_on(tmp_path) -> None:
    rig = load_rig(_rig_file(tmp_path))
    clock = Clock()
    chip48, chip49 = FakeAds1115(address=0x48, clock=clock), FakeAds1115(address=0x49,
                                                                         clock=clock)
    forces = ForceChannels(FakeI2CBus([chip48, chip49]), rig)
    chip48.responsive = False
    errors, good = [], []
    for _ in range(10):
        for reading in forces.poll(clock.now_s):
            (errors if reading.error else good).append(reading)
        clock.now_s += 0.005
    assert errors and all('0x48' in r.error and math.isnan(r.force_n) for r in errors)
    assert good and all(r.channel == 'ma2' for r in good)


@pytest.mark.ros
def test_the_sensors_node_publishes_the_measured_force(tmp_path) -> None:
    env = isolated_ros_env()
    rig_file = _rig_file(tmp_path)
    control = tmp_path / 'bus.json'
    control.write_text(json.dumps({'force_n': {'ma1': 1.25}}))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('force_listener', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    received = defaultdict(list)
    for name in SENSORS:
        node.create_subscription(WrenchStamped, f'/gastro/{name}/contact_force',
                                 lambda msg, name=name: received[name].append(msg), SENSOR_QOS)
    process = NodeProcess('gastro_sensors', 'sensors', '--ros-args', '-r', '__ns:=/gastro',
                          '-p', f'rig_file:={rig_file}', '-p', 'rate_hz:=100.0',
                          '-p', f'bus:=fake:control_file={control}', env=env,
                          log_path=tmp_path / 'sensors.log')
    try:
        process.start()
        assert wait_for(lambda: all(len(received[name]) >= 10 for name in SENSORS),
                        timeout_s=30.0, spin=lambda t: executor.spin_once(timeout_sec=t)), \
            process.output()
        last = received['ma1'][-1]
        assert last.header.frame_id == 'ma1_force'
        assert last.wrench.force.x == pytest.approx(1.25, abs=1e-3)
        assert received['ma2'][-1].wrench.force.x == pytest.approx(0.0, abs=1e-3)
        stamps = [stamp_to_seconds(m.header.stamp) for m in received['ma1']]
        assert all(b > a for a, b in zip(stamps, stamps[1:]))
        # the force changes while the node runs: the fake follows its control file
        control.write_text(json.dumps({'force_n': {'ma1': -0.5}}))
        assert wait_for(lambda: received['ma1'][-1].wrench.force.x == pytest.approx(
            -0.5, abs=1e-3), timeout_s=10.0, spin=lambda t: executor.spin_once(timeout_sec=t))
        assert process.stop(signal.SIGINT) == 0
    finally:
        process.stop()
        node.destroy_node()
        rclpy.shutdown(context=context)
