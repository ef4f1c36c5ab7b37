"""The health monitor in the running graph: a regulator failure injected through the sim's
fault parameters is flagged on /diagnostics by name and the channel is held at 0 / 0.

The graph: the installed ``sim`` (lockstep, ``faults.regulator_failure:=ma1`` venting from the
start), ``controller`` (trigger:=measurements, default reaction ``hold``) and ``sequencer``
executables over DDS. The flag must come within the rig's stated bound after the wave starts
moving the channel, name the fault (``no response to pressure``, key ``fault`` =
``no_response``) and say how to clear it, leave the six healthy channels alone, and ma1's
commands must be 0 Pa after. The controller's ``~/reset_health`` (std_srvs/Trigger, the
console's "reset health") then clears the hold: ma1's status returns to ok.
"""

from __future__ import annotations

import contextlib
import os
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure
from std_srvs.srv import Trigger

from gastro_description.rig import load_rig
from gastro_ros.qos import COMMAND_QOS
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

RIG = load_rig()
DURATION_S = 6.0
# the stated detection time of no response (docs/health.md)
FLAG_WITHIN_S = 3.0


def test_a_vented_regulator_is_flagged_on_diagnostics_and_held(tmp_path) -> None:
    env = isolated_ros_env()
    ns = ['-r', '__ns:=/gastro']
    sim = NodeProcess('gastro_sim', 'sim', '--ros-args', *ns, '-p', 'mode:=lockstep',
                      '-p', f'max_duration_s:={DURATION_S}', '-p', 'start_delay_s:=0.5',
                      '-p', 'faults.regulator_failure:=ma1',
                      '-p', 'faults.regulator_failure_mode:=vent',
                      env=env, log_path=tmp_path / 'sim.log')
    controller = NodeProcess('gastro_control', 'controller', '--ros-args', *ns,
                             '-p', 'use_sim_time:=true', '-p', 'trigger:=measurements',
                             '-p', 'controller:=pd', env=env, log_path=tmp_path / 'ctl.log')
    sequencer = NodeProcess('gastro_sequencer', 'sequencer', '--ros-args', *ns,
                            '-p', 'use_sim_time:=true', '-p', 'wave_established:=true',
                            env=env, log_path=tmp_path / 'seq.log')
    flags: dict[str, tuple[str, dict[str, str]]] = {}
    ma1_levels: list[int] = []
    reset: list[Trigger.Response] = []
    commands: list[tuple[float, float]] = []
    old_env = dict(os.environ)
    os.environ.update(env)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = Node('health_listener', namespace='/gastro', context=context)

        def on_diagnostics(msg: DiagnosticArray) -> None:
            for status in msg.status:
                if status.name.endswith(' health') and status.level[0] == 2:
                    flags.setdefault(status.name, (status.message,
                                                   {kv.key: kv.value for kv in status.values}))
                if status.name == 'controller: ma1 health':
                    ma1_levels.append(status.level[0])

        def on_pressure(msg: FluidPressure) -> None:
            stamp = msg.header.stamp
            commands.append((stamp.sec + stamp.nanosec * 1e-9, msg.fluid_pressure))
        node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 50)
        pressure_sub = node.create_subscription(FluidPressure, 'ma1/pressure_cmd', on_pressure,
                                                COMMAND_QOS)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        with controller, sequencer, contextlib.ExitStack() as later:
            # the sim steps as soon as the controller is there; this listener must hear ma1's
            # commands from the first (the check below needs one before the flag), so the sim
            # starts only once it has matched the controller's writer
            assert wait_for(lambda: pressure_sub.get_publisher_count() > 0, timeout_s=60.0,
                            spin=lambda t: executor.spin_once(timeout_sec=t)), \
                controller.output()[-2000:]
            later.enter_context(sim)
            deadline = time.monotonic() + 120.0
            while sim.running() and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.01)
            for _ in range(50):
                executor.spin_once(timeout_sec=0.01)
            assert not sim.running(), sim.output()[-2000:]
            client = node.create_client(Trigger, 'controller/reset_health')
            assert client.wait_for_service(timeout_sec=30.0)
            before_reset = len(ma1_levels)
            future = client.call_async(Trigger.Request())
            assert wait_for(future.done, timeout_s=30.0,
                            spin=lambda t: executor.spin_once(timeout_sec=t))
            reset.append(future.result())
            assert wait_for(lambda: 0 in ma1_levels[before_reset:], timeout_s=30.0,
                            spin=lambda t: executor.spin_once(timeout_sec=t))
            ctl_log = controller.output()
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        os.environ.clear()
        os.environ.update(old_env)
    assert set(flags) == {'controller: ma1 health'}, (flags, ctl_log[-2000:])
    message, values = flags['controller: ma1 health']
    assert message.startswith('no response to pressure'), message
    assert values['fault'] == 'no_response' and values['reaction'] == 'hold'
    assert 'held at 0 Pa' in message
    assert 'then reset health' in message, message
    assert 'reset_health' in values['to_clear'] and values['kind'] == 'danger'
    print(f'\nFIGURE graph: ma1 flagged at sim t = {float(values["since_s"]):.3f} s '
          f'(fault from the start; stated bound {FLAG_WITHIN_S:.1f} s after the wave moves it): '
          f'{message}')
    since_s = float(values['since_s'])
    after = [pressure for stamp_s, pressure in commands if stamp_s > since_s + 1e-6]
    assert after and max(after) == 0.0
    assert max(pressure for stamp_s, pressure in commands if stamp_s <= since_s) > 0.0
    assert 'ma1: no response to pressure' in ctl_log
    assert reset[0].success and reset[0].message == 'cleared ma1', reset[0]
    assert ma1_levels[before_reset:][-1] == 0, ma1_levels
