"""Register-level fakes of the PCA9685 and the MCP23017 on a fake I2C bus, as the datasheets say.

They exist so the real drivers can be exercised byte for byte without hardware: the ``fake``
backend of the node and the tests use them. What they model (and what the drivers must cope
with): power-up register values, PRE_SCALE writes ignored unless MODE1.SLEEP is set, the PCA9685
auto-increment and its wrap points, ALL_LED_* loading every LED register, reserved bits reading 0,
full-OFF precedence; the MCP23017's power-up IODIR = 0xFF (inputs: nothing driven), OLAT/GPIO,
sequential addressing with roll-over, IOCON mirrored at 0x0A/0x0B. An address with no device, or a
register a chip does not acknowledge, raises OSError(EREMOTEIO) like the Linux i2c-dev driver.

Every transaction is logged (:attr:`FakeI2cBus.transactions`); with ``state_file`` the bus also
writes the devices' state as JSON after each write that changed a register (atomically), so a
test can read what the registers held when a node process ended.
"""

from __future__ import annotations

import dataclasses
import errno
import json
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from gastro_description.registers import mcp4728 as dac
from gastro_description.registers import mcp23017 as mcp
from gastro_description.registers import pca9685 as pca

__all__ = [
    'FakeDevice',
    'FakeI2cBus',
    'FakeMcp23017',
    'FakeMcp4728',
    'FakePca9685',
    'Transaction',
]

#: smbus2 refuses blocks longer than this (I2C_SMBUS_BLOCK_MAX)
SMBUS_BLOCK_MAX = 32


def _nack(address: int, what: str) -> OSError:
    return OSError(errno.EREMOTEIO, f'Remote I/O error (0x{address:02X}: {what})')


class FakeDevice(Protocol):
    """A chip on the fake bus: receives the first byte after the address and the rest."""

    address: int

    def write(self, first: int, data: Sequence[int]) -> None: ...

    def read(self, first: int, length: int) -> list[int]: ...

    def state(self) -> dict[str, Any]: ...


@dataclass(frozen=True)
class Transaction:
    """One bus transaction: ``kind`` is 'write' or 'read'; ``data`` the bytes after ``first``."""

    kind: str
    address: int
    first: int
    data: tuple[int, ...]


