"""The run directory's bookkeeping: history appended, checkpoints on a schedule that still
resume to the uninterrupted files, the population's statistics, the timings apart from the
results, ``-v`` and TensorBoard."""

from __future__ import annotations

import itertools
import json
import math
import shutil
import statistics
import struct

import pytest

import eantlang.evolution.observers as observers
from eantlang.cli import main
from eantlang.evolution import EvolutionConfig, evolve, resume
from eantlang.evolution.checkpoint import RunState
from eantlang.evolution.observers import CheckpointWriter, Observer
from eantlang.evolution.records import HISTORY_FIELDS
from eantlang.tasks.crawler.task import CrawlerTask
from eantlang.tasks.registry import make_task

HARD = {"target": 1.0}  # never reached in these budgets: every run spends its budget
CFG = EvolutionConfig(budget=900)
MEASURED = ("timings.csv", "timings.json")


def _files(d):
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.name not in MEASURED}


def _rows(path):
    lines = path.read_text().splitlines()
    return [dict(zip(lines[0].split(","), line.split(","), strict=True)) for line in lines[1:]]


class _Copies(Observer):
    """Copies the run directory after every generation: as a kill there would leave it."""

    def __init__(self, out, into):
        self.out, self.into, self.made = out, into, []

    def generation(self, state, record):
        copy = self.into / f"g{record.generation}"
        shutil.copytree(self.out, copy)
        self.made.append(copy)


def test_a_run_resumed_from_any_point_ends_with_the_uninterrupted_files(tmp_path, monkeypatch):
    task = make_task("crawler", **HARD)
    whole = tmp_path / "whole"
    evolve(task, CFG, seed=31, out=whole)
    # Checkpoints every third generation (as a slow clock would give): a directory copied
    # after any generation holds history rows past its checkpoint, or no checkpoint yet.
    write = CheckpointWriter.write

    def every_third(self, state, record):
        self.pending = state.frozen()
        if state.finished or record.generation % 3 == 2:
            write(self)

    monkeypatch.setattr(CheckpointWriter, "generation", every_third)
    cut = tmp_path / "cut"
    copies = _Copies(cut, tmp_path / "copies")
    evolve(task, CFG, seed=31, out=cut, observers=[copies])
    assert _files(cut) == _files(whole)
    assert len(copies.made) >= 6
    lagging = 0
    for copy in copies.made[:-1]:
        history = len(_rows(copy / "history.csv"))
        ck = copy / "checkpoint.json"
        done = json.loads(ck.read_text())["generation"] if ck.exists() else 0
        lagging += history > done
        resume(copy)
        assert _files(copy) == _files(whole), copy.name
        timings = _rows(copy / "timings.csv")
        assert [int(r["generation"]) for r in timings] == list(range(len(timings)))
    assert lagging >= 3  # the case the schedule adds: rows appended after the checkpoint


class _Interrupting(CrawlerTask):
    """The crawler, interrupted (as by Ctrl-C) in the middle of its ``calls``-th batch."""

    def __init__(self, calls, **options):
        super().__init__(**options)
        self.calls = calls

    def evaluate_all(self, genomes, weights_list, seeds):
        self.calls -= 1
        if self.calls == 0:
            raise KeyboardInterrupt
        return super().evaluate_all(genomes, weights_list, seeds)


def test_an_interrupt_inside_a_generation_checkpoints_the_last_whole_one(tmp_path):
    whole = tmp_path / "whole"
    evolve(make_task("crawler", **HARD), CFG, seed=32, out=whole)
    cut = tmp_path / "cut"
    with pytest.raises(KeyboardInterrupt):
        evolve(_Interrupting(16, target_fraction=1.0), CFG, seed=32, out=cut)
    done = json.loads((cut / "checkpoint.json").read_text())
    # Two batches a generation: the 16th is the second of generation 7.
    assert done["generation"] == 7 and not done["finished"]
    assert len(done["history"]) == 7
    resume(cut)
    assert _files(cut) == _files(whole)


