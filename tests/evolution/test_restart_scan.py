"""restart_due read incrementally (ProgressScan) answers as a reading of the whole history."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from eantlang.evolution.exploration import restart_due
from eantlang.evolution.records import GenerationRecord, ProgressScan

fitness = st.one_of(st.just(math.nan), st.floats(0.0, 2.0), st.sampled_from([0.471, 0.4715]))


def _history(steps: list[tuple[int, float]]) -> list[GenerationRecord]:
    out, used = [], 0
    for g, (trials, f) in enumerate(steps):
        used += trials
        out.append(GenerationRecord(g, used, f, 3, 9.0, 9))
    return out


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(1, 400), fitness), min_size=1, max_size=40),
    st.integers(1, 1500),
    st.sampled_from([1.0, 1.5, 2.0]),
)
def test_carried_scan_equals_a_fresh_reading(steps, trials, growth):
    history = _history(steps)
    scan = ProgressScan()
    for n in range(1, len(history) + 1):
        fresh = restart_due(history[:n], trials, None, growth)
        assert restart_due(history[:n], trials, scan, growth) == fresh


def test_another_history_is_read_from_the_start():
    a = _history([(100, 0.5), (100, 0.5), (100, 0.5)])
    b = _history([(100, 0.1), (100, 0.9), (100, 0.9)])
    scan = ProgressScan()
    restart_due(a, 150, scan)
    assert restart_due(b, 150, scan) == restart_due(b, 150)
    assert scan.since == 200  # b's best came at 200 interactions, not a's at 100
