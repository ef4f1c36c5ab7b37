"""``admittance_<law>``: a law of the registry with the admittance loop around it.

Pure module (no rclpy); each is one law, written once (see :class:`gastro_control.laws.SteppedLaw`
and ``docs/adding-a-law.md``). Per channel the reference yields to the channel's contact force
through the virtual mass-damper-spring of :mod:`gastro_control.admittance` (settings: the rig
file's ``admittance`` section), and the inner law tracks the shaped reference: with yield ``e``
(mm, outward) the inner law's step gets the error ``y - (r - e)``, its rate plus ``e'``, and the
reference ``r - e``, ``r' - e'``, ``r'' - e''``. The inner law's own arithmetic is its module's
``step``, called from this ``step``: compiled in the controller's tick (this module's
``kernel_calls``) and in Python on the numpy path, the same function.

The contact force is an input the caller feeds before a tick, per channel (N, outward; NaN: none
known), with :meth:`AdmittanceLaw.feed_contact_force` or :func:`feed_contact_force` (every
admittance law of a controller): the controller node feeds ``<ch>/contact_force``,
:class:`EstimateFedController` the contact-force estimate of
:class:`gastro_control.contact_force.ContactForceEstimator` (batch runs, sweeps: what the
``contact_force`` node computes in a graph). A law with no force fed, or NaN, yields nothing:
it then computes exactly what its inner law computes (no sample, or no contact sensed). A
force fed with its stated sd (an estimate) engages the yield at ``max(F_engage,``
:data:`ENGAGE_SIGMA` ``sd)``, so an estimate's own error does not drive it; without one (a
force sensor) at ``F_engage``.

One class per inner law, one registry line each; another inner law is one more class line
(:func:`admittance_law`) and its registry line.
"""

from __future__ import annotations

import math

import numpy as np

from gastro_control.admittance import yield_step
from gastro_control.config import ControllerConfig
from gastro_control.law_fh_sdre import FhSdreLaw
from gastro_control.law_fl_lqr import FeedbackLinearizationLaw
from gastro_control.law_pd import PdLaw
from gastro_control.laws import NominalPlant, SteppedLaw
from gastro_description.kernels import renamed, with_globals
from gastro_description.signals import ChannelCommands, ReferenceSample

__all__ = [
    'AdmittanceFhSdreLaw',
    'AdmittanceFlLqrLaw',
    'AdmittanceLaw',
    'AdmittancePdLaw',
    'AdmittanceSettingsMissing',
    'ENGAGE_SIGMA',
    'EstimateFedController',
    'SensorFedController',
    'admittance_law',
    'estimate_fed',
    'feed_contact_force',
]

#: the rows this wrapper adds after the inner law's: parameters (per channel)
(_P_ENGAGE, _P_STIFFNESS, _P_DAMPING, _P_MASS, _P_MAX_YIELD, _P_RATE_TIME,
 _OWN_PARAMS) = range(7)
#: state (per channel): yield (m), its rate (m/s), the yield's rate as the controller's rate
#: filter sees it (mm/s), the last tick's time (s; NaN: none), the contact force fed for the
#: next tick (N; NaN: none) and its stated 1 sigma (N; NaN or 0: exact, a force sensor)
(_S_YIELD, _S_RATE, _S_SEEN_RATE, _S_LAST_T, _S_FORCE, _S_FORCE_SD, _OWN_STATE) = range(7)
_MM_PER_M = 1e3
#: a force fed with its sd engages the yield at ``max(F_engage, ENGAGE_SIGMA sd)``: free
#: motion, where the estimate is its own error, then yields at a one-sided Gaussian 0.13 % of
#: independent estimates (the 2 Hz estimate decorrelates in ~0.25 s: a yield start about every
#: 3 min per channel, each driven by a force just past the level, so a yield of micrometres)
ENGAGE_SIGMA = 3.0


class AdmittanceSettingsMissing(ValueError):
    """An admittance law on a rig without the rig file's ``admittance`` section."""


def _inner_step(i: int, t_s: float, gain_e: float, gain_rate: float, params: np.ndarray,
                state: np.ndarray, error_mm: float, rate_mm_s: float, position_mm: float,
                velocity_mm_s: float, ref_mm: float, ref_velocity_mm_s: float,
                ref_acceleration_mm_s2: float, mass: float, k_t: float, c_t: float,
                input_gain: float, feedforward: bool) -> float:
    raise NotImplementedError('each admittance law binds its inner law here')


