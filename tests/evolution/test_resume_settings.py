"""A resumed run keeps every recorded setting: the task's options (its backend among them)
and its budget, which only a larger one given to ``resume(budget=...)`` extends."""

from __future__ import annotations

import json

import pytest

from eantlang.evolution import CheckpointError, EvolutionConfig, RunError, evolve, resume
from eantlang.tasks.registry import explicit_options, make_task


class _Stop(Exception):
    pass


def _stop_after(k):
    def callback(record):
        if record.generation == k:
            raise _Stop

    return callback


def _files(d):
    # Every file but the measurements (timings.*): the same bytes for one seed.
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.stem != "timings"}


def _cut(out, task, config, seed, after=1):
    """A run stopped after the checkpoint of generation ``after``."""
    with pytest.raises(_Stop):
        evolve(task, config, seed=seed, out=out, callback=_stop_after(after))
    return out


# -- the task's options ------------------------------------------------------------------------


def test_explicit_options_fill_in_the_defaults():
    assert explicit_options("crawler", {"target": 0.8}) == {
        "delta_max": 10.0,
        "steps": 50,
        "theta0": [75.0, 50.0],
        "target": 0.8,
        "backend": "compiled",
    }
    assert explicit_options("crawler", make_task("crawler", steps=10, backend="numpy").options)[
        "backend"
    ] == ("numpy")
    assert explicit_options("dpole-nv", {}) == {"backend": "compiled"}
    assert explicit_options("xor", {}) == {}
    assert explicit_options("gym:CartPole-v1", {"episodes": 5}) == {"episodes": 5, "vector": "sync"}


def test_the_crawler_records_its_backend_when_it_is_not_the_default():
    assert "backend" not in make_task("crawler").options
    numpy = make_task("crawler", backend="numpy")
    assert numpy.backend == "numpy" and numpy.options["backend"] == "numpy"
    assert make_task("crawler", **numpy.options).backend == "numpy"


def test_a_task_with_other_options_is_refused_naming_the_option(tmp_path):
    """A crawler run resumed with a task of other options would report what no run under
    the recorded settings can reach (fitness 9.87 over 10 steps of 40 degrees)."""
    d = _cut(tmp_path / "r", make_task("crawler"), EvolutionConfig(budget=300), seed=3)
    other = make_task("crawler", steps=10, delta_max=40)
    with pytest.raises(CheckpointError) as info:
        resume(d, task=other)
    message = str(info.value)
    assert "delta_max=40.0" in message and "delta_max=10.0" in message
    assert "given" in message and "recorded" in message and len(message.splitlines()) == 1
    with pytest.raises(CheckpointError, match=r"steps=10 but the run recorded steps=50"):
        resume(d, task=make_task("crawler", steps=10))
    with pytest.raises(CheckpointError, match=r"target=0.9 but the run recorded target=0.8"):
        resume(d, task=make_task("crawler", target=0.9))
    # The recorded options, spelt out or not, are accepted.
    assert resume(d, task=make_task("crawler", steps=50, delta_max=10)).interactions <= 300


def test_a_task_on_another_backend_is_refused(tmp_path):
    d = _cut(tmp_path / "r", make_task("dpole-nv", backend="numpy"), EvolutionConfig(budget=200), 2)
    with pytest.raises(CheckpointError, match=r"backend='compiled' but the run recorded "):
        resume(d, task=make_task("dpole-nv"))
    whole = tmp_path / "whole"
    evolve(make_task("dpole-nv", backend="numpy"), EvolutionConfig(budget=200), seed=2, out=whole)
    resume(d)  # rebuilt from settings.json: on numpy, as recorded
    assert _files(d) == _files(whole)


# -- the budget ----------------------------------------------------------------------------------

HARD = {"target": 1.2}  # never learned: a run spends its whole budget


def test_a_stopped_run_extended_gives_the_files_of_the_longer_run(tmp_path):
    task = make_task("crawler", **HARD)
    longer = tmp_path / "longer"
    evolve(task, EvolutionConfig(budget=700), seed=4, out=longer)
    d = _cut(tmp_path / "r", task, EvolutionConfig(budget=300), seed=4)
    r = resume(d, budget=700)
    assert r.interactions == 700 and r.config.budget == 700
    assert _files(d) == _files(longer)
    assert json.loads((d / "settings.json").read_text())["config"]["budget"] == 700


