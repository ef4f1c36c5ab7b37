"""A rig file with a unit slip stops the nodes that load it: one line, exit 2 (issue 25)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from gastro_description.rig import default_rig_file
from gastro_testing.processes import isolated_ros_env, run_to_completion

pytestmark = pytest.mark.ros


def slipped(tmp_path: Path, section: str, key: str, value: float) -> Path:
    document = yaml.safe_load(default_rig_file().read_text())
    document['/**']['ros__parameters']['rig'][section][key] = value
    path = tmp_path / 'slipped_rig.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


@pytest.mark.parametrize(('package', 'executable', 'arguments', 'section', 'key', 'value',
                          'slip'), [
    ('gastro_actuation', 'actuation', ['-p', 'backend:=dry_run'], 'limits', 'pressure_max_pa',
     95.0, '95.0 Pa: did you mean kPa (95000 Pa)?'),
    ('gastro_actuation', 'actuation', ['-p', 'backend:=dry_run'], 'limits', 'command_timeout_s',
     100.0, '100.0 s: did you mean ms (0.1 s)?'),
    ('gastro_control', 'controller', [], 'limits', 'measurement_max_age_s', 50.0,
     '50.0 s: did you mean ms (0.05 s)?'),
])
def test_a_node_given_a_slipped_rig_exits_2_naming_file_key_and_slip(
        tmp_path, package, executable, arguments, section, key, value, slip) -> None:
    path = slipped(tmp_path, section, key, value)
    result = run_to_completion(['ros2', 'run', package, executable, '--ros-args', *arguments,
                                '-p', f'rig_file:={path}'], env=isolated_ros_env())
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f'error: {path}: rig.{section}.{key}: {slip}'), lines[0]
    assert 'Traceback' not in result.stdout + result.stderr
