"""One member of a sweep: its setup, its run alone, its row (pure, no rclpy).

What :mod:`gastro_sim.sweep` (the backends, the table) and :mod:`gastro_sim.sweep_ensemble` (a
chunk of members as one ensemble) both need of a member, in one module that imports neither of
them (so the two do not import each other). :mod:`gastro_sim.sweep` re-exports every name.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

from gastro_control.metrics import CONTROL_NORM_DEFINITION, RMSE_DEFINITION
from gastro_sim.config import SimConfig, SimConfigError, parse_sim_config
from gastro_sim.sweep_spec import RunSpec, figure_names

__all__ = [
    'DEFINITIONS',
    'MemberRunner',
    'MemberSetup',
    'PlantSettingError',
    'SweepRow',
    'apply_plant',
    'failed_row',
    'member_setup',
    'run_member',
    'run_members',
    'score',
]

DEFINITIONS = {
    'rmse_mm': f'{RMSE_DEFINITION}; per segment the mean of its channels, mean_ = the mean of '
               'the segments (Table 4)',
    'control_norm': f'{CONTROL_NORM_DEFINITION}; per segment the mean of its channels, mean_ = '
                    'the mean of the segments (Table 4)',
    'window': 'the figures leave out the first skip_s seconds of each run',
}


@dataclass(frozen=True)
class SweepRow:
    """The outcome of one member: its settings, ``ok`` or ``failed`` (with why), its figures."""

    index: int
    settings: tuple[tuple[str, Any], ...]
    status: str
    error: str
    figures: tuple[tuple[str, float], ...]
    simulated_s: float

    @property
    def ok(self) -> bool:
        return self.status == 'ok'

    def figure(self, name: str) -> float | None:
        return dict(self.figures).get(name)

    def record(self, variables: Sequence[str], figures: Sequence[str]) -> dict[str, Any]:
        """The row as table columns (``None`` for a setting left to its default or a figure
        a failed run does not have)."""
        settings = dict(self.settings)
        values = dict(self.figures)
        out: dict[str, Any] = {'run': self.index}
        out.update({name: _plain(settings.get(name)) for name in variables})
        out.update({'status': self.status, 'error': self.error})
        out.update({name: values.get(name) for name in figures})
        out['simulated_s'] = self.simulated_s
        return out


MemberRunner = Callable[[Sequence[RunSpec]], list[SweepRow]]


def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


class PlantSettingError(ValueError):
    """A sweep's plant setting that the simulator's parameter checks refuse."""


def apply_plant(sim: SimConfig, plant: dict[str, Any]) -> SimConfig:
    """``sim`` with the dotted ``plant`` overrides, validated by the parameter file's own checks."""
    if not plant:
        return sim
    document = asdict(sim)
    source = document.pop('source')
    plant_name = document.pop('plant')         # nominal | rig_like: a name, not a parameter
    # the contact presets stay as the file gave them; only the sample in the lumen is a setting
    document.pop('contact')
    sample = plant.get('contact.sample')
    for dotted, value in plant.items():
        if dotted == 'contact.sample':
            continue
        target = document
        *sections, leaf = dotted.split('.')
        for section in sections:
            target = target[section]
        if leaf not in target:
            raise PlantSettingError(f'plant.{dotted}: no such simulator parameter')
        target[leaf] = value
    try:
        parsed = replace(parse_sim_config({'sim': document}, source=source), plant=plant_name,
                         contact=sim.contact)
        return parsed if sample is None else parsed.with_contact(sample)
    except SimConfigError as exc:
        if exc.key in plant:  # name it as the sweep does
            raise PlantSettingError(f'plant.{exc.key}: {exc.problem} (the check of {source})'
                                    ) from None
        raise


@dataclass(frozen=True)
class MemberSetup:
    """What a member runs with: its sim configuration, controller and reference (and keys that
    say which members could share a controller core or a reference in an ensemble)."""

    config: SimConfig
    controller_name: str
    controller_config: Any          # gastro_control.config.ControllerConfig
    reference_key: tuple[Any, ...]

    def controller(self, rig: Any) -> Any:
        from gastro_control.controllers import make_controller
        from gastro_control.law_admittance import AdmittanceLaw, estimate_fed
        core = make_controller(self.controller_name, rig, self.controller_config)
        if isinstance(core.active_law, AdmittanceLaw):
            # fed the contact-force estimate each tick, as the contact_force node feeds it
            core = estimate_fed(core, step_s=self.config.step_s,
                                sensor_filter_cutoff_hz=self.config.sensor.filter_cutoff_hz,
                                sensor_filter_order=self.config.sensor.filter_order)
        return core

    def reference(self, rig: Any) -> Any:
        from gastro_sim.batch import sequencer_reference
        wave, preset, settings = self.reference_key
        return sequencer_reference(rig, wave=wave, preset=preset, **dict(settings))


