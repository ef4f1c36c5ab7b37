"""The actuation node in-process (own Context, real DDS), on sim time, observed at the fake chips.

The test publishes /clock itself, so every timing rule (watchdog, switching time) is checked in
simulated seconds, independent of how loaded the machine is.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, JointState, Range
from std_srvs.srv import SetBool

from gastro_actuation.actuation_node import ActuationNode
from gastro_description.diagnostics import Status, actuation_channel
from gastro_description.rig import load_rig
from gastro_ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS, SENSOR_QOS, STATE_QOS
from gastro_ros.rclpy_private import wait_for_subscriptions
from gastro_ros.stamps import seconds_to_stamp
from gastro_testing.processes import wait_for

pytestmark = pytest.mark.ros

RIG = load_rig()
CHANNELS = RIG.channel_names
NEUTRAL_M = RIG.course.neutral_m
PA1 = RIG.channel('pa1')
WAIT_S = 10.0


class Harness:
    """An actuation node with the fake backend, and a driver node playing sim + controller."""

    def __init__(self, backend: str = 'pca9685', **parameters) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        overrides = [Parameter('backend', value=backend), Parameter('use_sim_time', value=True)]
        if backend != 'dry_run':
            overrides.append(Parameter('bus', value='fake'))   # gastro_testing's fake rig
        overrides += [Parameter(name, value=value) for name, value in parameters.items()]
        self.node = ActuationNode(namespace='gastro', context=self.context,
                                  parameter_overrides=overrides)
        self.driver = rclpy.create_node('actuation_test_driver', namespace='gastro',
                                        context=self.context)
        self.clock_pub = self.driver.create_publisher(Clock, '/clock', 10)
        self.pressure_pubs = {c: self.driver.create_publisher(
            FluidPressure, f'{c}/pressure_cmd', COMMAND_QOS) for c in CHANNELS}
        self.vacuum_pubs = {c: self.driver.create_publisher(
            FluidPressure, f'{c}/vacuum_cmd', COMMAND_QOS) for c in CHANNELS}
        self.displacement_pubs = {c: self.driver.create_publisher(
            Range, f'{c}/displacement', SENSOR_QOS) for c in CHANNELS}
        self.diagnostics: dict[str, object] = {}
        diagnostics_sub = self.driver.create_subscription(
            DiagnosticArray, '/diagnostics', self._on_diagnostics, DIAGNOSTICS_QOS)
        self.outputs: list[JointState] = []
        outputs_sub = self.driver.create_subscription(
            JointState, 'actuation/outputs', self.outputs.append, STATE_QOS)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.driver)
        if backend != 'dry_run':
            self.pwm = self.node.backend.bus.devices[RIG.hardware.pwm_address]
            self.gpio = self.node.backend.bus.devices[RIG.hardware.gpio_address]
        pubs = [self.clock_pub, *self.pressure_pubs.values(), *self.vacuum_pubs.values(),
                *self.displacement_pubs.values()]
        assert wait_for(lambda: all(p.get_subscription_count() > 0 for p in pubs)
                        and diagnostics_sub.get_publisher_count() > 0
                        and outputs_sub.get_publisher_count() > 0,
                        timeout_s=WAIT_S, spin=self.spin), 'actuation node not discovered'
        self.t = 1.0
        self._publish_clock(self.t)
        assert wait_for(lambda: self.node.last_tick_s is not None, timeout_s=WAIT_S,
                        spin=self.spin), 'no tick on sim time'

    def spin(self, timeout_s: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            self.diagnostics[status.name] = status

    def _publish_clock(self, t: float) -> None:
        self.clock_pub.publish(Clock(clock=seconds_to_stamp(t)))

    def step(self, dt: float = 0.005, commands: dict[str, tuple[float, float]] | None = None,
             displacement: dict[str, float] | None = None) -> None:
        """Publish displacements and commands stamped now, then advance the clock by ``dt``."""
        stamp = seconds_to_stamp(self.t)
        commands = commands or {}
        displacements = {c: NEUTRAL_M for c in CHANNELS}
        displacements.update(displacement or {})
        # The node takes what is queued at its next tick (on the clock this test moves): wait
        # until every message is queued at the node, then move the clock.
        waiting = [s for s, _ in self.node._displacement_subscriptions] + [
            s for s, channel, _ in self.node._command_subscriptions if channel in commands]
        for attempt in range(3):
            for channel, value in displacements.items():
                msg = Range(range=value)
                msg.header.stamp = stamp
                self.displacement_pubs[channel].publish(msg)
            if attempt == 0:
                for channel, (pressure, vacuum) in commands.items():
                    for pub, value in ((self.pressure_pubs[channel], pressure),
                                       (self.vacuum_pubs[channel], vacuum)):
                        msg = FluidPressure(fluid_pressure=value)
                        msg.header.stamp = stamp
                        pub.publish(msg)
            if wait_for(lambda: self._queued(waiting), timeout_s=WAIT_S / 3, spin=self.spin):
                break
        else:
            raise AssertionError('messages did not arrive')
        self.t += dt
        self._publish_clock(self.t)
        assert wait_for(lambda: self.node.last_tick_s is not None
                        and self.node.last_tick_s >= self.t - 1e-9,
                        timeout_s=WAIT_S, spin=self.spin), f'no tick at t={self.t}'

    def _queued(self, subscriptions) -> bool:
        """Whether each of the node's (polled) subscriptions has a message waiting."""
        return all(wait_for_subscriptions(self.context, [s], 0) for s in subscriptions)

    def counts(self, pin: int) -> float:
        return self.pwm.duty(pin) * 4096

    def channel_diagnostic(self, channel: str):
        name = actuation_channel(channel)
        self.diagnostics.pop(name, None)
        self.node.diagnostics.publish()
        assert wait_for(lambda: name in self.diagnostics, timeout_s=WAIT_S, spin=self.spin), name
        return self.diagnostics[name]

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.driver.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture()
def harness() -> Iterator[Harness]:
    rig = Harness()
    try:
        yield rig
    finally:
        rig.close()


