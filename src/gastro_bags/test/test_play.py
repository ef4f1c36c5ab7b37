"""``ros2 run gastro_bags play``: timing core, the command-refusal rule, and real playback.

Round trip: a reference bag (bags/reference/sinusoid_pd, recorded from the simulated graph) is
played onto the topics (reliable, at twice its speed, both processes with the recording
transports of ``config/fastdds_recording.xml``, as the README says a recorded graph runs) and
recorded again by the real recorder; both bags are analysed by replay and must give the same
figures (and the same messages: header stamps are kept). The
player publishes /clock from the playback position because the bag was recorded on sim time.
"""

from __future__ import annotations

import signal
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rosbags.highlevel import AnyReader

from gastro_bags.analysis import analyze_run
from gastro_bags.bagdata import load_bag
from gastro_bags.playback import PlaybackClock, PlaybackError, command_refusal, is_command_topic
from gastro_bags.typesupport import jazzy_typestore
from gastro_description.rig import load_rig
from gastro_testing.processes import NodeProcess, isolated_ros_env, run_to_completion, wait_for

ROOT = Path(__file__).resolve().parents[3]
REFERENCE_BAG = ROOT / 'bags' / 'reference' / 'sinusoid_pd'
NS = ['--ros-args', '-r', '__ns:=/gastro']
#: messages per two splits the recorder still records once playback is over (/diagnostics)
SETTLED_GROWTH = 20


def test_playback_clock_rate_and_offset():
    clock = PlaybackClock(10_000_000_000, 20_000_000_000, rate=2.0, start_offset_s=1.5)
    assert clock.first_ns == 11_500_000_000
    assert clock.position(0) == 11_500_000_000
    assert clock.position(1_000_000_000) == 13_500_000_000   # 1 s steady = 2 s of bag
    for bad in ({'rate': 0.0}, {'rate': float('nan')}, {'start_offset_s': -1.0},
                {'start_offset_s': 11.0}):
        with pytest.raises(PlaybackError):
            PlaybackClock(10_000_000_000, 20_000_000_000, **bad)
    with pytest.raises(PlaybackError):
        clock.position(-1)


def test_command_refusal_rule():
    assert is_command_topic('/gastro/pa1/pressure_cmd')
    assert is_command_topic('/gastro/ta3/vacuum_cmd')
    assert not is_command_topic('/gastro/pa1/displacement')
    assert command_refusal({}, allow_hardware=False) == ''
    assert command_refusal({'/gastro/actuation': 'dry_run'}, allow_hardware=False) == ''
    assert command_refusal({'/gastro/actuation': 'fake'}, allow_hardware=False) == ''
    reason = command_refusal({'/gastro/actuation': 'pca9685'}, allow_hardware=False)
    assert 'refusing' in reason and 'pca9685' in reason and '--skip-commands' in reason
    assert 'unknown' in command_refusal({'/x/actuation': None}, allow_hardware=False)
    assert command_refusal({'/gastro/actuation': 'pca9685'}, allow_hardware=True) == ''


