"""Bumpless transfer between control laws and gains (pure, no rclpy).

:class:`gastro_control.controllers.Controller` runs one law at a time; when it hands over to
another law (or the same law retuned) the command must not jump. At the first tick after the
hand-over the difference between the force commanded last and the force the incoming law asks
now is kept as an offset added to the incoming law and fading as
exp(-(t - t_switch) / tau_b), tau_b = ``bumpless_time_constant_s``. The command is continuous
at the switch and the new law is fully in charge after a few tau_b; the laws have no integrator
to initialize. The laws share the controller's one estimator, so the incoming law starts with a
warm rate estimate, and its one allocator, so the solenoids do not move because of a switch.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ['BumplessTransfer']


class BumplessTransfer:
    """The fading offset that makes a hand-over between laws continuous, per channel."""

    def __init__(self, channels: int, *, time_constant_s: float) -> None:
        self._channels = channels
        self.retune(time_constant_s=time_constant_s)
        self.reset()

    def retune(self, *, time_constant_s: float) -> None:
        if not time_constant_s > 0.0:
            raise ValueError(f'bumpless time constant must be > 0, got {time_constant_s}')
        self._time_constant_s = float(time_constant_s)

    def reset(self) -> None:
        """Forget the last command and any offset (the next tick is a clean start)."""
        self._offset_n = np.zeros(self._channels)
        self._offset_start_s: float | None = None
        self._pending = False
        self._last_output_n: np.ndarray | None = None

    @property
    def pending(self) -> bool:
        """A hand-over waits for the next tick's demand (the controller's compiled tick
        leaves that one tick to the numpy path)."""
        return self._pending and self._last_output_n is not None

    def fade(self, t_s: float) -> float | None:
        """The offset's factor at ``t_s`` (None: no offset), as :meth:`offset_n` applies it."""
        if self._offset_start_s is None:
            return None
        elapsed = max(0.0, t_s - self._offset_start_s)
        return math.exp(-elapsed / self._time_constant_s)

    def hand_over(self) -> None:
        """The next tick's demand comes from another law (or other gains): bridge the gap."""
        self._pending = True

    def offset_n(self, t_s: float) -> np.ndarray:
        """The fading transfer offset at ``t_s``."""
        if self._offset_start_s is None:
            return np.zeros_like(self._offset_n)
        elapsed = max(0.0, t_s - self._offset_start_s)
        return self._offset_n * math.exp(-elapsed / self._time_constant_s)

    def ticked(self, output_n: np.ndarray) -> None:
        """A tick done without :meth:`apply` (the controller's compiled tick, which applies
        the offset itself): ``output_n`` (kept, not copied) is the last command, and no
        hand-over is pending."""
        self._pending = False
        self._last_output_n = output_n

    def apply(self, t_s: float, demand_n: np.ndarray, valid: np.ndarray) -> np.ndarray:
        """The force to command: the law's demand plus the offset; 0 on invalid channels."""
        if self._pending and self._last_output_n is not None:
            self._offset_n = np.where(valid, self._last_output_n - demand_n, 0.0)
            self._offset_start_s = float(t_s)
        self._pending = False
        force = np.where(valid, demand_n + self.offset_n(t_s), 0.0)
        # A channel that dropped out starts clean when it returns.
        self._offset_n = np.where(valid, self._offset_n, 0.0)
        self._last_output_n = force.copy()
        return force
