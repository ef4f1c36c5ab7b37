"""``ros2 run gastro_bags analyze BAG [BAG ...]`` (also ``gastro-analyze``): judge recorded runs.

Prints the paper's Table 4 layout (and, for several bags, one comparison with the paper's rows
beside), the wave / health table, the food-volume table when runs carry a food volume, and the
definitions. ``--csv/--json/--markdown`` write the same to files, ``--plots DIR`` the figures.
A missing, truncated or foreign bag, or one without the gastro topics, is one error line and
exit status 2 (no traceback).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from gastro_bags.analysis import OUTSIDE_CONTACT_MAX_N, AnalysisError, RunAnalysis, analyze_run
from gastro_bags.bagdata import BagReadError, load_bag
from gastro_bags.report import (
    contact_comparison_table,
    contact_table,
    definitions,
    food_table,
    health_table,
    table4,
    to_json,
)
from gastro_description.rig import RigDescriptionError, load_rig

__all__ = ['build_parser', 'main']


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='gastro-analyze', description='Analyse recorded gastro runs (rosbag2 bags).')
    parser.add_argument('bags', nargs='+', metavar='BAG', help='bag directory or .mcap/.db3')
    parser.add_argument('--transient', type=float, default=0.0, metavar='S',
                        help='seconds skipped at the start of each run (default 0)')
    parser.add_argument('--rig', default=None, metavar='FILE',
                        help='rig description (default: the installed rig.yaml)')
    parser.add_argument('--namespace', default=None,
                        help='graph namespace (default: found from the reference topic)')
    parser.add_argument('--label', action='append', default=None, metavar='NAME',
                        help='row label per bag, in order (default: the recorded controller)')
    parser.add_argument('--format', choices=('text', 'markdown', 'csv', 'json'),
                        default='text', help='what goes to stdout (default text)')
    parser.add_argument('--csv', type=Path, default=None, help='write the tables as CSV')
    parser.add_argument('--json', type=Path, default=None, help='write every figure as JSON')
    parser.add_argument('--markdown', type=Path, default=None, help='write Markdown tables')
    parser.add_argument('--plots', type=Path, default=None, metavar='DIR',
                        help='write tracking.png (Fig. 8), sawtooth.png (Fig. 9), '
                             'effort_vs_food.png (Fig. 10), contact.png (contact force '
                             'traces, where the bags have <ch>/contact_force)')
    parser.add_argument('--contact-threshold', type=float, default=0.5, metavar='N',
                        help='contact force whose time above is counted (default 0.5 N)')
    parser.add_argument('--contact-level', type=float, default=OUTSIDE_CONTACT_MAX_N, metavar='N',
                        help='recorded contact force at or below which a measurement counts as '
                             f'outside contact (default {OUTSIDE_CONTACT_MAX_N:g} N)')
    parser.add_argument('--no-paper', action='store_true',
                        help="leave the paper's rows out of Table 4")
    return parser


def _analyse(arguments: argparse.Namespace) -> list[RunAnalysis]:
    rig = load_rig(arguments.rig)
    labels = arguments.label or []
    if labels and len(labels) != len(arguments.bags):
        raise AnalysisError(f'--label given {len(labels)} times for {len(arguments.bags)} bags')
    analyses = []
    for index, bag in enumerate(arguments.bags):
        data = load_bag(bag, channels=rig.channel_names, namespace=arguments.namespace)
        analyses.append(analyze_run(data, rig, transient_s=arguments.transient,
                                    label=labels[index] if labels else None,
                                    contact_threshold_n=arguments.contact_threshold,
                                    contact_level_n=arguments.contact_level))
    return analyses


def _render(tables: list, lines: list[str], kind: str) -> str:
    if kind == 'markdown':
        return '\n\n'.join(table.markdown() for table in tables) + '\n\n' + '\n'.join(
            f'- {line}' for line in lines) + '\n'
    if kind == 'csv':
        return '\n'.join(f'# {table.title}\n{table.csv()}' for table in tables)
    return '\n\n'.join(table.text() for table in tables) + '\n\n' + '\n'.join(lines) + '\n'


def main(args: Sequence[str] | None = None) -> int:
    arguments = build_parser().parse_args(args)
    try:
        analyses = _analyse(arguments)
        runs = [analysis.figures for analysis in analyses]
        tables = [table4(runs, with_paper=not arguments.no_paper), health_table(runs)]
        food = food_table(runs)
        if food is not None:
            tables.append(food)
        contact = contact_table(runs)
        if contact is not None:
            tables.append(contact)
        compared = contact_comparison_table(runs)
        if compared is not None:
            tables.append(compared)
        lines = definitions(runs)
        outputs = {'text': None, 'markdown': arguments.markdown, 'csv': arguments.csv}
        for kind, target in outputs.items():
            if target is not None:
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_text(_render(tables, lines, kind), encoding='utf-8')
        if arguments.json is not None:
            arguments.json.parent.mkdir(parents=True, exist_ok=True)
            arguments.json.write_text(to_json(runs), encoding='utf-8')
        if arguments.plots is not None:
            _plots(analyses, arguments)
        if arguments.format == 'json':
            sys.stdout.write(to_json(runs) + '\n')
        else:
            sys.stdout.write(_render(tables, lines, arguments.format))
    except (BagReadError, AnalysisError, RigDescriptionError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:
        print(f'error: cannot write {exc.filename}: {exc.strerror}', file=sys.stderr)
        return 2
    return 0


def _plots(analyses: list[RunAnalysis], arguments: argparse.Namespace) -> None:
    from gastro_bags.plots import (
        contact_figure,
        effort_figure,
        sawtooth_figure,
        tracking_figure,
    )
    rig = load_rig(arguments.rig)
    directory: Path = arguments.plots
    plain = [a for a in analyses if a.figures.reference_shape != 'sawtooth'
             and a.figures.food_volume_ml is None]
    sawtooth = [a for a in analyses if a.figures.reference_shape == 'sawtooth']
    food = [a.figures for a in analyses if a.figures.food_volume_ml is not None]
    if plain or not (sawtooth or food):
        tracking_figure(plain or analyses, rig, directory / 'tracking.png')
    if sawtooth:
        sawtooth_figure(sawtooth, directory / 'sawtooth.png')
    if food:
        effort_figure(food, directory / 'effort_vs_food.png')
    contact_figure(analyses, rig, directory / 'contact.png')


if __name__ == '__main__':
    sys.exit(main())
