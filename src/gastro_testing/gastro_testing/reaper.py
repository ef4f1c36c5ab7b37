"""The test run's reaper: ends what a test run started once that run is gone.

A test run killed outright (SIGKILL, the OOM killer, a CI runner giving up) runs no ``finally``
and no teardown, and every node it started in a process group of its own (``ros2 run``, the
browser's chromedriver and chromium) would run on as an orphan. The reaper is a small process in
a session of its own, started by the run (:func:`gastro_testing.processes.start_reaper`, from
the pytest plugin). It finds the run's processes two ways, so that neither a new session nor a
lost parent hides one:

- the run tells it on a pipe which process groups it starts (``+PGID``) and which it has ended
  (``-PGID``);
- the run's top process puts a token in its environment (:data:`RUN_TOKEN`) before it starts
  anything, so every process it starts, and theirs (xdist workers, ``ros2 run`` and its node,
  chromium's helpers), carries it; the reaper looks for it in ``/proc/PID/environ``.

When the pipe closes, however the run ended, the reaper sends SIGTERM to every listed group and
every process with the token, waits up to ``grace_s`` for them to go, then SIGKILLs what is
left. A process that dropped its inherited environment and left its group escapes both; none
of the executables under test does that.

Run as ``python -m gastro_testing.reaper GRACE_S [TOKEN]`` with the pipe on standard input.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import time
from collections.abc import Iterable

__all__ = ['RUN_TOKEN', 'end_groups', 'end_processes', 'group_alive', 'main',
           'processes_with_token']

#: environment variable naming the test run a process belongs to
RUN_TOKEN = 'GASTRO_TEST_RUN'


def _stat_fields(pid: str) -> list[str] | None:
    """``/proc/PID/stat`` after the command name: state, ppid, pgrp, ... (None once gone)."""
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii', errors='replace') as stat:
            return stat.read().rsplit(')', 1)[1].split()
    except (OSError, IndexError):
        return None


def group_alive(pgid: int) -> bool:
    """Whether any process (a zombie aside) is still in process group ``pgid``."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # killpg(0) also answers for a group whose processes are all zombies waiting to be reaped
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            fields = _stat_fields(entry)
            if fields is not None and int(fields[2]) == pgid and fields[0] != 'Z':
                return True
    return False


def processes_with_token(token: str) -> list[int]:
    """Live processes (not zombies, not this one) whose environment has ``RUN_TOKEN=token``."""
    if not token:
        return []
    needle = f'{RUN_TOKEN}={token}'.encode()
    found = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            with open(f'/proc/{entry}/environ', 'rb') as environ:
                variables = environ.read().split(b'\0')
        except OSError:  # gone, or another user's
            continue
        if needle in variables:
            fields = _stat_fields(entry)
            if fields is not None and fields[0] != 'Z':
                found.append(int(entry))
    return found


def end_processes(pids: Iterable[int], *, grace_s: float = 5.0, token: str = '') -> list[int]:
    """SIGTERM to each process and to every one with ``token``, ``grace_s`` to go, then SIGKILL.

    Returns the processes that had to be killed.
    """
    pending = set(pids) | set(processes_with_token(token))
    for pid in sorted(pending):
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + grace_s
    while pending and time.monotonic() < deadline:
        time.sleep(0.05)
        pending = {pid for pid in pending if _alive(pid)} | set(processes_with_token(token))
    killed = []
    for pid in sorted(pending | set(processes_with_token(token))):
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)
    return killed


def _alive(pid: int) -> bool:
    fields = _stat_fields(str(pid))
    return fields is not None and fields[0] != 'Z'


def end_groups(pgids: Iterable[int], *, grace_s: float = 5.0,
               first_signal: int = signal.SIGTERM) -> list[int]:
    """``first_signal`` to each group, up to ``grace_s`` to go, then SIGKILL; returns the killed.

    SIGTERM first: a node stopped that way vents its outputs and closes its bag, as on a rig.
    """
    pending = []
    for pgid in pgids:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pgid, first_signal)
            pending.append(pgid)
    deadline = time.monotonic() + grace_s
    while pending and time.monotonic() < deadline:
        pending = [pgid for pgid in pending if group_alive(pgid)]
        if pending:
            time.sleep(0.05)
    killed = []
    for pgid in pending:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pgid, signal.SIGKILL)
            killed.append(pgid)
    return killed


def main(argv: list[str]) -> int:
    grace_s = float(argv[0]) if argv else 5.0
    token = argv[1] if len(argv) > 1 else ''
    # the run's own Ctrl-C or SIGTERM must not end the reaper before the run is gone
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_IGN)
    groups: set[int] = set()
    for line in sys.stdin:
        line = line.strip()
        if len(line) > 1 and line[1:].isdigit():
            (groups.add if line[0] == '+' else groups.discard)(int(line[1:]))
    end_groups(sorted(groups), grace_s=grace_s)
    end_processes([], grace_s=grace_s, token=token)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
