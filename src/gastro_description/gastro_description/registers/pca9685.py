"""NXP PCA9685 (16-channel, 12-bit PWM, I2C) register map and bits, named as in the datasheet.

Source: NXP PCA9685 product data sheet, Table 3 "Register summary", Table 5 (MODE1), Table 6
(MODE2), Table 7 (LEDn_ON / LEDn_OFF). Facts the driver and the fake rely on:

* Power-up: MODE1 = 0x11 (SLEEP, ALLCALL), MODE2 = 0x04 (OUTDRV, totem pole), PRE_SCALE = 0x1E
  (200 Hz), every LEDn_OFF_H = 0x10 (full OFF), every other LED register 0.
* Writes to PRE_SCALE are blocked while MODE1.SLEEP = 0.
* With MODE1.AI set, the register pointer increments after each byte: past LED15_OFF_H (0x45) it
  points to MODE1 (0x00); from ALL_LED_ON_L (0xFA) it runs to PRE_SCALE (0xFE), then rolls to 0.
* LEDn_ON_H bit 4 = full ON, LEDn_OFF_H bit 4 = full OFF; full OFF takes precedence. Bits 7:5 of
  the _H registers are reserved, read 0 and cannot be written.
* PRE_SCALE = round(osc_clock / (4096 * update_rate)) - 1, osc_clock = 25 MHz; 3..255.
* After clearing SLEEP the oscillator needs 500 us before RESTART may be written.
"""

from __future__ import annotations

__all__ = [
    'ALLCALLADR',
    'ALL_LED_OFF_H',
    'ALL_LED_OFF_L',
    'ALL_LED_ON_H',
    'ALL_LED_ON_L',
    'FULL_BIT',
    'LED0_OFF_H',
    'LED0_OFF_L',
    'LED0_ON_H',
    'LED0_ON_L',
    'LED15_OFF_H',
    'LED_COUNT',
    'LED_REGISTER_STRIDE',
    'MODE1',
    'MODE1_AI',
    'MODE1_ALLCALL',
    'MODE1_EXTCLK',
    'MODE1_POWER_UP',
    'MODE1_RESTART',
    'MODE1_SLEEP',
    'MODE1_SUB1',
    'MODE1_SUB2',
    'MODE1_SUB3',
    'MODE2',
    'MODE2_INVRT',
    'MODE2_OCH',
    'MODE2_OUTDRV',
    'MODE2_OUTNE_MASK',
    'MODE2_POWER_UP',
    'OSC_CLOCK_HZ',
    'OSCILLATOR_STARTUP_S',
    'PRE_SCALE',
    'PRE_SCALE_MAX',
    'PRE_SCALE_MIN',
    'PRE_SCALE_POWER_UP',
    'PWM_STEPS',
    'SUBADR1',
    'SUBADR2',
    'SUBADR3',
    'TEST_MODE',
    'led_on_l',
]

MODE1 = 0x00
MODE2 = 0x01
SUBADR1 = 0x02
SUBADR2 = 0x03
SUBADR3 = 0x04
ALLCALLADR = 0x05
LED0_ON_L = 0x06
LED0_ON_H = 0x07
LED0_OFF_L = 0x08
LED0_OFF_H = 0x09
LED15_OFF_H = 0x45
ALL_LED_ON_L = 0xFA
ALL_LED_ON_H = 0xFB
ALL_LED_OFF_L = 0xFC
ALL_LED_OFF_H = 0xFD
PRE_SCALE = 0xFE
TEST_MODE = 0xFF

LED_COUNT = 16
#: LEDn_ON_L = LED0_ON_L + 4 n
LED_REGISTER_STRIDE = 4

# MODE1 bits
MODE1_RESTART = 0x80
MODE1_EXTCLK = 0x40
MODE1_AI = 0x20
MODE1_SLEEP = 0x10
MODE1_SUB1 = 0x08
MODE1_SUB2 = 0x04
MODE1_SUB3 = 0x02
MODE1_ALLCALL = 0x01
MODE1_POWER_UP = MODE1_SLEEP | MODE1_ALLCALL

# MODE2 bits
MODE2_INVRT = 0x10
MODE2_OCH = 0x08
MODE2_OUTDRV = 0x04
MODE2_OUTNE_MASK = 0x03
MODE2_POWER_UP = MODE2_OUTDRV

#: bit 4 of LEDn_ON_H (full ON) and of LEDn_OFF_H (full OFF, takes precedence)
FULL_BIT = 0x10

PRE_SCALE_POWER_UP = 0x1E
PRE_SCALE_MIN = 0x03
PRE_SCALE_MAX = 0xFF
OSC_CLOCK_HZ = 25_000_000.0
OSCILLATOR_STARTUP_S = 500e-6
#: one PWM period is 4096 counts of the prescaled clock
PWM_STEPS = 4096


def led_on_l(pin: int) -> int:
    """Address of LEDn_ON_L for output ``pin`` (0..15); ON_H, OFF_L, OFF_H follow it."""
    if not 0 <= pin < LED_COUNT:
        raise ValueError(f'PCA9685 has outputs 0..15, not {pin}')
    return LED0_ON_L + LED_REGISTER_STRIDE * pin
