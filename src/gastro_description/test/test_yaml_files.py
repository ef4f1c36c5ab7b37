"""The one YAML reader: typo -> nearest valid key, syntax error -> one line with its position."""

from __future__ import annotations

import pytest

from gastro_description.rig import RigDescriptionError, load_rig
from gastro_description.yaml_files import nearest_name, unknown_key_problem


def test_nearest_name_finds_the_typo_and_nothing_for_a_stranger() -> None:
    names = ['controller', 'rate_hz', 'trigger']
    assert nearest_name('controler', names) == 'controller'
    assert nearest_name('rat_hz', names) == 'rate_hz'
    assert nearest_name('zzz', names) is None
    assert unknown_key_problem('rat_hz', names) == "unknown key (did you mean 'rate_hz'?)"
    assert unknown_key_problem('zzz', names) == 'unknown key (typo?)'


def test_rig_file_with_a_misspelt_key_names_it_and_the_nearest(tmp_path) -> None:
    lines = open(load_rig().source, encoding='utf-8').read().splitlines()
    at = next(i for i, line in enumerate(lines) if line.strip() == 'course:')
    indent = lines[at][:len(lines[at]) - len(lines[at].lstrip())]
    lines.insert(at, f'{indent}cuorse: 1')
    path = tmp_path / 'rig.yaml'
    path.write_text('\n'.join(lines) + '\n')
    with pytest.raises(RigDescriptionError) as caught:
        load_rig(path)
    assert str(caught.value) == f"{path}: rig.cuorse: unknown key (did you mean 'course'?)"


def test_yaml_syntax_error_is_one_line_with_line_and_column(tmp_path) -> None:
    path = tmp_path / 'rig.yaml'
    path.write_text('gastro:\n  ros__parameters:\n    rig: [1, 2\n')
    with pytest.raises(RigDescriptionError) as caught:
        load_rig(path)
    message = str(caught.value)
    assert message.startswith(f'{path}: ') and '\n' not in message
    assert 'not valid YAML at line 4, column 1' in message
