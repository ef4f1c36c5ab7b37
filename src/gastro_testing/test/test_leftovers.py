"""The pre-run cleaners: stale Fast DDS shared memory and dead runs' network namespaces.

Each is checked on real files and processes: a lock held by another process, a file another
process maps, a namespace with a process inside whose creator is gone, one whose creator lives.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gastro_testing import netns, shm

HOLD_LOCK = r'''
import fcntl, sys, time
fd = open(sys.argv[1], 'ab')
fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
print('held', flush=True)
time.sleep(60)
'''
MAP_FILE = r'''
import mmap, sys, time
f = open(sys.argv[1], 'r+b')
m = mmap.mmap(f.fileno(), 0)
print('held', flush=True)
time.sleep(60)
'''


def _touch(directory: Path, name: str, *, age_s: float = 600.0, size: int = 4096) -> Path:
    path = directory / name
    path.write_bytes(b'\0' * size)
    old = time.time() - age_s
    os.utime(path, (old, old))
    return path


def _holding(script: str, path: Path) -> subprocess.Popen:
    child = subprocess.Popen([sys.executable, '-c', script, str(path)], stdout=subprocess.PIPE,
                             text=True)
    assert child.stdout.readline().strip() == 'held'
    return child


def test_only_files_no_live_process_uses_are_stale(tmp_path) -> None:
    dead = 'fastrtps_00000000000000aa'
    locked = 'fastrtps_00000000000000bb'
    young = 'fastrtps_00000000000000cc'
    for name in (dead, locked, young):
        _touch(tmp_path, name)
        _touch(tmp_path, f'{name}_el', size=0)
    for name in ('fastrtps_port7411', 'fastrtps_port7413', 'fastrtps_port7415',
                 'fastrtps_port7417'):
        _touch(tmp_path, name)
        _touch(tmp_path, f'sem.{name}_mutex', size=32)
    _touch(tmp_path, 'fastrtps_port7413_el', size=0)       # its listener is alive
    _touch(tmp_path, 'fastrtps_port7417_sl', size=0)       # a dead shared listener
    _touch(tmp_path, 'something_else')                     # not Fast DDS: never touched
    os.utime(tmp_path / young)                             # being created just now
    children = [_holding(HOLD_LOCK, tmp_path / f'{locked}_el'),
                _holding(HOLD_LOCK, tmp_path / 'fastrtps_port7413_el'),
                _holding(MAP_FILE, tmp_path / 'fastrtps_port7415')]   # a writer maps it
    try:
        stale = shm.find_stale(tmp_path, min_age_s=60.0)
        names = sorted(p.name for p in stale.files)
        assert names == sorted([
            dead, f'{dead}_el',
            'fastrtps_port7411', 'sem.fastrtps_port7411_mutex',
            'fastrtps_port7417', 'fastrtps_port7417_sl', 'sem.fastrtps_port7417_mutex'])
        assert (stale.stale_segments, stale.live_segments) == (1, 2)
        assert (stale.stale_ports, stale.live_ports) == (2, 2)
        removed = shm.remove_stale(tmp_path, min_age_s=60.0)
        assert removed.files == stale.files
        left = {p.name for p in tmp_path.iterdir()}
        assert not left & set(names)
        assert {locked, f'{locked}_el', young, 'fastrtps_port7413', 'fastrtps_port7415',
                'sem.fastrtps_port7415_mutex', 'something_else'} <= left
    finally:
        for child in children:
            child.kill()
            child.wait()
    # once their processes are gone, what they held is stale too (the young one still is not)
    later = {p.name for p in shm.find_stale(tmp_path, min_age_s=60.0).files}
    assert later == {locked, f'{locked}_el', 'fastrtps_port7413', 'fastrtps_port7413_el',
                     'sem.fastrtps_port7413_mutex', 'fastrtps_port7415',
                     'sem.fastrtps_port7415_mutex'}


def test_the_cleaner_command_counts_in_dry_run(capsys) -> None:
    assert shm.main(['--dry-run']) == 0
    assert 'stale (dry run)' in capsys.readouterr().out


def _dead_pid() -> int:
    """A pid no process has (the highest ones are the least likely to be in use)."""
    for pid in range(int(Path('/proc/sys/kernel/pid_max').read_text()) - 1, 300, -1):
        if not Path(f'/proc/{pid}').exists():
            return pid
    raise RuntimeError('no free pid')


def test_leftover_namespaces_of_dead_runs_go_with_their_processes() -> None:
    reason = netns.namespaces_possible()
    if reason:
        if os.environ.get('CI') == 'true':
            pytest.fail(f'the namespace cleaner must be tested in CI: {reason}')
        pytest.skip(reason)
    dead = f'{netns.NAMESPACE_PREFIX}b{_dead_pid()}'
    alive = f'{netns.NAMESPACE_PREFIX}w{os.getpid()}'     # this very test process: alive
    inside: subprocess.Popen | None = None
    try:
        for name in (dead, alive):
            subprocess.run(['ip', 'netns', 'add', name], check=True, capture_output=True)
        inside = subprocess.Popen(['ip', 'netns', 'exec', dead, 'sleep', '600'],
                                  start_new_session=True)
        deadline = time.monotonic() + 10.0
        while not subprocess.run(['ip', 'netns', 'pids', dead], capture_output=True,
                                 text=True).stdout.strip():
            assert time.monotonic() < deadline, 'the process never entered the namespace'
            time.sleep(0.05)
        removed = netns.remove_leftovers()
        assert any(dead in line and '1 processes inside' in line for line in removed), removed
        assert inside.wait(timeout=10) != 0                  # ended, not left running
        names = subprocess.run(['ip', 'netns', 'list'], capture_output=True, text=True).stdout
        assert dead not in names and alive in names
    finally:
        if inside is not None and inside.poll() is None:
            inside.kill()
            inside.wait()
        for name in (dead, alive):
            subprocess.run(['ip', 'netns', 'del', name], capture_output=True)
