"""The graph outlives its recorder: scripts/launch.sh with the lockstep simulated rig (sim,
sequencer, controller, recorder), the recorder SIGKILLed while it records.

Default: the rest of the graph keeps running (the simulator's clock goes on), launch.sh starts
the recorder again, which raises the interruption on /diagnostics (ERROR until acknowledged) and
records into a new bag; the old bag stays readable. ``--stop-on-recorder-exit``: the recorder's
end stops the whole graph.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rosbags.highlevel import AnyReader

from gastro_bags.typesupport import jazzy_typestore
from gastro_description.diagnostics import Status
from gastro_testing.processes import default_signals, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[3]
DISPLACEMENT = '/gastro/pa1/displacement'


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    status = Path(f'/proc/{pid}/status')
    return status.exists() and 'zombie' not in status.read_text()


class Launch:
    """scripts/launch.sh in its own session, its output in a file."""

    def __init__(self, env: dict[str, str], tmp_path: Path, *options: str, nodes: list[str]):
        self.output_path = tmp_path / 'launch.out'
        self.log_dir = tmp_path / 'logs'
        self._output = open(self.output_path, 'wb')
        self.process = subprocess.Popen(
            [str(ROOT / 'scripts' / 'launch.sh'), '--log-dir', str(self.log_dir), *options,
             '--', *nodes],
            env=env, stdout=self._output, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            start_new_session=True, preexec_fn=default_signals)

    def text(self) -> str:
        return self.output_path.read_text(errors='replace')

    def pids(self) -> dict[str, int]:
        """The latest pid of every node started (a restarted node: its new pid)."""
        found: dict[str, int] = {}
        for name, pid in re.findall(r'started (\S+) (?:again )?\((?:[^,]*, )?pid (\d+)',
                                    self.text()):
            found[name] = int(pid)
        return found

    def stop(self) -> int:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
        for pid in self.pids().values():  # whatever failed, no node of this test is left
            if _alive(pid):
                os.killpg(pid, signal.SIGKILL)
        self._output.close()
        return self.process.returncode


def _graph_params(tmp_path: Path, bag: Path) -> Path:
    override = tmp_path / 'run.yaml'
    override.write_text(yaml.safe_dump({
        '/**/sim': {'ros__parameters': {'max_duration_s': 3600.0}},
        '/**/recorder': {'ros__parameters': {'output': str(bag)}},
    }))
    return override


def _displacements_closed(bag: Path) -> int:
    """Displacements in the bag's closed splits (metadata.yaml, rewritten at each split)."""
    try:
        info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return 0
    return sum(topic['message_count'] for topic in info.get('topics_with_message_count') or []
               if topic['topic_metadata']['name'] == DISPLACEMENT)


def _read(bag: Path) -> tuple[list[int], list[int]]:
    """(every log_time, the displacement log_times) read back with rosbags."""
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        rows = [(c.topic, timestamp) for c, timestamp, _ in reader.messages()]
    return [t for _, t in rows], [t for topic, t in rows if topic == DISPLACEMENT]


