"""Network namespaces for graph tests: made, joined by a veth pair, and always removed.

A test that builds two "hosts" on one machine must not leave them behind: a namespace that
outlives its test keeps its processes (a node, a probe) alive and talking, and the next run's
graph tests meet them. :class:`VethLink` removes what it made on :meth:`~VethLink.close`,
every step on its own (a step that fails does not skip the next), with SIGINT and SIGTERM held
back until it is done. A run that was killed outright (SIGKILL, a CI timeout) cannot clean up
after itself, so :func:`remove_leftovers` (run by ``scripts/run_tests.sh`` before pytest, and by
the two-host test before it builds its link) removes the namespaces whose creating process is
gone, with the processes still inside them, and stray ``board_listener`` probes.

Names carry the creating process's pid (``gastro_b<pid>``, ``gastro_w<pid>``,
``gastro_probe<pid>``): a namespace whose pid is alive belongs to a running test (another
session's, perhaps) and is left alone.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

from gastro_testing.processes import teardown_uninterrupted
from gastro_testing.reaper import RUN_TOKEN

__all__ = [
    'NAMESPACE_PREFIX',
    'VethLink',
    'namespaces_possible',
    'remove_leftovers',
]

#: every namespace a gastro test makes is named ``gastro_<role><creator pid>``
NAMESPACE_PREFIX = 'gastro_'
_OURS = re.compile(rf'^{NAMESPACE_PREFIX}(?:b|w|probe)(\d+)$')
#: the probe the two-host test runs inside the board namespace (its script's file name)
PROBE_SCRIPT = 'board_listener.py'
_NETNS_DIR = Path('/run/netns')


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    return subprocess.run(['ip', *args], check=check, capture_output=True, text=True,
                          timeout=10)


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie (ended, waiting for its parent)."""
    try:
        stat = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return False
    return stat.rsplit(')', 1)[1].split()[0] != 'Z'


def namespaces_possible() -> str:
    """'' when network namespaces can be made here, else why not."""
    if os.geteuid() != 0:
        return 'needs root (network namespaces and a veth pair)'
    probe = f'{NAMESPACE_PREFIX}probe{os.getpid()}'
    result = _ip('netns', 'add', probe, check=False)
    if result.returncode != 0:
        return f'cannot create a network namespace: {result.stderr.strip()}'
    _ip('netns', 'del', probe, check=False)
    return ''


def _namespace_pids(namespace: str) -> list[int]:
    result = _ip('netns', 'pids', namespace, check=False)
    return [int(word) for word in result.stdout.split() if word.isdigit()]


