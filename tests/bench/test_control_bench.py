"""bench/control.py: every method on one environment with a tiny budget, the same episode
budget for each, its rows and EANT's champions beside them."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench import control  # noqa: E402


def test_an_environment_with_its_arguments_is_parsed():
    assert control.parse_env("Swimmer-v5") == ("Swimmer-v5", {})
    assert control.parse_env("LunarLander-v3:continuous=true,gravity=-9.5") == (
        "LunarLander-v3",
        {"continuous": True, "gravity": -9.5},
    )
    with pytest.raises(SystemExit, match="expected key=value"):
        control.parse_env("LunarLander-v3:continuous")


def test_every_method_runs_on_the_same_budget_and_writes_its_rows(tmp_path):
    pytest.importorskip("neat", reason="needs neat-python (the bench extra)")
    out = tmp_path / "control.json"
    argv = ["--envs", "CartPole-v1:sutton_barto_reward=false", "--budget", "20"]
    argv += ["--seeds", "1", "--episodes", "2", "--out", str(out)]
    assert control.main(argv) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["method"] for r in rows] == list(control.METHODS)
    for row in rows:
        assert {"env", "method", "seed", "episodes", "test_mean"} <= set(row)
        assert row["seed"] == 0 and 0 < row["episodes"] <= 20
        assert row["solved"] or row["episodes"] in (20, 18)  # whole trials of 2 episodes
        assert row["test_mean"] >= 8.0  # CartPole's return: at least 8 steps up
    champions = sorted(p.name for p in tmp_path.glob("*.eant"))
    name = "CartPole-v1_sutton_barto_reward-false"
    assert champions == [f"{name}.0.eant", f"{name}.0.eant2.eant"]
    # A second call finds every row done and runs nothing.
    before = out.read_text()
    assert control.main(argv) == 0 and out.read_text() == before
