"""bench/evolve.py runs a task's variant (``--task-option``) and judges only the default task
by the engine's targets."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench import evolve as bench_evolve  # noqa: E402


def test_a_variant_runs_with_its_options_and_is_not_judged(capsys):
    argv = ["--task", "crawler", "--seeds", "3-3", "--workers", "1", "--set", "budget=30"]
    assert bench_evolve.main([*argv, "--task-option", "delta_max=15"]) == 0
    out = capsys.readouterr().out
    assert "task options {'delta_max': 15}" in out and "a variant" in out
    assert "PASS" not in out and "FAIL" not in out
    assert bench_evolve.main(argv) == 0
    assert "FAIL" in capsys.readouterr().out  # 30 trials do not learn the default task
