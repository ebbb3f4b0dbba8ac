"""A run started by an older eantlang resumes to the files that eantlang would have written.

``data/v1-crawler-3/settings.json`` is the settings file ``eant evolve crawler --seed 3``
wrote at commit ef49fc4 (before tasks chose engine fields: it records
``operation_weights: null`` — then the uniform choice — and has no ``stagnation_trials``);
the ``expected-*`` files are that run's results, uninterrupted, as eantlang computes them
since its arithmetic became the same on every CPU (``eantlang.evaluation.fpmath``; before,
the same settings gave other bits).  A directory holding only the settings is a run killed
before its first checkpoint.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from eantlang.cli import main
from eantlang.evolution import EvolutionConfig
from eantlang.tasks.registry import make_task

DATA = Path(__file__).parent / "data" / "v1-crawler-3"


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
