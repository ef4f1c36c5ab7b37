"""Health monitor that knows the plant: measurements checked against the model (pure, no rclpy).

Each channel's bellows obeys the controllers' radial model (Eqs. 1-3 with the mass dropped: it
is a 1 us pole) ``c_t r_dot + k_t r = A p`` with r the displacement from neutral and p the
chamber's gauge pressure, which follows the command through the pneumatics' first-order lag
(``rig.health.pressure_time_constant_s``). Every ``window_s`` the monitor fits a line to each
channel's measurements of the window and computes

* the **force residual** ``d = c_t r_dot + k_t r_mean - A p_mean`` (N per bellows): the force
  the bellows shows minus the force the commands sent. The model is not exact, so d is compared
  with what its uncertainty explains, ``u (c_t |r_dot| + k_t |r_mean| + A |p_mean|) + F_0 +
  z sd_noise`` (u = ``model_force_uncertainty``, F_0 = ``unmodelled_force_n``, z =
  ``threshold_sigma``, sd_noise the residual's sd from the sensor noise), all from the rig file;
* the **noise level**: rms of the second difference at ``NOISE_LAG_S`` divided by sqrt(6), the
  sd of white noise (a 0.05 Hz wave curves by nanometres in 10 ms), against
  ``rig.health.sensor_noise_m`` measured with the same statistic;
* **no variation**: every sample of the window the same float32 (a real sensor always shows its
  read noise; a frozen one shows nothing once the low-pass has settled).

A channel is flagged, per channel, when ``confirm_windows`` windows in a row fail the same way:

=============== ======================================================================
fault           condition
=============== ======================================================================
stuck_sensor    no variation while the command asked for a visible move
noise_burst     noise level > sensor_noise_m (1 + z / sqrt(2 n)), n independent samples
no_response     short of the commanded force and the bellows shows less than
                ``no_response_fraction`` of it, stands still (moves less than z noise sd
                over the window), shows no force at all, or shows a force that does
                not change while the commanded one changes by more than the bound
                (regulator or line failure)
leak            the bellows shows less force than commanded, beyond the bound, but responds
runaway         the bellows shows more force than commanded, beyond the bound (a regulator
                passing its supply, a line stuck open)
=============== ======================================================================

Flags latch (the operator clears them with :meth:`HealthMonitor.reset`), and the reaction is
one of :data:`REACTIONS`: ``report`` (flag only), ``hold`` (flag and command the channel 0 Pa /
0 Pa, its neutral, the default: what a lab operator wants), ``stop`` (flag and command every
channel 0 / 0: the wave stops).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from gastro_description.rig import Rig
from gastro_description.signals import ChannelCommands, ReferenceSample

__all__ = [
    'FAULTS',
    'FAULT_TEXT',
    'NOISE_LAG_S',
    'REACTIONS',
    'ChannelHealth',
    'HealthMonitor',
    'HealthSettingsError',
    'MonitoredController',
    'first_flags',
]

FAULTS = ('stuck_sensor', 'noise_burst', 'no_response', 'leak', 'runaway')
#: the stable text each fault's /diagnostics message starts with
FAULT_TEXT = {
    'stuck_sensor': 'stuck sensor',
    'noise_burst': 'noise burst',
    'no_response': 'no response to pressure',
    'leak': 'leak',
    'runaway': 'runaway',
}
REACTIONS = ('report', 'hold', 'stop')
#: lag of the noise statistic's second difference: two ticks at 200 Hz, short enough that the
#: wave's own curvature stays far below the noise
NOISE_LAG_S = 0.01


class HealthSettingsError(ValueError):
    """A reaction or option of the health monitor that is not one it knows."""


@dataclass(frozen=True)
class ChannelHealth:
    """One channel's verdict: ``fault`` is '' while healthy; ``detail`` holds the figures at
    detection (frozen, so the /diagnostics text does not change with live values)."""

    fault: str = ''
    since_s: float = math.nan
    detail: str = ''

    @property
    def text(self) -> str:
        return f'{FAULT_TEXT[self.fault]}: {self.detail}' if self.fault else 'ok'


@dataclass
class _Window:
    t: list[float]
    r: list[np.ndarray]
    p: list[np.ndarray]
    valid: list[np.ndarray]


class HealthMonitor:
    """Per-channel fault detection from measurements and the commands sent (see module doc)."""

    def __init__(self, rig: Rig, *, reaction: str = 'hold') -> None:
        if reaction not in REACTIONS:
            raise HealthSettingsError(
                f'health reaction must be one of {", ".join(REACTIONS)}, got {reaction!r}')
        self.reaction = reaction
        self.channel_names = rig.channel_names
        self.settings = rig.health
        self.neutral_m = rig.course.neutral_m
        self.k_n_per_m = rig.rispa.k_t_n_per_m
        self.c_ns_per_m = rig.rispa.c_t_ns_per_m
        self.area_m2 = np.array([channel.effective_area_m2 for channel in rig.channels])
        count = len(self.channel_names)
        self._p_lag = np.zeros(count)
        self._last_t: float | None = None
        self._window: _Window | None = None
        self._streak = [('', 0)] * count
        self._previous: list[tuple[float, float] | None] = [None] * count
        self.flags: list[ChannelHealth] = [ChannelHealth()] * count
        #: (t_s, channel, fault) of every flag raised, in order
        self.events: list[tuple[float, str, str]] = []

    # -- control ----------------------------------------------------------------------------
    def set_reaction(self, reaction: str) -> None:
        if reaction not in REACTIONS:
            raise HealthSettingsError(
                f'health reaction must be one of {", ".join(REACTIONS)}, got {reaction!r}')
        self.reaction = reaction

    def reset(self) -> None:
        """Clear every latched flag (the operator has looked at the rig)."""
        count = len(self.channel_names)
        self.flags = [ChannelHealth()] * count
        self._streak = [('', 0)] * count
        self._previous = [None] * count
        self._window = None

    @property
    def flagged(self) -> np.ndarray:
        return np.array([bool(flag.fault) for flag in self.flags])

    def held(self) -> np.ndarray:
        """Channels whose commands the reaction zeroes."""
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
                vacuum_cmd_pa: np.ndarray) -> list[tuple[str, ChannelHealth]]:
        """Take one tick (the measurement at ``t_s`` and the commands sent for it).

        Returns the flags raised by this tick as (channel, verdict) pairs.
        """
        measured = np.asarray(measured_m, dtype=float)
        commanded = np.asarray(pressure_cmd_pa, dtype=float) + np.asarray(vacuum_cmd_pa,
                                                                          dtype=float)
        if self._last_t is not None and t_s > self._last_t:
            # the chamber pressure lags the command (exact first-order step)
            decay = math.exp(-(t_s - self._last_t) / self.settings.pressure_time_constant_s)
            self._p_lag = commanded + (self._p_lag - commanded) * decay
        elif self._last_t is None:
            self._p_lag = np.where(np.isfinite(commanded), commanded, 0.0)
        self._p_lag = np.where(np.isfinite(self._p_lag), self._p_lag, 0.0)
        self._last_t = t_s
        if self._window is None:
            self._window = _Window([], [], [], [])
        window = self._window
        window.t.append(t_s)
        window.r.append(measured - self.neutral_m)
        window.p.append(self._p_lag.copy())
        window.valid.append(np.isfinite(measured))
        if t_s - window.t[0] < self.settings.window_s - 1e-9:
            return []
        self._window = None
        return self._evaluate(window)

    def _evaluate(self, window: _Window) -> list[tuple[str, ChannelHealth]]:
        s = self.settings
        t = np.asarray(window.t)
        r_all = np.asarray(window.r)
        p_all = np.asarray(window.p)
        valid_all = np.asarray(window.valid)
        n = len(t)
        if n < 4:
            return []
        dt = (t[-1] - t[0]) / (n - 1)
        lag = max(1, int(round(NOISE_LAG_S / dt))) if dt > 0 else 1
        tc = t - t.mean()
        spread_t = float(np.sum(tc ** 2))
        raised = []
        for j, name in enumerate(self.channel_names):
            if self.flags[j].fault or not valid_all[:, j].all() or spread_t <= 0.0:
                continue
            r = r_all[:, j]
            p = p_all[:, j]
            area = self.area_m2[j]
            slope = float(np.sum(tc * (r - r.mean())) / spread_t)
            r_mean = float(r.mean())
            p_mean = float(p.mean())
            shown_n = self.c_ns_per_m * slope + self.k_n_per_m * r_mean
            commanded_n = area * p_mean
            residual_n = shown_n - commanded_n
            # sd of the residual from the sensor noise alone (samples correlated over `lag`)
            sd_slope = s.sensor_noise_m * math.sqrt(lag / spread_t)
            sd_mean = s.sensor_noise_m * math.sqrt(lag / n)
            sd_noise_n = math.hypot(self.c_ns_per_m * sd_slope, self.k_n_per_m * sd_mean)
            bound_n = (s.model_force_uncertainty
                       * (self.c_ns_per_m * abs(slope) + self.k_n_per_m * abs(r_mean)
                          + area * abs(p_mean))
                       + s.unmodelled_force_n + s.threshold_sigma * sd_noise_n)
            second = r[2 * lag:] - 2.0 * r[lag:-lag] + r[:-2 * lag]
            noise_m = float(np.sqrt(np.mean(second ** 2) / 6.0)) if len(second) else 0.0
            independent = max(1.0, n / lag)
            asked_move_m = abs(area * (p[-1] - p[0])) / self.k_n_per_m
            frozen_band = float(np.spacing(np.float32(abs(r_mean) + self.neutral_m))) * 4.0
            previous = self._previous[j]
            self._previous[j] = (shown_n, commanded_n)
            fault, detail = '', ''
            beyond = abs(residual_n) > bound_n
            if (float(r.max() - r.min()) <= frozen_band
                    and (beyond or asked_move_m > s.threshold_sigma * s.sensor_noise_m)):
                fault = 'stuck_sensor'
                detail = (f'reading frozen at {(r_mean + self.neutral_m) * 1e3:.2f} mm while '
                          f'the commands give {commanded_n:.2f} N')
            elif noise_m > s.sensor_noise_m * (1.0 + s.threshold_sigma
                                               / math.sqrt(2.0 * independent)):
                fault = 'noise_burst'
                detail = (f'noise sd {noise_m * 1e3:.4f} mm, healthy <= '
                          f'{s.sensor_noise_m * 1e3:.4f} mm')
            elif beyond:
                still = abs(slope) * s.window_s <= s.threshold_sigma * s.sensor_noise_m
                fault = self._classify(shown_n, commanded_n, bound_n, sd_noise_n, previous,
                                       still=still)
                detail = (f'bellows shows {shown_n:.2f} N, commands give {commanded_n:.2f} N '
                          f'(model explains +/- {bound_n:.2f} N) at '
                          f'{(r_mean + self.neutral_m) * 1e3:.2f} mm')
            last_fault, streak = self._streak[j]
            streak = streak + 1 if fault and fault == last_fault else (1 if fault else 0)
            self._streak[j] = (fault, streak)
            if fault and streak >= s.confirm_windows:
                verdict = ChannelHealth(fault, float(t[-1]), detail)
                self.flags[j] = verdict
                self.events.append((float(t[-1]), name, fault))
                raised.append((name, verdict))
        return raised


    def _classify(self, shown_n: float, commanded_n: float, bound_n: float, sd_noise_n: float,
                  previous: tuple[float, float] | None, *, still: bool) -> str:
        s = self.settings
        if abs(commanded_n) <= s.unmodelled_force_n:
            return 'runaway'  # force shown with (almost) nothing commanded
        direction = math.copysign(1.0, commanded_n)
        if (commanded_n - shown_n) * direction <= 0.0:
            return 'runaway'  # more than commanded, the way it was commanded
        if shown_n * direction < -bound_n:
            return 'runaway'  # pushed hard the other way (a regulator passing its supply)
        unchanged = (previous is not None
                     and abs(shown_n - previous[0]) <= s.threshold_sigma * sd_noise_n
                     and abs(commanded_n - previous[1]) > bound_n)
        delivered = shown_n / commanded_n
        if (still or unchanged or delivered < s.no_response_fraction
                or abs(shown_n) <= s.unmodelled_force_n + s.threshold_sigma * sd_noise_n):
            return 'no_response'
        return 'leak'


class MonitoredController:
    """A controller core with the health monitor in the loop (the batch runner's view of what
    the controller node does): the reaction gates the commands, the monitor sees what was sent."""

    def __init__(self, controller: object, monitor: HealthMonitor) -> None:
        self.controller = controller
        self.monitor = monitor

    def update(self, t_s: float, dt_s: float, measured_position_m: np.ndarray,
               reference: ReferenceSample, *,
               sample_times_s: np.ndarray | None = None) -> ChannelCommands:
        commands = self.monitor.gate(self.controller.update(
            t_s, dt_s, measured_position_m, reference, sample_times_s=sample_times_s))
        self.monitor.observe(t_s, measured_position_m, commands.pressure_cmd_pa,
                             commands.vacuum_cmd_pa)
        return commands


def first_flags(events: Sequence[tuple[float, str, str]]) -> dict[str, tuple[float, str]]:
    """channel -> (time, fault) of its first flag."""
    first: dict[str, tuple[float, str]] = {}
    for t_s, name, fault in events:
        first.setdefault(name, (t_s, fault))
    return first
