"""A node's command line against its declared parameters: every mistake one line, file and key."""

from __future__ import annotations

from pathlib import Path

from gastro_ros.parameter_files import (
    override_names,
    parameter_files,
    parameter_problems,
    syntax_problems,
)

DECLARED = ['controller', 'rate_hz', 'trigger', 'use_sim_time', 'rig_file']


def _file(tmp_path: Path, text: str) -> str:
    path = tmp_path / 'params.yaml'
    path.write_text(text)
    return str(path)


def test_misspelt_keys_name_the_file_the_key_and_the_nearest_parameter(tmp_path) -> None:
    path = _file(tmp_path, '/**/controller:\n  ros__parameters:\n    controler: pd\n'
                           '    rat_hz: 100.0\n    trigger: timer\n')
    problems = parameter_problems(['--ros-args', '--params-file', path],
                                  node_fqn='/gastro/controller', declared=DECLARED)
    assert problems == [
        f"{path}: /**/controller.ros__parameters.controler: /gastro/controller has no "
        "parameter 'controler' (did you mean 'controller'?)",
        f"{path}: /**/controller.ros__parameters.rat_hz: /gastro/controller has no "
        "parameter 'rat_hz' (did you mean 'rate_hz'?)"]


def test_sections_for_other_nodes_and_shared_sections_are_not_this_nodes(tmp_path) -> None:
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    use_sim_time: true\n    anything: 1\n'
                           '/**/sim:\n  ros__parameters:\n    mode: lockstep\n'
                           '/other/controller:\n  ros__parameters:\n    nonsense: 1\n'
                           'controller:\n  ros__parameters:\n    rate_hz: 200.0\n')
    assert parameter_problems(['--params-file', path], node_fqn='/gastro/controller',
                              declared=DECLARED) == []
    assert parameter_problems(['--params-file', path], node_fqn='/controller',
                              declared=DECLARED) == []
    problems = parameter_problems(['--params-file', path], node_fqn='/other/controller',
                                  declared=DECLARED)
    assert len(problems) == 1 and "no parameter 'nonsense'" in problems[0]


def test_unknown_override_on_the_command_line() -> None:
    args = ['--ros-args', '-p', 'rat_hz:=5.0', '-p', 'trigger:=timer', '-p', 'sim:seed:=3']
    assert override_names(args) == ['rat_hz', 'trigger', 'sim:seed']
    assert parameter_problems(args, node_fqn='/controller', declared=DECLARED) == [
        "-p rat_hz: /controller has no parameter 'rat_hz' (did you mean 'rate_hz'?)"]


def test_yaml_syntax_error_is_one_line_with_position(tmp_path) -> None:
    path = _file(tmp_path, '/**/controller:\n  ros__parameters:\n    rate_hz: [1, 2\n')
    args = ['--ros-args', '--params-file', path]
    assert parameter_files(args) == [path]
    [problem] = syntax_problems(args)
    assert problem.startswith(f'{path}: not valid YAML at line 4, column 1')
    assert '\n' not in problem
    missing = str(tmp_path / 'missing.yaml')
    assert syntax_problems(['--params-file', missing]) == [
        f'{missing}: cannot read file (No such file or directory)']
