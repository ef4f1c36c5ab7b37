"""What lies in the lumen, squeezed by the rings: a three-phase contact model (pure, no rclpy).

Each RiSPA that a sample reaches meets it when its inward displacement ``closing_m`` (x minus
the 6 mm neutral) passes the sample's gap at that RiSPA. Its penetration is
``depth = closing_m - gap_m``. The force the sample pushes back with goes through three phases:

* **free** (phase 0): ``depth`` at or below the dent the last squeeze left (see below): no force.
* **contact loading** (phase 1): ``depth`` at the deepest it has been: the virgin curve.
* **compression and release** (phase 2): between the dent and the deepest depth: a lower curve,
  so a squeeze and its release close a hysteresis loop (the energy the sample dissipates).

Two kinds of sample:

``SolidSample`` (gelatin):
    loading ``F = F1 (depth / 1 mm) ** n`` (``n`` = 1.5 is Hertz's law for a curved body);
    the dent ``set = (1 - r) * deepest`` where ``r`` is the recovery fraction; below ``deepest``
    ``F = F(deepest) * ((depth - set) / (deepest - set)) ** m``. The dent heals: ``deepest``
    relaxes toward the present depth with the recovery time constant (viscoelastic recovery).
``BalloonSample`` (an air-filled latex balloon, one gas volume for every RiSPA it touches):
    each RiSPA's face is a pad of width ``pad_width_m`` pressing a sphere of radius ``radius_m``;
    its contact chord is ``2 sqrt(2 R depth)``, so its contact area is ``A = w 2 sqrt(2 R depth)``
    and the volume it displaces ``w (4/3) sqrt(2 R depth) depth`` (a circular segment). The gas
    is isothermal (Boyle, from ``P_atm + p_inflation`` at ``V0``):
    ``p = (P_atm + p_inflation) V0 / (V0 - sum dV) - P_atm`` (gauge), and ``F_i = p A_i``.
    Squeezing one ring raises the force on the others. Latex keeps no dent (``r`` = 1): its
    hysteresis is the viscous term alone.

Both add a Hunt-Crossley viscous term, ``F (1 + damping_s_per_m * velocity)``, clipped at zero:
a sample pushes and never pulls. Units are SI throughout. The state (the deepest depth per
RiSPA) is a frozen value: :func:`contact_force` reads it, :func:`advance` returns the next one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Union

import numpy as np

from gastro_description.yaml_files import MappingReader

__all__ = [
    'ATMOSPHERE_PA',
    'BalloonSample',
    'ContactConfig',
    'ContactForces',
    'ContactForcing',
    'ContactSample',
    'ContactState',
    'FREE',
    'LOADING',
    'RELEASE',
    'SolidSample',
    'advance',
    'contact_force',
    'initial_state',
    'parse_contact_section',
    'quasi_static_path',
]

#: Standard reference atmosphere (ISO 8778): the balloon's gas is at ambient plus its inflation.
ATMOSPHERE_PA = 101325.0
FREE, LOADING, RELEASE = 0, 1, 2
_ONE_MM = 1.0e-3


@dataclass(frozen=True)
class SolidSample:
    """A gelatin-like piece: a power-law virgin curve, a dent that heals, viscous loss."""

    name: str
    rispas: tuple[int, ...]                 # 1-based RiSPA indices the piece reaches
    gap_m: tuple[float, ...]                # per listed RiSPA: closing at first touch
    force_at_1mm_n: tuple[float, ...]       # per listed RiSPA: F1, the virgin force at 1 mm
    exponent: float                         # n of the virgin curve
    recovery_fraction: float                # r: share of the deepest depth that springs back
    unloading_exponent: float               # m of the release curve
    recovery_time_constant_s: float         # the dent heals with this time constant
    damping_s_per_m: float                  # Hunt-Crossley alpha

    kind = 'solid'


@dataclass(frozen=True)
class BalloonSample:
    """An air-filled latex balloon: one isothermal gas volume behind every pad it touches."""

    name: str
    rispas: tuple[int, ...]
    gap_m: tuple[float, ...]
    radius_m: float                         # the balloon's radius where the pads touch it
    volume_m3: float                        # its gas volume at rest, V0
    inflation_pressure_pa: float            # latex over-pressure at rest (gauge)
    pad_width_m: float                      # axial width of one RiSPA's face
    damping_s_per_m: float

    kind = 'balloon'
    recovery_fraction = 1.0


ContactSample = Union[SolidSample, BalloonSample]


@dataclass(frozen=True)
class ContactConfig:
    """The presets a simulator file names and the one in the lumen (``'none'``: empty)."""

    sample: str = 'none'
    samples: Mapping[str, ContactSample] = field(default_factory=dict)

    def selected(self) -> ContactSample | None:
        return None if self.sample == 'none' else self.samples[self.sample]


@dataclass(frozen=True)
class ContactState:
    """Per RiSPA (all of the rig's, 0-based): the deepest penetration not yet healed (m)."""

    deepest_m: np.ndarray


@dataclass(frozen=True)
class ContactForces:
    """Per RiSPA: the force pushing the wall back outward (N, >= 0) and the phase."""

    force_n: np.ndarray
    phase: np.ndarray
    pressure_pa: float = 0.0                # a balloon's gauge pressure (0 for a solid)


def initial_state(rispa_count: int) -> ContactState:
    return ContactState(deepest_m=np.zeros(rispa_count))


def _depths(sample: ContactSample, closing_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    index = np.asarray(sample.rispas, dtype=int) - 1
    return index, np.asarray(closing_m, dtype=float)[index] - np.asarray(sample.gap_m)


def _solid_elastic(sample: SolidSample, depth: np.ndarray,
                   deepest: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    f1 = np.asarray(sample.force_at_1mm_n)
    positive = np.maximum(depth, 0.0)
    virgin = f1 * (positive / _ONE_MM) ** sample.exponent
    dent = (1.0 - sample.recovery_fraction) * deepest
    span = np.maximum(deepest - dent, 1e-12)
    fraction = np.clip((depth - dent) / span, 0.0, 1.0)
    peak = f1 * (np.maximum(deepest, 0.0) / _ONE_MM) ** sample.exponent
    release = peak * fraction ** sample.unloading_exponent
    loading = depth >= deepest
    force = np.where(loading, virgin, release)
    phase = np.where(depth <= np.maximum(dent, 0.0), FREE, np.where(loading, LOADING, RELEASE))
    return np.where(phase == FREE, 0.0, force), phase


def _balloon_elastic(sample: BalloonSample,
                     depth: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    positive = np.maximum(depth, 0.0)
    chord = 2.0 * np.sqrt(2.0 * sample.radius_m * positive)
    area = sample.pad_width_m * chord
    displaced = float(np.sum(sample.pad_width_m * (2.0 / 3.0) * chord * positive))
    # a squeeze that would displace the whole volume has long ruptured the balloon: cap it
    remaining = max(sample.volume_m3 - displaced, 1e-3 * sample.volume_m3)
    absolute = (ATMOSPHERE_PA + sample.inflation_pressure_pa) * sample.volume_m3 / remaining
    pressure = absolute - ATMOSPHERE_PA
    phase = np.where(depth > 0.0, LOADING, FREE)
    return pressure * area, phase, pressure


def contact_force(sample: ContactSample | None, state: ContactState, closing_m: np.ndarray,
                  closing_velocity_m_per_s: np.ndarray) -> ContactForces:
    """The force each RiSPA feels from the sample at this closing and velocity."""
    closing = np.asarray(closing_m, dtype=float)
    force = np.zeros(closing.shape)
    phase = np.zeros(closing.shape, dtype=int)
    if sample is None:
        return ContactForces(force_n=force, phase=phase)
    index, depth = _depths(sample, closing)
    pressure = 0.0
    if isinstance(sample, SolidSample):
        elastic, touched = _solid_elastic(sample, depth, state.deepest_m[index])
    else:
        elastic, touched, pressure = _balloon_elastic(sample, depth)
    velocity = np.asarray(closing_velocity_m_per_s, dtype=float)[index]
    if isinstance(sample, BalloonSample):
        # latex keeps no dent: its release is the same curve walked back, less the viscous loss
        touched = np.where((touched == LOADING) & (velocity < 0.0), RELEASE, touched)
    force[index] = np.maximum(elastic * (1.0 + sample.damping_s_per_m * velocity), 0.0)
    phase[index] = touched
    return ContactForces(force_n=force, phase=phase, pressure_pa=pressure)


def advance(sample: ContactSample | None, state: ContactState, closing_m: np.ndarray,
            dt: float) -> ContactState:
    """The state after a step of ``dt`` ending at ``closing_m``: a deeper squeeze is the new
    deepest depth; a shallower one lets the dent heal toward it."""
    if sample is None or not isinstance(sample, SolidSample):
        return state
    index, depth = _depths(sample, closing_m)
    deepest = state.deepest_m.copy()
    current = deepest[index]
    heal = math.exp(-dt / sample.recovery_time_constant_s)
    floor = np.maximum(depth, 0.0)
    deepest[index] = np.where(depth >= current, depth, floor + (current - floor) * heal)
    return ContactState(deepest_m=deepest)


def quasi_static_path(sample: ContactSample, rispa: int, depths_m: Sequence[float], *,
                      rispa_count: int = 12) -> np.ndarray:
    """The force along a slow path of penetrations at one RiSPA (the others untouched):
    the force-deformation curve of the sample's documentation, without healing or viscosity."""
    position = sample.rispas.index(rispa)
    state = initial_state(rispa_count)
    forces = []
    for depth in depths_m:
        closing = np.full(rispa_count, -1.0)
        closing[rispa - 1] = sample.gap_m[position] + depth
        forces.append(contact_force(sample, state, closing, np.zeros(rispa_count)).force_n[
            rispa - 1])
        if isinstance(sample, SolidSample):
            deepest = state.deepest_m.copy()
            deepest[rispa - 1] = max(deepest[rispa - 1], depth)
            state = ContactState(deepest_m=deepest)
    return np.asarray(forces)


# --- the simulator file's `contact` section ---------------------------------------------------

_SOLID_KEYS = ('kind', 'rispas', 'gap_m', 'force_at_1mm_n', 'exponent', 'recovery_fraction',
               'unloading_exponent', 'recovery_time_constant_s', 'damping_s_per_m')
_BALLOON_KEYS = ('kind', 'rispas', 'gap_m', 'radius_m', 'volume_m3', 'inflation_pressure_pa',
                 'pad_width_m', 'damping_s_per_m')


def parse_contact_section(reader, *, rispa_count: int = 12) -> ContactConfig:
    """Read ``contact: {sample, names, <name>: {...}}`` through the file's MappingReader
    (its errors name the file and the dotted key)."""
    names = reader.names('names') if reader.has('names') else ()
    sample = reader.str('sample', choices=('none', *names))
    samples: dict[str, ContactSample] = {}
    for name in names:
        section = reader.section(name)
        kind = section.str('kind', choices=('solid', 'balloon'))
        rispas = section.list('rispas', int)
        for position, rispa in enumerate(rispas):
            if not 1 <= rispa <= rispa_count:
                raise section.error(f'rispas[{position}]', f'must be in 1..{rispa_count}, '
                                                           f'got {rispa}')
        if len(set(rispas)) != len(rispas):
            raise section.error('rispas', 'lists a RiSPA twice')
        gaps = _per_rispa(section, 'gap_m', rispas, low=0.0, high=0.012)
        if kind == 'solid':
            samples[name] = SolidSample(
                name=name, rispas=rispas, gap_m=gaps,
                force_at_1mm_n=_per_rispa(section, 'force_at_1mm_n', rispas, low=1e-4, high=50.0),
                exponent=_number(section, 'exponent', low=1.0, high=3.0),
                recovery_fraction=_number(section, 'recovery_fraction', low=0.0, high=1.0),
                unloading_exponent=_number(section, 'unloading_exponent', low=1.0, high=6.0),
                recovery_time_constant_s=_number(section, 'recovery_time_constant_s', low=0.01,
                                                       high=3600.0),
                damping_s_per_m=_number(section, 'damping_s_per_m', low=0.0, high=1000.0))
            section.done()
        else:
            samples[name] = BalloonSample(
                name=name, rispas=rispas, gap_m=gaps,
                radius_m=_number(section, 'radius_m', low=0.005, high=0.05),
                volume_m3=_number(section, 'volume_m3', low=1e-6, high=3e-4),
                inflation_pressure_pa=_number(section, 'inflation_pressure_pa', low=0.0,
                                                    high=50000.0),
                pad_width_m=_number(section, 'pad_width_m', low=0.001, high=0.05),
                damping_s_per_m=_number(section, 'damping_s_per_m', low=0.0, high=1000.0))
            section.done()
    reader.done()
    return ContactConfig(sample=sample, samples=samples)


def _number(section, key: str, *, low: float, high: float) -> float:
    # the simulator's reader bounds its own keys by name; these bounds are the sample's own
    return MappingReader.float(section, key, low=low, high=high)


def _per_rispa(section, key: str, rispas: tuple[int, ...], *, low: float,
               high: float) -> tuple[float, ...]:
    values = section.list(key, float)
    if len(values) == 1:
        values = values * len(rispas)
    if len(values) != len(rispas):
        raise section.error(key, f'needs one value, or one per RiSPA in rispas '
                                 f'({len(rispas)}), got {len(values)}')
    for position, value in enumerate(values):
        if not low <= value <= high:
            raise section.error(f'{key}[{position}]', f'must be in {low:g}..{high:g}, '
                                                      f'got {value!r}')
    return values


# --- the samples in the simulator's plant ----------------------------------------------------

class ContactForcing:
    """Each member's sample pushing on its RiSPAs, as a force held over each plant step.

    The plant's ODE takes it through its rest-force row (a force per RiSPA, constant over the
    step): the contact force is computed from the state at the step's start and subtracted
    (it pushes the wall outward, against closing). Held explicitly, the force is stable while
    its stiffness stays below ~2 c / h (4e5 N/m for Table 3's c at 5 ms); a gelatin preset's
    is ~2e3 N/m at 3 mm. After the step each sample's state (its dent) advances.
    """

    def __init__(self, samples: Sequence[ContactSample | None], *, neutral_m: float,
                 rest_force_n: np.ndarray) -> None:
        self._samples = tuple(samples)
        self._neutral_m = float(neutral_m)
        self._base = np.array(rest_force_n, dtype=float, copy=True)   # (members, rispas)
        members, rispas = self._base.shape
        if len(self._samples) != members:
            raise ValueError(f'{len(self._samples)} samples for {members} members')
        self._states = [initial_state(rispas) for _ in range(members)]
        self.force_n = np.zeros((members, rispas))
        self.phase = np.zeros((members, rispas), dtype=int)

    def before_step(self, rispa: np.ndarray, row: int, position_m: np.ndarray,
                    velocity_m_s: np.ndarray, *, base_rewritten: bool) -> None:
        """Write this step's rest force less the contact force into ``rispa[row]``; with
        ``base_rewritten`` another stage (the rest fluctuation) wrote this step's base there."""
        base = rispa[row].copy() if base_rewritten else self._base
        for member, sample in enumerate(self._samples):
            forces = contact_force(sample, self._states[member],
                                   position_m[member] - self._neutral_m, velocity_m_s[member])
            self.force_n[member] = forces.force_n
            self.phase[member] = forces.phase
        rispa[row] = base - self.force_n

    def after_step(self, position_m: np.ndarray, h_s: float) -> None:
        for member, sample in enumerate(self._samples):
            self._states[member] = advance(sample, self._states[member],
                                           position_m[member] - self._neutral_m, h_s)
