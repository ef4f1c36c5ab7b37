"""Microchip MCP23017 (16-bit I/O expander, I2C) registers for IOCON.BANK = 0, as in the datasheet.

Source: MCP23017/MCP23S17 data sheet DS20001952, Table 3-5 "Control register summary
(IOCON.BANK = 0)" and Register 3-1..3-11. Facts the driver and the fake rely on:

* Power-on reset: IODIRA/B = 0xFF (every pin an input, so nothing is driven until the host says
  so); every other register 0x00, including IOCON (so BANK = 0 addressing applies).
* IODIR bit 1 = input, 0 = output. Writing GPIO writes OLAT; reading GPIO reads the pins,
  reading OLAT reads the latch. An input pin is not driven whatever OLAT holds.
* IOCON.SEQOP = 0 (default): the address pointer increments after each byte; with BANK = 0 it
  runs through 0x00..0x15 and rolls over to 0x00. IOCON appears at both 0x0A and 0x0B.
"""

from __future__ import annotations

__all__ = [
    'GPINTENA', 'GPINTENB', 'GPIOA', 'GPIOB', 'GPPUA', 'GPPUB', 'DEFVALA', 'DEFVALB',
    'INTCAPA', 'INTCAPB', 'INTCONA', 'INTCONB', 'INTFA', 'INTFB', 'IOCON', 'IOCON_ALIAS',
    'IOCON_BANK', 'IOCON_DISSLW', 'IOCON_HAEN', 'IOCON_INTPOL', 'IOCON_MIRROR', 'IOCON_ODR',
    'IOCON_SEQOP', 'IODIRA', 'IODIRB', 'IODIR_POWER_UP', 'IPOLA', 'IPOLB', 'LAST_REGISTER',
    'OLATA', 'OLATB', 'PINS_PER_PORT', 'PIN_COUNT',
]

IODIRA = 0x00
IODIRB = 0x01
IPOLA = 0x02
IPOLB = 0x03
GPINTENA = 0x04
GPINTENB = 0x05
DEFVALA = 0x06
DEFVALB = 0x07
INTCONA = 0x08
INTCONB = 0x09
IOCON = 0x0A
IOCON_ALIAS = 0x0B
GPPUA = 0x0C
GPPUB = 0x0D
INTFA = 0x0E
INTFB = 0x0F
INTCAPA = 0x10
INTCAPB = 0x11
GPIOA = 0x12
GPIOB = 0x13
OLATA = 0x14
OLATB = 0x15
LAST_REGISTER = OLATB

IODIR_POWER_UP = 0xFF

# IOCON bits
IOCON_BANK = 0x80
IOCON_MIRROR = 0x40
IOCON_SEQOP = 0x20
IOCON_DISSLW = 0x10
IOCON_HAEN = 0x08
IOCON_ODR = 0x04
IOCON_INTPOL = 0x02

PINS_PER_PORT = 8
#: pins 0..7 are GPA0..GPA7, 8..15 are GPB0..GPB7
PIN_COUNT = 16