def member_setup(member: RunSpec) -> MemberSetup:
    """The member's configuration, validated by the simulator's and controller's own checks
    (raises on a value they refuse)."""
    # Imported here so gastro_control's composition can move behind make_controller without
    # this module changing.
    from gastro_control.config import ControllerConfig

    config = apply_plant(member.sim, member.group('plant'))
    seed = member.setting('seed')
    if seed is not None:
        config = config.with_seed(seed)
    food_ml = member.setting('food_ml')
    if food_ml is not None:
        config = config.with_food(food_ml * 1e-6)
    config = config.check_against(member.rig.lumen_volume_m3)
    gains = ControllerConfig().with_changes(**member.group('gains'))
    reference_key = (member.setting('wave', '') or '', member.setting('preset', 'paper'),
                     tuple(sorted(member.group('reference').items())))
    setup = MemberSetup(config, member.setting('controller'), gains, reference_key)
    # Build both once here so a bad name or value fails this member, not a whole ensemble.
    setup.controller(member.rig)
    setup.reference(member.rig)
    return setup


def score(member: RunSpec, setup: MemberSetup, result: Any) -> SweepRow:
    """The member's row from its finished run (a ``BatchResult``)."""
    # one common window for every member (not each channel's from its wave onset): a sweep
    # compares settings, and a channel without a window would read as a diverged run
    figures = result.figures(skip_s=member.skip_s, established=False)
    values = {'mean_rmse_mm': figures.mean_rmse_mm,
              'mean_control_norm': figures.mean_control_norm}
    for segment in figures.segment_rmse_mm:
        values[f'{segment}_rmse_mm'] = figures.segment_rmse_mm[segment]
        values[f'{segment}_control_norm'] = figures.segment_control_norm[segment]
    status, error = 'ok', ''
    bad = [name for name, value in values.items() if not math.isfinite(value)]
    if bad:
        status, error = 'failed', f'figures not finite ({", ".join(bad)}): the run diverged'
    names = figure_names([segment.name for segment in member.rig.segments])
    return SweepRow(member.index, _effective_settings(member, setup.config), status, error,
                    tuple((name, float(values[name])) for name in names),
                    len(result.t_s) * setup.config.step_s)


def _effective_settings(member: RunSpec, config: SimConfig | None) -> tuple[tuple[str, Any], ...]:
    """The member's settings with the defaults it ran with filled in (seed, food, preset)."""
    settings = dict(member.settings)
    settings.setdefault('preset', 'paper')
    settings.setdefault('wave', '')
    if config is not None:
        settings.setdefault('seed', config.seed)
        settings.setdefault('food_ml', config.food.volume_m3 * 1e6)
    else:
        settings.setdefault('seed', member.sim.seed)
        settings.setdefault('food_ml', member.sim.food.volume_m3 * 1e6)
    order = [name for name, _ in member.settings]
    order += [name for name in settings if name not in order]
    return tuple((name, settings[name]) for name in order)


def run_member(member: RunSpec) -> SweepRow:
    """Do one run alone (:func:`gastro_sim.batch.run_batch`) and score it; any error becomes a
    failed row (nothing raises out)."""
    from gastro_sim.batch import run_batch

    setup = None
    try:
        setup = member_setup(member)
        result = run_batch(member.rig, setup.config, setup.controller(member.rig),
                           setup.reference(member.rig), duration_s=member.duration_s)
        return score(member, setup, result)
    except Exception as exc:  # noqa: BLE001 - a member's failure is data, reported in its row
        return failed_row(member, exc, setup.config if setup else None)


def failed_row(member: RunSpec, exc: BaseException | str,
               config: SimConfig | None = None) -> SweepRow:
    """The row of a member that did not finish (its error, no figures)."""
    message = exc if isinstance(exc, str) else f'{type(exc).__name__}: {exc}'
    return SweepRow(member.index, _effective_settings(member, config), 'failed',
                    message.replace('\n', ' '), (), 0.0)


def run_members(members: Sequence[RunSpec]) -> list[SweepRow]:
    """The default member runner: each member alone, in order."""
    return [run_member(member) for member in members]
