"""Reacting in proportion (issue 24 item 3): a model-mismatch notice lowers the laws' gains
(gastro_control.adaptation through the controller core's reconfigure), never holds a channel,
and the law keeps tracking.

The plant is the simulator's with 1.6 x the stiffness of Table 3 (beyond the envelope's +30 %:
healthy, but far from the model): the monitor reports a model mismatch on several channels
within seconds. Tracking stays bounded: the adapted law's RMSE stays within twice the same
law's with its gains fixed, and below the open loop's, on the same plant.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gastro_control.adaptation import GAIN_FLOOR
from gastro_control.config import ControllerConfig
from gastro_control.controllers import make_controller
from gastro_control.health import HealthMonitor, MonitoredController
from gastro_description.rig import load_rig
from gastro_sim.batch import run_batch, sequencer_reference
from gastro_sim.config import load_sim_config

RIG = load_rig()
BASE = load_sim_config()
STIFF = dataclasses.replace(BASE, mismatch=dataclasses.replace(BASE.mismatch,
                                                               stiffness_scale=1.6))
DURATION_S = 30.0


def _run(controller: str, *, adapt: bool):
    monitor = HealthMonitor(RIG, reaction='hold')
    core = MonitoredController(make_controller(controller, RIG, ControllerConfig()), monitor,
                               adapt=adapt)
    reference = sequencer_reference(RIG, wave='sinusoid', wave_established=True)
    result = run_batch(RIG, STIFF, core, reference, duration_s=DURATION_S)
    return monitor, core, result.figures(skip_s=10.0).mean_rmse_mm


@pytest.mark.parametrize('controller', ['fh_sdre', 'pd'])
def test_a_mismatch_notice_lowers_the_gains_and_the_law_keeps_tracking(controller: str) -> None:
    monitor, core, rmse = _run(controller, adapt=True)
    _, _, fixed = _run(controller, adapt=False)
    _, _, open_loop = _run('open_loop', adapt=False)
    changes = core.adaptation.changes
    print(f'\nFIGURE adaptation ({controller}, stiffness 1.6 x): {len(changes)} changes, '
          f'scale {core.adaptation.scale:.3f} ({core.adaptation.reason}); RMSE {rmse:.3f} mm, '
          f'fixed gains {fixed:.3f} mm, open loop {open_loop:.3f} mm; '
          f'events {monitor.events[:4]}')
    mismatch = [e for e in monitor.events if e[2] == 'model_mismatch']
    assert mismatch, monitor.events
    assert not monitor.flagged.any(), monitor.findings()           # a notice never holds
    assert changes and changes[0].t_s == mismatch[0][0]
    assert GAIN_FLOOR <= core.adaptation.scale < 1.0
    base = ControllerConfig()
    config = core.controller.config                                 # what the core now runs
    assert config.kp_n_per_mm == pytest.approx(base.kp_n_per_mm * core.adaptation.scale)
    assert config.r_weight == pytest.approx(base.r_weight / core.adaptation.scale ** 2)
    assert np.isfinite(rmse) and rmse <= 2.0 * fixed and rmse < open_loop
