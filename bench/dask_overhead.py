"""Dask's cost per task for eantlang: time and bytes, on a local cluster of worker processes.

::

    .venv/bin/python bench/dask_overhead.py            # a table
    .venv/bin/python bench/dask_overhead.py --json     # the figures as JSON
    .venv/bin/python bench/dask_overhead.py --tasks 2000 --workers 2

From Python (``bench/scale.py`` does)::

    from bench.dask_overhead import measure
    figures = measure(n_tasks=1000)            # a LocalCluster of 2 worker processes
    figures = measure(client=my_client)        # or on a cluster of one's own

Measured, all wall time (``time.perf_counter``) of the client:

1. **A trivial task** (``operator.add``, nothing to compute, a few bytes each way):
   ``pipelined_us``, the wall time of ``n_tasks`` tasks submitted at once and gathered,
   divided by ``n_tasks`` (what the scheduler, the client and the workers spend per task when
   tasks are queued: the cost that grows with the number of tasks per generation),
   ``pipelined_cpu_us`` the CPU time of this process for them per task (the client's and,
   on the default local cluster, the scheduler's, which runs in this process: the
   scheduler's cost per task, apart from the machine's load), ``worker_cpu_us`` the CPU
   time the workers spent on them per task (their processes', ``client.run``); and
   ``round_trip_us``, the median of ``n_tasks`` tasks submitted one after the other, each
   waited for (the latency one generation's barrier adds at least once).
2. **An eantlang chunk**: the jobs that a real run submits to its executor (recorded by
   running ``evolve`` with an executor that records every submitted call and computes it in
   this process; ``task``, ``budget`` and ``seed`` pick the run, ``workers`` the split), each
   computed again in this process (``compute_us``) and through the cluster, one at a time
   (``round_trip_us``, after one warm-up submission of every chunk so that the workers'
   compiled kernels are loaded): ``overhead_us`` is the median of the per-chunk differences.
   ``payload_bytes`` and ``result_bytes`` are the sizes of a chunk's call and of its result
   as distributed pickles them (``distributed.protocol.pickle.dumps``, cloudpickle):
   the bytes every task carries to a worker and back; ``task_bytes`` the task object alone
   (in every payload).

:func:`measure` returns ``{"workers", "n_tasks", "trivial": {...}, "chunk": {...},
"load_average", "versions": {...}}``; the machine's load average is there because wall
times on a loaded machine are longer (a round trip crosses three processes).
"""

from __future__ import annotations

import argparse
import json
import operator
import os
import platform
import statistics
import sys
import time
from concurrent.futures import Executor, Future
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

__all__ = ["measure", "record_chunks"]


class _Recorder(Executor):
    """Computes every submitted call in this process and keeps it (function, arguments,
    result); says it has ``workers`` workers, so that the engine splits as it would."""

    def __init__(self, workers: int) -> None:
        self._max_workers = workers
        self.calls: list[tuple[Any, tuple, dict, Any]] = []

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        result = fn(*args, **kwargs)
        self.calls.append((fn, args, kwargs, result))
        future.set_result(result)
        return future


def record_chunks(
    task: str = "crawler", budget: int = 1500, seed: int = 0, workers: int = 2, **options: Any
) -> list[tuple[Any, tuple, dict, Any]]:
    """The calls a run of ``task`` (with ``options``) submits to an executor of ``workers``
    workers: (function, args, kwargs, result) each, in submission order."""
    from eantlang.evolution import EvolutionConfig, evolve
    from eantlang.tasks.registry import make_task

    recorder = _Recorder(workers)
    evolve(make_task(task, **options), EvolutionConfig(budget=budget), seed=seed, executor=recorder)
    return recorder.calls


def _median_us(values: list[float]) -> float:
    return statistics.median(values) * 1e6


def _trivial(client, n_tasks: int) -> dict[str, float]:
    client.gather(client.map(operator.add, range(50), range(50), pure=False))  # warm up
    workers = client.run(time.process_time)
    start, cpu = time.perf_counter(), time.process_time()
    client.gather(client.map(operator.add, range(n_tasks), range(n_tasks), pure=False))
    pipelined = (time.perf_counter() - start) / n_tasks
    pipelined_cpu = (time.process_time() - cpu) / n_tasks
    after = client.run(time.process_time)
    worker_cpu = sum(after[w] - workers[w] for w in workers if w in after) / n_tasks
    each = []
    for i in range(n_tasks):
        start = time.perf_counter()
        client.submit(operator.add, i, 1, pure=False).result()
        each.append(time.perf_counter() - start)
    return {
        "pipelined_us": pipelined * 1e6,
        "pipelined_cpu_us": pipelined_cpu * 1e6,
        "worker_cpu_us": worker_cpu * 1e6,
        "round_trip_us": _median_us(each),
    }


