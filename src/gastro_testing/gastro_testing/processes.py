"""Test support shared by every package's tests: isolated DDS, node processes, waiting.

Tests that start nodes must not hear each other or another run: :func:`isolated_ros_env` gives
each a ROS_DOMAIN_ID of its own (in turn from a random start, in the run's range:
``GASTRO_TEST_DOMAINS``, 1..101 by default) and localhost-only discovery. :class:`NodeProcess`
starts an installed executable the way a user does (``ros2 run``) in its own process group and
always reaps it.

No test run leaves a process behind, however it is stopped: every group started here is listed
(:func:`track_group`; a test that starts a group some other way, the browser's chromedriver,
lists it too) and ended when the run ends (:func:`end_live_groups`, from the pytest plugin
``gastro_testing.pytest_plugin``, which also turns SIGTERM and SIGHUP into the KeyboardInterrupt
that runs every teardown), and a reaper process (:mod:`gastro_testing.reaper`) ends whatever is
still listed if the run itself is killed outright.
"""

from __future__ import annotations

import contextlib
import os
import random
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path

__all__ = [
    'TEST_DOMAINS',
    'NodeProcess',
    'default_signals',
    'end_live_groups',
    'isolated_ros_env',
    'live_groups',
    'run_to_completion',
    'sigterm_interrupts',
    'start_reaper',
    'stop_reaper',
    'teardown_uninterrupted',
    'test_domains',
    'track_group',
    'untrack_group',
    'wait_for',
    'worker_domain',
]

_HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def default_signals() -> None:
    """Child ``preexec_fn``: SIGINT/SIGTERM as in a terminal, whatever the test runner inherited.

    A process started in the background of a non-interactive shell inherits SIGINT *ignored*, and
    a shell that starts with a signal ignored cannot trap it; a node or launcher under test must
    see Ctrl-C as a user's terminal delivers it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextlib.contextmanager
def teardown_uninterrupted() -> Iterator[None]:
    """SIGINT and SIGTERM held back while a teardown runs, and delivered when it is done.

    A second Ctrl-C, or the SIGTERM of a runner giving up, must not cut a teardown short
    halfway and leave a network namespace or a process behind. (Python handlers, not a signal
    mask: DDS threads would take a masked signal and Python would still raise it here.)
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    previous = {sig: signal.signal(sig, lambda signum, _frame: pending.append(signum))
                for sig in _HELD_SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for sig in pending:
            signal.raise_signal(sig)


@contextlib.contextmanager
def sigterm_interrupts() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt (as Ctrl-C does) while the block runs.

    Python's default SIGTERM ends the process at once, skipping every ``finally``; a test that
    made namespaces or background processes must get to its teardown when a runner stops it.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(_signum: int, _frame: object) -> None:
        raise KeyboardInterrupt('SIGTERM')
    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


_live_lock = threading.Lock()
_live: set[int] = set()
_reaper: subprocess.Popen[str] | None = None


def _tell_reaper(line: str) -> None:
    if _reaper is not None and _reaper.stdin is not None:
        with contextlib.suppress(BrokenPipeError, ValueError, OSError):
            _reaper.stdin.write(line + '\n')
            _reaper.stdin.flush()


def track_group(pgid: int) -> None:
    """List process group ``pgid`` (a child started with ``start_new_session``) as this run's."""
    with _live_lock:
        _live.add(pgid)
        _tell_reaper(f'+{pgid}')


def untrack_group(pgid: int) -> None:
    """The group is ended (its leader reaped): no longer this run's to end."""
    with _live_lock:
        _live.discard(pgid)
        _tell_reaper(f'-{pgid}')


def live_groups() -> list[int]:
    """The process groups this run started and has not ended yet."""
    with _live_lock:
        return sorted(_live)


def end_live_groups(*, grace_s: float = 5.0) -> list[int]:
    """End every group still listed (SIGTERM, then SIGKILL after ``grace_s``); returns them."""
    from gastro_testing.reaper import end_groups
    groups = live_groups()
    end_groups(groups, grace_s=grace_s)
    for pgid in groups:
        untrack_group(pgid)
    return groups


def start_reaper(*, grace_s: float = 5.0, token: str = '') -> None:
    """Start the reaper that ends the listed groups if this process dies without doing so.

    With ``token`` it also ends every process whose environment carries it
    (:data:`gastro_testing.reaper.RUN_TOKEN`): what the run started, however deep. In a session
    of its own (a Ctrl-C to the run's terminal does not reach it) and without the token itself;
    it reads the list from a pipe and acts when the pipe closes, which the kernel does however
    we die.
    """
    global _reaper
    if _reaper is not None and _reaper.poll() is None:
        return
    import sys

    from gastro_testing.reaper import RUN_TOKEN
    env = {key: value for key, value in os.environ.items() if key != RUN_TOKEN}
    command = [sys.executable, '-m', 'gastro_testing.reaper', str(grace_s)]
    _reaper = subprocess.Popen(
        command + ([token] if token else []), stdin=subprocess.PIPE, env=env,
        stdout=subprocess.DEVNULL, text=True, start_new_session=True, close_fds=True)
    for pgid in live_groups():
        _tell_reaper(f'+{pgid}')


def stop_reaper(*, timeout_s: float = 30.0) -> None:
    """Close the reaper's pipe (it ends what is still listed, nothing once we ended it) and wait."""
    global _reaper
    reaper, _reaper = _reaper, None
    if reaper is None:
        return
    if reaper.stdin is not None:
        with contextlib.suppress(OSError):
            reaper.stdin.close()
    try:
        reaper.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        reaper.kill()
        reaper.wait()


#: the domains tests draw from unless ``GASTRO_TEST_DOMAINS`` says otherwise
TEST_DOMAINS = (1, 101)
_next_domain: dict[tuple[int, int], int] = {}


def test_domains(environ: Mapping[str, str] | None = None) -> tuple[int, int]:
    """The domain range of this test process: the run's, or an xdist worker's slice of it.

    The run's range is ``GASTRO_TEST_DOMAINS`` (``LO-HI`` or one id), else 1..101. Several
    sessions running the suite on one machine each give their own range, so a graph test of one
    never hears a node of another (two random draws from 1..101 meet often enough: a suite has
    ~100 graph tests). Under pytest-xdist (``PYTEST_XDIST_WORKER=gwN`` of
    ``PYTEST_XDIST_WORKER_COUNT``) each worker takes a disjoint slice, so two graph tests running
    at once never share a domain.
    """
    env = os.environ if environ is None else environ
    text = env.get('GASTRO_TEST_DOMAINS', '').strip()
    if not text:
        domains = TEST_DOMAINS
    else:
        low, _, high = text.partition('-')
        try:
            domains = (int(low), int(high or low))
        except ValueError:
            raise ValueError(f'GASTRO_TEST_DOMAINS={text!r}: expected LO-HI or one domain id, '
                             'e.g. 22-29') from None
        if not 0 <= domains[0] <= domains[1] <= 232:
            raise ValueError(f'GASTRO_TEST_DOMAINS={text!r}: domain ids are 0..232, LO <= HI')
    slice_ = _worker_slice(domains, env)
    return domains if slice_ is None else (slice_[0], slice_[1] - 1)


def _worker_slice(domains: tuple[int, int], env: Mapping[str, str]) -> tuple[int, int] | None:
    worker = env.get('PYTEST_XDIST_WORKER', '')
    if not worker.startswith('gw'):
        return None
    index, count = int(worker[2:]), int(env.get('PYTEST_XDIST_WORKER_COUNT', '1'))
    size = (domains[1] - domains[0] + 1) // count
    if size < 2:
        raise ValueError(f'test domains {domains[0]}-{domains[1]}: {count} xdist workers need '
                         f'at least {2 * count} domains, two each')
    low = domains[0] + index * size
    return (low, low + size - 1)


def worker_domain(environ: Mapping[str, str] | None = None) -> int | None:
    """An xdist worker's own ROS_DOMAIN_ID (for the nodes its tests create in-process), or None.

    The last id of the worker's slice; :func:`test_domains` leaves it out, so no graph test of
    any worker draws it.
    """
    env = os.environ if environ is None else environ
    run = dict(env)
    run.pop('PYTEST_XDIST_WORKER', None)
    slice_ = _worker_slice(test_domains(run), env)
    return None if slice_ is None else slice_[1]


def isolated_ros_env(base: Mapping[str, str] | None = None, *,
                     domains: tuple[int, int] | None = None) -> dict[str, str]:
    """A copy of the environment with a fresh domain and localhost discovery.

    Tests draw from :func:`test_domains` (1..101 by default); the demo and the benchmarks from
    102..215, so a run of either never shares a domain with a test run on the same machine.
    Within one process the domains are taken in turn from a random start, so the next test never
    gets the domain of the one before (a node still exiting, a graph cache entry).
    """
    env = dict(os.environ if base is None else base)
    low, high = domains if domains is not None else test_domains(env)
    previous = _next_domain.get((low, high))
    if previous is None:
        domain = random.SystemRandom().randint(low, high)
    else:
        domain = low + (previous + 1 - low) % (high - low + 1)
    _next_domain[(low, high)] = domain
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    env['PYTHONUNBUFFERED'] = '1'
    return env


def wait_for(predicate: Callable[[], bool], *, timeout_s: float,
             spin: Callable[[float], None] | None = None, poll_s: float = 0.01) -> bool:
    """Poll ``predicate`` until it holds or ``timeout_s`` of wall time passes.

    ``spin(timeout)`` (e.g. an executor's ``spin_once``) is called between polls so callbacks run.
    """
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        if spin is not None:
            spin(poll_s)
        else:
            time.sleep(poll_s)
    return predicate()


def _exited_unreaped(pid: int, timeout_s: float) -> bool:
    """Wait up to ``timeout_s`` for child ``pid`` to exit, leaving it unreaped (a zombie)."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            if os.waitid(os.P_PID, pid, os.WEXITED | os.WNOWAIT | os.WNOHANG) is not None:
                return True
        except ChildProcessError:  # reaped already (by poll())
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.01)


class NodeProcess:
    """``ros2 run PKG EXE [args]`` as a child process in its own process group."""

    def __init__(self, package: str, executable: str, *args: str,
                 env: Mapping[str, str] | None = None, log_path: Path | None = None) -> None:
        self.command = ['ros2', 'run', package, executable, *args]
        self._env = dict(env if env is not None else os.environ)
        self._log_path = log_path
        self._log_file = None
        self.process: subprocess.Popen[bytes] | None = None

    def start(self) -> NodeProcess:
        if self._log_path is not None:
            self._log_file = open(self._log_path, 'wb')
            out = self._log_file
        else:
            out = subprocess.DEVNULL
        self.process = subprocess.Popen(
            self.command, env=self._env, stdout=out, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True, preexec_fn=default_signals)
        track_group(self.process.pid)
        return self

    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def stop(self, sig: int = signal.SIGINT, *, timeout_s: float = 10.0) -> int | None:
        """Send ``sig`` to the group, wait, then SIGKILL whatever is left; returns the exit code."""
        if self.process is None:
            return None
        pid = self.process.pid
        if self.process.returncode is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(pid, sig)
            if not _exited_unreaped(pid, timeout_s):
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(pid, signal.SIGKILL)
                _exited_unreaped(pid, timeout_s)
            # the leader is a zombie, so its group id cannot be reused yet: whatever it left in
            # its group (it should leave nothing) goes before it is reaped
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pid, signal.SIGKILL)
            self.process.wait(timeout=timeout_s)
        untrack_group(pid)
        if self._log_file is not None:
            self._log_file.close()
            self._log_file = None
        return self.process.returncode

    def output(self) -> str:
        """What the process printed (when started with a log path)."""
        if self._log_path is None or not self._log_path.exists():
            return ''
        return self._log_path.read_text(errors='replace')

    def __enter__(self) -> NodeProcess:
        return self.start()

    def __exit__(self, *exc_info: object) -> None:
        self.stop()


def run_to_completion(command: Sequence[str], *, env: Mapping[str, str] | None = None,
                      timeout_s: float = 60.0) -> subprocess.CompletedProcess[str]:
    """Run a command and capture its text output (for CLI tests).

    In its own process group, ended whole (SIGINT, then SIGKILL) if it outlives ``timeout_s``:
    ``ros2 run`` starts the node as its child, and killing ``ros2`` alone would leave the node
    running on the test's domain, where a later test drawing that domain would meet it.
    """
    process = subprocess.Popen(list(command), env=dict(env) if env is not None else None,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               stdin=subprocess.DEVNULL, text=True, start_new_session=True,
                               preexec_fn=default_signals)
    track_group(process.pid)
    try:
        stdout, stderr = process.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        with teardown_uninterrupted():
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGINT)
            try:
                process.communicate(timeout=5.0)
            except subprocess.TimeoutExpired:
                pass
            # whatever of the group is still there (the node under ros2 run) goes too
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
        raise
    finally:
        if process.poll() is None:  # interrupted (Ctrl-C, SIGTERM): the group goes with the test
            with teardown_uninterrupted():
                from gastro_testing.reaper import end_groups
                end_groups([process.pid], grace_s=5.0, first_signal=signal.SIGINT)
                process.wait()
        untrack_group(process.pid)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)
