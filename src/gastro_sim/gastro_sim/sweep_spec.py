"""Sweep specification: a YAML file (or a Python call) -> a list of runs (pure, no rclpy).

A sweep is one base setting, a ``grid`` (every combination of the listed values) and/or a list
of ``runs`` (each one named setting); with both, every listed run is combined with every grid
point. Example (``config/sweep_example.yaml`` is a complete one)::

    name: pd_gain
    duration_s: 40.0          # simulated seconds per run
    skip_s: 10.0              # left out of the figures at the start
    main_figure: mean_rmse_mm # what the plot shows against plot_against
    plot_against: gains.kp_n_per_mm
    base: {controller: pd, wave: sinusoid}
    grid:
      gains.kp_n_per_mm: [1.0, 2.0, 5.0]
      seed: [1, 2]

Variables (what ``base``, ``grid`` and ``runs`` may set):

* ``controller`` (a law of the registry, ``gastro_control/registry.py``), ``wave`` (sinusoid,
  sawtooth, or empty for the preset's), ``preset`` (the sequencer's presets), ``food_ml``
  (balloon volume, ml), ``seed``;
* ``gains.<field>``: any :class:`gastro_control.config.ControllerConfig` option, the laws'
  own parameters included (``gains.kp_n_per_mm``, ``gains.q_weight``, ``gains.ki_n_per_mm_s``);
* ``plant.<section>.<field>``: any field of the simulator's parameter file
  (``plant.mismatch.stiffness_scale``, ``plant.pneumatics.regulator_dead_time_s``, ...);
* ``reference.<field>``: any sequencer wave setting (``reference.frequency_hz``, ...).

What the file can check alone is checked when it is loaded: an unknown key or variable raises
:class:`SweepSpecError` naming it, the nearest valid name, the file and the line and column; so
does a value of the wrong type, an unknown controller, wave or preset. A number the physics
refuses (a negative mass scale, a gain out of range) is the run's business: that run fails and
its row says why, the other runs go on (see :mod:`gastro_sim.sweep`).
"""

from __future__ import annotations

import difflib
import itertools
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from gastro_description.rig import Rig, RigDescriptionError, load_rig
from gastro_sim.config import PLANTS, SimConfig, SimConfigError, load_sim_config

__all__ = [
    'FIGURE_BASES',
    'RunSpec',
    'SweepSpec',
    'SweepSpecError',
    'figure_names',
    'load_sweep_spec',
    'parse_sweep_spec',
    'sweep_members',
    'variable_names',
]

#: the per-run figures (Table 4 of the paper): the mean over segments, then each segment.
FIGURE_BASES = ('rmse_mm', 'control_norm')
#: top-level variables and what kind of value each takes.
_TOP_VARIABLES = {'controller': 'choice', 'wave': 'choice', 'preset': 'choice',
                  'food_ml': 'number', 'seed': 'int'}
#: where each variable goes in the table (and in a run's settings): this order.
_GROUPS = ('gains', 'plant', 'reference')
# Set at the top level instead (a second way to set them would only make conflicts).
_PLANT_EXCLUDED = ('seed', 'food.volume_m3', 'source', 'plant')
#: the contact presets are the sim file's, not sweep variables (``plant.contact.sample`` is)
_PLANT_EXCLUDED_PREFIX = 'contact.samples.'
_REFERENCE_EXCLUDED = ('preset', 'wave')
_SPEC_KEYS = ('name', 'duration_s', 'skip_s', 'rig_file', 'sim_file', 'plant', 'main_figure',
              'plot_against', 'base', 'grid', 'runs')


class SweepSpecError(ValueError):
    """A sweep specification that cannot be run: names the file, line:column, key and problem."""

    def __init__(self, source: str, key: str, problem: str, *, line: int | None = None,
                 column: int | None = None) -> None:
        self.source = source
        self.key = key
        self.problem = problem
        self.line = line
        self.column = column
        where = source if line is None else f'{source}:{line}:{column}'
        super().__init__(f'{where}: {key}: {problem}' if key else f'{where}: {problem}')


