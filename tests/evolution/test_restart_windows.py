"""Restart windows that grow (``stagnation_growth``): K, gK, g²K, ... after the last progress."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eantlang.evolution import EvolutionConfig
from eantlang.evolution.config import ConfigError
from eantlang.evolution.exploration import restart_due, windows
from eantlang.evolution.records import GenerationRecord, ProgressScan
from eantlang.tasks.registry import make_task

OLDER = Path(__file__).parent / "data" / "v1-crawler-3" / "settings.json"


def _history(points):
    return [GenerationRecord(g, t, f, 3, 8.0, 8) for g, (t, f) in enumerate(points)]


def test_windows_end_at_k_then_each_g_times_longer():
    assert [windows(d, 500, 2.0) for d in (0, 499, 500, 1499, 1500, 3499, 3500)] == [
        0, 0, 1, 1, 2, 2, 3,
    ]  # fmt: skip
    assert [windows(d, 100, 1.5) for d in (99, 100, 249, 250, 475)] == [0, 1, 1, 2, 3]


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 20_000), st.integers(1, 2_000))
def test_growing_windows_never_end_sooner_than_fixed_ones(elapsed, trials):
    # (growth 1 is elapsed // trials by definition; the restart tests below check its use)
    assert windows(elapsed, trials, 1.0000001) <= windows(elapsed, trials, 1.0)
    assert windows(elapsed, trials, 2.0) <= windows(elapsed, trials, 1.5)


def test_restarts_come_at_growing_intervals_and_the_clock_starts_again_at_a_rise():
    flat = [(t, 0.47) for t in range(100, 4001, 100)]
    due = [t for n, (t, _) in enumerate(flat) if restart_due(_history(flat[: n + 1]), 500, None, 2)]
    # progress at 100 (the first record): restarts 500, 1,500 and 3,500 trials later
    assert due == [600, 1600, 3600]
    fixed = [t for n, (t, _) in enumerate(flat) if restart_due(_history(flat[: n + 1]), 500)]
    assert fixed == [600, 1100, 1600, 2100, 2600, 3100, 3600]
    rise = [*flat[:20], (2100, 0.9), *[(t, 0.9) for t in range(2200, 3001, 100)]]
    due = [t for n, (t, _) in enumerate(rise) if restart_due(_history(rise[: n + 1]), 500, None, 2)]
    assert due == [600, 1600, 2600]
    scan = ProgressScan()
    carried = [restart_due(_history(rise[: n + 1]), 500, scan, 2) for n in range(len(rise))]
    assert [t for (t, _), d in zip(rise, carried, strict=True) if d] == due


def test_the_crawler_chooses_growing_windows_and_older_runs_keep_fixed_ones():
    crawler = EvolutionConfig().for_task(make_task("crawler"))
    assert (crawler.stagnation_trials, crawler.stagnation_growth) == (500, 2.0)
    xor = EvolutionConfig().for_task(make_task("xor"))
    assert (xor.stagnation_trials, xor.stagnation_growth) == (1000, 1.0)
    assert EvolutionConfig().for_task(make_task("dpole")).stagnation_growth == 1.0
    recorded = json.loads(OLDER.read_text())["config"]
    assert "stagnation_growth" not in recorded
    old = EvolutionConfig.from_dict(recorded).for_task(make_task("crawler"), recorded=True)
    assert (old.stagnation_trials, old.stagnation_growth) == (0, 1.0)
    for bad in (0.5, 0, float("nan"), float("inf"), True, "2"):
        with pytest.raises(ConfigError, match="stagnation_growth"):
            EvolutionConfig(stagnation_growth=bad)


def test_a_run_with_growing_windows_resumes_to_the_uninterrupted_files(tmp_path):
    from eantlang.evolution import evolve, resume
    from eantlang.evolution.observers import Observer

    task = make_task("crawler", target=1.2)  # never learned: the whole budget is spent
    cfg = EvolutionConfig(budget=1500, stagnation_trials=100, stagnation_growth=2.0)
    at = []

    class Restarts(Observer):
        def generation(self, state, record):
            if all(sp.born == state.generation for sp in state.population):
                at.append(record.interactions)

    evolve(task, cfg, seed=22, out=tmp_path / "whole", observers=[Restarts()])
    assert len(at) >= 3 and at[2] - at[1] > at[1] - at[0], at  # the windows grow

    class Stop(Exception):
        pass

    def stop(record):
        if record.interactions >= at[0]:
            raise Stop

    with pytest.raises(Stop):
        evolve(task, cfg, seed=22, out=tmp_path / "cut", callback=stop)
    resume(tmp_path / "cut")
    files = ("best.eant", "history.csv", "checkpoint.json", "settings.json", "summary.json")
    for name in files:
        assert (tmp_path / "whole" / name).read_bytes() == (tmp_path / "cut" / name).read_bytes()
