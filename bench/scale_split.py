"""Where a Gymnasium run's parallel time goes: each batch in process and split over a pool.

::

    .venv/bin/python bench/scale_split.py --json                    # Swimmer-v5, small
    .venv/bin/python bench/scale_split.py --env CartPole-v1 --workers 2 --json

The run is ``bench/scale.py``'s (the same environment, size and seed, the target out of
reach), driven by ask/tell (:class:`eantlang.EANT`).  Every batch (one ES generation of
every structure) is evaluated four ways, after a warm-up run of each executor:

1. ``whole_in_process_s``: the whole batch in this process (one ``Task.evaluate_all``:
   what ``--workers 1`` does);
2. ``chunks_in_process_s``: the chunks of :func:`eantlang.evolution.parallel.split` for
   ``workers``, one after another in this process (what splitting costs without a pool);
3. ``chunks_alone_in_pool_s``: each chunk in the pool, one at a time (the worker's
   compute time, as the worker measures it);
4. the chunks at once in the pool, as the engine submits them: ``at_once_sum_s`` the
   workers' compute times added up, ``at_once_slowest_s`` the slowest chunk's per batch,
   ``at_once_wall_s`` the client's wall time from the first submission to the last result
   (the barrier), of which ``submit_s`` submitting.

Also: the batches, their structures and chunks, ``largest_chunk_share`` (the largest
chunk's rows over the batch's, over all batches: 1/workers when even), the pickled bytes
of a batch's chunks, ``engine_s`` the client's time in ask/tell (the ES, counting,
exploration) and the load average.  If ``at_once_sum_s`` is well above
``chunks_alone_in_pool_s``, the workers share their cores with other work.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench.scale import SIZES, _task, warm_up  # noqa: E402
from eantlang.evolution import EANT, EvolutionConfig  # noqa: E402
from eantlang.evolution.parallel import evaluate_chunk, split  # noqa: E402


def timed_chunk(task, genomes, weights, seeds) -> float:
    """The seconds :func:`evaluate_chunk` takes on these arguments (run in a worker)."""
    start = time.perf_counter()
    evaluate_chunk(task, genomes, weights, seeds)
    return time.perf_counter() - start


def measure(env_id: str = "Swimmer-v5", size: str = "small", workers: int = 2) -> dict[str, Any]:
    """The figures of the module docstring for one run of ``env_id``."""
    budget, steps = SIZES[size][env_id]
    task = _task(env_id, steps, "sync")
    sums = dict.fromkeys(
        (
            "whole_in_process_s",
            "chunks_in_process_s",
            "chunks_alone_in_pool_s",
            "at_once_sum_s",
            "at_once_slowest_s",
            "at_once_wall_s",
            "submit_s",
            "engine_s",
        ),
        0.0,
    )
    structures, chunks, largest, rows, nbytes = [], [], 0, 0, []
    load_before = os.getloadavg()
    with ProcessPoolExecutor(workers) as pool:
        warm_up(env_id, steps, None)
        warm_up(env_id, steps, pool)
        eant = EANT(task, EvolutionConfig(budget=budget), seed=0)
        while True:
            start = time.perf_counter()
            batch = eant.ask_batch()
            sums["engine_s"] += time.perf_counter() - start
            if not batch:
                break
            parts = split(task, batch, workers)
            structures.append(len(batch))
            chunks.append(len(parts))
            sizes = [sum(len(w) for w in p[1]) for p in parts]
            largest, rows = largest + max(sizes), rows + sum(sizes)
            nbytes.append(sum(len(pickle.dumps((timed_chunk, task, *p))) for p in parts))
            start = time.perf_counter()
            answer = evaluate_chunk(
                task,
                [r.genome for r in batch],
                [r.weights for r in batch],
                [r.seed for r in batch],
            )
            sums["whole_in_process_s"] += time.perf_counter() - start
            sums["chunks_in_process_s"] += sum(timed_chunk(task, *p) for p in parts)
            sums["chunks_alone_in_pool_s"] += sum(
                pool.submit(timed_chunk, task, *p).result() for p in parts
            )
            start = time.perf_counter()
            futures = [pool.submit(timed_chunk, task, *p) for p in parts]
            submitted = time.perf_counter()
            times = [f.result() for f in futures]
            sums["at_once_wall_s"] += time.perf_counter() - start
            sums["submit_s"] += submitted - start
            sums["at_once_sum_s"] += sum(times)
            sums["at_once_slowest_s"] += max(times)
            start = time.perf_counter()
            eant.tell(*answer)
            sums["engine_s"] += time.perf_counter() - start
    return {
        "env": env_id,
        "size": size,
        "workers": workers,
        "batches": len(chunks),
        "generations": eant.state.generation,
        "structures_per_batch": {k: structures.count(k) for k in sorted(set(structures))},
        "chunks_per_batch": {k: chunks.count(k) for k in sorted(set(chunks))},
        "largest_chunk_share": round(largest / rows, 3) if rows else None,
        "bytes_per_batch_max": max(nbytes, default=0),
        **{k: round(v, 3) for k, v in sums.items()},
        "load_average_before": " ".join(f"{x:.2f}" for x in load_before),
        "load_average_after": " ".join(f"{x:.2f}" for x in os.getloadavg()),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", choices=sorted(SIZES["small"]), default="Swimmer-v5")
    ap.add_argument("--size", choices=sorted(SIZES), default="small", help="default small")
    ap.add_argument("--workers", type=int, default=2, help="default 2")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args(argv)
    figures = measure(args.env, args.size, args.workers)
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        for k, v in figures.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