def values(status) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def run(h: Harness, seconds: float, commands=None, displacement=None, dt: float = 0.005) -> None:
    for _ in range(int(round(seconds / dt))):
        h.step(dt, commands, displacement)



def pressurize_pa1(h: Harness, duration_s: float = 0.04) -> None:
    """Command 75 kPa on pa1 until it is through the solenoid switch: 614 counts on its PWM."""
    run(h, duration_s, commands={'pa1': (75e3, 0.0)})
    # 75 kPa of 500 kPa full scale: 1.5 V of 10 V -> 0.15 * 4096 = 614.4 -> 614 counts.
    assert h.counts(PA1.pressure_regulator_pin) == 614


def test_pressure_command_reaches_the_registers_after_the_switching_time(harness: Harness) -> None:
    h = harness
    h.step(commands={'pa1': (75e3, 0.0)})
    # Solenoid energized at once, the pressure regulator still at 0 V during the switch.
    assert h.gpio.driven_high(PA1.solenoid_pin)
    assert h.counts(PA1.pressure_regulator_pin) == 0
    run(h, 0.03, commands={'pa1': (75e3, 0.0)})
    # 75 kPa of 500 kPa full scale: 1.5 V of 10 V -> 0.15 * 4096 = 614.4 -> 614 counts.
    assert h.counts(PA1.pressure_regulator_pin) == 614
    assert h.counts(PA1.vacuum_regulator_pin) == 0


