"""PCA9685 driver against the register-level fake; the fake itself against the datasheet."""

from __future__ import annotations

import pytest

from gastro_actuation.i2c import I2cDeviceError
from gastro_actuation.pca9685 import (
    Pca9685,
    PwmFrequencyError,
    frequency_for_prescale,
    led_bytes,
    prescale_for_frequency,
)
from gastro_description.registers import pca9685 as reg
from gastro_testing.fake_actuation_bus import FakeI2cBus, FakeMcp23017, FakePca9685, Transaction

ADDRESS = 0x40


def make(frequency_hz: float = 1000.0):
    chip = FakePca9685(ADDRESS)
    bus = FakeI2cBus([chip])
    delays: list[float] = []
    driver = Pca9685(bus, address=ADDRESS, frequency_hz=frequency_hz, delay=delays.append)
    return chip, bus, driver, delays


def test_fake_powers_up_as_the_datasheet_says() -> None:
    chip = FakePca9685()
    assert chip.registers[0x00] == 0x11  # MODE1: SLEEP | ALLCALL
    assert chip.registers[0x01] == 0x04  # MODE2: OUTDRV
    assert chip.registers[0xFE] == 0x1E  # PRE_SCALE: 200 Hz
    for pin in range(16):
        assert chip.led(pin) == (0, 0, 0, 0x10)  # LEDn full OFF
        assert chip.duty(pin) == 0.0


def test_prescale_formula_reproduces_the_datasheet_values() -> None:
    # Datasheet: 0x1E is the 200 Hz default, 0x03 the 1526 Hz maximum, 0xFF the 24 Hz minimum.
    assert prescale_for_frequency(200.0) == 0x1E
    assert prescale_for_frequency(1526.0) == 0x03
    assert prescale_for_frequency(23.85) == 0xFF  # 25e6 / (4096 * 256) = 23.84 Hz
    # The rig's 1 kHz: 25e6 / (4096 * 1000) = 6.10 -> 6 - 1 = 5 -> 25e6 / (4096 * 6) Hz.
    assert prescale_for_frequency(1000.0) == 5
    assert frequency_for_prescale(5) == pytest.approx(25e6 / (4096 * 6))
    for bad in (2000.0, 10.0, 0.0, float('nan')):
        with pytest.raises(PwmFrequencyError):
            prescale_for_frequency(bad)


def test_fake_blocks_prescale_writes_while_awake() -> None:
    chip = FakePca9685()
    bus = FakeI2cBus([chip])
    bus.write_byte_data(ADDRESS, reg.MODE1, 0x00)  # wake
    bus.write_byte_data(ADDRESS, reg.PRE_SCALE, 0x05)
    assert chip.registers[reg.PRE_SCALE] == 0x1E
    assert chip.blocked_prescale_writes == 1
    bus.write_byte_data(ADDRESS, reg.MODE1, reg.MODE1_SLEEP)
    bus.write_byte_data(ADDRESS, reg.PRE_SCALE, 0x05)
    assert chip.registers[reg.PRE_SCALE] == 0x05


def test_fake_auto_increment_and_its_wrap_points() -> None:
    chip = FakePca9685()
    bus = FakeI2cBus([chip])
    # Without AI every byte lands in the same register.
    bus.write_i2c_block_data(ADDRESS, reg.LED0_ON_L, [1, 2, 3, 4])
    assert chip.led(0) == (4, 0, 0, 0x10)
    bus.write_byte_data(ADDRESS, reg.MODE1, reg.MODE1_AI | reg.MODE1_SLEEP)
    # Past LED15_OFF_H (0x45) the pointer returns to MODE1.
    assert bus.read_i2c_block_data(ADDRESS, 0x44, 4) == [0, 0x10, 0x30, 0x04]
    # Reserved bits of the _H registers read 0; ALL_LED writes load every LED and read 0.
    bus.write_i2c_block_data(ADDRESS, reg.ALL_LED_ON_L, [0x11, 0xFF, 0x22, 0xF3])
    assert all(chip.led(pin) == (0x11, 0x1F, 0x22, 0x13) for pin in range(16))
    assert bus.read_i2c_block_data(ADDRESS, reg.ALL_LED_ON_L, 4) == [0, 0, 0, 0]
    # Full OFF takes precedence over full ON.
    assert chip.duty(3) == 0.0
    with pytest.raises(OSError):
        bus.write_byte_data(ADDRESS, 0x50, 0)  # reserved: not acknowledged


