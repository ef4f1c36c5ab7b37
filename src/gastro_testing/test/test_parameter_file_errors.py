"""Installed nodes refuse a wrong parameter file or ``-p`` with one line and exit 2 (issue:
rcl ignores unknown keys silently, and a YAML error used to end in an RCLError traceback)."""

from __future__ import annotations

import pytest

from gastro_testing.processes import isolated_ros_env, run_to_completion


def _run(package: str, executable: str, *args: str):
    return run_to_completion(['ros2', 'run', package, executable, '--ros-args', *args],
                             env=isolated_ros_env(), timeout_s=60.0)


def _one_error_line(result) -> str:
    """Exit 2, no traceback, one ``error:`` line (beside the node's or rcl's own log lines)."""
    assert result.returncode == 2, (result.returncode, result.stderr)
    assert 'Traceback' not in result.stderr, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith('error: ')]
    assert len(lines) == 1, result.stderr
    return lines[0]


@pytest.mark.parametrize('package, executable, text, expected', [
    ('gastro_control', 'controller',
     '/**/controller:\n  ros__parameters:\n    controler: pd\n',
     "/**/controller.ros__parameters.controler: /controller has no parameter 'controler' "
     "(did you mean 'controller'?)"),
    ('gastro_sequencer', 'sequencer',
     '/**/sequencer:\n  ros__parameters:\n    rat_hz: 50.0\n',
     "/**/sequencer.ros__parameters.rat_hz: /sequencer has no parameter 'rat_hz' "
     "(did you mean 'rate_hz'?)"),
    ('gastro_sequencer', 'sequencer',
     '/**/sequencer:\n  ros__parameters:\n    rate_hz: [50.0\n',
     'not valid YAML at line 4, column 1'),
])
def test_wrong_parameter_file_is_one_line_naming_file_and_key(tmp_path, package, executable,
                                                              text, expected) -> None:
    path = tmp_path / 'params.yaml'
    path.write_text(text)
    line = _one_error_line(_run(package, executable, '--params-file', str(path)))
    assert line.startswith(f'error: {path}: ') and expected in line, line


def test_unknown_override_is_one_line() -> None:
    line = _one_error_line(_run('gastro_sequencer', 'sequencer', '-p', 'rat_hz:=50.0'))
    assert "-p rat_hz: /sequencer has no parameter 'rat_hz' (did you mean 'rate_hz'?)" in line


def test_arguments_rcl_cannot_parse_are_one_line() -> None:
    line = _one_error_line(_run('gastro_sequencer', 'sequencer', '-p', 'rate_hz:=[1,'))
    assert 'cannot parse the ROS arguments' in line