class FakePca9685:
    """PCA9685 register file and output logic."""

    def __init__(self, address: int = 0x40) -> None:
        self.address = address
        self.registers = bytearray(256)
        self.blocked_prescale_writes = 0
        self.power_up()

    def power_up(self) -> None:
        """Registers as after power-on reset (datasheet Tables 4-7)."""
        self.registers[:] = bytes(256)
        self.registers[pca.MODE1] = pca.MODE1_POWER_UP
        self.registers[pca.MODE2] = pca.MODE2_POWER_UP
        self.registers[pca.SUBADR1] = 0xE2
        self.registers[pca.SUBADR2] = 0xE4
        self.registers[pca.SUBADR3] = 0xE8
        self.registers[pca.ALLCALLADR] = 0xE0
        for pin in range(pca.LED_COUNT):
            self.registers[pca.led_on_l(pin) + 3] = pca.FULL_BIT
        self.registers[pca.PRE_SCALE] = pca.PRE_SCALE_POWER_UP

    @staticmethod
    def _acknowledged(register: int) -> bool:
        return register <= pca.LED15_OFF_H or register >= pca.ALL_LED_ON_L

    @staticmethod
    def _next(register: int) -> int:
        if register == pca.LED15_OFF_H or register >= pca.PRE_SCALE:
            return pca.MODE1
        return register + 1

    def _auto_increment(self) -> bool:
        return bool(self.registers[pca.MODE1] & pca.MODE1_AI)

    def write(self, first: int, data: Sequence[int]) -> None:
        if not self._acknowledged(first):
            raise _nack(self.address, f'reserved register 0x{first:02X}')
        pointer = first
        for value in data:
            self._store(pointer, value & 0xFF)
            if self._auto_increment():
                pointer = self._next(pointer)

    def read(self, first: int, length: int) -> list[int]:
        if not self._acknowledged(first):
            raise _nack(self.address, f'reserved register 0x{first:02X}')
        pointer = first
        values = []
        for _ in range(length):
            # ALL_LED_* are write registers: they read zero.
            values.append(0 if pca.ALL_LED_ON_L <= pointer <= pca.ALL_LED_OFF_H
                          else self.registers[pointer])
            if self._auto_increment():
                pointer = self._next(pointer)
        return values

    def _store(self, register: int, value: int) -> None:
        regs = self.registers
        if register == pca.MODE1:
            old = regs[pca.MODE1]
            if value & pca.MODE1_SLEEP and not old & pca.MODE1_SLEEP and self._any_running():
                value |= pca.MODE1_RESTART  # set at the end of the PWM cycle it interrupts
            elif value & pca.MODE1_RESTART:
                value &= ~pca.MODE1_RESTART  # writing 1 restarts and clears it
            else:
                value = (value & ~pca.MODE1_RESTART) | (old & pca.MODE1_RESTART)
            regs[pca.MODE1] = value
        elif register == pca.MODE2:
            regs[pca.MODE2] = value & 0x1F  # bits 7:5 reserved
        elif pca.LED0_ON_L <= register <= pca.LED15_OFF_H:
            odd = (register - pca.LED0_ON_L) % 2 == 1
            regs[register] = value & 0x1F if odd else value  # _H bits 7:5 reserved
        elif pca.ALL_LED_ON_L <= register <= pca.ALL_LED_OFF_H:
            offset = register - pca.ALL_LED_ON_L
            masked = value & 0x1F if offset % 2 == 1 else value
            for pin in range(pca.LED_COUNT):
                regs[pca.led_on_l(pin) + offset] = masked
        elif register == pca.PRE_SCALE:
            if regs[pca.MODE1] & pca.MODE1_SLEEP:
                regs[pca.PRE_SCALE] = max(value, pca.PRE_SCALE_MIN)
            else:
                self.blocked_prescale_writes += 1
        else:
            regs[register] = value

    def _any_running(self) -> bool:
        return any(not self.registers[pca.led_on_l(pin) + 3] & pca.FULL_BIT
                   for pin in range(pca.LED_COUNT))

    @property
    def asleep(self) -> bool:
        return bool(self.registers[pca.MODE1] & pca.MODE1_SLEEP)

    @property
    def frequency_hz(self) -> float:
        return pca.OSC_CLOCK_HZ / (pca.PWM_STEPS * (self.registers[pca.PRE_SCALE] + 1))

    def led(self, pin: int) -> tuple[int, int, int, int]:
        """The four LEDn registers of ``pin``."""
        base = pca.led_on_l(pin)
        return tuple(self.registers[base:base + 4])  # type: ignore[return-value]

    def duty(self, pin: int) -> float:
        """Fraction of the period the output is high, as the output stage would produce it."""
        on_l, on_h, off_l, off_h = self.led(pin)
        if off_h & pca.FULL_BIT:
            high = 0.0
        elif on_h & pca.FULL_BIT:
            high = 1.0
        elif self.asleep:
            high = 0.0  # no oscillator: no PWM
        else:
            on = on_l | (on_h & 0x0F) << 8
            off = off_l | (off_h & 0x0F) << 8
            high = ((off - on) % pca.PWM_STEPS) / pca.PWM_STEPS
        if self.registers[pca.MODE2] & pca.MODE2_INVRT:
            high = 1.0 - high
        return high

    def state(self) -> dict[str, Any]:
        return {
            'address': self.address,
            'mode1': self.registers[pca.MODE1],
            'mode2': self.registers[pca.MODE2],
            'prescale': self.registers[pca.PRE_SCALE],
            'frequency_hz': self.frequency_hz,
            'leds': [list(self.led(pin)) for pin in range(pca.LED_COUNT)],
            'duty': [self.duty(pin) for pin in range(pca.LED_COUNT)],
            'blocked_prescale_writes': self.blocked_prescale_writes,
        }


