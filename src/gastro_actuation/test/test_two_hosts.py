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

On a loaded machine (measured 2026-12-15, load 10-15 on 2 cores): the simulated plant runs at
nice -10 (it stands in for physics), and the board must drive its outputs before each cut; a
channel the motion check latched meanwhile (the simulated plant takes the controller's commands,
so a late actuation sees the bellows move unasked) is released first and counted in the figures.
Teardown (nodes, probe, namespaces) cannot be cut short; a killed run's namespaces are removed by
the next (:mod:`gastro_testing.netns`).

Figures printed: time from ``ip link set down`` to every output safe (requirement 150 ms), time
from ``ip link set up`` to the loop driving the outputs again, and the seconds of displacement
the recorder counted as lost (against the cut's length).
"""

from __future__ import annotations

import contextlib
import json
import math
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
from gastro_testing.netns import VethLink, namespaces_possible, remove_leftovers
from gastro_testing.processes import (
    NodeProcess,
    isolated_ros_env,
    run_to_completion,
    sigterm_interrupts,
    teardown_uninterrupted,
)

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
            values = {kv.key: kv.value for kv in status.values}
            out.write(json.dumps({'t': time.monotonic(), 'status': status.name,
                                  'message': status.message,
                                  'condition': values.get('condition', ''),
                                  'latch': values.get('motion_latch', '')}) + '\n')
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

#: ~/release_latch of the board's actuation, called from inside the board (as an operator does)
RELEASE_LATCHES = r'''
import sys
import rclpy
from std_srvs.srv import Trigger
rclpy.init()
node = rclpy.create_node('latch_release', namespace='/gastro')
client = node.create_client(Trigger, '/gastro/actuation/release_latch')
if not client.wait_for_service(timeout_sec=30.0):
    sys.exit('release_latch: no service')
future = client.call_async(Trigger.Request())
rclpy.spin_until_future_complete(node, future, timeout_sec=30.0)
if future.result() is None or not future.result().success:
    sys.exit(f'release_latch: {future.result()}')
print(future.result().message)
'''


@dataclass(frozen=True)
class Cut:
    """One cut of the cable: monotonic and wall times of its start (before / after) and end."""

    t_down: float
    t_down_done: float
    wall_down: float
    t_up: float
    wall_up: float


#: the simulated plant stands in for physics, which never waits for a CPU: it runs ahead of the
#: nodes under test (nice -10; the test runs as root) so that a loaded machine slows the nodes,
#: not the bellows they drive (a starved plant lags its commands, and the actuation's motion
#: check rightly latches a bellows that does not move as the pressure must move it)
PLANT_NICE = int(os.environ.get('GASTRO_TWO_HOSTS_PLANT_NICE', '-10'))


def _in_ns(ns: str, process: NodeProcess, *, nice: int = 0) -> NodeProcess:
    priority = ['nice', '-n', str(nice)] if nice else []
    process.command = ['ip', 'netns', 'exec', ns, *priority, *process.command]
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


def _stop_probe(probe: subprocess.Popen) -> None:
    os.killpg(probe.pid, signal.SIGTERM)
    try:
        probe.wait(timeout=10)
    except subprocess.TimeoutExpired:
        # the probe's rclpy shutdown can hang on a loaded machine; it is only a probe (what it
        # wrote is flushed line by line), so end it rather than fail the test
        os.killpg(probe.pid, signal.SIGKILL)
        probe.wait(timeout=10)


def _standing_statuses(events: list[dict], before_t: float) -> dict[str, tuple[str, str]]:
    """Each actuation status as the board last heard it before ``before_t``: (condition, text)."""
    standing: dict[str, tuple[str, str]] = {}
    for e in events:
        if 'status' in e and e['t'] < before_t:
            standing[e['status']] = (e.get('condition', ''), e.get('message', '')
                                     + (f" ({e['latch']})" if e.get('latch') not in
                                        (None, '', 'none') else ''))
    return standing


def _latched(events: list[dict]) -> list[str]:
    """Channels whose latest actuation status is the motion check's latch."""
    standing = _standing_statuses(events, math.inf)
    return [name for name in CHANNELS
            if standing.get(f'actuation: {name}', ('', ''))[0] == 'health']


def _board_drives(link: VethLink, board_env: dict[str, str], events_path: Path,
                  processes: dict[str, NodeProcess], *, timeout_s: float) -> int:
    """Wait until the board drives its outputs with no channel latched (at the start, and
    before each cut, so that a cut has every channel to vent); returns how many motion-check
    latches had to be released first.

    The simulated plant takes the controller's commands, not the actuation's outputs (the
    simulated pneumatics stand beside the actuation, not behind it). On a loaded machine the
    actuation applies a command later than the plant gets it, the motion check then sees a
    bellows move that the actuation did not drive and latches the channel (vented, its own
    status, correctly so for what it saw). A latched channel has no watchdog left to show: it
    is released here (``~/release_latch``, as an operator does) and the test goes on only once
    the loop drives again. How many were released is printed with the figures.
    """
    def driving() -> bool:
        changes = [e for e in _events(events_path) if 'safe' in e]
        return bool(changes) and changes[-1]['safe'] is False
    released = 0
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        latched = _latched(_events(events_path))
        if latched:
            result = run_to_completion(
                ['ip', 'netns', 'exec', link.board, sys.executable, '-c', RELEASE_LATCHES],
                env=board_env, timeout_s=60.0)
            assert result.returncode == 0, result.stdout + result.stderr
            released += len(latched)
            _wait(lambda: not set(_latched(_events(events_path))) & set(latched), 10.0)
        elif driving():
            return released
        time.sleep(0.05)
    raise AssertionError(f'the loop never drove the board\'s outputs across the link: latched '
                         f'{_latched(_events(events_path))}, last events '
                         f'{_events(events_path)[-8:]}\n' + processes['actuation'].output()[-1500:]
                         + processes['controller'].output()[-1500:])


def test_cable_cut_vents_the_board_and_the_graph_recovers(tmp_path) -> None:
    reason = namespaces_possible()
    if reason:
        if os.environ.get('CI') == 'true':
            pytest.fail(f'the two-host test must run in CI: {reason}')
        pytest.skip(reason)
    for line in remove_leftovers():      # what a killed earlier run left (never a live run's)
        print(f'removed a leftover {line}')
    link = VethLink()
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
            env=board_env, log_path=tmp_path / 'sim.log'), nice=PLANT_NICE),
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
    cuts: list[Cut] = []
    codes: dict[str, int | None] = {}
    latches_released = 0
    # Teardown: every step runs whatever the one before it did (ExitStack), in this order: the
    # nodes (SIGINT; the recorder closes its bag), the probe, then the namespaces (with anything
    # still inside them). A runner's SIGTERM becomes KeyboardInterrupt so the teardown runs, and
    # SIGINT / SIGTERM wait until it is done. What a SIGKILLed run leaves, remove_leftovers takes.
    cleanup = contextlib.ExitStack()
    with sigterm_interrupts():
        try:
            cleanup.callback(link.close)
            link.create()
            listener = subprocess.Popen(
                ['ip', 'netns', 'exec', link.board, sys.executable, str(listener_script),
                 str(events_path)], env=board_env, stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL, start_new_session=True)
            cleanup.callback(_stop_probe, listener)
            for name, process in reversed(processes.items()):
                cleanup.callback(lambda name=name, process=process: codes.__setitem__(
                    name, process.stop(signal.SIGINT)))
            for process in processes.values():
                process.start()

            def driving_after(t0: float) -> bool:
                return any(e.get('safe') is False and e['t'] > t0 for e in _events(events_path))

            started = time.monotonic()
            cpu_before = {name: _cpu_s(p.process.pid) for name, p in processes.items()}
            latches_released += _board_drives(link, board_env, events_path, processes,
                                              timeout_s=90.0)
            time.sleep(2.0)  # the loop runs across the link
            assert all(p.running() for p in processes.values())
            for _ in range(CUTS):
                latches_released += _board_drives(link, board_env, events_path, processes,
                                                  timeout_s=60.0)
                wall_cut = time.time()
                t_cut, t_cut_done = link.set_board_link(False)
                assert _wait(lambda: any(e.get('safe') is True and e['t'] > t_cut
                                         for e in _events(events_path)), 10.0), \
                    (f'the board did not vent after the cut (load average '
                     f'{os.getloadavg()[0]:.1f}); last board events: {_events(events_path)[-8:]}\n'
                     + processes['actuation'].output()[-1500:] + processes['sim'].output()[-800:])
                time.sleep(max(0.0, CUT_S - (time.monotonic() - t_cut)))
                wall_up = time.time()
                t_up, _ = link.set_board_link(True)
                cuts.append(Cut(t_cut, t_cut_done, wall_cut, t_up, wall_up))
                assert _wait(lambda: driving_after(t_up), 60.0), \
                    'the graph did not recover after the link came back:\n' + \
                    processes['controller'].output()[-2000:]
                time.sleep(RUN_BETWEEN_S)
                assert all(p.running() for p in processes.values()), \
                    'a node died: no restart allowed'
            wall = time.monotonic() - started
            cpu_share = {name: (_cpu_s(p.process.pid) - cpu_before[name]) / wall
                         for name, p in processes.items()}
        finally:
            with teardown_uninterrupted():
                cleanup.close()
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
        standing = _standing_statuses(events, cut.t_up)
        not_reported = [name for name in CHANNELS
                        if standing.get(f'actuation: {name}', ('', ''))[0] != 'watchdog']
        assert not not_reported, (
            f'no watchdog reported during cut {cuts.index(cut) + 1} on {not_reported}: the '
            f'board heard {standing}; load average {load:.1f}\n'
            + (tmp_path / 'actuation.log').read_text(errors='replace')[-3000:])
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
          f'load average {load:.1f} on {os.cpu_count()} cores; {latches_released} motion-check '
          f'latches released before the cuts')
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
