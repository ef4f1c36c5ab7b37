"""The rig description: typed, frozen, validated dataclasses loaded from one YAML file.

Pure module (no rclpy). Every quantity is SI. The file is in ROS 2 parameter-file form
(``/**: ros__parameters: rig: ...``); see ``config/rig.yaml`` for the schema with comments.

A wrong or incomplete file raises :class:`RigDescriptionError`, whose message is one line naming
the file, the key and what is wrong; nodes print that line and exit non-zero.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from gastro_description.bellows import BellowsStatics
from gastro_description.calibration import Calibration, CalibrationError
from gastro_description.plausible import has_likely_slip, plausibility_problem
from gastro_description.registers import ads1115
from gastro_description.yaml_files import MappingReader, read_yaml_file

__all__ = [
    'AdmittanceSettings',
    'Bellows',
    'Channel',
    'ForceSensor',
    'Course',
    'Hardware',
    'HealthLimits',
    'DISTURBANCE_KEYS',
    'IDENTIFIED_KEYS',
    'IdentifiedModel',
    'MEASURED_KEYS',
    'Limits',
    'MAX_SWITCHING_SHARE',
    'MIN_STIFFNESS_MARGIN',
    'Mcp4728Config',
    'MotionCheckLimits',
    'Pneumatics',
    'Rig',
    'RigDescriptionError',
    'RispaConstants',
    'RispaInfo',
    'Segment',
    'Vcnl4040Config',
    'default_rig_file',
    'load_rig',
    'parse_rig',
]

VCNL4040_INTEGRATION_TIMES = ('1T', '1.5T', '2T', '2.5T', '3T', '3.5T', '4T', '8T')
VCNL4040_DUTIES = (40, 80, 160, 320)
VCNL4040_MULTI_PULSES = (1, 2, 4, 8)
# LED_I (datasheet 84274, PS_MS bits 2:0): not a uniform ladder above 100 mA.
VCNL4040_LED_CURRENTS_A = (0.05, 0.075, 0.1, 0.12, 0.14, 0.16, 0.18, 0.2)
SOLENOID_LINES = ('pressure', 'vacuum')
#: chip family driving the regulators' 0-10 V inputs (through an op-amp)
REGULATOR_OUTPUTS = ('pca9685', 'mcp4728')
MCP4728_VREFS = ('internal', 'vdd')
#: the least softening/spread a pressure limit must allow for (issue: cast silicone varies and
#: softens over cycles)
MIN_STIFFNESS_MARGIN = 0.2


class RigDescriptionError(ValueError):
    """A rig description that is missing a key, has a wrong type or is inconsistent."""

    def __init__(self, source: str, key: str, problem: str) -> None:
        self.source = source
        self.key = key
        self.problem = problem
        super().__init__(f'{source}: rig.{key}: {problem}')


@dataclass(frozen=True)
class Course:
    """Bellows course: displacement in m at full vacuum, at rest and at most pressure."""

    min_m: float
    neutral_m: float
    max_m: float


@dataclass(frozen=True)
class RispaConstants:
    """Table 3 per RiSPA, SI."""

    mass_kg: float
    k_t_n_per_m: float
    k_theta_nm_per_rad: float
    c_t_ns_per_m: float
    c_theta_nms_per_rad: float


@dataclass(frozen=True)
class Segment:
    """One antrum segment (Table 1)."""

    name: str
    label: str
    rispas: tuple[int, ...]
    bellows_per_rispa: tuple[int, ...]
    rispa_positions_m: tuple[float, ...]
    central_curve_m: float
    average_diameter_m: float

    @property
    def radius_m(self) -> float:
        """R of Eq. 3: half the segment's average diameter."""
        return 0.5 * self.average_diameter_m


@dataclass(frozen=True)
class RispaInfo:
    """One RiSPA with what its segment says about it."""

    index: int
    segment: str
    bellows: int
    position_m: float
    radius_m: float


#: what ``gastro_control identify`` writes per channel (``channels.<ch>.identified``), SI:
#: k_t and c_t per RiSPA against the channel's effective_area_m2 (the force scale is not
#: observable from pressure and displacement alone, so the rig's area fixes it), stiffening as
#: the plant's (spring rate rises by this fraction toward max_m), vacuum_gain the vacuum line's
#: gain relative to the pressure line's, the pneumatic path as a dead time followed by a
#: second-order lag 1 / (lag_product_s2 s^2 + lag_s s + 1), offset_m the measured rest position
#: minus neutral_m, and a viscoelastic (Maxwell) branch of stiffness viscoelastic_ratio x k_t
#: relaxing with viscoelastic_time_constant_s (0 ratio: none).
IDENTIFIED_KEYS = ('k_t_n_per_m', 'c_t_ns_per_m', 'stiffening', 'vacuum_gain', 'dead_time_s',
                   'lag_s', 'lag_product_s2', 'offset_m', 'viscoelastic_ratio',
                   'viscoelastic_time_constant_s')