#: what the step calls to move the yield (its compiled copy calls the compiled one)
_yield_step = yield_step


def _admittance_step(i: int, t_s: float, gain_e: float, gain_rate: float, params: np.ndarray,
                     state: np.ndarray, error_mm: float, rate_mm_s: float, position_mm: float,
                     velocity_mm_s: float, ref_mm: float, ref_velocity_mm_s: float,
                     ref_acceleration_mm_s2: float, mass: float, k_t: float, c_t: float,
                     input_gain: float, feedforward: bool) -> float:
    """The yield over the time since the last tick, then the inner law on the shaped
    reference (this wrapper's rows are the last of ``params`` and ``state``)."""
    p = params.shape[0] - _OWN_PARAMS
    s = state.shape[0] - _OWN_STATE
    last_s = state[s + _S_LAST_T, i]
    dt = t_s - last_s if math.isfinite(last_s) and t_s > last_s else 0.0
    previous_mm = state[s + _S_YIELD, i] * _MM_PER_M
    # the yield engages past the settings' level or past the force's own uncertainty, the
    # higher (an estimate's error must not drive it; NaN compares False: no sd, the level)
    engage = params[p + _P_ENGAGE, i]
    uncertain = ENGAGE_SIGMA * state[s + _S_FORCE_SD, i]
    if uncertain > engage:
        engage = uncertain
    position, rate, acceleration = _yield_step(
        dt, state[s + _S_FORCE, i], ref_velocity_mm_s / _MM_PER_M, state[s + _S_YIELD, i],
        state[s + _S_RATE, i],
        engage, params[p + _P_STIFFNESS, i], params[p + _P_DAMPING, i],
        params[p + _P_MASS, i], params[p + _P_MAX_YIELD, i])
    state[s + _S_YIELD, i] = position
    state[s + _S_RATE, i] = rate
    state[s + _S_LAST_T, i] = t_s
    yield_mm = position * _MM_PER_M
    rate_mm = rate * _MM_PER_M
    acceleration_mm = acceleration * _MM_PER_M
    # The error's rate reaches the law through the controller's first-order rate filter
    # (ErrorRateEstimator: the same difference, the same time constant); the yield's part of the
    # shaped error goes through the same filter, so the law sees the rate of y - (r - e) as
    # that filter gives it (the exact e' beside a filtered rest would leave a transient of the
    # filter's length each time the yield moves).
    if dt > 0.0:
        time_constant = params[p + _P_RATE_TIME, i]
        keep = math.exp(-dt / time_constant) if time_constant > 0.0 else 0.0
        state[s + _S_SEEN_RATE, i] = (keep * state[s + _S_SEEN_RATE, i]
                                      + (1.0 - keep) * (yield_mm - previous_mm) / dt)
    seen_rate_mm = state[s + _S_SEEN_RATE, i]
    return _inner_step(i, t_s, gain_e, gain_rate, params, state, error_mm + yield_mm,
                       rate_mm_s + seen_rate_mm, position_mm, velocity_mm_s, ref_mm - yield_mm,
                       ref_velocity_mm_s - rate_mm, ref_acceleration_mm_s2 - acceleration_mm,
                       mass, k_t, c_t, input_gain, feedforward)


