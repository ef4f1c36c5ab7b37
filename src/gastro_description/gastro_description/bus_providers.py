"""Buses named ``<provider>:<options>`` in a node's ``bus`` parameter, found by entry point.

``bus:=/dev/i2c-1`` (or ``1``) is a real adapter; ``bus:=fake:period_s=4`` (or ``fake``) asks
the provider
``fake`` of the node's entry-point group (``gastro_sensors.buses``, ``gastro_actuation.buses``)
for a bus. The test package gastro_testing provides ``fake`` (the register-level fakes of the
whole rig) when it is installed; the runtime packages hold no fake and need not know it.
"""

from __future__ import annotations

import re
from importlib.metadata import entry_points

__all__ = ['BusProviderError', 'open_provided_bus', 'split_provider_spec']

# ``fake`` alone too: on a ROS command line ``bus:=fake:`` would parse as a YAML mapping.
_PROVIDER_SPEC = re.compile(r'^(?P<name>[A-Za-z][A-Za-z0-9_]*)(?::(?P<options>.*))?$', re.S)


class BusProviderError(LookupError):
    """No installed package provides the bus named, or the provider refused its options."""


def split_provider_spec(spec: str) -> tuple[str, str] | None:
    """``'fake:a=1'`` -> ``('fake', 'a=1')``, ``'fake'`` -> ``('fake', '')``; a device path or
    bus number -> None."""
    match = _PROVIDER_SPEC.match(str(spec).strip())
    return (match['name'], match['options'] or '') if match else None


def open_provided_bus(group: str, spec: str, **context: object) -> object:
    """Open the bus ``spec`` names through its provider in ``group``, passing ``context``.

    Raises :class:`BusProviderError` naming the provider, what is installed, and the problem.
    """
    split = split_provider_spec(spec)
    if split is None:
        raise BusProviderError(f'not a provider bus spec: {spec!r} (expected name:options)')
    name, options = split
    providers = {point.name: point for point in entry_points(group=group)}
    if name not in providers:
        installed = ', '.join(sorted(providers)) or 'none installed'
        hint = ' (install gastro_testing for the register-level fakes)' if name == 'fake' else ''
        raise BusProviderError(f'bus {spec!r}: no bus provider {name!r} in {group} '
                               f'({installed}){hint}')
    try:
        return providers[name].load()(options, **context)
    except ValueError as exc:
        raise BusProviderError(f'bus {spec!r}: {exc}') from None