#: What a channel's recorded run measured of its sensor and its loop's timing, beside the fitted
#: model (each optional in the file: absent = not measured, NaN here; nothing downstream may then
#: take a simulator's figure for it). noise_sd_m: sd of the published displacement's noise (a
#: robust estimate: 1.4826 x the median absolute deviation of a high-pass residual);
#: quantization_m: the step of the published displacement (0: none seen); tick_jitter_s: sd of
#: the delay from a measurement's stamp to the command answering it, i.e. the loop's timing jitter.
MEASURED_KEYS = ('noise_sd_m', 'quantization_m', 'tick_jitter_s')
#: The force the fit's residual needs beside the sensor's noise (optional, like MEASURED_KEYS;
#: gastro_control.disturbance): an Ornstein-Uhlenbeck force on the bellows, against the
#: channel's effective area like k_t, of sd disturbance_force_sd_n and correlation time
#: disturbance_time_s (a rig's rest fluctuation, its regulators' hysteresis, whatever the
#: identified model leaves out). Absent: tune's prediction omits disturbances and says so.
DISTURBANCE_KEYS = ('disturbance_force_sd_n', 'disturbance_time_s')


@dataclass(frozen=True)
class IdentifiedModel:
    """One channel's identified model with 95 % confidence half-widths (same keys)."""

    k_t_n_per_m: float
    c_t_ns_per_m: float
    stiffening: float
    vacuum_gain: float
    dead_time_s: float
    lag_s: float
    lag_product_s2: float
    offset_m: float
    viscoelastic_ratio: float
    viscoelastic_time_constant_s: float
    ci95: tuple[tuple[str, float], ...] = ()
    heldout_nrmse: float = math.nan
    quality: str = 'good'
    #: MEASURED_KEYS: NaN when the file does not give them (not measured)
    noise_sd_m: float = math.nan
    quantization_m: float = math.nan
    tick_jitter_s: float = math.nan
    #: DISTURBANCE_KEYS: NaN when the file does not give them
    disturbance_force_sd_n: float = math.nan
    disturbance_time_s: float = math.nan

    def half_width(self, key: str) -> float:
        """The 95 % half-width of ``key`` (0 when the file gives none)."""
        return dict(self.ci95).get(key, 0.0)

    def measured(self, key: str) -> bool:
        """Whether the file gives ``key`` (of MEASURED_KEYS, DISTURBANCE_KEYS) as measured."""
        return math.isfinite(getattr(self, key))


@dataclass(frozen=True)
class Channel:
    """One control channel: one sensor, one pressure and one vacuum regulator, one solenoid."""

    name: str
    segment: str
    rispas: tuple[int, ...]
    sensed_rispa: int
    mux_port: int
    pressure_regulator_pin: int
    vacuum_regulator_pin: int
    solenoid_pin: int
    effective_area_m2: float
    calibration: Calibration
    position_m: float
    identified: IdentifiedModel | None = None
    force_sensor: ForceSensor | None = None


@dataclass(frozen=True)
class ForceSensor:
    """A channel's measured contact force: a bridge or stretchable sensor on an ADS1115 input
    (on the main bus, not behind the mux): force = (volts - zero_v) x newtons_per_volt."""

    adc_address: int
    positive: str
    negative: str
    full_scale_v: float
    rate_sps: int
    newtons_per_volt: float
    zero_v: float


@dataclass(frozen=True)
class Vcnl4040Config:
    """Proximity sensor configuration (PS_CONF1..3, PS_MS)."""

    integration_time: str
    duty: int
    high_resolution: bool
    led_current_a: float
    multi_pulse: int
    persistence: int
    #: the emitter's full cone (rad), published in sensor_msgs/Range
    field_of_view_rad: float


@dataclass(frozen=True)
class Mcp4728Config:
    """The DAC option for the regulator outputs: regulator pin n -> addresses[n // 4], n % 4."""

    addresses: tuple[int, ...]
    vref: str
    gain: int


@dataclass(frozen=True)
class Hardware:
    """I2C bus and chip addresses."""

    i2c_bus: int
    mux_address: int
    sensor_address: int
    vcnl4040: Vcnl4040Config
    pwm_address: int
    pwm_frequency_hz: float
    gpio_address: int
    regulator_output: str = 'pca9685'
    mcp4728: Mcp4728Config = Mcp4728Config((0x61, 0x62, 0x63, 0x64), 'internal', 2)


#: the largest share of the time a channel may spend switching lines (both regulators zero,
#: no force) when it switches as often as the minimum dwell allows: with a 20 ms valve the
#: dwell is 1 s, i.e. at most one toggle per second (issue 25: a wave at 0.05 Hz needs a few a
#: minute; a noisy sensor made 57 a second). It also bounds the valve's wear: at most 3.6k
#: cycles an hour, against 57 a second (200k an hour) without it.
MAX_SWITCHING_SHARE = 0.02


@dataclass(frozen=True)
class Pneumatics:
    """Regulator signal scaling and solenoid behaviour."""

    output_full_scale_v: float
    pressure_full_scale_pa: float
    vacuum_full_scale_pa: float
    solenoid_switch_time_s: float
    solenoid_energized_line: str
    #: the regulators' lower ends (ITV0030 0.001 MPa, ITV0090 -1.3 kPa): a smaller demand is
    #: not produced (the regulator vents), so it never justifies switching a line
    pressure_regulator_min_pa: float = 1000.0
    vacuum_regulator_min_pa: float = -1300.0

    @property
    def solenoid_min_dwell_s(self) -> float:
        """How long a line is held before the solenoid may leave it again: the switching time
        over :data:`MAX_SWITCHING_SHARE` (each switch costs one switching time without force)."""
        return self.solenoid_switch_time_s / MAX_SWITCHING_SHARE


