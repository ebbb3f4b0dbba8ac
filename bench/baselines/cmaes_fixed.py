"""CMA-ES on the fixed initial structure of the crawler (seed paper, figure 9(a)).

What a user would pick instead of neuroevolution: keep the network of figure 9(a) (one
linear neuron per joint reading θ1, θ2 and the touch sensor) and optimise its six input
weights with CMA-ES (the project's, :class:`eantlang.evolution.strategies.CMAES`), default
population ``4 + ⌊3 ln n⌋`` = 9 for n = 6.  Every evaluated candidate is one trial; the run
stops at the first trial that reaches the target.  When the CMA-ES meets a stop criterion
(converged or stuck) the search restarts from fresh random weights with the same settings,
so the budget is always spent; the number of restarts is recorded.

Settings: start point ``N(0, 2²)`` per weight (2 is the crawler's weight scale,
``CrawlerTask.weight_scale``; the engine's initial weights are ``N(0, 1²)``, half of it,
``EvolutionConfig.initial_weight_scale``), initial step size ``sigma0`` = 1, the best of
0.5, 1, 2 and 4 on seeds 1000..1007
(``python -m bench.baselines.tune --method cmaes``: means of 7,626, 4,863, 8,054 and 7,219
trials to learn, measured with the ``cma`` package that the project used before its own
CMA-ES).  The start points and the samples are drawn from the run's own
``numpy.random.Generator`` through :mod:`eantlang.evaluation.fpmath` (the same numbers on
every CPU).  The strategy is the engine's :class:`~eantlang.evolution.strategies.CMAES`
(with its stop criteria on), driven by the engine's loop
(:func:`eantlang.evolution.exploitation.drive`).
"""

from __future__ import annotations

import numpy as np

from eantlang.evaluation import fpmath_arrays
from eantlang.evolution.exploitation import Problem, drive
from eantlang.evolution.strategies import CMAES
from eantlang.evolution.strategies.cmaes import default_popsize
from eantlang.tasks.crawler import CrawlerTask

from . import RunRecord, TrialLog, child_rng, initial_structure, input_weight_mask

__all__ = ["run"]

METHOD = "CMA-ES (fixed net)"


def run(
    task: CrawlerTask,
    seed: int,
    budget: int,
    *,
    sigma0: float = 1.0,
    scale: float = 2.0,
    popsize_factor: float = 1.0,
) -> RunRecord:
    """One seeded run of CMA-ES with ``budget`` trials on ``task``, population
    ``popsize_factor`` times the default ``4 + ⌊3 ln n⌋`` (rounded)."""
    genome = initial_structure(task.inputs, task.outputs)
    problem = Problem(task, genome, input_weight_mask(genome))
    n = problem.x0.size
    popsize = max(2, round(popsize_factor * default_popsize(n)))
    rng = child_rng(seed, 72)
    log = TrialLog(budget, task.target)
    best_w = problem.w0
    restarts = 0
    while not log.done:
        x0 = fpmath_arrays.normal(rng, 0.0, scale, n)
        strategy = CMAES(x0, sigma0, rng, popsize=popsize, stopping=True)
        found = drive(strategy, problem, log)
        if found.solved is not None:  # the solver: the network the run ends with
            best_w = problem.full(found.solved[None, :])[0]
        elif found.best is not None:
            best_w = problem.full(found.best[None, :])[0]
        if not log.done:
            restarts += 1
    return log.record(
        METHOD,
        seed,
        restarts=restarts,
        popsize=popsize,
        genome=_text(genome, best_w),
    )


def _text(genome, weights: np.ndarray) -> str:
    from eantlang.language.printer import dumps

    return dumps([genome.with_weights(weights).replace(name="cmaes_best")])