class FakeMcp23017:
    """MCP23017 register file (IOCON.BANK = 0) and pin logic."""

    def __init__(self, address: int = 0x20) -> None:
        self.address = address
        self.registers = bytearray(mcp.LAST_REGISTER + 1)
        #: levels applied from outside to input pins (bit n = pin n)
        self.external_inputs = 0
        #: after each write transaction: (driven mask, levels) - to check for glitches
        self.drive_history: list[tuple[int, int]] = []
        self.power_up()

    def power_up(self) -> None:
        self.registers[:] = bytes(len(self.registers))
        self.registers[mcp.IODIRA] = mcp.IODIR_POWER_UP
        self.registers[mcp.IODIRB] = mcp.IODIR_POWER_UP

    def _next(self, register: int) -> int:
        if self.registers[mcp.IOCON] & mcp.IOCON_SEQOP:
            return register ^ 1  # byte mode, BANK = 0: toggles within the A/B pair
        return 0 if register >= mcp.LAST_REGISTER else register + 1

    def write(self, first: int, data: Sequence[int]) -> None:
        if first > mcp.LAST_REGISTER:
            raise _nack(self.address, f'no register 0x{first:02X}')
        pointer = first
        for value in data:
            self._store(pointer, value & 0xFF)
            pointer = self._next(pointer)
        self.drive_history.append((self.driven_mask, self.pin_levels))

    def read(self, first: int, length: int) -> list[int]:
        if first > mcp.LAST_REGISTER:
            raise _nack(self.address, f'no register 0x{first:02X}')
        pointer = first
        values = []
        for _ in range(length):
            if pointer in (mcp.GPIOA, mcp.GPIOB):
                port = pointer - mcp.GPIOA
                levels = (self.pin_levels >> (8 * port)) & 0xFF
                values.append(levels ^ self.registers[mcp.IPOLA + port])
            else:
                values.append(self.registers[pointer])
            pointer = self._next(pointer)
        return values

    def _store(self, register: int, value: int) -> None:
        if register in (mcp.IOCON, mcp.IOCON_ALIAS):
            if value & mcp.IOCON_BANK:
                raise NotImplementedError('fake MCP23017 models IOCON.BANK = 0 addressing only')
            self.registers[mcp.IOCON] = self.registers[mcp.IOCON_ALIAS] = value & 0xFE
        elif register in (mcp.GPIOA, mcp.GPIOB):
            self.registers[register + (mcp.OLATA - mcp.GPIOA)] = value
        elif register in (mcp.INTFA, mcp.INTFB, mcp.INTCAPA, mcp.INTCAPB):
            pass  # read-only
        else:
            self.registers[register] = value

    def _pair(self, register: int) -> int:
        return self.registers[register] | self.registers[register + 1] << 8

    @property
    def driven_mask(self) -> int:
        """Pins configured as outputs (IODIR bit 0)."""
        return ~self._pair(mcp.IODIRA) & 0xFFFF

    @property
    def pin_levels(self) -> int:
        """Level on every pin: OLAT on outputs, the external level on inputs."""
        driven = self.driven_mask
        return (self._pair(mcp.OLATA) & driven) | (self.external_inputs & ~driven & 0xFFFF)

    def driven_high(self, pin: int) -> bool:
        """True when ``pin`` is an output driven high (energizes its ULN2003A channel)."""
        return bool(self.driven_mask & self.pin_levels & (1 << pin))

    def state(self) -> dict[str, Any]:
        return {
            'address': self.address,
            'iocon': self.registers[mcp.IOCON],
            'iodir': self._pair(mcp.IODIRA),
            'olat': self._pair(mcp.OLATA),
            'driven_mask': self.driven_mask,
            'driven_high': [self.driven_high(pin) for pin in range(mcp.PIN_COUNT)],
        }


@dataclass
class _DacRegister:
    vref_internal: bool = False
    power_down: int = 0
    gain2: bool = False
    code: int = 0


