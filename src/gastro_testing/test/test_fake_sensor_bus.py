"""The fake chips behave as their datasheets say: they are the reference the driver tests use."""

from __future__ import annotations

import errno

import pytest

from gastro_description.registers import vcnl4040_tca9548a as reg
from gastro_testing.fake_sensor_bus import (
    BusConflictError,
    FakeI2CBus,
    FakeProtocolError,
    FakeTca9548a,
    FakeVcnl4040,
    Transaction,
    i2c_bits,
    inverse_square_response,
)


def rig_of_two() -> tuple[FakeI2CBus, FakeTca9548a, FakeVcnl4040, FakeVcnl4040]:
    mux = FakeTca9548a(0x70)
    first, second = FakeVcnl4040(distance_m=0.010), FakeVcnl4040(distance_m=0.020)
    mux.attach(0, first)
    mux.attach(1, second)
    return FakeI2CBus([mux]), mux, first, second


def test_vcnl4040_power_up_state_is_the_datasheet_table() -> None:
    sensor = FakeVcnl4040()
    # Table 1 defaults: ALS_CONF 0x01 (ALS_SD), PS_CONF1 0x01 (PS_SD), everything else 0.
    assert sensor.words[reg.ALS_CONF] == 0x0001
    assert sensor.words[reg.PS_CONF1] == 0x0001
    assert sensor.words[reg.PS_CONF3] == 0x0000
    assert sensor.words[reg.ID] == 0x0186
    assert not sensor.measuring


def test_downstream_sensor_is_visible_only_on_its_enabled_channel() -> None:
    bus, mux, first, _ = rig_of_two()
    with pytest.raises(OSError) as caught:
        bus.read_word_data(0x60, reg.ID)          # power-up: every channel off
    assert caught.value.errno == errno.EREMOTEIO
    bus.write_byte(0x70, 0x01)
    assert bus.read_word_data(0x60, reg.ID) == 0x0186
    bus.write_byte(0x70, 0x00)                     # 0x00 deselects everything
    with pytest.raises(OSError):
        bus.read_word_data(0x60, reg.ID)


def test_two_enabled_channels_with_a_sensor_each_are_a_bus_conflict() -> None:
    bus, _, _, _ = rig_of_two()
    bus.write_byte(0x70, 0x03)
    with pytest.raises(BusConflictError):
        bus.read_word_data(0x60, reg.PS_DATA)


def test_mux_control_register_reads_back_and_keeps_the_last_byte() -> None:
    bus, mux, _, _ = rig_of_two()
    bus.write_byte(0x70, 0x40)
    assert bus.read_byte(0x70) == 0x40
    bus.write_word_data(0x70, 0x12, 0x0280)        # three bytes 0x12 0x80 0x02: keeps 0x02
    assert mux.control == 0x02


def test_ps_data_is_frozen_while_shut_down_and_follows_distance_when_on() -> None:
    bus, _, first, _ = rig_of_two()
    bus.write_byte(0x70, 0x01)
    assert bus.read_word_data(0x60, reg.PS_DATA) == 0   # PS_SD = 1: no measurement yet
    bus.write_word_data(0x60, reg.PS_CONF1, reg.PS_HD)  # power on, 16-bit
    bus.write_word_data(0x60, reg.PS_CONF3, 7 << 8)     # 200 mA: the reference setting
    near = bus.read_word_data(0x60, reg.PS_DATA)
    first.distance_m = 0.020
    far = bus.read_word_data(0x60, reg.PS_DATA)
    assert near == round(1.2247 ** 2 / 0.010 ** 2)
    assert far == round(1.2247 ** 2 / 0.020 ** 2)   # inverse square: 4x fewer counts
    bus.write_word_data(0x60, reg.PS_CONF1, reg.PS_HD | reg.PS_SD)
    first.distance_m = 0.010
    assert bus.read_word_data(0x60, reg.PS_DATA) == far  # shut down again: frozen


