"""Scaling, pin map and backends, observed at the fake devices' registers."""

from __future__ import annotations

import pytest

from gastro_actuation.outputs import DryRunBackend, I2cBackend, RegulatorScaling, volts_to_counts
from gastro_actuation.safety import ChannelOutput, Line
from gastro_description.rig import load_rig
from gastro_testing.fake_actuation_bus import FakeI2cBus, FakeMcp23017, FakePca9685

RIG = load_rig()
PWM, GPIO = RIG.hardware.pwm_address, RIG.hardware.gpio_address


def fake_backend() -> tuple[I2cBackend, FakePca9685, FakeMcp23017, FakeI2cBus]:
    pwm, gpio = FakePca9685(PWM), FakeMcp23017(GPIO)
    bus = FakeI2cBus([pwm, gpio])
    backend = I2cBackend(RIG, bus, name='fake', delay=lambda s: None)
    backend.start()
    return backend, pwm, gpio, bus


def frame(**per_channel: tuple[float, float, Line]) -> list[ChannelOutput]:
    outputs = []
    for name in RIG.channel_names:
        pressure, vacuum, line = per_channel.get(name, (0.0, 0.0, Line.VACUUM))
        outputs.append(ChannelOutput(name, pressure, vacuum, line))
    return outputs


def test_regulator_scaling_follows_the_itv_datasheets() -> None:
    scaling = RegulatorScaling.from_pneumatics(RIG.pneumatics)
    # ITV0030: 0-10 V for 0-0.5 MPa; ITV0090: 0-10 V for 0 to -100 kPa.
    assert scaling.pressure_volts(150e3) == pytest.approx(3.0)
    assert scaling.pressure_volts(500e3) == pytest.approx(10.0)
    assert scaling.vacuum_volts(-80e3) == pytest.approx(8.0)
    # 12-bit duty: 3 V of 10 V -> 1228.8 -> 1229 counts; 8 V -> 3276.8 -> 3277; full -> full ON.
    assert volts_to_counts(3.0, 10.0) == 1229
    assert volts_to_counts(8.0, 10.0) == 3277
    assert volts_to_counts(10.0, 10.0) == 4096
    assert volts_to_counts(0.0, 10.0) == 0
    with pytest.raises(ValueError):
        volts_to_counts(float('nan'), 10.0)


def test_start_leaves_every_output_safe() -> None:
    backend, pwm, gpio, _ = fake_backend()
    assert all(pwm.duty(pin) == 0.0 for pin in range(16))
    assert gpio.driven_mask == 0x7F  # solenoid pins GPA0..6 are outputs, all low
    assert not any(gpio.driven_high(pin) for pin in range(16))
    assert pwm.frequency_hz == pytest.approx(25e6 / (4096 * 6))


def test_frame_reaches_the_right_pins() -> None:
    backend, pwm, gpio, _ = fake_backend()
    backend.write(0.0, frame(pa1=(150e3, 0.0, Line.PRESSURE), ta3=(0.0, -80e3, Line.VACUUM)))
    pa1, ta3 = RIG.channel('pa1'), RIG.channel('ta3')
    assert pwm.duty(pa1.pressure_regulator_pin) * 4096 == 1229
    assert pwm.duty(ta3.vacuum_regulator_pin) * 4096 == 3277
    assert gpio.driven_high(pa1.solenoid_pin)       # energized = pressure line
    assert not gpio.driven_high(ta3.solenoid_pin)   # de-energized = vacuum line
    others = set(range(16)) - {pa1.pressure_regulator_pin, ta3.vacuum_regulator_pin}
    assert all(pwm.duty(pin) == 0.0 for pin in others)


def test_regulators_go_down_before_the_solenoid_and_up_after_it() -> None:
    backend, _, _, bus = fake_backend()
    backend.write(0.0, frame(pa1=(100e3, 0.0, Line.PRESSURE)))
    start = len(bus.transactions)
    # One frame that zeroes pa1's pressure regulator, moves its solenoid and raises ma1's vacuum.
    backend.write(0.01, frame(pa1=(0.0, 0.0, Line.VACUUM), ma1=(0.0, -20e3, Line.VACUUM)))
    writes = [(t.address, t.first) for t in bus.transactions[start:]]
    pa1, ma1 = RIG.channel('pa1'), RIG.channel('ma1')
    zero_pa1 = writes.index((PWM, 0x06 + 4 * pa1.pressure_regulator_pin))
    solenoids = writes.index((GPIO, 0x14))
    raise_ma1 = writes.index((PWM, 0x06 + 4 * ma1.vacuum_regulator_pin))
    assert zero_pa1 < solenoids < raise_ma1


def test_write_safe_and_close() -> None:
    backend, pwm, gpio, bus = fake_backend()
    backend.write(0.0, frame(pa1=(150e3, 0.0, Line.PRESSURE), ma2=(90e3, 0.0, Line.PRESSURE)))
    assert gpio.driven_high(0)
    start = len(bus.transactions)
    backend.close()
    assert [(t.address, t.first, t.data) for t in bus.transactions[start:]] == [
        (PWM, 0xFD, (0x10,)), (GPIO, 0x14, (0, 0))]
    assert all(pwm.duty(pin) == 0.0 for pin in range(16))
    assert not any(gpio.driven_high(pin) for pin in range(16))
    assert bus.closed


def test_write_safe_still_moves_the_solenoids_when_the_pwm_chip_is_gone() -> None:
    backend, _, gpio, bus = fake_backend()
    backend.write(0.0, frame(pa1=(150e3, 0.0, Line.PRESSURE)))
    del bus.devices[PWM]
    with pytest.raises(OSError):
        backend.write_safe()
    assert not gpio.driven_high(0)


def test_dry_run_records_what_the_chips_would_get() -> None:
    backend, pwm, gpio, _ = fake_backend()
    seen = []
    dry = DryRunBackend(RIG, sink=seen.append)
    dry.start()
    outputs = frame(pa2=(42e3, 0.0, Line.PRESSURE), ta1=(0.0, -33e3, Line.VACUUM))
    backend.write(1.5, outputs)
    dry.write(1.5, outputs)
    assert dry.last_write == backend.last_write and seen[-1] == dry.last_write
    for pin, counts in dry.last_write.pwm_counts:
        assert pwm.duty(pin) * 4096 == pytest.approx(counts)
    assert dry.last_write.solenoid_levels == gpio.driven_mask & gpio.pin_levels
    dry.close()
    assert all(counts == 0 for _, counts in dry.last_write.pwm_counts)
    assert dry.last_write.solenoid_levels == 0


def test_fake_bus_state_file_is_written_on_change(tmp_path) -> None:
    import json
    path = tmp_path / 'state.json'
    pwm, gpio = FakePca9685(PWM), FakeMcp23017(GPIO)
    backend = I2cBackend(RIG, FakeI2cBus([pwm, gpio], state_file=path), delay=lambda s: None)
    backend.start()
    backend.write(0.0, frame(pa1=(150e3, 0.0, Line.PRESSURE)))
    state = json.loads(path.read_text())
    assert state['0x40']['duty'][0] == pytest.approx(1229 / 4096)
    assert state['0x20']['driven_high'][0] is True
