"""TCA9548A and VCNL4040 drivers: exact transactions and bytes against the register-level fake."""

from __future__ import annotations

import errno
from dataclasses import replace

import pytest

from gastro_description.registers import vcnl4040_tca9548a as reg
from gastro_description.rig import Vcnl4040Config
from gastro_sensors.drivers import (
    BusOpenError,
    MuxError,
    SensorConfigurationError,
    SensorError,
    SensorIdentityError,
    Tca9548a,
    Vcnl4040,
    encode_ps_words,
    open_bus,
    parse_bus_spec,
    ps_sample_period_s,
)
from gastro_testing.fake_sensor_bus import FakeI2CBus, FakeTca9548a, FakeVcnl4040, Transaction

RIG_CONFIG = Vcnl4040Config(integration_time='1T', duty=40, high_resolution=True,
                            led_current_a=0.2, multi_pulse=1, persistence=1,
                            field_of_view_rad=0.5236)


def wire(log: list[Transaction]) -> list[tuple[str, int, int | None, bytes]]:
    return [(t.op, t.address, t.command, t.data) for t in log]


def sensor_behind_mux(port: int = 2, **sensor_kwargs) -> tuple[FakeI2CBus, FakeTca9548a,
                                                              FakeVcnl4040]:
    mux = FakeTca9548a(0x70)
    sensor = FakeVcnl4040(**sensor_kwargs)
    mux.attach(port, sensor)
    return FakeI2CBus([mux]), mux, sensor


# --- register encoding, checked bit by bit against the datasheet tables -------------------

def test_rig_configuration_words_match_the_datasheet_bits() -> None:
    conf1, conf3 = encode_ps_words(RIG_CONFIG)
    # PS_CONF1 = 0b00_00_000_0: duty 1/40 (00), pers 1 (00), IT 1T (000), PS_SD = 0 (on).
    # PS_CONF2 = 0b0000_1_0_00: PS_HD (bit 3 of the high byte) = 16-bit, no interrupt.
    assert conf1 == 0x0800
    # PS_CONF3 = 0: 1 pulse, no smart persistence, no active force; PS_MS: LED_I 111 = 200 mA.
    assert conf3 == 0x0700


def test_every_field_lands_in_its_datasheet_position() -> None:
    config = Vcnl4040Config(integration_time='8T', duty=320, high_resolution=False,
                            led_current_a=0.12, multi_pulse=8, persistence=4,
                            field_of_view_rad=0.5236)
    conf1, conf3 = encode_ps_words(config)
    # duty 1/320 = 11 in bits 7:6, pers 4 = 11 in bits 5:4, IT 8T = 111 in bits 3:1, SD 0.
    assert conf1 == 0b1111_1110
    # PS_MPS 8 pulses = 11 in bits 6:5 of PS_CONF3; LED_I 120 mA = 011 in PS_MS bits 2:0.
    assert conf3 == (0b011 << 8) | 0b0110_0000
    config = replace(config, integration_time='1.5T', duty=80, persistence=2,
                     led_current_a=0.075, multi_pulse=2)
    conf1, conf3 = encode_ps_words(config)
    assert conf1 == 0b01_01_001_0
    assert conf3 == (0b001 << 8) | 0b01 << 5


def test_led_current_off_the_chip_ladder_is_refused() -> None:
    with pytest.raises(ValueError, match='LED current'):
        encode_ps_words(replace(RIG_CONFIG, led_current_a=0.125))


def test_sample_period_is_integration_time_times_duty() -> None:
    assert ps_sample_period_s(RIG_CONFIG) == pytest.approx(5.0e-3)
    assert ps_sample_period_s(replace(RIG_CONFIG, integration_time='8T', duty=320)) == \
        pytest.approx(125e-6 * 8 * 320)


# --- TCA9548A -----------------------------------------------------------------------------

def test_select_writes_the_channel_bit_and_reads_it_back() -> None:
    bus, mux, _ = sensor_behind_mux()
    driver = Tca9548a(bus, address=0x70)
    driver.select(5)
    driver.deselect()
    assert wire(bus.log) == [
        ('write_byte', 0x70, None, b'\x20'), ('read_byte', 0x70, None, b'\x20'),
        ('write_byte', 0x70, None, b'\x00'), ('read_byte', 0x70, None, b'\x00')]
    assert mux.control == 0


def test_select_without_verification_is_one_byte() -> None:
    bus, _, _ = sensor_behind_mux()
    Tca9548a(bus, verify=False).select(7)
    assert wire(bus.log) == [('write_byte', 0x70, None, b'\x80')]


def test_mux_that_does_not_answer_is_a_mux_error() -> None:
    bus, mux, _ = sensor_behind_mux()
    mux.responsive = False
    with pytest.raises(MuxError, match=r'0x70.*select port 1.*Errno 121'):
        Tca9548a(bus).select(1)


def test_readback_mismatch_is_a_mux_error() -> None:
    bus, _, _ = sensor_behind_mux()

    class StuckMux(FakeTca9548a):
        def read_byte(self) -> int:
            return 0x03
    stuck = StuckMux(0x71)
    bus.attach(stuck)
    with pytest.raises(MuxError, match='reads 0x03 after writing 0x01'):
        Tca9548a(bus, address=0x71).select(0)


@pytest.mark.parametrize('port', [-1, 8])
def test_port_outside_the_eight_channels_is_refused(port: int) -> None:
    bus, _, _ = sensor_behind_mux()
    with pytest.raises(ValueError):
        Tca9548a(bus).select(port)
    assert bus.log == []


