"""MCP4728 driver: regulator command voltages from 12-bit DACs (pure, smbus2-style bus).

The alternative to PWM + RC filter: each DAC output drives an op-amp whose gain brings the DAC
full scale (4.096 V with the internal reference at gain 2) to the rig's ``output_full_scale_v``.
LDAC is tied low, so an input register write is the output at once. The driver only writes.

* :meth:`Mcp4728.configure`: one multi-write transaction for channels A..D with code 0,
  VREF/gain as configured, normal mode (PD = 00), UDAC = 0:
  ``[0x40|0<<1, V|G|0x0, 0x00, 0x42, ..., 0x44, ..., 0x46, ...]``.
* :meth:`Mcp4728.write_codes`: when any code changed, one fast write of all four channels
  (8 bytes): ``[D11..8 of A, D7..0 of A, ..., D7..0 of D]`` with PD = 00.
* :meth:`Mcp4728.store_zero_at_power_up`: sequential write of zeros into the input registers
  and the EEPROM, so the outputs come up at 0 V after a power cycle. Commissioning step, run once
  per chip (EEPROM endurance), not at every start.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from gastro_actuation.i2c import I2cBus, I2cDeviceError
from gastro_description.registers import mcp4728 as reg

__all__ = ['Mcp4728', 'Mcp4728Bank', 'VREF_CHOICES']

VREF_CHOICES = ('internal', 'vdd')


class Mcp4728:
    """One MCP4728 on an injected bus; channels 0..3 = A..D, codes 0..4095."""

    def __init__(self, bus: I2cBus, *, address: int = reg.ADDRESS_BASE, vref: str = 'internal',
                 gain: int = 2) -> None:
        if not reg.ADDRESS_BASE <= address <= reg.ADDRESS_BASE + 7:
            raise ValueError(f'MCP4728 addresses are 0x60..0x67, not {address!r}')
        if vref not in VREF_CHOICES:
            raise ValueError(f'vref must be one of {VREF_CHOICES}, got {vref!r}')
        if gain not in (1, 2) or (vref == 'vdd' and gain != 1):
            raise ValueError(f'gain must be 1 or 2 (2 only with the internal reference), '
                             f'got {gain!r} with vref {vref!r}')
        self._bus = bus
        self.address = address
        self.vref = vref
        self.gain = gain
        self._codes: list[int] | None = None

    def _config_bits(self) -> int:
        """VREF PD1 PD0 Gx in bits 7..4 of the second byte of a multi/sequential write."""
        return (0x80 if self.vref == 'internal' else 0) | (0x10 if self.gain == 2 else 0)

    def configure(self) -> None:
        """Every channel to code 0 with the configured reference and gain."""
        data: list[int] = []
        for channel in range(reg.CHANNELS):
            data += [reg.MULTI_WRITE | channel << 1, self._config_bits(), 0x00]
        self._write(data)
        self._codes = [0] * reg.CHANNELS

    def write_codes(self, codes: Mapping[int, int]) -> None:
        """Set channels (0..3) to codes (0..4095); all four are written if any changed."""
        current = list(self._codes) if self._codes is not None else [0] * reg.CHANNELS
        for channel, code in codes.items():
            if not 0 <= channel < reg.CHANNELS:
                raise ValueError(f'MCP4728 has channels 0..3, not {channel!r}')
            if isinstance(code, bool) or not isinstance(code, int) or \
                    not 0 <= code <= reg.CODE_MAX:
                raise ValueError(f'DAC code must be an integer 0..4095, got {code!r}')
            current[channel] = code
        if current == self._codes:
            return
        self._fast_write(current)

    def all_off(self) -> None:
        """Every channel to code 0 (0 V), one fast write."""
        self._fast_write([0] * reg.CHANNELS)

    def store_zero_at_power_up(self) -> None:
        """Zeros into input registers and EEPROM (sequential write from channel A)."""
        data = [reg.SEQUENTIAL_WRITE]
        for _ in range(reg.CHANNELS):
            data += [self._config_bits(), 0x00]
        self._write(data)
        self._codes = [0] * reg.CHANNELS

    def _fast_write(self, codes: Sequence[int]) -> None:
        data = [byte for code in codes for byte in (code >> 8 & 0x0F, code & 0xFF)]
        self._write(data)
        self._codes = list(codes)

    def _write(self, data: list[int]) -> None:
        try:
            self._bus.write_i2c_block_data(self.address, data[0], data[1:])
        except OSError as exc:
            self._codes = None
            raise I2cDeviceError('MCP4728', self.address,
                                 f'command 0x{data[0]:02X} failed ({exc})') from exc


class Mcp4728Bank:
    """Several MCP4728s as one set of regulator outputs: pin n -> chip n // 4, channel n % 4.

    Same interface as :class:`~gastro_actuation.pca9685.Pca9685` for the backend: counts are in
    4096ths of full scale; 4096 (full ON on the PWM chip) becomes the DAC's top code 4095.
    """

    def __init__(self, bus: I2cBus, *, addresses: Sequence[int], vref: str = 'internal',
                 gain: int = 2) -> None:
        self.chips = [Mcp4728(bus, address=address, vref=vref, gain=gain)
                      for address in addresses]
        self.addresses = tuple(addresses)

    def configure(self) -> None:
        for chip in self.chips:
            chip.configure()

    def write_counts(self, counts_by_pin: Mapping[int, int]) -> None:
        per_chip: dict[int, dict[int, int]] = {}
        for pin, counts in counts_by_pin.items():
            chip, channel = divmod(pin, reg.CHANNELS)
            if not 0 <= chip < len(self.chips):
                raise ValueError(f'regulator pin {pin} needs MCP4728 number {chip}, '
                                 f'only {len(self.chips)} configured')
            if isinstance(counts, bool) or not isinstance(counts, int) or not 0 <= counts <= 4096:
                raise ValueError(f'counts must be an integer 0..4096, got {counts!r}')
            per_chip.setdefault(chip, {})[channel] = min(counts, reg.CODE_MAX)
        for chip, codes in sorted(per_chip.items()):
            self.chips[chip].write_codes(codes)

    def all_off(self) -> None:
        errors = []
        for chip in self.chips:
            try:
                chip.all_off()
            except OSError as exc:
                errors.append(exc)  # keep zeroing the others
        if errors:
            raise errors[0]
