"""The workspace itself: package manifests, the minimal `ros2 run`, the graph launcher."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

from gastro_testing.processes import default_signals, isolated_ros_env, run_to_completion, wait_for

ROOT = Path(__file__).resolve().parents[3]
PACKAGES = sorted(p.parent for p in (ROOT / 'src').glob('*/package.xml'))


def test_every_package_is_a_format3_ament_python_package() -> None:
    assert {p.name for p in PACKAGES} >= {
        'gastro_description', 'gastro_sequencer', 'gastro_control', 'gastro_sim',
        'gastro_sensors', 'gastro_actuation', 'gastro_bags'}
    for package_dir in PACKAGES:
        # catkin_pkg is what colcon uses; an invalid maintainer e-mail makes colcon treat the
        # package as plain Python, silently, so parse it the same way and check strictly.
        package = parse_package(package_dir / 'package.xml')
        package.validate()
        assert package.package_format == 3
        assert package.get_build_type() == 'ament_python'
        assert (package_dir / 'resource' / package.name).is_file()
        setup_cfg = (package_dir / 'setup.cfg').read_text()
        assert f'script_dir=$base/lib/{package.name}' in setup_cfg
        assert f'install_scripts=$base/lib/{package.name}' in setup_cfg


def test_colcon_sees_ament_python_packages() -> None:
    result = run_to_completion(['colcon', 'list', '--base-paths', str(ROOT / 'src')])
    assert result.returncode == 0, result.stderr
    for package_dir in PACKAGES:
        assert re.search(rf'^{package_dir.name}\s.*\(ros\.ament_python\)$', result.stdout,
                         re.MULTILINE), result.stdout


def test_ros2_run_resolves_through_the_ament_index() -> None:
    result = run_to_completion(['ros2', 'run', 'gastro_description', 'no_such_exe'])
    assert result.returncode == 1
    assert "no executable 'no_such_exe' in package 'gastro_description'" in result.stderr
    result = run_to_completion(['ros2', 'run', 'no_such_package', 'x'])
    assert result.returncode == 1
    assert "package 'no_such_package' not found" in result.stderr


def test_ros2_other_verbs_say_they_need_ros2cli() -> None:
    ros2 = run_to_completion(['ros2', '--help'])
    if 'minimal ros2' not in ros2.stdout:
        pytest.skip('a real ros2cli is installed here; this checks the venv stand-in only')
    result = run_to_completion(['ros2', 'topic', 'list'])
    assert result.returncode == 2
    assert "verb 'topic' is not available here" in result.stderr
    assert 'ros2cli' in result.stderr


def _started_pids(output: str) -> list[int]:
    return [int(pid) for pid in re.findall(r'pid (\d+)', output)]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie still answers kill(0); it is gone for our purpose once reaped or a zombie
    status = Path(f'/proc/{pid}/status')
    return status.exists() and 'zombie' not in status.read_text()


@pytest.mark.ros
@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_launcher_stops_every_node_it_started(tmp_path, stop_signal) -> None:
    executables = ROOT / 'install' / 'gastro_sequencer' / 'lib' / 'gastro_sequencer'
    if not (executables / 'sequencer').exists():
        pytest.fail('gastro_sequencer is not built: run make build')
    log_dir = tmp_path / 'logs'
    launcher = subprocess.Popen(
        [str(ROOT / 'scripts' / 'launch.sh'), '--ns', '/launchtest', '--log-dir', str(log_dir),
         'gastro_sequencer:sequencer:seq_a', 'gastro_sequencer:sequencer:seq_b'],
        env=isolated_ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True, preexec_fn=default_signals)
    lines: list[str] = []
    assert launcher.stdout is not None
    while len(_started_pids(''.join(lines))) < 2:
        line = launcher.stdout.readline()
        assert line, ''.join(lines)
        lines.append(line)
    pids = _started_pids(''.join(lines))
    try:
        _stop_and_check(launcher, pids, log_dir, stop_signal)
    finally:  # whatever failed above, leave no process of this test behind
        for pid in [launcher.pid, *pids]:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def _stop_and_check(launcher: subprocess.Popen, pids: list[int], log_dir: Path,
                    stop_signal: int) -> None:
    assert wait_for(lambda: all(_alive(pid) for pid in pids), timeout_s=5.0)
    # let both nodes come up fully before stopping them
    assert wait_for(lambda: (log_dir / 'seq_a.log').exists() and (log_dir / 'seq_b.log').exists(),
                    timeout_s=10.0)
    time.sleep(1.0)
    sent_at = time.monotonic()
    launcher.send_signal(stop_signal)
    rest, _ = launcher.communicate(timeout=30)
    stopped_ms = (time.monotonic() - sent_at) * 1e3
    assert launcher.returncode == 128 + stop_signal, rest
    assert 'graph stopped' in rest
    assert not any(_alive(pid) for pid in pids), 'a node outlived its launcher'
    assert 'did not stop' not in rest, rest
    print(f'\nFIGURE graph {signal.Signals(stop_signal).name}: launcher and its {len(pids)} '
          f'nodes gone {stopped_ms:.0f} ms after the signal, no orphan')


@pytest.mark.ros
def test_launcher_checks_the_parameter_files_against_the_whole_graph(tmp_path) -> None:
    # What every node alone passes and rcl ignores: a key no node declares under /**, a misspelt
    # node section, a relative one (rcl reads 'seq_b:' as /seq_b, not /launchtest/seq_b).
    params = tmp_path / 'graph.yaml'
    params.write_text('/**:\n  ros__parameters:\n    preset: paper\n    presett: paper\n'
                      '/**/seqa:\n  ros__parameters:\n    preset: paper\n'
                      'seq_b:\n  ros__parameters:\n    preset: paper\n')
    result = subprocess.run(
        [str(ROOT / 'scripts' / 'launch.sh'), '--ns', '/launchtest', '--log-dir',
         str(tmp_path / 'logs'), '--params', str(params),
         'gastro_sequencer:sequencer:seq_a', 'gastro_sequencer:sequencer:seq_b'],
        env=isolated_ros_env(), capture_output=True, text=True, timeout=180,
        start_new_session=True, preexec_fn=default_signals)
    assert result.returncode == 2, result.stdout + result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith('error: ')]
    assert errors == [
        f"error: {params}:4: /**.ros__parameters.presett: no parameter 'presett' in any of the "
        "2 nodes it reaches (did you mean 'preset'?)",
        f"error: {params}:5: section '/**/seqa' reaches no node of this graph "
        "(/launchtest/seq_a, /launchtest/seq_b); did you mean '/**/seq_a'?",
        f"error: {params}:8: section 'seq_b' reaches no node of this graph (/launchtest/seq_a, "
        "/launchtest/seq_b); rcl reads a section without a leading '/' from the root namespace, "
        "so 'seq_b' means '/seq_b': write '/**/seq_b' (or '/launchtest/seq_b')"], result.stderr
    assert 'graph stopped' in result.stdout
