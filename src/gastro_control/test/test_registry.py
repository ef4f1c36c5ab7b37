"""The law registry is the one list of laws, and a law the compiled path cannot run is refused
by name: never another law's arithmetic, never open loop, in its place."""

from __future__ import annotations

from pathlib import Path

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
from gastro_control.law_pd import PdLaw
from gastro_control.laws import build_laws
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
    with pytest.raises(UnknownControllerError, match=r"unknown controller 'lqg' \(known: "
                       + ', '.join(registry.LAW_NAMES) + r'\)'):
        registry.law_class('lqg')
    with pytest.raises(registry.UnknownLawError, match="'lqg'"):
        make_controller('lqg', RIG)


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


class NoStepLaw:
    """A law of the Law protocol alone (no step): it can run only its own update."""

    name = 'no_step'

    def __init__(self, plant, config) -> None:
        self._pd = PdLaw(plant, config)

    def update(self, t_s, dt_s, state, reference):
        return 3.0 * self._pd.update(t_s, dt_s, state, reference)

    def reset(self) -> None:
        """No state."""


@pytest.mark.skipif(not compiled(), reason='the compiled tick is off')
def test_compiled_demanded_refuses_a_law_it_cannot_run_exactly_by_name(doubled_pd,
                                                                      monkeypatch) -> None:
    with pytest.raises(ControllerInputError, match="'doubled_pd' \\(DoubledPdLaw\\) has an "
                       'update of its own'):
        Controller(RIG, active=doubled_pd, compiled=True)
    controller = Controller(RIG, active='pd', compiled=True)
    with pytest.raises(ControllerInputError, match="'doubled_pd'"):
        controller.switch(doubled_pd)
    assert controller.active == 'pd'
    default = Controller(RIG, active=doubled_pd)
    assert default.kernel_arguments(0.0) is None
    assert "'doubled_pd'" in default.kernel_refusal(0.0)
    monkeypatch.setitem(registry.LAWS, 'no_step', f'{__name__}:NoStepLaw')
    with pytest.raises(ControllerInputError, match="'no_step' \\(NoStepLaw\\) has no step"):
        Controller(RIG, active='no_step', compiled=True)
    measured = np.full(CHANNELS, RIG.course.neutral_m + 0.002)
    forces = []
    for name in ('pd', 'no_step'):
        controller = make_controller(name, RIG)
        controller.update(0.0, 0.005, measured, reference())
        forces.append(controller.transfer._last_output_n)      # the force before allocation
    np.testing.assert_allclose(forces[1], 3.0 * forces[0])


@pytest.mark.skipif(not compiled(), reason='the compiled tick is off')
def test_each_law_has_its_own_compiled_tick_and_failures_name_the_law() -> None:
    ticks = {name: compiled_tick(name) for name in registry.LAW_NAMES}
    assert len({id(tick) for tick in ticks.values()}) == len(ticks)
    controller = make_controller('pd', RIG)
    assert controller.kernel_arguments(0.0)[0] is ticks['pd']
    with pytest.raises(RuntimeError, match=r"compiled controller tick of 'pd' failed at t = 0.0 "
                       r's: an input or state array without one value per channel \(status 1\)'):
        controller.kernel_failed(0.0, 1)


def test_build_laws_is_the_registry(doubled_pd) -> None:
    controller = make_controller('pd', RIG)
    laws = build_laws(controller.plant, ControllerConfig())
    assert tuple(laws) == (*registry.LAW_NAMES, doubled_pd)
    assert type(laws[doubled_pd]) is DoubledPdLaw


DOCS = Path(__file__).resolve().parents[3] / 'docs' / 'adding-a-law.md'


def test_the_docs_table_of_laws_is_the_registry() -> None:
    text = DOCS.read_text(encoding='utf-8')
    block = text.split('<!-- laws -->', 1)[1].split('<!-- /laws -->', 1)[0]
    rows = [tuple(cell.strip().strip('`') for cell in line.strip().strip('|').split('|'))
            for line in block.strip().splitlines()[2:]]
    assert rows == [(name, *target.split(':')) for name, target in registry.LAWS.items()]


def test_the_docs_worked_example_is_the_module_verbatim() -> None:
    from gastro_control import law_pid

    text = DOCS.read_text(encoding='utf-8')
    excerpt = text.split('```python\nPARAMETERS = ', 1)[1].split('```', 1)[0]
    source = Path(law_pid.__file__).read_text(encoding='utf-8')
    assert 'PARAMETERS = ' + excerpt in source
    assert 'def step(' in excerpt and "'pid'" in excerpt
    assert "    'pid': 'gastro_control.law_pid:PidLaw',\n" in Path(registry.__file__).read_text()
