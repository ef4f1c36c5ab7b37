"""Pure drivers (no rclpy) for the TCA9548A I2C multiplexer and the VCNL4040 proximity sensor.

Both talk to an injected bus object with smbus2's interface (``smbus2.SMBus`` on a real board,
:class:`gastro_testing.fake_sensor_bus.FakeI2CBus` in tests). Only four SMBus calls are used:

* TCA9548A: ``write_byte(mux, mask)`` selects (bit n = channel n), ``read_byte(mux)`` reads the
  control register back; ``write_byte(mux, 0x00)`` deselects everything.
* VCNL4040: ``read_word_data(0x60, code)`` / ``write_word_data(0x60, code, word)``: SMBus word
  protocol, low data byte first on the wire (smbus2 and Linux i2c-dev keep that order, so the
  integer is the register value with no byte swapping).

Every OSError from the bus (NACK: EREMOTEIO / ENXIO, timeouts: ETIMEDOUT, EIO) is re-raised as an
error of this module naming the chip, the address and the operation.
"""

from __future__ import annotations

import errno
import os
import re
from typing import Protocol

from gastro_description.registers import vcnl4040_tca9548a as reg
from gastro_description.rig import Vcnl4040Config

__all__ = [
    'BusOpenError',
    'I2CBus',
    'MuxError',
    'SensorBusError',
    'SensorConfigurationError',
    'SensorError',
    'SensorIdentityError',
    'Tca9548a',
    'Vcnl4040',
    'encode_ps_words',
    'open_bus',
    'parse_bus_spec',
    'ps_sample_period_s',
]


class I2CBus(Protocol):
    """The part of ``smbus2.SMBus`` the drivers use."""

    def read_byte(self, i2c_addr: int, force: bool | None = None) -> int: ...

    def write_byte(self, i2c_addr: int, value: int, force: bool | None = None) -> None: ...

    def read_word_data(self, i2c_addr: int, register: int, force: bool | None = None) -> int: ...

    def write_word_data(self, i2c_addr: int, register: int, value: int,
                        force: bool | None = None) -> None: ...

    def close(self) -> None: ...


class SensorBusError(Exception):
    """Base of every error the I2C drivers raise."""


class BusOpenError(SensorBusError):
    """The I2C bus named by the ``bus`` setting cannot be opened."""


class MuxError(SensorBusError):
    """The TCA9548A did not answer, or its control register does not hold what was written."""


class SensorError(SensorBusError):
    """A VCNL4040 transaction failed (NACK, timeout, bus error)."""


class SensorIdentityError(SensorError):
    """The device answering at the sensor address is not a VCNL4040 (ID word mismatch)."""


class SensorConfigurationError(SensorError):
    """A configuration word read back differs from what was written."""


def _describe(exc: OSError) -> str:
    if exc.errno is not None:
        return f'[Errno {exc.errno}] {exc.strerror or os.strerror(exc.errno)}'
    return str(exc) or type(exc).__name__


_BUS_NUMBER = re.compile(r'^\d+$')
_BUS_PATH = re.compile(r'^/dev/i2c-(\d+)$')


def parse_bus_spec(spec: str | int) -> int | str:
    """``1`` / ``'1'`` -> 1, ``'/dev/i2c-1'`` -> ``'/dev/i2c-1'``; anything else is refused."""
    if isinstance(spec, int) and not isinstance(spec, bool):
        if spec < 0:
            raise BusOpenError(f'I2C bus number must be >= 0, got {spec}')
        return spec
    text = str(spec).strip()
    if _BUS_NUMBER.match(text):
        return int(text)
    if _BUS_PATH.match(text):
        return text
    raise BusOpenError(f"I2C bus must be a bus number (1) or a device path (/dev/i2c-1), "
                       f"got {spec!r}")


def open_bus(spec: str | int) -> I2CBus:
    """Open a real I2C bus with smbus2."""
    target = parse_bus_spec(spec)
    name = target if isinstance(target, str) else f'/dev/i2c-{target}'
    try:
        from smbus2 import SMBus
    except ImportError as exc:  # pragma: no cover - smbus2 is a declared dependency
        raise BusOpenError(f'smbus2 is not installed ({exc})') from None
    try:
        return SMBus(target)
    except OSError as exc:
        hint = ''
        if exc.errno == errno.ENOENT:
            hint = ' (is I2C enabled? see the gastro_sensors README)'
        elif exc.errno == errno.EACCES:
            hint = ' (add the user to the i2c group)'
        raise BusOpenError(f'cannot open I2C bus {name}: {_describe(exc)}{hint}') from None


def encode_ps_words(config: Vcnl4040Config) -> tuple[int, int]:
    """(PS_CONF1/PS_CONF2 word, PS_CONF3/PS_MS word) for ``config``, proximity sensor on.

    Interrupts, active force mode, smart persistence, sunlight cancellation and the logic
    output stay off (the node polls); reserved bits keep their 0 defaults as the datasheet asks.
    """
    led_ma = int(round(config.led_current_a * 1000.0))
    if led_ma not in reg.LED_I_CODES:
        raise ValueError(f'LED current {config.led_current_a} A is not one of the VCNL4040 '
                         f'currents {sorted(reg.LED_I_CODES)} mA')
    conf1 = (reg.place(reg.PS_IT, reg.PS_IT_CODES[config.integration_time])
             | reg.place(reg.PS_PERS, reg.PS_PERS_CODES[config.persistence])
             | reg.place(reg.PS_DUTY, reg.PS_DUTY_CODES[config.duty])
             | (reg.PS_HD if config.high_resolution else 0))
    conf3 = (reg.place(reg.PS_MPS, reg.PS_MPS_CODES[config.multi_pulse])
             | reg.place(reg.LED_I, reg.LED_I_CODES[led_ma]))
    return conf1, conf3