def test_watchdog_on_sim_time_zeroes_and_recovers(harness: Harness) -> None:
    h = harness
    pressurize_pa1(h, 0.05)
    last_command_t = h.t - 0.005
    run(h, 0.09)  # silence, shorter than the 0.1 s timeout
    assert h.counts(PA1.pressure_regulator_pin) == 614
    while h.t <= last_command_t + 0.1 + 0.006:
        h.step()
    assert h.counts(PA1.pressure_regulator_pin) == 0
    assert not h.gpio.driven_high(PA1.solenoid_pin)  # safe (vacuum) line
    status = h.channel_diagnostic('pa1')
    assert values(status)['condition'] == 'watchdog' and values(status)['watchdog_trips'] == '1'
    run(h, 0.04, commands={'pa1': (75e3, 0.0)})
    assert h.counts(PA1.pressure_regulator_pin) == 614


def test_interlock_cuts_pressure_until_the_bellows_falls_back(harness: Harness) -> None:
    h = harness
    limit = RIG.limits.displacement_interlock_m
    pressurize_pa1(h)
    h.step(commands={'pa1': (75e3, 0.0)}, displacement={'pa1': limit + 2e-4})
    h.step(commands={'pa1': (75e3, 0.0)}, displacement={'pa1': limit + 2e-4})
    assert h.counts(PA1.pressure_regulator_pin) == 0
    status = h.channel_diagnostic('pa1')
    assert values(status)['condition'] == 'interlock'
    assert values(status)['interlock_trips'] == '1'
    assert values(status)['pressure_inhibit'].startswith('interlock: displacement')
    print(f'\nFIGURE interlock: pressure cut within two ticks of a displacement of '
          f'{(limit + 2e-4) * 1e3:.1f} mm (limit {limit * 1e3:.1f} mm), vacuum still allowed')
    run(h, 0.02, commands={'pa1': (75e3, 0.0)}, displacement={'pa1': limit - 2e-4})
    assert h.counts(PA1.pressure_regulator_pin) == 0  # within the hysteresis band
    run(h, 0.02, commands={'pa1': (75e3, 0.0)}, displacement={'pa1': limit - 1e-3})
    assert h.counts(PA1.pressure_regulator_pin) == 614


def test_switching_order_at_the_registers(harness: Harness) -> None:
    h = harness
    pressurize_pa1(h)
    bus = h.node.backend.bus
    marks = []
    for _ in range(8):
        marks.append((h.t, len(bus.transactions)))
        h.step(commands={'pa1': (0.0, -40e3)})
    marks.append((h.t, len(bus.transactions)))

    def first(predicate) -> float:
        for (t_start, begin), (_, end) in zip(marks, marks[1:]):
            if any(predicate(tr) for tr in bus.transactions[begin:end]):
                return t_start
        raise AssertionError('no such write')

    pwm, gpio = RIG.hardware.pwm_address, RIG.hardware.gpio_address
    zero_pressure = first(lambda tr: tr.address == pwm and
                          tr.first == 0x06 + 4 * PA1.pressure_regulator_pin)
    solenoid = first(lambda tr: tr.address == gpio and tr.first == 0x14)
    set_vacuum = first(lambda tr: tr.address == pwm and
                       tr.first == 0x06 + 4 * PA1.vacuum_regulator_pin)
    assert zero_pressure <= solenoid
    assert set_vacuum - solenoid >= RIG.pneumatics.solenoid_switch_time_s - 1e-6
    index_zero = next(i for i, tr in enumerate(bus.transactions) if tr.address == pwm and
                      tr.first == 0x06 + 4 * PA1.pressure_regulator_pin and tr.data[3] == 0x10)
    index_solenoid = max(i for i, tr in enumerate(bus.transactions) if tr.address == gpio)
    assert index_zero < index_solenoid
    # -40 kPa of -100 kPa: 4 V -> 1638.4 -> 1638 counts.
    assert h.counts(PA1.vacuum_regulator_pin) == 1638
    assert h.counts(PA1.pressure_regulator_pin) == 0


