"""``ros2 run gastro_sensors calibrate``: fit counts -> displacement per sensor, write rig entries.

Input, either:

* ``--csv points.csv`` with columns ``counts`` and ``displacement_mm`` (or ``displacement_m``)
  and, for several sensors in one file, ``channel``; or
* ``--bag DIR --steps steps.csv``: a rosbag2 recording of ``<ns>/<ch>/raw_counts``
  (std_msgs/UInt16) while the bellows were held still at known displacements, and a CSV
  ``channel,start_s,end_s,displacement_mm`` of those holds (seconds from the bag's start); each
  hold gives one point, the median of its counts.

For every channel it fits each model family (Levenberg-Marquardt for the nonlinear one), prints
the comparison and the chosen fit's residuals, and prints the rig description's calibration
entry as YAML; ``--rig-in rig.yaml --rig-out new.yaml`` also writes a copy of the rig file with
those entries replaced (comments kept, validated by loading it back before it is moved into
place).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import re
import sys
import tempfile
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from gastro_bags.bag_reader import BagFiles, BagReadError, McapScanError
from gastro_description.calibration import Calibration
from gastro_description.rig import RigDescriptionError, load_rig
from gastro_ros.cdr import CdrError, decode_uint16
from gastro_sensors.calibration_fit import (
    FAMILIES,
    CalibrationFitError,
    FitResult,
    choose_fit,
    fit_all,
    fit_family,
)

__all__ = [
    'CalibrationInputError',
    'build_parser',
    'main',
    'read_bag_points',
    'read_csv_points',
    'replace_calibrations',
    'yaml_snippet',
]


class CalibrationInputError(ValueError):
    """An input file that cannot be read as calibration points (names file, line, problem)."""


Points = dict[str, tuple[list[float], list[float]]]

#: raw counts are std_msgs/UInt16 (the PS_Data register)
UINT16 = 'std_msgs/msg/UInt16'


def _number(text: str, where: str, column: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise CalibrationInputError(f'{where}: column {column!r} is not a number: {text!r}') \
            from None
    if not math.isfinite(value):
        raise CalibrationInputError(f'{where}: column {column!r} is not finite: {text!r}')
    return value


def _read_csv_rows(path: Path) -> tuple[list[str], list[tuple[int, dict[str, str]]]]:
    try:
        with path.open(newline='', encoding='utf-8') as handle:
            reader = csv.DictReader(row for row in handle if not row.lstrip().startswith('#'))
            rows = [(index + 2, row) for index, row in enumerate(reader)]
            fields = [name.strip() for name in (reader.fieldnames or [])]
    except OSError as exc:
        raise CalibrationInputError(f'{path}: cannot read ({exc.strerror})') from None
    cleaned = [(line, {(k or '').strip(): (v or '').strip() for k, v in row.items()})
               for line, row in rows]
    return fields, cleaned


def read_csv_points(path: Path, *, channel: str | None = None) -> Points:
    """(counts, displacement_m) per channel from a CSV file."""
    fields, rows = _read_csv_rows(path)
    if 'counts' not in fields:
        raise CalibrationInputError(f'{path}: needs a "counts" column (has {fields})')
    if 'displacement_mm' in fields:
        column, scale = 'displacement_mm', 1e-3
    elif 'displacement_m' in fields:
        column, scale = 'displacement_m', 1.0
    else:
        raise CalibrationInputError(
            f'{path}: needs a "displacement_mm" or "displacement_m" column (has {fields})')
    has_channel = 'channel' in fields
    if not has_channel and channel is None:
        raise CalibrationInputError(f'{path}: no "channel" column: say which with --channel')
    points: Points = defaultdict(lambda: ([], []))
    for line, row in rows:
        where = f'{path}:{line}'
        name = row['channel'] if has_channel else channel
        if not name:
            raise CalibrationInputError(f'{where}: empty channel')
        if channel is not None and name != channel:
            continue
        points[name][0].append(_number(row['counts'], where, 'counts'))
        points[name][1].append(_number(row[column], where, column) * scale)
    if not points:
        raise CalibrationInputError(f'{path}: no points' + (f' for {channel}' if channel else ''))
    return dict(points)


def read_bag_points(bag: Path, steps: Path, *, channel: str | None = None) -> Points:
    """One point per hold in ``steps``: median raw counts recorded inside its time window."""
    fields, rows = _read_csv_rows(steps)
    needed = ('channel', 'start_s', 'end_s', 'displacement_mm')
    missing = [name for name in needed if name not in fields]
    if missing:
        raise CalibrationInputError(f'{steps}: missing columns {missing} (has {fields})')
    holds = []
    for line, row in rows:
        where = f'{steps}:{line}'
        if channel is not None and row['channel'] != channel:
            continue
        start_s = _number(row['start_s'], where, 'start_s')
        end_s = _number(row['end_s'], where, 'end_s')
        if end_s <= start_s:
            raise CalibrationInputError(f'{where}: end_s must be after start_s')
        holds.append((where, row['channel'], start_s, end_s,
                      _number(row['displacement_mm'], where, 'displacement_mm') * 1e-3))
    if not holds:
        raise CalibrationInputError(f'{steps}: no holds' + (f' for {channel}' if channel else ''))
    wanted = {hold[1] for hold in holds}
    samples: dict[str, list[tuple[float, int]]] = defaultdict(list)
    try:
        files = BagFiles(bag)
        topics = {}
        for topic, msgtype in files.topics.items():
            parts = topic.rstrip('/').split('/')
            if (len(parts) >= 2 and parts[-1] == 'raw_counts' and parts[-2] in wanted
                    and msgtype == UINT16):
                topics[topic] = parts[-2]
        start_ns = files.start_time_ns()
        for topic, log_time_ns, raw in files.messages(set(topics)):
            samples[topics[topic]].append(((log_time_ns - start_ns) * 1e-9, decode_uint16(raw)))
    except (BagReadError, CdrError, McapScanError, OSError) as exc:
        raise CalibrationInputError(f'{bag}: cannot read the bag ({exc})') from None
    points: Points = defaultdict(lambda: ([], []))
    for where, name, start_s, end_s, displacement_m in holds:
        window = [counts for t_s, counts in samples.get(name, []) if start_s <= t_s <= end_s]
        if not window:
            raise CalibrationInputError(
                f'{where}: no {name}/raw_counts message between {start_s:g} s and {end_s:g} s')
        points[name][0].append(float(np.median(window)))
        points[name][1].append(displacement_m)
    return dict(points)


def _yaml_float(value: float) -> str:
    """Shortest round-trip text that YAML 1.1 (PyYAML, rcl) reads back as a float."""
    text = repr(float(value))
    mantissa, _, exponent = text.partition('e')
    if '.' not in mantissa:
        mantissa += '.0'
    return mantissa + ('e' + exponent if exponent else '')


def _coefficients_text(calibration: Calibration) -> str:
    return '[' + ', '.join(_yaml_float(c) for c in calibration.coefficients) + ']'


def yaml_snippet(fits: dict[str, FitResult]) -> str:
    """The ``channels.<ch>.calibration`` entries, ready to paste into rig.yaml."""
    lines = []
    for name, fit in fits.items():
        lines += [f'# {name}: {fit.family} from {fit.points} points, RMSE '
                  f'{fit.rmse_m * 1e3:.4f} mm, max {fit.max_abs_residual_m * 1e3:.4f} mm',
                  f'{name}:', '  calibration:', f'    model: "{fit.calibration.model}"',
                  f'    coefficients: {_coefficients_text(fit.calibration)}']
    return '\n'.join(lines) + '\n'


def replace_calibrations(text: str, calibrations: dict[str, Calibration], *,
                         source: str = 'rig file') -> str:
    """``text`` of a rig.yaml with the named channels' calibration entries replaced."""
    lines = text.splitlines(keepends=True)
    channels_line = next((i for i, line in enumerate(lines)
                          if re.match(r'^\s*channels:\s*(#.*)?$', line)), None)
    if channels_line is None:
        raise CalibrationInputError(f'{source}: no "channels:" section')
    for name, calibration in calibrations.items():
        header = re.compile(rf'^(\s*){re.escape(name)}:\s*(#.*)?$')
        start = next((i for i in range(channels_line + 1, len(lines)) if header.match(lines[i])),
                     None)
        if start is None:
            raise CalibrationInputError(f'{source}: no channel {name!r} under channels')
        indent = len(header.match(lines[start]).group(1))
        block_end = next((i for i in range(start + 1, len(lines))
                          if lines[i].strip() and not lines[i].lstrip().startswith('#')
                          and len(lines[i]) - len(lines[i].lstrip()) <= indent), len(lines))
        done = set()
        for i in range(start + 1, block_end):
            match = re.match(r'^(\s*)(model|coefficients):(\s*)(.*?)(\s*#.*)?$', lines[i])
            if not match:
                continue
            value = (f'"{calibration.model}"' if match.group(2) == 'model'
                     else _coefficients_text(calibration))
            newline = '\n' if lines[i].endswith('\n') else ''
            lines[i] = f'{match.group(1)}{match.group(2)}: {value}{match.group(5) or ""}{newline}'
            done.add(match.group(2))
        if done != {'model', 'coefficients'}:
            raise CalibrationInputError(
                f'{source}: channel {name!r} has no calibration model/coefficients lines')
    return ''.join(lines)


