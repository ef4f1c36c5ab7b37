"""The safety core's rules on arrays of (members, channels): one code for the rig and the simulator.

Pure module (no rclpy), time passed in. :class:`gastro_actuation.safety.SafetyCore` keeps its
state here: the actuation node runs it with one member (its channels), the simulator
(:class:`gastro_sim.ensemble.SimulatorEnsemble`) with N members, so a simulated run exercises
the very rules the rig applies (refusals, clamps, watchdog, interlock with hysteresis, the line
switching order, emergency stop and the motion latch). The rules themselves are described in
:mod:`gastro_actuation.safety`.

State is two arrays, ``floats`` (``F_*`` rows, each (members, channels)) and ``ints``
(``I_*`` rows); "none" is NaN in a float row (a command part, a stamp, a time). The config is a
float vector (:func:`config_vector`, ``P_*``).

One source: element loops (:func:`submit_half`, :func:`submit_pairs_loops`,
:func:`submit_displacements_loops`, :func:`tick_loops`), which numba compiles when it is
installed (``GASTRO_NUMBA=0`` turns it off); without it the very same functions run
interpreted. A message-by-message caller (the node) uses :func:`submit_half`, compiled or not.
"""

from __future__ import annotations

import math

import numpy as np

from gastro_description.kernels import load_numba, numpy_rounding_jit, with_globals

__all__ = [
    'FLOAT_ROWS',
    'INT_ROWS',
    'clear_demand',
    'compiled',
    'compiled_kernels',
    'config_vector',
    'new_state',
    'submit_displacements',
    'submit_displacements_loops',
    'submit_block',
    'submit_half',
    'submit_pairs',
    'submit_pairs_loops',
    'tick',
    'tick_loops',
]

#: tolerance on time comparisons (sim steps accumulate float error)
TIME_EPS_S = 1e-9

# float rows: demands, times, the command parts (value, stamp) of each line, the stamp being
# paired and the state before it (to undo a half when its other half is refused), outputs
(F_DEMAND_P, F_DEMAND_V, F_LAST_COMMAND_T, F_DISPLACEMENT_M, F_DISPLACEMENT_T, F_SWITCH_SINCE,
 F_P_VALUE, F_P_STAMP, F_V_VALUE, F_V_STAMP, F_TICK_STAMP, F_REFUSED_STAMP,
 F_B_P_VALUE, F_B_P_STAMP, F_B_V_VALUE, F_B_V_STAMP, F_B_DEMAND_P, F_B_DEMAND_V,
 F_B_LAST_COMMAND_T, F_OUT_P, F_OUT_V, F_APPLIED, F_LINE_SINCE, F_DECISION,
 F_DECISION_T) = range(25)
FLOAT_ROWS = 25
# int rows
(I_LINE_IS_PRESSURE, I_WATCHDOG_TRIPPED, I_INTERLOCKED, I_WATCHDOG_TRIPS, I_INTERLOCK_TRIPS,
 I_CLAMPS, I_REFUSALS, I_LAST_REFUSAL, I_LINE_SWITCHES, I_MODE, I_INHIBIT, I_SWITCHING,
 I_SAMPLES, I_BEFORE_VALID) = range(14)
INT_ROWS = 14
# config vector
(P_PRESSURE_MAX, P_VACUUM_MIN, P_COMMAND_TIMEOUT, P_INTERLOCK, P_HYSTERESIS,
 P_DISPLACEMENT_TIMEOUT, P_SWITCH_TIME, P_SAFE_IS_PRESSURE, P_REQUIRE_DISPLACEMENT,
 P_MIN_DWELL, P_PRESSURE_SWITCH_MIN, P_VACUUM_SWITCH_MIN, P_DECISION_TIME) = range(13)

# verdicts of one command message
V_ACCEPTED, V_CLAMPED, V_REFUSED, V_SUPERSEDED, V_REFUSED_ESTOP, V_REFUSED_STAMP = range(6)
# why a stamp was refused (I_LAST_REFUSAL)
(R_NONE, R_PRESSURE_NOT_FINITE, R_VACUUM_NOT_FINITE, R_PRESSURE_NEGATIVE, R_VACUUM_POSITIVE,
 R_CONTRADICTORY_PRESSURE, R_CONTRADICTORY_VACUUM) = range(7)
