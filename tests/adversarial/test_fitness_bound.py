"""A forged checkpoint whose digest is recomputed and whose fitness no trial of the task can
give (a champion of fitness 1e308) is refused in one line naming the field, exit 2: every
task declares the largest fitness it gives (``Task.fitness_bound``, ``docs/reliability.md``,
"Integrity")."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eantlang.evolution import CheckpointError, EvolutionConfig, evolve, resume
from eantlang.evolution.checkpoint import digest
from eantlang.tasks.base import Task
from eantlang.tasks.crawler.task import fitness_bound
from eantlang.tasks.registry import make_task

EANT = Path(sys.executable).with_name("eant")


class _Stop(Exception):
    pass


def _cut(tmp_path: Path, task: str, generations: int = 1, **options) -> Path:
    """A run of ``task`` stopped after its first ``generations`` generations (its
    checkpoint holds their state)."""
    d = tmp_path / "cut"

    def stop(record):
        if record.generation + 1 >= generations:
            raise _Stop

    with pytest.raises(_Stop):
        evolve(
            make_task(task, **options), EvolutionConfig(budget=400), seed=1, out=d, callback=stop
        )
    return d


def _forge(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    data["digest"] = digest(data)
    path.write_text(json.dumps(data, indent=1) + "\n")


def _eant(*argv, cwd):
    env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
    return subprocess.run(
        [str(EANT), *map(str, argv)], cwd=cwd, capture_output=True, env=env, timeout=300
    )


def _refused_on_resume(d: Path, cwd: Path) -> str:
    """``eant evolve --resume d``'s one-line refusal naming checkpoint.json (exit 2)."""
    r = _eant("evolve", "--resume", d, "--quiet", cwd=cwd)
    err = r.stderr.decode()
    assert r.returncode == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("eant evolve: error: ") and "checkpoint.json" in err
    return err


def _set_best(value):
    def change(data):
        data["best"]["fitness"] = value

    return change


def _set_species(value):
    def change(data):
        data["population"][0]["fitness"] = value

    return change


def _set_history(value):
    def change(data):
        data["history"][0][2] = value

    return change


@pytest.mark.parametrize(
    ("task", "options", "change", "field"),
    [
        ("crawler", {"steps": 20}, _set_best(1e308), "best.fitness"),
        ("crawler", {"steps": 20}, _set_best(9.5), "best.fitness"),  # just above 54 cm × 10°
        ("crawler", {"steps": 20}, _set_species(1e308), "population[0].fitness"),
        ("crawler", {"steps": 20}, _set_history(1e308), "history[0][2]"),
        ("xor", {}, _set_best(4.5), "best.fitness"),
    ],
    ids=["crawler-best", "crawler-best-9.5", "crawler-species", "crawler-history", "xor-best"],
)
def test_a_fitness_above_the_tasks_bound_is_refused(tmp_path, task, options, change, field):
    d = _cut(tmp_path, task, **options)
    _forge(d / "checkpoint.json", change)
    with pytest.raises(CheckpointError, match=rf"field '{re.escape(field)}'"):
        resume(d)
    err = _refused_on_resume(d, tmp_path)
    assert f"field '{field}'" in err and "largest fitness" in err


def test_a_fitness_within_the_bound_resumes(tmp_path):
    # The bound only refuses: an untouched checkpoint resumes to the uninterrupted files.
    d = _cut(tmp_path, "xor")
    assert resume(d).interactions > 0


def test_every_task_declares_its_bound():
    assert Task.fitness_bound == math.inf  # the protocol's default: no bound
    assert make_task("xor").fitness_bound == 4.0
    assert make_task("dpole").fitness_bound == 100_000.0
    # Gruau's damping fitness divides by a sum of the state that has no lower bound above 0.
    assert make_task("dpole-nv").fitness_bound == math.inf
    crawler = make_task("crawler")
    assert crawler.fitness_bound == pytest.approx(54 * math.radians(10))
    assert crawler.v_star < crawler.fitness_bound
    wide = make_task("crawler", delta_max=169)
    assert wide.v_star < wide.fitness_bound == fitness_bound(wide.params)


def test_no_crawler_trial_exceeds_its_bound():
    # Random controllers of the minimal structure, weights of every scale: their trials stay
    # below the bound the arm's geometry gives.
    from eantlang.language.parser import parse

    g = parse(
        "genome c {\n  inputs theta1 theta2 touch\n  N0/3 Itheta1 Itheta2 Itouch\n"
        "  N1/3 Itheta1 Itheta2 Itouch\n}\n"
    )
    rng = np.random.default_rng(0)
    for delta in (1.0, 10.0, 169.0):
        task = make_task("crawler", delta_max=delta, steps=30, backend="numpy")
        weights = rng.normal(scale=30.0, size=(500, len(g)))
        fitness = task.evaluate(g, weights, 0).fitness
        assert np.nanmax(fitness) <= task.fitness_bound


def _set_champion(value):
    # The champion and the last generation's best forged together, as a run writes them.
    def change(data):
        data["best"]["fitness"] = value
        data["history"][-1][2] = value

    return change


def _lower_species(data):
    # Below the champion's, so that only the species' own trial can tell (by more than
    # an earlier arithmetic's last bits: the check's tolerance).
    (sp,) = [sp for sp in data["population"] if sp["fitness"] is not None][:1]
    sp["fitness"] -= 1e-6


