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
from pathlib import Path

import pytest
import yaml

from gastro_testing.processes import NodeProcess, isolated_ros_env

pytestmark = pytest.mark.ros

CUT_S = 3.0
RATE_HZ = 200.0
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
def on_outputs(msg):
    safe = all(value == 0.0 for value in msg.position)
    if safe != last[0]:
        last[0] = safe
        out.write(json.dumps({'t': time.monotonic(), 'safe': safe}) + '\n')
def on_diagnostics(msg):
    for status in msg.status:
        if status.name.startswith('actuation: ') and any(
                kv.key == 'condition' and kv.value == 'watchdog' for kv in status.values):
            out.write(json.dumps({'t': time.monotonic(), 'status': status.name,
                                  'message': status.message}) + '\n')
def on_stream(name):
    def record(msg):
        out.write(json.dumps({'t': time.monotonic(), 'stream': name}) + '\n')
    return record
from sensor_msgs.msg import FluidPressure, Range
from rclpy.qos import qos_profile_sensor_data
node.create_subscription(Range, 'pa1/displacement', on_stream('displacement'),
                         qos_profile_sensor_data)
node.create_subscription(FluidPressure, 'pa1/pressure_cmd', on_stream('command'), 50)
node.create_subscription(JointState, 'actuation/outputs', on_outputs, 50)
node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 50)
try:
    rclpy.spin(node)
except BaseException:
    pass
'''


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

    def set_board_link(self, up: bool) -> None:
        _ip('-n', self.board, 'link', 'set', self.board_if, 'up' if up else 'down')

    def close(self) -> None:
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
            'gastro_control', 'controller', *ns_args, '-p', 'controller:=pd',
            env=workstation_env, log_path=tmp_path / 'controller.log')),
        'sequencer': _in_ns(link.workstation, NodeProcess(
            'gastro_sequencer', 'sequencer', *ns_args, '-p', 'wave_established:=true',
            env=workstation_env, log_path=tmp_path / 'sequencer.log')),
        'recorder': _in_ns(link.workstation, NodeProcess(
            'gastro_bags', 'recorder', *ns_args, '-p', f'output:={bag}',
            env=workstation_env, log_path=tmp_path / 'recorder.log')),
    }
    listener: subprocess.Popen | None = None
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
        assert _wait(lambda: driving_after(started), 90.0), \
            'the loop never drove the outputs across the link:\n' + \
            processes['actuation'].output()[-1500:] + processes['controller'].output()[-1500:]
        time.sleep(2.0)  # the loop runs across the link
        assert all(p.running() for p in processes.values())

        link.set_board_link(False)
        t_cut, wall_cut = time.monotonic(), time.time()
        assert _wait(lambda: any(e.get('safe') is True and e['t'] > t_cut
                                 for e in _events(events_path)), 10.0), \
            'the board did not vent after the cut:\n' + processes['actuation'].output()[-2000:]
        time.sleep(max(0.0, CUT_S - (time.monotonic() - t_cut)))
        link.set_board_link(True)
        t_up, wall_up = time.monotonic(), time.time()
        assert _wait(lambda: driving_after(t_up), 60.0), \
            'the graph did not recover after the link came back:\n' + \
            processes['controller'].output()[-2000:]
        time.sleep(1.5)
        assert all(p.running() for p in processes.values()), 'a node died: no restart allowed'
    finally:
        codes = {name: process.stop(signal.SIGINT) for name, process in processes.items()}
        if listener is not None:
            os.killpg(listener.pid, signal.SIGTERM)
            listener.wait(timeout=10)
        link.close()
    events = _events(events_path)
    t_safe = min(e['t'] for e in events if e.get('safe') is True and e['t'] > t_cut)
    t_back = min(e['t'] for e in events if e.get('safe') is False and e['t'] > t_up)
    print(f'\nFIGURE two hosts: link down -> every output safe in {(t_safe - t_cut) * 1e3:.0f} ms '
          f'(requirement 150 ms; load average {os.getloadavg()[0]:.1f} on '
          f'{os.cpu_count()} cores); link up -> outputs driven again in {t_back - t_up:.2f} s')
    # the partition is real: nothing drove an output from the vent until the link came back
    assert not [e for e in events if e.get('safe') is False and t_safe < e['t'] < t_up]
    assert [e for e in events if 'status' in e and t_cut < e['t'] < t_up], \
        'the actuation did not report its watchdog during the cut'
    assert codes['recorder'] == 0, processes['recorder'].output()[-2000:]
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    loss = json.loads(info['custom_data']['gastro.lost_messages'])
    topic = '/gastro/pa1/displacement'
    gaps = [g for g in loss['gaps'] if g['topic'] == topic
            and g['start_ns'] * 1e-9 < wall_up and g['end_ns'] * 1e-9 > wall_cut]
    print(f'FIGURE two hosts: recorder marked {len(loss["gaps"])} gap(s); on {topic}: '
          f'{[round(g["duration_s"], 2) for g in gaps]} s for a {wall_up - wall_cut:.2f} s cut; '
          f'{loss["topics"].get(topic, 0)} samples counted lost on it')
    assert gaps, f'no gap marked on {topic} over the cut: {loss["gaps"][-5:]}'
    assert max(g['duration_s'] for g in gaps) >= 0.5 * (wall_up - wall_cut)
    assert 'gap:' in processes['recorder'].output()
