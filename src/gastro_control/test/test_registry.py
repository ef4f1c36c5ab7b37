"""The law registry is the one list of laws, and a law the compiled path cannot run is refused
by name: never another law's arithmetic, never open loop, in its place."""

from __future__ import annotations

import numpy as np
import pytest

from gastro_control import registry
from gastro_control.config import ControllerConfig
from gastro_control.controller_node import PARAMETERS
from gastro_control.controllers import (
    Controller,
    ControllerInputError,
    UnknownControllerError,
    compiled,
    compiled_tick,
    make_controller,
)
from gastro_control.laws import PdLaw, build_laws
from gastro_description.rig import load_rig
from gastro_description.signals import ReferenceSample

RIG = load_rig()
CHANNELS = len(RIG.channels)


class DoubledPdLaw(PdLaw):
    """A law of its own arithmetic (twice PD's force) that inherits PD's kernel tables: the
    compiled PD branch would compute half of its force."""

    name = 'doubled_pd'

    def update(self, t_s, dt_s, state, reference):
        return 2.0 * super().update(t_s, dt_s, state, reference)


@pytest.fixture
def doubled_pd(monkeypatch):
    monkeypatch.setitem(registry.LAWS, 'doubled_pd', f'{__name__}:DoubledPdLaw')
    return 'doubled_pd'


def test_every_name_is_its_class_name_and_every_list_is_the_registry() -> None:
    assert registry.LAW_NAMES == tuple(registry.LAWS)
    for name in registry.LAW_NAMES:
        assert registry.law_class(name).name == name
    controller = make_controller('pd', RIG)
    assert tuple(controller.laws) == registry.LAW_NAMES
    (choices,) = [spec.choices for spec in PARAMETERS if spec.name == 'controller']
    assert tuple(choices) == registry.LAW_NAMES


def test_an_unknown_name_is_refused_naming_it_and_the_known() -> None:
    with pytest.raises(UnknownControllerError, match=r"unknown controller 'pid' \(known: "
                       + ', '.join(registry.LAW_NAMES) + r'\)'):
        registry.law_class('pid')
    with pytest.raises(registry.UnknownLawError, match="'pid'"):
        make_controller('pid', RIG)


def reference() -> ReferenceSample:
    zero = np.zeros(CHANNELS)
    return ReferenceSample(0.0, np.full(CHANNELS, RIG.course.neutral_m), zero, zero)


def test_a_law_without_its_own_branch_runs_its_own_arithmetic(doubled_pd) -> None:
    """The default path runs the law's update (twice PD), never PD's compiled branch."""
    measured = np.full(CHANNELS, RIG.course.neutral_m + 0.002)
    config = ControllerConfig()
    forces = {}
    for name in ('pd', doubled_pd):
        controller = make_controller(name, RIG, config)
        forces[name] = controller.compute_demand(0.0, 0.005, measured, reference())[0]
        commands = controller.update(0.0, 0.005, measured, reference())
        # what update hands the allocator is the law's own demand
        np.testing.assert_array_equal(controller.transfer._last_output_n, forces[name])
        assert np.all(np.isfinite(commands.force_n))
    np.testing.assert_allclose(forces[doubled_pd], 2.0 * forces['pd'])
    assert np.all(forces['pd'] != 0.0)


@pytest.mark.skipif(not compiled(), reason='the compiled tick is off')
def test_compiled_demanded_refuses_a_law_without_a_branch_by_name(doubled_pd) -> None:
    with pytest.raises(ControllerInputError, match="'doubled_pd' \\(DoubledPdLaw\\) has no "
                       'branch in the compiled'):
        Controller(RIG, active=doubled_pd, compiled=True)
    controller = Controller(RIG, active='pd', compiled=True)
    with pytest.raises(ControllerInputError, match="'doubled_pd'"):
        controller.switch(doubled_pd)
    assert controller.active == 'pd'
    default = Controller(RIG, active=doubled_pd)
    assert default.kernel_arguments(0.0) is None
    assert "'doubled_pd'" in default.kernel_refusal(0.0)


@pytest.mark.skipif(not compiled(), reason='the compiled tick is off')
def test_the_kernel_refuses_a_code_it_has_no_branch_for_and_says_which_law() -> None:
    """Status 3, nothing changed (no open loop in its place); the error names law and reason."""
    controller = make_controller('pd', RIG)
    (_, *arguments) = controller.kernel_arguments(0.0)
    state = [np.copy(array) for array in arguments]
    measured = np.full(CHANNELS, RIG.course.neutral_m + 0.002)
    ref = reference()
    out = np.full((5, CHANNELS), -7.0)
    flags = np.zeros((2, CHANNELS), dtype=bool)
    status = compiled_tick()(99, 0.0, False, False, 0.0, *arguments, measured, ref.position_m,
                             ref.velocity_m_s, ref.acceleration_m_s2, measured, out, flags)
    assert status == 3
    assert np.all(out == -7.0)
    for before, after in zip(state, arguments):
        np.testing.assert_array_equal(before, after)
    with pytest.raises(RuntimeError, match=r"compiled controller tick of 'pd' failed at t = 0.0 "
                       r's: a law code with no branch in the compiled tick \(status 3\)'):
        controller.kernel_failed(0.0, status)


def test_build_laws_is_the_registry(doubled_pd) -> None:
    controller = make_controller('pd', RIG)
    laws = build_laws(controller.plant, ControllerConfig())
    assert tuple(laws) == (*registry.LAW_NAMES, doubled_pd)
    assert type(laws[doubled_pd]) is DoubledPdLaw