def test_clamping_and_refusals_are_reported(harness: Harness) -> None:
    h = harness
    run(h, 0.04, commands={'pa1': (400e3, 0.0)})
    # Clamped to the rig limit 95 kPa: 1.9 V -> 0.19 * 4096 = 778.24 -> 778 counts.
    assert h.counts(PA1.pressure_regulator_pin) == 778
    h.step(commands={'pa1': (math.nan, 0.0)})
    assert h.counts(PA1.pressure_regulator_pin) == 778  # kept, not applied
    status = h.channel_diagnostic('pa1')
    assert status.message == 'command refused (last_refusal)'
    assert values(status)['last_refusal'].startswith('pressure_cmd is nan')
    assert int(values(status)['limits_hit']) >= 1
    # fault-injection suite: every bad command over DDS is refused with its reason on
    # /diagnostics, and the registers keep the last good value through all of them
    reasons = {}
    for name, command, expected in (('inf', (math.inf, 0.0), 'pressure_cmd is inf'),
                                    ('wrong sign', (-20e3, 0.0), 'pressure_cmd'),
                                    ('contradictory', (50e3, -10e3), 'contradictory')):
        h.step(commands={'pa1': command})
        status = h.channel_diagnostic('pa1')
        reason = values(status)['last_refusal']
        assert status.message == 'command refused (last_refusal)', (name, status.message)
        assert reason.startswith(expected), (name, reason)
        assert h.counts(PA1.pressure_regulator_pin) == 778, name
        assert h.counts(PA1.vacuum_regulator_pin) == 0, name
        reasons[name] = reason
    print('\nFIGURE bad commands (NaN, inf, wrong sign, contradictory): 4 of 4 refused with the '
          'reason on /diagnostics, pa1 kept 778 counts (95 kPa) and 0 vacuum through all; '
          + '; '.join(f'{name}: {reason!r}' for name, reason in reasons.items()))


def test_emergency_stop_latches_until_released(harness: Harness) -> None:
    h = harness
    client = h.driver.create_client(SetBool, 'actuation/emergency_stop')
    assert client.wait_for_service(timeout_sec=WAIT_S)

    def call(data: bool) -> SetBool.Response:
        future = client.call_async(SetBool.Request(data=data))
        assert wait_for(future.done, timeout_s=WAIT_S, spin=h.spin)
        return future.result()

    commands = {c: (60e3, 0.0) for c in CHANNELS}
    run(h, 0.04, commands=commands)
    assert all(h.counts(c.pressure_regulator_pin) > 0 for c in RIG.channels)
    asked = time.monotonic()
    assert call(True).success
    print(f'\nFIGURE e-stop: every output safe within {(time.monotonic() - asked) * 1e3:.1f} ms '
          'of the service call (registers checked when it answered), latched')
    assert all(h.pwm.duty(pin) == 0.0 for pin in range(16))
    assert not any(h.gpio.driven_high(pin) for pin in range(16))
    run(h, 0.2, commands=commands)  # commands keep coming: still latched
    assert all(h.pwm.duty(pin) == 0.0 for pin in range(16))
    assert wait_for(lambda: 'actuation: emergency stop' in h.diagnostics and
                    h.diagnostics['actuation: emergency stop'].level == b'\x02',
                    timeout_s=WAIT_S, spin=h.spin)
    response = call(False)
    assert response.success and 'released' in response.message
    run(h, 0.04, commands=commands)
    assert all(h.counts(c.pressure_regulator_pin) == 492 for c in RIG.channels)  # 1.2 V


def test_parameters_are_validated_at_run_time(harness: Harness) -> None:
    node = harness.node
    result = node.set_parameters([Parameter('command_timeout_s', value=-1.0)])[0]
    assert not result.successful and 'command_timeout_s' in result.reason
    assert node.core.config.command_timeout_s == RIG.limits.command_timeout_s
    result = node.set_parameters([Parameter('rate_hz', value=10.0)])[0]
    assert not result.successful and 'read-only' in result.reason
    result = node.set_parameters([Parameter('command_timeout_s', value=0.005)])[0]
    assert not result.successful and 'two ticks' in result.reason  # 200 Hz: 10 ms minimum
    result = node.set_parameters([Parameter('command_timeout_s', value=0.25)])[0]
    assert result.successful and node.core.config.command_timeout_s == 0.25