def test_a_run_that_spent_its_budget_is_extended_from_its_last_generation(tmp_path):
    task = make_task("crawler", **HARD)
    longer = tmp_path / "longer"
    evolve(task, EvolutionConfig(budget=700), seed=4, out=longer)
    d = tmp_path / "r"
    short = evolve(task, EvolutionConfig(budget=300), seed=4, out=d)
    seen = []
    resume(d, budget=700, callback=lambda record: seen.append(record.generation))
    # Continued from the start of the generation the budget cut short, not from the start.
    assert seen[0] == short.generations - 1
    assert _files(d) == _files(longer)
    # Recorded: a later resume goes to 700 (here: the finished run, read back).
    assert resume(d).interactions == 700


def test_a_run_stopped_by_a_callback_is_extended_from_where_it_stopped(tmp_path):
    from eantlang.evolution import STOP

    task = make_task("crawler", **HARD)
    longer = tmp_path / "longer"
    evolve(task, EvolutionConfig(budget=700), seed=4, out=longer)
    d = tmp_path / "r"
    r = evolve(task, EvolutionConfig(budget=700), seed=4, out=d,
               callback=lambda record: STOP if record.generation == 1 else None)
    assert r.generations == 2 and (d / "summary.json").exists()
    assert json.loads((d / "checkpoint.json").read_text())["finished"] is True
    seen = []
    resume(d, budget=701, callback=lambda record: seen.append(record.generation))
    assert seen[0] == 2
    again = tmp_path / "again"
    evolve(task, EvolutionConfig(budget=701), seed=4, out=again)
    assert _files(d) == _files(again)


def test_a_run_that_keeps_going_is_extended_past_its_target(tmp_path):
    task = make_task("xor")
    config = EvolutionConfig(budget=900, keep_going=True)
    d = tmp_path / "r"
    first = evolve(task, config, seed=0, out=d)
    # Solved at 771 (the count a run that stops there gives), went on to 900.
    assert first.solved and (first.interactions, first.spent) == (771, 900)
    assert json.loads((d / "settings.json").read_text())["config"]["keep_going"] is True
    resume(d, budget=1200)
    whole = tmp_path / "whole"
    evolve(task, config.replace(budget=1200), seed=0, out=whole)
    assert _files(d) == _files(whole)


def test_an_extension_interrupted_between_its_writes_is_taken_up_again(tmp_path, monkeypatch):
    """The checkpoint is rewritten under the new budget before settings.json: the same
    extension, given again, finds it."""
    from eantlang.evolution import resuming

    task = make_task("crawler", **HARD)
    longer = tmp_path / "longer"
    evolve(task, EvolutionConfig(budget=700), seed=4, out=longer)
    d = _cut(tmp_path / "r", task, EvolutionConfig(budget=300), seed=4)

    def crash(*args, **kwargs):
        raise _Stop

    with monkeypatch.context() as m:
        m.setattr(resuming, "write_settings", crash)
        with pytest.raises(_Stop):
            resume(d, budget=700)
    assert json.loads((d / "settings.json").read_text())["config"]["budget"] == 300
    resume(d, budget=700)
    assert _files(d) == _files(longer)


def test_a_smaller_budget_or_a_solved_run_is_refused(tmp_path):
    d = _cut(tmp_path / "r", make_task("crawler", **HARD), EvolutionConfig(budget=300), seed=4)
    before = _files(d)
    with pytest.raises(RunError, match="expected a budget >= the run's 300"):
        resume(d, budget=299)
    assert _files(d) == before
    assert resume(d, budget=300).interactions == 300  # the recorded budget: no change
    solved = tmp_path / "solved"
    r = evolve(make_task("crawler"), seed=3, out=solved)
    assert r.solved
    before = _files(solved)
    with pytest.raises(RunError, match="the run is solved"):
        resume(solved, budget=20_000)
    assert _files(solved) == before
