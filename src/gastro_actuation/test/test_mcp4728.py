"""MCP4728 DAC option: driver bytes against the fake, the fake against the datasheet, backend."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from gastro_actuation.i2c import I2cDeviceError
from gastro_actuation.mcp4728 import Mcp4728, Mcp4728Bank
from gastro_actuation.outputs import I2cBackend
from gastro_actuation.safety import ChannelOutput, Line
from gastro_description.rig import default_rig_file, load_rig, parse_rig
from gastro_testing.fake_actuation_bus import FakeI2cBus, FakeMcp4728, FakeMcp23017, Transaction

ADDRESS = 0x61


def dac_rig():
    document = yaml.safe_load(Path(default_rig_file()).read_text())
    document['/**']['ros__parameters']['rig']['hardware']['regulator_output'] = 'mcp4728'
    return parse_rig(document, source='mcp4728 rig'), document


def test_fake_vout_follows_the_datasheet_formula() -> None:
    chip = FakeMcp4728(ADDRESS, vdd_v=5.0)
    bus = FakeI2cBus([chip])
    # Datasheet Figure 7-4: sequential write A..D: VDD 2048, VDD 4095, internal x2 2048, 4095.
    bus.write_i2c_block_data(ADDRESS, 0x50, [0x08, 0x00, 0x0F, 0xFF, 0x98, 0x00, 0x9F, 0xFF])
    assert chip.vout(0) == pytest.approx(2.5)
    assert chip.vout(1) == pytest.approx(5.0 * 4095 / 4096)
    assert chip.vout(2) == pytest.approx(2.048)
    assert chip.vout(3) == pytest.approx(4.096 * 4095 / 4096)
    assert chip.eeprom_writes == 1
    # Power cycle: input registers reload from EEPROM.
    bus.write_i2c_block_data(ADDRESS, 0x00, [0x00] * 7)
    assert chip.vout(0) == 0.0
    chip.power_up()
    assert chip.vout(0) == pytest.approx(2.5)


def test_configure_and_fast_write_bytes() -> None:
    chip = FakeMcp4728(ADDRESS)
    bus = FakeI2cBus([chip])
    dac = Mcp4728(bus, address=ADDRESS, vref='internal', gain=2)
    dac.configure()
    assert bus.writes() == [Transaction('write', ADDRESS, 0x40, (
        0x90, 0x00, 0x42, 0x90, 0x00, 0x44, 0x90, 0x00, 0x46, 0x90, 0x00))]
    assert all(r.vref_internal and r.gain2 and r.code == 0 for r in chip.input)
    dac.write_codes({1: 0x123, 3: 4095})
    assert bus.writes()[-1] == Transaction('write', ADDRESS, 0x00,
                                           (0x00, 0x01, 0x23, 0x00, 0x00, 0x0F, 0xFF))
    # Fast write keeps VREF and gain: 0x123 / 4096 * 4.096 V.
    assert chip.vout(1) == pytest.approx(0x123 / 1000)
    count = len(bus.transactions)
    dac.write_codes({1: 0x123})
    assert len(bus.transactions) == count  # unchanged: nothing written
    dac.all_off()
    assert [chip.vout(ch) for ch in range(4)] == [0.0] * 4


def test_store_zero_at_power_up_reaches_the_eeprom() -> None:
    chip = FakeMcp4728(ADDRESS)
    chip.eeprom[0].code = 3000  # a previous owner stored a non-zero power-up value
    chip.power_up()
    dac = Mcp4728(FakeI2cBus([chip]), address=ADDRESS)
    dac.store_zero_at_power_up()
    chip.power_up()
    assert all(r.code == 0 for r in chip.input) and all(r.code == 0 for r in chip.eeprom)


def test_driver_refuses_bad_arguments_and_reports_missing_chips() -> None:
    with pytest.raises(ValueError):
        Mcp4728(FakeI2cBus([]), address=0x40)
    with pytest.raises(ValueError):
        Mcp4728(FakeI2cBus([]), vref='vdd', gain=2)
    dac = Mcp4728(FakeI2cBus([]), address=ADDRESS)
    with pytest.raises(ValueError):
        dac.write_codes({0: 4096})
    with pytest.raises(I2cDeviceError, match='MCP4728 at 0x61'):
        dac.configure()
    bank = Mcp4728Bank(FakeI2cBus([]), addresses=[0x61])
    with pytest.raises(ValueError, match='pin 4'):
        bank.write_counts({4: 10})


def test_backend_on_dacs_scales_and_keeps_the_switching_order() -> None:
    rig, _ = dac_rig()
    chips = [FakeMcp4728(address) for address in rig.hardware.mcp4728.addresses]
    gpio = FakeMcp23017(rig.hardware.gpio_address)
    bus = FakeI2cBus([*chips, gpio])
    backend = I2cBackend(rig, bus, name='fake')
    backend.start()
    assert all(chip.vout(ch) == 0.0 for chip in chips for ch in range(4))
    outputs = [ChannelOutput(c, 0.0, 0.0, Line.VACUUM) for c in rig.channel_names]
    outputs[0] = ChannelOutput('pa1', 150e3, 0.0, Line.PRESSURE)
    outputs[6] = ChannelOutput('ta3', 0.0, -80e3, Line.VACUUM)
    backend.write(0.0, outputs)
    op_amp_gain = rig.pneumatics.output_full_scale_v / 4.096

    def regulator_v(pin: int) -> float:
        return chips[pin // 4].vout(pin % 4) * op_amp_gain

    pa1, ta3 = rig.channel('pa1'), rig.channel('ta3')
    assert regulator_v(pa1.pressure_regulator_pin) == pytest.approx(3.0, abs=10 / 4096)
    assert regulator_v(ta3.vacuum_regulator_pin) == pytest.approx(8.0, abs=10 / 4096)
    assert gpio.driven_high(pa1.solenoid_pin)
    start = len(bus.transactions)
    outputs[0] = ChannelOutput('pa1', 0.0, 0.0, Line.VACUUM)
    outputs[1] = ChannelOutput('pa2', 0.0, -20e3, Line.VACUUM)
    backend.write(0.01, outputs)
    kinds = [t.address for t in bus.transactions[start:]]
    addresses = rig.hardware.mcp4728.addresses
    pa2 = rig.channel('pa2')
    lowering = addresses[pa1.pressure_regulator_pin // 4]
    raising = addresses[pa2.vacuum_regulator_pin // 4]
    assert lowering != raising  # different chips, so the order is visible on the bus
    assert kinds.index(lowering) < kinds.index(rig.hardware.gpio_address) < kinds.index(raising)
    assert regulator_v(pa1.pressure_regulator_pin) == 0.0
    assert regulator_v(pa2.vacuum_regulator_pin) == pytest.approx(2.0, abs=10 / 4096)
    backend.close()
    assert all(chip.vout(ch) == 0.0 for chip in chips for ch in range(4))
    assert not any(gpio.driven_high(pin) for pin in range(16))


def test_node_backend_must_match_the_rig(tmp_path: Path) -> None:
    from gastro_testing.processes import isolated_ros_env, run_to_completion
    _, document = dac_rig()
    rig_file = tmp_path / 'dac_rig.yaml'
    rig_file.write_text(yaml.safe_dump(document))
    result = run_to_completion(
        ['ros2', 'run', 'gastro_actuation', 'actuation', '--ros-args',
         '-p', f'rig_file:={rig_file}', '-p', 'backend:=pca9685'],
        env=isolated_ros_env(), timeout_s=60.0)
    assert result.returncode == 2
    assert "hardware.regulator_output 'mcp4728'" in result.stderr
    assert load_rig(rig_file).hardware.regulator_output == 'mcp4728'
