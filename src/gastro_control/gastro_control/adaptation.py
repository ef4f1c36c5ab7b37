"""Reacting in proportion: a notice lowers the laws' gains, never holds (pure, no rclpy).

A finding that is not a danger (the plant far from the model, a law amplifying the sensor noise
into line chatter) is adapted to: :class:`GainAdaptation` lowers one gain scale by
:data:`GAIN_STEP` each time the health monitor raises one of :data:`ADAPTED_NOTICES` on any
channel, never below :data:`GAIN_FLOOR`, and steps it back up after :data:`RECOVER_AFTER_S`
without one. :func:`scaled_config` applies the scale through the controller core's own
interface (``Controller.reconfigure``, bumpless): PD's and PID's gains times the scale, the
LQR weights' R over its square (an LQR gain goes as sqrt(Q / R): the same scale).

Why lower gains: a law's feedback on a plant unlike its model (stiffer, slower, more lag)
or on noisy readings is what drives it toward its stability margin and makes it chatter; a
lower gain trades some tracking for margin. Why one scale for all channels: the gains are the
laws' (one configuration for every channel); the channel that asked is reported beside it.
The floor keeps the laws tracking (half the paper's gains still track the wave, see
``test_adaptation.py``); the scale is on /diagnostics (``gain_scale``, ``adapted_because``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from gastro_control.config import ControllerConfig

__all__ = [
    'ADAPTED_NOTICES',
    'GAIN_FLOOR',
    'GAIN_STEP',
    'RECOVER_AFTER_S',
    'Adaptation',
    'GainAdaptation',
    'scaled_config',
]

#: the notices that lower the gains (a noise burst widens the checks instead: its readings are
#: bad, not the law)
ADAPTED_NOTICES = ('model_mismatch', 'command_chatter')
#: each notice raised multiplies the scale by this
GAIN_STEP = 0.8
#: the scale never goes below this
GAIN_FLOOR = 0.5
#: after this long without an adapted notice the scale steps back up (by 1 / GAIN_STEP, to 1)
RECOVER_AFTER_S = 30.0


@dataclass(frozen=True)
class Adaptation:
    """A change of the gain scale: when, to what, and why (channel: finding)."""

    t_s: float
    scale: float
    reason: str


def scaled_config(config: ControllerConfig, scale: float) -> ControllerConfig:
    """``config`` with its feedback gains scaled by ``scale`` (PD and PID gains times it, the
    LQR input weight R over its square)."""
    if not (math.isfinite(scale) and 0.0 < scale <= 1.0):
        raise ValueError(f'gain scale must be in (0, 1], got {scale!r}')
    if scale == 1.0:
        return config
    changes = {'kp_n_per_mm': config.kp_n_per_mm * scale,
               'kd_ns_per_mm': config.kd_ns_per_mm * scale,
               'r_weight': config.r_weight / scale ** 2}
    values = dict(config.law_values)
    if 'ki_n_per_mm_s' in values:
        changes['ki_n_per_mm_s'] = values['ki_n_per_mm_s'] * scale
    return config.with_changes(**changes)


class GainAdaptation:
    """One gain scale, lowered by the adapted notices (see the module doc)."""

    def __init__(self, *, step: float = GAIN_STEP, floor: float = GAIN_FLOOR,
                 recover_after_s: float = RECOVER_AFTER_S) -> None:
        if not (0.0 < floor <= 1.0 and 0.0 < step < 1.0 and recover_after_s > 0.0):
            raise ValueError(f'gain adaptation: need 0 < floor <= 1, 0 < step < 1 and '
                             f'recover_after_s > 0, got {floor!r}, {step!r}, '
                             f'{recover_after_s!r}')
        self.step = step
        self.floor = floor
        self.recover_after_s = recover_after_s
        self.scale = 1.0
        #: why the scale is where it is ('' at 1)
        self.reason = ''
        self._last_notice_s = -math.inf
        self.changes: list[Adaptation] = []

    def update(self, t_s: float, raised: Sequence[tuple[str, object]]) -> Adaptation | None:
        """Take the findings the monitor raised at ``t_s`` ((channel, ChannelHealth) pairs);
        returns the change of scale, if any."""
        asked = [(name, finding.fault) for name, finding in raised
                 if getattr(finding, 'fault', '') in ADAPTED_NOTICES]
        scale = self.scale
        if asked:
            self._last_notice_s = t_s
            scale = max(self.floor, self.scale * self.step)
            reason = ', '.join(f'{name}: {fault}' for name, fault in asked)
        elif self.scale < 1.0 and t_s - self._last_notice_s >= self.recover_after_s:
            self._last_notice_s = t_s
            scale = min(1.0, self.scale / self.step)
            reason = f'no model mismatch or chatter for {self.recover_after_s:g} s'
        if scale == self.scale:
            return None
        self.scale = scale
        self.reason = '' if scale == 1.0 else reason
        change = Adaptation(t_s, scale, reason)
        self.changes.append(change)
        return change

    def reset(self) -> None:
        self.scale = 1.0
        self.reason = ''
        self._last_notice_s = -math.inf
