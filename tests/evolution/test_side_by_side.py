"""Exploitation side by side: every ES generation of all structures in one
``Task.evaluate_all`` call gives the very phases that the structures run one by one give."""

from __future__ import annotations

import numpy as np
import pytest

from eantlang.evolution import EvolutionConfig
from eantlang.evolution.exploitation import Job, exploit
from eantlang.evolution.parallel import exploit_in_lockstep
from eantlang.evolution.population import initial_state
from eantlang.tasks.registry import make_task


class _Counting:
    """A task wrapper that counts evaluate_all calls and the structures in each."""

    def __init__(self, task):
        self.task, self.calls = task, []

    def __getattr__(self, name):
        return getattr(self.task, name)

    def evaluate_all(self, genomes, weights, seeds):
        self.calls.append(len(genomes))
        return self.task.evaluate_all(genomes, weights, seeds)


@pytest.mark.parametrize(
    ("name", "strategy"), [("crawler", "es"), ("crawler", "cmaes"), ("xor", "es")]
)
def test_side_by_side_equals_one_by_one(name, strategy):
    task = make_task(name)
    config = EvolutionConfig(strategy=strategy).for_task(task)
    state = initial_state(task, config, 7)
    jobs = [
        Job.of(task, sp.genome, sp.sigmas, config, (7, 1, 0, sp.id), (6, 6, 4))
        for sp in state.population
    ]
    jobs[1] = None  # a structure the budget leaves no trial
    counting = _Counting(task)
    together = exploit_in_lockstep(counting, jobs)
    alone = [None if job is None else exploit(job) for job in jobs]
    assert together[1] is None and alone[1] is None
    for a, b in zip(together, alone, strict=True):
        if a is None:
            continue
        assert a.sizes == b.sizes
        for field in ("weights", "sigmas", "trial_fitness", "trial_solved"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
        assert a.fitness == b.fitness or (np.isnan(a.fitness) and np.isnan(b.fitness))
    # One call per ES generation, holding every structure still running.
    assert counting.calls[0] == sum(job is not None for job in jobs)
    assert len(counting.calls) <= 3
