"""MCP23017 driver against the register-level fake; the fake itself against the datasheet."""

from __future__ import annotations

import pytest

from gastro_actuation.i2c import I2cDeviceError
from gastro_actuation.mcp23017 import Mcp23017, pin_mask
from gastro_description.registers import mcp23017 as reg
from gastro_testing.fake_actuation_bus import FakeI2cBus, FakeMcp23017, Transaction

ADDRESS = 0x20
SOLENOIDS = range(7)  # GPA0..GPA6, as in the rig


def test_fake_powers_up_with_every_pin_an_input() -> None:
    chip = FakeMcp23017()
    assert chip.registers[reg.IODIRA] == 0xFF and chip.registers[reg.IODIRB] == 0xFF
    assert all(chip.registers[r] == 0 for r in range(0x02, 0x16))
    assert chip.driven_mask == 0


def test_fake_addressing_gpio_and_olat() -> None:
    chip = FakeMcp23017()
    bus = FakeI2cBus([chip])
    # Sequential mode: past OLATB (0x15) the pointer rolls over to IODIRA.
    assert bus.read_i2c_block_data(ADDRESS, reg.OLATA, 3) == [0, 0, 0xFF]
    # Writing GPIO writes OLAT; an input pin is not driven by its latch.
    bus.write_byte_data(ADDRESS, reg.GPIOA, 0x81)
    assert chip.registers[reg.OLATA] == 0x81 and chip.driven_mask == 0
    bus.write_byte_data(ADDRESS, reg.IODIRA, 0x7F)
    assert chip.driven_high(7) and not chip.driven_high(0)
    assert bus.read_byte_data(ADDRESS, reg.GPIOA) == 0x80
    # Byte mode with BANK = 0 toggles within the A/B pair.
    bus.write_byte_data(ADDRESS, reg.IOCON, reg.IOCON_SEQOP)
    assert chip.registers[reg.IOCON_ALIAS] == reg.IOCON_SEQOP
    assert bus.read_i2c_block_data(ADDRESS, reg.OLATA, 3) == [0x81, 0, 0x81]


def test_configure_writes_the_documented_sequence() -> None:
    chip = FakeMcp23017()
    bus = FakeI2cBus([chip])
    Mcp23017(bus, address=ADDRESS, output_pins=SOLENOIDS).configure(0)
    assert bus.writes() == [
        Transaction('write', ADDRESS, 0x0A, (0x00,)),        # IOCON
        Transaction('write', ADDRESS, 0x14, (0x00, 0x00)),   # OLATA, OLATB
        Transaction('write', ADDRESS, 0x00, (0x80, 0xFF)),   # IODIRA, IODIRB
    ]
    assert chip.driven_mask == 0x7F
    assert not any(chip.driven_high(pin) for pin in range(16))


def test_configure_never_drives_a_stale_latch() -> None:
    chip = FakeMcp23017()
    bus = FakeI2cBus([chip])
    # Latches left high by someone, pins still inputs: making them outputs first would energize.
    bus.write_i2c_block_data(ADDRESS, reg.OLATA, [0xFF, 0xFF])
    chip.drive_history.clear()
    Mcp23017(bus, address=ADDRESS, output_pins=SOLENOIDS).configure(0)
    assert all(driven & levels == 0 for driven, levels in chip.drive_history)


def test_write_levels_bytes_only_on_change_and_only_solenoid_pins() -> None:
    chip = FakeMcp23017()
    bus = FakeI2cBus([chip])
    gpio = Mcp23017(bus, address=ADDRESS, output_pins=SOLENOIDS)
    gpio.configure(0)
    start = len(bus.transactions)
    gpio.write_levels(0b101 | 1 << 12)  # pin 12 is not a solenoid: masked off
    gpio.write_levels(0b101)
    assert bus.transactions[start:] == [Transaction('write', ADDRESS, 0x14, (0x05, 0x00))]
    assert [chip.driven_high(pin) for pin in range(4)] == [True, False, True, False]
    assert not chip.driven_high(12)


def test_pin_mask_and_missing_device() -> None:
    assert pin_mask([0, 8, 15]) == 0x8101
    with pytest.raises(ValueError):
        pin_mask([16])
    gpio = Mcp23017(FakeI2cBus([]), address=ADDRESS, output_pins=SOLENOIDS)
    with pytest.raises(I2cDeviceError, match='MCP23017 at 0x20'):
        gpio.configure(0)
