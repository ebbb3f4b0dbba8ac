"""bench/scale_split.py: a run's batches timed in process and split over a pool."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench import scale_split  # noqa: E402


def test_a_tiny_run_is_split_over_two_workers():
    f = scale_split.measure("CartPole-v1", "tiny", 2)
    assert f["batches"] == sum(f["chunks_per_batch"].values()) >= 1
    assert set(f["chunks_per_batch"]) <= {1, 2}  # at most one chunk per worker
    assert 0.5 <= f["largest_chunk_share"] <= 1
    assert f["whole_in_process_s"] > 0 and f["at_once_wall_s"] >= f["submit_s"] >= 0
    assert f["bytes_per_batch_max"] > 0
