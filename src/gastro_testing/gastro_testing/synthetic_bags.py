"""Synthetic gastro runs with known figures, written with rosbags (test fixtures, benchmark).

Pure module (no rclpy). The run follows the contract of shared/DESIGN.md section 3: a travelling
sinusoid reference with preview points, displacements = reference + a known per-channel bias
(so the RMSE of channel i is exactly ``|bias_i|``), a control force of known amplitude on
/control/state (and the matching pressure/vacuum commands), and /diagnostics with scripted
watchdog and stale episodes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from gastro_description.diagnostics import CONDITION_KEY, Condition
from gastro_description.rig import Rig

__all__ = ['RUN_INFO_CUSTOM_DATA_KEY', 'RunInfoLike', 'SyntheticRun', 'reference_value',
           'write_synthetic_bag']

#: Where the recorder keeps the run's metadata in the bag's metadata.yaml (custom_data). Written
#: here from the format, not imported from the recorder, so a change there fails the tests.
RUN_INFO_CUSTOM_DATA_KEY = 'gastro.run_info'


class RunInfoLike(Protocol):
    """Run metadata as the recorder writes it (``gastro_bags.run_info.RunInfo``)."""

    def to_json(self) -> str: ...


@dataclass(frozen=True)
class SyntheticRun:
    """What to synthesise. Times in s, lengths in m, forces in N."""

    duration_s: float = 60.0
    rate_hz: float = 50.0
    frequency_hz: float = 0.05
    amplitude_m: float = 0.004
    offset_m: float = 0.006
    wave_speed_m_s: float = 0.002
    preview_points: int = 11
    preview_dt_s: float = 0.1
    bias_m: Sequence[float] = ()
    force_amplitude_n: float = 2.0
    commands: bool = True
    state: bool = True
    #: (status name, level, condition, start_s, end_s): one episode per entry; the condition
    #: (gastro_description.diagnostics.Condition) is the status's ``condition`` key and message
    episodes: Sequence[tuple[str, int, str, float, float]] = ()
    #: (channel, start_s, end_s): that channel publishes no displacement in [start, end)
    dropout: tuple[str, float, float] | None = None
    run_info: RunInfoLike | None = None
    #: (channel, start_s, end_s, force_n, shortfall_m): that channel publishes contact_force
    #: (WrenchStamped; 0 N outside [start, end)) and, inside, measures shortfall_m below its
    #: reference (the contents hold the ring back)
    contact: tuple[tuple[str, float, float, float, float], ...] = ()
    start_s: float = 100.0
    storage: str = 'mcap'


def reference_value(run: SyntheticRun, t_s: np.ndarray | float, lag_s: float) -> np.ndarray:
    """The synthetic reference: offset until the wave arrives, then the travelling sinusoid."""
    elapsed = np.asarray(t_s, dtype=float) - run.start_s - lag_s
    phase = 2 * math.pi * run.frequency_hz * elapsed
    return np.where(elapsed >= 0, run.offset_m + run.amplitude_m * np.sin(phase), run.offset_m)


def _reference_velocity(run: SyntheticRun, t_s: np.ndarray, lag_s: float) -> np.ndarray:
    elapsed = np.asarray(t_s, dtype=float) - run.start_s - lag_s
    omega = 2 * math.pi * run.frequency_hz
    return np.where(elapsed >= 0, run.amplitude_m * omega * np.cos(omega * elapsed), 0.0)


def write_synthetic_bag(path: str | Path, rig: Rig, run: SyntheticRun,
                        *, namespace: str = '/gastro') -> int:
    """Write ``run`` as a rosbag2 bag at ``path``; returns the number of messages."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    names = rig.channel_names
    positions = np.array([channel.position_m for channel in rig.channels])
    lags = (positions - positions[0]) / run.wave_speed_m_s
    bias = np.zeros(len(names)) if not run.bias_m else np.asarray(run.bias_m, dtype=float)
    plugin = StoragePlugin.MCAP if run.storage == 'mcap' else StoragePlugin.SQLITE3
    Time = types['builtin_interfaces/msg/Time']
    Duration = types['builtin_interfaces/msg/Duration']
    Header = types['std_msgs/msg/Header']
    Range = types['sensor_msgs/msg/Range']
    JointTrajectory = types['trajectory_msgs/msg/JointTrajectory']
    Point = types['trajectory_msgs/msg/JointTrajectoryPoint']
    JointState = types['sensor_msgs/msg/JointState']
    FluidPressure = types['sensor_msgs/msg/FluidPressure']
    DiagnosticArray = types['diagnostic_msgs/msg/DiagnosticArray']
    DiagnosticStatus = types['diagnostic_msgs/msg/DiagnosticStatus']
    KeyValue = types['diagnostic_msgs/msg/KeyValue']
    String = types['std_msgs/msg/String']
    serialize = store.serialize_cdr

    def stamp(t: float) -> object:
        nanoseconds = int(round(t * 1e9))
        return Time(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)

    def header(t: float, frame: str = '') -> object:
        return Header(stamp=stamp(t), frame_id=frame)

    count = 0
    with Writer(Path(path), version=9, storage_plugin=plugin) as writer:
        if run.run_info is not None:
            writer.set_custom_data(RUN_INFO_CUSTOM_DATA_KEY, run.run_info.to_json())
        c_info = writer.add_connection(f'{namespace}/run_info', 'std_msgs/msg/String',
                                       typestore=store)
        c_ref = writer.add_connection(f'{namespace}/reference',
                                      'trajectory_msgs/msg/JointTrajectory', typestore=store)
        c_disp = [writer.add_connection(f'{namespace}/{n}/displacement', 'sensor_msgs/msg/Range',
                                        typestore=store) for n in names]
        c_state = writer.add_connection(f'{namespace}/control/state',
                                        'sensor_msgs/msg/JointState', typestore=store)
        c_p = [writer.add_connection(f'{namespace}/{n}/pressure_cmd',
                                     'sensor_msgs/msg/FluidPressure', typestore=store)
               for n in names]
        c_v = [writer.add_connection(f'{namespace}/{n}/vacuum_cmd',
                                     'sensor_msgs/msg/FluidPressure', typestore=store)
               for n in names]
        c_diag = writer.add_connection('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray',
                                       typestore=store)
        Wrench = types['geometry_msgs/msg/Wrench']
        WrenchStamped = types['geometry_msgs/msg/WrenchStamped']
        Vector3 = types['geometry_msgs/msg/Vector3']
        c_contact = {entry[0]: writer.add_connection(
            f'{namespace}/{entry[0]}/contact_force', 'geometry_msgs/msg/WrenchStamped',
            typestore=store) for entry in run.contact}

        def put(connection: object, t: float, message: object, msgtype: str) -> None:
            nonlocal count
            writer.write(connection, int(round(t * 1e9)), serialize(message, msgtype))
            count += 1

        if run.run_info is not None:
            put(c_info, run.start_s, String(data=run.run_info.to_json()), 'std_msgs/msg/String')
        ticks = int(round(run.duration_s * run.rate_hz))
        offsets = np.arange(run.preview_points) * run.preview_dt_s
        areas = np.array([channel.effective_area_m2 for channel in rig.channels])
        next_diagnostics = run.start_s
        for tick in range(ticks):
            t = run.start_s + tick / run.rate_hz
            when = t + offsets
            points = []
            for k, offset in enumerate(offsets):
                points.append(Point(
                    positions=np.array([reference_value(run, when[k], lag) for lag in lags],
                                       dtype=float),
                    velocities=np.array([_reference_velocity(run, when[k], lag)
                                         for lag in lags], dtype=float),
                    accelerations=np.zeros(len(names)), effort=np.zeros(0),
                    time_from_start=Duration(sec=int(offset),
                                             nanosec=int(round((offset % 1) * 1e9)))))
            put(c_ref, t, JointTrajectory(header=header(t), joint_names=list(names),
                                          points=points), 'trajectory_msgs/msg/JointTrajectory')
            measured = np.array([reference_value(run, t, lag) for lag in lags]) + bias
            for channel, begin, end, force_n, shortfall in run.contact:
                touching = begin <= t - run.start_s < end
                if touching:
                    measured[names.index(channel)] -= shortfall
                put(c_contact[channel], t, WrenchStamped(
                    header=header(t, channel),
                    wrench=Wrench(force=Vector3(x=force_n if touching else 0.0, y=0.0, z=0.0),
                                  torque=Vector3(x=0.0, y=0.0, z=0.0))),
                    'geometry_msgs/msg/WrenchStamped')
            for index in range(len(names)):
                if run.dropout is not None and run.dropout[0] == names[index] and \
                        run.dropout[1] <= t - run.start_s < run.dropout[2]:
                    continue
                put(c_disp[index], t, Range(
                    header=header(t, names[index]), radiation_type=1, field_of_view=0.1,
                    min_range=0.0, max_range=0.018, range=float(measured[index]),
                    variance=0.0), 'sensor_msgs/msg/Range')
            force = run.force_amplitude_n * np.sin(2 * math.pi * run.frequency_hz *
                                                   (t - run.start_s - lags))
            if run.state:
                put(c_state, t, JointState(
                    header=header(t), name=list(names), position=measured,
                    velocity=np.zeros(len(names)), effort=force), 'sensor_msgs/msg/JointState')
            if run.commands:
                for index in range(len(names)):
                    pressure = max(force[index], 0.0) / areas[index]
                    vacuum = min(force[index], 0.0) / areas[index]
                    put(c_p[index], t, FluidPressure(header=header(t), fluid_pressure=pressure,
                                                     variance=0.0),
                        'sensor_msgs/msg/FluidPressure')
                    put(c_v[index], t, FluidPressure(header=header(t), fluid_pressure=vacuum,
                                                     variance=0.0),
                        'sensor_msgs/msg/FluidPressure')
            if t >= next_diagnostics:
                next_diagnostics += 0.5
                statuses = []
                elapsed = t - run.start_s
                for name in dict.fromkeys(episode[0] for episode in run.episodes):
                    active = [(level, condition) for n, level, condition, begin, end
                              in run.episodes if n == name and begin <= elapsed < end]
                    level, condition = active[0] if active else (0, Condition.OK)
                    statuses.append(DiagnosticStatus(
                        level=level, name=name, message=condition, hardware_id='synthetic',
                        values=[KeyValue(key=CONDITION_KEY, value=condition),
                                KeyValue(key='t', value=f'{elapsed:.3f}')]))
                put(c_diag, t, DiagnosticArray(header=header(t), status=statuses),
                    'diagnostic_msgs/msg/DiagnosticArray')
    return count


def channel_lags(rig: Rig, run: SyntheticRun) -> Mapping[str, float]:
    """The per-channel lag (s) the synthetic reference uses."""
    positions = np.array([channel.position_m for channel in rig.channels])
    lags = (positions - positions[0]) / run.wave_speed_m_s
    return dict(zip(rig.channel_names, lags.tolist()))
