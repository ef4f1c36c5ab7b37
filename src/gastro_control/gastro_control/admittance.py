"""Admittance: each channel's reference yields to its contact force (pure, no rclpy).

Per channel, a virtual mass-damper-spring driven by the contact force ``F`` moves the reference
outward by the yield ``e`` (m, ``0 <= e <= max_yield_m``)::

    M e'' + B e' + K e = F - F_engage,        F_engage = engage_fraction x force_threshold_n

and the law tracks ``r - e`` (with ``r' - e'`` and ``r'' - e''`` as its feedforward). What the
settings mean (``rig.admittance``, :class:`gastro_description.rig.AdmittanceSettings`):

* **Yield before the threshold.** The drive starts at ``F_engage``, a share of the threshold,
  so the ring gives way while the force is still under the threshold and the force settles
  near ``F_engage + K e``; with a soft ``K`` it stays under the threshold for as long as the
  yield can grow (a yield that starts only past the threshold lets the force cross it on every
  squeeze and holds it there).
* **Two dampers.** While the drive pushes the yield out (``F - F_engage > K e``) the damper is
  ``damping_ns_per_m``: the force loop's speed, about (sample stiffness + K) / B rad/s, kept
  below the ring's own tracking bandwidth so the loop does not ring. While the yield is given
  back (the sample pushes less, or contact has ended) it is ``release_damping_ns_per_m``: the
  yield returns at about ``(F_engage + K e) / B_release``, so tracking resumes within a
  fraction of a second after contact instead of creeping back.
* **Bumpless.** ``e`` starts at 0 with zero rate when the force first exceeds ``F_engage``
  and ends at 0; the drive is signed, so a force under ``F_engage`` actively returns the yield
  (the ring comes back until it touches with ``F_engage`` or is back on the reference); the
  yield is held in ``[0, max_yield_m]`` (a ring never presses deeper than its reference). A
  missing force (NaN: no estimate, a stale one) counts as no contact.

Each tick is the exact solution of the linear system over ``dt`` with the force held
(:func:`yield_step`: the closed-form 2x2 matrix exponential), so the virtual dynamics do not
depend on the tick rate and a late tick integrates its real length. :func:`yield_step` is plain
float arithmetic on scalars: the admittance laws (:mod:`gastro_control.law_admittance`) call it
from their ``step``, compiled in the controller's tick and in Python on its numpy path.
"""

from __future__ import annotations

import math

__all__ = ['yield_step']


def yield_step(dt_s: float, force_n: float, reference_velocity_m_s: float, yield_m: float,
               rate_m_s: float, engage_n: float, stiffness: float, damping: float, mass: float,
               max_yield_m: float) -> tuple[float, float, float]:
    """The yield (m), its rate (m/s) and acceleration (m/s^2) ``dt_s`` later, the contact force
    ``force_n`` (N; NaN or < 0: none) and the reference's velocity (m/s, inward positive) held
    over the step (module docstring)."""
    force = force_n if force_n > 0.0 else 0.0           # (NaN compares False: no force)
    excess = force - engage_n
    if yield_m <= 0.0 and rate_m_s <= 0.0 and excess <= 0.0:
        return 0.0, 0.0, 0.0                            # resting on the reference
    b = damping
    # engaged, the damper moves with the reference: what it presses further in is absorbed
    drive = excess + b * reference_velocity_m_s
    position, rate = yield_m, rate_m_s
    if dt_s > 0.0:
        # exp(A dt) of A = [[0, 1], [-k, -c]] (k = K / M, c = B / M), closed form
        k = stiffness / mass
        c = b / mass
        half = 0.5 * c
        discriminant = half * half - k
        if discriminant > 1e-12 * half * half:
            # two real poles; the slow one from their product k (no cancellation)
            fast = -half - math.sqrt(discriminant)
            slow = k / fast
            e_fast, e_slow = math.exp(fast * dt_s), math.exp(slow * dt_s)
            span = slow - fast
            p00 = (slow * e_fast - fast * e_slow) / span
            p01 = (e_slow - e_fast) / span
            p11 = (slow * e_slow - fast * e_fast) / span
        elif discriminant < -1e-12 * half * half:
            omega = math.sqrt(-discriminant)
            decay = math.exp(-half * dt_s)
            cosine, sine = math.cos(omega * dt_s), math.sin(omega * dt_s) / omega
            p00 = decay * (cosine + half * sine)
            p01 = decay * sine
            p11 = decay * (cosine - half * sine)
        else:
            decay = math.exp(-half * dt_s)
            p00 = decay * (1.0 + half * dt_s)
            p01 = decay * dt_s
            p11 = decay * (1.0 - half * dt_s)
        p10 = -k * p01
        # the held drive's response A^-1 (exp(A dt) - I) [0, 1 / M]
        g0 = (1.0 - p11 - c * p01) / stiffness
        g1 = p01 / mass
        position = p00 * yield_m + p01 * rate_m_s + g0 * drive
        rate = p10 * yield_m + p11 * rate_m_s + g1 * drive
    if position <= 0.0:
        return 0.0, 0.0, 0.0
    if position >= max_yield_m:
        return max_yield_m, 0.0, 0.0
    return position, rate, (drive - b * rate - stiffness * position) / mass
