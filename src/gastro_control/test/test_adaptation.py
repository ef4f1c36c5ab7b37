"""The gain adaptation (gastro_control.adaptation): a notice lowers the laws' gains by a step,
never below the floor, and they come back after a quiet spell; the scaled configuration
lowers PD's gains and raises the LQR's input weight by the square."""

from __future__ import annotations

import pytest

from gastro_control.adaptation import (
    GAIN_FLOOR,
    GAIN_STEP,
    RECOVER_AFTER_S,
    GainAdaptation,
    scaled_config,
)
from gastro_control.config import ControllerConfig
from gastro_control.health import ChannelHealth


def _notice(fault: str) -> tuple[str, ChannelHealth]:
    return ('ma1', ChannelHealth(fault, 0.0, ''))


def test_a_mismatch_notice_lowers_the_scale_to_the_floor_and_a_quiet_spell_restores_it() -> None:
    adaptation = GainAdaptation()
    assert adaptation.update(1.0, []) is None and adaptation.scale == 1.0
    # a danger or a noise burst is not adapted to by the gains
    assert adaptation.update(1.0, [_notice('runaway'), _notice('noise_burst')]) is None
    change = adaptation.update(2.0, [_notice('model_mismatch')])
    assert change is not None and change.scale == pytest.approx(GAIN_STEP)
    assert 'ma1: model_mismatch' in change.reason and adaptation.reason == change.reason
    for k in range(20):
        adaptation.update(3.0 + k, [_notice('command_chatter')])
    assert adaptation.scale == pytest.approx(GAIN_FLOOR)
    last = 22.0
    assert adaptation.update(last + RECOVER_AFTER_S - 0.5, []) is None
    up = adaptation.update(last + RECOVER_AFTER_S, [])
    assert up is not None and up.scale == pytest.approx(GAIN_FLOOR / GAIN_STEP)
    t = last + RECOVER_AFTER_S
    while adaptation.scale < 1.0:
        t += RECOVER_AFTER_S
        adaptation.update(t, [])
    assert adaptation.scale == 1.0 and adaptation.reason == ''


def test_the_scaled_configuration_lowers_every_feedback_gain() -> None:
    config = ControllerConfig()
    assert scaled_config(config, 1.0) is config
    half = scaled_config(config, 0.5)
    assert half.kp_n_per_mm == pytest.approx(0.5 * config.kp_n_per_mm)
    assert half.kd_ns_per_mm == pytest.approx(0.5 * config.kd_ns_per_mm)
    assert half.r_weight == pytest.approx(4.0 * config.r_weight)
    assert half.q_weight == config.q_weight
    for bad in (0.0, 1.5, float('nan')):
        with pytest.raises(ValueError, match='gain scale'):
            scaled_config(config, bad)
