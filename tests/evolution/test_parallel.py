"""The worker path batches too: one job per worker and generation, each
running its chunk of structures side by side, with the in-process result bit for bit."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from eantlang.evolution import EvolutionConfig, evolve
from eantlang.evolution.exploitation import Job, exploit
from eantlang.evolution.parallel import chunks, run_phases, workers
from eantlang.evolution.population import initial_state
from eantlang.tasks.registry import make_task


class Counting(ThreadPoolExecutor):
    """A thread pool that counts the jobs submitted to it and what they run."""

    def __init__(self, n):
        super().__init__(n)
        self.calls = []

    def submit(self, fn, /, *args, **kwargs):
        self.calls.append((fn.__name__, len(args[1]) if len(args) > 1 else None))
        return super().submit(fn, *args, **kwargs)


def test_chunks_split_in_order_with_a_live_job_in_each():
    jobs = [None, "a", "b", None, "c", "d", "e", None]
    for n in range(1, 9):
        parts = chunks(jobs, n)
        assert [j for p in parts for j in p] == jobs
        assert len(parts) == min(n, 5)
        assert all(any(j is not None for j in p) for p in parts)
        sizes = [sum(j is not None for j in p) for p in parts]
        assert max(sizes) - min(sizes) <= 1
    assert chunks([None, None], 3) == []
    assert chunks([], 2) == []


def test_workers_reads_the_pool_size():
    with ThreadPoolExecutor(3) as pool:
        assert workers(pool) == 3
    assert workers(object()) == (os.cpu_count() or 1)  # an executor that does not say


def _jobs(task, seed=5, generation=0):
    config = EvolutionConfig(strategy="es").for_task(task)
    pop = initial_state(task, config, seed).population
    sizes = [6, 6, 3, 6, 6][: len(pop)]
    return [
        Job.of(task, sp.genome, sp.sigmas, config, (seed, 1, generation, sp.id), (6, size))
        for sp, size in zip(pop, sizes, strict=False)
    ]


@pytest.mark.parametrize("name", ["crawler", "xor"])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_chunked_phases_are_the_in_process_ones(name, n):
    task = make_task(name)
    jobs = _jobs(task)
    jobs.insert(1, None)
    here = run_phases(task, jobs, None)
    with Counting(n) as pool:
        there = run_phases(task, jobs, pool)
    assert len(pool.calls) == min(n, len(jobs) - 1)
    assert all(fn == "exploit_side_by_side" for fn, _ in pool.calls)
    assert there[1] is None and here[1] is None
    alone = [None if job is None else exploit(job) for job in jobs]
    for a, b, c in zip(here, there, alone, strict=True):
        if a is None:
            continue
        for field in ("weights", "sigmas", "trial_fitness", "trial_solved"):
            x, y, z = getattr(a, field), getattr(b, field), getattr(c, field)
            assert x.tobytes() == y.tobytes() == z.tobytes(), field
        assert a.sizes == b.sizes == c.sizes
        assert np.array_equal(a.fitness, b.fitness, equal_nan=True)


def test_a_run_through_workers_sends_one_job_per_worker_and_generation():
    task = make_task("crawler", target=1.2)
    config = EvolutionConfig(budget=600)
    here = evolve(task, config, seed=4)
    with Counting(2) as pool:
        there = evolve(task, config, seed=4, executor=pool)
    assert there.history == here.history and there.best == here.best
    assert len(pool.calls) <= 2 * here.generations
    assert {fn for fn, _ in pool.calls} == {"exploit_side_by_side"}