# modes (I_MODE) and why pressure is cut (I_INHIBIT)
(M_ACTIVE, M_SWITCHING, M_IDLE, M_WATCHDOG, M_INTERLOCK, M_PRESSURE_INHIBITED, M_EMERGENCY_STOP,
 M_MOTION_LATCH) = range(8)
MODE_NAMES = ('active', 'switching', 'idle', 'watchdog', 'interlock', 'pressure_inhibited',
              'emergency_stop', 'motion_latch')
H_NONE, H_NO_DISPLACEMENT, H_STALE, H_INVALID, H_INTERLOCK = range(5)


def config_vector(config) -> np.ndarray:
    """The :class:`~gastro_actuation.safety.SafetyConfig` numbers the rules use, as ``P_*``."""
    return np.array([
        config.pressure_max_pa, config.vacuum_min_pa, config.command_timeout_s,
        config.displacement_interlock_m, config.interlock_hysteresis_m,
        config.displacement_timeout_s, config.solenoid_switch_time_s,
        1.0 if config.safe_line.value == 'pressure' else 0.0,
        1.0 if config.require_displacement else 0.0,
        config.solenoid_min_dwell_s, config.pressure_switch_min_pa, config.vacuum_switch_min_pa,
        config.line_decision_time_s])


def new_state(members: int, channels: int, safe_is_pressure: bool
              ) -> tuple[np.ndarray, np.ndarray]:
    """(floats, ints) of rigs that just started: nothing received, settled on the safe line."""
    floats = np.full((FLOAT_ROWS, members, channels), math.nan)
    for row in (F_DEMAND_P, F_DEMAND_V, F_P_VALUE, F_V_VALUE, F_B_P_VALUE, F_B_V_VALUE,
                F_B_DEMAND_P, F_B_DEMAND_V, F_OUT_P, F_OUT_V, F_APPLIED):
        floats[row] = 0.0
    ints = np.zeros((INT_ROWS, members, channels), dtype=np.int64)
    ints[I_LINE_IS_PRESSURE] = 1 if safe_is_pressure else 0
    ints[I_MODE] = M_IDLE
    return floats, ints


# ------------------------------------------------------------------------------ element loops

