"""Run metadata stored in every recorded bag, and read back by the analysis to group runs.

Pure module (no rclpy). A run is described by a :class:`RunInfo`; the recorder stores it twice,
both readable without gastro:

* in metadata.yaml ``custom_data`` (rosbag2's own free-form map; rosbags' MCAP writer also copies
  metadata.yaml into each split's ``rosbag2`` metadata record) under the key ``gastro.run_info``;
* as ``std_msgs/msg/String`` messages holding the same JSON on ``<namespace>/run_info``, the
  first message of the bag, so Foxglove / PlotJuggler show it beside the data. What the
  recorder learns during the run (the sensor chain, the bag-time counts) is written again:
  the last run_info message, and metadata.yaml, hold the complete run info.

Besides what the run's parameters say, the recorder fills two sections, both JSON objects at
the top level of the run info:

``sensor_chain``
    The displacement sensor chain the run's data went through, from the sensors node's own
    parameters (fetched over its parameter service once the node appears)::

        {"filter_cutoff_hz": 10.0, "filter_order": 2, "rate_hz": 100.0,
         "node": "/gastro/sensors", "source": "sensors node parameters"}

    ``filter_cutoff_hz`` 0 means the sensors node's low-pass was off. The values are those
    first read; a later change of one of these parameters (the sensors node takes them while
    running) is appended to ``changes`` as ``{"stamp_ns", "name", "value"}`` (bag time), and a
    new run_info message is written then. Without a sensors node
    (the simulator publishes the displacements itself) or when its parameters could not be
    read, the section is ``{"source": "not recorded", "reason": "..."}``: the sensor chain of
    that run is unknown, and a reader must estimate it or name its assumption.
``bag_time``
    How the messages were stamped: ``clock`` ("sim" or "wall"), ``rule`` (in words) and, on sim
    time, ``first_clock_ns``, ``held_before_first_clock`` (stamped with the first /clock time)
    and ``dropped_before_first_clock`` (see :mod:`gastro_bags.bag_time`).
``continues_from``
    Empty for a run's first bag. In a bag the recorder started after an interruption (a
    failure to write, or its process restarted by scripts/launch.sh): ``previous_bag``,
    ``reason``, ``stopped_at`` (UTC) and ``messages_not_recorded`` (taken and dropped while
    nothing could be written; null when the process itself had died).
"""

from __future__ import annotations

import json
import subprocess
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    'CUSTOM_DATA_KEY',
    'RUN_INFO_TOPIC',
    'RUN_INFO_TYPE',
    'SENSOR_CHAIN_FROM_NODE',
    'SENSOR_CHAIN_NOT_RECORDED',
    'RunInfo',
    'RunInfoError',
    'SENSOR_CHAIN_PARAMETERS',
    'git_revision',
    'parse_key_values',
    'sensor_chain_from_parameters',
    'sensor_chain_not_recorded',
]

CUSTOM_DATA_KEY = 'gastro.run_info'
#: ``sensor_chain['source']`` when the sensors node's parameters were read, and when not
SENSOR_CHAIN_FROM_NODE = 'sensors node parameters'
SENSOR_CHAIN_NOT_RECORDED = 'not recorded'
#: the sensors node's parameter behind each ``sensor_chain`` key (gastro_sensors.node)
SENSOR_CHAIN_PARAMETERS = {'filter_cutoff_hz': 'filter_cutoff_hz',
                           'filter_order': 'filter_order', 'rate_hz': 'rate_hz'}
#: relative to the recorder's namespace (so /gastro/run_info in the standard graph)
RUN_INFO_TOPIC = 'run_info'
RUN_INFO_TYPE = 'std_msgs/msg/String'


class RunInfoError(ValueError):
    """Run metadata that cannot be parsed (a key=value without '=', bad JSON)."""


