"""A test run stopped at any point, by any signal, leaves no process behind.

A watcher process (a child subreaper: ``prctl(PR_SET_CHILD_SUBREAPER)``, so every process that
loses its parent below it is re-parented to it, whatever session or group it moved to and
whatever environment it has) starts ``pytest`` on a real graph test, waits until the graph's
nodes run (and, for the lockstep graph, until the inner test says so: ``held_graph.py``
holds its graph running until a signal, so the signal lands mid-run), sends the signal to pytest
alone (as a runner or the OOM killer does; a terminal's
Ctrl-C would reach the whole group, which is easier), and then lists what still runs below it
until nothing does or 90 s pass. The check is independent of how the plugin finds the run's
processes: the kernel's parent links, not the reaper's list or token.
"""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from gastro_testing.processes import isolated_ros_env

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[3]
HELD_GRAPH = Path(__file__).with_name('held_graph.py')


def _held_marker() -> str:
    """held_graph.MARKER (a file pytest does not collect, loaded by path)."""
    spec = importlib.util.spec_from_file_location('held_graph', HELD_GRAPH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.MARKER


WATCHER = r'''
import ctypes, json, os, signal, subprocess, sys, time

PR_SET_CHILD_SUBREAPER = 36
if ctypes.CDLL(None, use_errno=True).prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) != 0:
    sys.exit('prctl(PR_SET_CHILD_SUBREAPER) failed')
signum, log_path, ready = int(sys.argv[1]), sys.argv[2], sys.argv[3].split(',')
marker = sys.argv[4].encode()  # a line the inner test prints once its graph runs ('': none)
me = os.getpid()


def descendants():
    children = {}
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/stat') as stat:
                fields = stat.read().rsplit(')', 1)[1].split()
            with open(f'/proc/{entry}/cmdline', 'rb') as cmdline:
                command = cmdline.read().replace(b'\0', b' ').decode(errors='replace').strip()
            if not command:  # exiting, or a process that cleared its title: name it anyway
                with open(f'/proc/{entry}/comm') as comm:
                    command = f'[{comm.read().strip()}] pid {entry} state {fields[0]}'
        except OSError:
            continue
        if fields[0] != 'Z':
            children.setdefault(int(fields[1]), []).append((int(entry), command))
    found, todo = [], [me]
    while todo:
        for pid, command in children.get(todo.pop(), []):
            found.append((pid, command))
            todo.append(pid)
    return found


with open(log_path, 'wb') as log:
    # An xdist worker ignores SIGINT (Ctrl-C is its controller's), and an ignored signal stays
    # ignored across exec: Python then installs no KeyboardInterrupt handler, and the run a
    # terminal's Ctrl-C would stop ignored it. The run gets SIGINT's default back, as from a shell.
    run = subprocess.Popen([sys.executable, '-m', 'pytest', '-q', '-s', '-p', 'no:cacheprovider',
                            *sys.argv[5:]], stdout=log, stderr=subprocess.STDOUT,
                           preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 240.0
    while run.poll() is None and time.monotonic() < deadline:
        commands = [command for _, command in descendants()]
        if (all(any(pattern in command for command in commands) for pattern in ready)
                and marker in open(log_path, 'rb').read()):
            break
        time.sleep(0.1)
    was_ready = run.poll() is None and time.monotonic() < deadline
    seen = sorted(command for _, command in descendants())
    os.kill(run.pid, signum)
    code = run.wait()
    deadline = time.monotonic() + 90.0
    while time.monotonic() < deadline:
        while True:  # reap what was re-parented to us
            try:
                if os.waitpid(-1, os.WNOHANG) == (0, 0):
                    break
            except ChildProcessError:
                break
        left = descendants()
        if not left:
            break
        time.sleep(0.1)
    print(json.dumps({'ready': was_ready, 'code': code, 'seen': seen,
                      'left': [command for _, command in descendants()]}))
'''

CHROMIUM = Path('/usr/bin/chromium')
# (inner test file, what must run before the signal, the line the inner test prints first)
BROWSER = ('src/gastro_console/test/test_browser.py', 'chromium,/lib/gastro_sim/sim,'
           '/lib/gastro_console/console', '')
# A graph held running until the signal (held_graph.py), which it awaits by its printed line:
# a short graph test (the lockstep comparison ran 4 s) let the signal land in its teardown
# (exit 0) or, sent as the sequencer started, in a process start where it was lost.
LOCKSTEP = (str(HELD_GRAPH.relative_to(ROOT)),
            '/lib/gastro_sim/sim,/lib/gastro_control/controller,/lib/gastro_sequencer/sequencer',
            _held_marker())


@pytest.mark.parametrize(('signum', 'graph'), [
    (signal.SIGKILL, BROWSER),
    (signal.SIGTERM, BROWSER),
    (signal.SIGINT, LOCKSTEP),
    (signal.SIGHUP, LOCKSTEP),
    (signal.SIGKILL, LOCKSTEP),
], ids=['SIGKILL-browser', 'SIGTERM-browser', 'SIGINT-lockstep', 'SIGHUP-lockstep',
        'SIGKILL-lockstep'])
def test_a_stopped_run_leaves_no_process(tmp_path, signum, graph) -> None:
    test_file, ready, marker = graph
    if 'chromium' in ready and not CHROMIUM.exists():
        if os.environ.get('CI') == 'true':
            pytest.fail(f'{CHROMIUM} missing; with CI=true the browser test must run')
        pytest.skip(f'no browser: {CHROMIUM} missing')
    env = isolated_ros_env()
    # the run under test is a run of its own, on this test's domain
    env.pop('PYTEST_XDIST_WORKER', None)
    env['GASTRO_TEST_DOMAINS'] = env['ROS_DOMAIN_ID']
    log = tmp_path / 'pytest.log'
    watcher = subprocess.run(
        [sys.executable, '-c', WATCHER, str(int(signum)), str(log), ready, marker,
         str(ROOT / test_file)],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=420, start_new_session=True)
    assert watcher.returncode == 0, watcher.stderr
    report = json.loads(watcher.stdout.strip().splitlines()[-1])
    run_log = log.read_text(errors='replace')[-3000:]
    assert report['ready'], f'the graph never ran: {report["seen"]}\n{run_log}'
    assert report['left'] == [], f'left running after {signum.name}: {report["left"]}\n{run_log}'
    if signum != signal.SIGKILL:
        # the run got to its teardown and said it was interrupted
        assert report['code'] != 0 and 'KeyboardInterrupt' in run_log, run_log