def submit_block(f: np.ndarray, i: np.ndarray, params: np.ndarray, m_start: int, m_stop: int,
                 c_start: int, c_stop: int, is_pressure: bool, t_s: float, stamp_s: float,
                 values: np.ndarray, estop: np.ndarray, verdicts: np.ndarray) -> None:
    """One command message (a pressure_cmd or a vacuum_cmd) for each member ``m_start ..
    m_stop - 1`` and channel ``c_start .. c_stop - 1``, all stamped ``stamp_s``, arrived at
    ``t_s``: ``values``, ``estop`` and ``verdicts`` (``V_*``, out) are indexed from the block's
    start. A refusal that counts leaves its reason in ``I_LAST_REFUSAL``.

    The rules as one loop (no call per element: compiled, a call that passes the state arrays
    costs more than the rules themselves).
    """
    if stamp_s == 0.0:
        # Unstamped (against the contract): no pairing possible; the newer message wins.
        stamp_s = t_s
    own_v, own_s = (F_P_VALUE, F_P_STAMP) if is_pressure else (F_V_VALUE, F_V_STAMP)
    other_v, other_s = (F_V_VALUE, F_V_STAMP) if is_pressure else (F_P_VALUE, F_P_STAMP)
    for m in range(m_start, m_stop):
        stopped = estop[m - m_start]
        for c in range(c_start, c_stop):
            value = values[m - m_start, c - c_start]
            reason = R_NONE
            if not math.isfinite(value):
                reason = R_PRESSURE_NOT_FINITE if is_pressure else R_VACUUM_NOT_FINITE
            elif is_pressure and value < 0.0:
                reason = R_PRESSURE_NEGATIVE
            elif not is_pressure and value > 0.0:
                reason = R_VACUUM_POSITIVE
            else:
                if stopped:
                    verdicts[m - m_start, c - c_start] = V_REFUSED_ESTOP
                    continue
                other_exists = not math.isnan(f[other_s, m, c])
                if other_exists and stamp_s < f[other_s, m, c]:
                    verdicts[m - m_start, c - c_start] = V_SUPERSEDED
                    continue
                if stamp_s == f[F_REFUSED_STAMP, m, c]:
                    verdicts[m - m_start, c - c_start] = V_REFUSED_STAMP
                    continue
                same_tick = other_exists and stamp_s == f[other_s, m, c]
                if same_tick and value != 0.0 and f[other_v, m, c] != 0.0:
                    reason = R_CONTRADICTORY_PRESSURE if is_pressure else R_CONTRADICTORY_VACUUM
                else:
                    verdict = V_ACCEPTED
                    if is_pressure and value > params[P_PRESSURE_MAX]:
                        value = params[P_PRESSURE_MAX]
                        verdict = V_CLAMPED
                    if not is_pressure and value < params[P_VACUUM_MIN]:
                        value = params[P_VACUUM_MIN]
                        verdict = V_CLAMPED
                    if verdict == V_CLAMPED:
                        i[I_CLAMPS, m, c] += 1
                    if f[F_TICK_STAMP, m, c] != stamp_s:
                        # First half of a new stamp: remember what to restore if its other half
                        # is refused.
                        f[F_TICK_STAMP, m, c] = stamp_s
                        f[F_B_P_VALUE, m, c] = f[F_P_VALUE, m, c]
                        f[F_B_P_STAMP, m, c] = f[F_P_STAMP, m, c]
                        f[F_B_V_VALUE, m, c] = f[F_V_VALUE, m, c]
                        f[F_B_V_STAMP, m, c] = f[F_V_STAMP, m, c]
                        f[F_B_DEMAND_P, m, c] = f[F_DEMAND_P, m, c]
                        f[F_B_DEMAND_V, m, c] = f[F_DEMAND_V, m, c]
                        f[F_B_LAST_COMMAND_T, m, c] = f[F_LAST_COMMAND_T, m, c]
                        i[I_BEFORE_VALID, m, c] = 1
                    other_value = f[other_v, m, c] if same_tick else 0.0
                    f[own_v, m, c] = value
                    f[own_s, m, c] = stamp_s
                    if is_pressure:
                        f[F_DEMAND_P, m, c] = value
                        f[F_DEMAND_V, m, c] = other_value
                    else:
                        f[F_DEMAND_P, m, c] = other_value
                        f[F_DEMAND_V, m, c] = value
                    f[F_LAST_COMMAND_T, m, c] = t_s
                    i[I_WATCHDOG_TRIPPED, m, c] = 0
                    verdicts[m - m_start, c - c_start] = verdict
                    continue
            # Refuse the whole stamp: undo its other half if already applied, count, remember.
            if f[F_TICK_STAMP, m, c] == stamp_s and i[I_BEFORE_VALID, m, c] == 1:
                f[F_P_VALUE, m, c] = f[F_B_P_VALUE, m, c]
                f[F_P_STAMP, m, c] = f[F_B_P_STAMP, m, c]
                f[F_V_VALUE, m, c] = f[F_B_V_VALUE, m, c]
                f[F_V_STAMP, m, c] = f[F_B_V_STAMP, m, c]
                f[F_DEMAND_P, m, c] = f[F_B_DEMAND_P, m, c]
                f[F_DEMAND_V, m, c] = f[F_B_DEMAND_V, m, c]
                f[F_LAST_COMMAND_T, m, c] = f[F_B_LAST_COMMAND_T, m, c]
                i[I_BEFORE_VALID, m, c] = 0
            f[F_TICK_STAMP, m, c] = math.nan
            f[F_REFUSED_STAMP, m, c] = stamp_s
            i[I_REFUSALS, m, c] += 1
            i[I_LAST_REFUSAL, m, c] = reason
            verdicts[m - m_start, c - c_start] = V_REFUSED


def submit_half(f: np.ndarray, i: np.ndarray, params: np.ndarray, m: int, c: int,
                is_pressure: bool, t_s: float, stamp_s: float, value: float,
                estop: bool) -> int:
    """One command message (a pressure_cmd or a vacuum_cmd) of member ``m``, channel ``c``
    (:func:`submit_block` of one element). Returns its verdict (``V_*``)."""
    values = np.full((1, 1), value)
    stops = np.full(1, estop)
    verdicts = np.zeros((1, 1), dtype=np.int64)
    _block(f, i, params, m, m + 1, c, c + 1, is_pressure, t_s, stamp_s, values, stops,
           verdicts)
    return verdicts[0, 0]