@dataclass(frozen=True)
class Bellows:
    """The bellows' statics beyond Table 3's linear spring (see gastro_description.bellows)."""

    stiffening: float
    area_slope: float


@dataclass(frozen=True)
class MotionCheckLimits:
    """The actuation's motion check (gastro_actuation.motion_check), in the rig's terms.

    A held pressure must move a bellows at least ``expected_fraction`` of what it moves the
    stiffest plausible one, within what the slowest plausible bellows needs, give or take the
    sensor's noise, the pneumatic delay and ``tolerance_m`` (calibration); a displacement
    repeating the identical value for ``stuck_time_s`` while the commands change that much is a
    stuck sensor. The plausible bellows and pneumatics are the identified ones; without an
    identification, the envelope: stiffness and damping +-``unidentified_spread`` of Table 3,
    ``unidentified_delay_s`` of dead time and lag. The noise bounds are set for at most
    ``false_vents_per_day`` per channel at ``readings_per_s``.
    """

    expected_fraction: float
    tolerance_m: float
    stuck_time_s: float
    false_vents_per_day: float = 0.01
    readings_per_s: float = 200.0
    unidentified_spread: float = 0.3
    unidentified_delay_s: float = 0.21


@dataclass(frozen=True)
class Limits:
    """Safety limits."""

    pressure_max_pa: float
    vacuum_min_pa: float
    displacement_interlock_m: float
    command_timeout_s: float
    measurement_max_age_s: float
    stiffness_margin: float
    motion_check: MotionCheckLimits
    #: the largest pressure_max_pa the loader accepts (derived, see Rig.safe_pressure_max_pa)
    safe_pressure_max_pa: float = math.inf
    #: a displacement this far outside the course (or its Range's min/max) is refused
    reading_margin_m: float = 0.001


@dataclass(frozen=True)
class HealthLimits:
    """What the controllers' model and a healthy sensor may explain (health monitor bounds)."""

    #: noise sd the health checks assume at least while the rig file has no measured figure
    unmeasured_noise_m: float
    raw_noise_m: float
    model_force_uncertainty: float
    area_uncertainty: float
    unmodelled_force_n: float
    pressure_time_constant_s: float
    lag_uncertainty_s: float
    window_s: float
    threshold_sigma: float
    no_response_fraction: float
    stuck_sweeps: int


@dataclass(frozen=True)
class AdmittanceSettings:
    """The admittance laws' virtual dynamics and force threshold (``gastro_control.admittance``).

    A design choice of the lab (how hard a ring may press on a sample, how it yields), not a
    measured constant: the rig file is where a lab sets it once for every node and tool."""

    #: the contact force a ring should stay under (N); the analysis' "time above" counts it
    force_threshold_n: float
    #: the yield starts at this share of the threshold, before the force reaches it
    engage_fraction: float
    #: the virtual spring that pulls the yield back (N/m)
    stiffness_n_per_m: float
    #: the virtual damper (N.s/m), moving with the reference while engaged: the force loop's
    #: speed
    damping_ns_per_m: float
    #: the virtual mass (kg)
    mass_kg: float
    #: the most the reference yields (m)
    max_yield_m: float

    @property
    def engage_force_n(self) -> float:
        return self.force_threshold_n * self.engage_fraction


@dataclass(frozen=True)
class Rig:
    """The whole rig."""

    name: str
    lumen_volume_m3: float
    rispa_spacing_m: float
    course: Course
    rispa: RispaConstants
    segments: tuple[Segment, ...]
    channels: tuple[Channel, ...]
    hardware: Hardware
    pneumatics: Pneumatics
    limits: Limits
    bellows: Bellows
    health: HealthLimits
    #: the admittance laws' settings (required in a rig file; None only for a rig built in
    #: code, on which the admittance laws refuse to be built, naming the section)
    admittance: AdmittanceSettings | None = None
    source: str = field(default='<memory>', compare=False)

    def bellows_statics(self) -> BellowsStatics:
        """The static force balance of this rig's bellows (Table 3 spring, course, stiffening)."""
        return BellowsStatics(
            stiffness_n_per_m=self.rispa.k_t_n_per_m, stiffening=self.bellows.stiffening,
            area_slope=self.bellows.area_slope, min_m=self.course.min_m,
            neutral_m=self.course.neutral_m, max_m=self.course.max_m)

    @property
    def effective_areas_m2(self) -> tuple[float, ...]:
        """Each channel's bellows effective area, in channel order."""
        return tuple(channel.effective_area_m2 for channel in self.channels)

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Channel names in propagation order (PA -> TA)."""
        return tuple(channel.name for channel in self.channels)

    def channel(self, name: str) -> Channel:
        """The channel called ``name``."""
        for channel in self.channels:
            if channel.name == name:
                return channel
        raise KeyError(f'no channel {name!r} in {self.source}')

    def segment(self, name: str) -> Segment:
        """The segment called ``name``."""
        for segment in self.segments:
            if segment.name == name:
                return segment
        raise KeyError(f'no segment {name!r} in {self.source}')

    @cached_property
    def rispas(self) -> tuple[RispaInfo, ...]:
        """Every RiSPA in index order (built once per rig: a wide ensemble rig asks for it
        per channel)."""
        infos = []
        for segment in self.segments:
            for index, bellows, position in zip(
                    segment.rispas, segment.bellows_per_rispa, segment.rispa_positions_m):
                infos.append(RispaInfo(index, segment.name, bellows, position, segment.radius_m))
        return tuple(sorted(infos, key=lambda info: info.index))

    def rispa_info(self, index: int) -> RispaInfo:
        """RiSPA number ``index`` (1-based, as in the paper)."""
        for info in self.rispas:
            if info.index == index:
                return info
        raise KeyError(f'no RiSPA {index} in {self.source}')


def default_rig_file() -> Path:
    """The rig.yaml installed with this package: through the ament index, else under
    ``<prefix>/share`` (a pip install), else beside the source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory
        share = Path(get_package_share_directory('gastro_description'))
        candidate = share / 'config' / 'rig.yaml'
        if candidate.is_file():
            return candidate
    except (ImportError, LookupError, ValueError):
        pass
    # pip-installed without ROS (the analysis on a laptop): setup.py's data_files put it here
    installed = Path(sys.prefix) / 'share' / 'gastro_description' / 'config' / 'rig.yaml'
    if installed.is_file():
        return installed
    return Path(__file__).resolve().parent.parent / 'config' / 'rig.yaml'


