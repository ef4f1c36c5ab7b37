"""The sweep core: every channel in turn, exact traffic, faults, recovery, range checks."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from gastro_description.registers import vcnl4040_tca9548a as reg
from gastro_description.rig import load_rig
from gastro_sensors.sweep import NoDeviceError, SensorSweep, SweepOptions, SweepOptionsError
from gastro_testing.fake_sensor_bus import DEFAULT_ORIGIN_OFFSET_M, build_fake_rig_bus

RIG = load_rig(Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' /
               'rig.yaml')
PORTS = {channel.name: channel.mux_port for channel in RIG.channels}


class TickingClock:
    """Deterministic clock: every reading advances it by 1 ms."""

    def __init__(self) -> None:
        self._ticks = itertools.count()

    def __call__(self) -> float:
        return next(self._ticks) * 1e-3


def make_sweep(**options):
    bus, mux, sensors = build_fake_rig_bus(PORTS)
    sweep = SensorSweep(bus, RIG, clock=TickingClock(),
                        options=SweepOptions(**({'filter_cutoff_hz': 0.0} | options)))
    return sweep, bus, mux, sensors


def set_displacement(sensors, name: str, displacement_m: float) -> None:
    sensors[name].distance_m = DEFAULT_ORIGIN_OFFSET_M + displacement_m


def test_initialise_configures_every_sensor_through_its_own_port() -> None:
    sweep, bus, mux, sensors = make_sweep()
    assert sweep.initialise(require_all=True) == ()
    assert all(sensor.measuring for sensor in sensors.values())
    selects = [t.data[0] for t in bus.log if t.op == 'write_byte']
    assert selects == [0x00] + [1 << port for port in PORTS.values()] + [0x00]
    assert mux.control == 0


def test_one_sweep_is_the_exact_transaction_sequence() -> None:
    sweep, bus, mux, sensors = make_sweep()
    sweep.initialise(require_all=True)
    bus.clear_log()
    result = sweep.sweep()
    expected = []
    for name, port in PORTS.items():
        counts = sensors[name].counts_now()
        expected += [('write_byte', 0x70, None, bytes([1 << port])),
                     ('read_byte', 0x70, None, bytes([1 << port])),
                     ('read_word', 0x60, reg.PS_DATA, counts.to_bytes(2, 'little'))]
    expected += [('write_byte', 0x70, None, b'\x00'), ('read_byte', 0x70, None, b'\x00')]
    assert [(t.op, t.address, t.command, t.data) for t in bus.log] == expected
    assert [r.channel for r in result.readings] == list(PORTS)
    assert result.failed == ()


def test_readings_are_calibrated_and_stamped_when_taken() -> None:
    sweep, _, _, sensors = make_sweep()
    sweep.initialise(require_all=True)
    truth = dict(zip(PORTS, np.linspace(0.001, 0.017, len(PORTS))))
    for name, value in truth.items():
        set_displacement(sensors, name, value)
    result = sweep.sweep()
    for reading in result.readings:
        # Nominal calibration is the fake's exact inverse: only count quantisation remains.
        assert reading.displacement_m == pytest.approx(truth[reading.channel], abs=2e-6)
        assert reading.in_range
    stamps = [reading.stamp_s for reading in result.readings]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    assert result.started_s < stamps[0] and stamps[-1] < result.finished_s
    assert sweep.statistics().last_s == pytest.approx(result.finished_s - result.started_s)


def test_dead_sensor_is_retried_then_stale_while_others_keep_reading() -> None:
    sweep, bus, _, sensors = make_sweep(retries=2)
    sweep.initialise(require_all=True)
    sensors['ma2'].responsive = False
    bus.clear_log()
    result = sweep.sweep()
    assert result.failed == ('ma2',)
    assert [r.channel for r in result.readings] == [n for n in PORTS if n != 'ma2']
    ma2_reads = [t for t in bus.log if t.op == 'read_word' and not t.ok]
    assert len(ma2_reads) == 3                       # 1 attempt + 2 retries, then give up
    health = {h.channel: h for h in sweep.health()}
    assert health['ma2'].stale and health['ma2'].retries == 2
    assert 'Errno 121' in health['ma2'].last_error
    assert not any(h.stale for name, h in health.items() if name != 'ma2')


def test_stale_sensor_comes_back_by_itself_reinitialised() -> None:
    sweep, bus, _, sensors = make_sweep(retries=1)
    sweep.initialise(require_all=True)
    sensors['ta2'].responsive = False
    sweep.sweep()
    sweep.sweep()
    sensors['ta2'].power_cycle()           # it browned out: PS_SD set again
    sensors['ta2'].responsive = True
    bus.clear_log()
    result = sweep.sweep()
    # Recovery re-checks the ID and rewrites the configuration, then waits one sensor period.
    ta2_ops = [(t.op, t.command) for t in bus.log if t.address == 0x60 and t.ok]
    assert ('read_word', reg.ID) in ta2_ops and ('write_word', reg.PS_CONF1) in ta2_ops
    assert result.warming_up == ('ta2',) and result.failed == ()
    result = sweep.sweep()
    assert 'ta2' in [r.channel for r in result.readings]
    health = {h.channel: h for h in sweep.health()}['ta2']
    assert not health.stale and health.recoveries == 1
    assert sensors['ta2'].measuring


def test_power_on_reset_between_sweeps_is_detected_and_repaired() -> None:
    sweep, _, _, sensors = make_sweep()
    sweep.initialise(require_all=True)
    sweep.sweep()
    sensors['pa2'].power_cycle()            # reads a frozen 0 with PS_SD = 1
    result = sweep.sweep()
    assert result.warming_up == ('pa2',) and 'pa2' not in [r.channel for r in result.readings]
    assert sensors['pa2'].measuring
    result = sweep.sweep()
    reading = next(r for r in result.readings if r.channel == 'pa2')
    assert reading.counts > 0 and math.isfinite(reading.displacement_m)
    assert {h.channel: h for h in sweep.health()}['pa2'].resets_detected == 1


def test_mux_that_stops_answering_once_is_reinitialised() -> None:
    sweep, bus, mux, _ = make_sweep()
    sweep.initialise(require_all=True)
    mux.fail_next(1)
    result = sweep.sweep()
    assert result.failed == () and result.mux_ok
    statistics = sweep.statistics()
    assert statistics.mux_reinitialisations == 1


def test_dead_mux_fails_every_channel_and_recovers_later() -> None:
    sweep, _, mux, _ = make_sweep()
    sweep.initialise(require_all=True)
    mux.responsive = False
    result = sweep.sweep()
    assert set(result.failed) == set(PORTS) and not result.mux_ok
    assert all(h.stale for h in sweep.health())
    assert not sweep.statistics().mux_ok
    mux.responsive = True
    result = sweep.sweep()
    assert result.failed == () and result.mux_ok
    assert not any(h.stale for h in sweep.health())


def test_missing_sensor_at_start_is_one_clear_error() -> None:
    sweep, _, _, sensors = make_sweep()
    sensors['ta3'].responsive = False
    with pytest.raises(NoDeviceError, match=r'ta3 \(mux port 6\).*Errno 121'):
        sweep.initialise(require_all=True)


def test_missing_mux_at_start_is_one_clear_error() -> None:
    sweep, _, mux, _ = make_sweep()
    mux.responsive = False
    with pytest.raises(NoDeviceError, match='no multiplexer.*0x70'):
        sweep.initialise(require_all=True)


def test_retry_policy_starts_without_the_missing_sensor() -> None:
    sweep, _, _, sensors = make_sweep()
    sensors['pa1'].responsive = False
    assert sweep.initialise(require_all=False) == ('pa1',)
    assert sweep.sweep().failed == ('pa1',)
    sensors['pa1'].responsive = True
    assert sweep.sweep().warming_up == ('pa1',)
    result = sweep.sweep()
    assert result.failed == () and len(result.readings) == len(PORTS)


class ManualClock:
    def __init__(self) -> None:
        self.now_s = 0.0

    def __call__(self) -> float:
        return self.now_s


def test_a_sensor_is_not_read_before_its_first_measurement() -> None:
    clock = ManualClock()
    bus, _, sensors = build_fake_rig_bus(PORTS, clock=clock)
    sweep = SensorSweep(bus, RIG, clock=clock, options=SweepOptions(filter_cutoff_hz=0.0))
    sweep.initialise(require_all=True)
    # Read right after configuring, PS_Data would still be the power-up 0 (the fake latches a
    # measurement only once per sensor period, like the chip).
    assert sensors['pa1'].read_word(reg.PS_DATA) == 0
    result = sweep.sweep()
    assert result.readings == () and set(result.warming_up) == set(PORTS)
    assert result.failed == ()
    clock.now_s = sweep.sensor_period_s
    result = sweep.sweep()
    assert len(result.readings) == len(PORTS)
    assert all(r.counts > 0 and r.in_range for r in result.readings)


def test_reading_outside_the_course_is_flagged_not_clipped() -> None:
    sweep, _, _, sensors = make_sweep(range_tolerance_m=0.0005)
    sweep.initialise(require_all=True)
    set_displacement(sensors, 'ta1', 0.0195)     # beyond the 18 mm course
    set_displacement(sensors, 'ta2', 0.0183)     # inside the tolerance
    result = {r.channel: r for r in sweep.sweep().readings}
    assert not result['ta1'].in_range
    assert result['ta1'].displacement_m == pytest.approx(0.0195, abs=5e-6)
    assert result['ta1'].filtered_m == result['ta1'].displacement_m
    assert result['ta2'].in_range
    assert {h.channel: h for h in sweep.health()}['ta1'].out_of_range == 1


def test_saturated_counts_are_flagged_even_inside_the_course() -> None:
    sweep, _, _, sensors = make_sweep()
    sweep.initialise(require_all=True)
    set_displacement(sensors, 'pa1', -0.0049)     # 0.1 mm from the optical origin
    reading = sweep.sweep().readings[0]
    assert reading.counts == 0xFFFF and reading.saturated and not reading.in_range
    # 65535 counts calibrate to ~-0.2 mm: within the course tolerance, yet not a measurement.
    assert -0.0005 <= reading.displacement_m < 0.0005
    assert sweep.health()[0].saturated == 1


def test_counts_outside_the_calibration_give_nan_not_a_number_made_up() -> None:
    sweep, _, _, sensors = make_sweep(filter_cutoff_hz=5.0)
    sweep.initialise(require_all=True)
    calibration = RIG.channel('ma1').calibration
    # ambient term c2 = 0: counts 0 from a live sensor make the curve undefined
    sensors['ma1'].response = lambda distance_m: 0.0
    sensors['ma1'].words[reg.PS_CONF1] &= ~reg.PS_SD
    reading = {r.channel: r for r in sweep.sweep().readings}['ma1']
    assert calibration.coefficients[2] == 0.0
    assert reading.counts == 0 and math.isnan(reading.displacement_m) and not reading.valid


def test_filtered_output_matches_lfilter_on_the_same_samples() -> None:
    sweep, _, _, sensors = make_sweep(rate_hz=100.0, filter_cutoff_hz=5.0, filter_order=2)
    sweep.initialise(require_all=True)
    samples, outputs = [], []
    for k in range(60):
        set_displacement(sensors, 'pa1', 0.006 + 0.004 * (k >= 10))   # a 4 mm step
        reading = sweep.sweep().readings[0]
        samples.append(reading.displacement_m)
        outputs.append(reading.filtered_m)
    b, a = signal.butter(2, 5.0, fs=100.0)
    expected, _ = signal.lfilter(b, a, samples, zi=signal.lfilter_zi(b, a) * samples[0])
    np.testing.assert_allclose(outputs, expected, atol=1e-12)


def test_option_validation_names_the_option() -> None:
    with pytest.raises(SweepOptionsError, match='filter_cutoff_hz'):
        SweepOptions(rate_hz=20.0, filter_cutoff_hz=10.0)
    with pytest.raises(SweepOptionsError, match='retries'):
        SweepOptions(retries=-1)
    with pytest.raises(SweepOptionsError, match='rate_hz'):
        SweepOptions(rate_hz=0.0)


def test_changing_the_filter_restarts_it() -> None:
    sweep, _, _, sensors = make_sweep(rate_hz=100.0, filter_cutoff_hz=2.0)
    sweep.initialise(require_all=True)
    sweep.sweep()
    set_displacement(sensors, 'pa1', 0.012)
    lagging = sweep.sweep().readings[0]
    assert lagging.filtered_m < 0.0119
    sweep.set_options(replace(sweep.options, filter_cutoff_hz=3.0))
    restarted = sweep.sweep().readings[0]
    assert restarted.filtered_m == pytest.approx(0.012, abs=5e-6)


def test_close_shuts_the_sensors_down() -> None:
    sweep, _, mux, sensors = make_sweep()
    sweep.initialise(require_all=True)
    sweep.close()
    assert not any(sensor.measuring for sensor in sensors.values())
    assert mux.control == 0