def submit_pairs_loops(f: np.ndarray, i: np.ndarray, params: np.ndarray, t_s: float,
                       pressure: np.ndarray, vacuum: np.ndarray, estop: np.ndarray,
                       verdicts: np.ndarray) -> None:
    """Both commands of every (member, channel), stamped ``t_s`` and arrived at ``t_s``:
    the pressure_cmd, then the vacuum_cmd, as the node takes them. Verdicts (2, M, C).
    (Every pressure half before every vacuum half: each (member, channel) is on its own.)"""
    members, channels = pressure.shape
    _block(f, i, params, 0, members, 0, channels, True, t_s, t_s, pressure, estop, verdicts[0])
    _block(f, i, params, 0, members, 0, channels, False, t_s, t_s, vacuum, estop, verdicts[1])


#: what submit_half and submit_pairs_loops call (their compiled copies call the compiled one)
_block = submit_block


def submit_displacements_loops(f: np.ndarray, i: np.ndarray, t_s: float,
                               displacement: np.ndarray, arrived: np.ndarray) -> None:
    """The displacements that ``arrived`` at ``t_s`` (members, channels)."""
    members, channels = arrived.shape
    for m in range(members):
        for c in range(channels):
            if arrived[m, c]:
                f[F_DISPLACEMENT_M, m, c] = displacement[m, c]
                f[F_DISPLACEMENT_T, m, c] = t_s
                i[I_SAMPLES, m, c] += 1


def _clear_demand(f: np.ndarray, i: np.ndarray, m: int, c: int) -> None:
    f[F_P_STAMP, m, c] = math.nan
    f[F_V_STAMP, m, c] = math.nan
    f[F_DEMAND_P, m, c] = 0.0
    f[F_DEMAND_V, m, c] = 0.0
    f[F_LAST_COMMAND_T, m, c] = math.nan
    f[F_TICK_STAMP, m, c] = math.nan
    i[I_BEFORE_VALID, m, c] = 0


