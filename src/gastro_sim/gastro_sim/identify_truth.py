"""Plants with a known truth for ``identify``: the simulator's plant over the envelope (pure).

The truth is gastro_sim's plant, excited in-process by the exciter core as the lockstep graph
steps it, with the effects the identified model does not have switched off (Dahl friction, the
viscoelastic branch, coupling, the area's fall with extension, the solenoid's switching time):
each identified number then has one true value. What varies over the envelope
(docs/identification.md, DESIGN.md section 9): stiffness and damping (+-30 % of Table 3), the
regulator's dead time (0-30 ms) and the pneumatic lag (0.05-0.15 s, the regulator's plus the
chamber fill's time constants), and a sensor chain written here in metres, so that its truth is
known exactly: the sensed RiSPA's true position plus normal noise (sd 0.005-0.1 mm), rounded to
a quantization step (up to 0.02 mm), then the sensors node's Butterworth low-pass or none, as a
float32 (what ``sensor_msgs/Range`` carries). With ``disturbance=True`` also a random force on
every bellows (the rig-like plant's rest fluctuation, an Ornstein-Uhlenbeck force of sd
0.05-0.5 N, the README's plausible range, correlation time 0.3-2 s): the truth ``identify``'s
disturbance term is checked on.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from gastro_control.excitation import ExcitationPlan, Exciter
from gastro_control.identify import ChannelRecord
from gastro_description.rig import Rig, load_rig
from gastro_sim.config import SimConfig, load_sim_config
from gastro_sim.simulator import Simulator

__all__ = [
    'DISTURBANCE_ENVELOPE',
    'ENVELOPE',
    'EnvelopePlant',
    'SHORT_PLAN',
    'TruthRun',
    'draw_plant',
    'excite',
    'excite_simulator',
    'identifiable_rig',
    'pneumatic_dead_time_s',
    'sim_config',
]

#: the ranges the plants are drawn from (uniform)
ENVELOPE = {'noise_sd_m': (5e-6, 1e-4), 'quantization_m': (0.0, 2e-5),
            'dead_time_s': (0.0, 0.03), 'lag_s': (0.05, 0.15),
            'stiffness_scale': (0.7, 1.3), 'damping_scale': (0.7, 1.3)}
#: with ``draw_plant(..., disturbance=True)``: the random force on every RiSPA (uniform)
DISTURBANCE_ENVELOPE = {'disturbance_force_n': (0.05, 0.5), 'disturbance_time_s': (0.3, 2.0)}
#: a shorter excitation than the default plan (the steps, a 40 s chirp, 12 s of PRBS), with
#: 4 s at rest for the noise; levels on the PWM's 122 Pa grid (sim.yaml command_resolution_pa)
SHORT_PLAN = ExcitationPlan(settle_s=4.0, step_hold_s=4.0, chirp_start_hz=0.02, chirp_s=40.0,
                            prbs_s=12.0, step_pressure_pa=122.0 * 328,
                            step_vacuum_pa=-122.0 * 246)
#: the chamber fill's time constant per RiSPA (the rest of the lag is the regulator's; short:
#: the envelope's pneumatic path is a dead time and one lag)
FILL_TIME_CONSTANT_S = 0.002


@dataclass(frozen=True)
class EnvelopePlant:
    seed: int
    noise_sd_m: float
    quantization_m: float
    dead_time_s: float
    lag_s: float                 # regulator + fill of a single RiSPA
    stiffness_scale: float
    damping_scale: float
    sensor_filter_hz: float      # 0: none
    sensor_filter_order: int = 2
    #: the rest fluctuation on every RiSPA (sim.effects; 0 N: none)
    disturbance_force_n: float = 0.0
    disturbance_time_s: float = 1.0


def draw_plant(seed: int, *, sensor_filter_hz: float = 0.0,
               disturbance: bool = False) -> EnvelopePlant:
    """One plant drawn uniformly from :data:`ENVELOPE` (and, with ``disturbance``,
    :data:`DISTURBANCE_ENVELOPE`) with ``seed``."""
    rng = np.random.default_rng(seed + 1_000_003)
    values = {key: float(rng.uniform(*bounds)) for key, bounds in ENVELOPE.items()}
    if disturbance:
        values.update({key: float(rng.uniform(*bounds))
                       for key, bounds in DISTURBANCE_ENVELOPE.items()})
    return EnvelopePlant(seed=seed, sensor_filter_hz=sensor_filter_hz, **values)


def identifiable_rig() -> Rig:
    rig = load_rig()
    # The 3/2 valve switches at once: the identified model's one dead time describes it.
    return dataclasses.replace(rig, pneumatics=dataclasses.replace(
        rig.pneumatics, solenoid_switch_time_s=0.0))


def sim_config(plant: EnvelopePlant) -> SimConfig:
    config = load_sim_config()
    mechanics = dataclasses.replace(
        config.mechanics, friction_force_n=0.0, viscoelastic_ratio=0.0,
        coupling_stiffness_n_per_m=0.0, coupling_damping_ns_per_m=0.0, area_slope=0.0)
    pneumatics = dataclasses.replace(
        config.pneumatics, regulator_dead_time_s=plant.dead_time_s,
        regulator_time_constant_s=plant.lag_s - FILL_TIME_CONSTANT_S,
        fill_time_constant_s=FILL_TIME_CONSTANT_S)
    mismatch = dataclasses.replace(config.mismatch, stiffness_scale=plant.stiffness_scale,
                                   damping_scale=plant.damping_scale, area_scale=1.0)
    effects = dataclasses.replace(config.effects,
                                  rest_fluctuation_force_n=plant.disturbance_force_n,
                                  rest_fluctuation_time_s=plant.disturbance_time_s)
    return dataclasses.replace(config, mechanics=mechanics, pneumatics=pneumatics,
                               mismatch=mismatch, effects=effects, seed=plant.seed)


@dataclass(frozen=True)
class TruthRun:
    plant: EnvelopePlant
    records: dict[str, list[ChannelRecord]]
    truth: dict[str, dict[str, float]]     # channel -> key (rig-file form) -> true value

    def truth_for(self, channel: str, *, second_lag: bool) -> dict[str, float]:
        """The truth in the form the fit chose (with a second lag or without)."""
        truth = dict(self.truth[channel])
        if second_lag:
            truth['dead_time_s'] = truth['two_lag_dead_time_s']
            truth['lag_s'] = truth['two_lag_lag_s']
        else:
            truth['lag_product_s2'] = 0.0
        return truth


def excite(plant: EnvelopePlant, *, plan: ExcitationPlan = SHORT_PLAN,
           rig: Rig | None = None) -> TruthRun:
    """Run the exciter core on the plant; the records ``identify`` reads, and the truth."""
    rig = rig or identifiable_rig()
    config = sim_config(plant)
    exciter = Exciter(rig, plan)
    sim = Simulator(rig, config)
    dt = config.step_s
    steps = int(round(plan.duration_s(len(rig.channels)) / dt))
    channels = len(rig.channels)
    rng = np.random.default_rng(plant.seed + 77)
    sos = (signal.butter(plant.sensor_filter_order, plant.sensor_filter_hz, btype='lowpass',
                         fs=1.0 / dt, output='sos') if plant.sensor_filter_hz > 0.0 else None)
    zi = None
    command = np.zeros((steps, channels))
    measured = np.zeros_like(command)
    clean = np.zeros_like(command)      # the same chain without noise and quantization
    for k in range(steps):
        true_m, _ = sim.true_positions()
        reading = true_m + plant.noise_sd_m * rng.standard_normal(channels)
        if plant.quantization_m > 0.0:
            reading = np.round(reading / plant.quantization_m) * plant.quantization_m
        both = np.concatenate([reading, true_m])
        if sos is not None:
            if zi is None:
                zi = signal.sosfilt_zi(sos)[:, :, None] * both[None, None, :]
            # one sample of every channel through its filter
            filtered, zi = signal.sosfilt(sos, both[None, :], axis=0, zi=zi)
            both = filtered[0]
        y = both[:channels].astype(np.float32).astype(float)
        out = exciter.update(sim.t_s, dt, y)
        command[k] = out.pressure_cmd_pa + out.vacuum_cmd_pa
        measured[k] = y
        clean[k] = both[channels:]
        sim.command(sim.t_s, out.pressure_cmd_pa, out.vacuum_cmd_pa)
        sim.advance(sim.t_s, dt)
    records = {name: [ChannelRecord(name, dt, command[:, j], measured[:, j],
                                    source=f'envelope plant seed {plant.seed}')]
               for j, name in enumerate(rig.channel_names)}
    dead = pneumatic_dead_time_s(rig, config)
    truth = {name: _truth(rig, sim, config, name) for name in rig.channel_names}
    for j, name in enumerate(rig.channel_names):
        # the one-lag form's dead time; the two-lag form's is the regulator's (see _truth)
        truth[name]['dead_time_s'] = float(dead[j])
    for j, name in enumerate(rig.channel_names):
        # the published noise: what the readings differ by from the noise-free chain's
        truth[name]['noise_sd_m'] = float(np.std(measured[:, j] - clean[:, j]))
        truth[name]['quantization_m'] = (plant.quantization_m if plant.sensor_filter_hz == 0.0
                                         else 0.0)
    return TruthRun(plant, records, truth)


def pneumatic_dead_time_s(rig: Rig, config: SimConfig) -> np.ndarray:
    """Per channel, the true pneumatic path's dead time in the identified model's terms.

    The identified path is a dead time and one lag; the simulator's is the regulator's dead
    time and lag, then the chamber's fill (a second, short lag) and its own command timing
    within a step. Their dead time is the one of the dead time + one lag (the regulator's)
    that crosses half the step at the same time: t50 - tau ln 2, from a 40 kPa step of the
    true chamber pressure.
    """
    sim = Simulator(rig, config)
    dt = config.step_s
    tau = config.pneumatics.regulator_time_constant_s
    before = 4
    steps = before + int(math.ceil((config.pneumatics.regulator_dead_time_s + 3.0 * tau
                                    + 0.1) / dt))
    channels = len(rig.channels)
    chamber = np.zeros((steps, channels))
    for k in range(steps):
        chamber[k] = sim.true_positions()[1]
        level = np.full(channels, 40000.0) if k >= before else np.zeros(channels)
        sim.command(sim.t_s, level, np.zeros(channels))
        sim.advance(sim.t_s, dt)
    t = (np.arange(steps) - before) * dt
    out = np.zeros(channels)
    for j in range(channels):
        fraction = chamber[:, j] / 40000.0
        above = int(np.flatnonzero(fraction >= 0.5)[0])
        t50 = np.interp(0.5, fraction[above - 1:above + 1], t[above - 1:above + 1])
        out[j] = t50 - tau * math.log(2.0)
    return out


def _truth(rig: Rig, sim: Simulator, config: SimConfig, name: str) -> dict[str, float]:
    p = sim.params
    pneumatics = config.pneumatics
    channel = rig.channel(name)
    i = channel.sensed_rispa - 1
    k_total = p.stiffness_n_per_m[i] + p.conduit_stiffness_n_per_m[i]
    scale = channel.effective_area_m2 / p.area0_m2[i]
    fill = pneumatics.fill_time_constant_s * len(channel.rispas)
    return {
        'k_t_n_per_m': float(scale * k_total),
        'c_t_ns_per_m': float(scale * p.damping_ns_per_m[i]),
        # in the form identify chose: a dead time and one lag (the regulator's; the short fill
        # counts in the dead time, see pneumatic_dead_time_s; filled in by excite) ...
        'lag_s': float(pneumatics.regulator_time_constant_s),
        # ... or, when it kept a second lag, the regulator's dead time, the two lags' sum and
        # product
        'two_lag_dead_time_s': float(pneumatics.regulator_dead_time_s),
        'two_lag_lag_s': float(pneumatics.regulator_time_constant_s + fill),
        'lag_product_s2': float(pneumatics.regulator_time_constant_s * fill),
        # the rest fluctuation's force on the sensed RiSPA, against the channel's area as k_t
        'disturbance_force_sd_n': float(scale * config.effects.rest_fluctuation_force_n),
        'disturbance_time_s': float(config.effects.rest_fluctuation_time_s),
    }


def excite_simulator(rig: Rig, config: SimConfig, *, plan: ExcitationPlan = SHORT_PLAN
                     ) -> dict[str, list[ChannelRecord]]:
    """The exciter core on the simulator as it is (its own sensor chain: the readings the
    lockstep graph would publish, float32): the records ``identify`` reads; no truth."""
    exciter = Exciter(rig, plan)
    sim = Simulator(rig, config)
    dt = config.step_s
    steps = int(round(plan.duration_s(len(rig.channels)) / dt))
    command = np.zeros((steps, len(rig.channels)))
    measured = np.zeros_like(command)
    for k in range(steps):
        y, _available = sim.wire_positions()
        out = exciter.update(sim.t_s, dt, y)
        command[k] = out.pressure_cmd_pa + out.vacuum_cmd_pa
        measured[k] = y
        sim.command(sim.t_s, out.pressure_cmd_pa, out.vacuum_cmd_pa)
        sim.advance(sim.t_s, dt)
    return {name: [ChannelRecord(name, dt, command[:, j], measured[:, j],
                                 source=f'simulator seed {config.seed}')]
            for j, name in enumerate(rig.channel_names)}