def _chunks(client, calls: list, repeat: int) -> dict[str, Any]:
    from distributed.protocol.pickle import dumps

    payload = [len(dumps((fn, args, kwargs))) for fn, args, kwargs, _ in calls]
    result = [len(dumps(res)) for *_, res in calls]
    tasks = [a[0] for _, a, _, _ in calls if a]
    for fn, args, kwargs, _ in calls:  # every worker loads the kernels it needs
        client.submit(fn, *args, pure=False, **kwargs).result()
    local, remote, over = [], [], []
    for fn, args, kwargs, _ in calls:
        here, there = [], []
        for _ in range(repeat):
            start = time.perf_counter()
            fn(*args, **kwargs)
            here.append(time.perf_counter() - start)
            start = time.perf_counter()
            client.submit(fn, *args, pure=False, **kwargs).result()
            there.append(time.perf_counter() - start)
        local.append(min(here))
        remote.append(min(there))
        over.append(min(there) - min(here))
    return {
        "count": len(calls),
        "function": f"{calls[0][0].__module__}.{calls[0][0].__qualname__}" if calls else None,
        "compute_us": _median_us(local),
        "round_trip_us": _median_us(remote),
        "overhead_us": _median_us(over),
        "payload_bytes": statistics.median(payload),
        "payload_bytes_max": max(payload),
        "result_bytes": statistics.median(result),
        "result_bytes_max": max(result),
        "task_bytes": len(dumps(tasks[0])) if tasks else 0,
    }


def measure(
    n_tasks: int = 500,
    *,
    workers: int = 2,
    client=None,
    task: str = "crawler",
    budget: int = 1500,
    seed: int = 0,
    repeat: int = 3,
    options: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Dask's time and bytes per task (module docstring), on ``client``'s cluster or, by
    default, on a new ``LocalCluster`` of ``workers`` processes of one thread each (closed
    at the end).  ``n_tasks`` trivial tasks; the chunks of a ``task`` run of ``budget``
    trials (``seed``; ``options`` the task's, by default for the crawler a target of all
    of v*, never reached: the whole budget is spent) split for ``workers`` workers, each
    timed best of ``repeat``."""
    import dask
    import distributed

    if options is None:
        options = {"target": 1.0} if task == "crawler" else {}
    calls = record_chunks(task, budget, seed, workers, **options)
    own = client is None
    cluster = None
    if own:
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = distributed.Client(cluster, set_as_default=False)
    try:
        client.wait_for_workers(1, timeout=60)
        n = sum(client.nthreads().values())
        figures = {
            "workers": n,
            "n_tasks": n_tasks,
            "trivial": _trivial(client, n_tasks),
            "chunk": {
                "task": task,
                "options": options,
                "budget": budget,
                **_chunks(client, calls, repeat),
            },
        }
    finally:
        if own:
            client.close()
            cluster.close()
    figures["load_average"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    figures["versions"] = {
        "python": platform.python_version(),
        "dask": dask.__version__,
        "distributed": distributed.__version__,
    }
    return figures


def table(figures: dict[str, Any]) -> str:
    t, c = figures["trivial"], figures["chunk"]
    return "\n".join(
        [
            f"Dask on {figures['workers']} worker threads, {figures['n_tasks']} trivial tasks, "
            f"{c['count']} {c['task']} chunks (budget {c['budget']}); load average "
            f"{figures['load_average']}",
            "",
            "| | µs per task | bytes to the worker | bytes back |",
            "|---|---|---|---|",
            f"| trivial task, pipelined | {t['pipelined_us']:,.0f} "
            f"(CPU: here {t['pipelined_cpu_us']:,.0f}, workers {t['worker_cpu_us']:,.0f}) | | |",
            f"| trivial task, one round trip | {t['round_trip_us']:,.0f} | | |",
            f"| {c['task']} chunk: compute in process | {c['compute_us']:,.0f} | | |",
            f"| {c['task']} chunk: round trip | {c['round_trip_us']:,.0f} "
            f"| {c['payload_bytes']:,.0f} (max {c['payload_bytes_max']:,}) "
            f"| {c['result_bytes']:,.0f} (max {c['result_bytes_max']:,}) |",
            f"| {c['task']} chunk: overhead | {c['overhead_us']:,.0f} "
            f"| of which the task {c['task_bytes']:,} | |",
        ]
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--tasks", type=int, default=500, help="trivial tasks (default 500)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--task", default="crawler", help="the run whose chunks are sent")
    ap.add_argument("--budget", type=int, default=1500, help="that run's budget")
    args = ap.parse_args(argv)
    figures = measure(args.tasks, workers=args.workers, task=args.task, budget=args.budget)
    print(json.dumps(figures, indent=2) if args.json else table(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