def ps_sample_period_s(config: Vcnl4040Config) -> float:
    """How often the sensor produces a new PS_Data value: ~ integration time x duty denominator."""
    return reg.PS_1T_S * reg.PS_IT_FACTORS[config.integration_time] * config.duty


class Tca9548a:
    """One TCA9548A: select exactly one downstream channel at a time (every sensor is at 0x60)."""

    def __init__(self, bus: I2CBus, *, address: int = 0x70, verify: bool = True) -> None:
        if address not in reg.TCA9548A_ADDRESSES:
            raise ValueError(f'TCA9548A address must be 0x70..0x77, got 0x{address:02X}')
        self._bus = bus
        self.address = address
        self.verify = verify
        self._selected: int | None = None

    @property
    def selected_port(self) -> int | None:
        """The port last selected successfully (None: deselected or unknown)."""
        return self._selected

    def _write_control(self, mask: int, what: str) -> None:
        self._selected = None
        try:
            self._bus.write_byte(self.address, mask)
        except OSError as exc:
            raise MuxError(f'TCA9548A at 0x{self.address:02X}: {what} (write 0x{mask:02X}) '
                           f'failed: {_describe(exc)}') from exc
        if self.verify:
            readback = self.read_control()
            if readback != mask:
                raise MuxError(f'TCA9548A at 0x{self.address:02X}: {what}: control register '
                               f'reads 0x{readback:02X} after writing 0x{mask:02X}')

    def read_control(self) -> int:
        """The control register (bit n set: channel n enabled)."""
        try:
            return self._bus.read_byte(self.address) & 0xFF
        except OSError as exc:
            raise MuxError(f'TCA9548A at 0x{self.address:02X}: read control register failed: '
                           f'{_describe(exc)}') from exc

    def select(self, port: int) -> None:
        """Enable channel ``port`` only."""
        if not 0 <= port < reg.TCA9548A_CHANNELS:
            raise ValueError(f'TCA9548A port must be 0..7, got {port}')
        self._write_control(1 << port, f'select port {port}')
        self._selected = port

    def deselect(self) -> None:
        """Disable every channel."""
        self._write_control(reg.TCA9548A_DESELECT_ALL, 'deselect all')

    def reinitialise(self) -> None:
        """Bring a mux that stopped answering (or holds a wrong mask) back to all-deselected."""
        self.deselect()


class Vcnl4040:
    """One VCNL4040 proximity sensor (the caller selects its mux channel first)."""

    def __init__(self, bus: I2CBus, config: Vcnl4040Config, *,
                 address: int = reg.VCNL4040_ADDRESS) -> None:
        self._bus = bus
        self.config = config
        self.address = address
        self.ps_conf1_word, self.ps_conf3_word = encode_ps_words(config)
        self.counts_mask = 0xFFFF if config.high_resolution else 0x0FFF

    def _read(self, code: int, name: str) -> int:
        try:
            return self._bus.read_word_data(self.address, code) & 0xFFFF
        except OSError as exc:
            raise SensorError(f'VCNL4040 at 0x{self.address:02X}: read {name} (0x{code:02X}) '
                              f'failed: {_describe(exc)}') from exc

    def _write(self, code: int, name: str, word: int) -> None:
        try:
            self._bus.write_word_data(self.address, code, word)
        except OSError as exc:
            raise SensorError(f'VCNL4040 at 0x{self.address:02X}: write {name} (0x{code:02X}) '
                              f'= 0x{word:04X} failed: {_describe(exc)}') from exc

    def read_id(self) -> int:
        """The ID word (0x0186 for a VCNL4040 at 0x60)."""
        return self._read(reg.ID, 'ID')

    def check_id(self) -> None:
        """Raise :class:`SensorIdentityError` unless the device is a VCNL4040."""
        device_id = self.read_id()
        if device_id != reg.ID_DEVICE_ID:
            raise SensorIdentityError(
                f'device at 0x{self.address:02X} has ID 0x{device_id:04X}, expected '
                f'0x{reg.ID_DEVICE_ID:04X} (VCNL4040)')

    def configure(self) -> None:
        """Write PS_CONF1..3 and PS_MS (this clears PS_SD: the sensor starts measuring), verify."""
        self._write(reg.PS_CONF1, 'PS_CONF1/PS_CONF2', self.ps_conf1_word)
        self._write(reg.PS_CONF3, 'PS_CONF3/PS_MS', self.ps_conf3_word)
        for code, name, expected in ((reg.PS_CONF1, 'PS_CONF1/PS_CONF2', self.ps_conf1_word),
                                     (reg.PS_CONF3, 'PS_CONF3/PS_MS', self.ps_conf3_word)):
            readback = self._read(code, name)
            if readback != expected:
                raise SensorConfigurationError(
                    f'VCNL4040 at 0x{self.address:02X}: {name} reads 0x{readback:04X} after '
                    f'writing 0x{expected:04X}')

    def initialise(self) -> None:
        """Check the ID, then configure and power on the proximity sensor."""
        self.check_id()
        self.configure()

    def is_measuring(self) -> bool:
        """False when PS_SD is set (power-up default: the sensor lost its configuration)."""
        return not self._read(reg.PS_CONF1, 'PS_CONF1/PS_CONF2') & reg.PS_SD

    def read_counts(self) -> int:
        """PS_Data: the latest proximity counts (12 or 16 bits)."""
        return self._read(reg.PS_DATA, 'PS_Data') & self.counts_mask

    def shutdown(self) -> None:
        """Set PS_SD (the IRED stops pulsing), keeping the rest of the configuration."""
        self._write(reg.PS_CONF1, 'PS_CONF1/PS_CONF2', self.ps_conf1_word | reg.PS_SD)
