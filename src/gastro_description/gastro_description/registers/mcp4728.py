"""Microchip MCP4728 (quad 12-bit DAC with EEPROM, I2C) command bytes, named as in the datasheet.

Source: MCP4728 data sheet DS22187, Table 5-1 "Write command types", Figures 5-7 (fast write),
5-8 (multi-write), 5-10 (sequential write), 5-15 (read). The MCP4728 has no register pointer:
the byte after the address is a command, identified by its top bits C2 C1 C0 W1 W0.

* Fast write (C2 C1 = 00): per channel A..D two bytes ``0 0 PD1 PD0 D11..D8``, ``D7..D0``;
  input registers only, VREF and gain unchanged.
* Multi-write (01000): per channel three bytes ``0 1 0 0 0 DAC1 DAC0 UDAC``,
  ``VREF PD1 PD0 Gx D11..D8``, ``D7..D0``; input registers only.
* Sequential write (01010): from the start channel to D, input registers AND EEPROM.
* VOUT = VREF * D / 4096 * G with the internal 2.048 V reference (G = 1 or 2), or VDD * D / 4096.
* Power-on: every input register loads from EEPROM. I2C address 1100 A2 A1 A0 (0x60..0x67),
  A2..A0 held in EEPROM (factory 000).
"""

from __future__ import annotations

__all__ = [
    'ADDRESS_BASE',
    'CHANNELS',
    'CODE_MAX',
    'FAST_WRITE',
    'FAST_WRITE_MASK',
    'INTERNAL_VREF_V',
    'MULTI_WRITE',
    'SEQUENTIAL_WRITE',
    'SINGLE_WRITE',
    'WRITE_COMMAND_MASK',
    'WRITE_GAIN',
    'WRITE_POWER_DOWN',
    'WRITE_VREF',
]

ADDRESS_BASE = 0x60
CHANNELS = 4
CODE_MAX = 0x0FFF
INTERNAL_VREF_V = 2.048

#: top two bits 00 select fast write
FAST_WRITE = 0x00
FAST_WRITE_MASK = 0xC0
#: C2 C1 C0 W1 W0 in bits 7..3
WRITE_COMMAND_MASK = 0xF8
MULTI_WRITE = 0x40
SEQUENTIAL_WRITE = 0x50
SINGLE_WRITE = 0x58
#: C2 C1 C0 in bits 7..5
WRITE_VREF = 0x80
WRITE_POWER_DOWN = 0xA0
WRITE_GAIN = 0xC0
