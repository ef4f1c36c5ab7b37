"""Health monitor that knows the plant and measures its sensor (pure, no rclpy).

The design, its derivation and its stated false-alarm rate are in docs/health.md; in short:

Each channel's bellows obeys the rig's model ``c_t r_dot + F_spring(r) = A(r) p`` (Table 3 and
the rig's bellows statics: stiffening and effective area toward the stop), with r the
displacement from neutral and p the chamber's gauge pressure, which follows the command through
the pneumatics' first-order lag (``pressure_time_constant_s``, or the identified lag + dead time
when the rig file has them). Every :data:`HOP_S` the monitor fits a line, on the measurements'
own sample times (a late tick or a repeated sample moves nothing), to the last ``window_s`` of
each channel's fresh measurements and computes:

* the **force residual** ``d = c_t r_dot + F_spring(r_mean) - A p_mean`` (N per bellows) against
  what the model's stated uncertainty explains: ``u (c_t |r_dot| + |F_spring|)`` (u =
  ``model_force_uncertainty``: stiffness, damping, food) ``+ u_A A |p|`` (``area_uncertainty``)
  ``+ A dtau |p_dot|`` (a lag wrong by ``lag_uncertainty_s``)
  ``+ F_0`` (``unmodelled_force_n``) ``+ z sd`` (the residual's sd from the measured noise);
* the **noise level**: the median absolute deviation (scaled to an sd) of the high-pass residual
  ``r_k - interpolation of r_{k-L}, r_{k+L}`` at the samples' own times (L = :data:`NOISE_LAG_S`),
  normalised to the sd of one reading. It is measured, never assumed: a slow, robust tracker
  (:class:`NoiseTracker`, the 90th percentile of the windows' figures in log steps a fault cannot
  move by more than ~4 % a second) starts from the rig file's measured noise or, without one,
  from the first :data:`ACQUIRE_S` of data; it never goes below quantization / sqrt(12);
* **no variation**: every fresh sample of the window the same float32.

Findings are of two kinds. **Dangers** latch and, with the reaction ``hold``, hold the channel at
0 Pa / 0 Pa (its neutral) until the operator clears them (:meth:`HealthMonitor.reset`; the node's
``~/reset_health`` service, the console's "reset health"); **notices** are reported while they
last, adapted to (the danger checks use the larger of the tracked and the current noise), and
never hold:

=============== ========= ===============================================================
finding         kind      condition (confirmed over :data:`CONFIRM_S` in a row)
=============== ========= ===============================================================
stuck_sensor    danger    no variation while the commands asked for a visible move
no_response     danger    short of the commanded force beyond the bound and the bellows shows
                          less than ``no_response_fraction`` of it, no force, or stands still
leak            danger    short of the commanded force beyond the bound, but responding
runaway         danger    more force than commanded beyond the bound, moving the way it
                          pushes (a regulator passing its supply, a line stuck open); or,
                          on 0.2 s sub-windows every 0.05 s, a bellows moving toward a stop
                          faster than any force the commands' pressure envelope allows
                          (:mod:`gastro_control.runaway`; two disjoint sub-windows confirm)
noise_burst     notice    noise level > :data:`NOISE_BURST_RATIO` x the tracked noise
command_chatter notice    the commands switch lines :data:`CHATTER_FLIPS` times in a window
                          (a law amplifying noise): the force checks cannot judge it
model_mismatch  notice    the force residual uses :data:`MISMATCH_RATIO` of its bound or more:
                          the plant is far from the model (the laws' gains are lowered,
                          :mod:`gastro_control.adaptation`)
contact         notice    a short finding (no response, leak) that a ring pressing on the
                          contents explains (:mod:`gastro_control.contact_gate`)
=============== ========= ===============================================================

The bound's k, c, area and lag terms are per channel (:mod:`gastro_control.model_bounds`): the
envelope's without identified intervals, narrower or wider with the rig file's ``ci95``.

The reaction is one of :data:`REACTIONS`: ``report`` (flag only), ``hold`` (hold the channels
with a danger, the default), ``stop`` (a danger on any channel holds every channel).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from gastro_control.adaptation import GainAdaptation, scaled_config
from gastro_control.contact_gate import ContactGate
from gastro_control.model_bounds import ModelIntervals, PressureEnvelope, model_intervals
from gastro_control.response_model import ResponseModel
from gastro_control.runaway import STEP_S as RUNAWAY_STEP_S
from gastro_control.runaway import RunawayCheck
from gastro_description.rig import Rig
from gastro_description.signals import ChannelCommands, ReferenceSample

__all__ = [
    'ACQUIRE_S',
    'CLEAR_TEXT',
    'CONFIRM_S',
    'DANGERS',
    'FAULTS',
    'FAULT_TEXT',
    'HOP_S',
    'MISMATCH_RATIO',
    'NOISE_BURST_RATIO',
    'NOISE_LAG_S',
    'NOTICES',
    'REACTIONS',
    'ChannelHealth',
    'HealthMonitor',
    'HealthSettingsError',
    'MonitoredController',
    'NoiseTracker',
    'first_flags',
    'high_pass_noise_sd',
]

DANGERS = ('stuck_sensor', 'no_response', 'leak', 'runaway')
NOTICES = ('noise_burst', 'command_chatter', 'model_mismatch', 'contact')
FAULTS = DANGERS + NOTICES
#: the stable text each finding's /diagnostics message starts with
FAULT_TEXT = {
    'stuck_sensor': 'stuck sensor',
    'noise_burst': 'noise burst',
    'no_response': 'no response to pressure',
    'leak': 'leak',
    'runaway': 'runaway',
    'command_chatter': 'commands chatter between the lines',
    'model_mismatch': 'model mismatch',
    'contact': 'contact',
}
#: what the operator does about a held channel (the /diagnostics text and the console say it)
CLEAR_TEXT = {
    'stuck_sensor': 'check the sensor and its cable, then reset health',
    'no_response': 'check the regulators, the supply and the line, then reset health',
    'leak': 'check the line and the bellows for a leak, then reset health',
    'runaway': 'check the regulator (it may pass its supply) and the line, then reset health',
    'noise_burst': 'reported only; the monitor adapts (check the sensor if it persists)',
    'command_chatter': ('reported only: the law amplifies the sensor noise; lower its gains or '
                        'filter the readings more (measure the noise with identify, tune)'),
    'model_mismatch': ('reported only: the plant is far from the model (the laws\' gains are '
                       'lowered while it lasts); identify the rig and tune'),
    'contact': 'reported only: the ring presses on the contents (docs/contact.md)',
}
REACTIONS = ('report', 'hold', 'stop')
#: the monitor evaluates the last ``window_s`` of data this often
HOP_S = 0.25
#: how long each finding must hold, hop after hop, before it is raised (the detection-time
#: budgets: stuck sensor 2 s, no response or leak 3 s, runaway 1 s, each including the window)
CONFIRM_S = {'stuck_sensor': 0.75, 'no_response': 1.0, 'leak': 1.0, 'runaway': 0.5,
             'noise_burst': 1.0, 'command_chatter': 2.0, 'model_mismatch': 3.0,
             'contact': 0.5}
#: a window whose force residual uses this much of what the model explains (|d| / bound) is a
#: model mismatch (a notice: the plant is far from the model, inside what a healthy one can be)
MISMATCH_RATIO = 0.75
#: line switches within one window that make it chatter (a healthy law switches lines at the
#: wave's turning points: twice in 20 s)
CHATTER_FLIPS = 4
#: a notice clears after this long without it
NOTICE_CLEAR_S = 2.0
#: lag of the noise statistic's high-pass residual: beyond most of the 10 Hz filter's memory,
#: short enough that the wave's own curvature stays far below the noise (0.5 um at 20 ms)
NOISE_LAG_S = 0.02
#: start-up: the noise is acquired (largest window figure) over this long before it is tracked
ACQUIRE_S = 2.0
#: a window's noise beyond this many times the tracked figure is a noise burst (notice)
NOISE_BURST_RATIO = 6.0
#: the tracker's log step per window (up by 0.9 of it, down by 0.1: the 90th percentile)
TRACKER_STEP = 0.04
#: the fraction of a window's steps that are exact repeats beyond which the reading is taken as
#: quantized (white noise in float32 repeats with probability ~1e-7 a step)
QUANTIZED_REPEATS = 0.2
#: the median absolute deviation of a normal variable times this is its sd
_MAD_TO_SD = 1.4826
#: how long a measured reading age (a loaded computer) widens the pressure envelope's delay
DELAY_MEMORY_S = 10.0
#: the order a channel's dangers are named in when several hold at once: a runaway first (the
#: most specific: more force than the commands can give, a leak or a dead line gives less)
_DANGER_ORDER = ('runaway', 'stuck_sensor', 'no_response', 'leak')
#: ticks per closed-form run of the pressure lag (the decay's product stays far from underflow)
_LAG_RUN = 64


class HealthSettingsError(ValueError):
    """A reaction or option of the health monitor that is not one it knows."""


@dataclass(frozen=True)
class ChannelHealth:
    """One channel's finding: ``fault`` is '' while healthy; ``detail`` holds the figures at
    detection (frozen, so the /diagnostics text does not change with live values)."""

    fault: str = ''
    since_s: float = math.nan
    detail: str = ''

    @property
    def danger(self) -> bool:
        return self.fault in DANGERS

    @property
    def text(self) -> str:
        return f'{FAULT_TEXT[self.fault]}: {self.detail}' if self.fault else 'ok'

    @property
    def clear_text(self) -> str:
        return CLEAR_TEXT.get(self.fault, '')


def high_pass_noise_sd(t_s: np.ndarray, r: np.ndarray, fresh: np.ndarray,
                       lag: int) -> np.ndarray:
    """Per column, the sd of one reading from the median absolute deviation of the residual
    ``r_k - (r_{k-L} (s_{k+L} - s_k) + r_{k+L} (s_k - s_{k-L})) / (s_{k+L} - s_{k-L})``.

    ``t_s``: (n, C) sample times; a residual with a non-fresh sample is left out. For white
    noise of sd s the residual's sd is ``s sqrt(1 + w_-^2 + w_+^2)`` (the interpolation
    weights), so it is divided by that: exact for any spacing. NaN where too few residuals.
    """
    n = r.shape[0]
    if n <= 2 * lag:
        return np.full(r.shape[1], np.nan)
    s0, s1, s2 = t_s[:-2 * lag], t_s[lag:-lag], t_s[2 * lag:]
    span = s2 - s0
    ok = fresh[:-2 * lag] & fresh[lag:-lag] & fresh[2 * lag:] & (span > 0.0)
    with np.errstate(invalid='ignore', divide='ignore'):
        w_minus = np.where(ok, (s2 - s1) / span, 0.5)
        w_plus = 1.0 - w_minus
        residual = (r[lag:-lag] - w_minus * r[:-2 * lag] - w_plus * r[2 * lag:]) / np.sqrt(
            1.0 + w_minus ** 2 + w_plus ** 2)
    return _MAD_TO_SD * _column_medians(np.abs(residual), ok, least=8)


def _line_flips(commanded: np.ndarray, least_pa: np.ndarray) -> np.ndarray:
    """Per column, how often the commands switch between the pressure and the vacuum line
    with at least ``least_pa`` on each side (a small command either way, e.g. around neutral,
    does not count, nor a 0 between them)."""
    sign = np.where(commanded > least_pa, 1.0, np.where(commanded < -least_pa, -1.0, 0.0))
    rows = np.arange(len(sign))[:, None]
    last = np.maximum.accumulate(np.where(sign != 0.0, rows, 0), axis=0)
    held = np.take_along_axis(sign, last, axis=0)
    return ((held[1:] * held[:-1]) < 0.0).sum(axis=0)


def _column_medians(values: np.ndarray, use: np.ndarray, *, least: int) -> np.ndarray:
    """Per column, the median of the used values (NaN with fewer than ``least``)."""
    count = use.sum(axis=0)
    ordered = np.sort(np.where(use, values, np.inf), axis=0)
    low = np.take_along_axis(ordered, np.maximum((count - 1) // 2, 0)[None, :], axis=0)[0]
    high = np.take_along_axis(ordered, np.maximum(count // 2, 0)[None, :], axis=0)[0]
    return np.where(count >= least, 0.5 * (low + high), np.nan)


class NoiseTracker:
    """Each channel's noise sd, measured: acquired over the first :data:`ACQUIRE_S`, then the
    90th percentile of the windows' figures tracked in log steps of :data:`TRACKER_STEP` (up by
    0.9 of a step when a window is above, down by 0.1 when below), so a fault moves it by at most
    ~4 % a second and a real change of the sensor is followed within minutes.
    """

    def __init__(self, initial_m: np.ndarray, floor_m: np.ndarray) -> None:
        self.floor_m = np.asarray(floor_m, dtype=float)
        self._initial = np.asarray(initial_m, dtype=float)
        self._log = np.where(np.isfinite(self._initial) & (self._initial > 0.0),
                             np.log(np.maximum(self._initial, 1e-12)), np.nan)
        self._acquired_s = np.zeros_like(self.floor_m)

    @property
    def acquired(self) -> np.ndarray:
        return self._acquired_s >= ACQUIRE_S - 1e-9

    @property
    def sd_m(self) -> np.ndarray:
        """The tracked sd, never below the floor (quantization / sqrt(12)); NaN before any."""
        return np.maximum(np.exp(self._log), self.floor_m)

    def update(self, window_sd_m: np.ndarray, use: np.ndarray, hop_s: float) -> None:
        """Take one window's figures where ``use`` (no finding on the channel)."""
        figure = np.maximum(window_sd_m, self.floor_m)
        use = use & np.isfinite(figure) & (figure > 0.0)
        log_figure = np.log(np.where(use, figure, 1.0))
        acquiring = use & ~self.acquired
        # acquisition: the largest figure seen (and the rig file's, when it gives one)
        self._log = np.where(acquiring, np.fmax(self._log, log_figure), self._log)
        self._acquired_s = np.where(acquiring, self._acquired_s + hop_s, self._acquired_s)
        tracking = use & ~acquiring & np.isfinite(self._log)
        step = np.where(log_figure > self._log, 0.9 * TRACKER_STEP, -0.1 * TRACKER_STEP)
        self._log = np.where(tracking, self._log + step, self._log)


