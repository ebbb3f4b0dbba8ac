"""A run started by an older eantlang resumes to the files that eantlang would have written.

``data/v1-crawler-3/settings.json`` is the settings file ``eant evolve crawler --seed 3``
wrote at commit ef49fc4 (before tasks chose engine fields: it records
``operation_weights: null`` — then the uniform choice — and has no ``stagnation_trials``);
the ``expected-*`` files are that run's results, uninterrupted, as eantlang computes them
since its arithmetic became the same on every CPU (``eantlang.evaluation.fpmath``; before,
the same settings gave other bits), with the history's columns of the population's
statistics.  A directory holding only the settings is a run killed before its first
checkpoint.

``data/v1-crawler-8-cut/`` is a run of an eantlang whose history had six columns
(commit a1fe176), stopped after its generation 3: its checkpoint's history rows have those
six columns.  It resumes to the results of the uninterrupted run; the generations it had run
keep their six columns (the statistics it did not record are empty fields).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from eantlang.cli import main
from eantlang.evolution import EvolutionConfig, evolve
from eantlang.tasks.registry import make_task

DATA = Path(__file__).parent / "data" / "v1-crawler-3"
CUT = Path(__file__).parent / "data" / "v1-crawler-8-cut"


def test_an_older_crawler_run_resumes_to_its_own_files(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(DATA / "settings.json", run / "settings.json")
    assert main(["evolve", "--resume", str(run), "--quiet"]) == 0
    for name in ("summary.json", "history.csv", "best.eant"):
        assert (run / name).read_text() == (DATA / f"expected-{name}").read_text(), name


def test_a_recorded_configuration_keeps_the_engine_defaults_of_its_time():
    recorded = json.loads((DATA / "settings.json").read_text())["config"]
    assert recorded["operation_weights"] is None and "stagnation_trials" not in recorded
    task = make_task("crawler")
    old = EvolutionConfig.from_dict(recorded).for_task(task, recorded=True)
    assert old.operation_weights is None  # uniform, as it was
    assert old.stagnation_trials == 0  # no restarts, as then
    new = EvolutionConfig.from_dict(recorded).for_task(task)  # a configuration, not a record
    assert new.operation_weights is not None and new.stagnation_trials > 0


def test_an_older_checkpoint_with_six_history_columns_resumes(tmp_path):
    run = tmp_path / "run"
    shutil.copytree(CUT, run)
    old = [json.dumps(r) for r in json.loads((CUT / "checkpoint.json").read_text())["history"]]
    assert main(["evolve", "--resume", str(run), "--quiet"]) == 0
    whole = tmp_path / "whole"
    evolve(make_task("crawler", target=1.0), EvolutionConfig(budget=900), seed=8, out=whole)
    for name in ("summary.json", "best.eant", "best.svg", "waveforms.png", "fitness.png"):
        assert (run / name).read_bytes() == (whole / name).read_bytes(), name
    resumed = (run / "history.csv").read_text().splitlines()
    uninterrupted = (whole / "history.csv").read_text().splitlines()
    assert resumed[0] == uninterrupted[0] and len(resumed) == len(uninterrupted)
    assert len(old) == 4 and resumed[5:] == uninterrupted[5:]
    for line, row, full in zip(resumed[1:5], old, uninterrupted[1:5], strict=True):
        six = line.split(",")[:6]
        assert six == full.split(",")[:6] == [str(x) for x in json.loads(row)], line
        assert line.split(",")[6:] == [""] * 5  # not recorded by the older run
