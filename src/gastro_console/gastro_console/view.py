"""What the console shows, as plain data (pure: no rclpy, every time passed in).

:class:`ConsoleModel` takes the contract's signals (displacements, the reference's current point,
pressure / vacuum commands, contact forces, diagnostics) and keeps per channel a decimated
reference line, a measured line (m) and a contact-force line (N) for the last ``window_s``
seconds, the latest commands against the rig limits, the
graph's status (controller, wave, recording, e-stop) and the alarms. :meth:`ConsoleModel.frame`
gives a client what it has not seen yet, so a slow client takes fewer, larger frames and never
makes the model wait.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gastro_console.alarms import AlarmModel, DiagnosticSample
from gastro_console.ring import DisplayTable
from gastro_description.diagnostics import CONDITION_KEY, Condition, Status

__all__ = ['ClientCursor', 'ConsoleModel', 'RigView']


@dataclass(frozen=True)
class RigView:
    """The part of the rig description the page needs."""

    channel_names: tuple[str, ...]
    segment_of: dict[str, str]
    pressure_max_pa: float
    vacuum_min_pa: float
    displacement_max_m: float = 0.018


@dataclass
class ClientCursor:
    """What one client has seen: the table's generation and its row count."""

    generation: int = -1
    index: int = 0


def _status_values(sample: DiagnosticSample) -> dict[str, str]:
    return {key: value for key, value in sample.values}


