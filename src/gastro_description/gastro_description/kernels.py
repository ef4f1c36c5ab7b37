"""The compiled kernels' one switch and one way of compiling them (pure; numba is optional).

Every per-tick core (controller, motion check, safety rules, sensors low-pass, wave sample,
plant step) is an element-by-element loop that numba compiles when it is installed and wanted,
with a numpy fallback that gives the same numbers. ``GASTRO_NUMBA=0`` (or the simulator's
older ``GASTRO_SIM_NUMBA=0``) turns every kernel off at once.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from types import FunctionType, ModuleType

__all__ = ['kernels_wanted', 'load_numba', 'numpy_rounding_jit', 'with_globals']


def kernels_wanted() -> bool:
    """Compiled kernels on (default) unless ``GASTRO_NUMBA=0`` or ``GASTRO_SIM_NUMBA=0``."""
    return (os.environ.get('GASTRO_NUMBA', '1') != '0'
            and os.environ.get('GASTRO_SIM_NUMBA', '1') != '0')


def load_numba() -> ModuleType | None:
    """numba when kernels are wanted and it is installed, else None (the numpy paths run)."""
    if not kernels_wanted():
        return None
    try:
        import numba
    except ImportError:
        return None
    return numba


def numpy_rounding_jit(numba: ModuleType, *, nogil: bool = False) -> Callable:
    """numba's ``njit`` as every kernel here uses it.

    Cached on disk (compiled once per machine, in ``make build``; loaded at import after that);
    no fastmath, so a kernel rounds as its numpy fallback does; numpy's error model, so a
    division by zero gives inf / NaN as numpy does (the callers' finite checks report it)
    instead of raising from inside the kernel. ``nogil``: the kernel releases the GIL (so that
    threads can step independent arrays at once).
    """
    return numba.njit(cache=True, fastmath=False, error_model='numpy', nogil=nogil)


def with_globals(function: Callable, **names: object) -> Callable:
    """A copy of ``function`` that sees ``names`` instead of its module's globals of those names.

    How a kernel that calls other kernels gets their compiled versions: numba resolves the
    globals a function reads when it compiles it. (A closure would do the same, but numba keys
    a closure's disk cache on pickles of its cells, which differ in every process: the cached
    machine code would never be found again.)
    """
    copy = FunctionType(function.__code__, {**function.__globals__, **names}, function.__name__,
                        function.__defaults__, function.__closure__)
    copy.__qualname__ = function.__qualname__
    copy.__module__ = function.__module__
    copy.__doc__ = function.__doc__
    copy.__kwdefaults__ = function.__kwdefaults__
    return copy
