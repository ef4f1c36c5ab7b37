"""Bumpless switching and retuning; option validation."""

import math
from pathlib import Path

import numpy as np
import pytest

from gastro_control.config import ControllerConfig, ControllerConfigError
from gastro_control.controllers import Controller, UnknownControllerError, make_controller
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
DT = 0.005


@pytest.fixture(scope='module')
def rig():
    return load_rig(RIG_FILE)


def reference_at(t: float, channels: int) -> ReferenceSample:
    omega = 2.0 * math.pi * 0.05
    return ReferenceSample(t, np.full(channels, 0.006 + 0.004 * math.sin(omega * t)),
                           np.full(channels, 0.004 * omega * math.cos(omega * t)),
                           np.full(channels, -0.004 * omega ** 2 * math.sin(omega * t)))


def measured_at(t: float, channels: int) -> np.ndarray:
    # a plant lagging the reference: the laws disagree, so a switch would jump
    return np.full(channels, 0.006 + 0.0035 * math.sin(2.0 * math.pi * 0.05 * (t - 0.4)))


def drive(switcher, start_s, steps, channels):
    forces = []
    for k in range(steps):
        t = start_s + k * DT
        forces.append(switcher.update(t, DT, measured_at(t, channels),
                                      reference_at(t, channels)).force_n.copy())
    return np.array(forces)


def test_switching_controller_is_bumpless_and_then_hands_over(rig) -> None:
    channels = len(rig.channels)
    config = ControllerConfig(bumpless_time_constant_s=0.2)
    switcher = Controller(rig, config, active='fh_sdre')
    before = drive(switcher, 0.0, 400, channels)
    switcher.switch('pd')
    after = drive(switcher, 400 * DT, 400, channels)
    # the laws really disagree at the switch ...
    pd_alone = make_controller('pd', rig, config)
    reference_pd = drive_plain(pd_alone, 0.0, 800, channels)
    assert np.max(np.abs(reference_pd[400] - before[-1])) > 0.5
    # ... yet the command moves no more than in an ordinary tick
    ordinary = np.max(np.abs(np.diff(before[-50:], axis=0)))
    assert np.max(np.abs(after[0] - before[-1])) <= 2.0 * ordinary + 1e-9
    # after 10 time constants the switcher commands what PD alone would (its state was warm)
    np.testing.assert_allclose(after[-1], reference_pd[-1], atol=1e-3)
    assert switcher.active == 'pd'


def drive_plain(controller, start_s, steps, channels):
    forces = []
    for k in range(steps):
        t = start_s + k * DT
        out = controller.update(t, DT, measured_at(t, channels), reference_at(t, channels))
        forces.append(out.force_n.copy())
    return np.array(forces)


def test_retuning_is_bumpless_too(rig) -> None:
    channels = len(rig.channels)
    switcher = Controller(rig, ControllerConfig(), active='pd')
    before = drive(switcher, 0.0, 200, channels)
    switcher.reconfigure(ControllerConfig(kp_n_per_mm=20.0))
    after = drive(switcher, 200 * DT, 600, channels)
    ordinary = np.max(np.abs(np.diff(before[-50:], axis=0)))
    assert np.max(np.abs(after[0] - before[-1])) <= 2.0 * ordinary + 1e-9
    stiff = make_controller('pd', rig, ControllerConfig(kp_n_per_mm=20.0))
    expected = drive_plain(stiff, 0.0, 800, channels)
    np.testing.assert_allclose(after[-1], expected[-1], atol=1e-3)


def test_switch_rejects_unknown_names(rig) -> None:
    switcher = Controller(rig)
    with pytest.raises(UnknownControllerError):
        switcher.switch('mpc')
    with pytest.raises(UnknownControllerError):
        Controller(rig, active='mpc')
    assert switcher.active == 'fh_sdre'


@pytest.mark.parametrize('changes,field', [
    ({'q_weight': 0.0}, 'q_weight'),
    ({'r_weight': -1.0}, 'r_weight'),
    ({'kp_n_per_mm': float('nan')}, 'kp_n_per_mm'),
    ({'switching_rule': 'sign'}, 'switching_rule'),
    ({'fl_input_weight': 'mass'}, 'fl_input_weight'),
    ({'sdre_rearm_s': 25.0}, 'sdre_rearm_s'),
    ({'velocity_filter_s': -0.1}, 'velocity_filter_s'),
    ({'kd_ns_per_mm': 'one'}, 'kd_ns_per_mm'),
    ({'gain': 3.0}, 'gain'),
    ({'profile': 'textbook'}, 'profile'),
    ({'u_unit': 'psi'}, 'u_unit'),
])
def test_config_errors_name_the_field(changes, field) -> None:
    with pytest.raises(ControllerConfigError) as info:
        ControllerConfig().with_changes(**changes)
    assert info.value.field == field
    assert str(info.value).startswith(f'{field}: ')


def test_paper_defaults() -> None:
    config = ControllerConfig()
    assert (config.q_weight, config.s_weight, config.r_weight) == (100.0, 100.0, 1.0)
    assert (config.kp_n_per_mm, config.kd_ns_per_mm) == (5.0, 1.0)
