"""Contact is not a fault (issue 27 item 4): the health monitor on the simulated rig with a
sample in the lumen (gastro_sim.contact), in the batch runner with the reaction ``hold``.

Without the contact gate (gastro_control.contact_gate) squeezing the irregular gelatin was held
as a leak or no response on ma1/ma2 for FH-SDRE, FL, PD and PID, and the regular gelatin for
FH-SDRE and FL (measured: docs/contact.md). Here every preset and every law runs with no danger,
and the squeeze is reported as the ``contact`` notice. A stuck sensor, a leak and a vented
regulator that begin while ma1 presses on the regular gelatin are still held, by name, within
the monitor's stated detection times (docs/health.md).
"""

from __future__ import annotations

import pytest

from gastro_control.config import ControllerConfig
from gastro_control.controllers import CONTROLLER_NAMES, make_controller
from gastro_control.health import DANGERS, HealthMonitor, MonitoredController, first_flags
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config
from gastro_sim.faults import Faults

RIG = load_rig()
SIM = load_sim_config()
PRESETS = ('gelatin_regular', 'gelatin_irregular', 'balloon')
CHANNEL = 'ma1'
#: inside ma1's squeeze of the regular gelatin (the wave established; the test checks it)
DURING_CONTACT_S = 24.75
FLAG_WITHIN_S = {'stuck_sensor': 2.0, 'no_response': 3.0, 'leak': 3.0}


def _run(law: str, preset: str, *, duration_s: float, faults=(), contact_gate: bool = True):
    monitor = HealthMonitor(RIG, reaction='hold', contact_gate=contact_gate)
    core = MonitoredController(make_controller(law, RIG, ControllerConfig()), monitor)
    reference = sequencer_reference(RIG, wave='sinusoid', wave_established=True)
    run_batch(RIG, SIM.with_contact(preset), core, reference, duration_s=duration_s,
              fault_schedule=list(faults))
    return monitor


@pytest.mark.parametrize('preset', PRESETS)
@pytest.mark.parametrize('law', CONTROLLER_NAMES)
def test_squeezing_a_sample_holds_no_channel(law: str, preset: str) -> None:
    monitor = _run(law, preset, duration_s=30.0)
    dangers = [event for event in monitor.events if event[2] in DANGERS]
    contact = [event for event in monitor.events if event[2] == 'contact']
    print(f'\n{preset} ({law}): dangers {dangers}; contact notices {contact}')
    assert dangers == []
    assert not monitor.held().any()


def test_the_squeeze_is_reported_as_contact() -> None:
    monitor = _run('fh_sdre', 'gelatin_regular', duration_s=DURING_CONTACT_S)
    # ma1 presses on the gel at the fault time of the test below: its notice says contact
    finding = monitor.findings()[RIG.channel_names.index(CHANNEL)]
    assert finding.fault == 'contact', monitor.events
    assert finding.text.startswith('contact: ring pressing on contents'), finding.text
    assert not finding.danger


CASES = {
    'stuck sensor': (Faults(stuck=frozenset({CHANNEL})), ('stuck_sensor',)),
    'leak': (Faults(leak=frozenset({CHANNEL}), leak_time_constant_s=0.05),
             ('leak', 'no_response')),
    'regulator vents': (Faults(regulator_failure=frozenset({CHANNEL}),
                               regulator_failure_mode='vent'), ('no_response', 'leak')),
}


@pytest.mark.parametrize('case', CASES)
def test_a_fault_during_contact_is_still_held(case: str) -> None:
    faults, expected = CASES[case]
    monitor = _run('fh_sdre', 'gelatin_regular', duration_s=DURING_CONTACT_S + 4.0,
                   faults=[(DURING_CONTACT_S, faults)])
    dangers = [event for event in monitor.events if event[2] in DANGERS]
    print(f'\n{case} during contact: events {monitor.events}')
    first = first_flags(dangers)
    assert set(first) == {CHANNEL}, dangers
    t_flag, fault = first[CHANNEL]
    latency = t_flag - DURING_CONTACT_S
    print(f'FIGURE flag latency during contact, {case}: {latency:.2f} s')
    assert fault in expected
    assert 0.0 < latency <= FLAG_WITHIN_S[fault]
    assert monitor.held()[RIG.channel_names.index(CHANNEL)]