def _write_rig_copy(rig_in: Path, rig_out: Path, calibrations: dict[str, Calibration]) -> None:
    try:
        text = rig_in.read_text(encoding='utf-8')
    except OSError as exc:
        raise CalibrationInputError(f'{rig_in}: cannot read ({exc.strerror})') from None
    updated = replace_calibrations(text, calibrations, source=str(rig_in))
    rig_out.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix='.rig-', suffix='.yaml', dir=rig_out.parent)
    try:
        with os.fdopen(handle, 'w', encoding='utf-8') as output:
            output.write(updated)
        rig = load_rig(temporary)
        for name, calibration in calibrations.items():
            if rig.channel(name).calibration != calibration:
                raise CalibrationInputError(
                    f'{rig_out}: channel {name} did not read back as written')
        os.replace(temporary, rig_out)
    except (RigDescriptionError, KeyError) as exc:
        raise CalibrationInputError(f'updated rig file would be invalid: {exc}') from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def _report(name: str, results: Sequence[FitResult], failures: dict[str, str],
            chosen: FitResult, out) -> None:
    print(f'== {name}: {chosen.points} points, counts {min(chosen.counts):g}..'
          f'{max(chosen.counts):g}', file=out)
    print(f'  {"family":<13} {"k":>2} {"RMSE mm":>9} {"max mm":>9} {"BIC":>10}  monotonic',
          file=out)
    for result in results:
        mark = '*' if result is chosen else ' '
        print(f'{mark} {result.family:<13} {result.parameters:>2} {result.rmse_m * 1e3:>9.4f} '
              f'{result.max_abs_residual_m * 1e3:>9.4f} {result.bic:>10.2f}  '
              f'{"yes" if result.monotonic else "NO"}', file=out)
    for family, reason in failures.items():
        print(f'  {family:<13} not fitted: {reason}', file=out)
    print(f'  residuals of {chosen.family} (fitted - measured):', file=out)
    print(f'  {"counts":>10} {"measured mm":>12} {"fitted mm":>10} {"residual mm":>12}', file=out)
    for counts, measured, fitted in zip(chosen.counts, chosen.displacement_m, chosen.fitted_m):
        print(f'  {counts:>10.1f} {measured * 1e3:>12.4f} {fitted * 1e3:>10.4f} '
              f'{(fitted - measured) * 1e3:>12.4f}', file=out)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='calibrate', description='Fit VCNL4040 counts -> bellows displacement per sensor '
        'and write the rig description calibration entry.')
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument('--csv', type=Path, help='points: counts, displacement_mm [, channel]')
    source.add_argument('--bag', type=Path, help='rosbag2 directory with <ch>/raw_counts')
    parser.add_argument('--steps', type=Path,
                        help='with --bag: channel,start_s,end_s,displacement_mm of each hold')
    parser.add_argument('--channel', help='fit only this channel (or name the CSV\'s channel)')
    parser.add_argument('--family', default='auto', choices=('auto',) + FAMILIES,
                        help='model family (auto: lowest BIC among monotonic fits)')
    parser.add_argument('--rig-in', type=Path, help='rig file to copy with the new entries')
    parser.add_argument('--rig-out', type=Path, help='where to write that copy')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.bag is not None and args.steps is None:
        parser.error('--bag needs --steps')
    if (args.rig_in is None) != (args.rig_out is None):
        parser.error('--rig-in and --rig-out go together')
    try:
        if args.csv is not None:
            points = read_csv_points(args.csv, channel=args.channel)
        else:
            points = read_bag_points(args.bag, args.steps, channel=args.channel)
        chosen: dict[str, FitResult] = {}
        for name, (counts, displacement_m) in sorted(points.items()):
            if args.family == 'auto':
                results, failures = fit_all(counts, displacement_m)
                if not results:
                    raise CalibrationFitError(f'{name}: no family could be fitted: {failures}')
                fit = choose_fit(results)
            else:
                fit = fit_family(counts, displacement_m, args.family)
                results, failures = (fit,), {}
            chosen[name] = fit
            _report(name, results, failures, fit, sys.stdout)
        print('\n# rig.yaml entries (under rig.channels):')
        print(yaml_snippet(chosen), end='')
        if args.rig_in is not None:
            _write_rig_copy(args.rig_in, args.rig_out,
                            {name: fit.calibration for name, fit in chosen.items()})
            print(f'wrote {args.rig_out}')
    except (CalibrationInputError, CalibrationFitError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
