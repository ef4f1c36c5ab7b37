"""A register-level fake I2C bus with a TCA9548A and VCNL4040s behind it, for tests and demos.

It implements the smbus2 calls the drivers use (``read_byte``, ``write_byte``,
``read_word_data``, ``write_word_data``, ``close``), routes each transaction by address and
models the two chips as their datasheets describe them (see
:mod:`gastro_description.registers.vcnl4040_tca9548a`):

* TCA9548A: one control register, no register pointer; the last byte written is stored; a
  read returns it; power-up value 0x00. Downstream devices are reachable only while their
  channel's bit is set. Two enabled channels that both hold a device at the addressed address
  are a bus conflict (both drive SDA): :class:`BusConflictError`, a loud test failure.
* VCNL4040: word registers with the datasheet's power-up defaults (PS_CONF1 = 0x0001: PS_SD
  set, the sensor is shut down), ID 0x0186, read-only data registers. PS_Data keeps its last
  value (0 after power-up) while PS_SD is set; when powered it follows a settable true
  distance through a reflected-light curve scaled by LED current, integration time and
  multi-pulse count, saturating at 4095 (12-bit) or 65535 (16-bit, PS_HD). Given a ``clock``,
  PS_Data changes only once per sample period (integration time x duty), the first time one
  period after PS_SD was cleared, as on the chip; without one every read measures afresh.
* Faults: any chip can stop answering (``responsive = False``) or NACK its next n
  transactions (``fail_next``); both raise ``OSError(EREMOTEIO)`` as Linux i2c-dev does. A
  VCNL4040 can be power-cycled (back to the defaults).

Every transaction is logged as a :class:`Transaction` with the bytes in wire order (word data
low byte first), so tests assert exact traffic. Misuse that a real chip would not survive
silently (byte access to the word-only VCNL4040, undefined command codes) raises
:class:`FakeProtocolError`.
"""

from __future__ import annotations

import errno
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

from gastro_description.registers import vcnl4040_tca9548a as reg

__all__ = [
    'DEFAULT_GAIN_COUNTS_M2',
    'DEFAULT_ORIGIN_OFFSET_M',
    'BusConflictError',
    'FakeI2CBus',
    'FakeProtocolError',
    'FakeTca9548a',
    'FakeVcnl4040',
    'MovingTarget',
    'Transaction',
    'build_fake_rig_bus',
    'i2c_bits',
    'inverse_square_response',
]

#: Counts x m^2 of the default reflected-light curve at 200 mA, 1T, 1 pulse: chosen so that the
#: rig's nominal calibration (displacement = -5 mm + 1.2247 / sqrt(counts)) is its exact inverse.
DEFAULT_GAIN_COUNTS_M2 = 1.2247 ** 2
#: The sensor's optical origin sits 5 mm in front of the bellows' zero.
DEFAULT_ORIGIN_OFFSET_M = 0.005


class BusConflictError(RuntimeError):
    """Several devices answered one address at once (two mux channels enabled at 0x60)."""


class FakeProtocolError(RuntimeError):
    """A transaction the modelled chip does not support (a driver bug, not a bus fault)."""


@dataclass(frozen=True)
class Transaction:
    """One SMBus transaction as it appeared on the wire.

    ``op``: ``write_byte`` | ``read_byte`` | ``write_word`` | ``read_word``; ``data``: the data
    bytes in wire order (words low byte first); ``ok``: False when it was NACKed.
    """

    op: str
    address: int
    command: int | None
    data: bytes
    ok: bool = True


def i2c_bits(transaction: Transaction) -> int:
    """SCL clock periods of a transaction (START, 9 bits per byte incl. ACK, rep. START, STOP)."""
    if transaction.op in ('write_byte', 'read_byte'):
        return 1 + 9 + 9 + 1
    if transaction.op == 'write_word':
        return 1 + 9 + 9 + 18 + 1
    if transaction.op == 'read_word':
        return 1 + 9 + 9 + 1 + 9 + 18 + 1
    raise ValueError(f'unknown transaction {transaction.op!r}')


def _nack() -> OSError:
    return OSError(errno.EREMOTEIO, 'Remote I/O error')


class _FakeChip:
    """Fault injection shared by the fake chips."""

    def __init__(self, address: int) -> None:
        self.address = address
        self.responsive = True
        self._failures_left = 0

    def fail_next(self, count: int = 1) -> None:
        """NACK the next ``count`` transactions addressed to this chip."""
        self._failures_left += count

    def acknowledge(self) -> None:
        """Raise the OSError a NACK gives, if this chip is not answering now."""
        if not self.responsive:
            raise _nack()
        if self._failures_left > 0:
            self._failures_left -= 1
            raise _nack()


