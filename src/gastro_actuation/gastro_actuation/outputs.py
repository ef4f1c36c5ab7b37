"""From safe per-channel setpoints to what the chips are told: scaling, pin map, backends.

Pure (no rclpy). A backend takes the safety core's :class:`~gastro_actuation.safety.ChannelOutput`
tuple and puts it on the hardware (or records it). Three backends:

* :class:`I2cBackend` on a real or fake bus: regulator outputs on a PCA9685 (PWM -> RC ->
  op-amp) or MCP4728 DACs, as the rig's ``hardware.regulator_output`` says, + MCP23017 solenoids.
* :class:`DryRunBackend`: computes the very same pin values and records them; touches nothing.

Write order inside one :meth:`I2cBackend.write`: regulator outputs that go down (zeroing the
old line first), then the solenoid levels, then regulator outputs that go up. The safety core
already keeps a new regulator at zero until the solenoid's switching time has passed; the order
keeps the rule even inside one frame.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

from gastro_actuation.i2c import I2cBus
from gastro_actuation.mcp4728 import Mcp4728Bank
from gastro_actuation.mcp23017 import Mcp23017
from gastro_actuation.pca9685 import Pca9685
from gastro_actuation.safety import ChannelOutput, Line
from gastro_description.rig import Pneumatics, Rig

__all__ = [
    'ActuationBackend',
    'DryRunBackend',
    'I2cBackend',
    'OutputMap',
    'PinWrite',
    'RegulatorScaling',
    'volts_to_counts',
]


def volts_to_counts(volts: float, full_scale_v: float) -> int:
    """12-bit PWM counts (0..4096, 4096 = full ON) giving ``volts`` after the filter + op-amp."""
    if not math.isfinite(volts) or volts < 0.0:
        raise ValueError(f'regulator command voltage must be finite and >= 0, got {volts!r}')
    fraction = min(volts / full_scale_v, 1.0)
    return int(math.floor(fraction * 4096 + 0.5))


@dataclass(frozen=True)
class RegulatorScaling:
    """ITV0030: 0-10 V -> 0..500 kPa; ITV0090: 0-10 V -> 0..-100 kPa (linear, datasheets)."""

    output_full_scale_v: float
    pressure_full_scale_pa: float
    vacuum_full_scale_pa: float

    @classmethod
    def from_pneumatics(cls, pneumatics: Pneumatics) -> RegulatorScaling:
        return cls(pneumatics.output_full_scale_v, pneumatics.pressure_full_scale_pa,
                   pneumatics.vacuum_full_scale_pa)

    def pressure_volts(self, pressure_pa: float) -> float:
        """Command voltage of the pressure regulator for ``pressure_pa`` (>= 0)."""
        return max(pressure_pa, 0.0) / self.pressure_full_scale_pa * self.output_full_scale_v

    def vacuum_volts(self, vacuum_pa: float) -> float:
        """Command voltage of the vacuum regulator for ``vacuum_pa`` (<= 0)."""
        return min(vacuum_pa, 0.0) / self.vacuum_full_scale_pa * self.output_full_scale_v


@dataclass(frozen=True)
class PinWrite:
    """What one frame puts on the chips: PWM counts per PCA9685 pin, MCP23017 level mask."""

    t_s: float
    pwm_counts: tuple[tuple[int, int], ...]
    solenoid_levels: int


class OutputMap:
    """The rig's pins and scaling: channel setpoints -> PCA9685 counts and MCP23017 levels."""

    def __init__(self, rig: Rig) -> None:
        self.scaling = RegulatorScaling.from_pneumatics(rig.pneumatics)
        self.energized_line = Line(rig.pneumatics.solenoid_energized_line)
        self.channels = {channel.name: channel for channel in rig.channels}
        self.regulator_pins = tuple(pin for channel in rig.channels for pin in (
            channel.pressure_regulator_pin, channel.vacuum_regulator_pin))
        self.solenoid_pins = tuple(channel.solenoid_pin for channel in rig.channels)
        #: every solenoid de-energized: each channel on its de-energized (safe) line
        self.safe_levels = 0

    def volts(self, output: ChannelOutput) -> tuple[float, float]:
        """(pressure regulator V, vacuum regulator V) for one channel."""
        return (self.scaling.pressure_volts(output.pressure_pa),
                self.scaling.vacuum_volts(output.vacuum_pa))

    def pin_write(self, t_s: float, outputs: Sequence[ChannelOutput]) -> PinWrite:
        full_scale = self.scaling.output_full_scale_v
        counts: dict[int, int] = {}
        levels = 0
        for output in outputs:
            channel = self.channels[output.channel]
            pressure_v, vacuum_v = self.volts(output)
            counts[channel.pressure_regulator_pin] = volts_to_counts(pressure_v, full_scale)
            counts[channel.vacuum_regulator_pin] = volts_to_counts(vacuum_v, full_scale)
            if output.solenoid_line is self.energized_line:
                levels |= 1 << channel.solenoid_pin
        return PinWrite(t_s, tuple(sorted(counts.items())), levels)