def _end_processes(pids: list[int], *, grace_s: float = 5.0) -> None:
    """SIGTERM, then SIGKILL whatever is still there after ``grace_s``."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pid in pids:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, sig)
        deadline = time.monotonic() + grace_s
        while time.monotonic() < deadline and any(_alive(pid) for pid in pids):
            time.sleep(0.05)
        pids = [pid for pid in pids if _alive(pid)]
        if not pids:
            return


def _parent(pid: int) -> int:
    try:
        stat = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return 0
    return int(stat.rsplit(')', 1)[1].split()[1])


def _cmdline(pid: int) -> str:
    try:
        return Path(f'/proc/{pid}/cmdline').read_bytes().replace(b'\0', b' ').decode(
            errors='replace')
    except OSError:
        return ''


def _is_test_process(pid: int) -> bool:
    """A pytest run, or one of its pytest-xdist workers (a ``python -c ...`` that pytest started
    after the plugin put the run's token, :data:`gastro_testing.reaper.RUN_TOKEN`, in its
    environment)."""
    if 'pytest' in _cmdline(pid):
        return True
    try:
        environ = Path(f'/proc/{pid}/environ').read_bytes().split(b'\0')
    except OSError:
        return False
    return any(variable.startswith(RUN_TOKEN.encode() + b'=') for variable in environ)


def _stray_probes() -> list[int]:
    """``board_listener`` probes whose test process is gone (their parent is not a pytest)."""
    strays = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        pid = int(entry.name)
        argv = _cmdline(pid).split()
        # the probe itself (python .../board_listener.py), not a shell or a viewer naming it
        if not (len(argv) >= 2 and 'python' in Path(argv[0]).name
                and argv[1].endswith(f'/{PROBE_SCRIPT}')):
            continue
        parent = _parent(pid)
        if parent <= 1 or not _is_test_process(parent):
            strays.append(pid)
    return strays


def remove_leftovers() -> list[str]:
    """Remove what killed gastro test runs left: their namespaces (and the processes in them),
    and probes whose test is gone. Returns what it removed, one line each."""
    removed: list[str] = []
    names = sorted(p.name for p in _NETNS_DIR.iterdir()) if _NETNS_DIR.is_dir() else []
    for name in names:
        match = _OURS.match(name)
        if match is None or _alive(int(match.group(1))):
            continue
        inside = _namespace_pids(name)
        _end_processes(inside)
        result = _ip('netns', 'del', name, check=False)
        removed.append(f'network namespace {name} ({len(inside)} processes inside)'
                       + ('' if result.returncode == 0 else f': {result.stderr.strip()}'))
    strays = _stray_probes()
    if strays:
        _end_processes(strays)
        removed.extend(f'stray {PROBE_SCRIPT} process {pid}' for pid in strays)
    return removed


class VethLink:
    """Two namespaces (board, workstation) and a veth pair between them, on a private /30.

    :meth:`close` removes both namespaces (the veth pair goes with them) after ending every
    process still inside, whatever happened before it; it may be called more than once.
    """

    def __init__(self) -> None:
        pid = os.getpid()
        self.board, self.workstation = f'{NAMESPACE_PREFIX}b{pid}', f'{NAMESPACE_PREFIX}w{pid}'
        self.board_if, self.workstation_if = f'gvb{pid}', f'gvw{pid}'
        subnet = 10 + pid % 240
        self.board_ip, self.workstation_ip = f'10.201.{subnet}.1', f'10.201.{subnet}.2'
        self._batch: subprocess.Popen[str] | None = None

    def create(self) -> None:
        # a namespace of this name can only be a leftover of this very process (a test that
        # failed before its teardown ran): start from nothing
        self._delete_namespaces()
        _ip('netns', 'add', self.board)
        _ip('netns', 'add', self.workstation)
        _ip('link', 'add', self.board_if, 'type', 'veth', 'peer', 'name', self.workstation_if)
        for ns, interface, address in ((self.board, self.board_if, self.board_ip),
                                       (self.workstation, self.workstation_if,
                                        self.workstation_ip)):
            _ip('link', 'set', interface, 'netns', ns)
            _ip('-n', ns, 'addr', 'add', f'{address}/30', 'dev', interface)
            _ip('-n', ns, 'link', 'set', 'lo', 'up')
            _ip('-n', ns, 'link', 'set', interface, 'up')
            _ip('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', interface)

    def set_board_link(self, up: bool) -> tuple[float, float]:
        """The board's end of the cable up or down: (monotonic time before, after) the change.

        Through one ``ip -batch`` process kept open (spawning ``ip`` takes 10-50 ms on a loaded
        machine, which would blur the moment of the cut): the change is done when ``ip`` has
        answered the ``link show`` that follows it.
        """
        if self._batch is None:
            self._batch = subprocess.Popen(
                ['ip', '-o', '-n', self.board, '-batch', '-'], stdin=subprocess.PIPE,
                stdout=subprocess.PIPE, text=True, bufsize=1)
        before = time.monotonic()
        self._batch.stdin.write(f'link set {self.board_if} {"up" if up else "down"}\n'
                                f'link show dev {self.board_if}\n')
        self._batch.stdin.flush()
        answer = self._batch.stdout.readline()
        after = time.monotonic()
        if self.board_if not in answer:
            raise RuntimeError(f'ip -batch did not confirm the link change: {answer!r}')
        return before, after

    def _delete_namespaces(self) -> None:
        for ns in (self.board, self.workstation):
            if not (_NETNS_DIR / ns).exists():
                continue
            _end_processes(_namespace_pids(ns))
            _ip('netns', 'del', ns, check=False)

    def close(self) -> None:
        with teardown_uninterrupted():
            batch, self._batch = self._batch, None
            if batch is not None:
                with contextlib.suppress(OSError, ValueError):
                    batch.stdin.close()
                try:
                    batch.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    batch.kill()
                    batch.wait(timeout=10)
            self._delete_namespaces()

    def __enter__(self) -> VethLink:
        self.create()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def main() -> int:
    """``python -m gastro_testing.netns``: remove leftovers, say what went (as root, with
    iproute2; elsewhere no test makes namespaces, and there is nothing to do)."""
    if os.geteuid() != 0 or shutil.which('ip') is None:
        return 0
    for line in remove_leftovers():
        print(f'tests: removed a leftover {line}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
