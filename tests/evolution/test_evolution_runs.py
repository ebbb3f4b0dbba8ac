"""Run directories: identical files for one seed, workers, Dask, checkpoints and resume."""

from __future__ import annotations

import json
import multiprocessing
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import pytest

from eantlang.evolution import CheckpointError, EvolutionConfig, RunError, evolve, resume
from eantlang.tasks.registry import make_task

# A crawler that asks for 1.2 v* is never learned: these runs spend their whole budget, so
# they have several generations to checkpoint, interrupt and resume.
HARD = {"target": 1.2}
CFG = EvolutionConfig(budget=900)
FILES = ("best.eant", "history.csv", "checkpoint.json", "settings.json")


# The files of measurements: every other file is the same for one seed.
MEASURED = ("timings.csv", "timings.json")


def _files(d):
    """Every file of a run directory but its measurements, byte for byte."""
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.name not in MEASURED}


class _Stop(Exception):
    pass


def _stop_after(k):
    def callback(record):
        if record.generation == k:
            raise _Stop

    return callback


def test_run_directory_holds_every_result(tmp_path):
    r = evolve(make_task("crawler"), EvolutionConfig(), seed=3, out=tmp_path / "run")
    d = tmp_path / "run"
    for name in (*FILES, "summary.json", "fitness.png", "best.svg", "waveforms.png"):
        assert (d / name).stat().st_size > 0, name
    s = json.loads((d / "summary.json").read_text())
    assert s["task"] == "crawler" and s["seed"] == 3 and s["solved"] is True
    assert s["interactions"] == r.interactions and s["best_fitness"] == r.best_fitness
    assert (d / "history.csv").read_text().splitlines()[0].startswith("generation,interactions")
    assert (d / "best.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
    assert "wall_time_s" not in s and r.wall_time > 0
    with pytest.raises(RunError, match="already holds a run"):
        evolve(make_task("crawler"), seed=3, out=d)


def test_same_seed_gives_identical_files_with_every_result(tmp_path):
    evolve(make_task("crawler"), seed=3, out=tmp_path / "a")
    evolve(make_task("crawler"), seed=3, out=tmp_path / "b")
    a = _files(tmp_path / "a")
    assert {"summary.json", "fitness.png", "best.svg", "waveforms.png"} <= set(a)
    assert a == _files(tmp_path / "b")
    # Every file but the measurements: those are there, and differ only in their times.
    for d in (tmp_path / "a", tmp_path / "b"):
        assert {p.name for p in d.iterdir()} == {*a, *MEASURED}


def test_force_replaces_a_finished_run_only(tmp_path):
    d = tmp_path / "run"
    evolve(make_task("crawler", **HARD), CFG, seed=8, out=d)
    (d / "notes.txt").write_text("mine")
    r = evolve(make_task("xor"), EvolutionConfig(budget=100), seed=2, out=d, force=True)
    assert json.loads((d / "settings.json").read_text())["task"] == "xor"
    assert json.loads((d / "summary.json").read_text())["interactions"] == r.interactions
    assert not (d / "waveforms.png").exists()  # the crawler's files went with its run
    assert (d / "notes.txt").read_text() == "mine"  # files of others stay
    fresh = tmp_path / "fresh"
    evolve(make_task("xor"), EvolutionConfig(budget=100), seed=2, out=fresh)
    assert _files(fresh) == {k: v for k, v in _files(d).items() if k != "notes.txt"}
    # An unfinished run is never replaced, with or without a checkpoint.
    with pytest.raises(_Stop):
        evolve(
            make_task("crawler", **HARD), CFG, seed=8, out=tmp_path / "u", callback=_stop_after(1)
        )
    before = _files(tmp_path / "u")
    with pytest.raises(RunError, match="unfinished run; continue it with --resume"):
        evolve(make_task("crawler", **HARD), CFG, seed=8, out=tmp_path / "u", force=True)
    (tmp_path / "u" / "checkpoint.json").unlink()
    with pytest.raises(RunError, match="unfinished run"):
        evolve(make_task("crawler", **HARD), CFG, seed=8, out=tmp_path / "u", force=True)
    del before["checkpoint.json"]
    assert _files(tmp_path / "u") == before
    (tmp_path / "u" / "checkpoint.json").write_text("{ not json")
    with pytest.raises(RunError, match="cannot be read"):
        evolve(make_task("crawler", **HARD), CFG, seed=8, out=tmp_path / "u", force=True)


def test_a_directory_of_run_files_without_the_marker_is_refused_untouched(tmp_path):
    # Run files without settings.json (the marker) are not eantlang's to delete: a
    # replacement deletes settings.json last, so only someone else leaves them like this.
    d = tmp_path / "run"
    evolve(make_task("xor"), EvolutionConfig(budget=100), seed=2, out=d)
    (d / "settings.json").unlink()
    before = _files(d)
    with pytest.raises(RunError, match="not an eantlang run directory"):
        evolve(make_task("xor"), EvolutionConfig(budget=300), seed=4, out=d)
    assert _files(d) == before


def test_same_seed_gives_identical_files(tmp_path):
    evolve(make_task("crawler", **HARD), CFG, seed=8, out=tmp_path / "a")
    evolve(make_task("crawler", **HARD), CFG, seed=8, out=tmp_path / "b")
    assert _files(tmp_path / "a") == _files(tmp_path / "b")


def test_one_and_two_workers_and_threads_give_identical_results(tmp_path):
    task = make_task("crawler", **HARD)
    evolve(task, CFG, seed=9, out=tmp_path / "one")
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(2, mp_context=ctx) as pool:
        evolve(task, CFG, seed=9, executor=pool, out=tmp_path / "two")
    with ThreadPoolExecutor(3) as pool:
        evolve(task, CFG.replace(strategy="cmaes"), seed=9, executor=pool, out=tmp_path / "t")
    evolve(task, CFG.replace(strategy="cmaes"), seed=9, out=tmp_path / "t1")
    assert _files(tmp_path / "one") == _files(tmp_path / "two")
    assert _files(tmp_path / "t") == _files(tmp_path / "t1")


def test_dask_local_cluster_gives_the_in_process_result(tmp_path):
    distributed = pytest.importorskip("distributed")
    task = make_task("crawler", **HARD)
    cfg = EvolutionConfig(budget=500)
    here = evolve(task, cfg, seed=10)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        there = evolve(task, cfg, seed=10, executor=client.get_executor())
    assert there.history == here.history and there.best == here.best


@pytest.mark.parametrize("strategy", ["es", "cmaes"])
def test_interrupted_run_resumes_to_the_uninterrupted_result(tmp_path, strategy):
    cfg = CFG.replace(strategy=strategy)
    task = make_task("crawler", **HARD)
    evolve(task, cfg, seed=21, out=tmp_path / "whole")
    with pytest.raises(_Stop):
        evolve(task, cfg, seed=21, out=tmp_path / "cut", callback=_stop_after(1))
    done = json.loads((tmp_path / "cut" / "checkpoint.json").read_text())
    assert done["generation"] == 2 and not done["finished"]
    assert not (tmp_path / "cut" / "summary.json").exists()
    resume(tmp_path / "cut")
    assert _files(tmp_path / "whole") == _files(tmp_path / "cut")


def test_resume_before_the_first_checkpoint_starts_from_scratch(tmp_path):
    task = make_task("crawler", **HARD)
    evolve(task, CFG, seed=22, out=tmp_path / "whole")
    with pytest.raises(_Stop):
        evolve(task, CFG, seed=22, out=tmp_path / "cut", callback=_stop_after(0))
    # As if killed before the first checkpoint: only settings.json is left.
    for name in ("checkpoint.json", "history.csv"):
        (tmp_path / "cut" / name).unlink()
    resume(tmp_path / "cut")
    assert _files(tmp_path / "whole") == _files(tmp_path / "cut")


def test_resuming_a_finished_run_recomputes_and_rewrites_nothing(tmp_path, monkeypatch):
    task = make_task("crawler", **HARD)
    r = evolve(task, CFG, seed=23, out=tmp_path / "r")
    before = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "r").iterdir()}
    import eantlang.evolution.engine as engine
    import eantlang.evolution.results as results

    def boom(*args, **kwargs):
        raise AssertionError("recomputed")

    monkeypatch.setattr(engine, "evaluate", boom)  # no batch is evaluated
    monkeypatch.setattr(results, "write_results", boom)
    again = resume(tmp_path / "r")
    assert again.interactions == r.interactions and again.best == r.best
    assert again.history == r.history and again.best_fitness == r.best_fitness
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "r").iterdir()} == before


