"""The worker path batches too: one job per worker and generation, each
running its chunk of structures side by side, with the in-process result bit for bit."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from eantlang.evolution import EvolutionConfig, evolve
from eantlang.evolution.exploitation import Job, exploit
from eantlang.evolution.parallel import Request, run_phases, split, workers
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


def _batch(rows):
    return [
        Request(i, f"g{i}", np.arange(r * 2, dtype=np.float64).reshape(r, 2) + 100 * i, i)
        for i, r in enumerate(rows)
    ]


class _Seeded:
    ignores_seeds = False


class _Deterministic:
    ignores_seeds = True


@pytest.mark.parametrize("task", [_Seeded, _Deterministic])
@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 40])
def test_split_keeps_the_order_and_balances_the_rows(task, n):
    batch = _batch([6, 6, 3, 6, 1])
    parts = split(task, batch, n)
    rows = np.concatenate([w for _, ws, _ in parts for w in ws])
    assert rows.tobytes() == np.concatenate([r.weights for r in batch]).tobytes()
    # every piece carries its structure's genome and seed
    for genomes, ws, seeds in parts:
        for g, w, sd in zip(genomes, ws, seeds, strict=True):
            assert g == f"g{sd}" and (w // 100 == sd).all()
    sizes = [sum(len(w) for w in ws) for _, ws, _ in parts]
    if task.ignores_seeds:  # cut at any row: as many chunks as asked, nearly equal
        assert len(parts) == min(n, 22) and max(sizes) - min(sizes) <= 1
    else:  # a structure's rows stay together
        assert sum(len(genomes) for genomes, _, _ in parts) == len(batch)
        assert len(parts) <= min(n, len(batch))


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
    assert {fn for fn, _ in pool.calls} == {"evaluate_chunk"}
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


def test_a_run_through_workers_sends_one_chunk_per_worker_and_batch():
    task = make_task("crawler", target=1.2)
    config = EvolutionConfig(budget=600)
    here = evolve(task, config, seed=4)
    with Counting(3) as pool:
        there = evolve(task, config, seed=4, executor=pool)
    assert there.history == here.history and there.best == here.best
    batches = here.generations * config.for_task(task).exploitation_generations
    assert len(pool.calls) <= 3 * batches
    assert len(pool.calls) > 2 * here.generations  # the λ × structures rows are split
    assert {fn for fn, _ in pool.calls} == {"evaluate_chunk"}
