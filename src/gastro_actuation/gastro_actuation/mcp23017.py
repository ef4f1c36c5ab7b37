"""MCP23017 driver: the solenoid lines through the ULN2003A (pure, smbus2-style bus).

A pin driven high sinks the ULN2003A output and energizes that channel's 24 V solenoid. Only the
configured solenoid pins are ever made outputs; every other pin stays an input (its power-up
state). The driver only writes: ``configure()``, ``write_levels()``.

Register sequence of :meth:`Mcp23017.configure` (IOCON.BANK = 0 addresses):

1. ``IOCON = 0x00``: BANK = 0 addressing, sequential addressing on, push-pull INT (unused).
2. ``OLATA, OLATB = levels`` (one 2-byte sequential write at 0x14): the latch holds the safe
   levels while the pins are still inputs (power-up IODIR = 0xFF), so when they turn into
   outputs they come up de-energized: no solenoid glitch at start.
3. ``IODIRA, IODIRB = ~solenoid mask`` (2-byte write at 0x00).
4. Read back IODIRA/B and OLATA/B; a mismatch is an :class:`I2cDeviceError`.

:meth:`Mcp23017.write_levels` writes ``OLATA, OLATB`` (2 bytes at 0x14) when the levels changed.
Writing OLAT rather than GPIO makes the written value the one read back, independent of pins.
"""

from __future__ import annotations

from collections.abc import Iterable

from gastro_actuation.i2c import I2cBus, I2cDeviceError, write_register
from gastro_description.registers import mcp23017 as reg

__all__ = ['Mcp23017', 'pin_mask']


def pin_mask(pins: Iterable[int]) -> int:
    """16-bit mask (bit n = pin n; 0..7 = GPA0..7, 8..15 = GPB0..7) of ``pins``."""
    mask = 0
    for pin in pins:
        if isinstance(pin, bool) or not isinstance(pin, int) or not 0 <= pin < reg.PIN_COUNT:
            raise ValueError(f'MCP23017 has pins 0..15, not {pin!r}')
        mask |= 1 << pin
    return mask


class Mcp23017:
    """One MCP23017 on an injected bus driving ``output_pins``; levels as a 16-bit mask."""

    def __init__(self, bus: I2cBus, *, address: int = 0x20, output_pins: Iterable[int]) -> None:
        if not 0x03 <= address <= 0x7F:
            raise ValueError(f'not a 7-bit I2C address: {address!r}')
        self._bus = bus
        self.address = address
        self.output_mask = pin_mask(output_pins)
        self._written: int | None = None

    def configure(self, levels: int) -> None:
        """Latch ``levels`` (masked to the output pins), then make the output pins outputs."""
        levels &= self.output_mask
        self._write(reg.IOCON, [0x00])
        self._write(reg.OLATA, [levels & 0xFF, levels >> 8])
        self._written = levels
        iodir = ~self.output_mask & 0xFFFF
        self._write(reg.IODIRA, [iodir & 0xFF, iodir >> 8])
        for register, expected in ((reg.IODIRA, iodir), (reg.OLATA, levels)):
            seen = self._read_pair(register)
            if seen != expected:
                raise I2cDeviceError(
                    'MCP23017', self.address,
                    f'registers 0x{register:02X}/0x{register + 1:02X} read 0x{seen:04X} after '
                    f'writing 0x{expected:04X} (not an MCP23017 in BANK=0 mode?)')

    def write_levels(self, levels: int) -> None:
        """Drive the output pins to ``levels`` (bit n = pin n, 1 = high = energized)."""
        levels &= self.output_mask
        if levels == self._written:
            return
        self._write(reg.OLATA, [levels & 0xFF, levels >> 8])
        self._written = levels

    def _write(self, register: int, data: list[int]) -> None:
        try:
            write_register(self._bus, 'MCP23017', self.address, register, data)
        except I2cDeviceError:
            self._written = None
            raise

    def _read_pair(self, register: int) -> int:
        try:
            low, high = self._bus.read_i2c_block_data(self.address, register, 2)
        except (OSError, ValueError) as exc:
            raise I2cDeviceError('MCP23017', self.address,
                                 f'read of 0x{register:02X} failed ({exc})') from exc
        return low | (high << 8)