def load_rig(path: str | os.PathLike[str] | None = None) -> Rig:
    """Load and validate the rig description at ``path`` (default: the installed rig.yaml)."""
    file_path = Path(path) if path else default_rig_file()
    source = str(file_path)
    document = read_yaml_file(file_path, error=RigDescriptionError)
    return parse_rig(document, source=source)


def parse_rig(document: Any, *, source: str = '<memory>') -> Rig:
    """Validate a parsed parameter-file document (or a bare ``rig`` mapping) into a :class:`Rig`."""
    rig_map = _find_rig_mapping(document, source)
    reader = _Reader(rig_map, source, '')
    course_reader = reader.section('course')
    course = Course(
        min_m=course_reader.float('min_m'),
        neutral_m=course_reader.float('neutral_m'),
        max_m=course_reader.float('max_m', positive=True),
    )
    course_reader.done()
    if not course.min_m < course.neutral_m < course.max_m:
        raise RigDescriptionError(source, 'course', 'needs min_m < neutral_m < max_m')

    rispa_reader = reader.section('rispa')
    rispa = RispaConstants(**{
        key: rispa_reader.float(key, positive=True)
        for key in ('mass_kg', 'k_t_n_per_m', 'k_theta_nm_per_rad', 'c_t_ns_per_m',
                    'c_theta_nms_per_rad')})
    rispa_reader.done()

    segments = _read_segments(reader.section('segments'), source)
    channels = _read_channels(reader.section('channels'), segments, source)
    hardware = _read_hardware(reader.section('hardware'), source)
    if hardware.regulator_output == 'mcp4728':
        highest = max(pin for c in channels
                      for pin in (c.pressure_regulator_pin, c.vacuum_regulator_pin))
        if highest // 4 >= len(hardware.mcp4728.addresses):
            raise RigDescriptionError(
                source, 'hardware.mcp4728.addresses',
                f'regulator pin {highest} needs {highest // 4 + 1} MCP4728s (4 channels each), '
                f'{len(hardware.mcp4728.addresses)} listed')
    pneumatics = _read_pneumatics(reader.section('pneumatics'), source)
    bellows = _read_bellows(reader.section('bellows'))
    limits = _read_limits(reader.section('limits'), course, pneumatics, source)
    health = _read_health(reader.section('health'))
    admittance = _read_admittance(reader.section('admittance'))
    rig = Rig(
        name=reader.str('name'),
        lumen_volume_m3=reader.float('lumen_volume_m3', positive=True),
        rispa_spacing_m=reader.float('rispa_spacing_m', positive=True),
        course=course,
        rispa=rispa,
        segments=segments,
        channels=channels,
        hardware=hardware,
        pneumatics=pneumatics,
        limits=limits,
        bellows=bellows,
        health=health,
        admittance=admittance,
        source=source,
    )
    reader.done()
    reader.refuse_implausible()
    return _check_pressure_limit(rig)


def _find_rig_mapping(document: Any, source: str) -> Mapping[str, Any]:
    if not isinstance(document, Mapping):
        raise RigDescriptionError(source, '', 'file must hold a mapping (ROS 2 parameter file)')
    if 'rig' in document and isinstance(document['rig'], Mapping):
        return document['rig']
    for value in document.values():
        if isinstance(value, Mapping):
            params = value.get('ros__parameters')
            if isinstance(params, Mapping) and isinstance(params.get('rig'), Mapping):
                return params['rig']
    raise RigDescriptionError(
        source, '', "no 'rig' mapping found (expected '/**: ros__parameters: rig: ...')")


class _Reader(MappingReader):
    """The rig file's reader: :class:`MappingReader` raising :class:`RigDescriptionError`;
    every number is also checked against its plausible range (:mod:`gastro_description.plausible`).

    A number that a likely unit slip explains is refused at once ("95.0 Pa: did you mean kPa
    (95000 Pa)?"); one outside its range without such an explanation is refused after the
    loader's own checks (:meth:`refuse_implausible`), whose messages are more specific.
    """

    def __init__(self, mapping: Any, source: str, prefix: str) -> None:
        super().__init__(mapping, source, prefix, error=RigDescriptionError)
        self._implausible: list[Exception] = []

    def section(self, name: str) -> _Reader:
        reader = super().section(name)
        reader._implausible = self._implausible
        return reader

    def float(self, name: str, **checks: Any) -> float:
        value = super().float(name, **checks)
        self._check_plausible(name, self.key(name), value)
        return value

    def list(self, name: str, kind: type, **checks: Any) -> tuple[Any, ...]:
        items = super().list(name, kind, **checks)
        if kind is float:
            for position, item in enumerate(items):
                self._check_plausible(f'{name}[{position}]', self.key(name), item)
        return items

    def refuse_implausible(self) -> None:
        """Raise the first implausible number no unit slip explained (read by any section)."""
        if self._implausible:
            raise self._implausible[0]

    def _check_plausible(self, name: str, key: str, value: float) -> None:
        problem = plausibility_problem(key, value)
        if not problem:
            return
        if has_likely_slip(key, value):
            raise self.error(name, problem)
        self._implausible.append(self.error(name, problem))