@dataclass(frozen=True)
class RunInfo:
    """What was run: controller, preset, parameters, code revision, seed, free-form keys, the
    sensor chain and how the bag was stamped (see the module docstring)."""

    controller: str = ''
    preset: str = ''
    reference: str = ''
    seed: int | None = None
    git_revision: str = ''
    started_at: str = ''
    parameters: Mapping[str, Any] = field(default_factory=dict)
    extra: Mapping[str, str] = field(default_factory=dict)
    sensor_chain: Mapping[str, Any] = field(default_factory=dict)
    bag_time: Mapping[str, Any] = field(default_factory=dict)
    continues_from: Mapping[str, Any] = field(default_factory=dict)

    def to_json(self) -> str:
        return json.dumps({
            'controller': self.controller, 'preset': self.preset, 'reference': self.reference,
            'seed': self.seed, 'git_revision': self.git_revision, 'started_at': self.started_at,
            'parameters': dict(self.parameters), 'extra': dict(self.extra),
            'sensor_chain': dict(self.sensor_chain), 'bag_time': dict(self.bag_time),
            'continues_from': dict(self.continues_from),
        }, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> RunInfo:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise RunInfoError(f'run info is not JSON: {exc.msg} at {exc.pos}') from None
        if not isinstance(data, dict):
            raise RunInfoError('run info must be a JSON object')
        seed = data.get('seed')
        return cls(
            controller=str(data.get('controller') or ''),
            preset=str(data.get('preset') or ''),
            reference=str(data.get('reference') or ''),
            seed=int(seed) if isinstance(seed, int) else None,
            git_revision=str(data.get('git_revision') or ''),
            started_at=str(data.get('started_at') or ''),
            parameters=dict(data.get('parameters') or {}),
            extra={str(k): str(v) for k, v in (data.get('extra') or {}).items()},
            sensor_chain=_mapping(data.get('sensor_chain')),
            bag_time=_mapping(data.get('bag_time')),
            continues_from=_mapping(data.get('continues_from')),
        )

    def get(self, key: str, default: str = '') -> str:
        """A field or an extra key as text (``food_volume_ml``, ``controller``, ...)."""
        if key in ('controller', 'preset', 'reference', 'git_revision', 'started_at'):
            return getattr(self, key) or default
        if key == 'seed':
            return default if self.seed is None else str(self.seed)
        return self.extra.get(key, default)


def sensor_chain_from_parameters(node: str, values: Mapping[str, Any]) -> dict[str, Any]:
    """The ``sensor_chain`` section from the sensors node's parameter values (by parameter
    name); a parameter the node did not have is null."""
    chain: dict[str, Any] = {key: values.get(parameter)
                             for key, parameter in SENSOR_CHAIN_PARAMETERS.items()}
    chain.update(node=node, source=SENSOR_CHAIN_FROM_NODE, changes=[])
    return chain


def sensor_chain_not_recorded(reason: str) -> dict[str, Any]:
    """The ``sensor_chain`` section when the run does not say which chain it went through."""
    return {'source': SENSOR_CHAIN_NOT_RECORDED, 'reason': reason}


def _mapping(value: object) -> dict[str, Any]:
    """A section of the run info: an object, or empty (a bag written before it existed)."""
    return dict(value) if isinstance(value, dict) else {}


def parse_key_values(entries: Iterable[str]) -> dict[str, str]:
    """``['food_volume_ml=40', 'note=repeat 2']`` -> dict; an entry without '=' is an error."""
    result: dict[str, str] = {}
    for entry in entries:
        if not entry:
            continue
        key, separator, value = entry.partition('=')
        key = key.strip()
        if not separator or not key:
            raise RunInfoError(f'expected key=value, got {entry!r}')
        result[key] = value.strip()
    return result


def git_revision(directory: str | Path | None = None) -> str:
    """``git describe --always --dirty`` of ``directory``, or 'unknown' outside a checkout."""
    try:
        completed = subprocess.run(
            ['git', 'describe', '--always', '--dirty', '--abbrev=12'],
            cwd=str(directory) if directory else None, capture_output=True, text=True,
            timeout=5.0, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return 'unknown'
    revision = completed.stdout.strip()
    return revision if completed.returncode == 0 and revision else 'unknown'