class FakeTca9548a(_FakeChip):
    """TCA9548A 8-channel switch: control register + downstream devices per channel."""

    def __init__(self, address: int = 0x70) -> None:
        if address not in reg.TCA9548A_ADDRESSES:
            raise ValueError(f'TCA9548A address must be 0x70..0x77, got 0x{address:02X}')
        super().__init__(address)
        self.control = reg.TCA9548A_DESELECT_ALL
        self._channels: dict[int, list[object]] = {port: [] for port in range(8)}

    def attach(self, port: int, device: object) -> None:
        """Wire ``device`` (a fake chip with ``address``) to downstream channel ``port``."""
        if not 0 <= port < reg.TCA9548A_CHANNELS:
            raise ValueError(f'port must be 0..7, got {port}')
        self._channels[port].append(device)

    def power_cycle(self) -> None:
        """Reset: every channel deselected."""
        self.control = reg.TCA9548A_DESELECT_ALL

    def downstream(self, address: int) -> list[object]:
        """Devices at ``address`` on the currently enabled channels."""
        return [device for port, devices in self._channels.items() if self.control >> port & 1
                for device in devices if getattr(device, 'address', None) == address]

    # SMBus view of the control register: the last byte received is kept (datasheet), a read
    # returns it.
    def write_byte(self, value: int) -> None:
        self.control = value & 0xFF

    def read_byte(self) -> int:
        return self.control

    def write_word(self, command: int, word: int) -> None:
        self.control = (word >> 8) & 0xFF

    def read_word(self, command: int) -> int:
        self.control = command & 0xFF
        return self.control | self.control << 8


def inverse_square_response(*, gain_counts_m2: float = DEFAULT_GAIN_COUNTS_M2,
                            crosstalk_counts: float = 0.0) -> Callable[[float], float]:
    """Counts at the reference setting (200 mA, 1T, 1 pulse) for a target ``distance_m`` away.

    Reflected IRED power falls with the square of the distance; ``crosstalk_counts`` is light
    that reaches the photodiode without the target (cover glass, housing).
    """
    def response(distance_m: float) -> float:
        if distance_m <= 0.0:
            return math.inf
        return crosstalk_counts + gain_counts_m2 / (distance_m * distance_m)
    return response


class FakeVcnl4040(_FakeChip):
    """A VCNL4040's register file and proximity channel."""

    READ_ONLY = (reg.PS_DATA, reg.ALS_DATA, reg.WHITE_DATA, reg.INT_FLAG, reg.ID)

    def __init__(self, *, address: int = reg.VCNL4040_ADDRESS, distance_m: float = 0.011,
                 response: Callable[[float], float] | None = None,
                 noise: Callable[[], float] | None = None,
                 clock: Callable[[], float] | None = None) -> None:
        super().__init__(address)
        self.distance_m = distance_m
        self.response = response or inverse_square_response()
        self.noise = noise
        self.clock = clock
        self.ignored_writes: list[tuple[int, int]] = []
        self.power_cycle()

    def power_cycle(self) -> None:
        """Power-up state: datasheet defaults, PS shut down, no measurement yet."""
        self.words: dict[int, int] = dict(reg.VCNL4040_POWER_UP_WORDS)
        self.words.update({reg.PS_DATA: 0, reg.ALS_DATA: 0, reg.WHITE_DATA: 0, reg.INT_FLAG: 0,
                           reg.ID: reg.ID_DEVICE_ID})
        self._next_sample_s: float | None = None

    def sample_period_s(self) -> float:
        """Integration time x duty denominator of the current PS_CONF1."""
        conf1 = self.words[reg.PS_CONF1]
        it_factor = tuple(reg.PS_IT_FACTORS.values())[reg.field_value(conf1, reg.PS_IT)]
        duty = tuple(reg.PS_DUTY_CODES)[reg.field_value(conf1, reg.PS_DUTY)]
        return reg.PS_1T_S * it_factor * duty

    @property
    def measuring(self) -> bool:
        return not self.words[reg.PS_CONF1] & reg.PS_SD

    def counts_now(self) -> int:
        """What a proximity measurement gives at the current distance and configuration."""
        conf1, conf3 = self.words[reg.PS_CONF1], self.words[reg.PS_CONF3]
        it_factor = tuple(reg.PS_IT_FACTORS.values())[reg.field_value(conf1, reg.PS_IT)]
        pulses = (1, 2, 4, 8)[reg.field_value(conf3, reg.PS_MPS)]
        led_ma = tuple(reg.LED_I_CODES)[reg.field_value(conf3, reg.LED_I)]
        counts = self.response(self.distance_m) * it_factor * pulses * led_ma / 200.0
        if self.noise is not None:
            counts += self.noise()
        full_scale = 0xFFFF if conf1 & reg.PS_HD else 0x0FFF
        if not math.isfinite(counts):
            return full_scale
        return int(min(max(round(counts), 0), full_scale))

    def write_word(self, command: int, word: int) -> None:
        if command not in self.words:
            raise FakeProtocolError(f'VCNL4040 has no command code 0x{command:02X}')
        if command in self.READ_ONLY:
            self.ignored_writes.append((command, word))
            return
        was_measuring = self.measuring
        self.words[command] = word & 0xFFFF
        if self.clock is not None and self.measuring and not was_measuring:
            self._next_sample_s = self.clock() + self.sample_period_s()

    def read_word(self, command: int) -> int:
        if command not in self.words:
            raise FakeProtocolError(f'VCNL4040 has no command code 0x{command:02X}')
        if command == reg.PS_DATA and self.measuring:
            if self.clock is None:
                self.words[reg.PS_DATA] = self.counts_now()
            else:
                now_s = self.clock()
                if self._next_sample_s is not None and now_s >= self._next_sample_s:
                    self.words[reg.PS_DATA] = self.counts_now()
                    period_s = self.sample_period_s()
                    periods = math.floor((now_s - self._next_sample_s) / period_s) + 1
                    self._next_sample_s += periods * period_s
        return self.words[command]

    def write_byte(self, value: int) -> None:
        raise FakeProtocolError('VCNL4040 only speaks the SMBus word protocol (write_byte used)')

    def read_byte(self) -> int:
        raise FakeProtocolError('VCNL4040 only speaks the SMBus word protocol (read_byte used)')


