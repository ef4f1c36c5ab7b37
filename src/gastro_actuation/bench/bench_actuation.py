#!/usr/bin/env python3
"""Benchmark: cost of one actuation tick against its budget at the default 200 Hz.

Run by hand: ``python src/gastro_actuation/bench/bench_actuation.py``. Prints each figure beside
its reference as a ratio (below 1 = fits). No assertion: timings on a shared machine are noisy.

* CPU per tick: safety core update + pin mapping + drivers writing into the register fakes (the
  fakes' own Python cost is included, so on real smbus2 this is an upper bound of the Python
  side) for 7 channels following the paper's 0.05 Hz sinusoid, vs the 5 ms tick.
* I2C bus time per tick: bytes the drivers put on the bus (address + command/register + data,
  9 clocks each, plus start/stop) at 400 kHz, vs the 5 ms tick.
"""

from __future__ import annotations

import math
import time

from gastro_actuation.outputs import I2cBackend
from gastro_actuation.safety import SafetyConfig, SafetyCore
from gastro_description.rig import load_rig
from gastro_testing.fake_actuation_bus import FakeI2cBus, FakeMcp23017, FakePca9685

RATE_HZ = 200.0
I2C_HZ = 400e3
TICKS = 4000


def main() -> None:
    rig = load_rig()
    core = SafetyCore(rig.channel_names, SafetyConfig.from_rig(rig))
    bus = FakeI2cBus([FakePca9685(rig.hardware.pwm_address),
                      FakeMcp23017(rig.hardware.gpio_address)])
    backend = I2cBackend(rig, bus, name='bench', delay=lambda s: None)
    backend.start()
    dt = 1.0 / RATE_HZ
    force_scale = 80e3
    transactions_before = len(bus.transactions)
    start = time.perf_counter()
    for k in range(TICKS):
        t = k * dt
        for index, channel in enumerate(rig.channel_names):
            # The paper's wave: 0.05 Hz, each channel lagging; pressure up, vacuum down.
            phase = 2 * math.pi * (0.05 * t - index / 7)
            demand = force_scale * math.sin(phase)
            core.submit_displacement(channel, t, 0.006 + 0.004 * math.sin(phase))
            core.submit_pressure(channel, t, t, max(demand, 0.0))
            core.submit_vacuum(channel, t, t, min(demand, 0.0) / 2)
        frame = core.update(t)
        backend.write(t, frame.outputs)
    elapsed = time.perf_counter() - start
    tick_budget_s = 1.0 / RATE_HZ
    per_tick_s = elapsed / TICKS
    writes = bus.transactions[transactions_before:]
    # Each write: START, address byte, register/command byte, data bytes, STOP (~2 clocks).
    clocks = sum(9 * (2 + len(t.data)) + 2 for t in writes)
    bus_per_tick_s = clocks / I2C_HZ / TICKS
    print(f'actuation tick, {len(rig.channel_names)} channels, {TICKS} ticks at {RATE_HZ:g} Hz')
    print(f'  CPU per tick (core + drivers + fakes): {per_tick_s * 1e6:8.1f} us   '
          f'budget {tick_budget_s * 1e6:.0f} us   ratio {per_tick_s / tick_budget_s:.3f}')
    print(f'  I2C time per tick at 400 kHz:          {bus_per_tick_s * 1e6:8.1f} us   '
          f'budget {tick_budget_s * 1e6:.0f} us   ratio {bus_per_tick_s / tick_budget_s:.3f}')
    print(f'  write transactions per tick: {len(writes) / TICKS:.2f}')


if __name__ == '__main__':
    main()