def _wait_until_recorder_settles(env: dict[str, str], *, timeout_s: float = 90.0) -> None:
    """Wait until the recorder's message count (its /diagnostics, once a split) grows by no more
    than a trickle: it records /diagnostics too (its own and this probe's view of them), so the
    count never stands still; waiting for that took the whole timeout, 90 s of the test's 120.

    On a loaded machine the recorder takes its queue seconds behind the player; a SIGINT before
    it caught up would lose what is still queued, which is the recorder's business, not play's.
    """
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('settle_probe', context=context)
    counts: list[int] = []

    def on_diagnostics(message: DiagnosticArray) -> None:
        for status in message.status:
            if status.name == 'recorder':
                values = {kv.key: kv.value for kv in status.values}
                if values.get('messages', '').isdigit():
                    counts.append(int(values['messages']))
    node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 50)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        wait_for(lambda: len(counts) >= 3 and counts[-1] - counts[-3] <= SETTLED_GROWTH,
                 timeout_s=timeout_s,
                 spin=lambda t: executor.spin_once(timeout_sec=t))
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def _wait_for_node(env: dict[str, str], name: str, process: NodeProcess, *,
                   timeout_s: float = 60.0) -> None:
    """Wait until node ``name`` (fully qualified) is on the graph, as a newcomer sees it.

    play looks at the graph once, ``--delay`` after it starts; a node started just before it
    may not be up yet (``ros2 run`` takes seconds on a loaded machine), and play then rightly
    sees no actuation node at all. The test is about what play does with one that is there.
    """
    context = Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    node = rclpy.create_node('graph_probe', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def present() -> bool:
        return name in {f'{ns.rstrip("/")}/{n}' for n, ns in node.get_node_names_and_namespaces()}
    try:
        assert wait_for(lambda: present() or not process.running(), timeout_s=timeout_s,
                        spin=lambda t: executor.spin_once(timeout_sec=t)) and present(), \
            f'{name} never appeared on the graph:\n{process.output()[-2000:]}'
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def _messages(bag: Path) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {}
    with AnyReader([bag], default_typestore=jazzy_typestore()) as reader:
        for connection, _, raw in reader.messages():
            out.setdefault(connection.topic, []).append(bytes(raw))
    return out


def test_reference_bag_played_and_recorded_again_gives_the_same_figures(tmp_path):
    env = isolated_ros_env()
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(
        Path(__file__).resolve().parents[1] / 'config' / 'fastdds_recording.xml')
    again = tmp_path / 'again'
    recorder = NodeProcess('gastro_bags', 'recorder', *NS, '-p', f'output:={again}', env=env,
                           log_path=tmp_path / 'recorder.log').start()
    try:
        result = run_to_completion(
            ['ros2', 'run', 'gastro_bags', 'play', str(REFERENCE_BAG), '--reliable',
             '--wait-for-subscribers', '1', '--rate', '2'], env=env, timeout_s=120.0)
        assert result.returncode == 0, result.stdout + result.stderr
        assert 'play: ' in result.stdout
        _wait_until_recorder_settles(env)
    finally:
        assert recorder.stop(signal.SIGINT) == 0, recorder.output()

    before, after = _messages(REFERENCE_BAG), _messages(again)
    # every message there, byte for byte (play keeps the recorded bytes, header stamps included)
    lost = {topic: len(messages) - len(after.get(topic, ())) for topic, messages in
            before.items() if topic not in ('/clock', '/diagnostics')}
    assert not any(lost.values()), f'messages lost on the way: {lost}'
    for topic, messages in before.items():
        if topic not in ('/clock', '/diagnostics', '/gastro/run_info'):   # run_info: the new
            assert after[topic] == messages, f'{topic}: not the same messages'

    rig = load_rig()
    original = analyze_run(load_bag(REFERENCE_BAG, channels=rig.channel_names), rig).figures
    replayed = analyze_run(load_bag(again, channels=rig.channel_names), rig).figures
    # (NaN where a segment's wave had not begun in the reference bag's short run: the same)
    assert replayed.mean_rmse_mm == pytest.approx(original.mean_rmse_mm, rel=1e-12, nan_ok=True)
    assert replayed.mean_control_norm == pytest.approx(original.mean_control_norm, rel=1e-12,
                                                       nan_ok=True)
    for segment, value in original.segment_rmse_mm.items():
        assert replayed.segment_rmse_mm[segment] == pytest.approx(value, rel=1e-12, nan_ok=True)
    assert [c.window_s for c in replayed.channels] == [c.window_s for c in original.channels]
    assert replayed.window_s == pytest.approx(original.window_s)
    # sim-time bag: the player published /clock, within the bag's time span, to its end. Not
    # a count: /clock is best effort at 100 Hz and a recorder starved of CPU keeps only some.
    typestore = jazzy_typestore()

    def seconds(raw: bytes) -> float:
        clock = typestore.deserialize_cdr(raw, 'rosgraph_msgs/msg/Clock').clock
        return clock.sec + clock.nanosec * 1e-9
    clocks = [seconds(raw) for raw in after.get('/clock', ())]
    assert len(clocks) >= 2, 'the player published no /clock'
    assert all(b > a for a, b in zip(clocks, clocks[1:])), 'the played /clock went back'
    first, last = seconds(before['/clock'][0]), seconds(before['/clock'][-1])
    assert first - 1.0 <= clocks[0] and clocks[-1] <= last + 1.0
    assert clocks[-1] >= last - 1.0, f'/clock stopped at {clocks[-1]}, the bag ends at {last}'


def test_refuses_commands_onto_an_actuation_node_that_may_drive_hardware(tmp_path):
    env = isolated_ros_env()
    # the dry_run actuation of the last part, on a domain of its own, starts meanwhile
    safe_env = isolated_ros_env()
    # a node named actuation that cannot say its backend: hardware cannot be ruled out
    unknown = NodeProcess('gastro_sequencer', 'sequencer', *NS, '-r', '__node:=actuation',
                          env=env, log_path=tmp_path / 'impostor.log').start()
    safe = NodeProcess('gastro_actuation', 'actuation', *NS, '-p', 'backend:=dry_run',
                       env=safe_env, log_path=tmp_path / 'actuation.log').start()
    # --skip-commands plays no command topic and so never looks at the graph: it runs while
    # the impostor starts up
    beside = ThreadPoolExecutor(max_workers=1)
    try:
        skipped = beside.submit(run_to_completion, [
            'ros2', 'run', 'gastro_bags', 'play', str(REFERENCE_BAG), '--delay', '2',
            '--skip-commands', '--rate', '20'], env=env, timeout_s=90.0)
        _wait_for_node(env, '/gastro/actuation', unknown)
        # --delay: play's own discovery of the node (a new participant) on a loaded machine
        refused = run_to_completion(
            ['ros2', 'run', 'gastro_bags', 'play', str(REFERENCE_BAG), '--delay', '4'],
            env=env, timeout_s=60.0)
        assert refused.returncode == 2, refused.stdout + refused.stderr
        assert 'refusing to play command topics' in refused.stderr
        assert '/gastro/actuation (backend unknown' in refused.stderr
        skipped = skipped.result()
        assert skipped.returncode == 0, skipped.stdout + skipped.stderr
        unknown.stop()
        _wait_for_node(safe_env, '/gastro/actuation', safe)
        played = run_to_completion(
            ['ros2', 'run', 'gastro_bags', 'play', str(REFERENCE_BAG), '--delay', '2',
             '--rate', '20', '--start-offset', '8'], env=safe_env, timeout_s=60.0)
        assert played.returncode == 0, played.stdout + played.stderr
    finally:
        beside.shutdown(wait=True)
        unknown.stop()
        safe.stop()


def test_bad_arguments_are_one_line(tmp_path):
    env = isolated_ros_env()
    missing = run_to_completion(['ros2', 'run', 'gastro_bags', 'play', str(tmp_path / 'nope')],
                                env=env, timeout_s=60.0)
    assert missing.returncode == 2 and 'cannot read the bag' in missing.stderr
    offset = run_to_completion(['ros2', 'run', 'gastro_bags', 'play', str(REFERENCE_BAG),
                                '--start-offset', '99'], env=env, timeout_s=60.0)
    assert offset.returncode == 2 and 'past the end of the bag' in offset.stderr