class ConsoleModel:
    """Display state of the whole graph."""

    def __init__(self, rig: RigView, *, window_s: float = 60.0, display_hz: float = 30.0,
                 stale_after_s: float = 0.5) -> None:
        self.rig = rig
        names = tuple(f'{channel}/{kind}' for channel in rig.channel_names
                      for kind in ('reference', 'measured', 'contact'))
        self.table = DisplayTable(names, window_s=window_s, display_hz=display_hz)
        #: latest (sample time, value) per line, sampled into the table on each display tick
        self.latest: dict[str, tuple[float, float]] = {}
        self.stale_after_s = float(stale_after_s)
        self.pressure_cmd_pa = {ch: 0.0 for ch in rig.channel_names}
        self.vacuum_cmd_pa = {ch: 0.0 for ch in rig.channel_names}
        self.last_heard_s: dict[str, float | None] = {ch: None for ch in rig.channel_names}
        self.alarms = AlarmModel(stale_after_s=stale_after_s)
        self.recorder_heard_s: float | None = None
        self.status: dict[str, dict[str, str]] = {}
        self.now_s: float | None = None
        self.sim_time = False
        self.samples_in = 0
        #: when the run began: the first row of the display table (a new run on sim time, its
        #: clock going back, begins again); the page shows time since then
        self.run_start_s: float | None = None

    # -- inputs (the ROS shell calls these) ---------------------------------------------------
    def on_time(self, now_s: float, *, sim_time: bool) -> None:
        if self.now_s is not None and now_s < self.now_s - 1.0:
            self.alarms.reset_times()
            self.last_heard_s = {ch: None for ch in self.rig.channel_names}
            self.recorder_heard_s = None
            self.run_start_s = None
        self.now_s = now_s
        self.sim_time = sim_time
        self.alarms.check_stale(now_s, self.last_heard_s)
        self.alarms.check_recorder(now_s, self.recorder_heard_s)

    def display_tick(self, now_s: float) -> bool:
        """Sample every line's latest value into the table (a line not fresh shows a gap)."""
        row = []
        for name in self.table.names:
            sample = self.latest.get(name)
            fresh = sample is not None and abs(now_s - sample[0]) <= self.stale_after_s
            row.append(sample[1] if fresh else float('nan'))
        if all(math.isnan(value) for value in row):
            return False  # nothing heard at all: no graph, nothing to draw
        kept = self.table.add(now_s, row)
        if kept and self.run_start_s is None:
            self.run_start_s = now_s
        return kept

    def on_displacement(self, channel: str, t_s: float, displacement_m: float,
                        received_s: float) -> None:
        if channel not in self.last_heard_s:
            return
        self.samples_in += 1
        self.last_heard_s[channel] = received_s
        self.latest[f'{channel}/measured'] = (t_s, displacement_m)

    def on_contact_force(self, channel: str, t_s: float, force_n: float) -> None:
        """A channel's contact force (N), measured or estimated: its own line."""
        if channel in self.last_heard_s and math.isfinite(force_n):
            self.latest[f'{channel}/contact'] = (t_s, force_n)

    def on_reference(self, t_s: float, joint_names: list[str], positions_m: list[float]) -> None:
        for channel, position in zip(joint_names, positions_m):
            if channel in self.last_heard_s:
                self.latest[f'{channel}/reference'] = (t_s, position)

    def on_command(self, channel: str, value_pa: float, *, pressure: bool) -> None:
        table = self.pressure_cmd_pa if pressure else self.vacuum_cmd_pa
        if channel in table and math.isfinite(value_pa):
            table[channel] = value_pa

    def on_diagnostics(self, t_s: float, statuses: list[DiagnosticSample]) -> None:
        self.alarms.update(t_s, statuses)
        for sample in statuses:
            if sample.name == Status.RECORDER:
                self.recorder_heard_s = t_s
            self.status[sample.name] = {'level': str(sample.level), 'message': sample.message,
                                        **_status_values(sample)}

    # -- outputs (the web shell calls these) --------------------------------------------------
    def summary(self) -> dict[str, object]:
        """Status and bars: small, sent with every frame."""
        controller = self.status.get(Status.CONTROLLER, {})
        sequencer = self.status.get(Status.SEQUENCER, {})
        recorder = self.status.get(Status.RECORDER, {})
        estop = self.status.get(Status.ACTUATION_EMERGENCY_STOP, {})
        return {
            'time': {'now_s': self.now_s, 'run_start_s': self.run_start_s,
                     'source': 'sim time' if self.sim_time else 'wall time'},
            'controller': {'active': controller.get('controller', ''),
                           'state': controller.get('message', ''),
                           'trigger': controller.get('trigger', '')},
            'wave': {'state': sequencer.get('message', ''), 'preset': sequencer.get('preset', ''),
                     'wave': sequencer.get('wave', '')},
            'recording': {'state': recorder.get('message', ''), 'bag': recorder.get('bag', ''),
                          'messages': recorder.get('messages', '')},
            'estop': {'state': estop.get('message', ''),
                      'latched': estop.get(CONDITION_KEY) == Condition.EMERGENCY_STOP},
            'bars': [{'channel': ch, 'pressure_pa': self.pressure_cmd_pa[ch],
                      'vacuum_pa': self.vacuum_cmd_pa[ch]} for ch in self.rig.channel_names],
            'alarms': [alarm.as_dict() for alarm in self.alarms.active],
            'cleared': [alarm.as_dict() for alarm in self.alarms.history[:10]],
        }

    def frame(self, cursor: ClientCursor) -> dict[str, object]:
        """The points ``cursor`` has not seen (it is advanced) and the summary."""
        delta = self.table.since(cursor.index, cursor.generation)
        cursor.generation, cursor.index = self.table.generation, delta.next_index
        return {'type': 'frame', 'reset': delta.reset, 'gap': delta.gap, 't': delta.t_s,
                'lines': delta.columns, 'summary': self.summary()}

    def layout(self) -> dict[str, object]:
        """What the page builds its plots and bars from (sent once per client)."""
        return {
            'type': 'layout',
            'channels': list(self.rig.channel_names),
            'segments': {ch: self.rig.segment_of.get(ch, '') for ch in self.rig.channel_names},
            'pressure_max_pa': self.rig.pressure_max_pa,
            'vacuum_min_pa': self.rig.vacuum_min_pa,
            'displacement_max_m': self.rig.displacement_max_m,
        }
