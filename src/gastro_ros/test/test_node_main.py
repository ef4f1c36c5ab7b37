"""Stopped during start-up, a node exits quietly (gastro_ros.node_main).

Every node executable goes through :mod:`gastro_ros.node_main` (checked against each package's
setup.py and each module that spins a node), and a SIGINT that lands while a node is still
importing (rclpy's native library already loaded, the node not built yet) leaves no traceback.
"""

from __future__ import annotations

import ast
import importlib
import os
import signal
from pathlib import Path

import pytest

from gastro_ros.node_main import INTERRUPTED_EXIT_CODE, NODE_MODULES
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

ROOT = Path(__file__).resolve().parents[3]


def _console_scripts() -> dict[str, str]:
    """Every package's console_scripts entry points: name -> 'module:function'."""
    scripts: dict[str, str] = {}
    for setup in sorted(ROOT.glob('src/*/setup.py')):
        for node in ast.walk(ast.parse(setup.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and \
                    ' = ' in node.value and ':' in node.value:
                name, _, target = node.value.partition(' = ')
                scripts[name.strip()] = target.strip()
    return scripts


def test_every_node_executable_goes_through_node_main():
    scripts = _console_scripts()
    assert scripts, 'no console_scripts found'
    for name in NODE_MODULES:
        assert scripts.get(name) == f'gastro_ros.node_main:{name}', (name, scripts.get(name))
    # a module that spins a node is reached only through node_main
    spinning = {
        '.'.join(path.relative_to(path.parents[1]).with_suffix('').parts)
        for path in ROOT.glob('src/*/gastro_*/*.py')
        if 'spin_node(' in path.read_text(encoding='utf-8') and path.name != 'spin.py'}
    direct = {target.partition(':')[0] for target in scripts.values()}
    assert not spinning & direct, f'node modules started directly: {spinning & direct}'
    assert spinning <= set(NODE_MODULES.values()), spinning - set(NODE_MODULES.values())
    for module in NODE_MODULES.values():
        assert callable(importlib.import_module(module).main), module


def _importing(pid: int) -> bool:
    """rclpy's native library is mapped: the node process is importing its modules."""
    try:
        return '_rclpy_pybind11' in Path(f'/proc/{pid}/maps').read_text()
    except OSError:
        return False


@pytest.mark.ros
@pytest.mark.parametrize('package, executable', [
    ('gastro_sequencer', 'sequencer'), ('gastro_control', 'controller'),
    ('gastro_bags', 'recorder')])
def test_sigint_during_import_exits_quietly(tmp_path, package, executable):
    log = tmp_path / f'{executable}.log'
    extra = ['-p', f'output:={tmp_path / "bag"}'] if executable == 'recorder' else []
    process = NodeProcess(package, executable, '--ros-args', '-r', '__ns:=/quiet', *extra,
                          env=isolated_ros_env(), log_path=log).start()
    try:
        assert process.process is not None
        # ros2 run executes the node in place: the same pid imports the node's modules
        assert wait_for(lambda: _importing(process.process.pid) or not process.running(),
                        timeout_s=60.0, poll_s=0.002), process.output()
        os.kill(process.process.pid, signal.SIGINT)
        process.process.wait(timeout=60.0)
    finally:
        code = process.stop(signal.SIGKILL)
    output = process.output()
    assert 'Traceback' not in output and 'KeyboardInterrupt' not in output, output
    # interrupted while importing (130), or, on a fast machine, once spinning (0)
    assert code in (INTERRUPTED_EXIT_CODE, 0), (code, output)
    print(f'\nFIGURE {executable}: SIGINT while importing -> exit {code}, '
          f'{len(output.splitlines())} line(s) of output')
