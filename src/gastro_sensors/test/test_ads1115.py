"""The ADS1115 driver through real smbus2-style calls against the register-level fake.

Expected words and wire bytes are worked out by hand from the datasheet (SBAS444, the config
register's bit table), not from the driver's own constants.
"""

from __future__ import annotations

import math

import pytest

from gastro_sensors.ads1115 import (
    AdcConfigurationError,
    AdcError,
    AdcInput,
    Ads1115,
    volts_from_code,
)
from gastro_testing.fake_adc import FakeAds1115
from gastro_testing.fake_sensor_bus import FakeI2CBus, FakeProtocolError


class Clock:
    def __init__(self) -> None:
        self.now_s = 0.0

    def __call__(self) -> float:
        return self.now_s


def _rig(*, clock=None, address=0x48):
    chip = FakeAds1115(address=address, clock=clock)
    bus = FakeI2CBus([chip])
    return bus, chip, Ads1115(bus, address)


def test_power_up_config_goes_on_the_wire_msb_first() -> None:
    bus, _, _ = _rig()
    raw = bus.read_word_data(0x48, 0x01)
    # the datasheet's default 0x8583: 0x85 first on the wire, which smbus2 reads as the low byte
    assert bus.log[-1].data == bytes([0x85, 0x83])
    assert raw == 0x8385


def test_a_conversion_start_writes_the_datasheet_word() -> None:
    bus, _, adc = _rig()
    adc.start(AdcInput('ain1', 'gnd', full_scale_v=4.096, rate_sps=860))
    # OS 1 | MUX 101 (AIN1 vs GND) | PGA 001 (+-4.096 V) | MODE 1 | DR 111 (860) | COMP_QUE 11
    #  = 1101 0011 1110 0011 = 0xD3E3
    write = bus.log[-1]
    assert (write.op, write.command, write.data) == ('write_word', 0x01, bytes([0xD3, 0xE3]))


@pytest.mark.parametrize('inputs, channel, volts', [
    ({'ain1': 1.0}, AdcInput('ain1', full_scale_v=4.096), 1.0),           # code 8000
    ({'ain0': 0.5, 'ain1': 1.25}, AdcInput('ain0', 'ain1'), -0.75),       # code -12000
    ({'ain2': 0.1, 'ain3': 0.0}, AdcInput('ain2', 'ain3', full_scale_v=0.256), 0.1),
])
def test_volts_come_back_through_the_converter(inputs, channel, volts) -> None:
    _, chip, adc = _rig()
    chip.inputs.update(inputs)
    adc.start(channel)
    assert adc.ready()
    lsb = channel.full_scale_v / 32768
    assert adc.read_volts() == pytest.approx(volts, abs=lsb / 2)


def test_the_conversion_register_holds_twos_complement() -> None:
    bus, chip, adc = _rig()
    chip.inputs.update({'ain0': 0.5, 'ain1': 1.25})
    adc.start(AdcInput('ain0', 'ain1', full_scale_v=2.048))
    bus.read_word_data(0x48, 0x00)
    # -0.75 V / 2.048 V * 32768 = -12000 = 0xD120, MSB first
    assert bus.log[-1].data == bytes([0xD1, 0x20])


def test_a_reading_beyond_the_range_is_not_a_number() -> None:
    _, chip, adc = _rig()
    chip.inputs['ain0'] = 3.0
    adc.start(AdcInput('ain0', full_scale_v=2.048))
    assert math.isnan(adc.read_volts())
    assert math.isnan(volts_from_code(0x8000, 2.048))
    assert volts_from_code(0x7FFE, 2.048) == pytest.approx(2.048 * 32766 / 32768)


def test_a_conversion_takes_one_data_period() -> None:
    clock = Clock()
    _, chip, adc = _rig(clock=clock)
    chip.inputs['ain0'] = lambda t: 1.0 + t          # sampled when the conversion starts
    channel = AdcInput('ain0', full_scale_v=4.096, rate_sps=128)
    adc.start(channel)
    clock.now_s = 0.005
    assert not adc.ready()                            # 1 / 128 SPS = 7.8 ms
    adc.start(channel)                                # no restart while converting
    clock.now_s = 0.0079
    assert adc.ready()
    assert adc.read_volts() == pytest.approx(1.0, abs=1e-3)
    assert chip.conversions == 1
    assert Ads1115.conversion_time_s(channel) == pytest.approx(1 / 128 + 25e-6)


def test_check_reads_the_config_back() -> None:
    _, _, adc = _rig()
    adc.check(AdcInput('ain3', full_scale_v=1.024, rate_sps=250))


def test_a_silent_chip_names_itself_and_the_operation() -> None:
    _, chip, adc = _rig(address=0x49)
    chip.responsive = False
    with pytest.raises(AdcError, match=r'ADS1115 at 0x49: conversion start failed: \[Errno'):
        adc.start(AdcInput('ain0'))


@pytest.mark.parametrize('channel, words', [
    (AdcInput('ain0', 'ain2'), 'input pair'),
    (AdcInput('ain0', full_scale_v=5.0), 'full-scale range'),
    (AdcInput('ain0', rate_sps=100), 'data rate'),
])
def test_a_setting_the_chip_lacks_is_refused(channel, words) -> None:
    _, _, adc = _rig()
    with pytest.raises(AdcConfigurationError, match=words):
        adc.start(channel)


def test_reading_before_any_conversion_is_refused() -> None:
    _, _, adc = _rig()
    with pytest.raises(AdcConfigurationError, match='no conversion was started'):
        adc.read_volts()
    with pytest.raises(AdcConfigurationError, match='0x48-0x4B|one of'):
        Ads1115(FakeI2CBus(), 0x50)


def test_the_fake_refuses_what_the_chip_lacks() -> None:
    bus, _, _ = _rig()
    with pytest.raises(FakeProtocolError):
        bus.read_word_data(0x48, 0x04)
    with pytest.raises(FakeProtocolError, match='continuous'):
        bus.write_word_data(0x48, 0x01, 0x8304)     # wire 0x04 0x83: MODE = 0
