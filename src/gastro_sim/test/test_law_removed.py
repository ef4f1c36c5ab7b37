"""Removing a law's registry line makes it unknown everywhere, each entry point refusing it by
name: run in a fresh interpreter whose ``gastro_control.registry`` is the registry's source
without the ``pid`` line (nothing else changed, the law's module still on disk)."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import gastro_control.registry

SCRIPT = textwrap.dedent('''
    import json, sys, types
    path = sys.argv[1]
    source = open(path, encoding='utf-8').read()
    kept = [line for line in source.splitlines(keepends=True)
            if not line.strip().startswith("'pid':")]
    assert len(kept) == len(source.splitlines()) - 1, 'no single pid line in the registry'
    registry = types.ModuleType('gastro_control.registry')
    registry.__file__ = path
    exec(compile(''.join(kept), path, 'exec'), registry.__dict__)
    import gastro_control
    sys.modules['gastro_control.registry'] = registry
    gastro_control.registry = registry

    import contextlib, io
    seen = {'names': list(registry.LAW_NAMES)}

    def refusal(what, call):
        try:
            call()
        except Exception as exc:          # what it says is the point
            seen[what] = f'{type(exc).__name__}: {exc}'
        else:
            seen[what] = 'accepted'

    from gastro_control.config import ControllerConfig
    from gastro_control.controller_node import PARAMETERS
    from gastro_control.controllers import make_controller
    from gastro_description.rig import load_rig
    rig = load_rig()
    refusal('make_controller', lambda: make_controller('pid', rig))
    refusal('config', lambda: ControllerConfig().with_changes(ki_n_per_mm_s=1.0))
    (controller,) = [spec for spec in PARAMETERS if spec.name == 'controller']
    seen['node_choices'] = list(controller.choices)
    seen['node_parameters'] = [spec.name for spec in PARAMETERS]
    seen['node_value'] = controller.problem('pid')

    from gastro_sim.batch import main as batch_main
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr):
        code = batch_main(['--controller', 'pid', '--duration', '0.1'])
    seen['batch_cli'] = f'exit {code}: {stderr.getvalue().strip()}'

    from gastro_sim.sweep_spec import parse_sweep_spec
    refusal('sweep', lambda: parse_sweep_spec(
        {'name': 'x', 'duration_s': 1.0, 'base': {'controller': 'pid'}}))

    from gastro_console.actions import CONTROLLER_CHOICES
    seen['console_choices'] = list(CONTROLLER_CHOICES)
    print(json.dumps(seen))
''')


def test_removing_the_registry_line_makes_pid_unknown_everywhere() -> None:
    result = subprocess.run([sys.executable, '-c', SCRIPT, gastro_control.registry.__file__],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    seen = json.loads(result.stdout.strip().splitlines()[-1])
    assert seen['names'] == [name for name in gastro_control.registry.LAW_NAMES
                             if name != 'pid']
    known = ', '.join(name for name in gastro_control.registry.LAW_NAMES if name != 'pid')
    assert seen['make_controller'] == f"UnknownLawError: unknown controller 'pid' (known: {known})"
    assert seen['config'] == ('ControllerConfigError: ki_n_per_mm_s: no such controller '
                              'option')
    assert 'pid' not in seen['node_choices'] and 'pd' in seen['node_choices']
    assert 'ki_n_per_mm_s' not in seen['node_parameters']
    assert 'pid' in seen['node_value'], seen['node_value']     # the node refuses it by name
    assert seen['batch_cli'].startswith("exit 2: error: --controller: unknown 'pid' (known: ")
    assert 'pid' in seen['sweep'] and seen['sweep'] != 'accepted', seen['sweep']
    assert 'pid' not in seen['console_choices'] and 'pd' in seen['console_choices']
