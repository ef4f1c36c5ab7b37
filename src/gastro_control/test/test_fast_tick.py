"""The fast tick (``Controller.update``) against the reference path (``update_numpy``), bit for bit.

Two controllers of one configuration are stepped side by side over 2,000 ticks of a hostile,
recorded-like input sequence: the first by ``update`` (the compiled tick when numba is there,
which packs its configuration, checks shapes itself, computes FH-SDRE's gain in the kernel and
builds its results without the dataclasses' ``__init__``), the second by ``update_numpy`` (the
parts' own numpy code). Every output and every piece of state must be equal (``==`` on the
bytes, not close), the refused inputs must raise and change nothing, and the arrays handed out
must not be overwritten by later ticks.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from gastro_control.allocation import Allocation
from gastro_control.config import ControllerConfig
from gastro_control.controllers import (
    CONTROLLER_NAMES,
    Controller,
    ControllerInputError,
    compiled,
)
from gastro_description.rig import Rig, load_rig
from gastro_description.signals import ChannelCommands, ReferenceSample

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
DT = 0.005
OMEGA = 2.0 * math.pi * 0.05
SHORT_HORIZON = {'sdre_horizon_s': 1.5, 'sdre_rearm_s': 0.05}


@pytest.fixture(scope='module')
def rig() -> Rig:
    return load_rig(RIG_FILE)


def wide(rig: Rig, members: int) -> Rig:
    """An ensemble's wide rig (gastro_sim.ensemble_batch.wide_rig's layout)."""
    channels = tuple(dataclasses.replace(channel, name=f'{channel.name}@{m}')
                     for m in range(members) for channel in rig.channels)
    return dataclasses.replace(rig, channels=channels)


def tick_inputs(k: int, channels: int, rng: np.random.Generator) -> dict:
    """Tick ``k``'s inputs: a lagging, noisy track of the paper's wave as the wire carries it
    (float32), with the faults a recording has."""
    t = k * DT
    phase = OMEGA * t - 0.3 * np.arange(channels)
    position = 0.006 + 0.004 * np.sin(phase)
    velocity = 0.004 * OMEGA * np.cos(phase)
    acceleration = -0.004 * OMEGA ** 2 * np.sin(phase)
    measured = 0.006 + 0.0037 * np.sin(phase - 0.08) + 2e-5 * rng.standard_normal(channels)
    times = np.full(channels, t)
    options: dict = {}
    if 100 <= k < 130:
        measured[2 % channels] = np.nan                  # a sensor gap
    if k % 97 < 3:
        measured[k % channels] = np.nan
    if 300 <= k < 306:
        velocity[4 % channels] = np.nan                   # a broken reference
    if 400 <= k < 420:
        times[5 % channels] = np.nan                      # no new sample on a channel
    if 500 <= k < 510:
        times[1] = 500 * DT                               # a stamp that does not advance
    if 600 <= k < 620:
        times[3 % channels] = t - 0.5 * DT                # an uneven spacing
    if 900 <= k < 950:                                    # saturate both lines
        measured += 0.004 * np.sign(np.sin(np.arange(channels) + k))
    if 1300 <= k < 1305:
        measured[6 % channels] = np.inf
    if 1550 <= k < 1560:
        options['velocity_m_s'] = np.where(np.arange(channels) == 0, np.nan, 0.001)
    measured = measured.astype(np.float32).astype(np.float64)
    if k % 3:
        options['sample_times_s'] = times
    # inputs the compiled tick does not take as they are: converted, the same numbers
    if k % 97 == 5:
        measured = measured.astype(np.float32)
    elif k % 89 == 7:
        measured = list(measured)
    elif k % 83 == 11:
        table = np.empty((channels, 2))
        table[:, 1] = measured
        measured = table[:, 1]                            # strided
    elif k % 79 == 13:
        measured.setflags(write=False)                    # read-only
    reference = ReferenceSample(t, position, velocity, acceleration)
    return {'t': t, 'measured': measured, 'reference': reference, **options}


def refused_inputs(inputs: dict, channels: int) -> list[dict]:
    """Wrong shapes of each input: every one must raise ControllerInputError."""
    t, reference = inputs['t'], inputs['reference']
    short = channels - 1
    measured = np.asarray(inputs['measured'], dtype=float)
    return [
        {**inputs, 'measured': measured[:short]},
        {**inputs, 'measured': np.column_stack([measured, measured])},
        {**inputs, 'reference': ReferenceSample(t, reference.position_m[:short],
                                                reference.velocity_m_s[:short],
                                                reference.acceleration_m_s2[:short])},
        {**inputs, 'sample_times_s': np.full(channels + 1, t)},
        {**inputs, 'sample_times_s': [t] * short},
    ]


def call(controller: Controller, method: str, inputs: dict) -> ChannelCommands:
    options = {key: inputs[key] for key in ('sample_times_s', 'velocity_m_s') if key in inputs}
    return getattr(controller, method)(inputs['t'], DT, inputs['measured'], inputs['reference'],
                                       **options)


def same(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal bit for bit: dtype, shape and bytes (NaN and -0.0 included)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def state_of(controller: Controller) -> dict:
    """Every piece of state a tick changes, copied."""
    law = controller.law('fh_sdre')
    return {
        'rate': controller.estimator.rate,
        'last_error': controller.estimator._last_error.copy(),
        'last_time': controller.estimator._last_time.copy(),
        'line': controller.allocator.line,
        'offset': controller.transfer._offset_n.copy(),
        'velocity': controller.velocity_estimate_m_s,
        'horizon': np.array([np.nan if law.horizon_end_s is None else law.horizon_end_s]),
        'gain': law.last_gain.copy(),
        'pending': np.array([controller.transfer.pending]),
        # every law's own state (pid's integral and clock; none for the others)
        **{f'state of {name}': other.kernel_state.copy()
           for name, other in controller.laws.items()},
    }


def assert_same_tick(fast: Controller, slow: Controller, one: ChannelCommands,
                     other: ChannelCommands, where: str) -> None:
    for result in (one, other):
        assert type(result) is ChannelCommands
        assert vars(result).keys() == {field.name for field in dataclasses.fields(result)}
    assert one.t_s == other.t_s and type(one.t_s) is type(other.t_s) is float, where
    for field in ('force_n', 'pressure_cmd_pa', 'vacuum_cmd_pa', 'valid'):
        assert same(getattr(one, field), getattr(other, field)), f'{field} {where}'
    for allocation in (fast.last_allocation, slow.last_allocation):
        assert type(allocation) is Allocation
        assert vars(allocation).keys() == {field.name for field in dataclasses.fields(allocation)}
    for field in dataclasses.fields(Allocation):
        assert same(getattr(fast.last_allocation, field.name),
                    getattr(slow.last_allocation, field.name)), f'allocation {field.name} {where}'
    # the fast results are what the dataclasses' own __init__ builds of the same values
    for result, cls in ((one, ChannelCommands), (fast.last_allocation, Allocation)):
        values = {field.name: getattr(result, field.name) for field in dataclasses.fields(cls)}
        rebuilt = cls(**values)
        assert vars(rebuilt).keys() == vars(result).keys()
        assert all(vars(rebuilt)[key] is vars(result)[key] for key in values), where
    fast_state, slow_state = state_of(fast), state_of(slow)
    for key in fast_state:
        assert same(fast_state[key], slow_state[key]), f'{key} {where}'


def run_side_by_side(rig: Rig, name: str, profile: str, ticks: int) -> dict:
    # a short FH-SDRE horizon: K(tau) varies (near a horizon's end) and re-arms many times
    config = ControllerConfig(profile=profile, **SHORT_HORIZON)
    fast = Controller(rig, config, active=name)
    slow = Controller(rig, config, active=name, compiled=False)
    channels = len(rig.channels)
    others = [other for other in CONTROLLER_NAMES if other != name]
    rng = np.random.default_rng(11)
    kept: list[tuple[ChannelCommands, Allocation, list[np.ndarray]]] = []
    seen = {'refused': 0, 'saturated': 0, 'line changes': 0, 'invalid': 0}
    last_line = fast.allocator.line
    for k in range(ticks):
        if k == 700:                                   # a hand-over, and back
            for controller in (fast, slow):
                controller.switch(others[0])
        if k == 1100:
            for controller in (fast, slow):
                controller.switch(name)
        if k == 1500:                                  # a retune (profile and unit)
            retuned = ControllerConfig(profile='paper' if profile == 'engineered'
                                       else 'engineered', u_unit='kilopascal',
                                       **SHORT_HORIZON)
            for controller in (fast, slow):
                controller.reconfigure(retuned)
        if k == 1800:
            for controller in (fast, slow):
                controller.reset()
        inputs = tick_inputs(k, channels, rng)
        if k % 101 == 17:
            before = state_of(fast)
            allocation_before = fast.last_allocation
            for bad in refused_inputs(inputs, channels):
                for controller, method in ((fast, 'update'), (slow, 'update_numpy')):
                    with pytest.raises(ControllerInputError, match='one value per channel'):
                        call(controller, method, bad)
                seen['refused'] += 1
            after = state_of(fast)
            for key in before:                         # a refused tick changes nothing
                assert same(before[key], after[key]), f'{key} after a refused tick {k}'
            assert fast.last_allocation is allocation_before
        one = call(fast, 'update', inputs)
        other = call(slow, 'update_numpy', inputs)
        assert_same_tick(fast, slow, one, other, f'at tick {k} ({name}, {profile})')
        kept.append((one, fast.last_allocation,
                     [np.copy(getattr(one, field.name)) for field in dataclasses.fields(one)
                      if field.name != 't_s']))
        seen['saturated'] += int(fast.last_allocation.saturated.any())
        seen['invalid'] += int(not one.valid.all())
        line = fast.allocator.line
        seen['line changes'] += int(np.count_nonzero(line != last_line))
        last_line = line
    # what was handed out was never overwritten by a later tick
    for k, (commands, allocation, copies) in enumerate(kept):
        fields = [field.name for field in dataclasses.fields(commands) if field.name != 't_s']
        for field, copy in zip(fields, copies):
            assert same(getattr(commands, field), copy), f'{field} of tick {k} overwritten'
        assert allocation.pressure_cmd_pa is commands.pressure_cmd_pa
    return seen


@pytest.mark.parametrize('profile', ['engineered', 'paper'])
@pytest.mark.parametrize('name', CONTROLLER_NAMES)
def test_the_fast_tick_is_the_numpy_path_bit_for_bit(rig, name, profile) -> None:
    seen = run_side_by_side(rig, name, profile, 2000)
    # the sequence did exercise what it is meant to
    assert seen['refused'] >= 5 * 19 and seen['invalid'] > 50
    assert seen['line changes'] > 20
    # (with Fig. 5c's line rule the offsets above sit on the line that cannot give their
    # force; open loop ignores them)
    assert seen['saturated'] > 0 or name == 'open_loop' or profile == 'paper'


@pytest.mark.parametrize('name', CONTROLLER_NAMES)
def test_the_fast_tick_is_the_numpy_path_on_an_ensembles_wide_rig(rig, name) -> None:
    seen = run_side_by_side(wide(rig, 64), name, 'engineered', 720)
    assert seen['refused'] > 0 and seen['invalid'] > 0


def test_the_fast_tick_runs_compiled_when_it_can(rig) -> None:
    # the comparison above is of two engines whenever numba is there
    controller = Controller(rig)
    assert controller._kernel == compiled()
    if not compiled():
        with pytest.raises(ControllerInputError, match='compiled=True'):
            Controller(rig, compiled=True)


@pytest.mark.skipif(not compiled(), reason='the compiled tick needs numba (installed by make)')
@pytest.mark.parametrize('name', CONTROLLER_NAMES)
def test_a_caller_that_ticks_the_kernel_itself_leaves_what_update_leaves(rig, name) -> None:
    # the simulator's compiled runs: kernel_arguments, the tick run by the caller (here from
    # Python), kernel_ticked after the last one
    from gastro_control.controllers import compiled_tick

    config = ControllerConfig(**SHORT_HORIZON)
    by_update = Controller(rig, config, active=name)
    by_caller = Controller(rig, config, active=name)
    channels = len(rig.channels)
    rng = np.random.default_rng(5)
    arguments = by_caller.kernel_arguments(0.0)
    assert arguments is not None
    tick = arguments[0]
    assert tick is compiled_tick(name)              # the active law's own compiled tick
    out, flags = np.zeros((5, channels)), np.zeros((2, channels), dtype=bool)
    for k in range(400):
        inputs = tick_inputs(k, channels, rng)
        measured = np.asarray(inputs['measured'], dtype=float).copy()
        times = np.asarray(inputs.get('sample_times_s', np.full(channels, inputs['t'])),
                           dtype=float)
        reference = inputs['reference']
        commands = by_update.update(inputs['t'], DT, measured, reference, sample_times_s=times)
        status = tick(inputs['t'], True, False, 0.0, *arguments[1:], measured,
                      reference.position_m, reference.velocity_m_s,
                      reference.acceleration_m_s2, times, out, flags)
        assert status == 0
        for row, field in enumerate(('pressure_cmd_pa', 'vacuum_cmd_pa', 'force_n')):
            assert same(out[row], getattr(commands, field)), f'{field} at tick {k}'
    by_caller.kernel_ticked(out, flags)
    out[:] = np.nan                      # kept are copies
    fast_state, slow_state = state_of(by_caller), state_of(by_update)
    for key in fast_state:
        assert same(fast_state[key], slow_state[key]), key
    for field in dataclasses.fields(Allocation):
        assert same(getattr(by_caller.last_allocation, field.name),
                    getattr(by_update.last_allocation, field.name)), field.name


def test_kernel_arguments_are_refused_when_update_would_not_tick_compiled(rig) -> None:
    assert Controller(rig, compiled=False).kernel_arguments(0.0) is None
    controller = Controller(rig, active='pd')
    controller.update(0.0, DT, np.full(len(rig.channels), 0.006),
                      ReferenceSample(0.0, *(np.full(len(rig.channels), v)
                                             for v in (0.006, 0.0, 0.0))))
    assert (controller.kernel_arguments(DT) is not None) == compiled()
    controller.switch('fh_sdre')          # a hand-over is pending: update runs numpy
    assert controller.kernel_arguments(DT) is None


    class Logged(Controller):             # an update of its own must not be bypassed
        def update(self, *arguments, **options):
            return super().update(*arguments, **options)

    assert Logged(rig, active='pd').kernel_arguments(0.0) is None
