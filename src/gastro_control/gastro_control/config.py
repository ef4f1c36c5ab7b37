"""Every gain and option of the controllers, with the paper's values as defaults.

Pure module (no rclpy). Gains are in the controllers' unit system (mm, N, s; see
:mod:`gastro_control.model`); field names carry the unit. Each field is declared once, with its
default, its one-line description and (for the string options) its choices; the controller node
declares one parameter per field from that (:func:`option_descriptions`), and its README table
is generated from the node's declarations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

__all__ = [
    'FL_INPUT_WEIGHTS',
    'PROFILES',
    'PROFILE_DEFAULT',
    'SWITCHING_RULES',
    'U_UNITS',
    'ControllerConfig',
    'ControllerConfigError',
    'LawParameter',
    'law_parameters',
    'option_choices',
    'option_descriptions',
]

#: ``engineered``: the laws in tracking form with the model's feedforward, FL's R on the force,
#: lines by the force the reference needs; ``paper``: the laws as printed (Eqs. 5, 7, 10, PD),
#: lines by the measurement against 6 mm (Fig. 5c). See the package README for every difference.
PROFILES = ('engineered', 'paper')
#: the value of an option that takes what the profile says
PROFILE_DEFAULT = 'profile'
#: how a channel picks its pneumatic line: by the force the reference needs (the model's
#: feedforward: smooth, known ahead, free of sensor noise), by the sign of the force asked, or
#: (the paper) by the measured displacement against the 6 mm neutral
#: (:mod:`gastro_control.allocation`; every rule holds a line the rig's minimum dwell).
SWITCHING_RULES = ('feedforward', 'force', 'measurement')
#: what FL's R weighs: the force the outer loop asks (M v, N) or v itself (mm/s^2).
FL_INPUT_WEIGHTS = ('force', 'acceleration')
#: the unit of the laws' input u (the paper never states it): N per bellows, or kPa of chamber
#: pressure, which acts on the bellows through its effective area.
U_UNITS = ('newton', 'kilopascal')
#: each profile's choices for the options left at ``'profile'``
_PROFILE_CHOICES = {
    'engineered': {'switching_rule': 'feedforward', 'fl_input_weight': 'force'},
    'paper': {'switching_rule': 'measurement', 'fl_input_weight': 'acceleration'},
}
_CHOICES = {
    'profile': PROFILES,
    'u_unit': U_UNITS,
    'switching_rule': (PROFILE_DEFAULT,) + SWITCHING_RULES,
    'fl_input_weight': (PROFILE_DEFAULT,) + FL_INPUT_WEIGHTS,
}


def _option(default: Any, description: str) -> Any:
    """A config field with its parameter description (the node's declaration reads it)."""
    return field(default=default, metadata={'description': description})


@dataclass(frozen=True)
class LawParameter:
    """A parameter a law module declares for itself (``PARAMETERS`` of its class): a number,
    one per controller, set and read like every option of :class:`ControllerConfig` (the
    controller node declares it as a parameter, ``with_changes`` takes it by name)."""

    name: str
    default: float
    description: str
    low: float = -math.inf
    high: float = math.inf

    def problem(self, value: object) -> str | None:
        """Why ``value`` is refused, or None."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f'must be a number, got {value!r}'
        if not math.isfinite(value):
            return f'must be finite, got {value!r}'
        if not self.low <= value <= self.high:
            return f'must be in {self.low:g} .. {self.high:g}, got {value!r}'
        return None


def law_parameters() -> dict[str, LawParameter]:
    """Every registered law's own parameters by name, in registry order (a name two laws
    declare must mean one thing: the same default, description and range)."""
    from gastro_control.registry import LAWS, law_class

    found: dict[str, LawParameter] = {}
    for law in LAWS:
        for spec in getattr(law_class(law), 'PARAMETERS', ()):
            if found.setdefault(spec.name, spec) != spec:
                raise ControllerConfigError(spec.name, f'declared differently by law {law!r}')
            if spec.name in _FIELD_NAMES:
                raise ControllerConfigError(spec.name, f'law {law!r} declares a parameter of '
                                            'ControllerConfig itself')
    return found


class ControllerConfigError(ValueError):
    """A controller option with a value it cannot take; ``field`` names it."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f'{field}: {problem}')


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and options of all four controllers (gains = the paper's, Fig. 7 text).

    Profile: ``profile`` picks the laws' form (``engineered`` or ``paper``, see
    :mod:`gastro_control.laws`); ``switching_rule`` and ``fl_input_weight`` left at
    ``'profile'`` take the profile's choice (:attr:`line_rule`, :attr:`fl_weighting`), an
    explicit value overrides it. ``u_unit``: what one unit of the laws' input u is, N per
    bellows (``newton``) or kPa of chamber pressure (``kilopascal``, acting through each
    channel's effective area). The gains that multiply or weigh u are in that unit: with
    ``kilopascal``, ``kp_n_per_mm`` is kPa/mm, ``kd_ns_per_mm`` kPa.s/mm and ``r_weight``
    weighs kPa^2 (the field names keep the newton reading, the default).

    Weights (FH-SDRE and FL-LQR): Q = ``q_weight`` I on every bellows' [r, r_dot] (mm, mm/s),
    S = ``s_weight`` I the terminal weight, R = ``r_weight`` on every bellows' input (the paper's
    R = I_n: n bellows inputs, here equal because one pressure drives them).

    FL's LQR input is v, the acceleration of the linearized double integrator. The paper's
    numbers have m = 1, where v and the force M v are the same number; in consistent units
    M = 1e-6 N.s^2/mm, so R on v literally (``fl_input_weight='acceleration'``) makes the outer
    loop's force M v ~ 1e-5 N per mm of error: nothing restores an error, it wanders with the
    sampling's hold errors (``test_controllers.py`` shows it). The engineered profile's
    ``'force'`` weighs the same physical quantity as the FH-SDRE's R, the force:
    R_v = M^T R M (in u_unit: R_v = (M / b)^T R (M / b), b the N per unit of u); the paper
    profile weighs v as Eq. 10 prints it.

    FH-SDRE horizon: the horizon ends ``sdre_horizon_s`` after it is armed; when the time to go
    falls below ``sdre_rearm_s`` it is re-armed to a full horizon (the gains then start again from
    the far-from-the-end values; the last microseconds near tau = 0, where P jumps to S, are
    never used).

    Velocity: the rig measures position only. The error's rate is estimated by a first-order
    filtered difference with time constant ``velocity_filter_s`` (see
    :class:`gastro_control.estimation.ErrorRateEstimator` for why a filter, and this value).

    Pneumatics: ``switching_rule`` picks the line, with hysteresis around the switching point
    (feedforward rule: the regulators' lower ends, from the rig; ``force_deadband_n`` for the
    force rule and for a channel on no line yet; ``measurement_deadband_m`` for the measurement
    rule) and the rig's minimum dwell, so the solenoid does not chatter.
    ``bumpless_time_constant_s``: after a controller switch or a gain change the outgoing
    command's difference fades with this time constant.
    """

    profile: str = _option(
        'engineered', 'the laws\' form: engineered (tracking form + model feedforward) or paper '
        '(the laws as printed)')
    u_unit: str = _option(
        'newton', 'unit of the laws\' input u: newton (per bellows) or kilopascal (chamber '
        'pressure)')
    q_weight: float = _option(
        100.0, 'Q = q I on every bellows [r, r_dot] (mm, mm/s), FH-SDRE and FL-LQR')
    s_weight: float = _option(100.0, 'FH-SDRE terminal weight S = s I')
    r_weight: float = _option(
        1.0, 'R = r on every bellows input (u_unit^2; FL: see fl_input_weight)')
    kp_n_per_mm: float = _option(5.0, 'PD proportional gain (u_unit per mm: N/mm or kPa/mm)')
    kd_ns_per_mm: float = _option(1.0, 'PD derivative gain (u_unit.s per mm)')
    sdre_horizon_s: float = _option(20.0, 'FH-SDRE horizon length (s)')
    sdre_rearm_s: float = _option(
        0.05, 'FH-SDRE re-arms a full horizon when the time to go falls below this (s)')
    velocity_filter_s: float = _option(
        1.0, 'time constant of the error-rate filter (s); keep control step / this <= ~0.2')
    fl_input_weight: str = _option(
        PROFILE_DEFAULT, 'what FL R weighs: profile, force (M v) or acceleration (v, Eq. 10)')
    switching_rule: str = _option(
        PROFILE_DEFAULT, 'pneumatic line: profile, feedforward (the reference\'s force), force '
        '(its sign) or measurement (vs 6 mm)')
    force_deadband_n: float = _option(0.02, 'force rule hysteresis (N)')
    measurement_deadband_m: float = _option(
        2e-4, 'measurement rule hysteresis around neutral (m)')
    bumpless_time_constant_s: float = _option(
        0.5, 'fade time constant of the switch offset (s)')
    #: the laws' own parameters (:func:`law_parameters`), (name, value) in registry order, every
    #: one present (the defaults filled in); set them by name with :meth:`with_changes`
    law_values: tuple[tuple[str, float], ...] = field(default=(), metadata={'law_values': True})

    def __post_init__(self) -> None:
        specs = law_parameters()
        given = dict(self.law_values)
        for name, value in given.items():
            if name not in specs:
                raise ControllerConfigError(name, 'no such controller option (no law of the '
                                            'registry declares it)')
            if (problem := specs[name].problem(value)) is not None:
                raise ControllerConfigError(name, problem)
        object.__setattr__(self, 'law_values', tuple(
            (name, float(given.get(name, spec.default))) for name, spec in specs.items()))
        for item in fields(self):
            if item.name == 'law_values':
                continue
            value = getattr(self, item.name)
            choices = _CHOICES.get(item.name)
            if choices is not None:
                if value not in choices:
                    raise ControllerConfigError(
                        item.name, f'must be one of {", ".join(choices)}, got {value!r}')
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ControllerConfigError(item.name, f'must be a number, got {value!r}')
            if not math.isfinite(value):
                raise ControllerConfigError(item.name, f'must be finite, got {value!r}')
        strictly_positive = ('q_weight', 'r_weight', 'sdre_horizon_s', 'sdre_rearm_s',
                             'bumpless_time_constant_s')
        for name in strictly_positive:
            if getattr(self, name) <= 0.0:
                raise ControllerConfigError(name, f'must be > 0, got {getattr(self, name)}')
        for name in ('s_weight', 'kp_n_per_mm', 'kd_ns_per_mm', 'velocity_filter_s',
                     'force_deadband_n', 'measurement_deadband_m'):
            if getattr(self, name) < 0.0:
                raise ControllerConfigError(name, f'must be >= 0, got {getattr(self, name)}')
        if self.sdre_rearm_s >= self.sdre_horizon_s:
            raise ControllerConfigError(
                'sdre_rearm_s', f'must be shorter than sdre_horizon_s ({self.sdre_horizon_s}), '
                f'got {self.sdre_rearm_s}')

    @property
    def line_rule(self) -> str:
        """The switching rule in force: the explicit one, or the profile's."""
        return self._resolved('switching_rule')

    @property
    def fl_weighting(self) -> str:
        """What FL's R weighs in force: the explicit choice, or the profile's."""
        return self._resolved('fl_input_weight')

    @property
    def feedforward(self) -> bool:
        """Whether the model-based laws add the model's feedforward (engineered only)."""
        return self.profile == 'engineered'

    def law_parameter(self, name: str) -> float:
        """The value of a law's own parameter (:class:`LawParameter`)."""
        values = dict(self.law_values)
        if name not in values:
            raise ControllerConfigError(name, 'no such law parameter')
        return values[name]

    def __getattr__(self, name: str) -> float:
        # a law's parameter reads like a field (the node reads every option by name)
        if name.startswith('__') or name == 'law_values':
            raise AttributeError(name)
        values = dict(self.law_values)
        if name not in values:
            raise AttributeError(f'{type(self).__name__!r} object has no attribute {name!r}')
        return values[name]

    def _resolved(self, name: str) -> str:
        value = getattr(self, name)
        return _PROFILE_CHOICES[self.profile][name] if value == PROFILE_DEFAULT else value

    def with_changes(self, **changes: Any) -> ControllerConfig:
        """A validated copy with some fields changed (unknown names raise)."""
        own = set(_FIELD_NAMES)
        specs = law_parameters()
        for name in changes:
            if name not in own and name not in specs:
                raise ControllerConfigError(name, 'no such controller option')
        law_changes = {name: value for name, value in changes.items() if name in specs}
        fields_changed = {name: value for name, value in changes.items() if name in own}
        if law_changes:
            fields_changed['law_values'] = tuple({**dict(self.law_values),
                                                  **law_changes}.items())
        return replace(self, **fields_changed)

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """Every option's name: the fields, then the laws' own parameters."""
        return _FIELD_NAMES + tuple(law_parameters())


#: ControllerConfig's own options (its fields but law_values)
_FIELD_NAMES = tuple(item.name for item in fields(ControllerConfig) if item.name != 'law_values')


def option_descriptions() -> dict[str, str]:
    """Each option's one-line description: the fields in order, then the laws' parameters."""
    descriptions = {item.name: item.metadata['description'] for item in fields(ControllerConfig)
                    if item.name != 'law_values'}
    descriptions.update({name: spec.description for name, spec in law_parameters().items()})
    return descriptions


def option_choices(name: str) -> tuple[str, ...]:
    """The allowed values of a string option (empty for a number)."""
    return tuple(_CHOICES.get(name, ()))