@dataclass(frozen=True)
class RunSpec:
    """One member of a sweep: everything a worker needs to do the run (picklable, no files).

    ``settings``: (variable, value) pairs in table order (see the module docstring for the
    variables); a variable left out takes the sim file's, the sequencer's or the controller
    config's default. ``rig`` and ``sim`` are the loaded base description and parameter file,
    so a remote worker needs neither file.
    """

    index: int
    settings: tuple[tuple[str, Any], ...]
    duration_s: float
    skip_s: float
    rig: Rig
    sim: SimConfig

    def setting(self, name: str, default: Any = None) -> Any:
        for key, value in self.settings:
            if key == name:
                return value
        return default

    def group(self, prefix: str) -> dict[str, Any]:
        """The settings under ``prefix.`` with the prefix taken off (``gains`` -> {kp_n_per_mm})."""
        head = prefix + '.'
        return {key[len(head):]: value for key, value in self.settings if key.startswith(head)}


@dataclass(frozen=True)
class SweepSpec:
    """A loaded sweep: its members and how to report them."""

    name: str
    source: str
    members: tuple[RunSpec, ...]
    variables: tuple[str, ...]      # the table's setting columns, in order
    varied: tuple[str, ...]         # those that take more than one value
    main_figure: str
    plot_against: str | None
    duration_s: float
    skip_s: float


def _controller_names() -> tuple[str, ...]:
    from gastro_control.controllers import CONTROLLER_NAMES
    return tuple(CONTROLLER_NAMES)


def _choices(name: str) -> tuple[str, ...]:
    if name == 'controller':
        return _controller_names()
    if name == 'wave':
        from gastro_sequencer.settings import WAVES
        return tuple(WAVES)
    from gastro_sequencer.presets import PRESETS
    return tuple(PRESETS)


def _kind_of(value: Any) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'int'
    if isinstance(value, float):
        return 'number'
    if isinstance(value, (tuple, list)):
        return 'numbers'
    return 'str'


def _variable_kinds(sim: SimConfig) -> dict[str, str]:
    """Every variable a sweep may set and the kind of its value."""
    from gastro_control.config import ControllerConfig
    from gastro_sequencer.settings import SequencerSettings

    kinds = dict(_TOP_VARIABLES)
    controller = ControllerConfig()
    for name in ControllerConfig.field_names():      # (the laws' own parameters too)
        kinds[f'gains.{name}'] = _kind_of(getattr(controller, name))
    for key, value in _flatten(asdict(sim)).items():
        if key not in _PLANT_EXCLUDED and not key.startswith(_PLANT_EXCLUDED_PREFIX):
            kinds[f'plant.{key}'] = _kind_of(value)
    settings = SequencerSettings()
    for item in fields(settings):
        if item.name not in _REFERENCE_EXCLUDED:
            kinds[f'reference.{item.name}'] = _kind_of(getattr(settings, item.name))
    return kinds


def _flatten(mapping: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in mapping.items():
        if isinstance(value, Mapping):
            out.update(_flatten(value, f'{prefix}{key}.'))
        else:
            out[f'{prefix}{key}'] = value
    return out


def variable_names(sim: SimConfig | None = None) -> tuple[str, ...]:
    """Every variable a sweep may set, in table order."""
    return tuple(_variable_kinds(sim if sim is not None else load_sim_config()))


def figure_names(segments: Sequence[str]) -> tuple[str, ...]:
    """The figure columns of the table: mean over segments, then per segment (Table 4)."""
    names = [f'mean_{base}' for base in FIGURE_BASES]
    for segment in segments:
        names += [f'{segment}_{base}' for base in FIGURE_BASES]
    return tuple(names)


# -- YAML with positions -------------------------------------------------------------------

class _MarkedDict(dict):
    """A mapping that remembers where each key and value stood in the file."""

    key_marks: dict[Any, yaml.Mark]
    value_marks: dict[Any, yaml.Mark]
    mark: yaml.Mark | None = None


class _MarkedList(list):
    marks: list[yaml.Mark]
    mark: yaml.Mark | None = None


class _MarkedLoader(yaml.SafeLoader):
    """SafeLoader whose mappings and lists carry marks, and which refuses duplicate keys."""


def _construct_mapping(loader: _MarkedLoader, node: yaml.MappingNode) -> _MarkedDict:
    loader.flatten_mapping(node)
    result = _MarkedDict()
    result.key_marks, result.value_marks, result.mark = {}, {}, node.start_mark
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in result:
            raise _DuplicateKey(key, key_node.start_mark)
        result[key] = loader.construct_object(value_node, deep=True)
        result.key_marks[key] = key_node.start_mark
        result.value_marks[key] = value_node.start_mark
    return result


def _construct_sequence(loader: _MarkedLoader, node: yaml.SequenceNode) -> _MarkedList:
    result = _MarkedList(loader.construct_object(item, deep=True) for item in node.value)
    result.marks, result.mark = [item.start_mark for item in node.value], node.start_mark
    return result


class _DuplicateKey(Exception):
    def __init__(self, key: Any, mark: yaml.Mark) -> None:
        super().__init__(key)
        self.key = key
        self.mark = mark


_MarkedLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_MarkedLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG,
                              _construct_sequence)