def _read_segments(reader: _Reader, source: str) -> tuple[Segment, ...]:
    names = reader.names('names')
    segments = []
    for name in names:
        seg = reader.section(name)
        rispas = seg.list('rispas', int)
        bellows = seg.list('bellows_per_rispa', int)
        positions = seg.list('rispa_positions_m', float)
        for key, values in (('bellows_per_rispa', bellows), ('rispa_positions_m', positions)):
            if len(values) != len(rispas):
                raise seg.error(key, f'has {len(values)} entries for {len(rispas)} RiSPAs')
        if any(count < 3 for count in bellows):
            raise seg.error('bellows_per_rispa', 'a RiSPA needs at least 3 bellows')
        if any(b <= a for a, b in zip(positions, positions[1:])):
            raise seg.error('rispa_positions_m', 'must increase along the antrum')
        segment = Segment(
            name=name,
            label=seg.str('label'),
            rispas=rispas,
            bellows_per_rispa=bellows,
            rispa_positions_m=positions,
            central_curve_m=seg.float('central_curve_m', positive=True),
            average_diameter_m=seg.float('average_diameter_m', positive=True),
        )
        seg.done()
        segments.append(segment)
    reader.done()
    indices = [index for segment in segments for index in segment.rispas]
    if sorted(indices) != list(range(1, len(indices) + 1)):
        raise RigDescriptionError(
            source, 'segments', f'RiSPA numbers must be 1..{len(indices)} once each, '
            f'got {sorted(indices)}')
    all_positions = [p for segment in segments for p in segment.rispa_positions_m]
    if any(b <= a for a, b in zip(all_positions, all_positions[1:])):
        raise RigDescriptionError(
            source, 'segments', 'RiSPA positions must increase from segment to segment')
    return tuple(segments)


def _read_channels(
        reader: _Reader, segments: tuple[Segment, ...], source: str) -> tuple[Channel, ...]:
    names = reader.names('names')
    by_name = {segment.name: segment for segment in segments}
    positions = {
        index: position for segment in segments
        for index, position in zip(segment.rispas, segment.rispa_positions_m)}
    channels = []
    owners: dict[int, str] = {}
    used_ports: dict[str, dict[int, str]] = {'mux_port': {}, 'regulator_pin': {},
                                             'solenoid_pin': {}}
    for name in names:
        ch = reader.section(name)
        segment_name = ch.str('segment', choices=tuple(by_name))
        rispas = ch.list('rispas', int)
        segment = by_name[segment_name]
        for index in rispas:
            if index not in segment.rispas:
                raise ch.error('rispas', f'RiSPA {index} is not in segment {segment_name!r}')
            if index in owners:
                raise ch.error('rispas', f'RiSPA {index} is already driven by {owners[index]!r}')
            owners[index] = name
        sensed = ch.int('sensed_rispa')
        if sensed not in rispas:
            raise ch.error('sensed_rispa', f'{sensed} is not one of this channel\'s RiSPAs')
        mux_port = ch.int('mux_port', low=0, high=7)
        pins = {
            'pressure_regulator_pin': ch.int('pressure_regulator_pin', low=0, high=15),
            'vacuum_regulator_pin': ch.int('vacuum_regulator_pin', low=0, high=15),
        }
        solenoid_pin = ch.int('solenoid_pin', low=0, high=15)
        for key, value, pool in [('mux_port', mux_port, 'mux_port'),
                                 ('solenoid_pin', solenoid_pin, 'solenoid_pin')] + [
                                     (key, value, 'regulator_pin') for key, value in pins.items()]:
            if value in used_ports[pool]:
                raise ch.error(key, f'{value} is already used by {used_ports[pool][value]}')
            used_ports[pool][value] = f'{name}.{key}'
        cal = ch.section('calibration')
        try:
            calibration = Calibration(cal.str('model'), cal.list('coefficients', float))
        except CalibrationError as exc:
            raise ch.error('calibration', str(exc)) from None
        cal.done()
        channel = Channel(
            name=name,
            segment=segment_name,
            rispas=rispas,
            sensed_rispa=sensed,
            mux_port=mux_port,
            solenoid_pin=solenoid_pin,
            effective_area_m2=ch.float('effective_area_m2', positive=True),
            calibration=calibration,
            position_m=sum(positions[index] for index in rispas) / len(rispas),
            identified=(_read_identified(ch.section('identified')) if ch.has('identified')
                        else None),
            force_sensor=(_read_force_sensor(ch.section('force_sensor'))
                          if ch.has('force_sensor') else None),
            **pins,
        )
        ch.done()
        channels.append(channel)
    reader.done()
    undriven = sorted(set(positions) - set(owners))
    if undriven:
        raise RigDescriptionError(
            source, 'channels', f'RiSPAs {undriven} are driven by no channel')
    if any(b.position_m <= a.position_m for a, b in zip(channels, channels[1:])):
        raise RigDescriptionError(
            source, 'channels.names', 'channels must be listed in propagation order (PA -> TA)')
    return tuple(channels)


