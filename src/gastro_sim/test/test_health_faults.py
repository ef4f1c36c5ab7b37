"""The controller's health monitor against the simulator's faults (in-process batch runner).

Each fault starts at FAULT_AT_S on channel ma1 of the simulated rig (a truth plant that differs
from the controllers' model: stiffening, creep, friction, pneumatic lag; see gastro_sim's
README) and must be flagged, with its own name, within the detection time the checks state
(docs/health.md: stuck sensor 2 s, no response or leak 3 s, runaway 1 s; a noise burst, a
notice, 2 s). A clean 60 s run of each wave raises no flag at all. Every latency is printed so a
regression shows.

Every case runs on the rig file as shipped: no measured noise (the danger checks assume at
least 0.1 mm, wide and safe) and no identified intervals, the widest bounds the checks have, so
the stated times hold without calibration (the runaway's 1 s included).
"""

from __future__ import annotations

import numpy as np
import pytest

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.health import (
    FAULT_TEXT,
    HealthMonitor,
    HealthSettingsError,
    MonitoredController,
    first_flags,
)
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.faults import Faults

RIG = load_rig()
SIM = load_sim_config()
FAULT_AT_S = 20.0
CHANNEL = 'ma1'
# the stated detection times (docs/health.md), counted from the fault's onset
FLAG_WITHIN_S = {'stuck_sensor': 2.0, 'no_response': 3.0, 'leak': 3.0, 'runaway': 1.0,
                 'noise_burst': 2.0}

CASES = {
    'stuck sensor': (Faults(stuck=frozenset({CHANNEL})), 'stuck_sensor'),
    'noise burst': (Faults(noise_burst=frozenset({CHANNEL})), 'noise_burst'),
    'regulator stuck': (Faults(regulator_failure=frozenset({CHANNEL}),
                               regulator_failure_mode='stuck'), 'no_response'),
    'regulator vents': (Faults(regulator_failure=frozenset({CHANNEL}),
                               regulator_failure_mode='vent'), 'no_response'),
    # the law bangs between the lines against the passing pressure regulator, then the
    # actuation's motion check latches the channel onto its (failed, passing) vacuum line,
    # which pulls the bellows down against the commanded pressure: a runaway either way
    'regulator passes supply': (Faults(regulator_failure=frozenset({CHANNEL}),
                                       regulator_failure_mode='supply'), 'runaway'),
    # a 50 ms leak loses ~70 % of a linked pair's pressure at the bellows (fill 50 ms); while
    # the commanded pressure still rises and the bellows stands still, that is no response
    'leak': (Faults(leak=frozenset({CHANNEL}), leak_time_constant_s=0.05),
             ('leak', 'no_response')),
}


def _run(controller: str, *, faults=(), duration_s: float, reaction: str = 'report',
         wave: str = 'sinusoid', rig=RIG):
    monitor = HealthMonitor(rig, reaction=reaction)
    core = MonitoredController(make_controller(controller, rig, ControllerConfig()), monitor)
    reference = sequencer_reference(rig, wave=wave, wave_established=True)
    result = run_batch(rig, SIM, core, reference, duration_s=duration_s,
                       fault_schedule=list(faults))
    return monitor, result


@pytest.mark.parametrize('controller,case', [('fh_sdre', case) for case in CASES]
                         + [('pd', 'regulator vents'), ('pd', 'leak'),
                            ('pd', 'regulator passes supply')])
def test_each_fault_is_flagged_by_name_in_time(case: str, controller: str) -> None:
    faults, expected = CASES[case]
    monitor, _ = _run(controller, faults=[(FAULT_AT_S, faults)],
                      duration_s=FAULT_AT_S + max(FLAG_WITHIN_S.values()) + 1.0)
    first = first_flags(monitor.events)
    print(f'\n{case} ({controller}): flags {monitor.events}; expected {expected} on {CHANNEL}')
    assert set(first) == {CHANNEL}, f'flags on other channels: {monitor.events}'
    t_flag, fault = first[CHANNEL]
    latency = t_flag - FAULT_AT_S
    finding = monitor.findings()[2]
    print(f'FIGURE health flag latency, {case} ({controller}): {latency:.3f} s '
          f'(stated bound {FLAG_WITHIN_S[fault]:.1f} s); {finding.text}')
    allowed = expected if isinstance(expected, tuple) else (expected,)
    assert fault in allowed
    assert 0.0 < latency <= FLAG_WITHIN_S[fault]
    assert finding.text.startswith(FAULT_TEXT[fault])


@pytest.mark.parametrize('controller,wave', [('fh_sdre', 'sinusoid'), ('pd', 'sawtooth')])
def test_a_clean_60_s_run_raises_no_flag(controller: str, wave: str) -> None:
    monitor, result = _run(controller, duration_s=60.0, wave=wave)
    print(f'\nclean 60 s {wave} ({controller}): {len(monitor.events)} flags '
          f'over {result.duration_s:.1f} s')
    assert monitor.events == []


def test_hold_zeroes_the_flagged_channel_and_stop_zeroes_all() -> None:
    faults = [(FAULT_AT_S, CASES['regulator vents'][0])]
    duration = FAULT_AT_S + FLAG_WITHIN_S['no_response'] + 1.0
    for reaction in ('report', 'hold', 'stop'):
        monitor, result = _run('pd', faults=faults, duration_s=duration, reaction=reaction)
        t_flag = first_flags(monitor.events)[CHANNEL][0]
        after = result.t_s > t_flag + 1e-9
        commanded = np.abs(result.pressure_cmd_pa[after]) + np.abs(result.vacuum_cmd_pa[after])
        index = RIG.channel_names.index(CHANNEL)
        others = [j for j in range(len(RIG.channel_names)) if j != index]
        if reaction == 'report':
            assert commanded[:, index].max() > 0.0
        else:
            assert commanded[:, index].max() == 0.0
        if reaction == 'stop':
            assert commanded[:, others].max() == 0.0
        else:
            assert commanded[:, others].min(axis=0).max() >= 0.0
            assert (commanded[:, others].max(axis=0) > 0.0).all()
    monitor.reset()
    assert not monitor.flagged.any()


def test_an_unknown_reaction_is_refused_by_name() -> None:
    with pytest.raises(HealthSettingsError, match="got 'panic'"):
        HealthMonitor(RIG, reaction='panic')


def test_the_batch_cli_prints_the_monitors_flags(capsys) -> None:
    from gastro_sim.batch import main
    assert main(['--controller', 'pd', '--duration', '6', '--skip', '1',
                 '--health', 'report']) == 0
    assert 'pd: health flags (report): none' in capsys.readouterr().out