class FakeI2CBus:
    """The upstream bus: routes each transaction by address, logs it in wire order."""

    def __init__(self, devices: Iterable[object] = ()) -> None:
        self._devices: list[object] = list(devices)
        self.log: list[Transaction] = []
        self.closed = False

    def attach(self, device: object) -> None:
        """Put a fake chip (mux or sensor) directly on this bus."""
        self._devices.append(device)

    def clear_log(self) -> None:
        self.log.clear()

    def _route(self, address: int) -> _FakeChip:
        if self.closed:
            raise OSError(errno.EBADF, 'Bad file descriptor')
        found = [device for device in self._devices if device.address == address]
        for device in self._devices:
            if isinstance(device, FakeTca9548a) and device.responsive:
                found.extend(device.downstream(address))
        if len(found) > 1:
            raise BusConflictError(
                f'{len(found)} devices answer address 0x{address:02X} at once (several mux '
                'channels enabled?)')
        if not found:
            raise _nack()
        return found[0]

    def _transact(self, op: str, address: int, command: int | None,
                  run: Callable[[_FakeChip], bytes]) -> bytes:
        try:
            device = self._route(address)
            device.acknowledge()
        except OSError:
            self.log.append(Transaction(op, address, command, b'', ok=False))
            raise
        data = run(device)
        self.log.append(Transaction(op, address, command, data))
        return data

    # --- smbus2 interface -------------------------------------------------------------------
    def write_byte(self, i2c_addr: int, value: int, force: bool | None = None) -> None:
        byte = bytes([value & 0xFF])
        self._transact('write_byte', i2c_addr, None,
                       lambda device: (device.write_byte(value & 0xFF), byte)[1])

    def read_byte(self, i2c_addr: int, force: bool | None = None) -> int:
        return self._transact('read_byte', i2c_addr, None,
                              lambda device: bytes([device.read_byte() & 0xFF]))[0]

    def write_word_data(self, i2c_addr: int, register: int, value: int,
                        force: bool | None = None) -> None:
        data = (value & 0xFFFF).to_bytes(2, 'little')
        self._transact('write_word', i2c_addr, register,
                       lambda device: (device.write_word(register, value & 0xFFFF), data)[1])

    def read_word_data(self, i2c_addr: int, register: int, force: bool | None = None) -> int:
        data = self._transact(
            'read_word', i2c_addr, register,
            lambda device: (device.read_word(register) & 0xFFFF).to_bytes(2, 'little'))
        return int.from_bytes(data, 'little')

    def close(self) -> None:
        self.closed = True


class MovingTarget:
    """A simple moving target for the fake rig: a sinusoid around neutral, phase along the antrum.

    ``displacement_m(t, k)`` for channel index k; the fake sensors see the distance
    ``origin_offset_m + displacement``.
    """

    def __init__(self, *, neutral_m: float, amplitude_m: float, period_s: float,
                 phase_step_rad: float = 0.6) -> None:
        if period_s <= 0.0:
            raise ValueError(f'period_s must be > 0, got {period_s}')
        self.neutral_m = neutral_m
        self.amplitude_m = amplitude_m
        self.period_s = period_s
        self.phase_step_rad = phase_step_rad

    def displacement_m(self, t_s: float, index: int) -> float:
        phase = 2.0 * math.pi * t_s / self.period_s - self.phase_step_rad * index
        return self.neutral_m + self.amplitude_m * math.sin(phase)


def build_fake_rig_bus(mux_ports: Mapping[str, int], *, mux_address: int = 0x70,
                       sensor_address: int = reg.VCNL4040_ADDRESS,
                       origin_offset_m: float = DEFAULT_ORIGIN_OFFSET_M,
                       neutral_m: float = 0.006,
                       noise: Callable[[], float] | None = None,
                       clock: Callable[[], float] | None = None,
                       ) -> tuple[FakeI2CBus, FakeTca9548a, dict[str, FakeVcnl4040]]:
    """One mux at ``mux_address`` with one fake VCNL4040 on each channel's port."""
    mux = FakeTca9548a(mux_address)
    sensors: dict[str, FakeVcnl4040] = {}
    for name, port in mux_ports.items():
        sensor = FakeVcnl4040(address=sensor_address, distance_m=origin_offset_m + neutral_m,
                              noise=noise, clock=clock)
        mux.attach(port, sensor)
        sensors[name] = sensor
    return FakeI2CBus([mux]), mux, sensors