def test_the_checkpoint_schedule_bounds_its_share_of_the_time(tmp_path, monkeypatch):
    st = RunState("crawler", 0)
    now, took, writes = [0.0], [0.0], []

    def write_checkpoint(directory, state, settings, *, fields):
        assert state["generation"] == st.generation  # the state as it was kept
        writes.append(now[0])
        now[0] += took[0]

    monkeypatch.setattr(observers, "write_checkpoint", write_checkpoint)
    settings = {"task": "crawler", "seed": 0}
    writer = CheckpointWriter(tmp_path, settings, interval=2.0, clock=lambda: now[0])
    writer.started(st)
    for _ in range(100):  # a generation every 0.25 s
        now[0] += 0.25
        st.generation += 1
        writer.generation(st, None)
    assert writes == [2.0 * k for k in range(1, 13)] and writer.pending is not None
    writer.interrupted()  # the state after the last generation is not lost
    assert len(writes) == 13 and writer.pending is None
    # A checkpoint that takes 0.1 s to write waits 50 times as long (5 s) for the next.
    took[0], writes[:] = 0.1, []
    for _ in range(60):
        now[0] += 0.25
        st.generation += 1
        writer.generation(st, None)
    assert len(writes) == 3 and all(b - a >= 5.0 for a, b in itertools.pairwise(writes))
    st.finished = True  # the last generation: always written
    now[0] += 0.25
    writer.generation(st, None)
    assert len(writes) == 4 and writer.pending is None


def test_history_lines_are_appended_and_checkpoints_few(tmp_path, monkeypatch):
    import eantlang.evolution.checkpoint as checkpoint
    import eantlang.fileio as fileio

    written = []
    real = fileio.atomic_write

    def counting(path, *args, **kwargs):
        written.append(str(path).rsplit("/", 1)[-1])
        return real(path, *args, **kwargs)

    for module in (fileio, checkpoint, observers):
        if hasattr(module, "atomic_write"):
            monkeypatch.setattr(module, "atomic_write", counting)
    import eantlang.evolution.monitoring as monitoring
    import eantlang.evolution.results as results

    monkeypatch.setattr(results, "atomic_write", counting)
    monkeypatch.setattr(monitoring, "atomic_write", counting)
    monkeypatch.setattr(observers, "CHECKPOINT_INTERVAL", math.inf)
    r = evolve(make_task("crawler", **HARD), CFG, seed=33, out=tmp_path / "r")
    assert r.generations >= 8
    # history.csv: its first line at the first generation, whole at the end; the others
    # appended.  checkpoint.json: after the last generation only (an infinite interval).
    assert written.count("history.csv") == 2 and written.count("timings.csv") == 1
    assert written.count("checkpoint.json") == 1
    assert len(_rows(tmp_path / "r" / "history.csv")) == r.generations


def test_history_holds_the_population_statistics(tmp_path):
    r = evolve(make_task("crawler", **HARD), CFG, seed=34, out=tmp_path / "r")
    rows = _rows(tmp_path / "r" / "history.csv")
    assert tuple(rows[0]) == HISTORY_FIELDS
    assert {"best_fitness", "mean_fitness", "median_fitness", "std_fitness"} <= set(rows[0])
    assert {"evaluations", "structures", "genes"} <= set(rows[0])
    last = 0
    for row, rec in zip(rows, r.history, strict=True):
        n = int(row["interactions"])
        assert int(row["evaluations"]) == n - last == rec.evaluations
        last = n
        assert float(row["median_fitness"]) <= float(row["best_fitness"])
        assert float(row["std_fitness"]) >= 0
        assert int(row["genes"]) == round(float(row["mean_size"]) * int(row["structures"]))
    # The statistics of the last generation, from the checkpoint's population (exploited,
    # not yet explored: the last generation ends the run without exploration).
    ck = json.loads((tmp_path / "r" / "checkpoint.json").read_text())
    fitness = [sp["fitness"] for sp in ck["population"] if sp["fitness"] is not None]
    assert float(rows[-1]["mean_fitness"]) == pytest.approx(statistics.fmean(fitness))
    assert float(rows[-1]["median_fitness"]) == statistics.median(fitness)
    assert float(rows[-1]["std_fitness"]) == pytest.approx(statistics.pstdev(fitness))