@dataclass
class _Streaks:
    """Per finding, how long it has held hop after hop, per channel (s)."""

    held_s: dict[str, np.ndarray]
    notice_quiet_s: np.ndarray


class HealthMonitor:
    """Per-channel fault detection from measurements and the commands sent (see module doc)."""

    def __init__(self, rig: Rig, *, reaction: str = 'hold', contact_gate: bool = True) -> None:
        self.set_reaction(reaction)
        self.channel_names = rig.channel_names
        s = self.settings = rig.health
        #: tells a ring pressing on the contents from no response or a leak (None: off)
        self.contact = ContactGate(rig, window_s=s.window_s) if contact_gate else None
        self._contact_judgement = None
        count = len(self.channel_names)
        self.neutral_m = rig.course.neutral_m
        self.span_m = rig.course.max_m - rig.course.neutral_m
        self.area_slope = rig.bellows.area_slope
        self.limit_m = rig.limits.displacement_interlock_m - rig.course.neutral_m
        identified = [channel.identified for channel in rig.channels]
        self.stiffening = np.array([m.stiffening if m is not None else rig.bellows.stiffening
                                    for m in identified])
        self.k_n_per_m = np.array([m.k_t_n_per_m if m is not None else rig.rispa.k_t_n_per_m
                                   for m in identified])
        self.c_ns_per_m = np.array([m.c_t_ns_per_m if m is not None else rig.rispa.c_t_ns_per_m
                                    for m in identified])
        self.lag_s = np.array([m.lag_s + m.dead_time_s if m is not None
                               else s.pressure_time_constant_s for m in identified])
        self.lag_s = np.maximum(self.lag_s, 1e-3)
        self.area_m2 = np.array([channel.effective_area_m2 for channel in rig.channels])
        #: how well each channel's model is known (the identified 95 % intervals, else the
        #: envelope): the force bound's u_k, u_c and lag error per channel
        self.intervals: ModelIntervals = model_intervals(rig)
        self.u_k, self.u_c = self.intervals.force_uncertainty(s.model_force_uncertainty)
        self.lag_uncertainty_s = self.intervals.lag_uncertainty_s
        self._envelope = PressureEnvelope(self.intervals.lag_max_s, self.intervals.delay_max_s,
                                          low_pa=rig.limits.vacuum_min_pa,
                                          high_pa=rig.limits.pressure_max_pa)
        self.runaway = RunawayCheck(
            k_n_per_m=self.k_n_per_m, c_ns_per_m=self.c_ns_per_m, stiffening=self.stiffening,
            span_m=self.span_m, area_m2=self.area_m2, area_slope=self.area_slope,
            intervals=self.intervals, u_k=self.u_k, u_c=self.u_c,
            area_uncertainty=self.intervals.area_uncertainty,
            unmodelled_force_n=s.unmodelled_force_n,
            threshold_sigma=s.threshold_sigma)
        #: each channel's own healthy response, learned on line: a shortfall against it is a
        #: leak or no response even where the envelope's bound covers it (response_model)
        self.response = ResponseModel(count, hop_s=HOP_S, threshold_sigma=s.threshold_sigma,
                                      prior_spread=s.model_force_uncertainty,
                                      prior_offset_n=s.unmodelled_force_n)
        measured_noise = np.array([m.noise_sd_m if m is not None else math.nan
                                   for m in identified])
        quantization = np.array([m.quantization_m if m is not None else math.nan
                                 for m in identified])
        self.noise_measured = np.isfinite(measured_noise)
        self.quantization_m = np.where(np.isfinite(quantization), quantization, 0.0)
        #: without a measured figure the danger checks never assume less noise than this
        self.assumed_noise_m = np.where(self.noise_measured, 0.0, s.unmeasured_noise_m)
        self.noise = NoiseTracker(measured_noise,
                                  np.maximum(self.quantization_m / math.sqrt(12.0), 1e-9))
        #: the one WARN a rig file without measured noise gets (None when every channel has it)
        self.calibration_note: str | None = None
        if not self.noise_measured.all():
            missing = [n for n, ok in zip(self.channel_names, self.noise_measured) if not ok]
            self.calibration_note = (
                f'{rig.source}: no measured sensor noise for {len(missing)} of {count} channels '
                f'({", ".join(missing[:3])}{", ..." if len(missing) > 3 else ""}): the health '
                f'checks measure it on line and assume at least '
                f'{s.unmeasured_noise_m * 1e3:.3f} mm sd. To calibrate, record a run with '
                'the exciter and run `ros2 run gastro_control identify`, which writes '
                'noise_sd_m and quantization_m into the rig file')
        self._p_lag = np.zeros(count)
        self._last_t: float | None = None
        self._last_eval_t: float | None = None
        self._last_runaway_t: float | None = None
        #: the noise the danger checks took at the last hop, and its correlation (samples):
        #: the runaway check between hops uses them
        self._danger_noise: np.ndarray | None = None
        self._noise_lag = 1
        self._delay_peak = 0.0
        self._delay_t: float | None = None
        self._last_sample = np.full(count, -np.inf)
        self._chunks: list[tuple[np.ndarray, ...]] = []
        self._streaks = self._new_streaks()
        self.flags: list[ChannelHealth] = [ChannelHealth()] * count
        self.notices: list[ChannelHealth] = [ChannelHealth()] * count
        #: (t_s, channel, finding) of every danger and notice raised, in order
        self.events: list[tuple[float, str, str]] = []
        #: the last window's noise figure per channel (m), for /diagnostics
        self.window_noise_m = np.full(count, np.nan)
        #: the largest |force residual| / bound seen per channel (how close to a finding)
        self.residual_peak = np.zeros(count)
        # the fraction of a static reply the slowest, stiffest plausible bellows makes within
        # one window: stiffness and damping off by model_force_uncertainty, the area by
        # area_uncertainty (the stuck-sensor check asks for a move it must show)
        u = s.model_force_uncertainty
        slowest_s = self.c_ns_per_m * (1.0 + u) / (self.k_n_per_m * max(1.0 - u, 0.05))
        self._slowest_reply = ((1.0 - u) / (1.0 + u) * (1.0 - s.area_uncertainty)
                               * (1.0 - np.exp(-s.window_s / slowest_s)))

    def _new_streaks(self) -> _Streaks:
        count = len(self.channel_names)
        return _Streaks({name: np.zeros(count) for name in FAULTS}, np.zeros(count))

    # -- control ----------------------------------------------------------------------------
    def set_reaction(self, reaction: str) -> None:
        if reaction not in REACTIONS:
            raise HealthSettingsError(
                f'health reaction must be one of {", ".join(REACTIONS)}, got {reaction!r}')
        self.reaction = reaction

    def reset(self) -> list[str]:
        """Clear every latched danger (the operator has looked at the rig); the measured noise
        is kept. Returns the channels that were flagged."""
        count = len(self.channel_names)
        cleared = [name for name, flag in zip(self.channel_names, self.flags) if flag.fault]
        self.flags = [ChannelHealth()] * count
        self.notices = [ChannelHealth()] * count
        self._streaks = self._new_streaks()
        self._chunks = []
        self._last_eval_t = None
        self._last_runaway_t = None
        self.runaway.reset()
        self.response.reset()
        return cleared

    @property
    def flagged(self) -> np.ndarray:
        return np.array([bool(flag.fault) for flag in self.flags])

    @property
    def noise_sd_m(self) -> np.ndarray:
        """Each channel's measured noise sd (m): tracked, never below quantization/sqrt(12)."""
        return self.noise.sd_m

    def held(self) -> np.ndarray:
        """Channels whose commands the reaction zeroes (dangers only)."""
        flagged = self.flagged
        if self.reaction == 'report':
            return np.zeros_like(flagged)
        if self.reaction == 'stop':
            return np.full_like(flagged, flagged.any())
        return flagged

    def gate(self, commands: ChannelCommands) -> ChannelCommands:
        """``commands`` with the held channels at 0 Pa / 0 Pa (their neutral)."""
        held = self.held()
        if not held.any():
            return commands
        return replace(commands,
                       force_n=np.where(held, 0.0, commands.force_n),
                       pressure_cmd_pa=np.where(held, 0.0, commands.pressure_cmd_pa),
                       vacuum_cmd_pa=np.where(held, 0.0, commands.vacuum_cmd_pa))

    # -- observation ------------------------------------------------------------------------
    def observe(self, t_s: float, measured_m: np.ndarray, pressure_cmd_pa: np.ndarray,
                vacuum_cmd_pa: np.ndarray, *,
                sample_times_s: np.ndarray | None = None) -> list[tuple[str, ChannelHealth]]:
        """Take one tick: the measurement (sampled at ``sample_times_s``, default ``t_s``) and
        the commands sent at ``t_s``. Returns the findings raised by this tick.

        The same steps as :meth:`observe_block` for one tick, without its array set-up (this
        runs at the control rate in the controller node)."""
        t_s = float(t_s)
        measured = np.asarray(measured_m, dtype=float)
        commanded = np.asarray(pressure_cmd_pa, dtype=float) + vacuum_cmd_pa
        commanded = np.where(np.isfinite(commanded), commanded, 0.0)
        stamps = (np.full(measured.shape, t_s) if sample_times_s is None
                  else np.asarray(sample_times_s, dtype=float))
        if self._last_t is None:
            self._p_lag = commanded.copy()
        elif t_s > self._last_t:
            decay = np.exp(-(t_s - self._last_t) / self.lag_s)
            self._p_lag = commanded + (self._p_lag - commanded) * decay
        self._last_t = t_s
        if self.contact is not None:
            self.contact.observe(t_s, commanded, measured)
        high, low = self._envelope.update(np.array([t_s]), commanded[None, :],
                                          extra_delay_s=self._transport_delay(
                                              np.array([t_s]), stamps[None, :]))
        finite = np.isfinite(measured) & np.isfinite(stamps)
        fresh = finite & (stamps > self._last_sample)
        self._last_sample = np.where(fresh, stamps, self._last_sample)
        self._chunks.append((np.array([t_s]), stamps[None, :], measured[None, :],
                             self._p_lag[None, :], fresh[None, :], commanded[None, :],
                             high, low))
        if self._last_eval_t is None:
            self._last_eval_t = self._last_runaway_t = t_s
        if t_s >= self._last_eval_t + HOP_S - 1e-9:
            self._last_eval_t = self._last_runaway_t = t_s
            return self._evaluate_window(t_s)
        if t_s >= self._last_runaway_t + RUNAWAY_STEP_S - 1e-9:
            self._last_runaway_t = t_s
            return self._runaway_step(t_s)
        return []

    def observe_block(self, t_s: np.ndarray, measured_m: np.ndarray, pressure_cmd_pa: np.ndarray,
                      vacuum_cmd_pa: np.ndarray, *, sample_times_s: np.ndarray | None = None
                      ) -> list[tuple[str, ChannelHealth]]:
        """:meth:`observe` for n ticks at once (arrays (n, channels)): the same numbers as n
        calls (the batch runs and the false-alarm benchmark scan recorded runs with it)."""
        t = np.asarray(t_s, dtype=float)
        measured = np.asarray(measured_m, dtype=float)
        commanded = (np.asarray(pressure_cmd_pa, dtype=float)
                     + np.asarray(vacuum_cmd_pa, dtype=float))
        commanded = np.where(np.isfinite(commanded), commanded, 0.0)
        stamps = (np.broadcast_to(t[:, None], measured.shape) if sample_times_s is None
                  else np.asarray(sample_times_s, dtype=float))
        if len(t) == 0:
            return []
        if self._last_t is None:
            self._p_lag = commanded[0].copy()
            self._last_t = float(t[0])
        # the chamber pressure lags the command: exact first-order steps over the measured dt
        previous_t = np.concatenate(([self._last_t], t[:-1]))
        decay = np.exp(-np.maximum(t - previous_t, 0.0)[:, None] / self.lag_s)
        p_lag = self._lagged(commanded, decay)
        high, low = self._envelope.update(t, commanded,
                                          extra_delay_s=self._transport_delay(t, stamps))
        self._last_t = float(t[-1])
        if self.contact is not None:
            for row in range(len(t)):
                self.contact.observe(float(t[row]), commanded[row], measured[row])
        # a sample counts once (a late tick re-reads the one it had): fresh while its stamp is
        # later than every stamp before it
        finite = np.isfinite(measured) & np.isfinite(stamps)
        latest = np.maximum.accumulate(np.vstack((self._last_sample[None, :], np.where(
            finite, stamps, -np.inf))), axis=0)
        fresh = finite & (stamps > latest[:-1])
        self._last_sample = latest[-1]
        if self._last_eval_t is None:
            self._last_eval_t = self._last_runaway_t = float(t[0])
        raised: list[tuple[str, ChannelHealth]] = []
        start = 0
        while start < len(t):
            hop_due = self._last_eval_t + HOP_S - 1e-9
            due = min(hop_due, self._last_runaway_t + RUNAWAY_STEP_S - 1e-9)
            # the first tick at or past the next evaluation time (a hop, or the runaway's step)
            stop = int(np.searchsorted(t[start:], due, side='left')) + start
            if stop >= len(t):
                self._chunks.append((t[start:], stamps[start:], measured[start:],
                                     p_lag[start:], fresh[start:], commanded[start:],
                                     high[start:], low[start:]))
                break
            self._chunks.append((t[start:stop + 1], stamps[start:stop + 1],
                                 measured[start:stop + 1], p_lag[start:stop + 1],
                                 fresh[start:stop + 1], commanded[start:stop + 1],
                                 high[start:stop + 1], low[start:stop + 1]))
            t_stop = float(t[stop])
            self._last_runaway_t = t_stop
            if t_stop >= hop_due:
                self._last_eval_t = t_stop
                raised += self._evaluate_window(t_stop)
            else:
                raised += self._runaway_step(t_stop)
            start = stop + 1
        return raised

    def _transport_delay(self, t: np.ndarray, stamps: np.ndarray) -> np.ndarray:
        """Per tick, the largest age of a reading (tick time - its stamp) seen over the last
        ~:data:`DELAY_MEMORY_S` (a decaying peak): a loaded computer delays the commands on
        their way to the regulators about as much as the readings on theirs, and the pressure
        envelope must allow it (the readings' age is measured, the commands' is not)."""
        with np.errstate(invalid='ignore'):
            age = np.nanmax(np.where(np.isfinite(stamps), t[:, None] - stamps, np.nan), axis=1)
        age = np.where(np.isfinite(age), np.clip(age, 0.0, 1.0), 0.0)
        out = np.empty(len(t))
        peak, last = self._delay_peak, self._delay_t
        for k in range(len(t)):
            if last is not None and t[k] > last:
                peak *= math.exp(-(t[k] - last) / DELAY_MEMORY_S)
            peak = max(peak, float(age[k]))
            last = float(t[k]) if last is None else max(last, float(t[k]))
            out[k] = peak
        self._delay_peak, self._delay_t = peak, last
        return out

    def _lagged(self, commanded: np.ndarray, decay: np.ndarray) -> np.ndarray:
        """``p_k = d_k p_k-1 + (1 - d_k) c_k`` for every tick, in runs of :data:`_LAG_RUN`
        (closed form with cumulative products: the recursion's numbers to rounding)."""
        out = np.empty_like(commanded)
        previous = self._p_lag
        # a run's product of decays stays above e^-100 (no underflow, whatever the lag and dt)
        steepest = float(-np.log(np.maximum(decay.min(initial=1.0), 1e-300)))
        run = max(1, min(_LAG_RUN, int(100.0 / max(steepest, 1e-12))))
        for start in range(0, len(commanded), run):
            d = decay[start:start + run]
            c = commanded[start:start + run]
            product = np.cumprod(d, axis=0)
            lagged = product * (previous + np.cumsum((1.0 - d) * c / product, axis=0))
            out[start:start + run] = lagged
            previous = lagged[-1]
        self._p_lag = previous.copy()
        return out

    def _window(self, t_now: float) -> tuple[np.ndarray, ...]:
        """The last ``window_s`` of ticks, as one chunk (older ones dropped)."""
        chunks = [np.concatenate(part) for part in zip(*self._chunks)]
        keep = chunks[0] > t_now - self.settings.window_s - 1e-9
        window = tuple(part[keep] for part in chunks)
        self._chunks = [window]
        return window

    def _runaway_step(self, t_now: float) -> list[tuple[str, ChannelHealth]]:
        """Between hops: the runaway check alone, on the noise of the last hop."""
        if self._danger_noise is None:
            return []
        t, stamps, measured, _, fresh, _, high, low = self._window(t_now)
        if len(t) < 4:
            return []
        confirmed = self.runaway.evaluate(t_now, stamps, measured - self.neutral_m, fresh, t,
                                          high, low, self._danger_noise, self._noise_lag,
                                          ~self.flagged, HOP_S)
        raised = []
        for j in np.flatnonzero(confirmed):
            verdict = ChannelHealth('runaway', t_now, self._runaway_detail(j))
            self.flags[j] = verdict
            self.events.append((t_now, self.channel_names[j], 'runaway'))
            raised.append((self.channel_names[j], verdict))
        return raised

    def _evaluate_window(self, t_now: float) -> list[tuple[str, ChannelHealth]]:
        t, stamps, measured, p_lag, fresh, commanded, high, low = self._window(t_now)
        if len(t) < 4:
            return []
        # a switch that matters: each side beyond the force the model leaves out
        least_pa = self.settings.unmodelled_force_n / self.area_m2
        return self._evaluate(t_now, t, stamps, measured - self.neutral_m, p_lag, fresh,
                              _line_flips(commanded, least_pa), (high, low))

    def _learn_quantization(self, r: np.ndarray, fresh: np.ndarray) -> None:
        """A quantized reading repeats exactly (a float reading with noise never does): where
        at least :data:`QUANTIZED_REPEATS` of a window's steps are exact repeats, its smallest
        step is the quantization (kept as the largest seen; the rig file's, when it gives one,
        is the least). The noise floor is never below quantization / sqrt(12)."""
        pairs = fresh[1:] & fresh[:-1]
        step = np.abs(np.diff(r, axis=0))
        repeats = (pairs & (step == 0.0)).sum(axis=0)
        moved = pairs & (step > 0.0)
        quantized = (repeats >= QUANTIZED_REPEATS * np.maximum(pairs.sum(axis=0), 1)) & (
            moved.sum(axis=0) >= 3)
        if quantized.any():
            smallest = np.where(moved, step, np.inf).min(axis=0)
            learned = np.where(quantized, smallest, 0.0)
            self.quantization_m = np.maximum(self.quantization_m, learned)
            self.noise.floor_m = np.maximum(self.noise.floor_m,
                                            self.quantization_m / math.sqrt(12.0))

    def _spring_n(self, r: np.ndarray) -> np.ndarray:
        """The rig's static spring force at r from neutral (stiffening above neutral)."""
        d = np.maximum(r, 0.0)
        return self.k_n_per_m * (r + self.stiffening * d ** 3 / (3.0 * self.span_m ** 2))

    def _area_m2(self, r: np.ndarray) -> np.ndarray:
        return self.area_m2 * (1.0 - self.area_slope * np.clip(r, 0.0, self.span_m)
                               / self.span_m)

    def _evaluate(self, t_now: float, t: np.ndarray, stamps: np.ndarray, r: np.ndarray,
                  p: np.ndarray, fresh: np.ndarray, flips: np.ndarray,
                  envelope: tuple[np.ndarray, np.ndarray]) -> list[tuple[str, ChannelHealth]]:
        s = self.settings
        z = s.threshold_sigma
        weight = fresh.astype(float)
        samples = weight.sum(axis=0)
        evaluable = (samples >= 8) & ~self.flagged
        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
            s_f = np.where(fresh, stamps, 0.0)
            r_f = np.where(fresh, r, 0.0)
            s_mean = s_f.sum(axis=0) / samples
            r_mean = r_f.sum(axis=0) / samples
            sc = np.where(fresh, stamps - s_mean, 0.0)
            spread = (sc ** 2).sum(axis=0)
            slope = (sc * (r_f - r_mean)).sum(axis=0) / spread
            tc = t - t.mean()
            p_mean = p.mean(axis=0)
            p_slope = (tc[:, None] * (p - p_mean)).sum(axis=0) / float(np.sum(tc ** 2))
            duration = np.where(fresh, stamps, -np.inf).max(axis=0) - np.where(
                fresh, stamps, np.inf).min(axis=0)
        evaluable &= spread > 0.0
        dt = float(np.median(np.diff(t))) if len(t) > 1 else HOP_S
        lag = max(1, int(round(NOISE_LAG_S / dt))) if dt > 0 else 1
        self._learn_quantization(r, fresh)
        window_noise = high_pass_noise_sd(stamps, r, fresh, lag)
        self.window_noise_m = window_noise
        tracked = self.noise.sd_m
        tracked_or_window = np.where(np.isfinite(tracked), tracked, window_noise)
        # the danger checks never assume less noise than is there now (a burst widens them)
        noise = np.fmax(np.fmax(tracked_or_window, window_noise), self.assumed_noise_m)
        noise = np.where(np.isfinite(noise), noise, s.unmeasured_noise_m)
        noise = np.maximum(noise, self.quantization_m / math.sqrt(12.0))
        self._danger_noise, self._noise_lag = noise, lag
        # the noise as measured, without the unmeasured-noise floor: the learned check's own
        # scatter carries the noise's effect (measured), this term follows a burst at once
        measured_noise = np.fmax(tracked_or_window, window_noise)
        measured_noise = np.where(np.isfinite(measured_noise), measured_noise,
                                  s.unmeasured_noise_m)
        measured_noise = np.maximum(measured_noise, self.quantization_m / math.sqrt(12.0))
        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
            # the noise's correlation: the filtered signal moves together over ~NOISE_LAG_S
            sd_slope = noise * np.sqrt(lag / spread)
            sd_mean = noise * np.sqrt(lag / samples)
        spring = self._spring_n(r_mean)
        area = self._area_m2(r_mean)
        shown = self.c_ns_per_m * slope + spring
        commanded = area * p_mean
        residual = shown - commanded
        sd_force = np.hypot(self.c_ns_per_m * sd_slope,
                            self.k_n_per_m * (1.0 + self.stiffening) * sd_mean)
        lag_term = area * self.lag_uncertainty_s * np.abs(p_slope)
        bound = (self.u_c * self.c_ns_per_m * np.abs(slope) + self.u_k * np.abs(spring)
                 + self.intervals.area_uncertainty * area * np.abs(p_mean)
                 + lag_term + s.unmodelled_force_n + z * sd_force)
        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
            measured_sd_force = measured_noise / noise * sd_force
        r_range = (np.where(fresh, r, -np.inf).max(axis=0)
                   - np.where(fresh, r, np.inf).min(axis=0))
        frozen_band = np.spacing(np.float32(np.abs(r_mean) + self.neutral_m)).astype(float) * 4.0
        # the bellows' static reply to the window's change of commanded pressure (m)
        asked_move = self.area_m2 * (p.max(axis=0) - p.min(axis=0)) / self.k_n_per_m
        ratio = np.where(evaluable, np.abs(residual) / bound, 0.0)
        self.residual_peak = np.fmax(self.residual_peak, ratio)
        beyond = np.abs(residual) > bound
        # a move the reading must show: beyond the noise, and (a quantized reading) two steps
        # made by the slowest, stiffest plausible bellows within the window
        visible = np.maximum(z * noise, 2.0 * self.quantization_m / self._slowest_reply)
        found = {name: np.zeros(len(self.channel_names), dtype=bool) for name in FAULTS}
        found['stuck_sensor'] = (evaluable & (r_range <= frozen_band)
                                 & (beyond | (asked_move > visible)))
        # commands that jump between the pressure and the vacuum line tick after tick (a law
        # amplifying sensor noise) never reach the chamber as the lag model has them: the
        # force checks cannot judge such a window (reported as a notice, never a danger)
        chatter = flips >= CHATTER_FLIPS
        found['command_chatter'] = evaluable & chatter
        candidates = evaluable & beyond & ~found['stuck_sensor'] & ~chatter
        direction = np.where(commanded >= 0.0, 1.0, -1.0)
        nothing_commanded = np.abs(commanded) <= s.unmodelled_force_n
        excess = nothing_commanded | ((commanded - shown) * direction <= 0.0) | (
            shown * direction < -bound)
        push = np.sign(residual)
        toward_limit = (push * slope > z * sd_slope) | (
            np.abs(r_mean) >= 0.9 * np.where(push > 0, self.limit_m, self.neutral_m))
        # a runaway on short windows against the pressure's envelope (gastro_control.runaway):
        # it sees the bangs of a law fighting a passing regulator, which this window averages
        fast_runaway = self.runaway.evaluate(t_now, stamps, r, fresh, t, *envelope, noise, lag,
                                             ~self.flagged, HOP_S)
        found['runaway'] = (candidates & excess & toward_limit) | fast_runaway
        short = candidates & ~excess
        regressors = ResponseModel.regressors(self.c_ns_per_m * slope, commanded)
        learned_error, learned_bound = self.response.judge(
            regressors, residual, spring, lag_term, z * measured_sd_force, direction=direction,
            judged=evaluable & ~found['stuck_sensor'] & ~chatter & ~nothing_commanded)
        # short of the channel's own learned response beyond its bound, in the direction the
        # commands push (gastro_control.response_model: a leak on a plant at the envelope's far
        # side, which the envelope's bound covers)
        with np.errstate(invalid='ignore'):
            learned_short = (evaluable & ~found['stuck_sensor'] & ~chatter & ~nothing_commanded
                             & self.response.learned & ~(candidates & excess)
                             & (direction * learned_error < -learned_bound))
        short = short | learned_short
        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
            delivered = shown / commanded
        still = np.abs(slope) * duration <= z * noise
        no_force = np.abs(shown) <= s.unmodelled_force_n + z * sd_force
        # standing still counts only while the commands ask for a visible move (a leaking
        # bellows at its equilibrium stands still too, and it does respond)
        dead = (still & (asked_move > visible)) | (delivered < s.no_response_fraction) | no_force
        if self.contact is not None:
            # a ring pressing on the contents is short of its force too: contact, not a fault
            self._contact_judgement = self.contact.judge(
                short=short, evaluable=evaluable & ~chatter, shortfall_n=-residual,
                bound_n=bound, commanded_n=commanded, depth_m=r_mean, noise_n=z * sd_force,
                depth_noise_m=z * sd_mean)
            found['contact'] = self._contact_judgement.explained
            short = short & ~found['contact']
        found['no_response'] = short & dead
        found['leak'] = short & ~dead
        found['noise_burst'] = (evaluable & self.noise.acquired & np.isfinite(window_noise)
                                & (window_noise > NOISE_BURST_RATIO * tracked))
        found['model_mismatch'] = (evaluable & ~chatter & ~found['stuck_sensor']
                                   & ~found['contact'] & (ratio >= MISMATCH_RATIO))
        # the tracker takes windows with no finding only (a fault must not teach it)
        quiet = evaluable & ~beyond & ~found['noise_burst'] & ~found['stuck_sensor']
        self.noise.update(window_noise, quiet, HOP_S)
        # the learned response takes healthy windows only: nothing found, inside both bounds
        with np.errstate(invalid='ignore'):
            inside_learned = ~self.response.learned | (np.abs(learned_error) <= learned_bound)
        healthy = (evaluable & ~chatter & ~beyond & inside_learned
                   & ~np.logical_or.reduce([found[name] for name in FAULTS]))
        self.response.observe(t_now, regressors, residual, healthy,
                              suspect=evaluable & ~chatter & ~healthy)
        return self._confirm(t_now, found, {
            'residual': residual, 'bound': bound, 'shown': shown, 'commanded': commanded,
            'r_mean': r_mean, 'window_noise': window_noise, 'tracked': tracked,
            'evaluable': evaluable, 'flips': flips, 'fast_runaway': fast_runaway,
            'learned_short': learned_short & ~beyond, 'learned_error': learned_error,
            'learned_bound': learned_bound})

    def _confirm(self, t_now: float, found: dict[str, np.ndarray],
                 figures: dict[str, np.ndarray]) -> list[tuple[str, ChannelHealth]]:
        streaks = self._streaks
        # no response and leak are one finding seen two ways: they confirm together
        response = found['no_response'] | found['leak']
        for name in FAULTS:
            now = response if name in ('no_response', 'leak') else found[name]
            streaks.held_s[name] = np.where(now, streaks.held_s[name] + HOP_S, 0.0)
        # the short-window runaway check confirms on its own (two disjoint sub-windows)
        streaks.held_s['runaway'] = np.where(figures['fast_runaway'], np.maximum(
            streaks.held_s['runaway'], CONFIRM_S['runaway']), streaks.held_s['runaway'])
        raised = []
        for j, name in enumerate(self.channel_names):
            if self.flags[j].fault:
                continue
            for fault in _DANGER_ORDER:
                if not found[fault][j] or streaks.held_s[fault][j] < CONFIRM_S[fault] - 1e-9:
                    continue
                verdict = ChannelHealth(fault, t_now, self._detail(fault, j, figures))
                self.flags[j] = verdict
                self.events.append((t_now, name, fault))
                raised.append((name, verdict))
                break
            if self.flags[j].fault:
                continue
            notice = self.notices[j]
            present = [fault for fault in NOTICES if found[fault][j]]
            if present:
                streaks.notice_quiet_s[j] = 0.0
                confirmed = [fault for fault in present
                             if streaks.held_s[fault][j] >= CONFIRM_S[fault] - 1e-9]
                if confirmed and notice.fault != confirmed[0]:
                    verdict = ChannelHealth(confirmed[0], t_now,
                                            self._detail(confirmed[0], j, figures))
                    self.notices[j] = verdict
                    self.events.append((t_now, name, confirmed[0]))
                    raised.append((name, verdict))
            elif notice.fault and figures['evaluable'][j]:
                streaks.notice_quiet_s[j] += HOP_S
                if streaks.notice_quiet_s[j] >= NOTICE_CLEAR_S - 1e-9:
                    self.notices[j] = ChannelHealth()
        return raised

    def _detail(self, fault: str, j: int, figures: dict[str, np.ndarray]) -> str:
        at_mm = (figures['r_mean'][j] + self.neutral_m) * 1e3
        if fault == 'stuck_sensor':
            return (f'reading frozen at {at_mm:.2f} mm while the commands give '
                    f'{figures["commanded"][j]:.2f} N')
        if fault == 'noise_burst':
            return (f'noise sd {figures["window_noise"][j] * 1e3:.4f} mm, measured healthy '
                    f'{figures["tracked"][j] * 1e3:.4f} mm')
        if fault == 'model_mismatch':
            return (f'force residual {figures["residual"][j]:.2f} N, the model explains +/- '
                    f'{figures["bound"][j]:.2f} N, for {CONFIRM_S[fault]:g} s, at {at_mm:.2f} mm')
        if fault == 'contact':
            return ContactGate.describe(self._contact_judgement, j)
        if fault == 'command_chatter':
            return (f'{int(figures["flips"][j])} line switches in {self.settings.window_s:g} s '
                    f'at noise sd {figures["window_noise"][j] * 1e3:.4f} mm; the force checks '
                    'wait for steady commands')
        if fault == 'runaway' and figures['fast_runaway'][j]:
            return self._runaway_detail(j)
        if fault in ('no_response', 'leak') and figures['learned_short'][j]:
            learned = figures['shown'][j] - figures['learned_error'][j]
            return (f'bellows shows {figures["shown"][j]:.2f} N, commands give '
                    f'{figures["commanded"][j]:.2f} N; its own healthy response (learned on '
                    f'line) gives {learned:.2f} N +/- {figures["learned_bound"][j]:.2f} N at '
                    f'{at_mm:.2f} mm')
        return (f'bellows shows {figures["shown"][j]:.2f} N, commands give '
                f'{figures["commanded"][j]:.2f} N (model explains +/- '
                f'{figures["bound"][j]:.2f} N) at {at_mm:.2f} mm')

    def _runaway_detail(self, j: int) -> str:
        check = self.runaway
        way = 'up' if check.direction[j] > 0 else 'down'
        limit = 'most' if check.direction[j] > 0 else 'least'
        return (f'bellows moving {way} needs {check.needed_n[j]:.2f} N, the commands can give '
                f'{check.given_n[j]:.2f} N at {limit} (model intervals: '
                f'{self.intervals.source[j]}) at {(check.at_m[j] + self.neutral_m) * 1e3:.2f} mm')

    def findings(self) -> list[ChannelHealth]:
        """Per channel: its latched danger, else its current notice, else ok."""
        return [flag if flag.fault else notice for flag, notice in zip(self.flags, self.notices)]