class FakeMcp4728:
    """MCP4728 input registers and EEPROM; LDAC tied low (writes reach VOUT at once).

    Power-up loads the input registers from EEPROM (factory EEPROM: VREF = VDD, gain 1,
    normal mode, code 0). Fast write, multi-write and sequential write are modelled; any other
    command raises NotImplementedError so a driver using it is noticed.
    """

    def __init__(self, address: int = dac.ADDRESS_BASE, *, vdd_v: float = 5.0) -> None:
        self.address = address
        self.vdd_v = vdd_v
        self.eeprom = [_DacRegister() for _ in range(dac.CHANNELS)]
        self.eeprom_writes = 0
        self.power_up()

    def power_up(self) -> None:
        self.input = [dataclasses.replace(register) for register in self.eeprom]

    def write(self, first: int, data: Sequence[int]) -> None:
        payload = [first, *data]
        if first & dac.FAST_WRITE_MASK == dac.FAST_WRITE:
            if len(payload) % 2 or not 2 <= len(payload) <= 2 * dac.CHANNELS:
                raise _nack(self.address, f'fast write of {len(payload)} bytes')
            for channel in range(len(payload) // 2):
                high, low = payload[2 * channel], payload[2 * channel + 1]
                register = self.input[channel]
                register.power_down = high >> 4 & 0x03
                register.code = (high & 0x0F) << 8 | low
            return
        command = first & dac.WRITE_COMMAND_MASK
        if command == dac.MULTI_WRITE:
            if len(payload) % 3:
                raise _nack(self.address, f'multi-write of {len(payload)} bytes')
            for index in range(0, len(payload), 3):
                if payload[index] & dac.WRITE_COMMAND_MASK != dac.MULTI_WRITE:
                    raise _nack(self.address, 'multi-write group without its command bits')
                channel = payload[index] >> 1 & 0x03
                self.input[channel] = self._decode(payload[index + 1], payload[index + 2])
            return
        if command == dac.SEQUENTIAL_WRITE:
            start = first >> 1 & 0x03
            pairs = payload[1:]
            if len(pairs) != 2 * (dac.CHANNELS - start):
                raise _nack(self.address, f'sequential write from channel {start} needs '
                            f'{2 * (dac.CHANNELS - start)} data bytes')
            for offset, channel in enumerate(range(start, dac.CHANNELS)):
                register = self._decode(pairs[2 * offset], pairs[2 * offset + 1])
                self.input[channel] = register
                self.eeprom[channel] = dataclasses.replace(register)
            self.eeprom_writes += 1
            return
        raise NotImplementedError(f'fake MCP4728 does not model command 0x{first:02X}')

    @staticmethod
    def _decode(config: int, low: int) -> _DacRegister:
        return _DacRegister(vref_internal=bool(config & 0x80), power_down=config >> 5 & 0x03,
                            gain2=bool(config & 0x10), code=(config & 0x0F) << 8 | low)

    def read(self, first: int, length: int) -> list[int]:
        raise NotImplementedError('the MCP4728 has no register pointer; the driver never reads')

    def vout(self, channel: int) -> float:
        """Output voltage of channel 0..3 (0 V when powered down: 1k/100k/500k to ground)."""
        register = self.input[channel]
        if register.power_down:
            return 0.0
        if register.vref_internal:
            return dac.INTERNAL_VREF_V * register.code / 4096 * (2 if register.gain2 else 1)
        return self.vdd_v * register.code / 4096

    def state(self) -> dict[str, Any]:
        return {
            'address': self.address,
            'codes': [register.code for register in self.input],
            'vout_v': [self.vout(channel) for channel in range(dac.CHANNELS)],
            'vref_internal': [register.vref_internal for register in self.input],
            'gain2': [register.gain2 for register in self.input],
            'eeprom_codes': [register.code for register in self.eeprom],
        }


class FakeI2cBus:
    """An I2C adapter with fake devices behind it: the smbus2 calls the drivers use."""

    def __init__(self, devices: Iterable[FakeDevice], *,
                 state_file: str | os.PathLike[str] | None = None) -> None:
        self.devices = {device.address: device for device in devices}
        self.transactions: list[Transaction] = []
        self.state_file = Path(state_file) if state_file else None
        self.closed = False
        self._last_dump: str | None = None

    def _device(self, address: int) -> FakeDevice:
        if self.closed:
            raise OSError(errno.EBADF, 'bus is closed')
        device = self.devices.get(address)
        if device is None:
            raise _nack(address, 'no device')
        return device

    def write_byte_data(self, i2c_addr: int, register: int, value: int) -> None:
        self._write(i2c_addr, register, [value])

    def write_i2c_block_data(self, i2c_addr: int, register: int, data: Sequence[int]) -> None:
        if len(data) > SMBUS_BLOCK_MAX:
            raise ValueError(f'Data length cannot exceed {SMBUS_BLOCK_MAX} bytes')
        self._write(i2c_addr, register, list(data))

    def read_byte_data(self, i2c_addr: int, register: int) -> int:
        return self._read(i2c_addr, register, 1)[0]

    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]:
        if not 0 < length <= SMBUS_BLOCK_MAX:
            raise ValueError(f'Desired block length over {SMBUS_BLOCK_MAX} bytes')
        return self._read(i2c_addr, register, length)

    def close(self) -> None:
        self.closed = True

    def _write(self, address: int, first: int, data: list[int]) -> None:
        device = self._device(address)
        device.write(first, data)
        self.transactions.append(Transaction('write', address, first, tuple(data)))
        self.dump_state()

    def _read(self, address: int, first: int, length: int) -> list[int]:
        values = self._device(address).read(first, length)
        self.transactions.append(Transaction('read', address, first, tuple(values)))
        return values

    def writes(self, address: int | None = None) -> list[Transaction]:
        """The write transactions, optionally to one address only."""
        return [t for t in self.transactions
                if t.kind == 'write' and (address is None or t.address == address)]

    def state(self) -> dict[str, Any]:
        return {f'0x{address:02X}': device.state() for address, device in self.devices.items()}

    def dump_state(self) -> None:
        """Write :meth:`state` to ``state_file`` if it changed (write-to-temp, then rename)."""
        if self.state_file is None:
            return
        text = json.dumps(self.state(), sort_keys=True)
        if text == self._last_dump:
            return
        temporary = self.state_file.with_name(self.state_file.name + '.tmp')
        temporary.write_text(text, encoding='utf-8')
        os.replace(temporary, self.state_file)
        self._last_dump = text
