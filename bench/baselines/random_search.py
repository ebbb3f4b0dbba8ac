"""Random search over the weights of the crawler's initial structure (seed paper, figure 9(a)).

The simplest baseline a reader would try first: every trial draws the six input weights of
the fixed minimal network (one linear neuron per joint reading θ1, θ2 and the touch sensor)
afresh from ``N(0, scale²)`` (``scale`` 2, the crawler's weight scale
``CrawlerTask.weight_scale``; the engine's initial weights are ``N(0, 1²)``, half of it,
``EvolutionConfig.initial_weight_scale``), independently of every earlier trial.  It shows
how much of the task is solved by luck in the space EANT starts from.  Trials are drawn and
simulated in batches of ``batch`` (the counting is per trial, in draw order, so the batch
size changes nothing but speed).  The strategy is
:class:`eantlang.evolution.strategies.RandomSearch`, driven by the engine's loop
(:func:`eantlang.evolution.exploitation.drive`).
"""

from __future__ import annotations

import numpy as np

from eantlang.evolution.exploitation import Problem, drive
from eantlang.evolution.strategies import RandomSearch
from eantlang.tasks.crawler import CrawlerTask

from . import RunRecord, TrialLog, child_rng, initial_structure, input_weight_mask

__all__ = ["run"]

METHOD = "random search"


def run(
    task: CrawlerTask, seed: int, budget: int, *, scale: float = 2.0, batch: int = 200
) -> RunRecord:
    """One seeded run of random search with ``budget`` trials on ``task``."""
    genome = initial_structure(task.inputs, task.outputs)
    problem = Problem(task, genome, input_weight_mask(genome))
    rng = child_rng(seed, 71)
    log = TrialLog(budget, task.target)
    strategy = RandomSearch(np.zeros(problem.x0.size), scale, rng, popsize=batch)
    found = drive(strategy, problem, log)
    # The solver when there is one (a task whose solving needs more than the fitness, such
    # as a held-out test, may have seen a fitter trial that failed it), else the best.
    x = found.solved if found.solved is not None else found.best
    best_w = problem.w0 if x is None else problem.full(x[None, :])[0]
    return log.record(METHOD, seed, genome=_text(genome, best_w))


def _text(genome, weights: np.ndarray) -> str:
    from eantlang.language.printer import dumps

    return dumps([genome.with_weights(weights).replace(name="random_best")])