class MonitoredController:
    """A controller core with the health monitor in the loop (the batch runner's view of what
    the controller node does): the reaction gates the commands, the monitor sees what was sent,
    and (``adapt``, default) a model-mismatch or chatter notice lowers the laws' gains
    (:mod:`gastro_control.adaptation`, through the core's ``reconfigure``)."""

    def __init__(self, controller: object, monitor: HealthMonitor, *,
                 adapt: bool = True) -> None:
        self.controller = controller
        self.monitor = monitor
        self.adaptation = GainAdaptation() if adapt else None
        self._base_config = getattr(controller, 'config', None)

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample, *,
               sample_times_s: np.ndarray | None = None) -> ChannelCommands:
        commands = self.monitor.gate(self.controller.update(
            t_s, dt_s, measured_position_m, reference, sample_times_s=sample_times_s))
        raised = self.monitor.observe(t_s, measured_position_m, commands.pressure_cmd_pa,
                                      commands.vacuum_cmd_pa, sample_times_s=sample_times_s)
        if self.adaptation is not None and self._base_config is not None:
            change = self.adaptation.update(t_s, raised)
            if change is not None:
                self.controller.reconfigure(scaled_config(self._base_config, change.scale))
        return commands


def first_flags(events: Sequence[tuple[float, str, str]]) -> dict[str, tuple[float, str]]:
    """channel -> (time, finding) of its first flag."""
    first: dict[str, tuple[float, str]] = {}
    for t_s, name, fault in events:
        first.setdefault(name, (t_s, fault))
    return first
