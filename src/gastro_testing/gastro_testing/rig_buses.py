"""The ``fake:`` bus spec: the whole rig's I2C chips as register-level fakes, behind ``bus``.

A node reaches its hardware through one ``bus`` parameter; ``bus:=fake:<options>`` makes the
node run its real drivers against the fakes of this package instead of ``/dev/i2c-N``. The
nodes find these functions through the entry-point groups ``gastro_sensors.buses`` and
``gastro_actuation.buses`` (``setup.py``), so the runtime packages hold no fake and name none:
without gastro_testing installed, ``fake:`` is an unknown bus.

Options are ``key=value`` pairs separated by ``,``:

sensors (``gastro_sensors.buses``):
  ``period_s`` (20), ``amplitude_m`` (0.004): the moving target, a sinusoid around the rig's
  neutral with a phase step per channel; ``noise_counts`` (0): Gaussian count noise (sd);
  ``dead``: channels whose sensor does not answer, joined by ``+`` (``dead=ta2+ma1``);
  ``control_file``: a JSON file ``{"dead": ["ta2"], "mux_dead": false, "force_n": {"ma1": 1.5}}``
  re-read when it changes, to kill and revive sensors (or the mux) while the node runs, and to
  set the force on a channel's force sensor (a fake ADS1115 per ``adc_address`` of the rig
  file's ``force_sensor`` sections, on the main bus; 0 N where not set).
actuation (``gastro_actuation.buses``):
  ``state_file``: the fake registers as JSON, rewritten on every change (what a test reads).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from gastro_description.rig import Rig
from gastro_testing.fake_actuation_bus import FakeI2cBus, FakeMcp4728, FakeMcp23017, FakePca9685
from gastro_testing.fake_adc import FakeAds1115
from gastro_testing.fake_sensor_bus import (
    DEFAULT_ORIGIN_OFFSET_M,
    FakeI2CBus,
    FakeVcnl4040,
    MovingTarget,
    build_fake_rig_bus,
)

__all__ = ['FakeBusSpecError', 'FakeRigSensorBus', 'open_fake_actuation_bus',
           'open_fake_sensor_bus', 'parse_options']

#: how often (in the node's clock) the sensor bus looks at its control file, s
CONTROL_FILE_POLL_S = 0.05


class FakeBusSpecError(ValueError):
    """A ``fake:`` bus spec with an unknown option or a bad value (names both)."""


def parse_options(text: str, known: Mapping[str, type]) -> dict[str, object]:
    """``'a=1,b=x'`` -> ``{'a': 1.0, 'b': 'x'}`` typed by ``known``; unknown keys refused."""
    options: dict[str, object] = {}
    for item in (part.strip() for part in text.split(',')):
        if not item:
            continue
        key, sep, value = item.partition('=')
        key = key.strip()
        if not sep:
            raise FakeBusSpecError(f"fake bus option {item!r} is not key=value")
        if key not in known:
            raise FakeBusSpecError(f"unknown fake bus option {key!r} (known: "
                                   f"{', '.join(sorted(known))})")
        try:
            options[key] = known[key](value.strip())
        except ValueError:
            raise FakeBusSpecError(f'fake bus option {key}: not a {known[key].__name__}: '
                                   f'{value!r}') from None
    return options


class FakeRigSensorBus(FakeI2CBus):
    """The rig's mux with a fake VCNL4040 per channel, looking at a moving target.

    Before each transaction the sensors' distances follow the target at ``clock()`` (the
    node's clock, so sim time works too), and the dead set follows the control file.
    """

    def __init__(self, rig: Rig, *, clock: Callable[[], float], target: MovingTarget,
                 noise_counts: float = 0.0, dead: tuple[str, ...] = (),
                 control_file: str | None = None) -> None:
        rng = np.random.default_rng(20260101)
        noise = (lambda: float(rng.normal(0.0, noise_counts))) if noise_counts > 0 else None
        hardware = rig.hardware
        inner, self.mux, self.sensors = build_fake_rig_bus(
            {channel.name: channel.mux_port for channel in rig.channels},
            mux_address=hardware.mux_address, sensor_address=hardware.sensor_address,
            neutral_m=rig.course.neutral_m, noise=noise, clock=clock)
        super().__init__(inner._devices)
        self._names = rig.channel_names
        self._clock = clock
        self._target = target
        self.force_n: dict[str, float] = {}
        self.adcs: dict[int, FakeAds1115] = {}
        self._force_sensors = {channel.name: channel.force_sensor for channel in rig.channels
                               if channel.force_sensor is not None}
        for sensor in self._force_sensors.values():
            if sensor.adc_address not in self.adcs:
                self.adcs[sensor.adc_address] = FakeAds1115(address=sensor.adc_address,
                                                            clock=clock)
                self._devices.append(self.adcs[sensor.adc_address])
        self._control_file = Path(control_file) if control_file else None
        self._control_mtime_ns: int | None = None
        self._next_poll_s = float('-inf')
        self.set_dead(dead)

    def set_dead(self, names: tuple[str, ...] | list[str]) -> None:
        unknown = [name for name in names if name not in self._names]
        if unknown:
            raise FakeBusSpecError(f'unknown channels {unknown} (known: {", ".join(self._names)})')
        for name, sensor in self.sensors.items():
            sensor.responsive = name not in names

    def _refresh(self) -> None:
        t_s = self._clock()
        for index, name in enumerate(self._names):
            sensor: FakeVcnl4040 = self.sensors[name]
            sensor.distance_m = DEFAULT_ORIGIN_OFFSET_M + self._target.displacement_m(t_s, index)
        for name, force_sensor in self._force_sensors.items():
            # the bridge's output: its zero plus the force over its sensitivity
            adc = self.adcs[force_sensor.adc_address]
            force = self.force_n.get(name, 0.0)
            volts = force_sensor.zero_v + force / force_sensor.newtons_per_volt
            adc.inputs[force_sensor.positive] = volts
            if force_sensor.negative != 'gnd':
                adc.inputs[force_sensor.negative] = 0.0
        self.log.clear()    # a node never reads the log: keep it from growing for hours
        if self._control_file is not None and t_s >= self._next_poll_s:
            self._next_poll_s = t_s + CONTROL_FILE_POLL_S
            self._read_control_file()

    def _read_control_file(self) -> None:
        try:
            mtime_ns = os.stat(self._control_file).st_mtime_ns
        except FileNotFoundError:
            return
        if mtime_ns == self._control_mtime_ns:
            return
        self._control_mtime_ns = mtime_ns
        try:
            control = json.loads(self._control_file.read_text(encoding='utf-8') or '{}')
            self.set_dead(tuple(control.get('dead', ())))
            self.mux.responsive = not control.get('mux_dead', False)
            self.force_n = {str(k): float(v) for k, v in control.get('force_n', {}).items()}
        except (ValueError, OSError):
            # Half-written by the test at this instant: read it again at the next poll.
            self._control_mtime_ns = None

    def _transact(self, op, address, command, run):  # type: ignore[override]
        self._refresh()
        return super()._transact(op, address, command, run)


def open_fake_sensor_bus(options: str, *, rig: Rig,
                         clock: Callable[[], float]) -> FakeRigSensorBus:
    """Entry point ``gastro_sensors.buses: fake``."""
    values = parse_options(options, {'period_s': float, 'amplitude_m': float,
                                      'noise_counts': float, 'dead': str, 'control_file': str})
    target = MovingTarget(neutral_m=rig.course.neutral_m,
                          amplitude_m=float(values.get('amplitude_m', 0.004)),
                          period_s=float(values.get('period_s', 20.0)))
    dead = tuple(name for name in str(values.get('dead', '')).split('+') if name)
    return FakeRigSensorBus(rig, clock=clock, target=target,
                            noise_counts=float(values.get('noise_counts', 0.0)), dead=dead,
                            control_file=values.get('control_file') or None)


def open_fake_actuation_bus(options: str, *, rig: Rig) -> FakeI2cBus:
    """Entry point ``gastro_actuation.buses: fake``: the rig's regulators' DAC/PWM and GPIO."""
    values = parse_options(options, {'state_file': str})
    hardware = rig.hardware
    if hardware.regulator_output == 'mcp4728':
        regulators = [FakeMcp4728(address) for address in hardware.mcp4728.addresses]
    else:
        regulators = [FakePca9685(hardware.pwm_address)]
    return FakeI2cBus([*regulators, FakeMcp23017(hardware.gpio_address)],
                      state_file=values.get('state_file') or None)