def tick_loops(f: np.ndarray, i: np.ndarray, params: np.ndarray, t_s: float,
               estop: np.ndarray, latched: np.ndarray) -> None:
    """The tick at ``t_s``: mode, interlock, watchdog, line switching; outputs in
    ``F_OUT_P``, ``F_OUT_V``, ``I_LINE_IS_PRESSURE``, ``I_SWITCHING``, ``I_MODE``."""
    eps = TIME_EPS_S
    require = params[P_REQUIRE_DISPLACEMENT] != 0.0
    interlock = params[P_INTERLOCK]
    release = params[P_INTERLOCK] - params[P_HYSTERESIS]
    safe_line = 1 if params[P_SAFE_IS_PRESSURE] != 0.0 else 0
    members, channels = latched.shape
    for m in range(members):
        for c in range(channels):
            # Interlock first: its hysteresis state must follow the measurement in every
            # mode.
            inhibit = H_NONE
            d = f[F_DISPLACEMENT_M, m, c]
            d_t = f[F_DISPLACEMENT_T, m, c]
            has = not math.isnan(d_t)
            if not has:
                inhibit = H_NO_DISPLACEMENT if require else H_NONE
            elif t_s - d_t > params[P_DISPLACEMENT_TIMEOUT] + eps:
                inhibit = H_STALE if require else H_NONE
            elif not math.isfinite(d):
                inhibit = H_INVALID
            if has and math.isfinite(d):
                if d > interlock:
                    if i[I_INTERLOCKED, m, c] == 0:
                        i[I_INTERLOCK_TRIPS, m, c] += 1
                    i[I_INTERLOCKED, m, c] = 1
                elif d < release:
                    i[I_INTERLOCKED, m, c] = 0
            interlocked = i[I_INTERLOCKED, m, c] == 1
            if interlocked:
                inhibit = H_INTERLOCK
            last = f[F_LAST_COMMAND_T, m, c]
            if estop[m]:
                mode = M_EMERGENCY_STOP
            elif math.isnan(last):
                mode = M_WATCHDOG if i[I_WATCHDOG_TRIPPED, m, c] == 1 else M_IDLE
            elif t_s - last > params[P_COMMAND_TIMEOUT] + eps:
                i[I_WATCHDOG_TRIPS, m, c] += 1
                i[I_WATCHDOG_TRIPPED, m, c] = 1
                _clear(f, i, m, c)
                mode = M_WATCHDOG
            elif inhibit != H_NONE:
                mode = M_INTERLOCK if interlocked else M_PRESSURE_INHIBITED
            else:
                mode = M_ACTIVE
            if latched[m, c]:
                _clear(f, i, m, c)
                if mode != M_EMERGENCY_STOP:
                    mode = M_MOTION_LATCH
            # The line: the old regulator zeroed, the solenoid switched, its time waited,
            # and only then the new regulator set; a zero demand keeps the line.
            pressure = f[F_DEMAND_P, m, c]
            vacuum = f[F_DEMAND_V, m, c]
            line = i[I_LINE_IS_PRESSURE, m, c]
            going_safe = (mode == M_EMERGENCY_STOP or mode == M_IDLE or mode == M_WATCHDOG
                          or mode == M_MOTION_LATCH)
            if going_safe:
                pressure = 0.0
                vacuum = 0.0
                target = safe_line
                f[F_DECISION, m, c] = 0.0
                f[F_DECISION_T, m, c] = math.nan
            else:
                if mode == M_INTERLOCK or mode == M_PRESSURE_INHIBITED:
                    pressure = 0.0
                # The line follows the demand averaged over the decision time (a first-order
                # filter of the net demand; the first demand after rest is taken as it is),
                # with hysteresis: it leaves a line only for an average the other line's
                # regulator can produce, and only once it has held the line the minimum dwell.
                # Until then the channel stays on its line at that line's demand. Going safe
                # (the branch above) never waits.
                decided_t = f[F_DECISION_T, m, c]
                demand = pressure + vacuum
                if math.isnan(decided_t):
                    decision = demand
                else:
                    gain = 1.0
                    if params[P_DECISION_TIME] > 0.0:
                        gain = min(1.0, (t_s - decided_t) / params[P_DECISION_TIME])
                    decision = f[F_DECISION, m, c] + gain * (demand - f[F_DECISION, m, c])
                f[F_DECISION, m, c] = decision
                f[F_DECISION_T, m, c] = t_s
                want = line
                if line == 0 and pressure > 0.0 and decision >= params[P_PRESSURE_SWITCH_MIN]:
                    want = 1
                elif line == 1 and vacuum < 0.0 and decision <= params[P_VACUUM_SWITCH_MIN]:
                    want = 0
                target = line
                if want != line:
                    since_line = f[F_LINE_SINCE, m, c]
                    if (math.isnan(since_line)
                            or t_s - since_line + eps >= params[P_MIN_DWELL]):
                        target = want
            if target != line:
                i[I_LINE_IS_PRESSURE, m, c] = target
                f[F_SWITCH_SINCE, m, c] = t_s
                # Going safe starts no dwell (NaN); the first switch from rest (from a line
                # held since going safe) neither (-inf: the next switch may come at once and
                # starts it), so a controller's start-up transient is not held a dwell.
                if going_safe:
                    f[F_LINE_SINCE, m, c] = math.nan
                elif math.isnan(f[F_LINE_SINCE, m, c]):
                    f[F_LINE_SINCE, m, c] = -math.inf
                else:
                    f[F_LINE_SINCE, m, c] = t_s
                i[I_LINE_SWITCHES, m, c] += 1
            switching = False
            since = f[F_SWITCH_SINCE, m, c]
            if not math.isnan(since):
                if t_s - since + eps >= params[P_SWITCH_TIME]:
                    f[F_SWITCH_SINCE, m, c] = math.nan
                else:
                    switching = True
            if switching:
                f[F_OUT_P, m, c] = 0.0
                f[F_OUT_V, m, c] = 0.0
                f[F_APPLIED, m, c] = 0.0
                if mode == M_ACTIVE:
                    mode = M_SWITCHING
            elif target == 1:
                f[F_OUT_P, m, c] = pressure
                f[F_OUT_V, m, c] = 0.0
                f[F_APPLIED, m, c] = pressure
            else:
                f[F_OUT_P, m, c] = 0.0
                f[F_OUT_V, m, c] = vacuum
                f[F_APPLIED, m, c] = vacuum
            i[I_SWITCHING, m, c] = 1 if switching else 0
            i[I_MODE, m, c] = mode
            i[I_INHIBIT, m, c] = inhibit


