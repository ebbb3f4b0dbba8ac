"""Several runs of a strategy side by side, as one strategy: EANT2's several CMA-ES runs
per structure (Siebel & Sommer §5.2; ``EvolutionConfig.cmaes_runs``).

:meth:`SideBySide.ask` is the batches of every run in run order, :meth:`SideBySide.tell`
hands each run its part of the fitness: a generation of the side-by-side strategy is one
generation of every run, and its trials are counted in that order (run 0's population,
then run 1's, ...) by the one driver, :func:`eantlang.evolution.exploitation.drive` — the
same for any number of workers.  The structure keeps the best candidate of all runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .base import Strategy

__all__ = ["SideBySide"]


class SideBySide(Strategy):
    """The strategies ``runs`` searched side by side (each with its own state; they may
    share one generator: they draw in run order)."""

    name = "side-by-side"

    def __init__(self, runs: Sequence[Strategy]) -> None:
        if not runs:
            raise ValueError("SideBySide: expected at least one run")
        self.runs = list(runs)
        self.popsize = sum(r.popsize for r in self.runs)
        self._starts = np.cumsum([0] + [r.popsize for r in self.runs])

    def ask(self) -> np.ndarray:
        return np.concatenate([r.ask() for r in self.runs])

    def tell(self, fitness: np.ndarray) -> None:
        fitness = np.asarray(fitness, dtype=np.float64)
        for r, a, b in zip(self.runs, self._starts[:-1], self._starts[1:], strict=True):
            r.tell(fitness[a:b])

    def step_sizes(self, row: int) -> np.ndarray | None:
        k = int(np.searchsorted(self._starts, row, side="right")) - 1
        return self.runs[k].step_sizes(row - int(self._starts[k]))

    def stopped(self) -> bool:
        return all(r.stopped() for r in self.runs)

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "runs": [r.to_json() for r in self.runs]}