def _read_force_sensor(reader: _Reader) -> ForceSensor:
    inputs = {name for pair in ads1115.MUX_INPUTS.values() for name in pair}
    address = reader.int('adc_address', low=min(ads1115.ADDRESSES), high=max(ads1115.ADDRESSES))
    positive = reader.str('positive', choices=tuple(sorted(inputs - {'gnd'})))
    negative = reader.str('negative', choices=tuple(sorted(inputs)))
    if (positive, negative) not in ads1115.MUX_INPUTS.values():
        pairs = ', '.join(f'{p}-{n}' for p, n in ads1115.MUX_INPUTS.values())
        raise reader.error('negative', f'the ADS1115 has no input pair {positive}-{negative} '
                                       f'(it has {pairs})')
    full_scale = reader.float('full_scale_v')
    if full_scale not in ads1115.FULL_SCALE_V.values():
        ranges = ', '.join(f'{v:g}' for v in sorted(set(ads1115.FULL_SCALE_V.values())))
        raise reader.error('full_scale_v', f'the ADS1115 has no {full_scale:g} V range (it has '
                                           f'{ranges} V)')
    rate = reader.int('rate_sps', low=8, high=860)
    if rate not in ads1115.DATA_RATES_SPS.values():
        rates = ', '.join(str(v) for v in ads1115.DATA_RATES_SPS.values())
        raise reader.error('rate_sps', f'the ADS1115 has no {rate} SPS rate (it has {rates})')
    sensor = ForceSensor(adc_address=address, positive=positive, negative=negative,
                         full_scale_v=full_scale, rate_sps=rate,
                         newtons_per_volt=reader.float('newtons_per_volt'),
                         zero_v=reader.float('zero_v'))
    reader.done()
    return sensor


def _read_identified(reader: _Reader) -> IdentifiedModel:
    values = {key: reader.float(key) for key in IDENTIFIED_KEYS}
    for key in ('k_t_n_per_m', 'c_t_ns_per_m', 'vacuum_gain', 'viscoelastic_time_constant_s'):
        if values[key] <= 0.0:
            raise reader.error(key, f'must be > 0, got {values[key]}')
    for key in ('stiffening', 'dead_time_s', 'lag_s', 'lag_product_s2', 'viscoelastic_ratio'):
        if values[key] < 0.0:
            raise reader.error(key, f'must be >= 0, got {values[key]}')
    measured = {}
    for key in MEASURED_KEYS + DISTURBANCE_KEYS:
        if reader.has(key):
            measured[key] = reader.float(key)
            if measured[key] < 0.0:
                raise reader.error(key, f'must be >= 0, got {measured[key]}')
    if reader.has('disturbance_time_s') != reader.has('disturbance_force_sd_n'):
        raise reader.error('disturbance_time_s', 'disturbance_force_sd_n and '
                           'disturbance_time_s go together (one without the other says nothing)')
    if measured.get('disturbance_time_s', 1.0) <= 0.0:
        raise reader.error('disturbance_time_s', 'must be > 0')
    ci95: list[tuple[str, float]] = []
    if reader.has('ci95'):
        ci = reader.section('ci95')
        for key in IDENTIFIED_KEYS + MEASURED_KEYS + DISTURBANCE_KEYS:
            if ci.has(key):
                width = ci.float(key)
                if width < 0.0:
                    raise ci.error(key, f'a half-width must be >= 0, got {width}')
                ci95.append((key, width))
        ci.done()
    nrmse = reader.float('heldout_nrmse') if reader.has('heldout_nrmse') else math.nan
    quality = reader.str('quality', choices=('good', 'poor')) if reader.has('quality') else 'good'
    reader.done()
    return IdentifiedModel(**values, **measured, ci95=tuple(ci95), heldout_nrmse=nrmse,
                           quality=quality)


