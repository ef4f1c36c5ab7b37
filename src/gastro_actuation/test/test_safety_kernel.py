"""The safety core's array rules (one source, compiled or interpreted): a member of many equals
the same rig alone, nothing received is safe."""

from __future__ import annotations

import math

import numpy as np

from gastro_actuation import safety_kernel as K
from gastro_actuation.safety import SafetyConfig, SafetyCore
from gastro_description.rig import load_rig

RIG = load_rig()
CHANNELS = RIG.channel_names
CONFIG = SafetyConfig.from_rig(RIG, motion_check=False)
PARAMS = K.config_vector(CONFIG)
MEMBERS = 3
SHAPE = (MEMBERS, len(CHANNELS))


def _inputs(seed: int):
    """A hostile sequence: clamps, NaN, inf, wrong signs, contradictions, old stamps, silences
    (watchdog), an emergency stop, motion latches, displacements across the interlock."""
    rng = np.random.default_rng(seed)
    steps = []
    t = 0.0
    for k in range(600):
        t = t + 0.005
        pressure = np.where(rng.random(SHAPE) < 0.5, rng.uniform(0.0, 2e5, SHAPE), 0.0)
        vacuum = np.where((pressure == 0.0) & (rng.random(SHAPE) < 0.6),
                          rng.uniform(-1.2e5, 0.0, SHAPE), 0.0)
        odd = rng.random(SHAPE)
        pressure = np.where(odd < 0.02, np.nan, pressure)
        pressure = np.where((odd >= 0.02) & (odd < 0.03), -5.0, pressure)
        vacuum = np.where((odd >= 0.03) & (odd < 0.04), np.inf, vacuum)
        vacuum = np.where((odd >= 0.04) & (odd < 0.05), 3.0, vacuum)
        both = (odd >= 0.05) & (odd < 0.08)
        pressure = np.where(both, 2e4, pressure)
        vacuum = np.where(both, -2e4, vacuum)
        arrived = rng.random(SHAPE) < 0.8
        displacement = np.where(rng.random(SHAPE) < 0.03, np.nan,
                                rng.uniform(0.0165, 0.0185, SHAPE))
        silent = 200 <= k < 260 or 400 <= k < 430
        old_half = (not silent) and k % 17 == 3
        estop = np.zeros(MEMBERS, dtype=bool)
        if 300 <= k < 320:
            estop[1] = True
        latched = rng.random(SHAPE) < 0.01
        steps.append((t, pressure, vacuum, arrived, displacement, silent, old_half, estop,
                      latched))
    return steps


def test_a_member_of_many_is_the_same_rig_alone() -> None:
    steps = _inputs(2)
    together = SafetyCore(CHANNELS, CONFIG, members=MEMBERS)
    alone = [SafetyCore(CHANNELS, CONFIG) for _ in range(MEMBERS)]
    for t, pressure, vacuum, arrived, displacement, silent, _, estop, _ in steps:
        together.submit_displacements(t, displacement, arrived)
        if estop.any() and not together._estop.any():
            together.emergency_stop('test', members=estop)
        if not estop.any() and together._estop.any():
            together.release(members=together._estop.copy())
        if not silent:
            together.submit_commands(t, pressure, vacuum)
        together.tick(t)
        for m, core in enumerate(alone):
            for c, name in enumerate(CHANNELS):
                if arrived[m, c]:
                    core.submit_displacement(name, t, displacement[m, c])
            if estop[m] and not core.emergency_stopped:
                core.emergency_stop('test')
            if not estop.any() and core.emergency_stopped:
                core.release()
            if not silent:
                for c, name in enumerate(CHANNELS):
                    core.submit_pressure(name, t, t, pressure[m, c])
                    core.submit_vacuum(name, t, t, vacuum[m, c])
            core.tick(t)
            for a, b in zip(together.output_arrays(), core.output_arrays()):
                np.testing.assert_array_equal(a[m], b[0])
            np.testing.assert_array_equal(together.modes[m], core.modes[0])
    for m, core in enumerate(alone):
        np.testing.assert_array_equal(together._f[:, m], core._f[:, 0])
        np.testing.assert_array_equal(together._i[:, m], core._i[:, 0])
    # and the hostile sequence did exercise the rules
    for row in (K.I_WATCHDOG_TRIPS, K.I_INTERLOCK_TRIPS, K.I_CLAMPS, K.I_REFUSALS,
                K.I_LINE_SWITCHES):
        assert (together._i[row] > 0).mean() > 0.5, row


def test_nothing_received_is_safe_and_idle() -> None:
    f, i = K.new_state(2, 3, False)
    K.tick(f, i, PARAMS, 0.0, np.zeros(2, dtype=bool), np.zeros((2, 3), dtype=bool))
    assert (i[K.I_MODE] == K.M_IDLE).all()
    assert (f[K.F_OUT_P] == 0.0).all() and (f[K.F_OUT_V] == 0.0).all()
    assert (i[K.I_LINE_IS_PRESSURE] == 0).all()
    assert math.isnan(f[K.F_LAST_COMMAND_T, 0, 0])