@pytest.mark.parametrize(
    ("task", "options", "change", "field"),
    [
        ("dpole-nv", {}, _set_champion(1e308), "best.fitness"),
        ("dpole", {}, _set_champion(99_999.0), "best.fitness"),
        ("crawler", {"steps": 20}, _set_champion(5.0), "best.fitness"),
        ("xor", {}, _lower_species, "population[*].fitness"),
    ],
    ids=["dpole-nv-1e308", "dpole-within-bound", "crawler-within-bound", "xor-species"],
)
def test_a_deterministic_tasks_fitness_is_evaluated_again(tmp_path, task, options, change, field):
    # No bound refuses these (dpole-nv has none; the others are within theirs): the
    # recorded genome's trial does.
    d = _cut(tmp_path, task, **options)
    _forge(d / "checkpoint.json", change)
    before = {p.name: p.read_bytes() for p in d.iterdir()}
    pattern = re.escape(f"field '{field}'").replace(r"\*", r"\d+")
    with pytest.raises(CheckpointError, match=pattern + ".*gives"):
        resume(d)
    err = _refused_on_resume(d, tmp_path)
    assert re.search(pattern, err) and f"trial of task '{task}' gives" in err
    assert {p.name: p.read_bytes() for p in d.iterdir()} == before  # nothing rewritten


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (_set_best(1e308), "history[0][2]"),  # the champion alone: the history disagrees
        (_set_history(1e308), "history[0][2]"),
        (_set_species(1e308), "population[0].fitness"),  # above the champion
    ],
    ids=["best", "history", "species"],
)
def test_a_gym_champion_is_checked_against_the_record(tmp_path, change, field):
    # A gym fitness cannot be evaluated again (its episodes' starts are not recorded), and
    # has no bound: what the record says of it must agree with itself.
    d = _cut(tmp_path, "gym:MountainCar-v0")  # not solved in its first generation
    _forge(d / "checkpoint.json", change)
    err = _refused_on_resume(d, tmp_path)
    assert f"field '{field}'" in err, err


def test_a_decreasing_history_is_refused(tmp_path):
    d = _cut(tmp_path, "dpole-nv", generations=2)

    def change(data):
        assert len(data["history"]) == 2
        data["history"][0][2] = 1e308  # above the next generation's best

    _forge(d / "checkpoint.json", change)
    with pytest.raises(CheckpointError, match=r"field 'history\[1\]\[2\]'.*never decreases"):
        resume(d)


def test_an_untouched_checkpoint_of_each_task_resumes(tmp_path):
    # The checks refuse only what no run writes: every task's own checkpoint passes them.
    from eantlang.evolution.checkpoint import RunState
    from eantlang.evolution.recheck import check_fitness

    for task, options in [("dpole-nv", {}), ("crawler", {"steps": 20}), ("xor", {})]:
        d = _cut(tmp_path / task, task, **options)
        data = json.loads((d / "checkpoint.json").read_text())
        check_fitness(RunState.from_json(data, "c"), make_task(task, **options), "c")


def test_a_fitness_off_in_its_last_bits_resumes(tmp_path):
    # A run of an eantlang whose arithmetic differed in the last bits (before it became the
    # same on every CPU) recorded such values: within the tolerance they are the same.
    from eantlang.evolution.recheck import TOLERANCE

    d = _cut(tmp_path, "crawler", steps=20)

    def change(data):
        best = data["best"]["fitness"]
        off = math.nextafter(math.nextafter(best, math.inf), math.inf)
        assert off != best and abs(off - best) < TOLERANCE * best
        data["best"]["fitness"] = data["history"][-1][2] = off

    _forge(d / "checkpoint.json", change)
    assert resume(d).interactions > 0


def test_a_forged_champion_is_refused_before_a_budget_extension_writes(tmp_path):
    d = _cut(tmp_path, "dpole-nv")
    _forge(d / "checkpoint.json", _set_champion(1e308))
    before = {p.name: p.read_bytes() for p in d.iterdir()}
    with pytest.raises(CheckpointError, match=r"field 'best\.fitness'.*gives"):
        resume(d, budget=800)
    assert {p.name: p.read_bytes() for p in d.iterdir()} == before


def test_a_run_that_keeps_going_is_evaluated_again_too(tmp_path):
    # Solved but not finished is what a keep-going run writes: its checkpoint is checked
    # like any other (the recorded champion's trial refuses the forged fitness).
    from eantlang.evolution.observers import Observer

    class StopOnceSolved(Observer):
        def generation(self, state, record):
            if state.solved:
                raise _Stop

    d = tmp_path / "kept"
    with pytest.raises(_Stop):
        evolve(
            make_task("xor"),
            EvolutionConfig(budget=5_000, keep_going=True),
            seed=0,
            out=d,
            observers=[StopOnceSolved()],
        )
    data = json.loads((d / "checkpoint.json").read_text())
    assert data["solved"] and not data["finished"] and data["solved_interactions"] == 771
    _forge(d / "checkpoint.json", _set_champion(3.99))
    with pytest.raises(CheckpointError, match=re.escape("field 'best.fitness'") + ".*gives"):
        resume(d)