def test_counts_scale_with_led_current_pulses_and_integration_time() -> None:
    sensor = FakeVcnl4040(distance_m=0.03, response=inverse_square_response(gain_counts_m2=1.0))
    sensor.write_word(reg.PS_CONF1, reg.PS_HD)
    sensor.write_word(reg.PS_CONF3, 7 << 8)
    reference = 1.0 / 0.03 ** 2                    # counts at 200 mA, 1T, 1 pulse
    assert sensor.counts_now() == round(reference)
    sensor.write_word(reg.PS_CONF3, 2 << 8)                                # 100 mA
    assert sensor.counts_now() == round(reference / 2)
    sensor.write_word(reg.PS_CONF3, 7 << 8 | reg.place(reg.PS_MPS, 2))     # 4 pulses
    assert sensor.counts_now() == round(reference * 4)
    sensor.write_word(reg.PS_CONF1, reg.PS_HD | reg.place(reg.PS_IT, 7))   # 8T
    assert sensor.counts_now() == round(reference * 32)


def test_with_a_clock_ps_data_updates_once_per_sample_period() -> None:
    now = [0.0]
    sensor = FakeVcnl4040(distance_m=0.010, clock=lambda: now[0])
    sensor.write_word(reg.PS_CONF3, 7 << 8)
    sensor.write_word(reg.PS_CONF1, reg.PS_HD)   # on at t = 0; 1T at 1/40: 5 ms period
    assert sensor.sample_period_s() == pytest.approx(5e-3)
    now[0] = 4.9e-3
    assert sensor.read_word(reg.PS_DATA) == 0     # no measurement finished yet
    now[0] = 5.0e-3
    first = sensor.read_word(reg.PS_DATA)
    assert first == round(1.2247 ** 2 / 0.010 ** 2)
    sensor.distance_m = 0.020
    now[0] = 9.9e-3
    assert sensor.read_word(reg.PS_DATA) == first  # same sample until the next period ends
    now[0] = 10.0e-3
    assert sensor.read_word(reg.PS_DATA) == round(1.2247 ** 2 / 0.020 ** 2)


def test_twelve_bit_output_saturates_at_4095() -> None:
    sensor = FakeVcnl4040(distance_m=0.005)
    sensor.write_word(reg.PS_CONF3, 7 << 8)
    sensor.write_word(reg.PS_CONF1, 0)
    assert sensor.read_word(reg.PS_DATA) == 4095
    sensor.write_word(reg.PS_CONF1, reg.PS_HD)
    assert sensor.read_word(reg.PS_DATA) == round(1.2247 ** 2 / 0.005 ** 2)


def test_read_only_registers_ignore_writes() -> None:
    sensor = FakeVcnl4040()
    sensor.write_word(reg.ID, 0x1234)
    assert sensor.words[reg.ID] == 0x0186
    assert sensor.ignored_writes == [(reg.ID, 0x1234)]


def test_byte_access_and_unknown_codes_are_protocol_errors() -> None:
    bus, _, _, _ = rig_of_two()
    bus.write_byte(0x70, 0x01)
    with pytest.raises(FakeProtocolError):
        bus.read_byte(0x60)
    with pytest.raises(FakeProtocolError):
        bus.read_word_data(0x60, 0x0D)


def test_injected_nacks_and_power_cycle() -> None:
    bus, mux, first, _ = rig_of_two()
    bus.write_byte(0x70, 0x01)
    first.fail_next(2)
    for _ in range(2):
        with pytest.raises(OSError):
            bus.read_word_data(0x60, reg.ID)
    assert bus.read_word_data(0x60, reg.ID) == 0x0186
    assert [t.ok for t in bus.log[-3:]] == [False, False, True]
    bus.write_word_data(0x60, reg.PS_CONF1, 0)
    first.power_cycle()
    assert not first.measuring
    mux.power_cycle()
    assert mux.control == 0


def test_transaction_log_is_wire_order_low_byte_first() -> None:
    bus, _, _, _ = rig_of_two()
    bus.write_byte(0x70, 0x02)
    bus.write_word_data(0x60, reg.PS_THDH, 0xABCD)
    assert bus.log == [Transaction('write_byte', 0x70, None, b'\x02'),
                       Transaction('write_word', 0x60, reg.PS_THDH, b'\xcd\xab')]


def test_i2c_bit_counts() -> None:
    # S + addr + data + P; S + addr + cmd + Sr + addr + 2 data + P (9 clocks per byte with ACK).
    assert i2c_bits(Transaction('write_byte', 0x70, None, b'\x01')) == 20
    assert i2c_bits(Transaction('read_word', 0x60, 8, b'\x00\x00')) == 48
    assert i2c_bits(Transaction('write_word', 0x60, 3, b'\x00\x00')) == 38
