"""The I2C bus as the drivers see it: the part of smbus2.SMBus they use, and its errors.

Drivers take the bus injected, so the same driver code runs on ``/dev/i2c-N`` (smbus2) and on the
register-level fakes in :mod:`gastro_testing.fake_actuation_bus`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

__all__ = ['I2cBus', 'I2cDeviceError', 'open_bus', 'parse_bus_spec', 'write_register']


class I2cBus(Protocol):
    """What the drivers call on a bus (the signatures of ``smbus2.SMBus``)."""

    def write_byte_data(self, i2c_addr: int, register: int, value: int) -> None: ...

    def read_byte_data(self, i2c_addr: int, register: int) -> int: ...

    def write_i2c_block_data(self, i2c_addr: int, register: int, data: Sequence[int]) -> None: ...

    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]: ...

    def close(self) -> None: ...


class I2cDeviceError(OSError):
    """A chip did not answer, or answered something it should not: names the chip and address."""

    def __init__(self, device: str, address: int, problem: str) -> None:
        self.device = device
        self.address = address
        self.problem = problem
        super().__init__(f'{device} at 0x{address:02X}: {problem}')


def write_register(bus: I2cBus, device: str, address: int, register: int,
                   data: Sequence[int]) -> None:
    """Write one byte (SMBus write byte) or a block (auto-increment) starting at ``register``.

    An OSError from the bus becomes an :class:`I2cDeviceError` naming the chip and register.
    """
    try:
        if len(data) == 1:
            bus.write_byte_data(address, register, data[0])
        else:
            bus.write_i2c_block_data(address, register, list(data))
    except OSError as exc:
        raise I2cDeviceError(device, address,
                             f'write to 0x{register:02X} failed ({exc})') from exc


def parse_bus_spec(spec: str | int) -> int:
    """``/dev/i2c-1``, ``'1'`` or ``1`` -> 1; anything else raises ValueError."""
    if isinstance(spec, bool):
        raise ValueError(f'not an I2C bus: {spec!r}')
    if isinstance(spec, int):
        number = spec
    else:
        text = spec.strip()
        if text.startswith('/dev/i2c-'):
            text = text[len('/dev/i2c-'):]
        if not text.isdigit():
            raise ValueError(f"not an I2C bus: {spec!r} (expected '/dev/i2c-N' or N)")
        number = int(text)
    if number < 0:
        raise ValueError(f'not an I2C bus: {spec!r}')
    return number


def open_bus(spec: str | int) -> I2cBus:
    """Open a Linux I2C adapter with smbus2; raises OSError when it cannot be opened."""
    from smbus2 import SMBus  # imported here so the fakes and tests do not need the module
    return SMBus(parse_bus_spec(spec))