def test_configure_writes_the_documented_sequence() -> None:
    chip, bus, driver, delays = make(1000.0)
    driver.configure()
    assert bus.writes() == [
        Transaction('write', ADDRESS, 0xFD, (0x10,)),  # ALL_LED_OFF_H: full OFF first
        Transaction('write', ADDRESS, 0x00, (0x30,)),  # MODE1: SLEEP | AI
        Transaction('write', ADDRESS, 0xFE, (5,)),     # PRE_SCALE
        Transaction('write', ADDRESS, 0x01, (0x04,)),  # MODE2: OUTDRV
        Transaction('write', ADDRESS, 0x00, (0x20,)),  # MODE1: AI, awake
    ]
    assert delays == [500e-6]
    assert chip.registers[reg.MODE1] == 0x20
    assert chip.registers[reg.PRE_SCALE] == 5
    assert chip.blocked_prescale_writes == 0
    assert chip.frequency_hz == pytest.approx(1017.25, abs=0.01)


def test_configure_takes_over_a_chip_left_running() -> None:
    chip, bus, driver, _ = make(1000.0)
    # A previous process left it awake at 200 Hz with outputs on.
    bus.write_byte_data(ADDRESS, reg.MODE1, reg.MODE1_AI)
    bus.write_i2c_block_data(ADDRESS, reg.LED0_ON_L, [0, 0, 0x00, 0x08])
    assert chip.duty(0) == 0.5
    driver.configure()
    assert chip.registers[reg.PRE_SCALE] == 5  # SLEEP came before PRE_SCALE
    assert chip.duty(0) == 0.0
    # Outputs were off before sleeping: no RESTART pending.
    assert not chip.registers[reg.MODE1] & reg.MODE1_RESTART


def test_write_counts_bytes_and_duty() -> None:
    chip, bus, driver, _ = make()
    driver.configure()
    start = len(bus.transactions)
    driver.write_counts({0: 1229, 1: 4096, 2: 1, 7: 2048})
    assert bus.transactions[start:] == [
        Transaction('write', ADDRESS, 0x06, (0, 0, 0xCD, 0x04, 0, 0x10, 0, 0, 0, 0, 0x01, 0x00)),
        Transaction('write', ADDRESS, 0x22, (0, 0, 0x00, 0x08)),
    ]
    assert chip.duty(0) == pytest.approx(1229 / 4096)
    assert (chip.duty(1), chip.duty(2), chip.duty(7)) == (1.0, 1 / 4096, 0.5)
    # Unchanged values are not written again; 0 is full OFF.
    driver.write_counts({0: 1229, 2: 0, 7: 2048})
    assert bus.transactions[start + 2:] == [Transaction('write', ADDRESS, 0x0E, (0, 0, 0, 0x10))]
    assert chip.duty(2) == 0.0


def test_block_writes_stay_within_smbus_limits() -> None:
    chip, bus, driver, _ = make()
    driver.configure()
    start = len(bus.transactions)
    driver.write_counts({pin: 100 + pin for pin in range(14)})
    blocks = bus.transactions[start:]
    assert [len(t.data) for t in blocks] == [32, 24]
    assert [chip.duty(pin) * 4096 for pin in range(14)] == pytest.approx(
        [100 + pin for pin in range(14)])


def test_all_off_is_one_byte_and_beats_full_on() -> None:
    chip, bus, driver, _ = make()
    driver.configure()
    driver.write_counts({0: 4096, 5: 3000})
    start = len(bus.transactions)
    driver.all_off()
    assert bus.transactions[start:] == [Transaction('write', ADDRESS, 0xFD, (0x10,))]
    assert all(chip.duty(pin) == 0.0 for pin in range(16))
    # The driver knows they are off: setting pin 5 again writes it.
    driver.write_counts({5: 3000})
    assert chip.duty(5) == pytest.approx(3000 / 4096)


def test_led_bytes_refuses_out_of_range() -> None:
    for bad in (-1, 4097, 1.5, True):
        with pytest.raises(ValueError):
            led_bytes(bad)


def test_missing_or_wrong_chip_is_a_named_error() -> None:
    driver = Pca9685(FakeI2cBus([]), address=ADDRESS, frequency_hz=1000.0, delay=lambda s: None)
    with pytest.raises(I2cDeviceError, match='PCA9685 at 0x40'):
        driver.configure()
    # An MCP23017 strapped to 0x40 does not acknowledge register 0xFD.
    wrong = Pca9685(FakeI2cBus([FakeMcp23017(ADDRESS)]), address=ADDRESS, frequency_hz=1000.0,
                    delay=lambda s: None)
    with pytest.raises(I2cDeviceError, match='0xFD'):
        wrong.configure()
