"""Baseline methods the EANT crawler results are compared with (``bench/compare.py``).

The seed paper (Kassahun & Sommer, section 3) compares EANT's 3,520 interactions on the
crawling robot with the 10,000 of GA-IS (Tsuchiya, Kimura & Kobayashi, IAS-8 2004).  This
package holds the methods measured beside EANT here, each a function
``run(task, seed, budget) -> RunRecord`` on a :class:`eantlang.tasks.crawler.CrawlerTask`:

- :mod:`.cmaes_fixed`: CMA-ES (the project's) on the fixed initial structure of figure 9(a);
- :mod:`.neat_crawler`: neat-python on the same task (and on XOR);
- :mod:`.ga_is`: the GA-IS policy of Tsuchiya et al. (section 3 of the seed paper) trained
  by a plain genetic algorithm, without the importance sampling;
- :mod:`.random_search`: random weights for the initial structure, one trial each.

Counting is the task's (``docs/crawler.md``, "What the paper leaves open"): one
trial of N steps is one interaction; a run stops at the first trial whose fitness reaches
``task.target`` (0.8 v* by default), and its ``trials`` is the position of that trial in the
order of evaluation; an unsolved run reports its whole budget.  This module holds what they
share: :class:`RunRecord` and :class:`TrialLog`, the counter every method feeds its batches to
(eantlang's own trial counter); CMA-ES and random search run through the engine's one
evaluate-and-count loop (:func:`eantlang.evolution.exploitation.drive`) with the strategies
of :mod:`eantlang.evolution.strategies`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from eantlang.evolution.exploitation import free_weights
from eantlang.evolution.trials import Trials

__all__ = [
    "BudgetSpent",
    "RunRecord",
    "TrialLog",
    "child_rng",
    "initial_structure",
    "input_weight_mask",
    "thin_curve",
]


@dataclass(frozen=True, slots=True)
class RunRecord:
    """The outcome of one seeded run of one method.

    ``trials``: interactions until the first solving trial (inclusive), or every trial used
    when unsolved; ``best_fitness``: the best trial fitness seen; ``curve``: pairs
    (interactions so far, best fitness so far), one after each batch the method evaluated;
    ``info``: method-specific facts (network size, generations, the best genome's text...).
    """

    method: str
    seed: int
    solved: bool
    trials: int
    best_fitness: float
    curve: list[tuple[int, float]] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """A JSON-able dict (NaN fitness as None)."""
        best = None if math.isnan(self.best_fitness) else float(self.best_fitness)
        return {
            "method": self.method,
            "seed": self.seed,
            "solved": self.solved,
            "trials": self.trials,
            "best_fitness": best,
            "curve": [
                [int(n), None if math.isnan(f) else float(f)] for n, f in thin_curve(self.curve)
            ],
            "info": self.info,
        }


def thin_curve(curve: list[tuple[int, float]]) -> list[tuple[int, float]]:
    """The points of a step curve where its value changes, and its last point: the same
    step function (each value held until the next point) in far fewer points."""
    out: list[tuple[int, float]] = []
    for i, (n, f) in enumerate(curve):
        same = bool(out) and (out[-1][1] == f or (math.isnan(out[-1][1]) and math.isnan(f)))
        if not same or i == len(curve) - 1:
            out.append((n, f))
    return out


class BudgetSpent(Exception):
    """Raised by :meth:`TrialLog.add` when the run must stop: solved or out of budget.
    Methods driven by a foreign loop (neat-python) use it to leave that loop."""


class TrialLog(Trials):
    """Counts the trials of one run in evaluation order and notes the first solving one:
    eantlang's one trial counter (:class:`eantlang.evolution.trials.Trials`) with a budget,
    stopping at the first solving trial, plus the :class:`RunRecord` of the run.

    Feed it each evaluated batch with :meth:`add` (or let
    :func:`eantlang.evolution.exploitation.drive` do it); it truncates a batch to the budget
    left (the trials past the budget are not counted, nor is anything the method learns
    from them), tracks the best fitness and the curve, and says when to stop.
    """

    def __init__(self, budget: int, target: float):
        if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
            raise ValueError(f"TrialLog: expected an int >= 1 but got budget={budget!r}")
        super().__init__(budget, target)

    def add(
        self,
        fitness: np.ndarray,
        solved: np.ndarray | None = None,
        *,
        raise_when_done: bool = False,
    ) -> np.ndarray:
        """Count the trials of a batch of fitness values (in evaluation order); returns the
        counted part (the batch cut at the budget, and after the first solving trial).

        A trial solves the task where ``solved`` is True, or (without ``solved``) where
        its fitness reaches ``target``.  With ``raise_when_done``, raises
        :class:`BudgetSpent` once the run is done.
        """
        f = super().add(fitness, solved)
        if raise_when_done and self.done:
            raise BudgetSpent
        return f

    def record(self, method: str, seed: int, **info: Any) -> RunRecord:
        """The :class:`RunRecord` of the run so far; an unsolved run counts the whole budget
        (``info["used"]`` says how many trials it actually ran)."""
        solved = self.solved_at is not None
        return RunRecord(
            method,
            seed,
            solved,
            self.solved_at if solved else self.budget,  # type: ignore[arg-type]
            self.best_fitness,
            list(self.curve),
            {**info, "used": self.used},
        )


def child_rng(seed: int, *path: int) -> np.random.Generator:
    """An independent generator for one part of a run: ``SeedSequence([seed, *path])``."""
    return np.random.default_rng(np.random.SeedSequence([seed, *path]))


def initial_structure(inputs: tuple[str, ...] = ("theta1", "theta2", "touch"), outputs: int = 2):
    """Figure 9(a): one linear output neuron per joint reading every input
    (:func:`eantlang.operators.minimal`, weights 1.0 as a template); the output neurons' own
    weights only scale the outputs, so the baselines search the input weights."""
    from eantlang.operators import IdSource, minimal

    return minimal(inputs, outputs, ids=IdSource())


def input_weight_mask(genome) -> np.ndarray:
    """True at the genes whose weights a fixed-structure baseline searches (all but the
    output neurons' own weights, which stay 1.0): exploitation's own mask,
    :func:`eantlang.evolution.exploitation.free_weights` with ``optimise_outputs=False``."""
    return free_weights(genome, optimise_outputs=False)
