"""A simulated force sensor: what a channel's ADS1115-fed force channel reads (pure).

The ``sim`` node stands in for the sensors node; where the rig file gives a channel a
``force_sensor``, it publishes ``<ch>/contact_force`` as the sensors node would: the simulator's
true push on the channel's sensed RiSPA, through the sensor's calibration and the ADC's 16-bit
conversion (the bridge's volts ``zero_v + F / newtons_per_volt``, rounded to one code of the
full-scale range, read back with the driver's own :func:`gastro_sensors.ads1115.volts_from_code`,
so a force past either rail is NaN as on the rig). The ADC's turn-taking between the inputs of
one chip and its conversion time are not modelled: every measurement step carries a reading
(at 860 SPS an input is converted within a 5 ms step even with four on a chip).
"""

from __future__ import annotations

import math

from gastro_description.rig import ForceSensor
from gastro_sensors.ads1115 import volts_from_code

__all__ = ['measured_force_n']


def measured_force_n(sensor: ForceSensor, force_n: float) -> float:
    """The force (N) the sensors node reports for a true ``force_n`` on ``sensor``."""
    if not math.isfinite(force_n):
        raise ValueError(f'force_sensor: the force to measure is {force_n!r}, not a number')
    volts = sensor.zero_v + force_n / sensor.newtons_per_volt
    # the ADS1115's code: two's complement, full scale = 32768 codes, saturating at the rails
    code = max(-0x8000, min(0x7FFF, round(volts / sensor.full_scale_v * 32768.0)))
    read_v = volts_from_code(code & 0xFFFF, sensor.full_scale_v)
    return (read_v - sensor.zero_v) * sensor.newtons_per_volt
