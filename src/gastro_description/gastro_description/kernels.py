"""The compiled kernels' one switch and one way of compiling them (pure; numba is optional).

Every per-tick core (controller, motion check, safety rules, sensors low-pass, wave sample,
plant step) is an element-by-element loop that numba compiles when it is installed and wanted,
with a numpy fallback that gives the same numbers. ``GASTRO_NUMBA=0`` (or the simulator's
older ``GASTRO_SIM_NUMBA=0``) turns every kernel off at once.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from types import FunctionType, ModuleType

__all__ = ['compiled_or_python', 'drop_stale_cache', 'kernels_wanted', 'load_numba',
           'numpy_rounding_jit', 'renamed', 'with_globals']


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


def compiled_or_python(function: Callable, *signatures: str, nogil: bool = False,
                       inline: bool = False) -> Callable:
    """``function`` compiled (:func:`numpy_rounding_jit`, ``signatures`` compiled or loaded from
    the cache now) when kernels are on, else ``function`` itself: one source, run compiled or
    interpreted, so no second copy of its arithmetic exists to keep equal. ``inline``: numba
    inlines it into every compiled caller (a small per-element function called in a hot loop:
    no call, and the caller's loop optimised across it); Python calls it as any other."""
    numba = load_numba()
    if numba is None:
        return function
    if inline:
        kernel = numba.njit(cache=True, fastmath=False, error_model='numpy', nogil=nogil,
                            inline='always')(function)
    else:
        kernel = numpy_rounding_jit(numba, nogil=nogil)(function)
    for signature in signatures:
        kernel.compile(signature)
    return kernel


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


def renamed(function: FunctionType, qualname: str) -> FunctionType:
    """``function`` (a copy from :func:`with_globals`) under another qualified name: numba keys
    a function's disk cache on its module and qualified name, so each copy that sees other
    globals needs its own name, or one copy would load another's machine code."""
    function.__qualname__ = qualname
    return function


def drop_stale_cache(dispatcher: object, *, sources: Sequence[Path | str]) -> bool:
    """Empty ``dispatcher``'s on-disk cache when one of ``sources`` (the files of what it
    compiles in) changed after the cache was written: numba would load the old machine code,
    its cache checks only the file of the function itself. Call it before the dispatcher's
    first compile or call. Returns whether it did."""
    cache = getattr(dispatcher, '_cache', None)     # numba's per-function cache (no public name)
    if cache is None or not hasattr(cache, 'cache_path'):
        return False
    function = dispatcher.py_func
    # numba names the index <module>.<qualname>-<first line>.py<version>.nbi: older indexes of
    # the same function (it started at another line) stay behind and do not count
    name = (f'{function.__module__.rsplit(".", 1)[-1]}.{function.__qualname__}-'
            f'{function.__code__.co_firstlineno}.')
    written = [path.stat().st_mtime for path in Path(cache.cache_path).glob(name + '*nbi')]
    if not written:
        return False
    newest = max((Path(source).resolve().stat().st_mtime for source in sources), default=0.0)
    if newest <= min(written):
        return False
    cache.flush()
    return True
