"""The controller SIGKILLed mid-run: the actuation's watchdog puts every channel safe by itself.

The graph: the installed ``sim`` (realtime, displacements for the controller and the
interlock), ``sequencer``, ``controller`` and ``actuation`` on the register-level fakes
(``bus:=fake:state_file=...``: the fake chips' registers written to a file at every change).
Once the controller drives a regulator, it is killed with SIGKILL (no chance to zero anything);
the chips must end with every regulator at 0 and every solenoid released, and stay so. The time
from the kill to the safe registers is printed (issue 15 measured 102-111 ms; the watchdog is
``command_timeout_s`` = 0.1 s).
"""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import pytest

from gastro_description.rig import load_rig
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros

RIG = load_rig()
PWM_KEY = f'0x{RIG.hardware.pwm_address:02X}'
GPIO_KEY = f'0x{RIG.hardware.gpio_address:02X}'


def _state(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _driving(path: Path) -> bool:
    state = _state(path)
    return bool(state) and any(duty > 0.0 for duty in state[PWM_KEY]['duty'])


def _safe(path: Path) -> bool:
    state = _state(path)
    return (bool(state) and all(duty == 0.0 for duty in state[PWM_KEY]['duty'])
            and not any(state[GPIO_KEY]['driven_high']))


def test_controller_sigkill_leaves_every_channel_safe(tmp_path: Path) -> None:
    env = isolated_ros_env()
    ns = ['--ros-args', '-r', '__ns:=/gastro']
    state_file = tmp_path / 'registers.json'
    sim = NodeProcess('gastro_sim', 'sim', *ns, '-p', 'mode:=realtime', env=env,
                      log_path=tmp_path / 'sim.log')
    sequencer = NodeProcess('gastro_sequencer', 'sequencer', *ns, '-p',
                            'wave_established:=true', env=env, log_path=tmp_path / 'seq.log')
    controller = NodeProcess('gastro_control', 'controller', *ns, '-p', 'controller:=pd',
                             env=env, log_path=tmp_path / 'ctl.log')
    actuation = NodeProcess('gastro_actuation', 'actuation', *ns,
                            '-p', f'bus:=fake:state_file={state_file}', env=env,
                            log_path=tmp_path / 'act.log')
    with sim, sequencer, actuation, controller:
        assert wait_for(lambda: _driving(state_file), timeout_s=90.0, poll_s=0.02), \
            actuation.output()[-2000:] + controller.output()[-2000:]
        time.sleep(1.0)
        controller.process.send_signal(signal.SIGKILL)
        killed = time.monotonic()
        assert wait_for(lambda: _safe(state_file), timeout_s=10.0, poll_s=0.002), \
            actuation.output()[-2000:]
        safe_ms = (time.monotonic() - killed) * 1e3
        time.sleep(0.3)
        assert _safe(state_file), 'an output came back without a controller'
    print(f'\nFIGURE controller SIGKILL: every register safe {safe_ms:.0f} ms after the kill '
          f'(watchdog {RIG.limits.command_timeout_s:g} s)')