def test_safety_limits_are_on_diagnostics_from_the_start(harness: Harness) -> None:
    """What the watchdog and the clamps run on, SI, beside the rig file it came from."""
    h = harness

    def limits(timeout_s: str) -> dict[str, str]:
        # the status showing this watchdog (a publication already on its way may show the last)
        name = Status.ACTUATION_SAFETY_LIMITS

        def shown() -> bool:
            return name in h.diagnostics and \
                values(h.diagnostics[name])['command_timeout_s'] == timeout_s
        h.node.diagnostics.publish()
        assert wait_for(shown, timeout_s=WAIT_S, spin=h.spin), h.diagnostics.get(name)
        return values(h.diagnostics[name])
    reported = limits('0.1')
    assert float(reported['pressure_max_pa']) == RIG.limits.pressure_max_pa
    assert float(reported['vacuum_min_pa']) == RIG.limits.vacuum_min_pa
    assert float(reported['command_timeout_s']) == RIG.limits.command_timeout_s
    assert float(reported['displacement_interlock_m']) == RIG.limits.displacement_interlock_m
    assert float(reported['solenoid_switch_time_s']) == RIG.pneumatics.solenoid_switch_time_s
    assert reported['rig_file'] == RIG.source and reported['safe_line'] == 'vacuum'
    assert h.node.set_parameters([Parameter('command_timeout_s', value=0.25)])[0].successful
    limits('0.25')


def test_destroying_the_node_leaves_outputs_safe(harness: Harness) -> None:
    h = harness
    run(h, 0.04, commands={'pa1': (75e3, 0.0)})
    assert h.gpio.driven_high(PA1.solenoid_pin)
    h.node.destroy_node()
    assert all(h.pwm.duty(pin) == 0.0 for pin in range(16))
    assert not any(h.gpio.driven_high(pin) for pin in range(16))
    assert h.node.backend.bus.closed


def test_a_vanished_chip_latches_the_emergency_stop_until_it_answers_again(
        harness: Harness) -> None:
    h = harness
    client = h.driver.create_client(SetBool, 'actuation/emergency_stop')
    assert client.wait_for_service(timeout_sec=WAIT_S)

    def call(data: bool) -> SetBool.Response:
        future = client.call_async(SetBool.Request(data=data))
        assert wait_for(future.done, timeout_s=WAIT_S, spin=h.spin)
        return future.result()

    run(h, 0.04, commands={'pa1': (75e3, 0.0)})
    devices = h.node.backend.bus.devices
    pwm = devices.pop(RIG.hardware.pwm_address)  # PCA9685 unplugged / brown-out
    h.step(commands={'pa1': (90e3, 0.0)})
    assert not h.gpio.driven_high(PA1.solenoid_pin)  # solenoids still went safe
    assert h.node.core.emergency_stopped
    h.node.diagnostics.publish()
    assert wait_for(lambda: 'actuation: backend' in h.diagnostics and
                    h.diagnostics['actuation: backend'].level == b'\x02',
                    timeout_s=WAIT_S, spin=h.spin)
    response = call(False)
    assert not response.success and 'still latched' in response.message
    pwm.power_up()  # it comes back as after a power cycle: asleep, 200 Hz, all off
    devices[RIG.hardware.pwm_address] = pwm
    assert call(False).success
    assert pwm.registers[0xFE] == 5 and not pwm.asleep  # reconfigured before release
    run(h, 0.04, commands={'pa1': (75e3, 0.0)})
    assert h.counts(PA1.pressure_regulator_pin) == 614