class ActuationBackend(Protocol):
    """Where the outputs go. Write-only: nothing is read back from the actuators."""

    name: str

    def start(self) -> None:
        """Configure the devices; outputs safe afterwards."""

    def write(self, t_s: float, outputs: Sequence[ChannelOutput]) -> None:
        """Apply one frame of safe setpoints."""

    def write_safe(self) -> None:
        """Every regulator to 0 V, every solenoid de-energized (safe line)."""

    def close(self) -> None:
        """Outputs safe, then release the bus."""


class I2cBackend:
    """Regulator chip(s) + MCP23017 solenoids on one bus (real smbus2 or the fakes)."""

    def __init__(self, rig: Rig, bus: I2cBus, *, name: str = 'pca9685',
                 delay: Callable[[float], None] | None = None) -> None:
        self.name = name
        self.map = OutputMap(rig)
        self.bus = bus
        hardware = rig.hardware
        self.regulators: Pca9685 | Mcp4728Bank
        if hardware.regulator_output == 'mcp4728':
            self.regulators = Mcp4728Bank(bus, addresses=hardware.mcp4728.addresses,
                                          vref=hardware.mcp4728.vref, gain=hardware.mcp4728.gain)
        else:
            kwargs = {} if delay is None else {'delay': delay}
            self.regulators = Pca9685(bus, address=hardware.pwm_address,
                                      frequency_hz=hardware.pwm_frequency_hz, **kwargs)
        self.gpio = Mcp23017(bus, address=rig.hardware.gpio_address,
                             output_pins=self.map.solenoid_pins)
        self._counts: dict[int, int] = {}
        self.last_write: PinWrite | None = None

    def start(self) -> None:
        self.regulators.configure()
        self.gpio.configure(self.map.safe_levels)
        self._counts = {pin: 0 for pin in self.map.regulator_pins}

    def write(self, t_s: float, outputs: Sequence[ChannelOutput]) -> None:
        frame = self.map.pin_write(t_s, outputs)
        new_counts = dict(frame.pwm_counts)
        lowered = {pin: c for pin, c in new_counts.items() if c < self._counts.get(pin, 4097)}
        raised = {pin: c for pin, c in new_counts.items() if pin not in lowered}
        try:
            self.regulators.write_counts(lowered)
            self.gpio.write_levels(frame.solenoid_levels)
            self.regulators.write_counts(raised)
        except OSError:
            self._counts = {}  # unknown: everything is treated as "going down" next time
            raise
        self._counts = new_counts
        self.last_write = frame

    def write_safe(self) -> None:
        # Regulators first (one byte: ALL_LED_OFF_H), then the solenoids; if the PWM chip does
        # not answer, still try the solenoids before reporting.
        error: OSError | None = None
        try:
            self.regulators.all_off()
            self._counts = {pin: 0 for pin in self.map.regulator_pins}
        except OSError as exc:
            error = exc
            self._counts = {}
        self.gpio.write_levels(self.map.safe_levels)
        if error is not None:
            raise error

    def close(self) -> None:
        try:
            self.write_safe()
        finally:
            self.bus.close()


class DryRunBackend:
    """Records what :class:`I2cBackend` would write, for benches without air."""

    name = 'dry_run'

    def __init__(self, rig: Rig, *, history: int = 1000,
                 sink: Callable[[PinWrite], None] | None = None) -> None:
        self.map = OutputMap(rig)
        self.history: deque[PinWrite] = deque(maxlen=history)
        self._sink = sink

    def start(self) -> None:
        self.write_safe()

    def write(self, t_s: float, outputs: Sequence[ChannelOutput]) -> None:
        self._record(self.map.pin_write(t_s, outputs))

    def write_safe(self) -> None:
        t_s = self.history[-1].t_s if self.history else 0.0
        self._record(PinWrite(t_s, tuple((pin, 0) for pin in sorted(self.map.regulator_pins)),
                              self.map.safe_levels))

    def close(self) -> None:
        self.write_safe()

    @property
    def last_write(self) -> PinWrite | None:
        return self.history[-1] if self.history else None

    def _record(self, frame: PinWrite) -> None:
        self.history.append(frame)
        if self._sink is not None:
            self._sink(frame)
