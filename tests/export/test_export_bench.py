"""bench/export.py: its C timing loop compiles and measures a step; the whole benchmark
runs end to end (slow: it times real work)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from export_harness import CC

import eantlang

BENCH = Path(__file__).resolve().parents[2] / "bench" / "export.py"


def bench():
    spec = importlib.util.spec_from_file_location("bench_export", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.skipif(CC is None, reason="no C compiler (cc)")
def test_the_c_timer_measures_a_step(tmp_path):
    g = eantlang.load(BENCH.parents[1] / "examples" / "dpole_nv_champion.eant")[0]
    c = bench().c_step(g, tmp_path, steps=1000, repeat=1)
    assert 0 < c["step"] < 1e-3 and c["source"] > 1000 and c["compile"] > 0


@pytest.mark.slow
def test_benchmark_runs_and_prints_both_tables(capsys):
    assert bench().main(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "1. one step" in out and "2. code size" in out and "random 1,000" in out