#: what tick_loops calls (its compiled copy calls the compiled one)
_clear = _clear_demand


def clear_demand(f: np.ndarray, i: np.ndarray, mask: np.ndarray) -> None:
    """Forget the demands of the (member, channel) elements in ``mask`` (what the tick's own
    clearing does to one element, for the core's resets: e-stop, clock jumps, motion latch)."""
    for m, c in zip(*np.nonzero(mask)):
        _clear_demand(f, i, int(m), int(c))


# ------------------------------------------------------------------------------ dispatch

def _compile():
    numba = load_numba()
    if numba is None:
        return None
    jit = numpy_rounding_jit(numba)
    block = jit(submit_block)
    clear = jit(_clear_demand)
    # copies calling the compiled parts (globals, not closures: numba's disk cache of a closure
    # is keyed on its cells' pickles, which differ in every process: it never hit)
    half = jit(with_globals(submit_half, _block=block))
    pairs = jit(with_globals(submit_pairs_loops, _block=block))
    tick_compiled = jit(with_globals(tick_loops, _clear=clear))
    displacements = jit(submit_displacements_loops)
    # Loaded (or compiled once per machine) at import: no tick pays for it.
    state = 'f8[:, :, ::1], i8[:, :, ::1], f8[::1]'
    half.compile(f'i8({state}, i8, i8, b1, f8, f8, f8, b1)')
    pairs.compile(f'void({state}, f8, f8[:, ::1], f8[:, ::1], b1[::1], i8[:, :, ::1])')
    tick_compiled.compile(f'void({state}, f8, b1[::1], b1[:, ::1])')
    displacements.compile('void(f8[:, :, ::1], i8[:, :, ::1], f8, f8[:, ::1], b1[:, ::1])')
    return half, pairs, tick_compiled, displacements


_COMPILED = _compile()


def compiled() -> bool:
    """Whether the compiled rules are in use (else the same loops, interpreted)."""
    return _COMPILED is not None


def compiled_kernels():
    """The compiled (submit_pairs, submit_displacements, tick), for a caller that composes them
    into a compiled step of its own (the simulator's); None when the kernels are off."""
    if _COMPILED is None:
        return None
    return _COMPILED[1], _COMPILED[3], _COMPILED[2]


def submit_half_fast(f, i, params, m, c, is_pressure, t_s, stamp_s, value, estop) -> int:
    """:func:`submit_half`, compiled when numba is there."""
    if _COMPILED is None:
        return submit_half(f, i, params, m, c, is_pressure, t_s, stamp_s, value, estop)
    return int(_COMPILED[0](f, i, params, m, c, bool(is_pressure), float(t_s), float(stamp_s),
                            float(value), bool(estop)))


def submit_pairs(f, i, params, t_s, pressure, vacuum, estop, verdicts) -> None:
    """Both commands of every (member, channel) at ``t_s`` (compiled when it can)."""
    if _COMPILED is None:
        submit_pairs_loops(f, i, params, t_s, pressure, vacuum, estop, verdicts)
    else:
        _COMPILED[1](f, i, params, t_s, pressure, vacuum, estop, verdicts)


def submit_displacements(f, i, t_s, displacement, arrived) -> None:
    """The displacements that arrived at ``t_s`` (compiled when it can)."""
    if _COMPILED is None:
        submit_displacements_loops(f, i, t_s, displacement, arrived)
    else:
        _COMPILED[3](f, i, t_s, displacement, arrived)


def tick(f, i, params, t_s, estop, latched) -> None:
    """The tick of every (member, channel) at ``t_s`` (compiled when it can)."""
    if _COMPILED is None:
        tick_loops(f, i, params, t_s, estop, latched)
    else:
        _COMPILED[2](f, i, params, t_s, estop, latched)
