"""The reported double-pole champions, re-checked on the saved networks.

``bench/dpole.py --write-docs`` keeps every solving champion of the comparison in
``bench/results/<task>.champions.eant`` (named ``method_seed``) beside its row in
``bench/results/<task>.json``.  The target: every solving champion without
velocities balances 100,000 actions from s0 and scores at least 200 of the 625 starts.
These tests load the saved genomes and run both tests again: the fast ones on the champions
with the lowest recorded scores of each method (the ones nearest the limit), the slow one on
all of them; a champion weakened or a recorded score that disagrees fails them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import eantlang
from eantlang.tasks.dpole import DoublePoleTask, run_trial

RESULTS = Path(__file__).resolve().parents[2] / "bench" / "results"
TASKS = ("dpole", "dpole-nv")


def champions(task: str) -> list[tuple[dict, eantlang.Genome]]:
    """(row, saved genome) of every solving champion saved for ``task``."""
    rows = json.loads((RESULTS / f"{task}.json").read_text())["rows"]
    saved = {g.name: g for g in eantlang.load(RESULTS / f"{task}.champions.eant")}
    out = []
    for row in rows:
        if row["method"] == "neat" or not row["solved"]:
            continue  # neat-python's genomes are not eantlang genomes
        out.append((row, saved[f"{row['method']}_{row['seed']}"]))
    return out


def recheck(task: str, genome: eantlang.Genome) -> tuple[int, int]:
    """T of the champion's 100,000-action trial from s0 and its score of 625, both observed
    as the task observes."""
    velocities = task == "dpole"
    balanced = run_trial(genome, velocities=velocities, steps=100_000).balanced
    score, _ = DoublePoleTask(velocities).generalization(genome)
    return balanced, score


def passes(task: str, row: dict, genome: eantlang.Genome) -> bool:
    """The champion still does what its row says: balances the 100,000 actions, scores the
    recorded generalisation, and without velocities at least 200 of 625."""
    balanced, score = recheck(task, genome)
    return (
        balanced == 100_000 and score == row["generalization"] and (task == "dpole" or score >= 200)
    )


def nearest_the_limit(task: str, per_method: int = 2) -> list[tuple[dict, eantlang.Genome]]:
    picked = []
    every = champions(task)
    for method in sorted({row["method"] for row, _ in every}):  # each method of the rows
        mine = [c for c in every if c[0]["method"] == method]
        picked += sorted(mine, key=lambda c: (c[0]["generalization"], c[0]["seed"]))[:per_method]
    return picked


def test_every_method_and_seed_is_saved():
    for task in TASKS:
        rows = json.loads((RESULTS / f"{task}.json").read_text())["rows"]
        saved = {g.name for g in eantlang.load(RESULTS / f"{task}.champions.eant")}
        solved = {
            f"{r['method']}_{r['seed']}" for r in rows if r["solved"] and r["method"] != "neat"
        }
        assert solved and solved == saved


@pytest.mark.parametrize("task", TASKS)
def test_the_champions_nearest_the_limit_pass_again(task):
    picked = nearest_the_limit(task)
    assert len(picked) >= 4
    for row, genome in picked:
        assert passes(task, row, genome), f"{task}: {genome.name}"


def test_the_recheck_can_fail():
    row, genome = nearest_the_limit("dpole-nv", 1)[0]
    assert not passes("dpole-nv", row, genome.with_weights(genome.weights * 0.5))
    wrong = dict(row, generalization=row["generalization"] + 1)
    assert not passes("dpole-nv", wrong, genome)
    # A champion of 199 fails however its row reads.
    balanced, score = recheck("dpole-nv", genome)
    assert balanced == 100_000 and score >= 200
    assert not passes("dpole-nv", dict(row, generalization=199), genome)


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_every_saved_champion_passes_again(task):
    failed = [g.name for row, g in champions(task) if not passes(task, row, g)]
    assert not failed
    if task == "dpole-nv":
        scores = np.array([row["generalization"] for row, _ in champions(task)])
        assert scores.min() >= 200
