"""Pure driver (no rclpy) for the TI ADS1115 16-bit ADC: a force channel read over I2C.

Labs that measure the contact force directly put a strain-gauge bridge (behind an
instrumentation amplifier) or a stretchable sensor on an ADS1115. The driver runs single-shot
conversions without blocking: :meth:`Ads1115.start` writes the config with OS = 1, the next
poll finds OS = 1 again (:meth:`Ads1115.ready`) and :meth:`Ads1115.read_volts` reads the result.
Round-robin over several inputs is start, ready, read, start the next.

The chip's registers are big-endian (see :mod:`gastro_description.registers.ads1115`): every
word is byte-swapped around smbus2's low-byte-first word calls. Every OSError from the bus is
re-raised as :class:`AdcError` naming the chip, its address and the operation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gastro_description.registers import ads1115 as reg
from gastro_sensors.drivers import I2CBus, SensorBusError, _describe

__all__ = [
    'AdcConfigurationError',
    'AdcError',
    'AdcInput',
    'Ads1115',
    'config_word',
    'swap_bytes',
    'volts_from_code',
]


class AdcError(SensorBusError):
    """An ADS1115 transaction failed (NACK, timeout, bus error)."""


class AdcConfigurationError(AdcError):
    """A setting the chip does not have, or a config read back differs from the one written."""


def swap_bytes(word: int) -> int:
    """Between a big-endian register value and smbus2's low-byte-first word."""
    return ((word & 0xFF) << 8) | ((word >> 8) & 0xFF)


@dataclass(frozen=True)
class AdcInput:
    """One conversion's settings: the inputs (``'ain1'`` / ``'gnd'``), the range and the rate."""

    positive: str
    negative: str = 'gnd'
    full_scale_v: float = 2.048
    rate_sps: int = 860


def _code_of(table, value, what: str) -> int:
    for code, entry in table.items():
        if entry == value:
            return code
    choices = ', '.join(str(entry) for entry in dict.fromkeys(table.values()))
    raise AdcConfigurationError(f'ADS1115 has no {what} {value!r}: one of {choices}')


def config_word(channel: AdcInput, *, start: bool = True) -> int:
    """The config register for a single-shot conversion of ``channel`` (comparator off)."""
    mux = _code_of(reg.MUX_INPUTS, (channel.positive, channel.negative), 'input pair')
    pga = _code_of(reg.FULL_SCALE_V, channel.full_scale_v, 'full-scale range (V)')
    rate = _code_of(reg.DATA_RATES_SPS, channel.rate_sps, 'data rate (SPS)')
    return ((reg.CONFIG_OS if start else 0) | mux << reg.CONFIG_MUX_SHIFT
            | pga << reg.CONFIG_PGA_SHIFT | reg.CONFIG_MODE_SINGLE
            | rate << reg.CONFIG_DR_SHIFT | reg.CONFIG_COMP_QUE_DISABLE)


def volts_from_code(code: int, full_scale_v: float) -> float:
    """A conversion register value (two's complement) in volts; NaN at either rail (a reading
    beyond the range saturates there and says nothing of how far beyond)."""
    signed = code - 0x10000 if code & 0x8000 else code
    if signed in (0x7FFF, -0x8000):
        return math.nan
    return signed * full_scale_v / 32768.0


class Ads1115:
    """One ADS1115 on ``bus`` at ``address`` (0x48-0x4B)."""

    def __init__(self, bus: I2CBus, address: int = 0x48) -> None:
        if address not in reg.ADDRESSES:
            raise AdcConfigurationError(
                f'ADS1115 address must be one of {", ".join(f"0x{a:02X}" for a in reg.ADDRESSES)}'
                f', got 0x{address:02X}')
        self._bus = bus
        self.address = address
        self._pending: AdcInput | None = None

    def _fail(self, what: str, exc: OSError) -> AdcError:
        return AdcError(f'ADS1115 at 0x{self.address:02X}: {what} failed: {_describe(exc)}')

    def _read(self, register: int, what: str) -> int:
        try:
            return swap_bytes(self._bus.read_word_data(self.address, register))
        except OSError as exc:
            raise self._fail(what, exc) from None

    def _write(self, register: int, value: int, what: str) -> None:
        try:
            self._bus.write_word_data(self.address, register, swap_bytes(value))
        except OSError as exc:
            raise self._fail(what, exc) from None

    def check(self, channel: AdcInput) -> None:
        """Write ``channel``'s config without starting and read it back: the chip is there and
        holds it (the OS bit reads 1, idle, as the datasheet says of a chip not converting)."""
        word = config_word(channel, start=False)
        self._write(reg.CONFIG, word, 'config write')
        back = self._read(reg.CONFIG, 'config read')
        if back != word | reg.CONFIG_OS:
            raise AdcConfigurationError(
                f'ADS1115 at 0x{self.address:02X}: config reads back 0x{back:04X}, wrote '
                f'0x{word:04X} (another chip at this address?)')

    def start(self, channel: AdcInput) -> None:
        """Start one conversion of ``channel``."""
        self._write(reg.CONFIG, config_word(channel), 'conversion start')
        self._pending = channel

    def ready(self) -> bool:
        """Whether the conversion started last is done (OS reads 1)."""
        return bool(self._read(reg.CONFIG, 'status read') & reg.CONFIG_OS)

    def read_volts(self) -> float:
        """The finished conversion in volts (NaN at a rail); refuses when none was started."""
        if self._pending is None:
            raise AdcConfigurationError(f'ADS1115 at 0x{self.address:02X}: no conversion '
                                        'was started')
        code = self._read(reg.CONVERSION, 'conversion read')
        return volts_from_code(code, self._pending.full_scale_v)

    @staticmethod
    def conversion_time_s(channel: AdcInput) -> float:
        """One data period: how long a single-shot conversion takes (the datasheet adds
        about 25 us of wake-up)."""
        return 1.0 / channel.rate_sps + 25e-6
