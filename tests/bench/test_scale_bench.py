"""bench/scale.py: whole runs' episodes per second, and the ratios its JSON reports."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench import scale  # noqa: E402


def _run(method, workers, executor, vector, per_s):
    return {
        "method": method,
        "workers": workers,
        "executor": executor,
        "vector": vector,
        "episodes_per_s": per_s,
    }


def test_the_ratios_are_speed_ups_over_one_worker():
    runs = [
        _run("EANT", 1, "none", "sync", 100.0),
        _run("EANT", 1, "none", "none", 50.0),
        _run("EANT", 2, "process", "sync", 160.0),
        _run("EANT", 2, "dask", "sync", 150.0),
        _run("neat-python", 1, "none", "none", 80.0),
        _run("neat-python", 2, "process", "none", 200.0),
    ]
    r = scale._ratios(runs, 2)
    assert r["process_speedup_2_workers"] == 1.6 and r["process_efficiency_2_workers"] == 0.8
    assert r["dask_efficiency_2_workers"] == 0.75
    assert r["vector_sync_over_none_1_worker"] == 2.0
    assert r["eant_vs_neat_1_workers"] == 1.25 and r["eant_vs_neat_2_workers"] == 0.8


def test_a_tiny_measurement_spends_each_budget():
    pytest.importorskip("neat")
    figures = scale.measure(["CartPole-v1"], "tiny", [1], dask=False, neat=True, log=print)
    runs = figures["envs"]["CartPole-v1"]["runs"]
    assert [(r["method"], r["vector"]) for r in runs] == [
        ("EANT", "sync"),
        ("EANT", "none"),
        ("neat-python", "none"),
    ]
    assert all(r["episodes_per_s"] > 0 for r in runs)
    assert runs[0]["episodes"] == runs[1]["episodes"] == 60
    assert runs[2]["episodes"] == 25 * 5  # one generation at least: 25 genomes, 5 episodes
    assert figures["dask_overhead"]["figures"] is None
    assert figures["efficiency_2_workers"] is None  # no Swimmer-v5 in this measurement


def test_bad_arguments_are_one_line(capsys):
    assert scale.main(["--envs", "Pong-v5"]) == 2
    assert capsys.readouterr().err == "scale.py: error: unknown environment Pong-v5\n"
    assert scale.main(["--workers", "2"]) == 2