def _read_hardware(reader: _Reader, source: str) -> Hardware:
    vcnl = reader.section('vcnl4040')
    led_current_a = vcnl.float('led_current_a', positive=True)
    if not any(abs(led_current_a - allowed) < 1e-9 for allowed in VCNL4040_LED_CURRENTS_A):
        raise vcnl.error('led_current_a', f'must be one of {VCNL4040_LED_CURRENTS_A} A '
                         f'(the VCNL4040 LED_I settings: 0.025 A steps up to 0.1 A, then '
                         f'0.02 A), got {led_current_a}')
    duty = vcnl.int('duty')
    if duty not in VCNL4040_DUTIES:
        raise vcnl.error('duty', f'must be one of {VCNL4040_DUTIES}, got {duty}')
    multi_pulse = vcnl.int('multi_pulse')
    if multi_pulse not in VCNL4040_MULTI_PULSES:
        raise vcnl.error('multi_pulse', f'must be one of {VCNL4040_MULTI_PULSES}, '
                         f'got {multi_pulse}')
    config = Vcnl4040Config(
        integration_time=vcnl.str('integration_time', choices=VCNL4040_INTEGRATION_TIMES),
        duty=duty,
        high_resolution=vcnl.bool('high_resolution'),
        led_current_a=led_current_a,
        multi_pulse=multi_pulse,
        persistence=vcnl.int('persistence', low=1, high=4),
        field_of_view_rad=vcnl.float('field_of_view_rad', positive=True),
    )
    vcnl.done()
    hardware = Hardware(
        i2c_bus=reader.int('i2c_bus', low=0),
        mux_address=reader.int('mux_address', low=0x70, high=0x77),
        sensor_address=reader.int('sensor_address', low=0x03, high=0x77),
        vcnl4040=config,
        pwm_address=reader.int('pwm_address', low=0x03, high=0x7F),
        pwm_frequency_hz=reader.float('pwm_frequency_hz', positive=True),
        gpio_address=reader.int('gpio_address', low=0x03, high=0x7F),
        regulator_output=reader.str('regulator_output', choices=REGULATOR_OUTPUTS),
        mcp4728=_read_mcp4728(reader.section('mcp4728')),
    )
    reader.done()
    others = {'sensor_address': hardware.sensor_address, 'mux_address': hardware.mux_address,
              'pwm_address': hardware.pwm_address, 'gpio_address': hardware.gpio_address}
    for address in hardware.mcp4728.addresses:
        for key, value in others.items():
            if address == value:
                # The VCNL4040s (0x60) appear on the main bus whenever a mux port is open.
                raise reader.error('mcp4728.addresses',
                                   f'0x{address:02X} collides with {key} 0x{value:02X}')
    return hardware


def _read_mcp4728(reader: _Reader) -> Mcp4728Config:
    addresses = reader.list('addresses', int)
    for address in addresses:
        if not 0x60 <= address <= 0x67:
            raise reader.error('addresses', f'MCP4728 addresses are 0x60..0x67 (96..103), '
                               f'got {address}')
    if len(set(addresses)) != len(addresses):
        raise reader.error('addresses', f'duplicate address in {list(addresses)}')
    vref = reader.str('vref', choices=MCP4728_VREFS)
    gain = reader.int('gain', low=1, high=2)
    if vref == 'vdd' and gain != 1:
        raise reader.error('gain', 'the x2 gain exists only with the internal reference')
    reader.done()
    return Mcp4728Config(addresses=addresses, vref=vref, gain=gain)


def _read_pneumatics(reader: _Reader, source: str) -> Pneumatics:
    pneumatics = Pneumatics(
        output_full_scale_v=reader.float('output_full_scale_v', positive=True),
        pressure_full_scale_pa=reader.float('pressure_full_scale_pa', positive=True),
        vacuum_full_scale_pa=reader.float('vacuum_full_scale_pa'),
        solenoid_switch_time_s=reader.float('solenoid_switch_time_s', positive=True),
        solenoid_energized_line=reader.str('solenoid_energized_line', choices=SOLENOID_LINES),
        pressure_regulator_min_pa=reader.float('pressure_regulator_min_pa', low=0.0),
        vacuum_regulator_min_pa=reader.float('vacuum_regulator_min_pa', high=0.0),
    )
    if pneumatics.vacuum_full_scale_pa >= 0.0:
        raise reader.error('vacuum_full_scale_pa', 'must be < 0 (gauge vacuum)')
    reader.done()
    return pneumatics


def _check_pressure_limit(rig: Rig) -> Rig:
    """Refuse a pressure limit that could hold a soft bellows past the interlock on its own.

    A stuck sensor can make a controller ask the limit indefinitely while the interlock, reading
    that same sensor, never fires: then only the limit bounds the course. At the equilibrium of
    a bellows ``stiffness_margin`` softer than Table 3 (gastro_description.bellows: stiffening
    and area slope included) the limit must stay below ``displacement_interlock_m``. The
    pressure's dynamics cannot overshoot that equilibrium (the regulator and the chamber are
    first-order lags, the bellows is overdamped), and neighbours pulling, food and the inner
    conduit only hold a bellows back.
    """
    limits = rig.limits
    statics = rig.bellows_statics()
    softer = 1.0 - limits.stiffness_margin
    interlock_d = limits.displacement_interlock_m - rig.course.neutral_m
    safe = [float(statics.pressure_for_displacement_pa(interlock_d, channel.effective_area_m2,
                                                        stiffness_scale=softer))
            for channel in rig.channels]
    worst = int(np.argmin(safe))
    if limits.pressure_max_pa > safe[worst]:
        channel = rig.channels[worst]
        reached = rig.course.neutral_m + float(statics.displacement_from_neutral_m(
            limits.pressure_max_pa, channel.effective_area_m2, stiffness_scale=softer))
        where = ('the stop' if reached >= rig.course.max_m - 1e-12 else f'{reached * 1e3:.2f} mm')
        raise RigDescriptionError(
            rig.source, 'limits.pressure_max_pa',
            f'{limits.pressure_max_pa:.0f} Pa would hold a {channel.name} bellows '
            f'{limits.stiffness_margin:.0%} softer than k_t '
            f'({statics.stiffness_n_per_m * softer:.0f} N/m, area '
            f'{channel.effective_area_m2 * 1e6:.1f} mm^2, stiffening {statics.stiffening:g}, '
            f'area slope {statics.area_slope:g}) at {where}, past the interlock at '
            f'{limits.displacement_interlock_m * 1e3:.2f} mm; at most {safe[worst]:.0f} Pa '
            'cannot pass it')
    return replace(rig, limits=replace(limits, safe_pressure_max_pa=min(safe)))


