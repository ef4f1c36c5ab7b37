"""A member runner that steps a chunk of sweep members together (pure, no rclpy).

:func:`run_members_ensemble` is a drop-in for :func:`gastro_sim.sweep_member.run_members`
(``Sequence[RunSpec] -> list[SweepRow]``): it groups the members that can share an ensemble
(same rig, duration, step, substeps, dead time, sensor period and filter: what
:class:`gastro_sim.ensemble.SimulatorEnsemble` requires them to share) and runs each group with
:func:`gastro_sim.ensemble_batch.run_ensemble`, so one worker steps many rigs in one set of
arrays. Members with the same controller and gains share one (wide) controller core, members
with the same reference share one reference. Each member's numbers are those of the same run
done alone (``test_sweep.py`` compares the rows with :func:`run_member`'s).

A member whose settings are refused fails its own row before the ensemble starts; if an ensemble
raises anyway, its members are run alone so that the failure lands in the right row.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from gastro_sim.sweep_member import (
    MemberSetup,
    SweepRow,
    failed_row,
    member_setup,
    run_member,
    score,
)
from gastro_sim.sweep_spec import RunSpec

__all__ = ['ensemble_key', 'run_members_ensemble']


def ensemble_key(member: RunSpec, setup: MemberSetup) -> tuple[Any, ...]:
    """Members with equal keys can step in one ensemble."""
    config = setup.config
    return (id(member.rig), member.duration_s, config.step_s, config.substeps,
            config.pneumatics.regulator_dead_time_s, config.sensor.sample_period_s,
            config.sensor.filter_cutoff_hz, config.sensor.filter_order)


def run_members_ensemble(members: Sequence[RunSpec], *,
                         max_members: int | None = None) -> list[SweepRow]:
    """Run ``members`` in as few ensembles as they allow (at most ``max_members`` each)."""
    from gastro_sim.ensemble_batch import run_ensemble

    rows: dict[int, SweepRow] = {}
    groups: dict[tuple[Any, ...], list[tuple[RunSpec, MemberSetup]]] = {}
    for member in members:
        try:
            setup = member_setup(member)
        except Exception as exc:  # noqa: BLE001 - reported in the member's row
            rows[member.index] = failed_row(member, exc)
            continue
        groups.setdefault(ensemble_key(member, setup), []).append((member, setup))
    for group in groups.values():
        size = max_members or len(group)
        for start in range(0, len(group), size):
            part = group[start:start + size]
            rig = part[0][0].rig
            # One factory / reference object per distinct setting: run_ensemble groups members
            # by identity, so equal settings share a core or a reference call.
            factories: dict[Any, Any] = {}
            references: dict[Any, Any] = {}
            for _, setup in part:
                factories.setdefault((setup.controller_name, setup.controller_config),
                                     setup.controller)
                if setup.reference_key not in references:
                    references[setup.reference_key] = setup.reference(rig)
            try:
                results = run_ensemble(
                    rig, [setup.config for _, setup in part],
                    [factories[(s.controller_name, s.controller_config)] for _, s in part],
                    [references[s.reference_key] for _, s in part],
                    duration_s=part[0][0].duration_s)
            except Exception:  # noqa: BLE001 - find out which member it was, alone
                for member, _ in part:
                    rows[member.index] = run_member(member)
                continue
            for (member, setup), result in zip(part, results):
                try:
                    rows[member.index] = score(member, setup, result)
                except Exception as exc:  # noqa: BLE001
                    rows[member.index] = failed_row(member, exc, setup.config)
    return [rows[member.index] for member in members]