def test_resuming_a_finished_run_without_results_writes_them(tmp_path):
    # Killed after the last checkpoint, before the results: resume writes them.
    task = make_task("crawler", **HARD)
    evolve(task, CFG, seed=23, out=tmp_path / "whole")

    def stop_at_the_end(record):
        if record.interactions >= CFG.budget:
            raise _Stop

    with pytest.raises(_Stop):
        evolve(task, CFG, seed=23, out=tmp_path / "cut", callback=stop_at_the_end)
    assert json.loads((tmp_path / "cut" / "checkpoint.json").read_text())["finished"]
    assert not (tmp_path / "cut" / "summary.json").exists()
    resume(tmp_path / "cut")
    assert _files(tmp_path / "cut") == _files(tmp_path / "whole")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda text: text[: len(text) // 2], "not JSON"),
        (lambda text: text.replace('"eantlang-checkpoint"', '"other"'), "not an eantlang"),
        (lambda text: text.replace('"version": 1', '"version": 99'), "version 99"),
        (lambda text: text.replace('"seed": 24', '"seed": 25'), "another run"),
        (lambda text: text.replace('"next_id"', '"next_idx"'), "next_id"),
        (lambda text: text.replace("N0/", "Q0/"), "corrupt checkpoint"),
    ],
)
def test_corrupt_or_foreign_checkpoint_is_one_clear_error(tmp_path, edit, message):
    task = make_task("crawler", **HARD)
    with pytest.raises(_Stop):
        evolve(task, CFG, seed=24, out=tmp_path / "r", callback=_stop_after(1))
    path = tmp_path / "r" / "checkpoint.json"
    path.write_text(edit(path.read_text()))
    with pytest.raises(CheckpointError, match=message) as info:
        resume(tmp_path / "r")
    assert "\n" not in str(info.value)


def test_resume_of_a_directory_without_a_run_is_a_clear_error(tmp_path):
    with pytest.raises(CheckpointError, match=r"settings\.json: missing"):
        resume(tmp_path)
    (tmp_path / "settings.json").write_text('{"format": "eantlang-run", "version": 1}')
    with pytest.raises(CheckpointError, match="corrupt"):
        resume(tmp_path)
