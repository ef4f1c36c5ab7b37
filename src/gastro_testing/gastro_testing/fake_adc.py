"""A register-level fake TI ADS1115 for :class:`gastro_testing.fake_sensor_bus.FakeI2CBus`.

It models the chip as its datasheet (SBAS444, see :mod:`gastro_description.registers.ads1115`)
describes it, in wire bytes: a word written is taken most significant byte first, a word read
goes out most significant byte first, so a driver that forgets to swap around smbus2's
low-byte-first word calls reads garbage here as it would on the chip.

* Registers: conversion (read-only), config (power-up 0x8583), Lo_thresh (0x8000), Hi_thresh
  (0x7FFF). A pointer value beyond 0x03 is a protocol error.
* Single-shot conversions: writing the config with OS = 1 while idle starts one; the config's OS
  bit then reads 0 for one data period (1 / DR, plus 25 us of wake-up) and 1 after it, when the
  conversion register holds the result. Given no ``clock``, a conversion finishes at once.
  Writing OS = 1 during a conversion does not restart it.
* The result: ``(V(positive) - V(negative)) / FSR * 32768`` rounded, clipped to 0x7FFF /
  0x8000, as two's complement; the input voltages are settable (or functions of the clock's
  time), the inputs and the range are the config's MUX and PGA at the conversion's start.
* Continuous mode (MODE = 0) is not modelled and refused loudly (:class:`FakeProtocolError`):
  gastro's driver runs single-shot conversions only.
* Faults as every fake chip: ``responsive = False`` and ``fail_next(n)`` NACK.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from gastro_description.registers import ads1115 as reg
from gastro_testing.fake_sensor_bus import FakeProtocolError, _FakeChip

__all__ = ['FakeAds1115']

_WAKE_UP_S = 25e-6


class FakeAds1115(_FakeChip):
    """An ADS1115's four registers and its single-shot converter."""

    def __init__(self, *, address: int = 0x48, clock: Callable[[], float] | None = None) -> None:
        super().__init__(address)
        self.clock = clock
        #: volts per input ('ain0'..'ain3'); a callable takes the clock's time
        self.inputs: dict[str, float | Callable[[float], float]] = {
            'ain0': 0.0, 'ain1': 0.0, 'ain2': 0.0, 'ain3': 0.0}
        self.conversions = 0
        self.power_cycle()

    def power_cycle(self) -> None:
        self.registers = {reg.CONVERSION: 0x0000, reg.CONFIG: reg.CONFIG_DEFAULT & ~reg.CONFIG_OS,
                          reg.LO_THRESH: reg.LO_THRESH_DEFAULT,
                          reg.HI_THRESH: reg.HI_THRESH_DEFAULT}
        self._done_at_s: float | None = None
        self._pending_code: int | None = None

    # --- the converter ------------------------------------------------------------------
    def _now(self) -> float:
        return self.clock() if self.clock is not None else 0.0

    def _volts(self, name: str, now_s: float) -> float:
        if name == 'gnd':
            return 0.0
        value = self.inputs[name]
        return float(value(now_s) if callable(value) else value)

    def _convert(self, config: int, now_s: float) -> int:
        positive, negative = reg.MUX_INPUTS[(config & reg.CONFIG_MUX_MASK) >> reg.CONFIG_MUX_SHIFT]
        full_scale = reg.FULL_SCALE_V[(config & reg.CONFIG_PGA_MASK) >> reg.CONFIG_PGA_SHIFT]
        volts = self._volts(positive, now_s) - self._volts(negative, now_s)
        code = round(volts / full_scale * 32768.0) if math.isfinite(volts) else 0x7FFF
        code = min(max(code, -0x8000), 0x7FFF)
        return code & 0xFFFF

    def _settle(self) -> None:
        """Finish a running conversion whose data period is over."""
        if self._done_at_s is not None and self._now() >= self._done_at_s:
            self.registers[reg.CONVERSION] = self._pending_code
            self._done_at_s = None
            self._pending_code = None
            self.conversions += 1

    @property
    def converting(self) -> bool:
        self._settle()
        return self._done_at_s is not None

    # --- the register file, in wire bytes -------------------------------------------------
    @staticmethod
    def _check_pointer(pointer: int) -> None:
        if pointer not in (reg.CONVERSION, reg.CONFIG, reg.LO_THRESH, reg.HI_THRESH):
            raise FakeProtocolError(f'ADS1115 has no register at pointer 0x{pointer:02X}')

    def write_word(self, command: int, word: int) -> None:
        self._check_pointer(command)
        # smbus2 puts the low byte of ``word`` on the wire first; the chip reads MSB first
        value = int.from_bytes((word & 0xFFFF).to_bytes(2, 'little'), 'big')
        if command == reg.CONVERSION:
            return                                   # read-only: the chip ignores the write
        if command != reg.CONFIG:
            self.registers[command] = value
            return
        if not value & reg.CONFIG_MODE_SINGLE:
            raise FakeProtocolError('ADS1115 continuous mode (MODE = 0) is not modelled')
        self._settle()
        # OS is a command bit, not stored: the register keeps the rest
        self.registers[reg.CONFIG] = value & ~reg.CONFIG_OS & 0xFFFF
        if value & reg.CONFIG_OS and self._done_at_s is None:
            now = self._now()
            rate = reg.DATA_RATES_SPS[(value & reg.CONFIG_DR_MASK) >> reg.CONFIG_DR_SHIFT]
            self._pending_code = self._convert(value, now)
            self._done_at_s = now + 1.0 / rate + _WAKE_UP_S
            if self.clock is None:
                self._done_at_s = now
            self._settle()

    def read_word(self, command: int) -> int:
        self._check_pointer(command)
        self._settle()
        value = self.registers[command]
        if command == reg.CONFIG:
            value |= 0 if self._done_at_s is not None else reg.CONFIG_OS
        # the chip sends MSB first; smbus2 reads the first byte as the low one
        return int.from_bytes(value.to_bytes(2, 'big'), 'little')

    def write_byte(self, value: int) -> None:
        # a one-byte write sets the address pointer only
        self._check_pointer(value)

    def read_byte(self) -> int:
        raise FakeProtocolError('ADS1115 registers are 16-bit: read them with read_word_data')
