"""Register maps of the two I2C chips, named as in their datasheets. Pure constants, no I/O.

Sources (checked against each other):

* Vishay VCNL4040 datasheet, document 84274 (rev. 1.4, 02-Mar-15 and rev. 1.7, 04-Nov-2020):
  "Digital Interface" (single 7-bit slave address 0x60; every command code addresses a 16-bit
  register accessed with SMBus read-word / write-word, **low data byte first**), Table 1
  "Command code and register description" (codes and power-up defaults: PS_CONF1 = 0x01, i.e.
  PS_SD = 1, the proximity sensor is shut down after power-up) and the per-register bit tables.
  Cross-checked with Linux ``drivers/iio/light/vcnl4000.c`` (PS_IT GENMASK(3,1), PS_PERS
  GENMASK(5,4), PS_HD BIT(11), PS_INT GENMASK(9,8), PS_MPS GENMASK(6,5), LED_I GENMASK(10,8),
  LED currents 50/75/100/120/140/160/180/200 mA, PS persistence 1/2/3/4, ID low byte 0x86).
* Vishay application note 84307 "Designing the VCNL4040 into an application".
* TI TCA9548A datasheet SCPS207: "Control Register": no register pointer; the one byte written
  after the address byte *is* the control register, bit n enables channel n (several may be
  enabled at once), it can be read back with a one-byte read, power-up/reset value 0x00 (all
  channels deselected); a selected channel becomes active after the STOP condition.

Field constants are masks in the 16-bit word as it is read with ``read_word_data`` (the low byte
of the word is the register named first in the datasheet, e.g. PS_CONF1, the high byte the one
named second, e.g. PS_CONF2).
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

__all__ = [
    'ALS_CONF',
    'ALS_CONF_ALS_SD',
    'ALS_DATA',
    'ALS_THDH',
    'ALS_THDL',
    'ID',
    'ID_DEVICE_ID',
    'INT_FLAG',
    'LED_I',
    'LED_I_CODES',
    'PS_AF',
    'PS_CANC',
    'PS_CONF1',
    'PS_CONF1_DEFAULT_WORD',
    'PS_CONF3',
    'PS_CONF3_DEFAULT_WORD',
    'PS_DATA',
    'PS_DUTY',
    'PS_DUTY_CODES',
    'PS_HD',
    'PS_INT',
    'PS_IT',
    'PS_IT_CODES',
    'PS_IT_FACTORS',
    'PS_MPS',
    'PS_MPS_CODES',
    'PS_MS',
    'PS_PERS',
    'PS_PERS_CODES',
    'PS_SC_EN',
    'PS_SD',
    'PS_SMART_PERS',
    'PS_THDH',
    'PS_THDL',
    'PS_TRIG',
    'PS_1T_S',
    'TCA9548A_ADDRESSES',
    'TCA9548A_CHANNELS',
    'TCA9548A_DESELECT_ALL',
    'VCNL4040_ADDRESS',
    'VCNL4040_POWER_UP_WORDS',
    'WHITE_DATA',
    'WHITE_EN',
    'field_value',
    'place',
]

# --- VCNL4040 -----------------------------------------------------------------------------

VCNL4040_ADDRESS = 0x60

# Command codes (datasheet Table 1). Each addresses one 16-bit word: L byte / H byte.
ALS_CONF = 0x00    # L: ALS_CONF, H: reserved
ALS_THDH = 0x01    # ALS_THDH_L / ALS_THDH_M
ALS_THDL = 0x02    # ALS_THDL_L / ALS_THDL_M
PS_CONF1 = 0x03    # L: PS_CONF1, H: PS_CONF2
PS_CONF3 = 0x04    # L: PS_CONF3, H: PS_MS
PS_CANC = 0x05     # PS_CANC_L / PS_CANC_M
PS_THDL = 0x06     # PS_THDL_L / PS_THDL_M
PS_THDH = 0x07     # PS_THDH_L / PS_THDH_M
PS_DATA = 0x08     # PS_Data_L / PS_Data_M (read only)
ALS_DATA = 0x09    # ALS_Data_L / ALS_Data_M (read only)
WHITE_DATA = 0x0A  # White_Data_L / White_Data_M (read only)
INT_FLAG = 0x0B    # L: reserved, H: INT_Flag (read only, cleared by reading)
ID = 0x0C          # ID_L / ID_M (read only)

#: ID word: ID_L = 0x86 (device), ID_M = 0x01 (bits 5:4 slave address option 00 = 0x60,
#: bits 3:0 version code 0001).
ID_DEVICE_ID = 0x0186

ALS_CONF_ALS_SD = 0x0001   # ALS_CONF bit 0: 1 = ALS shut down (power-up default)

# PS_CONF1 (low byte of command 0x03)
PS_SD = 0x0001       # bit 0: 1 = PS shut down (power-up default), 0 = PS power on
PS_IT = 0x000E       # bits 3:1: integration time 1T, 1.5T, 2T, 2.5T, 3T, 3.5T, 4T, 8T
PS_PERS = 0x0030     # bits 5:4: interrupt persistence 1, 2, 3, 4
PS_DUTY = 0x00C0     # bits 7:6: IRED on/off duty ratio 1/40, 1/80, 1/160, 1/320
# PS_CONF2 (high byte of command 0x03)
PS_INT = 0x0300      # bits 9:8: interrupt 00 disable, 01 close, 10 away, 11 both
PS_HD = 0x0800       # bit 11: PS output 0 = 12 bits, 1 = 16 bits

# PS_CONF3 (low byte of command 0x04)
PS_SC_EN = 0x0001    # bit 0: sunlight cancellation enable
PS_TRIG = 0x0004     # bit 2: active force mode trigger (one measurement)
PS_AF = 0x0008       # bit 3: active force mode
PS_SMART_PERS = 0x0010  # bit 4: smart persistence
PS_MPS = 0x0060      # bits 6:5: multi pulses 1, 2, 4, 8
# PS_MS (high byte of command 0x04)
LED_I = 0x0700       # bits 10:8: LED current 50, 75, 100, 120, 140, 160, 180, 200 mA
PS_MS = 0x4000       # bit 14: 0 = normal with interrupt, 1 = proximity detection logic output
WHITE_EN = 0x8000    # bit 15: 0 = white channel enabled, 1 = disabled

#: value -> field code (before shifting into place).
PS_IT_CODES: Mapping[str, int] = MappingProxyType(
    {'1T': 0, '1.5T': 1, '2T': 2, '2.5T': 3, '3T': 4, '3.5T': 5, '4T': 6, '8T': 7})
#: integration time in units of 1T.
PS_IT_FACTORS: Mapping[str, float] = MappingProxyType(
    {'1T': 1.0, '1.5T': 1.5, '2T': 2.0, '2.5T': 2.5, '3T': 3.0, '3.5T': 3.5, '4T': 4.0,
     '8T': 8.0})
PS_DUTY_CODES: Mapping[int, int] = MappingProxyType({40: 0, 80: 1, 160: 2, 320: 3})
PS_PERS_CODES: Mapping[int, int] = MappingProxyType({1: 0, 2: 1, 3: 2, 4: 3})
PS_MPS_CODES: Mapping[int, int] = MappingProxyType({1: 0, 2: 1, 4: 2, 8: 3})
#: LED current in mA -> LED_I code. Not a uniform 25 mA ladder above 100 mA.
LED_I_CODES: Mapping[int, int] = MappingProxyType(
    {50: 0, 75: 1, 100: 2, 120: 3, 140: 4, 160: 5, 180: 6, 200: 7})

#: Power-up value of every writable word (datasheet Table 1 defaults).
VCNL4040_POWER_UP_WORDS: Mapping[int, int] = MappingProxyType({
    ALS_CONF: 0x0001, ALS_THDH: 0x0000, ALS_THDL: 0x0000, PS_CONF1: 0x0001, PS_CONF3: 0x0000,
    PS_CANC: 0x0000, PS_THDL: 0x0000, PS_THDH: 0x0000})
PS_CONF1_DEFAULT_WORD = VCNL4040_POWER_UP_WORDS[PS_CONF1]
PS_CONF3_DEFAULT_WORD = VCNL4040_POWER_UP_WORDS[PS_CONF3]

#: One proximity period is about integration time x duty denominator; 1T at duty 1/40 is
#: ~4.85-5 ms (datasheet PS response time; the Linux driver waits 5 ms + 20 % at the
#: defaults), so 1T counts as 125 us of period per duty step here.
PS_1T_S = 125e-6

# --- TCA9548A -----------------------------------------------------------------------------

TCA9548A_ADDRESSES = tuple(range(0x70, 0x78))  # A2..A0 select 0x70..0x77
TCA9548A_CHANNELS = 8
TCA9548A_DESELECT_ALL = 0x00                   # also the power-up / reset value


def place(mask: int, code: int) -> int:
    """``code`` shifted into the bit field ``mask``."""
    shift = (mask & -mask).bit_length() - 1
    value = code << shift
    if value & ~mask:
        raise ValueError(f'code {code} does not fit the field 0x{mask:04X}')
    return value


def field_value(word: int, mask: int) -> int:
    """The code held in the bit field ``mask`` of ``word``."""
    shift = (mask & -mask).bit_length() - 1
    return (word & mask) >> shift
