"""PCA9685 driver: the regulator command voltages as 12-bit PWM duty (pure, smbus2-style bus).

Each regulator input is driven by one PCA9685 output through an RC low-pass and an op-amp
(gain so that 100 % duty gives the rig's ``output_full_scale_v``), the way the paper turned
myRIO PWM into 0-10 V. The driver only writes: ``configure()``, ``write_counts()``,
``all_off()``; a read happens once, to verify the configuration took.

Register sequence of :meth:`Pca9685.configure` (single-byte writes unless noted):

1. ``ALL_LED_OFF_H = 0x10``: every output full OFF before anything else, so a chip left running
   by a previous process drops every regulator to 0 V (vent) first.
2. ``MODE1 = SLEEP | AI``: oscillator off (PRE_SCALE is only writable asleep), auto-increment
   on, ALLCALL off so no all-call broadcast on the bus can move a regulator.
3. ``PRE_SCALE = round(25 MHz / (4096 f)) - 1``.
4. ``MODE2 = OUTDRV``: totem-pole outputs into the RC filter, not inverted, outputs change on
   the I2C STOP (OCH = 0) so one block write updates several outputs together.
5. ``MODE1 = AI``: wake; then wait 500 us for the oscillator. RESTART is not needed: every
   output was full OFF when the chip went to sleep, so no PWM needs restoring.
6. Read back MODE1, MODE2 and PRE_SCALE; a mismatch is an :class:`I2cDeviceError`.

:meth:`Pca9685.write_counts` writes, per run of up to 8 adjacent outputs whose value changed, one
auto-increment block of 4 bytes per output starting at LEDn_ON_L: ``[0, 0, off_l, off_h]``
(output high from count 0 to ``counts``: duty = counts/4096), ``[0, 0, 0, 0x10]`` for 0 (full
OFF: exactly 0 V) and ``[0, 0x10, 0, 0]`` for 4096 (full ON: exactly full scale).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping

from gastro_actuation.i2c import I2cBus, I2cDeviceError, write_register
from gastro_description.registers import pca9685 as reg

__all__ = [
    'MAX_BLOCK_OUTPUTS',
    'Pca9685',
    'PwmFrequencyError',
    'frequency_for_prescale',
    'led_bytes',
    'prescale_for_frequency',
]

#: SMBus block writes carry at most 32 data bytes = 8 outputs of 4 registers.
MAX_BLOCK_OUTPUTS = 8


class PwmFrequencyError(ValueError):
    """A PWM frequency the PCA9685 cannot make from its 25 MHz oscillator (24..1526 Hz)."""


def prescale_for_frequency(frequency_hz: float, *, osc_clock_hz: float = reg.OSC_CLOCK_HZ) -> int:
    """PRE_SCALE for ``frequency_hz``: round(osc_clock / (4096 * f)) - 1 (datasheet eq. 1)."""
    if not math.isfinite(frequency_hz) or frequency_hz <= 0.0:
        raise PwmFrequencyError(f'PWM frequency must be a positive number, got {frequency_hz!r}')
    # Round half up, as the datasheet's round(); Python's round() rounds half to even.
    prescale = math.floor(osc_clock_hz / (reg.PWM_STEPS * frequency_hz) + 0.5) - 1
    if not reg.PRE_SCALE_MIN <= prescale <= reg.PRE_SCALE_MAX:
        low = frequency_for_prescale(reg.PRE_SCALE_MAX, osc_clock_hz=osc_clock_hz)
        high = frequency_for_prescale(reg.PRE_SCALE_MIN, osc_clock_hz=osc_clock_hz)
        raise PwmFrequencyError(
            f'PWM frequency {frequency_hz} Hz needs PRE_SCALE {prescale}, outside '
            f'{reg.PRE_SCALE_MIN}..{reg.PRE_SCALE_MAX} ({low:.0f}..{high:.0f} Hz)')
    return prescale


def frequency_for_prescale(prescale: int, *, osc_clock_hz: float = reg.OSC_CLOCK_HZ) -> float:
    """The PWM frequency a PRE_SCALE value gives."""
    return osc_clock_hz / (reg.PWM_STEPS * (prescale + 1))


def led_bytes(counts: int) -> tuple[int, int, int, int]:
    """LEDn_ON_L, ON_H, OFF_L, OFF_H for duty ``counts``/4096 (0 full OFF, 4096 full ON)."""
    if isinstance(counts, bool) or not isinstance(counts, int) or not 0 <= counts <= 4096:
        raise ValueError(f'PWM counts must be an integer 0..4096, got {counts!r}')
    if counts == 0:
        return (0, 0, 0, reg.FULL_BIT)
    if counts == reg.PWM_STEPS:
        return (0, reg.FULL_BIT, 0, 0)
    return (0, 0, counts & 0xFF, counts >> 8)


class Pca9685:
    """One PCA9685 on an injected bus. Outputs are addressed by pin 0..15, values in counts."""

    def __init__(self, bus: I2cBus, *, address: int = 0x40, frequency_hz: float,
                 delay: Callable[[float], None] = time.sleep) -> None:
        if not 0x03 <= address <= 0x7F:
            raise ValueError(f'not a 7-bit I2C address: {address!r}')
        self._bus = bus
        self.address = address
        self.prescale = prescale_for_frequency(frequency_hz)
        self.frequency_hz = frequency_for_prescale(self.prescale)
        # Hardware settling time of the oscillator, not node time: injected for the fakes.
        self._delay = delay
        self._written: dict[int, int] = {}

    def configure(self) -> None:
        """Bring the chip from any state to: every output full OFF, PWM at ``frequency_hz``."""
        self._write(reg.ALL_LED_OFF_H, [reg.FULL_BIT])
        self._written = {pin: 0 for pin in range(reg.LED_COUNT)}
        self._write(reg.MODE1, [reg.MODE1_SLEEP | reg.MODE1_AI])
        self._write(reg.PRE_SCALE, [self.prescale])
        self._write(reg.MODE2, [reg.MODE2_OUTDRV])
        self._write(reg.MODE1, [reg.MODE1_AI])
        self._delay(reg.OSCILLATOR_STARTUP_S)
        expected = {reg.MODE1: reg.MODE1_AI, reg.MODE2: reg.MODE2_OUTDRV,
                    reg.PRE_SCALE: self.prescale}
        for register, value in expected.items():
            seen = self._read(register)
            # RESTART (bit 7) may legitimately read 1 on a chip put to sleep while running.
            if register == reg.MODE1:
                seen &= ~reg.MODE1_RESTART
            if seen != value:
                raise I2cDeviceError(
                    'PCA9685', self.address,
                    f'register 0x{register:02X} reads 0x{seen:02X} after writing 0x{value:02X} '
                    '(not a PCA9685, or writes are not taking)')

    def write_counts(self, counts_by_pin: Mapping[int, int]) -> None:
        """Set outputs to ``counts``/4096 duty; only outputs whose value changed are written."""
        changed = {}
        for pin, counts in counts_by_pin.items():
            reg.led_on_l(pin)  # validates the pin
            payload = led_bytes(counts)
            if self._written.get(pin) != counts:
                changed[pin] = payload
        for run in _adjacent_runs(sorted(changed)):
            data = [byte for pin in run for byte in changed[pin]]
            self._write(reg.led_on_l(run[0]), data)
            for pin in run:
                self._written[pin] = counts_by_pin[pin]

    def all_off(self) -> None:
        """Every output full OFF with one byte (datasheet's fastest orderly shutdown)."""
        self._write(reg.ALL_LED_OFF_H, [reg.FULL_BIT])
        self._written = {pin: 0 for pin in range(reg.LED_COUNT)}

    def _write(self, register: int, data: list[int]) -> None:
        try:
            write_register(self._bus, 'PCA9685', self.address, register, data)
        except I2cDeviceError:
            # What the chip holds is unknown now: rewrite everything next time.
            self._written = {}
            raise

    def _read(self, register: int) -> int:
        try:
            return self._bus.read_byte_data(self.address, register)
        except OSError as exc:
            raise I2cDeviceError('PCA9685', self.address,
                                 f'read of 0x{register:02X} failed ({exc})') from exc


def _adjacent_runs(pins: list[int]) -> list[list[int]]:
    runs: list[list[int]] = []
    for pin in pins:
        if runs and runs[-1][-1] == pin - 1 and len(runs[-1]) < MAX_BLOCK_OUTPUTS:
            runs[-1].append(pin)
        else:
            runs.append([pin])
    return runs
