"""pytest plugin (entry point ``pytest11``): a stopped test run leaves no process behind.

- SIGTERM and SIGHUP raise KeyboardInterrupt in the main thread, as Ctrl-C does: Python's
  default for them ends the process at once, skipping every ``finally`` and fixture teardown,
  and the nodes a graph test started (each in a process group of its own) would run on.
- When the run ends (normally or interrupted) every process group still listed by
  :mod:`gastro_testing.processes` is ended: SIGTERM, then SIGKILL after 5 s.
- The longest test files are collected first (:mod:`gastro_testing.schedule`), so that under
  pytest-xdist no long file starts last.
- Under pytest-xdist each worker has domains of its own (:func:`processes.test_domains`,
  :func:`processes.worker_domain`).
- A reaper process (:mod:`gastro_testing.reaper`) does the same if the run is killed outright,
  and, for the run's top process (not an xdist worker), also ends every process that carries
  the run's token (:data:`gastro_testing.reaper.RUN_TOKEN`) in its environment.

Only in a process's main thread (a pytest started inside a test loads it again for its own run,
with a token of its own).
"""

from __future__ import annotations

import os
import signal
import threading
import uuid

from gastro_testing import processes, schedule
from gastro_testing.reaper import RUN_TOKEN

__all__ = ['pytest_collection_modifyitems', 'pytest_configure', 'pytest_unconfigure']

_INTERRUPTING = (signal.SIGTERM, signal.SIGHUP)
_previous: dict[int, object] = {}


def _interrupt(signum: int, _frame: object) -> None:
    raise KeyboardInterrupt(signal.Signals(signum).name)


def pytest_configure(config) -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    for sig in _INTERRUPTING:
        _previous[sig] = signal.signal(sig, _interrupt)
    if os.environ.get('PYTEST_XDIST_WORKER'):
        # a worker: its groups go with it; the run's token is the controller's to sweep. The
        # nodes its tests create in-process take a domain no other worker uses.
        os.environ['ROS_DOMAIN_ID'] = str(processes.worker_domain())
        processes.start_reaper()
    else:
        token = f'{os.getpid()}-{uuid.uuid4().hex[:12]}'
        os.environ[RUN_TOKEN] = token
        processes.start_reaper(token=token)


def pytest_collection_modifyitems(session, config, items) -> None:
    """The longest files first (schedule.LONGEST_FIRST), each file's tests together, in order."""
    root = config.rootpath
    paths = []
    for item in items:
        try:
            paths.append(item.path.relative_to(root).as_posix())
        except ValueError:  # a test outside the repository keeps its place among the rest
            paths.append(str(item.path))
    items[:] = [items[index] for index in schedule.longest_first(paths)]


def pytest_unconfigure(config) -> None:
    for sig, handler in _previous.items():
        signal.signal(sig, handler)
    _previous.clear()
    with processes.teardown_uninterrupted():
        left = processes.end_live_groups()
        processes.stop_reaper()
    if left:
        print(f'\ngastro_testing: ended {len(left)} process group(s) a test left running: '
              f'{", ".join(map(str, left))}')
