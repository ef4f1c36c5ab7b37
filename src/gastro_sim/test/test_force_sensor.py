"""The sim node's force sensor reads what the sensors node reads: the real ADS1115 driver
(gastro_sensors.force) on the register-level fake chip, given the same bridge volts."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from gastro_description.rig import default_rig_file, load_rig
from gastro_sensors.force import ForceChannels
from gastro_sim.force_sensor import measured_force_n
from gastro_testing.fake_adc import FakeAds1115
from gastro_testing.fake_sensor_bus import FakeI2CBus

SENSOR = {'adc_address': 72, 'positive': 'ain0', 'negative': 'gnd', 'full_scale_v': 4.096,
          'rate_sps': 860, 'newtons_per_volt': 2.0, 'zero_v': 0.5}


def _rig(tmp_path: Path, sensor: dict):
    document = yaml.safe_load(Path(default_rig_file()).read_text())
    document['/**']['ros__parameters']['rig']['channels']['ma1']['force_sensor'] = sensor
    path = tmp_path / 'rig.yaml'
    path.write_text(yaml.safe_dump(document))
    return load_rig(path)


def _driver_reading(rig, force_n: float) -> float:
    """ma1's force as gastro_sensors' driver reads it from the fake chip fed the bridge's volts."""
    sensor = rig.channel('ma1').force_sensor
    chip = FakeAds1115(address=sensor.adc_address)        # no clock: converts at once
    chip.inputs[sensor.positive] = sensor.zero_v + force_n / sensor.newtons_per_volt
    channels = ForceChannels(FakeI2CBus([chip]), rig)
    channels.poll(0.0)                                     # starts the conversion
    (reading,) = channels.poll(0.01)
    assert not reading.error
    return reading.force_n


@pytest.mark.parametrize('sensor', [SENSOR, {**SENSOR, 'full_scale_v': 0.512,
                                             'newtons_per_volt': 20.0, 'zero_v': 0.0}])
def test_the_simulated_sensor_reads_as_the_driver_on_the_chip(tmp_path, sensor) -> None:
    rig = _rig(tmp_path, sensor)
    rail_n = (sensor['full_scale_v'] - sensor['zero_v']) * sensor['newtons_per_volt']
    lsb_n = sensor['full_scale_v'] / 32768 * sensor['newtons_per_volt']
    forces = np.concatenate([np.linspace(-0.2, 0.99 * rail_n, 97), [0.0, 1.5, rail_n * 1.2]])
    for force in forces:
        expected = _driver_reading(rig, float(force))
        got = measured_force_n(rig.channel('ma1').force_sensor, float(force))
        if math.isnan(expected):
            assert math.isnan(got), force
            continue
        assert got == expected, force                      # the same code, bit for bit
        assert abs(got - force) <= lsb_n / 2 + 1e-12, force  # and a quantised force
    assert math.isnan(measured_force_n(rig.channel('ma1').force_sensor, rail_n * 1.2))


def test_a_force_that_is_not_a_number_is_refused(tmp_path) -> None:
    with pytest.raises(ValueError, match='force_sensor'):
        measured_force_n(_rig(tmp_path, SENSOR).channel('ma1').force_sensor, math.nan)
