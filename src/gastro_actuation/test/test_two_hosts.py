"""Two hosts: the board (sim + actuation) and the workstation (controller, sequencer, recorder)
in two network namespaces joined by one veth pair, discovery over that link only.

What a rig meets when the cable between its board and its workstation goes: the actuation side
must vent every channel by itself (its watchdog) and say so; when the cable comes back the graph
must recover without restarting a node; the recorder must mark the gap.

Set-up (root; CI is root): namespaces ``gastro_b<pid>`` and ``gastro_w<pid>``, veth
10.201.<n>.1/30 <-> 10.201.<n>.2/30 (private, nothing routed, gone with the namespaces), a
multicast route on the veth only. Fast DDS uses UDPv4 only (``FASTDDS_BUILTIN_TRANSPORTS``:
shared memory would bypass the cable on one machine), ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``
and ``ROS_STATIC_PEERS`` = the other side's address. A listener inside the board namespace logs
every ``actuation/outputs`` message and every actuation status with the host's monotonic clock
(shared by all namespaces), so the vent is timed from the moment the link went down.

Figures printed: time from ``ip link set down`` to every output safe (requirement 150 ms), time
from ``ip link set up`` to the loop driving the outputs again, and the seconds of displacement
the recorder counted as lost (against the cut's length).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from gastro_description.rig import load_rig
from gastro_testing.processes import NodeProcess, isolated_ros_env

pytestmark = pytest.mark.ros

RIG = load_rig()
CHANNELS = RIG.channel_names
CUTS = 4
CUT_S = 2.0
RUN_BETWEEN_S = 1.5
RATE_HZ = 200.0
#: issue 15: with the link cut the actuation side vents every channel within 150 ms
VENT_REQUIREMENT_MS = 150.0
LISTENER = r'''
import json, sys, time
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from sensor_msgs.msg import JointState
rclpy.init()
node = Node('board_listener', namespace='/gastro')
out = open(sys.argv[1], 'w', buffering=1)
last = [None]
last_sent = [0]   # when the controller sent the last command that reached the board (wall ns)
def on_outputs(msg):
    safe = all(value == 0.0 for value in msg.position)
    if safe != last[0]:
        last[0] = safe
        # 'stamp': when the actuation wrote the outputs (its clock: wall time, no sim time)
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        out.write(json.dumps({'t': time.monotonic(), 'wall': time.time(), 'stamp': stamp,
                              'safe': safe, 'last_command_sent_ns': last_sent[0]}) + '\n')
messages = {}
def on_diagnostics(msg):
    for status in msg.status:
        if status.name.startswith('actuation: ') and \
                messages.get(status.name) != status.message:
            messages[status.name] = status.message
            condition = next((kv.value for kv in status.values if kv.key == 'condition'), '')
            out.write(json.dumps({'t': time.monotonic(), 'status': status.name,
                                  'message': status.message, 'condition': condition}) + '\n')
commands = {}
def on_command(line):
    def record(msg, info):
        last_sent[0] = max(last_sent[0], info.get('source_timestamp', 0))
        # only what tells the story: a line's command going zero / non-zero, or resuming
        now = time.monotonic()
        zero = msg.fluid_pressure == 0.0
        previous = commands.get(line)
        if previous is None or previous[1] != zero or now - previous[0] > 0.05:
            out.write(json.dumps({'t': now, 'command': line, 'zero': zero,
                                  'value': msg.fluid_pressure}) + '\n')
        commands[line] = (now, zero)
    return record
from sensor_msgs.msg import FluidPressure
node.create_subscription(FluidPressure, 'pa1/pressure_cmd', on_command('pressure'), 50)
node.create_subscription(FluidPressure, 'pa1/vacuum_cmd', on_command('vacuum'), 50)
node.create_subscription(JointState, 'actuation/outputs', on_outputs, 50)
node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 50)
try:
    rclpy.spin(node)
except BaseException:
    pass
'''


@dataclass(frozen=True)
class Cut:
    """One cut of the cable: monotonic and wall times of its start (before / after) and end."""

    t_down: float
    t_down_done: float
    wall_down: float
    t_up: float
    wall_up: float


def _ip(*args: str) -> None:
    subprocess.run(['ip', *args], check=True, capture_output=True, timeout=10)


class Link:
    """Two namespaces and a veth pair between them; removed on close whatever happened."""

    def __init__(self) -> None:
        suffix = os.getpid() % 100000
        self.board, self.workstation = f'gastro_b{suffix}', f'gastro_w{suffix}'
        self.board_if, self.workstation_if = f'gvb{suffix}', f'gvw{suffix}'
        subnet = 10 + os.getpid() % 240
        self.board_ip, self.workstation_ip = f'10.201.{subnet}.1', f'10.201.{subnet}.2'
        self._batch: subprocess.Popen[str] | None = None

    def create(self) -> None:
        _ip('netns', 'add', self.board)
        _ip('netns', 'add', self.workstation)
        _ip('link', 'add', self.board_if, 'type', 'veth', 'peer', 'name', self.workstation_if)
        for ns, interface, address in ((self.board, self.board_if, self.board_ip),
                                       (self.workstation, self.workstation_if,
                                        self.workstation_ip)):
            _ip('link', 'set', interface, 'netns', ns)
            _ip('-n', ns, 'addr', 'add', f'{address}/30', 'dev', interface)
            _ip('-n', ns, 'link', 'set', 'lo', 'up')
            _ip('-n', ns, 'link', 'set', interface, 'up')
            _ip('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', interface)

    def set_board_link(self, up: bool) -> tuple[float, float]:
        """The board's end of the cable up or down: (monotonic time before, after) the change.

        Through one ``ip -batch`` process kept open (spawning ``ip`` takes 10-50 ms on a loaded
        machine, which would blur the moment of the cut): the change is done when ``ip`` has
        answered the ``link show`` that follows it.
        """
        if self._batch is None:
            self._batch = subprocess.Popen(
                ['ip', '-o', '-n', self.board, '-batch', '-'], stdin=subprocess.PIPE,
                stdout=subprocess.PIPE, text=True, bufsize=1)
        before = time.monotonic()
        self._batch.stdin.write(f'link set {self.board_if} {"up" if up else "down"}\n'
                                f'link show dev {self.board_if}\n')
        self._batch.stdin.flush()
        answer = self._batch.stdout.readline()
        after = time.monotonic()
        if self.board_if not in answer:
            raise RuntimeError(f'ip -batch did not confirm the link change: {answer!r}')
        return before, after

    def close(self) -> None:
        if self._batch is not None:
            self._batch.stdin.close()
            self._batch.wait(timeout=10)
        for ns in (self.board, self.workstation):
            subprocess.run(['ip', 'netns', 'del', ns], capture_output=True, timeout=10)


def _namespaces_possible() -> str:
    """'' when network namespaces can be made here, else why not."""
    if os.geteuid() != 0:
        return 'needs root (network namespaces and a veth pair)'
    probe = f'gastro_probe{os.getpid()}'
    result = subprocess.run(['ip', 'netns', 'add', probe], capture_output=True, text=True,
                            timeout=10)
    if result.returncode != 0:
        return f'cannot create a network namespace: {result.stderr.strip()}'
    subprocess.run(['ip', 'netns', 'del', probe], capture_output=True, timeout=10)
    return ''


def _in_ns(ns: str, process: NodeProcess) -> NodeProcess:
    process.command = ['ip', 'netns', 'exec', ns, *process.command]
    return process


def _cpu_s(group: int) -> float:
    """CPU seconds (user + system) used so far by the processes of a process group."""
    total = 0
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group:                      # pgrp
            total += int(fields[11]) + int(fields[12])   # utime + stime
    return total / os.sysconf('SC_CLK_TCK')


def _events(path: Path) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def _wait(predicate, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


def test_cable_cut_vents_the_board_and_the_graph_recovers(tmp_path) -> None:
    reason = _namespaces_possible()
    if reason:
        if os.environ.get('CI') == 'true':
            pytest.fail(f'the two-host test must run in CI: {reason}')
        pytest.skip(reason)
    link = Link()
    base = isolated_ros_env()
    base.update({'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4',
                 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    board_env = dict(base, ROS_STATIC_PEERS=link.workstation_ip)
    workstation_env = dict(base, ROS_STATIC_PEERS=link.board_ip)
    ns_args = ['--ros-args', '-r', '__ns:=/gastro']
    events_path = tmp_path / 'board_events.jsonl'
    listener_script = tmp_path / 'board_listener.py'
    listener_script.write_text(LISTENER)
    bag = tmp_path / 'bag'
    processes = {
        'sim': _in_ns(link.board, NodeProcess(
            'gastro_sim', 'sim', *ns_args, '-p', 'mode:=realtime',
            env=board_env, log_path=tmp_path / 'sim.log')),
        'actuation': _in_ns(link.board, NodeProcess(
            'gastro_actuation', 'actuation', *ns_args, '-p', 'backend:=dry_run',
            env=board_env, log_path=tmp_path / 'actuation.log')),
        'controller': _in_ns(link.workstation, NodeProcess(
            # health_reaction report: the health monitor's verdicts across a cut (a window
            # spanning the gap) are its own matter; this test is about the link
            'gastro_control', 'controller', *ns_args, '-p', 'controller:=pd',
            '-p', 'health_reaction:=report',
            env=workstation_env, log_path=tmp_path / 'controller.log')),
        'sequencer': _in_ns(link.workstation, NodeProcess(
            'gastro_sequencer', 'sequencer', *ns_args, '-p', 'wave_established:=true',
            env=workstation_env, log_path=tmp_path / 'sequencer.log')),
        'recorder': _in_ns(link.workstation, NodeProcess(
            'gastro_bags', 'recorder', *ns_args, '-p', f'output:={bag}',
            env=workstation_env, log_path=tmp_path / 'recorder.log')),
    }
    listener: subprocess.Popen | None = None
    cuts: list[Cut] = []
    try:
        link.create()
        listener = subprocess.Popen(
            ['ip', 'netns', 'exec', link.board, sys.executable, str(listener_script),
             str(events_path)], env=board_env, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True)
        for process in processes.values():
            process.start()

        def driving_after(t0: float) -> bool:
            return any(e.get('safe') is False and e['t'] > t0 for e in _events(events_path))

        started = time.monotonic()
        cpu_before = {name: _cpu_s(p.process.pid) for name, p in processes.items()}
        assert _wait(lambda: driving_after(started), 90.0), \
            'the loop never drove the outputs across the link:\n' + \
            processes['actuation'].output()[-1500:] + processes['controller'].output()[-1500:]
        time.sleep(2.0)  # the loop runs across the link
        assert all(p.running() for p in processes.values())
        for _ in range(CUTS):
            wall_cut = time.time()
            t_cut, t_cut_done = link.set_board_link(False)
            assert _wait(lambda: any(e.get('safe') is True and e['t'] > t_cut
                                     for e in _events(events_path)), 10.0), \
                (f'the board did not vent after the cut (load average {os.getloadavg()[0]:.1f}); '
                 f'last board events: {_events(events_path)[-8:]}\n'
                 + processes['actuation'].output()[-1500:] + processes['sim'].output()[-800:])
            time.sleep(max(0.0, CUT_S - (time.monotonic() - t_cut)))
            wall_up = time.time()
            t_up, _ = link.set_board_link(True)
            cuts.append(Cut(t_cut, t_cut_done, wall_cut, t_up, wall_up))
            assert _wait(lambda: driving_after(t_up), 60.0), \
                'the graph did not recover after the link came back:\n' + \
                processes['controller'].output()[-2000:]
            time.sleep(RUN_BETWEEN_S)
            assert all(p.running() for p in processes.values()), 'a node died: no restart allowed'
        wall = time.monotonic() - started
        cpu_share = {name: (_cpu_s(p.process.pid) - cpu_before[name]) / wall
                     for name, p in processes.items()}
    finally:
        codes = {name: process.stop(signal.SIGINT) for name, process in processes.items()}
        if listener is not None:
            os.killpg(listener.pid, signal.SIGTERM)
            try:
                listener.wait(timeout=10)
            except subprocess.TimeoutExpired:
                # the probe's rclpy shutdown can hang on a loaded machine; it is only a probe
                # (what it wrote is flushed line by line), so end it rather than fail the test
                os.killpg(listener.pid, signal.SIGKILL)
                listener.wait(timeout=10)
        link.close()
    events = _events(events_path)
    load = os.getloadavg()[0]
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    loss = json.loads(info['custom_data']['gastro.lost_messages'])
    topic = '/gastro/pa1/displacement'
    vents_ms, seen_ms, back_s, gaps_s = [], [], [], []
    for cut in cuts:
        vent = min((e for e in events if e.get('safe') is True and e['t'] > cut.t_down),
                   key=lambda e: e['t'])
        back = min(e['t'] for e in events if e.get('safe') is False and e['t'] > cut.t_up)
        # Vent time: to the actuation's own stamp of the safe outputs (taken right after its
        # backend wrote them), from the latest moment the link is known to have been up: when
        # the cut was asked for, or when the last command that reached the board was sent if
        # later (on a loaded machine `ip` itself can take a while), wall clock everywhere. The
        # listener's receive time, a process that shares the loaded CPUs, is printed beside.
        up_until = max(cut.wall_down, vent['last_command_sent_ns'] * 1e-9)
        vents_ms.append((vent['stamp'] - up_until) * 1e3)
        seen_ms.append((vent['wall'] - up_until) * 1e3)
        back_s.append(back - cut.t_up)
        # the partition is real: nothing drove an output from the vent until the link came back
        assert not [e for e in events if e.get('safe') is False and vent['t'] < e['t'] < cut.t_up]
        # every channel says so on /diagnostics (its status as it stands when the link comes
        # back: a channel whose commands were already late may have said it before the cut)
        standing = {}
        for e in events:
            if 'status' in e and e['t'] < cut.t_up:
                standing[e['status']] = e.get('condition', '')
        not_reported = [name for name in CHANNELS
                        if standing.get(f'actuation: {name}') != 'watchdog']
        assert not not_reported, f'no watchdog reported during the cut on {not_reported}'
        gaps = [g for g in loss['gaps'] if g['topic'] == topic
                and g['start_ns'] * 1e-9 < cut.wall_up and g['end_ns'] * 1e-9 > cut.wall_down]
        assert gaps, f'no gap marked on {topic} over the cut: {loss["gaps"][-5:]}'
        gaps_s.append(max(g['duration_s'] for g in gaps))
        assert gaps_s[-1] >= 0.5 * (cut.wall_up - cut.wall_down)
    print(f'\nFIGURE two hosts: {CUTS} cuts, link down -> every output safe (actuation stamp) in '
          f'{", ".join(f"{v:.0f}" for v in vents_ms)} ms (requirement 150 ms; watchdog '
          f'{RIG.limits.command_timeout_s * 1e3:.0f} ms + one {1e3 / RATE_HZ:.0f} ms tick); '
          f'seen by a listener on the board in {", ".join(f"{v:.0f}" for v in seen_ms)} ms; '
          f'cut took {max(c.t_down_done - c.t_down for c in cuts) * 1e3:.1f} ms at most; '
          f'load average {load:.1f} on {os.cpu_count()} cores')
    print(f'FIGURE two hosts: link up -> outputs driven again in '
          f'{", ".join(f"{b:.2f}" for b in back_s)} s; recorder gap on {topic} '
          f'{", ".join(f"{g:.2f}" for g in gaps_s)} s for {CUT_S:.1f} s cuts; '
          f'{loss["topics"].get(topic, 0)} samples counted lost on it')
    print('FIGURE two hosts: CPU per node (share of one core over the run): ' + ', '.join(
        f'{name} {share:.0%}' for name, share in cpu_share.items()))
    assert max(vents_ms) <= VENT_REQUIREMENT_MS, \
        f'vent took {max(vents_ms):.0f} ms > {VENT_REQUIREMENT_MS} ms: {vents_ms}'
    assert codes['recorder'] == 0, processes['recorder'].output()[-2000:]
    assert 'gap:' in processes['recorder'].output()
