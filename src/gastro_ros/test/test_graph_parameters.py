"""A graph's parameter files checked whole: values no node declares, sections reaching no node."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from gastro_ros.graph_parameters import (
    DeclaredParameters,
    graph_problems,
    read_declared,
    read_sections,
    write_declared,
)

CONTROLLER = DeclaredParameters('/gastro/controller', frozenset(
    {'controller', 'rate_hz', 'trigger', 'use_sim_time', 'rig_file'}))
SIM = DeclaredParameters('/gastro/sim', frozenset({'mode', 'seed', 'use_sim_time', 'rig_file'}))
GRAPH = [CONTROLLER, SIM]

GOOD = """\
/**:
  ros__parameters:
    use_sim_time: true
/**/sim:
  ros__parameters:
    mode: lockstep
gastro:
  controller:
    ros__parameters:
      controller: pd
"""


def _file(tmp_path: Path, text: str, name: str = 'graph.yaml') -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_sections_resolve_as_rcl_does_with_their_lines(tmp_path) -> None:
    path = _file(tmp_path, GOOD + 'controller:\n  ros__parameters:\n    rate_hz: 5.0\n'
                 '    nested:\n      depth: 1\n')
    sections = read_sections(path)
    assert [(s.written, s.pattern, s.line) for s in sections] == [
        ('/**', '/**', 1), ('/**/sim', '/**/sim', 4),
        ('gastro/controller', '/gastro/controller', 8), ('controller', '/controller', 11)]
    assert [(v.name, v.line) for v in sections[-1].values] == [
        ('rate_hz', 13), ('nested.depth', 15)]
    assert sections[2].reaches('/gastro/controller')
    assert not sections[3].reaches('/gastro/controller')
    assert sections[0].reaches('/gastro/sim') and sections[1].reaches('/sim')
    assert not sections[1].reaches('/gastro/simulator')
    assert graph_problems(sections[:3], GRAPH) == []


def test_a_shared_key_that_no_node_declares(tmp_path) -> None:
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    use_sim_time: true\n    rat_hz: 5.0\n'
                           '    seed: 3\n')
    # seed is the sim's alone, and still fine under /**: some node of the graph reads it
    assert graph_problems(read_sections(path), GRAPH) == [
        f"{path}:4: /**.ros__parameters.rat_hz: no parameter 'rat_hz' in any of the 2 nodes "
        "it reaches (did you mean 'rate_hz'?)"]


def test_a_misspelt_section_and_a_relative_one_reach_no_node(tmp_path) -> None:
    path = _file(tmp_path, '/**/ctrller:\n  ros__parameters:\n    controller: pd\n'
                           'controller:\n  ros__parameters:\n    controller: pd\n'
                           '/lab/unheard_of:\n  ros__parameters:\n    x: 1\n')
    problems = graph_problems(read_sections(path), GRAPH)
    assert problems[0] == (
        f"{path}:1: section '/**/ctrller' reaches no node of this graph (/gastro/controller, "
        "/gastro/sim); did you mean '/**/controller'?")
    assert problems[1].startswith(f"{path}:4: section 'controller' reaches no node")
    assert "so 'controller' means '/controller': write '/**/controller'" in problems[1]
    assert problems[2].endswith("check the node's name and namespace")
    assert len(problems) == 3


def test_a_key_in_a_nodes_own_section_names_that_node(tmp_path) -> None:
    path = _file(tmp_path, '/**/controller:\n  ros__parameters:\n    controler: pd\n'
                           '    zzz: 1\n')
    assert graph_problems(read_sections(path), GRAPH) == [
        f"{path}:3: /**/controller.ros__parameters.controler: no parameter 'controler' in "
        "/gastro/controller (did you mean 'controller'?)",
        f"{path}:4: /**/controller.ros__parameters.zzz: no parameter 'zzz' in "
        "/gastro/controller (typo?)"]


def test_declared_names_round_trip_and_a_foreign_record_is_refused(tmp_path) -> None:
    write_declared(tmp_path, '/gastro/controller', ['rate_hz', 'controller'])
    assert read_declared(tmp_path, '/gastro/controller') == DeclaredParameters(
        '/gastro/controller', frozenset({'rate_hz', 'controller'}))
    assert read_declared(tmp_path, '/gastro/sim') is None
    (tmp_path / 'gastro.sim.json').write_text(json.dumps({'node': '/other', 'parameters': []}))
    try:
        read_declared(tmp_path, '/gastro/sim')
    except ValueError as exc:
        assert 'not the declared parameters of /gastro/sim' in str(exc)
    else:
        raise AssertionError('a record of another node was taken')


def _check(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', 'gastro_ros.graph_parameters', *args],
                          capture_output=True, text=True, timeout=60)


def test_the_command_waits_for_every_node_then_checks(tmp_path) -> None:
    declared = tmp_path / 'declared'
    for node in GRAPH:
        write_declared(declared, node.node_fqn, node.names)
    good = _file(tmp_path, GOOD)
    bad = _file(tmp_path, '/**:\n  ros__parameters:\n    rat_hz: 5.0\n', 'bad.yaml')
    nodes = ['--node', '/gastro/controller', '--node', '/gastro/sim']
    result = _check('--declared-dir', str(declared), *nodes, good)
    assert result.returncode == 0, result.stderr
    assert '1 file(s), 3 section(s), 3 value(s): each reaches a node' in result.stdout
    result = _check('--declared-dir', str(declared), *nodes, good, bad)
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        f"error: {bad}:3: /**.ros__parameters.rat_hz: no parameter 'rat_hz' in any of the 2 "
        "nodes it reaches (did you mean 'rate_hz'?)"]
    # a node that never starts: nothing is claimed about the values meant for it
    result = _check('--declared-dir', str(declared), *nodes, '--node', '/gastro/recorder',
                    '--timeout', '0.3', bad)
    assert result.returncode == 0
    assert 'not done, /gastro/recorder did not start within 0.3 s' in result.stdout
    result = _check('--declared-dir', str(declared), *nodes, str(tmp_path / 'missing.yaml'))
    assert result.returncode == 2 and 'missing.yaml: cannot read file' in result.stderr


def test_the_check_runs_without_rclpy() -> None:
    # launch.sh runs it beside the graph: it must stay a small process, never a ROS 2 one
    import subprocess
    import sys
    code = 'import sys, gastro_ros.graph_parameters; sys.exit("rclpy" in sys.modules)'
    assert subprocess.run([sys.executable, '-c', code], check=False).returncode == 0
