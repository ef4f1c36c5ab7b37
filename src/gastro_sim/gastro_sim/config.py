"""The simulator's parameter file: typed, frozen, validated dataclasses (no rclpy).

``config/sim.yaml`` holds everything the truth plant needs beyond the rig description: the
mismatch against the controllers' model, the mechanics the model leaves out (stiffening, stops,
viscoelasticity, friction, coupling), the pneumatics, the sensor's true curve, food content.
A wrong file raises :class:`SimConfigError`: one line naming the file, the key and the problem.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

from gastro_description.yaml_files import MappingReader, read_yaml_file
from gastro_sim.contact import ContactConfig, parse_contact_section

__all__ = [
    'FoodConfig',
    'MechanicsConfig',
    'MismatchConfig',
    'PLANTS',
    'PneumaticsConfig',
    'RigEffectsConfig',
    'SensorConfig',
    'SimConfig',
    'SimConfigError',
    'default_sim_file',
    'load_sim_config',
    'parse_sim_config',
    'plant_overlay_file',
]

#: The plants one parameter (``plant:=``) selects: ``nominal`` is config/sim.yaml as it is;
#: ``rig_like`` lays config/rig_like.yaml (the rig-like effects switched on) over it.
PLANTS = ('nominal', 'rig_like')


class SimConfigError(ValueError):
    """A simulator parameter file that is missing a key, has a wrong value or an unknown key."""

    def __init__(self, source: str, key: str, problem: str) -> None:
        self.source = source
        self.key = key
        self.problem = problem
        super().__init__(f'{source}: sim.{key}: {problem}' if key else f'{source}: {problem}')


@dataclass(frozen=True)
class MismatchConfig:
    """How the truth differs from Table 3 / the rig's nominal area (factors on the nominal)."""

    mass_scale: float
    stiffness_scale: float
    damping_scale: float
    area_scale: float
    spread: float


@dataclass(frozen=True)
class MechanicsConfig:
    """What the controllers' linear model leaves out."""

    stiffening: float
    area_slope: float
    stop_stiffness_n_per_m: float
    stop_damping_ns_per_m: float
    viscoelastic_ratio: float
    viscoelastic_time_constant_s: float
    friction_force_n: float
    friction_presliding_m: float
    velocity_smoothing_m_per_s: float
    coupling_stiffness_n_per_m: float
    coupling_damping_ns_per_m: float
    conduit_stiffness_n_per_m: float


@dataclass(frozen=True)
class PneumaticsConfig:
    """Regulators, tubing and solenoids."""

    regulator_time_constant_s: float
    regulator_dead_time_s: float
    fill_time_constant_s: float
    pressure_regulator_min_pa: float
    vacuum_regulator_min_pa: float
    pressure_supply_pa: float
    vacuum_supply_pa: float
    command_resolution_pa: float
    switching_deadband_pa: float


@dataclass(frozen=True)
class SensorConfig:
    """The VCNL4040's true counts curve, noise and timing."""

    sample_period_s: float
    offset_m: float
    gain: float
    exponent: float
    ambient_counts: float
    noise_counts: float
    noise_fraction: float
    counts_max: int
    filter_cutoff_hz: float
    filter_order: int


@dataclass(frozen=True)
class FoodConfig:
    """A balloon of honey-like fluid in the lumen."""

    volume_m3: float
    stiffness_n_per_m: float
    damping_ns_per_m: float
    contact_smoothing_m: float


@dataclass(frozen=True)
class RigEffectsConfig:
    """What a real rig has that the nominal plant lacks (gastro_sim.rig_effects; every one
    off at 0). Plausible ranges and their sources: src/gastro_sim/README.md, "Rig-like
    effects"."""

    itv_hysteresis_pa: float = 0.0
    itv_linearity_pa: float = 0.0
    pwm_filter_time_constant_s: float = 0.0
    pwm_ripple_scale: float = 0.0
    orifice_conductance_m3_per_s_pa: float = 0.0
    orifice_critical_ratio: float = 0.3
    chamber_volume_m3: float = 5.0e-6
    switch_transient_fraction: float = 0.0
    sensor_drift_m_per_s: float = 0.0
    mullins_softening: float = 0.0
    mullins_travel_m: float = 0.1
    loop_delay_s: float = 0.0
    closure_radius_m: float = 0.0
    closure_stiffness_n_per_m: float = 0.0
    rest_offset_sd_m: float = 0.0
    rest_fluctuation_force_n: float = 0.0
    rest_fluctuation_time_s: float = 0.2

    @property
    def active(self) -> bool:
        """Whether any effect is on (off: the nominal plant, number for number)."""
        return any(getattr(self, name) != 0.0 for name in _EFFECT_SWITCHES)


