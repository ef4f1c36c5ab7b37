"""The one registry of control laws: every list of law names is derived from :data:`LAWS`.

Pure and light (standard library only, nothing imported until a law is asked for), so that a
module that only needs the names (the console's menu, a CLI's choices, parameter validation)
does not load numpy, scipy or numba. Adding a law is its module plus one line here; removing
the line makes the law unknown everywhere, with :class:`UnknownLawError` naming it.

Each entry maps the law's name to where its class lives, ``'package.module:Class'``; the class
is built as ``Class(plant, config)`` (see :mod:`gastro_control.laws`).
"""

from __future__ import annotations

import importlib

__all__ = ['LAWS', 'LAW_NAMES', 'UnknownLawError', 'check_law_name', 'law_class']

#: name -> 'module:Class', in the order menus and tables list them (one line per law)
LAWS: dict[str, str] = {
    'fh_sdre': 'gastro_control.law_fh_sdre:FhSdreLaw',
    'fl_lqr': 'gastro_control.law_fl_lqr:FeedbackLinearizationLaw',
    'pd': 'gastro_control.law_pd:PdLaw',
    'open_loop': 'gastro_control.law_open_loop:OpenLoopLaw',
    'pid': 'gastro_control.law_pid:PidLaw',
    'admittance_fh_sdre': 'gastro_control.law_admittance:AdmittanceFhSdreLaw',
    'admittance_fl_lqr': 'gastro_control.law_admittance:AdmittanceFlLqrLaw',
    'admittance_pd': 'gastro_control.law_admittance:AdmittancePdLaw',
}

#: every law's name, in registry order (derived from LAWS at import)
LAW_NAMES: tuple[str, ...] = tuple(LAWS)


class UnknownLawError(ValueError):
    """A law name that is not in the registry (:data:`LAWS`)."""


def check_law_name(name: str) -> str:
    """``name`` if the registry has it, else :class:`UnknownLawError` naming it and the known."""
    if name not in LAWS:
        raise UnknownLawError(f'unknown controller {name!r} (known: {", ".join(LAWS)})')
    return name


def law_class(name: str) -> type:
    """The class that implements law ``name`` (imported on first use)."""
    module_name, _, class_name = LAWS[check_law_name(name)].partition(':')
    return getattr(importlib.import_module(module_name), class_name)