def load_sweep_spec(path: str | os.PathLike[str]) -> SweepSpec:
    """Load and validate the sweep file at ``path`` (``rig_file``/``sim_file`` relative to it)."""
    file_path = Path(path)
    source = str(file_path)
    try:
        text = file_path.read_text(encoding='utf-8')
    except OSError as exc:
        raise SweepSpecError(source, '', f'cannot read file ({exc.strerror})') from None
    try:
        document = yaml.load(text, Loader=_MarkedLoader)  # noqa: S506 (a SafeLoader subclass)
    except _DuplicateKey as exc:
        raise SweepSpecError(source, str(exc.key), 'duplicate key', line=exc.mark.line + 1,
                             column=exc.mark.column + 1) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        raise SweepSpecError(source, '', f'not valid YAML ({getattr(exc, "problem", exc)})',
                             line=None if mark is None else mark.line + 1,
                             column=None if mark is None else mark.column + 1) from None
    return parse_sweep_spec(document, source=source, base_dir=file_path.parent)


def parse_sweep_spec(document: Any, *, source: str = '<memory>',
                     base_dir: str | os.PathLike[str] | None = None,
                     rig: Rig | None = None, sim: SimConfig | None = None) -> SweepSpec:
    """Validate a parsed sweep document (a plain dict works too; it has no positions).

    ``rig``/``sim``: use these instead of the document's ``rig_file``/``sim_file`` (or the
    installed defaults).
    """
    check = _Checker(source)
    if not isinstance(document, Mapping):
        raise check.error(None, '', 'the file must hold a mapping (name, duration_s, grid, ...)')
    check.keys(document, _SPEC_KEYS, '')
    base_path = Path(base_dir) if base_dir is not None else Path.cwd()
    name = document.get('name', Path(source).stem if source != '<memory>' else 'sweep')
    if not isinstance(name, str) or not name:
        raise check.error(document, 'name', 'must be a non-empty string')
    duration_s = check.number(document, 'duration_s', required=True)
    skip_s = check.number(document, 'skip_s', default=0.0)
    if not duration_s > 0.0:
        raise check.error(document, 'duration_s', f'must be > 0, got {duration_s!r}')
    if not 0.0 <= skip_s < duration_s:
        raise check.error(document, 'skip_s', f'must be in 0..duration_s ({duration_s:g}), '
                          f'got {skip_s!r}')
    try:
        if rig is None:
            rig = load_rig(_path(check, document, 'rig_file', base_path))
        if sim is None:
            plant = document.get('plant', 'nominal')
            if plant not in PLANTS:
                raise check.error(document, 'plant', f'must be one of {", ".join(PLANTS)}, '
                                  f'got {plant!r}')
            sim = load_sim_config(_path(check, document, 'sim_file', base_path), plant=plant)
    except (RigDescriptionError, SimConfigError) as exc:
        raise SweepSpecError(source, '', str(exc)) from None
    kinds = _variable_kinds(sim)

    base = document.get('base', {})
    if not isinstance(base, Mapping):
        raise check.error(document, 'base', 'must be a mapping of variable: value')
    base_settings = {key: check.value(base, key, kinds, 'base.') for key in base}

    grid = document.get('grid', {})
    if not isinstance(grid, Mapping):
        raise check.error(document, 'grid', 'must be a mapping of variable: [values]')
    grid_values: dict[str, list[Any]] = {}
    for key in grid:
        values = grid[key]
        if not isinstance(values, list) or not values:
            raise check.error(grid, key, 'must be a non-empty list of values', prefix='grid.')
        check.variable(grid, key, kinds, 'grid.')
        grid_values[key] = [check.item(grid, key, index, kinds) for index in range(len(values))]

    runs = document.get('runs', [])
    if not isinstance(runs, list):
        raise check.error(document, 'runs', 'must be a list of {variable: value} mappings')
    run_settings: list[dict[str, Any]] = []
    for index, entry in enumerate(runs):
        if not isinstance(entry, Mapping):
            raise check.error(runs, index, 'must be a mapping of variable: value',
                              prefix='runs.')
        for key in entry:
            if key in grid_values:
                raise check.error(entry, key, 'is also a grid variable: set it in one place',
                                  prefix=f'runs[{index}].')
        run_settings.append({key: check.value(entry, key, kinds, f'runs[{index}].')
                             for key in entry})

    combined = sweep_members(base_settings, grid_values, run_settings)
    if not any('controller' in settings for settings in combined):
        raise check.error(document, '', 'no controller: set base.controller, a grid of '
                          'controllers or one per run')
    missing = [i for i, settings in enumerate(combined) if 'controller' not in settings]
    if missing:
        raise check.error(document, 'runs', f'run {missing[0]} has no controller (set '
                          'base.controller as the default)')
    order = {name: i for i, name in enumerate(kinds)}
    variables = tuple(sorted({key for settings in combined for key in settings}
                             | {'controller', 'wave', 'preset', 'food_ml', 'seed'},
                             key=order.__getitem__))
    # A plant or gain column that some member sets shows, for the others, the value they run
    # with (the sim file's, the controller config's default) instead of a blank.
    defaults = _defaults(sim)
    for settings in combined:
        for variable in variables:
            if variable in defaults and variable not in settings:
                settings[variable] = defaults[variable]
    varied = tuple(variable for variable in variables
                   if len({_hashable(s.get(variable)) for s in combined}) > 1)
    segments = [segment.name for segment in rig.segments]
    figures = figure_names(segments)
    main_figure = document.get('main_figure', 'mean_rmse_mm')
    if main_figure not in figures:
        raise check.error(document, 'main_figure', f'unknown figure {main_figure!r}'
                          f'{_nearest(main_figure, figures)} (figures: {", ".join(figures)})')
    plot_against = document.get('plot_against')
    if plot_against is None:
        plot_against = next(iter(grid_values), None) or (varied[0] if varied else None)
    elif plot_against not in varied:
        raise check.error(document, 'plot_against', f'{plot_against!r} is not a variable the '
                          f'sweep varies{_nearest(str(plot_against), varied)}'
                          f' (varied: {", ".join(varied) or "none"})')
    members = tuple(
        RunSpec(index=i, settings=tuple((variable, settings[variable])
                                        for variable in variables if variable in settings),
                duration_s=duration_s, skip_s=skip_s, rig=rig, sim=sim)
        for i, settings in enumerate(combined))
    return SweepSpec(name=name, source=source, members=members, variables=variables,
                     varied=varied, main_figure=main_figure, plot_against=plot_against,
                     duration_s=duration_s, skip_s=skip_s)


