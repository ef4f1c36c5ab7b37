"""What a real rig has that the nominal plant lacks: the stages between the ODE's steps (pure).

The effects that live in the ODE (orifice flow into the chamber, the closure contact near TA's
closure, the rest preload) are in :mod:`gastro_sim.plant` / :mod:`gastro_sim.fast_plant`.
Here are the ones that live on the signal paths or change slowly, applied by
:class:`gastro_sim.ensemble.SimulatorEnsemble` around each step, on arrays (members, ...) with no
operation mixing members (a member equals its run alone):

* :class:`CommandPath` -- the regulator command between the PWM and the ITV's output stage:
  the RC low-pass after the PWM (lag, and its ripple), then the ITV's linearity error (a seeded
  bow per channel, amplitude <= the datasheet's +-1 % F.S.) and hysteresis (a play operator of
  the datasheet's width, 0.5 % F.S.);
* :class:`SlowMechanics` -- Mullins softening (stiffness falls with the travel a bellows has
  done) and the rest fluctuation (a seeded Ornstein-Uhlenbeck force per RiSPA, the
  "fluctuations" of the paper's Fig. 8), written into the structured plant's parameter rows
  before each step (held over the step, as the inputs are);
* :func:`switch_transient` -- the chamber's pressure jump when the 3/2 solenoid switches line
  (the valve's and fitting's dead volume, at the new line's pressure, mixes into the chamber);
* sensor drift -- a displacement-equivalent offset growing linearly in time (the ensemble adds
  it to what the sensor converts);
* the control loop's own timing (mux sweep, compute, transport) -- ``loop_delay_s``, added to
  the regulators' dead time by the ensemble.

Every effect is off at 0 (``config/sim.yaml``: the nominal plant) and on in
``config/rig_like.yaml``; the plausible ranges and their sources: gastro_sim's README.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from gastro_sim.config import RigEffectsConfig, SimConfig

__all__ = [
    'ITV_PRESSURE_FULL_SCALE_PA',
    'ITV_VACUUM_FULL_SCALE_PA',
    'CommandPath',
    'SlowMechanics',
    'play_operator',
    'switch_transient',
]

#: The regulators' full scales (paper, Fig. 4: ITV0030 0..500 kPa, ITV0090 -100..0 kPa): the
#: datasheet's linearity and hysteresis are percentages of them.
ITV_PRESSURE_FULL_SCALE_PA = 5.0e5
ITV_VACUUM_FULL_SCALE_PA = 1.0e5
_VACUUM_SCALE = ITV_VACUUM_FULL_SCALE_PA / ITV_PRESSURE_FULL_SCALE_PA
# Normal draws fetched per member at once for the rest fluctuation (steps per block).
_BLOCK_STEPS = 256


def _column(effects: Sequence[RigEffectsConfig], name: str) -> np.ndarray:
    return np.array([[float(getattr(e, name))] for e in effects])


def play_operator(previous: np.ndarray, value: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Backlash (play) hysteresis: the output follows the input only once it is more than
    half the width away; the loop is ``width`` wide."""
    half = 0.5 * width
    return np.minimum(np.maximum(previous, value - half), value + half)