@pytest.fixture
def listener():
    """An rclpy node of the test's own on the graph's domain, hearing the recorder's statuses."""
    env = isolated_ros_env()
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('recorder_watch_test', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    statuses: list[tuple[str, int, str, dict[str, str]]] = []
    node.create_subscription(DiagnosticArray, '/diagnostics', lambda array: statuses.extend(
        (s.name, s.level[0], s.message, {kv.key: kv.value for kv in s.values})
        for s in array.status if s.name.startswith('recorder')), 50)
    yield env, statuses, lambda t: executor.spin_once(timeout_sec=t)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def test_sigkilled_recorder_leaves_the_graph_running_and_records_again(tmp_path, listener):
    env, statuses, spin = listener
    bag = tmp_path / 'bag'
    launch = Launch(env, tmp_path, '--ready', 'recorder', '--params',
                    str(ROOT / 'config' / 'sim_graph.yaml'), '--params',
                    str(_graph_params(tmp_path, bag)), '--until', 'sim',
                    nodes=['gastro_bags:recorder', 'gastro_sim:sim',
                           'gastro_sequencer:sequencer', 'gastro_control:controller'])
    try:
        # recording: displacements of the running simulation in closed splits of the bag
        assert wait_for(lambda: _displacements_closed(bag) > 200, timeout_s=240.0, spin=spin), \
            launch.text()
        pids = launch.pids()
        os.kill(pids['recorder'], signal.SIGKILL)
        killed_at = time.monotonic()
        assert wait_for(lambda: 'started recorder again' in launch.text(), timeout_s=60.0,
                        spin=spin), launch.text()
        # "not recording" on /diagnostics, from the recorder started again, until acknowledged
        assert wait_for(lambda: any(name == Status.RECORDER_INTERRUPTION and level == 2
                                    and 'SIGKILL' in values.get('detail', '')
                                    for name, level, _, values in statuses),
                        timeout_s=120.0, spin=spin), launch.text()
        reported_s = time.monotonic() - killed_at
        interruption = [values for name, level, _, values in statuses
                        if name == Status.RECORDER_INTERRUPTION and level == 2][-1]
        assert interruption['previous_bag'] == str(bag)
        new_bag = tmp_path / 'bag-2'
        assert wait_for(lambda: _displacements_closed(new_bag) > 200, timeout_s=120.0,
                        spin=spin), launch.text()
        for name in ('sim', 'sequencer', 'controller'):
            assert _alive(pids[name]), f'{name} did not outlive the recorder:\n{launch.text()}'
        assert launch.process.poll() is None, launch.text()
    finally:
        code = launch.stop()
    assert code == 130, launch.text()
    assert 'launch: sim exited' not in launch.text().split('started recorder again')[1]
    old_times, old_displacements = _read(bag)
    new_times, new_displacements = _read(new_bag)
    assert old_displacements and new_displacements
    assert 0 not in old_times and 0 not in new_times
    # the simulator's clock went on while nothing recorded: the new bag starts after the old
    assert min(new_displacements) > max(old_displacements)
    gap_s = (min(new_displacements) - max(old_displacements)) * 1e-9
    print(f'\nFIGURE recorder SIGKILLed: {len(old_displacements)} displacements in the old bag '
          f'(readable), {len(new_displacements)} in the new one, {gap_s:.2f} s of sim time '
          f'unrecorded between them; sim, sequencer, controller ran on; the interruption on '
          f'/diagnostics {reported_s:.1f} s (wall) after the kill, load {os.getloadavg()[0]:.1f}')


def test_stop_on_recorder_exit_stops_the_whole_graph(tmp_path, listener):
    env, _, spin = listener
    params = tmp_path / 'run.yaml'
    params.write_text(yaml.safe_dump(
        {'/**/recorder': {'ros__parameters': {'output': str(tmp_path / 'bag')}}}))
    launch = Launch(env, tmp_path, '--ready', 'recorder', '--stop-on-recorder-exit',
                    '--params', str(params),
                    nodes=['gastro_bags:recorder', 'gastro_sequencer:sequencer'])
    try:
        assert wait_for(lambda: 'recording /gastro/reference' in (
            (launch.log_dir / 'recorder.log').read_text(errors='replace')
            if (launch.log_dir / 'recorder.log').exists() else ''),
            timeout_s=120.0, spin=spin), launch.text()
        pids = launch.pids()
        os.kill(pids['recorder'], signal.SIGKILL)
        assert wait_for(lambda: launch.process.poll() is not None, timeout_s=60.0, spin=spin), \
            launch.text()
    finally:
        code = launch.stop()
    assert code == 137, launch.text()
    assert 'stopping the graph (--stop-on-recorder-exit)' in launch.text()
    assert 'started recorder again' not in launch.text()
    assert not _alive(pids['sequencer']), launch.text()
    assert not (tmp_path / 'bag-2').exists()
