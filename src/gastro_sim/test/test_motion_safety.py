"""Issue: no single stuck sensor may drive a bellows past rupture (in-process batch runner).

The simulator runs gastro_actuation's motion check on what the actuation node would see, so these
runs exercise the rig's code. Figures are printed (pytest -s); assertions are on behaviour.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample
from gastro_sim.batch import sequencer_reference, wire_time_s
from gastro_sim.config import load_sim_config
from gastro_sim.faults import Faults
from gastro_sim.simulator import Simulator

RIG = load_rig()
CONFIG = load_sim_config()
N = len(RIG.channels)
PA1_RISPAS = [index - 1 for index in RIG.channel('pa1').rispas]


def run(config, reference, duration_s: float, *, faults: Faults | None = None,
        motion_check: bool = True, controller: str = 'fh_sdre'):
    """The batch runner's loop, keeping the truth of every RiSPA and the latch times."""
    sim = Simulator(RIG, config, faults=faults)
    sim.motion_check.enabled = motion_check
    law = make_controller(controller, RIG, ControllerConfig())
    previous = None
    highest = np.zeros(len(RIG.rispas))
    latched_at = np.full(N, np.nan)
    for _ in range(int(round(duration_s / config.step_s))):
        t = sim.t_s
        stamp = wire_time_s(t)
        measurement = sim.measure()
        measured = measurement.position_m.astype(np.float32).astype(np.float64)
        out = law.update(stamp, 0.0 if previous is None else stamp - previous, measured,
                         reference(stamp), sample_times_s=np.where(measurement.available, stamp,
                                                                   np.nan))
        previous = stamp
        report = sim.command(t, out.pressure_cmd_pa, out.vacuum_cmd_pa)
        latched_at = np.where(report.motion_latched & np.isnan(latched_at), t, latched_at)
        sim.advance(t, config.step_s)
        highest = np.maximum(highest, sim.true_state().position_m)
    return sim, highest, latched_at


def hold_16mm(t_s: float) -> ReferenceSample:
    return ReferenceSample(t_s, np.full(N, 0.016), np.zeros(N), np.zeros(N))


SOFT = dataclasses.replace(CONFIG, mismatch=dataclasses.replace(CONFIG.mismatch,
                                                                stiffness_scale=0.8))
STUCK_PA1 = Faults(stuck=frozenset({'pa1'}))


def test_stuck_sensor_on_a_soft_bellows_latches_before_the_interlock() -> None:
    """Stiffness -20 %, pa1 stuck at neutral, the reference asking 16 mm: the controller asks
    the most it can; the motion check vents and latches pa1."""
    sim, highest, latched_at = run(SOFT, hold_16mm, 20.0, faults=STUCK_PA1)
    interlock = RIG.limits.displacement_interlock_m
    pa1_highest = highest[PA1_RISPAS].max()
    print(f'\nstuck pa1, stiffness -20 %: latched after {latched_at[0]:.3f} s '
          f'({sim.motion_check.reason((0, 0))}); largest true pa1 displacement '
          f'{pa1_highest * 1e3:.2f} mm (interlock {interlock * 1e3:.2f} mm)')
    assert latched_at[0] < 2.0
    assert np.isnan(latched_at[1:]).all()
    assert pa1_highest < interlock
    # Vented: after the latch the true bellows returns to neutral and stays there.
    assert sim.true_state().position_m[PA1_RISPAS].max() < RIG.course.neutral_m + 0.001


def test_without_the_motion_check_the_limit_alone_stops_short_of_the_interlock() -> None:
    sim, highest, latched_at = run(SOFT, hold_16mm, 40.0, faults=STUCK_PA1,
                                   motion_check=False)
    pa1_highest = highest[PA1_RISPAS].max()
    print(f'\nstuck pa1, stiffness -20 %, no motion check: the controller holds '
          f'{RIG.limits.pressure_max_pa / 1e3:.0f} kPa, largest true pa1 displacement '
          f'{pa1_highest * 1e3:.2f} mm after 40 s')
    assert np.isnan(latched_at).all()
    assert pa1_highest < RIG.limits.displacement_interlock_m


@pytest.mark.parametrize(('wave', 'food_ml'), [('sinusoid', 0.0), ('sawtooth', 0.0),
                                               ('sinusoid', 80.0)])
def test_a_clean_minute_latches_nothing(wave: str, food_ml: float) -> None:
    sim, highest, latched_at = run(CONFIG.with_food(food_ml * 1e-6),
                                   sequencer_reference(RIG, wave=wave), 60.0)
    check = sim.motion_check
    assert not check.latched.any(), [check.reason((0, j)) for j in range(N)
                                     if check.latched[0, j]]
    assert np.isnan(latched_at).all()
