"""The compiled kernels' one switch and one way of compiling them (pure; numba is optional).

Every per-tick core (controller, motion check, safety rules, sensors low-pass, wave sample,
plant step) is an element-by-element loop that numba compiles when it is installed and wanted,
with a numpy fallback that gives the same numbers. ``GASTRO_NUMBA=0`` (or the simulator's
older ``GASTRO_SIM_NUMBA=0``) turns every kernel off at once.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from types import ModuleType

__all__ = ['kernels_wanted', 'load_numba', 'numpy_rounding_jit']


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


def numpy_rounding_jit(numba: ModuleType) -> Callable:
    """numba's ``njit`` as every kernel here uses it.

    Cached on disk (compiled once per machine, in ``make build``; loaded at import after that);
    no fastmath, so a kernel rounds as its numpy fallback does; numpy's error model, so a
    division by zero gives inf / NaN as numpy does (the callers' finite checks report it)
    instead of raising from inside the kernel.
    """
    return numba.njit(cache=True, fastmath=False, error_model='numpy')
