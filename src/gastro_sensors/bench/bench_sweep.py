#!/usr/bin/env python3
"""Sweep time: the real sweep code on the fake bus, and the bus time it would take on real I2C.

Run by hand (``source scripts/env.sh && python src/gastro_sensors/bench/bench_sweep.py``).
Prints, for one sweep of the rig's seven sensors:

* the wall time of the sweep code against the register-level fake (Python overhead of the
  sweep, drivers, calibration and filter; a real bus adds its own time on top);
* the bus time from the transaction bytes actually sent (START, 9 clocks per byte with ACK,
  repeated START, STOP) at 100 kHz and 400 kHz, ignoring clock stretching and the kernel's
  per-transfer overhead (~tens of us per ioctl on a Raspberry Pi);
* the sensor's own sample period (integration time x duty): reading faster than that only
  repeats samples.

and the sustainable sweep rate = 1 / max(bus time + code time, sensor period), each figure
beside its reference as a ratio.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

from gastro_description.rig import load_rig
from gastro_sensors.drivers import ps_sample_period_s
from gastro_sensors.sweep import SensorSweep, SweepOptions
from gastro_testing.fake_sensor_bus import build_fake_rig_bus, i2c_bits

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'


def measure(verify_select: bool, sweeps: int = 2000) -> tuple[float, float, int]:
    rig = load_rig(RIG_FILE)
    bus, _mux, _sensors = build_fake_rig_bus(
        {channel.name: channel.mux_port for channel in rig.channels})
    sweep = SensorSweep(bus, rig, clock=time.perf_counter,
                        options=SweepOptions(rate_hz=100.0, filter_cutoff_hz=10.0,
                                             verify_select=verify_select))
    sweep.initialise(require_all=True)
    # The sensors deliver their first sample one sensor period after configuration; measure
    # full sweeps only.
    while len(sweep.sweep().readings) < len(rig.channels):
        pass
    for _ in range(50):
        sweep.sweep()
    bus.clear_log()
    started = time.perf_counter()
    for _ in range(sweeps):
        sweep.sweep()
    code_s = (time.perf_counter() - started) / sweeps
    bits = sum(i2c_bits(t) for t in bus.log) / sweeps
    transactions = len(bus.log) // sweeps
    return code_s, bits, transactions


def measure_publishing(channels: int, sweeps: int = 500) -> float | None:
    """Seconds to build and publish one sweep's messages from an rclpy node (None: no rclpy)."""
    try:
        import rclpy
        from sensor_msgs.msg import Range
        from std_msgs.msg import UInt16

        from gastro_ros.qos import SENSOR_QOS
        from gastro_ros.stamps import seconds_to_stamp
    except ImportError:
        return None
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('bench_sweep_publisher', context=context)
        ranges = [node.create_publisher(Range, f'bench_{k}/displacement', SENSOR_QOS)
                  for k in range(channels)]
        counts = [node.create_publisher(UInt16, f'bench_{k}/raw_counts', SENSOR_QOS)
                  for k in range(channels)]
        started = time.perf_counter()
        for sweep in range(sweeps):
            for k in range(channels):
                message = Range(radiation_type=Range.INFRARED, min_range=0.0, max_range=0.018,
                                range=0.006)
                message.header.stamp = seconds_to_stamp(sweep * 0.01)
                message.header.frame_id = f'ch{k}_proximity'
                ranges[k].publish(message)
                counts[k].publish(UInt16(data=12345))
        elapsed_s = (time.perf_counter() - started) / sweeps
        node.destroy_node()
        return elapsed_s
    finally:
        rclpy.shutdown(context=context)


def main() -> int:
    rig = load_rig(RIG_FILE)
    sweep = SensorSweep(build_fake_rig_bus({c.name: c.mux_port for c in rig.channels})[0], rig,
                        clock=time.perf_counter)
    sensor_period_s = sweep.sensor_period_s
    config = rig.hardware.vcnl4040
    print(f'rig: {len(rig.channels)} sensors, VCNL4040 {config.integration_time} at duty '
          f'1/{config.duty}: sensor period {sensor_period_s * 1e3:.3f} ms '
          f'({1 / sensor_period_s:.0f} Hz)')
    for verify in (True, False):
        code_s, bits, transactions = measure(verify)
        print(f'\nverify_select={verify}: {transactions} transactions, {bits:.0f} SCL clocks '
              'per sweep')
        print(f'  code on the fake bus      {code_s * 1e3:8.3f} ms   '
              f'= {code_s / sensor_period_s:5.2f} x sensor period')
        for clock_hz in (100e3, 400e3):
            bus_s = bits / clock_hz
            total_s = bus_s + code_s
            rate_hz = 1.0 / max(total_s, sensor_period_s)
            bound = 'bus+code' if total_s > sensor_period_s else 'sensor'
            print(f'  bus time at {clock_hz / 1e3:3.0f} kHz       {bus_s * 1e3:8.3f} ms   '
                  f'= {bus_s / sensor_period_s:5.2f} x sensor period; bus+code '
                  f'{total_s * 1e3:.3f} ms -> sustainable {rate_hz:6.1f} Hz '
                  f'(bound by the {bound})')
    publish_s = measure_publishing(len(rig.channels))
    if publish_s is not None:
        code_s, bits, _ = measure(True, sweeps=500)
        total_s = code_s + publish_s + bits / 400e3
        print(f'\nnode: publishing one sweep (7 Range + 7 UInt16, no subscriber) '
              f'{publish_s * 1e3:.3f} ms; sweep + publish + 400 kHz bus {total_s * 1e3:.3f} ms '
              f'= {total_s / sensor_period_s:.2f} x sensor period -> the node sustains '
              f'{1 / max(total_s, sensor_period_s):.0f} Hz')
    for integration_time, duty in (('8T', 40), ('1T', 320), ('8T', 320)):
        period_s = ps_sample_period_s(replace(config, integration_time=integration_time,
                                              duty=duty))
        print(f'reference: {integration_time} at 1/{duty}: sensor period '
              f'{period_s * 1e3:6.1f} ms ({1 / period_s:5.1f} Hz)')
    print('reference: DESIGN.md section 7 expects ~1.2 ms for a 400 kHz sweep of 7 sensors '
          '(select + word read each, no read-back); the fake bus is itself Python, so the code '
          'figure is an upper bound of the sweep code alone')
    return 0


if __name__ == '__main__':
    sys.exit(main())