class AdmittanceLaw(SteppedLaw):
    """The admittance loop around ``inner`` (a :class:`SteppedLaw` class); see the module."""

    inner: type[SteppedLaw] = SteppedLaw

    def __init__(self, plant: NominalPlant, config: ControllerConfig) -> None:
        super().__init__(plant, config)
        settings = plant.admittance
        if settings is None:
            raise AdmittanceSettingsMissing(
                f'controller {self.name!r}: the rig has no admittance section (rig file key '
                'rig.admittance: force_threshold_n, engage_fraction, stiffness_n_per_m, '
                'damping_ns_per_m, mass_kg, max_yield_m)')
        self.settings = settings
        self.inner_law = inner = self.inner(plant, config)
        channels = len(plant.blocks)
        # the inner law's arrays, shared (its prepare and fill_table write them in place)
        self.kernel_table = inner.kernel_table
        self.kernel_index = inner.kernel_index
        self.kernel_vector = inner.kernel_vector
        self.kernel_clock = inner.kernel_clock
        self.kernel_prepares = inner.kernel_prepares
        own = np.empty((_OWN_PARAMS, channels))
        own[_P_ENGAGE] = settings.engage_force_n
        own[_P_STIFFNESS] = settings.stiffness_n_per_m
        own[_P_DAMPING] = settings.damping_ns_per_m
        own[_P_MASS] = settings.mass_kg
        own[_P_MAX_YIELD] = settings.max_yield_m
        own[_P_RATE_TIME] = config.velocity_filter_s
        # the inner law's rows first, at the rows its step reads; this wrapper's after them
        self.kernel_params = np.ascontiguousarray(np.vstack([inner.kernel_params, own]))
        self.kernel_state = self.initial_state()

    def initial_state(self) -> np.ndarray:
        own = np.zeros((_OWN_STATE, len(self._plant.blocks)))
        own[_S_LAST_T] = math.nan
        own[_S_FORCE] = math.nan
        own[_S_FORCE_SD] = math.nan
        return np.ascontiguousarray(np.vstack([self.inner_law.initial_state(), own]))

    def reset(self) -> None:
        """Forget the inner law's state and the yield (the fed force is kept: it is an input)."""
        force = self.kernel_state[-_OWN_STATE + _S_FORCE].copy()
        force_sd = self.kernel_state[-_OWN_STATE + _S_FORCE_SD].copy()
        self.inner_law.reset()              # (its clock, which this law shares)
        self.kernel_state[:] = self.initial_state()
        self.kernel_state[-_OWN_STATE + _S_FORCE] = force
        self.kernel_state[-_OWN_STATE + _S_FORCE_SD] = force_sd

    def fill_table(self, t_s: float) -> None:
        self.inner_law.fill_table(t_s)

    def feed_contact_force(self, force_n: np.ndarray, sd_n: np.ndarray | None = None) -> None:
        """Each channel's contact force (N, outward; NaN: none known) for the next tick, and
        its stated 1 sigma (N; None or NaN: taken as exact, as a force sensor's)."""
        count = self.kernel_state.shape[1]
        force = np.asarray(force_n, dtype=float)
        sd = np.full(count, np.nan) if sd_n is None else np.asarray(sd_n, dtype=float)
        if force.shape != (count,) or sd.shape != (count,):
            raise ValueError(f'{self.name}: expected {count} contact forces and sds, got '
                             f'shapes {force.shape} and {sd.shape}')
        self.kernel_state[-_OWN_STATE + _S_FORCE] = force
        self.kernel_state[-_OWN_STATE + _S_FORCE_SD] = sd

    @property
    def yield_m(self) -> np.ndarray:
        """Each channel's yield after the last tick (m, outward)."""
        return self.kernel_state[-_OWN_STATE + _S_YIELD].copy()


def admittance_law(inner: type[SteppedLaw], name: str, class_name: str) -> type[AdmittanceLaw]:
    """The admittance law class around ``inner``, registered under ``name``."""
    # its own qualified name: numba keys a compiled function's disk cache on it, and each
    # class's copy calls another inner law
    step = renamed(with_globals(_admittance_step, _inner_step=inner.step,
                                _yield_step=yield_step), f'{class_name}.step')
    namespace = {
        '__module__': __name__, '__qualname__': class_name,
        '__doc__': f'``{name}``: the admittance loop around ``{inner.name}``.',
        'name': name, 'inner': inner,
        'PARAMETERS': tuple(getattr(inner, 'PARAMETERS', ())),
        # tune searches the inner law's gains (its plants have no sample: the inner law's loop)
        'TUNABLE': tuple(getattr(inner, 'TUNABLE', ())),
        'kernel_calls': {**inner.kernel_calls, '_inner_step': inner.step,
                         '_yield_step': yield_step},
        'prepare': staticmethod(inner.prepare),
        'step': staticmethod(step),
    }
    return type(class_name, (AdmittanceLaw,), namespace)


AdmittanceFhSdreLaw = admittance_law(FhSdreLaw, 'admittance_fh_sdre', 'AdmittanceFhSdreLaw')
AdmittanceFlLqrLaw = admittance_law(FeedbackLinearizationLaw, 'admittance_fl_lqr',
                                    'AdmittanceFlLqrLaw')
AdmittancePdLaw = admittance_law(PdLaw, 'admittance_pd', 'AdmittancePdLaw')


def feed_contact_force(controller: object, force_n: np.ndarray,
                       sd_n: np.ndarray | None = None) -> None:
    """Feed ``force_n`` (and its 1 sigma ``sd_n``, None: exact) to every admittance law of
    ``controller`` (a :class:`gastro_control.controllers.Controller`), so a switch between
    them keeps it."""
    for law in controller.laws.values():
        if isinstance(law, AdmittanceLaw):
            law.feed_contact_force(force_n, sd_n)


