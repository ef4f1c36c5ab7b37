"""Register map of the TI ADS1115 16-bit ADC, named as in its datasheet. Pure constants, no I/O.

Source: TI ADS1113/ADS1114/ADS1115 datasheet SBAS444 (section 9.6 "Register Map", tables 8-9
"Address Pointer Register", "Config Register"; 9.5 "Programming": the register is
**big-endian**: the most significant byte goes on the wire first, in both directions).
SMBus word transfers (smbus2 ``read_word_data`` / ``write_word_data``, Linux i2c-dev) put the
low byte first, so a driver swaps the two bytes of every word. The constants below are
register values as the datasheet writes them (most significant byte first), not swapped.

Conversion result: 16-bit two's complement, one LSB = FSR / 32768; readings beyond the range
saturate at 0x7FFF and 0x8000. A single-shot conversion takes one data period (1 / DR) plus
the wake-up; the config register's OS bit reads 0 while it runs and 1 when it is done.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

__all__ = [
    'ADDRESSES',
    'CONFIG',
    'CONFIG_COMP_QUE_DISABLE',
    'CONFIG_DEFAULT',
    'CONFIG_DR_MASK',
    'CONFIG_DR_SHIFT',
    'CONFIG_MODE_SINGLE',
    'CONFIG_MUX_MASK',
    'CONFIG_MUX_SHIFT',
    'CONFIG_OS',
    'CONFIG_PGA_MASK',
    'CONFIG_PGA_SHIFT',
    'CONVERSION',
    'DATA_RATES_SPS',
    'FULL_SCALE_V',
    'HI_THRESH',
    'HI_THRESH_DEFAULT',
    'LO_THRESH',
    'LO_THRESH_DEFAULT',
    'MUX_INPUTS',
]

#: ADDR pin to GND, VDD, SDA, SCL
ADDRESSES = (0x48, 0x49, 0x4A, 0x4B)

# Address pointer register: which register the next word access addresses
CONVERSION = 0x00
CONFIG = 0x01
LO_THRESH = 0x02
HI_THRESH = 0x03

#: power-up config: OS idle, AIN0-AIN1, +-2.048 V, single-shot, 128 SPS, comparator off
CONFIG_DEFAULT = 0x8583
LO_THRESH_DEFAULT = 0x8000
HI_THRESH_DEFAULT = 0x7FFF

CONFIG_OS = 0x8000                  # write 1: start a single conversion; read: 1 = not converting
CONFIG_MUX_SHIFT = 12
CONFIG_MUX_MASK = 0x7000
CONFIG_PGA_SHIFT = 9
CONFIG_PGA_MASK = 0x0E00
CONFIG_MODE_SINGLE = 0x0100         # 1: single-shot / power-down, 0: continuous
CONFIG_DR_SHIFT = 5
CONFIG_DR_MASK = 0x00E0
CONFIG_COMP_QUE_DISABLE = 0x0003    # COMP_QUE = 11: comparator off, ALERT/RDY high

#: MUX code -> (positive input, negative input); 'gnd' for the single-ended codes
MUX_INPUTS: Mapping[int, tuple[str, str]] = MappingProxyType({
    0: ('ain0', 'ain1'), 1: ('ain0', 'ain3'), 2: ('ain1', 'ain3'), 3: ('ain2', 'ain3'),
    4: ('ain0', 'gnd'), 5: ('ain1', 'gnd'), 6: ('ain2', 'gnd'), 7: ('ain3', 'gnd'),
})
#: PGA code -> full-scale range FSR (V): readings span -FSR .. +FSR (5-7 all give 0.256 V)
FULL_SCALE_V: Mapping[int, float] = MappingProxyType({
    0: 6.144, 1: 4.096, 2: 2.048, 3: 1.024, 4: 0.512, 5: 0.256, 6: 0.256, 7: 0.256,
})
#: DR code -> data rate (samples per second)
DATA_RATES_SPS: Mapping[int, int] = MappingProxyType({
    0: 8, 1: 16, 2: 32, 3: 64, 4: 128, 5: 250, 6: 475, 7: 860,
})