class CommandPath:
    """PWM -> RC -> op-amp -> ITV input stage, per member and channel (see module docstring)."""

    def __init__(self, configs: Sequence[SimConfig], rngs: Sequence[np.random.Generator],
                 channels: int, step_s: float, *, pwm_frequency_hz: float) -> None:
        effects = [c.effects for c in configs]
        members = len(configs)
        tau_rc = _column(effects, 'pwm_filter_time_constant_s')
        self._rc_on = bool((tau_rc > 0.0).any())
        # exact discretisation of the RC at the command period (one command per step)
        self._rc_gain = np.where(tau_rc > 0.0, 1.0 - np.exp(-step_s / np.where(
            tau_rc > 0.0, tau_rc, 1.0)), 1.0)
        # the PWM frequency is the rig's (rig.yaml hardware.pwm_frequency_hz); the effect's
        # switch scales the ripple the RC formula gives (1: as computed, 0: none)
        scale = _column(effects, 'pwm_ripple_scale')
        frequency = np.where(scale > 0.0, float(pwm_frequency_hz), 0.0)
        tau_itv = np.array([[c.pneumatics.regulator_time_constant_s] for c in configs])
        # Peak ripple of an RC-filtered PWM at duty D: FS D (1 - D) / (2 f RC) (f RC >> 1).
        # A 5 ms step cannot carry a kHz tone: it enters at the step's Nyquist frequency with
        # the amplitude it has after the ITV's own lag at the PWM frequency.
        nyquist = 0.5 / step_s
        on = (frequency > 0.0) & (tau_rc > 0.0)
        lag = np.sqrt((1.0 + (2 * math.pi * nyquist * tau_itv) ** 2)
                      / (1.0 + (2 * math.pi * np.where(on, frequency, 1.0) * tau_itv) ** 2))
        self._ripple = np.where(on, scale / (2.0 * np.where(on, frequency, 1.0)
                                             * np.where(on, tau_rc, 1.0)) * lag, 0.0)
        self._ripple_on = bool(on.any())
        self._sign = 1.0
        linearity = _column(effects, 'itv_linearity_pa')
        # seeded bow per channel and regulator, in [-1, 1] of the datasheet amplitude
        shape = np.stack([rng.uniform(-1.0, 1.0, 2 * channels) for rng in rngs])
        self._bow_p = linearity * shape[:, :channels]
        self._bow_v = linearity * _VACUUM_SCALE * shape[:, channels:]
        self._linear_on = bool((linearity > 0.0).any())
        self._width_p = _column(effects, 'itv_hysteresis_pa')
        self._width_v = self._width_p * _VACUUM_SCALE
        self._play_on = bool((self._width_p > 0.0).any())
        self._min_p = np.array([[c.pneumatics.pressure_regulator_min_pa] for c in configs])
        self._min_v = np.array([[c.pneumatics.vacuum_regulator_min_pa] for c in configs])
        self._rc_p = np.zeros((members, channels))
        self._rc_v = np.zeros((members, channels))
        self._play_p = np.zeros((members, channels))
        self._play_v = np.zeros((members, channels))
        self.active = self._rc_on or self._linear_on or self._play_on

    def update(self, setpoint_pa: np.ndarray, setpoint_vac_pa: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        """The setpoints the ITVs' output stages act on, for one command (one step)."""
        p, v = setpoint_pa, setpoint_vac_pa
        if self._rc_on:
            self._rc_p = self._rc_p + self._rc_gain * (p - self._rc_p)
            self._rc_v = self._rc_v + self._rc_gain * (v - self._rc_v)
            p, v = self._rc_p, self._rc_v
            if self._ripple_on:
                duty_p = p / ITV_PRESSURE_FULL_SCALE_PA
                duty_v = -v / ITV_VACUUM_FULL_SCALE_PA
                self._sign = -self._sign
                p = p + self._sign * self._ripple * ITV_PRESSURE_FULL_SCALE_PA * duty_p * (
                    1.0 - duty_p)
                v = v - self._sign * self._ripple * ITV_VACUUM_FULL_SCALE_PA * duty_v * (
                    1.0 - duty_v)
        # what the ITV reads at its input decides the exhaust (below its lower end it vents),
        # before its own linearity error and hysteresis
        vent_p = p < self._min_p
        vent_v = v > self._min_v
        if self._linear_on:
            fraction_p = p / ITV_PRESSURE_FULL_SCALE_PA
            fraction_v = v / ITV_VACUUM_FULL_SCALE_PA
            p = p + self._bow_p * 4.0 * fraction_p * (1.0 - fraction_p)
            v = v + self._bow_v * 4.0 * fraction_v * (1.0 + fraction_v)
        if self._play_on:
            self._play_p = play_operator(self._play_p, p, self._width_p)
            self._play_v = play_operator(self._play_v, v, self._width_v)
            p, v = self._play_p, self._play_v
        # below its lower end an ITV exhausts (vents to 0), as the actuation rules say
        p = np.where(vent_p, 0.0, np.maximum(p, 0.0))
        v = np.where(vent_v, 0.0, np.minimum(v, 0.0))
        return p, v


class SlowMechanics:
    """Mullins softening and the rest fluctuation: parameter rows moved between steps."""

    def __init__(self, configs: Sequence[SimConfig], rngs: Sequence[np.random.Generator],
                 stiffness_n_per_m: np.ndarray, rest_force_n: np.ndarray) -> None:
        effects = [c.effects for c in configs]
        self._rngs = rngs
        self._k0 = stiffness_n_per_m.copy()          # (members, rispas)
        self._rest0 = rest_force_n.copy()
        self._softening = _column(effects, 'mullins_softening')
        self._travel_scale = _column(effects, 'mullins_travel_m')
        self._mullins_on = bool((self._softening > 0.0).any())
        self.travel_m = np.zeros_like(self._k0)
        self._force_sd = _column(effects, 'rest_fluctuation_force_n')
        self._force_tau = _column(effects, 'rest_fluctuation_time_s')
        self._fluctuation_on = bool((self._force_sd > 0.0).any())
        #: whether before_step writes the rest-force row afresh each step
        self.writes_rest_force = self._fluctuation_on
        self.fluctuation_n = np.zeros_like(self._k0)
        self._normals = np.empty((len(configs), 0))
        self._used = 0
        self.active = self._mullins_on or self._fluctuation_on

    def stiffness(self) -> np.ndarray:
        """k_i now: k0 (1 - m (1 - exp(-travel / L)))."""
        return self._k0 * (1.0 - self._softening * (1.0 - np.exp(-self.travel_m
                                                                  / self._travel_scale)))

    def before_step(self, rispa: np.ndarray, rows: tuple[int, int], h_s: float) -> None:
        """Write this step's stiffness and rest force into the plant rows (in place)."""
        stiffness_row, rest_row = rows
        if self._mullins_on:
            rispa[stiffness_row] = self.stiffness()
        if self._fluctuation_on:
            decay = np.exp(-h_s / self._force_tau)
            spread = self._force_sd * np.sqrt(1.0 - decay * decay)
            self.fluctuation_n = decay * self.fluctuation_n + spread * self._normal(
                self._k0.shape[1])
            rispa[rest_row] = self._rest0 + self.fluctuation_n

    def after_step(self, x_start: np.ndarray, x_end: np.ndarray) -> None:
        if self._mullins_on:
            self.travel_m = self.travel_m + np.abs(x_end - x_start)

    def _normal(self, count: int) -> np.ndarray:
        if self._used + count > self._normals.shape[1]:
            rest = self._normals[:, self._used:]
            fresh = np.stack([rng.standard_normal(count * _BLOCK_STEPS) for rng in self._rngs])
            self._normals = np.concatenate([rest, fresh], axis=1)
            self._used = 0
        out = self._normals[:, self._used:self._used + count]
        self._used += count
        return out


def switch_transient(chamber_pa: np.ndarray, new_line_pa: np.ndarray, fraction: np.ndarray,
                     switching: np.ndarray) -> np.ndarray:
    """The chamber pressure just after its solenoid switched: the valve's dead volume (a
    ``fraction`` of the chamber's) at the new line's pressure mixes in (isothermal)."""
    mixed = (chamber_pa + fraction * new_line_pa) / (1.0 + fraction)
    return np.where(switching, mixed, chamber_pa)