def _defaults(sim: SimConfig) -> dict[str, Any]:
    from gastro_control.config import ControllerConfig

    controller = ControllerConfig()
    values = {f'gains.{name}': getattr(controller, name)
              for name in ControllerConfig.field_names()}
    values.update({f'plant.{key}': value for key, value in _flatten(asdict(sim)).items()
                   if key not in _PLANT_EXCLUDED
                   and not key.startswith(_PLANT_EXCLUDED_PREFIX)})
    return values


def sweep_members(base: Mapping[str, Any], grid: Mapping[str, Sequence[Any]] | None = None,
                  runs: Iterable[Mapping[str, Any]] = ()) -> list[dict[str, Any]]:
    """The settings of every member: each run (or the base alone) times each grid point.

    Order: runs in their order, and within a run the grid's points with the last grid key
    changing fastest (as nested loops written in the file's key order).
    """
    grid = grid or {}
    entries = list(runs) or [{}]
    keys = list(grid)
    members = []
    for entry in entries:
        for point in itertools.product(*(grid[key] for key in keys)):
            settings = dict(base)
            settings.update(entry)
            settings.update(zip(keys, point))
            members.append(settings)
    return members


def _hashable(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def _nearest(name: str, candidates: Iterable[str]) -> str:
    matches = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.5)
    return f' (did you mean {matches[0]!r}?)' if matches else ''