class EstimateFedController:
    """A controller core whose admittance laws are fed the contact-force estimate each tick.

    What the graph does with the ``contact_force`` node beside the controller, in one core (the
    batch runner's :class:`gastro_sim.batch_result.ControllerCore`): before each tick the
    estimator is fed the displacement now and the command of the previous tick (the one the
    regulators hold), and its force goes to the admittance laws. ``estimator``: a
    :class:`gastro_control.contact_force.ContactForceEstimator` for the rig."""

    def __init__(self, controller: object, estimator: object) -> None:
        self.controller = controller
        self.estimator = estimator
        self._command_pa = np.zeros(controller.channels)
        #: the last estimate (None before the first tick)
        self.estimate = None

    def __getattr__(self, name: str) -> object:
        return getattr(self.controller, name)

    def kernel_arguments(self, t_s: float) -> None:
        """None: a caller ticking the compiled kernel itself would skip the estimate."""
        return None

    def kernel_refusal(self, t_s: float) -> str:
        return (f'controller {self.controller.active!r} is fed the contact-force estimate '
                'from Python before each tick (EstimateFedController)')

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample, *, sample_times_s: np.ndarray | None = None,
               **options: object) -> ChannelCommands:
        self.estimate = self.estimator.update(float(t_s), float(dt_s), self._command_pa,
                                              np.asarray(measured_position_m, dtype=float))
        feed_contact_force(self.controller, self.estimate.force_n, self.estimate.sd_n)
        out = self.controller.update(t_s, dt_s, measured_position_m, reference,
                                     sample_times_s=sample_times_s, **options)
        self._command_pa = np.where(out.pressure_cmd_pa > 0.0, out.pressure_cmd_pa,
                                    out.vacuum_cmd_pa)
        return out

    def reset(self) -> None:
        self.controller.reset()
        self.estimator.reset()
        self._command_pa[:] = 0.0


class SensorFedController:
    """A controller core whose admittance laws are fed a measured contact force: what the
    controller node does with a force sensor's ``<ch>/contact_force`` (the sensors node's
    ADS1115 channels). The batch runner hands a simulated sensor's reading to
    :meth:`sense_contact_force` before each tick."""

    def __init__(self, controller: object) -> None:
        self.controller = controller

    def __getattr__(self, name: str) -> object:
        return getattr(self.controller, name)

    def sense_contact_force(self, force_n: np.ndarray) -> None:
        feed_contact_force(self.controller, force_n)

    def kernel_arguments(self, t_s: float) -> None:
        """None: the force is fed from Python before each tick."""
        return None

    def kernel_refusal(self, t_s: float) -> str:
        return (f'controller {self.controller.active!r} is fed a measured contact force '
                'from Python before each tick (SensorFedController)')

    def update(self, *args: object, **options: object) -> ChannelCommands:
        return self.controller.update(*args, **options)


def estimate_fed(controller: object, *, step_s: float, sensor_filter_cutoff_hz: float = 10.0,
                 sensor_filter_order: int = 2, bandwidth_hz: float = 2.0,
                 calibration: object | None = None) -> EstimateFedController:
    """``controller`` fed the contact-force estimate of its rig (the rig file's identified
    models where it has them, Table 3 elsewhere: :func:`contact_force_models`; ``calibration``
    a free-motion calibration of them, :mod:`gastro_control.contact_calibration`), ticking
    every ``step_s``, with the sensors' low-pass the displacement arrives through (the
    ``contact_force`` node's parameters of the same names)."""
    from gastro_control.channel_model import SensorFilter
    from gastro_control.contact_force import ContactForceEstimator, contact_force_models

    if calibration is not None and calibration.bandwidth_hz != bandwidth_hz:
        raise ValueError(f'the calibration was fitted at {calibration.bandwidth_hz:g} Hz, the '
                         f'estimate runs at {bandwidth_hz:g} Hz: calibrate again')
    estimator = ContactForceEstimator(
        contact_force_models(controller.rig, calibration=calibration), nominal_dt_s=step_s,
        sensor=SensorFilter(sensor_filter_cutoff_hz, sensor_filter_order),
        bandwidth_hz=bandwidth_hz)
    return EstimateFedController(controller, estimator)
