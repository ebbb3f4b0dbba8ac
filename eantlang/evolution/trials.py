"""The one trial counter: trials in evaluation order, the best one, the first that solved.

Seed paper section 3 counts *interactions with the environment*: every trial is one.  Every
loop that spends trials — one structure's exploitation phase, the engine's merge of the
phases of a generation in the counting order, the baselines of ``bench/baselines`` — feeds
its batches, in evaluation order, to a :class:`Trials`.  It cuts a batch at the budget (the
trials past it are not counted, nor is anything learned from them) and, when
``stop_at_solved``, after the first trial that solves the task; it keeps the best fitness
(NaN is the worst; the first of equal values wins), the index of the first solving trial,
every counted batch and a curve of (trials so far, best so far).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["Trials", "nan_to_none", "none_to_nan", "rank"]


def nan_to_none(x: float) -> float | None:
    """JSON has no NaN: NaN becomes null."""
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else float(x)


def none_to_nan(x: Any) -> float:
    """The inverse of :func:`nan_to_none` (checks the type)."""
    if x is None:
        return math.nan
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise TypeError(f"expected a number or null but got {x!r}")
    return float(x)


def rank(fitness: np.ndarray) -> np.ndarray:
    """Indices of ``fitness`` best first; NaN is the worst; ties keep their order."""
    key = np.where(np.isnan(fitness), -np.inf, fitness)
    return np.argsort(-key, kind="stable")


class Trials:
    """Counts trials in evaluation order.

    - ``budget``: trials allowed (None: no limit; the caller schedules its own budget);
    - ``target``: where a batch comes without a ``solved`` mask, a trial solves when its
      fitness reaches ``target`` (None: only an explicit mask solves);
    - ``stop_at_solved``: count nothing after the first solving trial (a run ends there);
      False counts the rest of its batch too (an exploitation phase ends after the
      generation that solved, and keeps that whole generation's best).

    After :meth:`add`: ``used`` (trials counted), ``solved_at`` (the count up to and
    including the first solving trial, or None), ``best_fitness``/``best_index`` (the best
    trial and its 0-based position), ``batches`` (the counted fitness and solved arrays) and
    ``curve`` (``(used, best_fitness)`` after each batch).
    """

    def __init__(
        self,
        budget: int | None = None,
        target: float | None = None,
        *,
        stop_at_solved: bool = True,
    ) -> None:
        if budget is not None and (isinstance(budget, bool) or not isinstance(budget, int)):
            raise ValueError(f"Trials: expected an int >= 1 but got budget={budget!r}")
        if budget is not None and budget < 1:
            raise ValueError(f"Trials: expected an int >= 1 but got budget={budget!r}")
        self.budget = budget
        self.target = None if target is None else float(target)
        self.stop_at_solved = stop_at_solved
        self.used = 0
        self.solved_at: int | None = None
        self.best_fitness = math.nan
        self.best_index: int | None = None
        self.batches: list[tuple[np.ndarray, np.ndarray]] = []
        self.curve: list[tuple[int, float]] = []

    @property
    def left(self) -> int | float:
        """Trials still allowed (``math.inf`` without a budget)."""
        return math.inf if self.budget is None else self.budget - self.used

    @property
    def done(self) -> bool:
        """True once a trial solved the task (with ``stop_at_solved``) or the budget is
        spent."""
        return (self.stop_at_solved and self.solved_at is not None) or self.left <= 0

    def add(self, fitness: np.ndarray, solved: np.ndarray | None = None) -> np.ndarray:
        """Count a batch of trials (in evaluation order); returns the counted part of
        ``fitness`` (cut at the budget and, with ``stop_at_solved``, after the first
        solving trial).  Nothing is counted once :attr:`done`."""
        f = np.asarray(fitness, dtype=np.float64).reshape(-1)
        if self.done:
            return f[:0]
        if self.budget is not None:
            f = f[: max(int(self.left), 0)]
        if solved is None:
            hit = f >= self.target if self.target is not None else np.zeros(f.size, dtype=bool)
        else:
            hit = np.asarray(solved, dtype=bool).reshape(-1)[: f.size]
        hits = np.flatnonzero(hit)
        if hits.size and self.stop_at_solved:
            f, hit = f[: hits[0] + 1], hit[: hits[0] + 1]
        if f.size:
            k = int(rank(f)[0])
            if not math.isnan(f[k]) and (math.isnan(self.best_fitness) or f[k] > self.best_fitness):
                self.best_fitness = float(f[k])
                self.best_index = self.used + k
            if hits.size and self.solved_at is None:
                self.solved_at = self.used + int(hits[0]) + 1
            self.used += f.size
            self.batches.append((f, hit))
            self.curve.append((self.used, self.best_fitness))
        return f

    def fitness(self) -> np.ndarray:
        """Every counted trial's fitness, in order."""
        return np.concatenate([f for f, _ in self.batches]) if self.batches else np.zeros(0)

    def solved(self) -> np.ndarray:
        """Every counted trial's solved flag, in order."""
        if not self.batches:
            return np.zeros(0, dtype=bool)
        return np.concatenate([s for _, s in self.batches])

    def sizes(self) -> tuple[int, ...]:
        """The number of trials counted from each batch."""
        return tuple(int(f.size) for f, _ in self.batches)
