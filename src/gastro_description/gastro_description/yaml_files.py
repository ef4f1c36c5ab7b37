"""Reading and validating gastro's YAML files (rig, simulator, parameter files): one reader.

Pure module. Every problem becomes one error naming the file, the dotted key and what is wrong
(the caller's own error type, built by ``error(source, key, problem)``); a key nobody read is
an error naming the nearest valid key, so a typo never passes silently; a YAML syntax error
names the line and column.
"""

from __future__ import annotations

import difflib
import math
import os
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

__all__ = ['ErrorFactory', 'MappingReader', 'nearest_name', 'read_yaml_file', 'unknown_key_problem']

#: builds the caller's error from (file, dotted key, problem)
ErrorFactory = Callable[[str, str, str], Exception]


def nearest_name(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate closest to ``name`` (a likely typo), or None when none is close."""
    matches = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


def unknown_key_problem(name: str, candidates: Iterable[str]) -> str:
    """``unknown key (did you mean 'controller'?)`` for an unknown ``name``."""
    suggestion = nearest_name(name, candidates)
    return (f"unknown key (did you mean '{suggestion}'?)" if suggestion
            else 'unknown key (typo?)')


def read_yaml_file(path: str | os.PathLike[str], *, error: ErrorFactory) -> Any:
    """Parse a YAML file; an unreadable file or a syntax error becomes one ``error``."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding='utf-8')
    except OSError as exc:
        raise error(source, '', f'cannot read file ({exc.strerror})') from None
    try:
        return yaml.load(text, Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark is not None else ''
        problem = getattr(exc, 'problem', None)
        raise error(source, '', f'not valid YAML{where}' + (f': {problem}' if problem else '')
                    ) from None


class MappingReader:
    """Typed access to one mapping, remembering the dotted key path for error messages."""

    def __init__(self, mapping: Any, source: str, prefix: str, *, error: ErrorFactory) -> None:
        self._new_error = error
        if not isinstance(mapping, Mapping):
            raise error(source, prefix.rstrip('.'), 'must be a mapping')
        self._mapping = mapping
        self._source = source
        self._prefix = prefix
        self._used: set[str] = set()

    def key(self, name: str) -> str:
        return f'{self._prefix}{name}'

    def error(self, name: str, problem: str) -> Exception:
        return self._new_error(self._source, self.key(name), problem)

    def has(self, name: str) -> bool:
        return name in self._mapping

    def _get(self, name: str) -> Any:
        if name not in self._mapping:
            raise self.error(name, 'missing')
        self._used.add(name)
        return self._mapping[name]

    def section(self, name: str) -> MappingReader:
        value = self._get(name)
        reader = type(self).__new__(type(self))
        MappingReader.__init__(reader, value, self._source, f'{self.key(name)}.',
                               error=self._new_error)
        return reader

    def float(self, name: str, *, positive: bool = False, low: float | None = None,
              high: float | None = None, low_inclusive: bool = True) -> float:
        value = self._get(name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            hint = ''
            if isinstance(value, str) and re.fullmatch(r'[-+]?[0-9.]+e[0-9]+', value):
                hint = ' (YAML reads 1e5 as text: write 1.0e+5)'
            raise self.error(name, f'must be a number, got {type(value).__name__} {value!r}{hint}')
        number = float(value)
        if not math.isfinite(number):
            raise self.error(name, f'must be finite, got {value!r}')
        if positive and number <= 0.0:
            raise self.error(name, f'must be > 0, got {value!r}')
        if low is not None and (number < low or (number == low and not low_inclusive)):
            raise self.error(name, f'must be {">=" if low_inclusive else ">"} {low}, '
                                   f'got {value!r}')
        if high is not None and number > high:
            raise self.error(name, f'must be <= {high}, got {value!r}')
        return number

    def int(self, name: str, *, low: int | None = None, high: int | None = None) -> int:
        value = self._get(name)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(name, f'must be an integer, got {type(value).__name__} {value!r}')
        if (low is not None and value < low) or (high is not None and value > high):
            raise self.error(name, f'must be in {low}..{high}, got {value}')
        return value

    def str(self, name: str, *, choices: Sequence[str] | None = None) -> str:
        value = self._get(name)
        if not isinstance(value, str) or not value:
            raise self.error(name, f'must be a non-empty string, got {value!r}')
        if choices is not None and value not in choices:
            raise self.error(name, f'must be one of {", ".join(choices)}, got {value!r}')
        return value

    def bool(self, name: str) -> bool:
        value = self._get(name)
        if not isinstance(value, bool):
            raise self.error(name, f'must be true or false, got {value!r}')
        return value

    def list(self, name: str, kind: type, *, nonempty: bool = True) -> tuple[Any, ...]:
        value = self._get(name)
        if not isinstance(value, list):
            raise self.error(name, f'must be a list, got {type(value).__name__} {value!r}')
        if nonempty and not value:
            raise self.error(name, 'must not be empty')
        items = []
        for position, item in enumerate(value):
            ok = not isinstance(item, bool) and isinstance(item, kind)
            if kind is float:
                ok = not isinstance(item, bool) and isinstance(item, (int, float))
                ok = ok and math.isfinite(item)
            if not ok:
                raise self.error(
                    f'{name}[{position}]', f'must be {kind.__name__}, got {item!r}')
            items.append(float(item) if kind is float else item)
        return tuple(items)

    def names(self, name: str) -> tuple[str, ...]:
        names = self.list(name, str)
        duplicates = sorted({item for item in names if names.count(item) > 1})
        if duplicates:
            raise self.error(name, f'duplicate names: {", ".join(duplicates)}')
        return names

    def done(self, *, known: Iterable[str] = ()) -> None:
        """Refuse keys nobody read: a typo must not pass silently (names the nearest key)."""
        unknown = [str(key) for key in self._mapping if key not in self._used]
        if unknown:
            raise self.error(unknown[0], unknown_key_problem(
                unknown[0], {*map(str, self._used), *known}))