def _read_bellows(reader: _Reader) -> Bellows:
    bellows = Bellows(stiffening=reader.float('stiffening'),
                      area_slope=reader.float('area_slope'))
    if bellows.stiffening < 0.0:
        raise reader.error('stiffening', f'must be >= 0, got {bellows.stiffening}')
    if not 0.0 <= bellows.area_slope < 1.0:
        raise reader.error('area_slope', f'must be in [0, 1), got {bellows.area_slope}')
    reader.done()
    return bellows


def _read_motion_check(reader: _Reader) -> MotionCheckLimits:
    check = MotionCheckLimits(
        expected_fraction=reader.float('expected_fraction', positive=True),
        tolerance_m=reader.float('tolerance_m', positive=True),
        stuck_time_s=reader.float('stuck_time_s', positive=True),
        false_vents_per_day=reader.float('false_vents_per_day', positive=True),
        readings_per_s=reader.float('readings_per_s', positive=True),
        unidentified_spread=reader.float('unidentified_spread', positive=True),
        unidentified_delay_s=reader.float('unidentified_delay_s', positive=True),
    )
    if check.expected_fraction > 1.0:
        raise reader.error('expected_fraction', f'must be in (0, 1], got '
                           f'{check.expected_fraction}')
    if check.unidentified_spread >= 1.0:
        raise reader.error('unidentified_spread', f'must be in (0, 1) (a fraction of k_t and '
                           f'c_t), got {check.unidentified_spread}')
    reader.done()
    return check


def _read_limits(
        reader: _Reader, course: Course, pneumatics: Pneumatics, source: str) -> Limits:
    limits = Limits(
        pressure_max_pa=reader.float('pressure_max_pa', positive=True),
        vacuum_min_pa=reader.float('vacuum_min_pa'),
        displacement_interlock_m=reader.float('displacement_interlock_m', positive=True),
        command_timeout_s=reader.float('command_timeout_s', positive=True),
        measurement_max_age_s=reader.float('measurement_max_age_s', positive=True),
        stiffness_margin=reader.float('stiffness_margin'),
        motion_check=_read_motion_check(reader.section('motion_check')),
        reading_margin_m=reader.float('reading_margin_m', positive=True),
    )
    if not MIN_STIFFNESS_MARGIN <= limits.stiffness_margin < 1.0:
        # Cast silicone varies bellows to bellows and softens over cycles: a limit derived for
        # the nominal spring alone is one soft bellows away from rupture.
        raise reader.error('stiffness_margin', f'must be in [{MIN_STIFFNESS_MARGIN}, 1) (a limit '
                           f'must hold for bellows at least {MIN_STIFFNESS_MARGIN:.0%} softer '
                           f'than nominal), got {limits.stiffness_margin}')
    if limits.pressure_max_pa > pneumatics.pressure_full_scale_pa:
        raise reader.error('pressure_max_pa', 'exceeds the pressure regulator full scale')
    if not pneumatics.vacuum_full_scale_pa <= limits.vacuum_min_pa < 0.0:
        raise reader.error('vacuum_min_pa', 'must be < 0 and within the vacuum regulator range')
    if not course.neutral_m < limits.displacement_interlock_m <= course.max_m:
        raise reader.error('displacement_interlock_m', 'must lie between neutral_m and max_m')
    reader.done()
    return limits


def _read_health(reader: _Reader) -> HealthLimits:
    health = HealthLimits(
        unmeasured_noise_m=reader.float('unmeasured_noise_m', positive=True),
        raw_noise_m=reader.float('raw_noise_m', positive=True),
        model_force_uncertainty=reader.float('model_force_uncertainty', positive=True),
        area_uncertainty=reader.float('area_uncertainty', positive=True),
        unmodelled_force_n=reader.float('unmodelled_force_n'),
        pressure_time_constant_s=reader.float('pressure_time_constant_s', positive=True),
        lag_uncertainty_s=reader.float('lag_uncertainty_s'),
        window_s=reader.float('window_s', positive=True),
        threshold_sigma=reader.float('threshold_sigma', positive=True),
        no_response_fraction=reader.float('no_response_fraction', positive=True),
        stuck_sweeps=reader.int('stuck_sweeps', low=2, high=100000),
    )
    if health.unmodelled_force_n < 0.0:
        raise reader.error('unmodelled_force_n', f'must be >= 0, got {health.unmodelled_force_n}')
    if health.lag_uncertainty_s < 0.0:
        raise reader.error('lag_uncertainty_s', f'must be >= 0, got {health.lag_uncertainty_s}')
    reader.done()
    return health


def _read_admittance(reader: _Reader) -> AdmittanceSettings:
    settings = AdmittanceSettings(
        force_threshold_n=reader.float('force_threshold_n', positive=True),
        engage_fraction=reader.float('engage_fraction', positive=True),
        stiffness_n_per_m=reader.float('stiffness_n_per_m', positive=True),
        damping_ns_per_m=reader.float('damping_ns_per_m', positive=True),
        mass_kg=reader.float('mass_kg', positive=True),
        max_yield_m=reader.float('max_yield_m', positive=True),
    )
    reader.done()
    if settings.engage_fraction > 1.0:
        raise reader.error('engage_fraction', 'must be in (0, 1]: the yield starts at or '
                           f'below the threshold, got {settings.engage_fraction}')
    return settings