# The fields that switch an effect on (the others only shape an effect that is on).
_EFFECT_SWITCHES = ('itv_hysteresis_pa', 'itv_linearity_pa', 'pwm_filter_time_constant_s',
                    'pwm_ripple_scale', 'orifice_conductance_m3_per_s_pa',
                    'switch_transient_fraction', 'sensor_drift_m_per_s', 'mullins_softening',
                    'loop_delay_s', 'closure_stiffness_n_per_m', 'rest_offset_sd_m',
                    'rest_fluctuation_force_n')


@dataclass(frozen=True)
class SimConfig:
    """The whole simulator configuration."""

    seed: int
    step_s: float
    substeps: int
    mismatch: MismatchConfig
    mechanics: MechanicsConfig
    pneumatics: PneumaticsConfig
    sensor: SensorConfig
    food: FoodConfig
    source: str = '<memory>'
    effects: RigEffectsConfig = RigEffectsConfig()
    plant: str = 'nominal'
    contact: ContactConfig = ContactConfig()

    def check_against(self, lumen_volume_m3: float) -> SimConfig:
        """Return self, or raise if the food does not fit in the rig's lumen."""
        if self.food.volume_m3 >= 0.5 * lumen_volume_m3:
            raise SimConfigError(self.source, 'food.volume_m3',
                                 f'{self.food.volume_m3 * 1e6:g} ml does not fit: the balloon '
                                 f'must stay below half the {lumen_volume_m3 * 1e6:g} ml lumen')
        return self

    def with_food(self, volume_m3: float) -> SimConfig:
        """The same configuration with another food volume (validated)."""
        if not (math.isfinite(volume_m3) and volume_m3 >= 0.0):
            raise SimConfigError(self.source, 'food.volume_m3',
                                 f'must be finite and >= 0, got {volume_m3!r}')
        return replace(self, food=replace(self.food, volume_m3=float(volume_m3)))

    def with_step(self, step_s: float) -> SimConfig:
        """The same configuration with another step (validated like the file's)."""
        if not (math.isfinite(step_s) and 1e-4 <= step_s <= 0.1):
            raise SimConfigError(self.source, 'step_s', f'must be in 0.0001..0.1 s, got {step_s!r}')
        if self.sensor.filter_cutoff_hz >= 0.5 / step_s:
            raise SimConfigError(self.source, 'sensor.filter_cutoff_hz',
                                 f'must be below half the step rate ({0.5 / step_s:g} Hz)')
        return replace(self, step_s=float(step_s))

    def with_contact(self, sample: str) -> SimConfig:
        """The same configuration with another of its contact samples in the lumen ('none':
        empty)."""
        names = ('none', *self.contact.samples)
        if sample not in names:
            raise SimConfigError(self.source, 'contact.sample',
                                 f'must be one of {", ".join(names)}, got {sample!r}')
        return replace(self, contact=replace(self.contact, sample=sample))

    def with_seed(self, seed: int) -> SimConfig:
        """The same configuration with another seed."""
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise SimConfigError(self.source, 'seed', f'must be an integer >= 0, got {seed!r}')
        return replace(self, seed=seed)