def test_mux_address_outside_0x70_0x77_is_refused() -> None:
    with pytest.raises(ValueError):
        Tca9548a(FakeI2CBus(), address=0x60)


# --- VCNL4040 -----------------------------------------------------------------------------

def test_initialise_checks_id_configures_and_verifies_low_byte_first() -> None:
    bus, mux, sensor = sensor_behind_mux(port=0)
    Tca9548a(bus).select(0)
    bus.clear_log()
    Vcnl4040(bus, RIG_CONFIG).initialise()
    assert wire(bus.log) == [
        ('read_word', 0x60, reg.ID, b'\x86\x01'),            # ID_L 0x86, ID_M 0x01
        ('write_word', 0x60, reg.PS_CONF1, b'\x00\x08'),     # PS_CONF1, then PS_CONF2 (PS_HD)
        ('write_word', 0x60, reg.PS_CONF3, b'\x00\x07'),     # PS_CONF3, then PS_MS (200 mA)
        ('read_word', 0x60, reg.PS_CONF1, b'\x00\x08'),
        ('read_word', 0x60, reg.PS_CONF3, b'\x00\x07'),
    ]
    assert sensor.measuring
    assert sensor.ignored_writes == []


def test_read_counts_is_one_word_read_of_ps_data() -> None:
    bus, _, sensor = sensor_behind_mux(port=0, distance_m=0.011)
    Tca9548a(bus).select(0)
    driver = Vcnl4040(bus, RIG_CONFIG)
    driver.configure()
    bus.clear_log()
    counts = driver.read_counts()
    expected = round(1.2247 ** 2 / 0.011 ** 2)
    assert counts == expected
    assert wire(bus.log) == [('read_word', 0x60, reg.PS_DATA,
                              bytes([expected & 0xFF, expected >> 8]))]


def test_wrong_id_is_an_identity_error() -> None:
    bus, _, sensor = sensor_behind_mux(port=0)
    sensor.words[reg.ID] = 0x0180
    Tca9548a(bus).select(0)
    with pytest.raises(SensorIdentityError, match='0x0180, expected 0x0186'):
        Vcnl4040(bus, RIG_CONFIG).initialise()
    assert not sensor.measuring


def test_configuration_that_does_not_stick_is_reported() -> None:
    class ForgetfulSensor(FakeVcnl4040):
        def write_word(self, command: int, word: int) -> None:
            super().write_word(command, word & ~reg.PS_HD)
    forgetful = ForgetfulSensor()
    mux = FakeTca9548a(0x72)
    mux.attach(0, forgetful)
    other_bus = FakeI2CBus([mux])
    Tca9548a(other_bus, address=0x72).select(0)
    with pytest.raises(SensorConfigurationError, match='reads 0x0000 after writing 0x0800'):
        Vcnl4040(other_bus, RIG_CONFIG).configure()


def test_nack_becomes_a_sensor_error_naming_the_register() -> None:
    bus, _, sensor = sensor_behind_mux(port=0)
    Tca9548a(bus).select(0)
    sensor.fail_next(1)
    with pytest.raises(SensorError, match=r'PS_Data \(0x08\).*Errno 121') as caught:
        Vcnl4040(bus, RIG_CONFIG).read_counts()
    assert isinstance(caught.value.__cause__, OSError)
    assert caught.value.__cause__.errno == errno.EREMOTEIO


def test_sensor_on_a_deselected_channel_does_not_answer() -> None:
    bus, _, _ = sensor_behind_mux(port=3)
    Tca9548a(bus).select(2)
    with pytest.raises(SensorError):
        Vcnl4040(bus, RIG_CONFIG).read_id()
    assert bus.log[-1] == Transaction('read_word', 0x60, reg.ID, b'', ok=False)


def test_shutdown_sets_ps_sd_and_keeps_the_rest() -> None:
    bus, _, sensor = sensor_behind_mux(port=0)
    Tca9548a(bus).select(0)
    driver = Vcnl4040(bus, RIG_CONFIG)
    driver.configure()
    driver.shutdown()
    assert sensor.words[reg.PS_CONF1] == 0x0801
    assert not driver.is_measuring()


def test_twelve_bit_mode_masks_the_counts() -> None:
    config = replace(RIG_CONFIG, high_resolution=False)
    bus, _, _ = sensor_behind_mux(port=0, distance_m=0.005)
    Tca9548a(bus).select(0)
    driver = Vcnl4040(bus, config)
    driver.configure()
    assert driver.read_counts() == 0x0FFF


# --- bus specification --------------------------------------------------------------------

@pytest.mark.parametrize('spec, expected', [('1', 1), (3, 3), ('/dev/i2c-1', '/dev/i2c-1'),
                                            (' 0 ', 0)])
def test_bus_spec_accepts_numbers_and_device_paths(spec, expected) -> None:
    assert parse_bus_spec(spec) == expected


@pytest.mark.parametrize('spec', ['', 'i2c-1', '/dev/spidev0.0', '-1', 'fake', -2])
def test_bus_spec_refuses_anything_else(spec) -> None:
    with pytest.raises(BusOpenError):
        parse_bus_spec(spec)


def test_opening_a_missing_bus_is_one_clear_error() -> None:
    with pytest.raises(BusOpenError, match=r'cannot open I2C bus /dev/i2c-97: \[Errno 2\]'):
        open_bus('/dev/i2c-97')