def test_timings_are_measured_apart_from_the_results(tmp_path):
    r = evolve(make_task("crawler", **HARD), CFG, seed=35, out=tmp_path / "r")
    rows = _rows(tmp_path / "r" / "timings.csv")
    assert [int(x["generation"]) for x in rows] == list(range(r.generations))
    assert [int(x["interactions"]) for x in rows] == [h.interactions for h in r.history]
    assert all(float(x["wall_time"]) > 0 and float(x["cpu_time"]) >= 0 for x in rows)
    totals = json.loads((tmp_path / "r" / "timings.json").read_text())
    assert totals["generations"] == r.generations and totals["evaluations"] == CFG.budget
    assert totals["wall_time"] == pytest.approx(sum(float(x["wall_time"]) for x in rows), 1e-3)
    assert totals["evaluations_per_second"] > 0


def test_verbose_prints_a_line_per_generation_on_stderr(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["evolve", "xor", "--seed", "2", "--budget", "400", "-v", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    rows = _rows(out / "history.csv")
    lines = captured.err.splitlines()
    assert len(lines) == len(rows) and len(captured.out.splitlines()) == 1
    for line, row in zip(lines, rows, strict=True):
        assert line.startswith(f"xor: generation {row['generation']}, ")
        assert f"{int(row['interactions']):,}/400 interactions" in line
        assert f" {row['structures']} structures, {row['genes']} genes, " in line
    assert main(["evolve", "xor", "-v", "--quiet"]) == 2
    assert "not allowed with" in capsys.readouterr().err


def _scalars(logdir):
    """(tag, step) -> value of every scalar in the event files of ``logdir`` (TFRecord:
    length, its CRC, the Event message, its CRC)."""
    from tensorboardX.proto import event_pb2

    found = {}
    for path in sorted(logdir.iterdir()):
        data, i = path.read_bytes(), 0
        while i < len(data):
            (n,) = struct.unpack("<Q", data[i : i + 8])
            event = event_pb2.Event.FromString(data[i + 12 : i + 12 + n])
            i += 12 + n + 4
            for value in event.summary.value:
                found[value.tag, event.step] = value.simple_value
    return found


def test_tensorboard_gets_the_history_and_the_timings(tmp_path, capsys):
    pytest.importorskip("tensorboardX")
    out, logs = tmp_path / "r", tmp_path / "tb"
    argv = ["evolve", "xor", "--seed", "2", "--budget", "400", "--quiet"]
    assert main([*argv, "--out", str(out), "--tensorboard", str(logs)]) == 0
    scalars = _scalars(logs)
    rows = _rows(out / "history.csv")
    assert rows
    for row in rows:
        step = int(row["interactions"])
        for name in HISTORY_FIELDS:
            if name != "interactions":
                assert scalars[f"history/{name}", step] == pytest.approx(float(row[name]), 1e-6)
        for name in ("wall_time", "cpu_time", "evaluations_per_second"):
            assert (f"timings/{name}", step) in scalars
    assert {tag for tag, _ in scalars} == {
        *(f"history/{n}" for n in HISTORY_FIELDS if n != "interactions"),
        "timings/wall_time",
        "timings/cpu_time",
        "timings/evaluations_per_second",
    }


def test_tensorboard_without_its_extra_is_one_line_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "tensorboardX", None)
    out = tmp_path / "r"
    assert main(["evolve", "xor", "--out", str(out), "--tensorboard", str(tmp_path / "tb")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'eantlang[tensorboard]'" in err
    assert err.startswith("eant evolve: error: --tensorboard needs tensorboardX")
    assert not out.exists() and not (tmp_path / "tb").exists()


@pytest.mark.parametrize(
    ("column", "value", "words"),
    [
        (9, 10**6, "bad count of evaluations or genes"),
        (10, 0, "bad count of evaluations or genes"),
        (6, 1e9, r"'history\[0\]\[6\]' is 1000000000.0, above"),
        (8, 1e400, "not a finite number"),
    ],
)
def test_a_forged_history_statistic_is_refused(tmp_path, column, value, words):
    from eantlang.evolution import CheckpointError
    from eantlang.evolution.checkpoint import digest

    task = make_task("crawler", **HARD)

    def stop(record):
        if record.generation == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        evolve(task, CFG, seed=36, out=tmp_path / "r", callback=stop)
    path = tmp_path / "r" / "checkpoint.json"
    data = json.loads(path.read_text())
    data["history"][0][column] = value
    if math.isfinite(value):  # a consistent file, with a value no run writes
        data["digest"] = digest(data)
    path.write_text(json.dumps(data))
    with pytest.raises(CheckpointError, match=words):
        resume(tmp_path / "r")