def default_sim_file() -> Path:
    """The sim.yaml installed with this package (or beside the source tree)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        candidate = Path(get_package_share_directory('gastro_sim')) / 'config' / 'sim.yaml'
        if candidate.is_file():
            return candidate
    except (ImportError, LookupError, ValueError):
        pass
    return Path(__file__).resolve().parent.parent / 'config' / 'sim.yaml'


def plant_overlay_file(plant: str) -> Path | None:
    """The file laid over sim.yaml for ``plant`` (None for ``nominal``)."""
    if plant not in PLANTS:
        raise SimConfigError('plant', '', f'unknown plant {plant!r} (known: {", ".join(PLANTS)})')
    if plant == 'nominal':
        return None
    return default_sim_file().with_name(f'{plant}.yaml')


def load_sim_config(path: str | os.PathLike[str] | None = None, *,
                    plant: str = 'nominal') -> SimConfig:
    """Load and validate the simulator parameter file at ``path`` (default: the installed one).

    ``plant``: ``nominal`` (the file as it is) or ``rig_like`` (config/rig_like.yaml's values
    laid over it, key by key; the overlay may only set keys the file has).
    """
    file_path = Path(path) if path else default_sim_file()
    source = str(file_path)
    document = read_yaml_file(file_path, error=SimConfigError)
    overlay_path = plant_overlay_file(plant)
    if overlay_path is not None:
        overlay = read_yaml_file(overlay_path, error=SimConfigError)
        base = _find_sim_mapping(document, source)
        merged = _overlay(base, _find_sim_mapping(overlay, str(overlay_path)),
                          str(overlay_path), '')
        source = f'{source} + {overlay_path}'
        document = {'sim': merged}
    return replace(parse_sim_config(document, source=source), plant=plant)


def _overlay(base: Mapping[str, Any], over: Mapping[str, Any], source: str,
             prefix: str) -> dict[str, Any]:
    merged = dict(base)
    for key, value in over.items():
        if key not in base:
            raise SimConfigError(source, prefix + str(key),
                                 'the overlay sets a key the base file does not have')
        if isinstance(value, Mapping):
            if not isinstance(base[key], Mapping):
                raise SimConfigError(source, prefix + str(key), 'must be a value, not a section')
            merged[key] = _overlay(base[key], value, source, f'{prefix}{key}.')
        else:
            merged[key] = value
    return merged


# Per field: (low, high, low_inclusive). None = unbounded on that side.
_BOUNDS: dict[str, tuple[float | None, float | None, bool]] = {
    'mass_scale': (0.0, None, False), 'stiffness_scale': (0.0, None, False),
    'damping_scale': (0.0, None, False), 'area_scale': (0.0, None, False),
    'spread': (0.0, 0.3, True),
    'stiffening': (0.0, None, True), 'area_slope': (0.0, 0.9, True),
    'stop_stiffness_n_per_m': (0.0, None, False), 'stop_damping_ns_per_m': (0.0, None, True),
    'viscoelastic_ratio': (0.0, None, True), 'viscoelastic_time_constant_s': (0.0, None, False),
    'friction_force_n': (0.0, None, True), 'friction_presliding_m': (0.0, None, False),
    'velocity_smoothing_m_per_s': (0.0, None, False),
    'coupling_stiffness_n_per_m': (0.0, None, True),
    'coupling_damping_ns_per_m': (0.0, None, True),
    'conduit_stiffness_n_per_m': (0.0, None, True),
    'regulator_time_constant_s': (0.0, None, False), 'regulator_dead_time_s': (0.0, None, True),
    'fill_time_constant_s': (0.0, None, False),
    'pressure_regulator_min_pa': (0.0, None, True), 'vacuum_regulator_min_pa': (None, 0.0, True),
    'pressure_supply_pa': (0.0, None, False), 'vacuum_supply_pa': (None, 0.0, False),
    'command_resolution_pa': (0.0, None, True), 'switching_deadband_pa': (0.0, None, True),
    'sample_period_s': (0.0, None, False), 'gain': (0.0, None, False),
    'exponent': (0.5, 4.0, True), 'ambient_counts': (0.0, None, True),
    'noise_counts': (0.0, None, True), 'noise_fraction': (0.0, 0.5, True),
    'filter_cutoff_hz': (0.0, None, True),
    'volume_m3': (0.0, None, True), 'stiffness_n_per_m': (0.0, None, True),
    'damping_ns_per_m': (0.0, None, True), 'contact_smoothing_m': (0.0, None, False),
    'step_s': (0.0, 1.0, False),
    # effects (each bounded by what is physical; the plausible ranges are in the README)
    'itv_hysteresis_pa': (0.0, 2.0e4, True), 'itv_linearity_pa': (0.0, 2.0e4, True),
    'pwm_filter_time_constant_s': (0.0, 1.0, True), 'pwm_ripple_scale': (0.0, 10.0, True),
    'orifice_conductance_m3_per_s_pa': (0.0, 1.0e-6, True),
    'orifice_critical_ratio': (0.0, 0.9, False), 'chamber_volume_m3': (0.0, 1.0e-3, False),
    'switch_transient_fraction': (0.0, 0.9, True), 'sensor_drift_m_per_s': (-1e-3, 1e-3, True),
    'mullins_softening': (0.0, 0.9, True), 'mullins_travel_m': (0.0, None, False),
    'loop_delay_s': (0.0, 0.5, True), 'closure_radius_m': (0.0, None, True),
    'closure_stiffness_n_per_m': (0.0, None, True), 'rest_offset_sd_m': (0.0, 5e-3, True),
    'rest_fluctuation_force_n': (0.0, 10.0, True), 'rest_fluctuation_time_s': (0.0, None, False),
}


_INT_HIGH = {'counts_max': 65535, 'filter_order': 8}


def parse_sim_config(document: Any, *, source: str = '<memory>') -> SimConfig:
    """Validate a parsed parameter-file document (or a bare ``sim`` mapping)."""
    sim_map = _find_sim_mapping(document, source)
    reader = _Reader(sim_map, source, '')
    seed = reader.int('seed', low=0)
    substeps = reader.int('substeps', low=1, high=1000)
    step_s = reader.float('step_s')
    sections = {}
    for name, cls in (('mismatch', MismatchConfig), ('mechanics', MechanicsConfig),
                      ('pneumatics', PneumaticsConfig), ('sensor', SensorConfig),
                      ('food', FoodConfig)):
        section = reader.section(name)
        values = {}
        for item in fields(cls):
            if item.type in ('int', int):
                values[item.name] = section.int(item.name, low=1, high=_INT_HIGH[item.name])
            else:
                values[item.name] = section.float(item.name)
        section.done()
        sections[name] = cls(**values)
    if reader.has('effects'):
        # optional: a file without it is the nominal plant (every effect off)
        section = reader.section('effects')
        values = {item.name: section.float(item.name) for item in fields(RigEffectsConfig)
                  if section.has(item.name)}
        section.done(known=[item.name for item in fields(RigEffectsConfig)])
        sections['effects'] = RigEffectsConfig(**values)
    if reader.has('contact'):
        # optional: a file without it has an empty lumen (no sample to squeeze)
        sections['contact'] = parse_contact_section(reader.section('contact'))
    reader.done()
    pneumatics: PneumaticsConfig = sections['pneumatics']
    if pneumatics.vacuum_regulator_min_pa <= pneumatics.vacuum_supply_pa:
        raise SimConfigError(source, 'pneumatics.vacuum_regulator_min_pa',
                             'must lie between vacuum_supply_pa and 0')
    sensor: SensorConfig = sections['sensor']
    if sensor.offset_m >= 0.0:
        raise SimConfigError(source, 'sensor.offset_m',
                             'must be < 0 (the sensor face sits behind the bellows zero)')
    if sensor.filter_cutoff_hz >= 0.5 / step_s:
        raise SimConfigError(source, 'sensor.filter_cutoff_hz',
                             f'must be below half the step rate ({0.5 / step_s:g} Hz)')
    return SimConfig(seed=seed, step_s=step_s, substeps=substeps, source=source, **sections)


def _find_sim_mapping(document: Any, source: str) -> Mapping[str, Any]:
    if not isinstance(document, Mapping):
        raise SimConfigError(source, '', 'file must hold a mapping (ROS 2 parameter file)')
    if isinstance(document.get('sim'), Mapping):
        return document['sim']
    for value in document.values():
        if isinstance(value, Mapping):
            params = value.get('ros__parameters')
            if isinstance(params, Mapping) and isinstance(params.get('sim'), Mapping):
                return params['sim']
    raise SimConfigError(
        source, '', "no 'sim' mapping found (expected '/**: ros__parameters: sim: ...')")


class _Reader(MappingReader):
    """The simulator file's reader: :class:`MappingReader` raising :class:`SimConfigError`,
    with each float field's bounds from ``_BOUNDS``."""

    def __init__(self, mapping: Any, source: str, prefix: str) -> None:
        super().__init__(mapping, source, prefix, error=SimConfigError)

    def float(self, name: str) -> float:  # type: ignore[override]
        low, high, inclusive = _BOUNDS.get(name, (None, None, True))
        return super().float(name, low=low, high=high, low_inclusive=inclusive)
