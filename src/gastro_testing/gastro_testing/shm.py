"""Fast DDS shared-memory files that no live process uses, found and removed safely.

Every Fast DDS participant on Linux keeps a segment in /dev/shm (``fastrtps_<16 hex>``, held
alive by an exclusive ``flock`` on ``fastrtps_<id>_el``) and listens on ports
(``fastrtps_port<N>`` with its named mutex ``sem.fastrtps_port<N>_mutex``; a listener holds a
lock on ``fastrtps_port<N>_el`` or ``_sl``). A process that is killed (the suite SIGKILLs nodes
on purpose, and kills what does not stop in time) leaves its files behind, and the next
participant to get the same port number meets the dead port: Fast DDS health-checks it, times
out and rebuilds it.

A file is stale here only when all of these hold, so a participant of another session on this
machine, running now, never loses a file:

* its lock file, if it has one, can be locked now (nobody holds it; the check is Fast DDS's own,
  the one ``fastdds shm clean`` makes);
* no process maps the segment, the port or its mutex (``/proc/*/maps``): a writer that still
  sends to a port keeps it mapped even when its listener is gone;
* it is older than ``min_age_s`` (a participant being created holds no lock for a moment).

``python -m gastro_testing.shm`` (run by ``scripts/run_tests.sh`` before pytest) removes them
and prints one line; ``--dry-run`` only counts.
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import os
import re
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ['SHM_DIR', 'StaleFiles', 'find_stale', 'remove_stale']

SHM_DIR = Path('/dev/shm')
_SEGMENT = re.compile(r'^fastrtps_([0-9a-f]{16})$')
_PORT = re.compile(r'^fastrtps_port(\d{1,5})$')


@dataclass(frozen=True)
class StaleFiles:
    """What :func:`find_stale` found: stale files, and how many segments / ports are live."""

    files: tuple[Path, ...]
    stale_segments: int
    stale_ports: int
    live_segments: int
    live_ports: int


def _mapped_names(directory: Path) -> set[str]:
    """Names of files under ``directory`` that some process maps now (deleted ones too)."""
    prefix = f'{directory}/'
    names: set[str] = set()
    for maps in Path('/proc').glob('[0-9]*/maps'):
        try:
            text = maps.read_text()
        except OSError:          # the process ended meanwhile, or is not ours to read
            continue
        for line in text.splitlines():
            at = line.find(prefix)
            if at >= 0:
                names.add(line[at + len(prefix):].split(' ', 1)[0])
    return names


def _lock_held(path: Path) -> bool:
    """Whether a process holds a ``flock`` on ``path`` now (an unreadable file counts as held)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return False
    except OSError:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return True
    else:
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False
    finally:
        os.close(fd)


def _old_enough(paths: list[Path], min_age_s: float, now: float) -> bool:
    for path in paths:
        try:
            if now - path.stat().st_mtime < min_age_s:
                return False
        except FileNotFoundError:
            continue
    return True


def find_stale(directory: Path = SHM_DIR, *, min_age_s: float = 60.0) -> StaleFiles:
    """The Fast DDS files in ``directory`` that no live process uses (see the module)."""
    try:
        names = set(os.listdir(directory))
    except FileNotFoundError:
        return StaleFiles((), 0, 0, 0, 0)
    mapped = _mapped_names(directory)
    now = time.time()
    files: list[Path] = []
    counts = {'stale_segments': 0, 'stale_ports': 0, 'live_segments': 0, 'live_ports': 0}
    for name in sorted(names):
        segment, port = _SEGMENT.match(name), _PORT.match(name)
        if segment is not None:
            group = [name, f'{name}_el']
            locks = [f'{name}_el']
            kind = 'segments'
        elif port is not None:
            group = [name, f'{name}_el', f'{name}_sl', f'sem.{name}_mutex']
            locks = [f'{name}_el', f'{name}_sl']
            kind = 'ports'
        else:
            continue
        present = [directory / n for n in group if n in names]
        live = (any(n in mapped for n in group)
                or any(_lock_held(directory / n) for n in locks if n in names)
                or not _old_enough(present, min_age_s, now))
        if live:
            counts[f'live_{kind}'] += 1
        else:
            counts[f'stale_{kind}'] += 1
            files.extend(present)
    return StaleFiles(tuple(files), **counts)


def remove_stale(directory: Path = SHM_DIR, *, min_age_s: float = 60.0) -> StaleFiles:
    """Remove what :func:`find_stale` finds; returns it."""
    stale = find_stale(directory, min_age_s=min_age_s)
    for path in stale.files:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()
    return stale


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='python -m gastro_testing.shm',
        description='Remove Fast DDS shared-memory files that no live process uses.')
    parser.add_argument('--dry-run', action='store_true', help='count, remove nothing')
    parser.add_argument('--min-age', type=float, default=60.0, metavar='S',
                        help='leave files younger than this alone (default 60 s)')
    options = parser.parse_args(argv)
    find = find_stale if options.dry_run else remove_stale
    stale = find(SHM_DIR, min_age_s=options.min_age)
    verb = 'stale (dry run)' if options.dry_run else 'removed'
    print(f'tests: Fast DDS shared memory: {stale.stale_segments} segments and '
          f'{stale.stale_ports} ports {verb} ({len(stale.files)} files); '
          f'{stale.live_segments} segments and {stale.live_ports} ports in use left alone')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
