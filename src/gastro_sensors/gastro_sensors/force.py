"""The rig's measured contact forces: ADS1115 inputs read in turn, without blocking (pure).

Each channel with a ``force_sensor`` in the rig file has one ADS1115 input. An ADC converts one
input at a time, so the inputs of one chip take turns: :meth:`ForceChannels.poll` (called at the
sensors node's sweep) reads each chip's finished conversion, turns it into newtons and starts the
chip's next input. A reading is stamped at the end of its conversion's data period, the time the
chip held the value it returns. A chip that fails is reported with its error and retried at the
next poll; the other chips go on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gastro_description.rig import ForceSensor, Rig
from gastro_sensors.ads1115 import AdcError, AdcInput, Ads1115
from gastro_sensors.drivers import I2CBus

__all__ = ['ForceChannels', 'ForceReading']


@dataclass(frozen=True)
class ForceReading:
    """One channel's contact force (N, outward; NaN at the ADC's rail), or why there is none."""

    channel: str
    stamp_s: float
    force_n: float
    error: str = ''


@dataclass
class _Chip:
    adc: Ads1115
    inputs: list[tuple[str, ForceSensor]]
    turn: int = 0
    started_s: float | None = None


class ForceChannels:
    """Every force sensor of ``rig`` on ``bus``, grouped by chip."""

    def __init__(self, bus: I2CBus, rig: Rig) -> None:
        chips: dict[int, _Chip] = {}
        for channel in rig.channels:
            sensor = channel.force_sensor
            if sensor is None:
                continue
            chip = chips.setdefault(sensor.adc_address,
                                    _Chip(Ads1115(bus, sensor.adc_address), []))
            chip.inputs.append((channel.name, sensor))
        self._chips = list(chips.values())
        self.channel_names = tuple(name for chip in self._chips for name, _ in chip.inputs)

    def check(self) -> None:
        """Each chip answers and holds its first input's config (raises AdcError if not)."""
        for chip in self._chips:
            chip.adc.check(_adc_input(chip.inputs[0][1]))

    def poll(self, now_s: float) -> list[ForceReading]:
        """The readings finished since the last poll; starts each chip's next conversion."""
        readings = []
        for chip in self._chips:
            name, sensor = chip.inputs[chip.turn]
            try:
                if chip.started_s is not None:
                    if not chip.adc.ready():
                        continue
                    volts = chip.adc.read_volts()
                    done_s = chip.started_s + Ads1115.conversion_time_s(_adc_input(sensor))
                    force = ((volts - sensor.zero_v) * sensor.newtons_per_volt
                             if math.isfinite(volts) else math.nan)
                    readings.append(ForceReading(name, min(done_s, now_s), force))
                    chip.turn = (chip.turn + 1) % len(chip.inputs)
                    name, sensor = chip.inputs[chip.turn]
                chip.adc.start(_adc_input(sensor))
                chip.started_s = now_s
            except AdcError as exc:
                readings.append(ForceReading(name, now_s, math.nan, str(exc)))
                chip.started_s = None
                chip.turn = (chip.turn + 1) % len(chip.inputs)
        return readings


def _adc_input(sensor: ForceSensor) -> AdcInput:
    return AdcInput(sensor.positive, sensor.negative, full_scale_v=sensor.full_scale_v,
                    rate_sps=sensor.rate_sps)