def test_dry_run_publishes_what_would_be_written() -> None:
    h = Harness(backend='dry_run')
    try:
        run(h, 0.04, commands={'pa1': (75e3, 0.0), 'ta3': (0.0, -25e3)})
        assert wait_for(lambda: len(h.outputs) > 0, timeout_s=WAIT_S, spin=h.spin)
        msg = h.outputs[-1]
        levels = dict(zip(msg.name, msg.position))
        assert levels['pa1/pressure_regulator_v'] == pytest.approx(1.5)
        assert levels['pa1/solenoid_energized'] == 1.0
        assert levels['ta3/vacuum_regulator_v'] == pytest.approx(2.5)
        assert levels['ta3/solenoid_energized'] == 0.0
        last = h.node.backend.last_write
        counts = dict(last.pwm_counts)
        assert counts[PA1.pressure_regulator_pin] == 614
        assert last.solenoid_levels == 1 << PA1.solenoid_pin
    finally:
        h.close()


def test_shipped_parameter_file_names_only_declared_parameters() -> None:
    from pathlib import Path

    import yaml
    path = Path(__file__).resolve().parents[1] / 'config' / 'actuation.yaml'
    parameters = yaml.safe_load(path.read_text())['/**/actuation']['ros__parameters']
    assert parameters['backend'] == 'pca9685'
    parameters['backend'] = 'dry_run'  # no I2C adapter here
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = ActuationNode(context=context, parameter_overrides=[
            Parameter(name, value=value) for name, value in parameters.items()])
        for name, value in parameters.items():
            assert node.has_parameter(name), name
            assert node.get_parameter(name).value == value
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_a_stalled_executor_does_not_trip_the_watchdog_while_commands_arrive_on_time() -> None:
    """Load, made deterministic: the node's executor is held for 2.5 watchdog timeouts while a
    publisher in another context keeps sending on time. The tick after the stall first takes
    the commands the middleware received meanwhile and ages them from their receive stamps."""
    import threading
    import time

    context = rclpy.Context()
    rclpy.init(context=context)
    node = ActuationNode(namespace='gastro', context=context,
                         parameter_overrides=[Parameter('bus', value='fake')])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    sender_context = rclpy.Context()
    rclpy.init(context=sender_context)
    sender = rclpy.create_node('watchdog_test_sender', namespace='gastro',
                               context=sender_context)
    pubs = [sender.create_publisher(FluidPressure, f'pa1/{topic}', COMMAND_QOS)
            for topic in ('pressure_cmd', 'vacuum_cmd')]
    displacement_pub = sender.create_publisher(Range, 'pa1/displacement', SENSOR_QOS)
    running = True

    def send() -> None:
        while running:
            stamp = sender.get_clock().now().to_msg()
            for pub in pubs:
                msg = FluidPressure(fluid_pressure=0.0)
                msg.header.stamp = stamp
                pub.publish(msg)
            displacement_pub.publish(Range(range=NEUTRAL_M))
            time.sleep(0.005)
    thread = threading.Thread(target=send, daemon=True)
    try:
        assert wait_for(lambda: all(p.get_subscription_count() > 0 for p in pubs),
                        timeout_s=WAIT_S, spin=lambda s: executor.spin_once(timeout_sec=s))
        thread.start()
        assert wait_for(lambda: node.core.update(node._now_s()).statuses[0].mode == 'active',
                        timeout_s=WAIT_S, spin=lambda s: executor.spin_once(timeout_sec=s))
        timeout = node.core.config.command_timeout_s
        for _ in range(3):
            # The executor is held (nothing of the node runs) while commands keep arriving; then
            # the tick runs first, before any queued command callback, as a loaded executor may.
            time.sleep(2.5 * timeout)
            node._on_timer()
            for _ in range(20):
                executor.spin_once(timeout_sec=0.01)
        status = node.core.update(node._now_s()).statuses[0]
        assert status.watchdog_trips == 0, status
        assert status.mode == 'active'
    finally:
        running = False
        thread.join(timeout=2.0)
        executor.shutdown()
        node.destroy_node()
        sender.destroy_node()
        rclpy.try_shutdown(context=context)
        rclpy.try_shutdown(context=sender_context)