def _path(check: _Checker, document: Mapping[str, Any], key: str, base: Path) -> Path | None:
    value = document.get(key)
    if value is None:
        return None
    if not isinstance(value, str) or not value:
        raise check.error(document, key, 'must be a file path')
    path = Path(value)
    return path if path.is_absolute() else base / path


class _Checker:
    """Type and name checks that report the file, line and column of what they refuse."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, container: Any, key: Any, problem: str, *, prefix: str = '',
              at_value: bool = False) -> SweepSpecError:
        mark = None
        if isinstance(container, _MarkedDict):
            marks = container.value_marks if at_value else container.key_marks
            mark = marks.get(key, container.mark)
        elif isinstance(container, _MarkedList):
            mark = container.marks[key] if isinstance(key, int) and key < len(
                container.marks) else container.mark
        label = f'{prefix}{key}' if not isinstance(key, int) else f'{prefix.rstrip(".")}[{key}]'
        return SweepSpecError(self.source, label, problem,
                              line=None if mark is None else mark.line + 1,
                              column=None if mark is None else mark.column + 1)

    def keys(self, mapping: Mapping[str, Any], allowed: Sequence[str], prefix: str) -> None:
        for key in mapping:
            if key not in allowed:
                raise self.error(mapping, key, f'unknown key{_nearest(str(key), allowed)}',
                                 prefix=prefix)

    def number(self, mapping: Mapping[str, Any], key: str, *, required: bool = False,
               default: float = math.nan) -> float:
        if key not in mapping:
            if required:
                raise self.error(mapping, '', f'missing key {key!r}')
            return default
        value = mapping[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
                value):
            raise self.error(mapping, key, f'must be a finite number, got {value!r}'
                             f'{_exponent_hint(value)}', at_value=True)
        return float(value)

    def variable(self, mapping: Mapping[str, Any], key: Any, kinds: Mapping[str, str],
                 prefix: str) -> str:
        if not isinstance(key, str) or key not in kinds:
            raise self.error(mapping, key, f'unknown variable{_nearest(str(key), kinds)} '
                             '(controller, wave, preset, food_ml, seed, gains.<field>, '
                             'plant.<section>.<field>, reference.<field>)', prefix=prefix)
        return key

    def value(self, mapping: Mapping[str, Any], key: Any, kinds: Mapping[str, str],
              prefix: str) -> Any:
        self.variable(mapping, key, kinds, prefix)
        return self._checked(key, mapping[key], kinds[key],
                             lambda problem: self.error(mapping, key, problem, prefix=prefix,
                                                        at_value=True))

    def item(self, grid: Mapping[str, Any], key: str, index: int,
             kinds: Mapping[str, str]) -> Any:
        values = grid[key]
        return self._checked(key, values[index], kinds[key],
                             lambda problem: self.error(values, index, problem,
                                                        prefix=f'grid.{key}.'))

    def _checked(self, name: str, value: Any, kind: str, fail: Any) -> Any:
        if kind == 'choice':
            choices = _choices(name)
            if value is None and name == 'wave':
                return ''
            if not isinstance(value, str) or value not in choices:
                raise fail(f'unknown {name} {value!r}{_nearest(str(value), choices)} '
                           f'(one of: {", ".join(repr(c) if not c else c for c in choices)})')
            return value
        if kind == 'int':
            if isinstance(value, bool) or not isinstance(value, int):
                raise fail(f'must be an integer, got {value!r}')
            return value
        if kind == 'number':
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise fail(f'must be a number, got {value!r}{_exponent_hint(value)}')
            if not math.isfinite(value):
                raise fail(f'must be finite, got {value!r}')
            return float(value)
        if kind == 'bool':
            if not isinstance(value, bool):
                raise fail(f'must be true or false, got {value!r}')
            return value
        if kind == 'numbers':
            if not isinstance(value, list) or any(
                    isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
                raise fail(f'must be a list of numbers, got {value!r}')
            return tuple(float(v) for v in value)
        if not isinstance(value, str):
            raise fail(f'must be a string, got {value!r}')
        return value


def _exponent_hint(value: Any) -> str:
    if isinstance(value, str) and 'e' in value.lower():
        try:
            float(value)
        except ValueError:
            return ''
        return ' (YAML reads 1e5 as text: write 1.0e+5)'
    return ''
