"""Test support shared by every package's tests: isolated DDS, node processes, waiting.

Tests that start nodes must not hear each other or another run: :func:`isolated_ros_env` picks a
random ROS_DOMAIN_ID and localhost-only discovery. :class:`NodeProcess` starts an installed
executable the way a user does (``ros2 run``) in its own process group and always reaps it.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

__all__ = [
    'NodeProcess',
    'default_signals',
    'isolated_ros_env',
    'run_to_completion',
    'wait_for',
]


def default_signals() -> None:
    """Child ``preexec_fn``: SIGINT/SIGTERM as in a terminal, whatever the test runner inherited.

    A process started in the background of a non-interactive shell inherits SIGINT *ignored*, and
    a shell that starts with a signal ignored cannot trap it; a node or launcher under test must
    see Ctrl-C as a user's terminal delivers it.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def isolated_ros_env(base: Mapping[str, str] | None = None, *,
                     domains: tuple[int, int] = (1, 101)) -> dict[str, str]:
    """A copy of the environment with a fresh random domain and localhost discovery.

    Tests draw from 1..101; the demo and the benchmarks from 102..215, so a run of either never
    shares a domain with a test run on the same machine.
    """
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(random.SystemRandom().randint(*domains))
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
        return self

    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def stop(self, sig: int = signal.SIGINT, *, timeout_s: float = 10.0) -> int | None:
        """Send ``sig`` to the group, wait, then SIGKILL whatever is left; returns the exit code."""
        if self.process is None:
            return None
        if self.process.poll() is None:
            try:
                os.killpg(self.process.pid, sig)
                self.process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(timeout=timeout_s)
            except ProcessLookupError:
                pass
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
    """Run a command and capture its text output (for CLI tests)."""
    return subprocess.run(list(command), env=dict(env) if env is not None else None,
                          capture_output=True, text=True, timeout=timeout_s, check=False)

