"""Generation-wide batches give the same run directory, byte for byte, in this process and
through any executor with any number of workers: process pools of 1, 2 and 3 workers, a
thread pool and Dask's in-process client."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from eantlang.evolution import EvolutionConfig, evolve
from eantlang.tasks.base import Evaluation, Task
from eantlang.tasks.registry import make_task


class SeededSphere(Task):
    """A stochastic task whose trial of row p is seeded by p (as gym's): its batches are
    only split between structures."""

    name = "sphere"
    inputs = ("x", "y")
    outputs = 1

    def evaluate(self, genome, weights, seed):
        w = np.asarray(weights, dtype=np.float64)
        noise = np.random.default_rng(int(seed)).normal(0.0, 0.1, w.shape)
        fitness = -np.sum((w + noise - 0.5) ** 2, axis=1)
        return Evaluation(fitness, fitness > -0.05)


def _files(out):
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if p.is_file()}


def _run(task, config, out, executor=None):
    evolve(task, config, seed=6, out=out, executor=executor)
    return _files(out)


def _executors():
    yield "process-1", lambda: ProcessPoolExecutor(1)
    yield "process-2", lambda: ProcessPoolExecutor(2)
    yield "process-3", lambda: ProcessPoolExecutor(3)
    yield "thread-4", lambda: ThreadPoolExecutor(4)


@pytest.mark.parametrize(
    ("task", "config"),
    [
        (make_task("crawler"), EvolutionConfig(budget=400)),
        (make_task("xor"), EvolutionConfig(budget=300, strategy="cmaes")),
        (SeededSphere(), EvolutionConfig(budget=300)),
    ],
    ids=["crawler-es", "xor-cmaes", "seeded"],
)
def test_every_executor_writes_the_same_files(tmp_path, task, config):
    here = _run(task, config, tmp_path / "here")
    assert "checkpoint.json" in here and "history.csv" in here
    for name, make in _executors():
        with make() as pool:
            assert _run(task, config, tmp_path / name, pool) == here, name


def test_dask_writes_the_same_files(tmp_path):
    distributed = pytest.importorskip("distributed")
    task, config = make_task("crawler"), EvolutionConfig(budget=300)
    here = _run(task, config, tmp_path / "here")
    with distributed.Client(
        processes=False, n_workers=2, threads_per_worker=1, dashboard_address=":0"
    ) as client:
        there = _run(task, config, tmp_path / "dask", client.get_executor())
    assert there == here
