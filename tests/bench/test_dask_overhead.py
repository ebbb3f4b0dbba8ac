"""bench/dask_overhead.py: the chunks it sends are the engine's, and its figures are taken
from a real cluster (here one of threads in this process, to stay fast)."""

from __future__ import annotations

import pickle
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

distributed = pytest.importorskip("distributed")

from bench import dask_overhead  # noqa: E402


def test_the_recorded_chunks_are_pure_work():
    calls = dask_overhead.record_chunks("crawler", budget=300, seed=4, workers=2, target=1.0)
    assert calls and all(callable(fn) for fn, *_ in calls)
    # Computed again, every call gives what it gave during the run (pure work).
    for fn, args, kwargs, result in calls[:4]:
        again = fn(*args, **kwargs)
        assert pickle.dumps(again) == pickle.dumps(result)


def test_measure_on_a_given_client_gives_every_figure():
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster, set_as_default=False) as client,
    ):
        figures = dask_overhead.measure(20, client=client, budget=300, repeat=1)
        assert client.status == "running"  # a given client is not closed
    assert figures["workers"] == 2 and figures["n_tasks"] == 20
    t, c = figures["trivial"], figures["chunk"]
    assert t["pipelined_us"] > 0 and t["round_trip_us"] > 0 and t["pipelined_cpu_us"] >= 0
    assert t["worker_cpu_us"] >= 0
    assert c["count"] > 0 and c["compute_us"] > 0 and c["round_trip_us"] > 0
    assert c["function"].startswith("eantlang.evolution.")
    assert 0 < c["task_bytes"] < c["payload_bytes"] <= c["payload_bytes_max"]
    assert 0 < c["result_bytes"] <= c["result_bytes_max"]
    assert "| trivial task, pipelined |" in dask_overhead.table(figures)
