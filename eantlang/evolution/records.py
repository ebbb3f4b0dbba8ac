"""The records of a run: its structures, its history and its result (seed paper section 2,
figure 7: a population of structures evolving over exploration generations).

- :class:`Species`: one structure of the population with its ES step sizes and fitness;
- :class:`GenerationRecord`: one row of the history, after one exploration generation
  (:data:`HISTORY_FIELDS` are its columns in ``history.csv`` and in checkpoints);
- :class:`Result`: the outcome of a run (``summary.json`` is :meth:`Result.summary`).

JSON has no NaN: :func:`nan_to_none` and :func:`none_to_nan` (of
:mod:`eantlang.evolution.trials`) translate NaN fitness to null and back.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model import Genome, Neuron
from .config import EvolutionConfig
from .trials import nan_to_none, none_to_nan

__all__ = [
    "HISTORY_FIELDS",
    "OLD_HISTORY_FIELDS",
    "GenerationRecord",
    "ProgressScan",
    "Result",
    "Species",
    "nan_to_none",
    "none_to_nan",
]

HISTORY_FIELDS = (
    "generation",
    "interactions",
    "best_fitness",
    "structures",
    "mean_size",
    "best_size",
    "mean_fitness",
    "median_fitness",
    "std_fitness",
    "evaluations",
    "genes",
)

#: The columns of the history before the population's statistics were recorded: a
#: checkpoint of an older run has rows of this length (read with the others unknown).
OLD_HISTORY_FIELDS = HISTORY_FIELDS[:6]


@dataclass(frozen=True, slots=True)
class Species:
    """One structure of the population: ``genome`` (with its best weights), the ES step
    sizes ``sigmas`` (one per gene), ``fitness`` of those weights (NaN before its first
    exploitation), ``born`` (the exploration generation of its first exploitation), a
    run-wide ``id`` from which its jobs' seeds derive and, with ``cmaes_carry``, its
    carried CMA-ES (:class:`~eantlang.evolution.strategies.carried.CarriedCMAES`, None
    before its first phase).  Treated as immutable."""

    id: int
    genome: Genome
    sigmas: np.ndarray
    fitness: float
    born: int
    carried: Any = None


@dataclass(frozen=True, slots=True)
class GenerationRecord:
    """One row of the history: after exploration generation ``generation``.

    ``interactions`` are the trials spent so far, ``best_fitness`` the run's best; the
    population after the generation's exploitation (before exploration replaces part of
    it) has ``structures`` structures of ``genes`` genes in all (``mean_size`` per
    structure, ``best_size`` the best controller's) and the fitness statistics
    ``mean_fitness``, ``median_fitness`` and ``std_fitness`` (population standard
    deviation) over its structures' fitness (those with one: NaN when none has);
    ``evaluations`` counts the trials the generation spent.  A record read from the
    checkpoint of an older run, which recorded none of the last five, has them NaN and
    None (empty fields in ``history.csv``).
    """

    generation: int
    interactions: int
    best_fitness: float
    structures: int
    mean_size: float
    best_size: int
    mean_fitness: float = math.nan
    median_fitness: float = math.nan
    std_fitness: float = math.nan
    evaluations: int | None = None
    genes: int | None = None

    @classmethod
    def of(
        cls,
        generation: int,
        interactions: int,
        best_fitness: float,
        population: Sequence[Species],
        best_size: int,
        evaluations: int,
    ) -> GenerationRecord:
        """The record of a generation whose exploited ``population`` is given (the
        statistics computed exactly: the same bits on every machine)."""
        sizes = [len(sp.genome) for sp in population]
        fitness = [sp.fitness for sp in population if not math.isnan(sp.fitness)]
        mean = median = std = math.nan
        if fitness:
            mean = math.fsum(fitness) / len(fitness)
            median = float(statistics.median(fitness))
            std = math.sqrt(math.fsum((f - mean) ** 2 for f in fitness) / len(fitness))
        return cls(
            generation=generation,
            interactions=interactions,
            best_fitness=best_fitness,
            structures=len(population),
            mean_size=round(math.fsum(sizes) / len(sizes), 6),
            best_size=best_size,
            mean_fitness=mean,
            median_fitness=median,
            std_fitness=std,
            evaluations=evaluations,
            genes=sum(sizes),
        )

    def row(self) -> list[Any]:
        """The record as a list in :data:`HISTORY_FIELDS` order (NaN as None)."""
        return [
            self.generation,
            self.interactions,
            nan_to_none(self.best_fitness),
            self.structures,
            self.mean_size,
            self.best_size,
            nan_to_none(self.mean_fitness),
            nan_to_none(self.median_fitness),
            nan_to_none(self.std_fitness),
            self.evaluations,
            self.genes,
        ]

    @classmethod
    def from_row(cls, row: Sequence[Any]) -> GenerationRecord:
        """The record of a checkpoint's row (:meth:`row`'s list, or an older run's six
        first columns); ValueError or TypeError when it is none."""
        if len(row) not in (len(HISTORY_FIELDS), len(OLD_HISTORY_FIELDS)):
            raise ValueError("a history row has the wrong length")
        ints = [_int(row[k]) for k in (0, 1, 3, 5)]
        new = ()
        if len(row) == len(HISTORY_FIELDS):
            counts = (None if x is None else _int(x) for x in row[9:11])
            new = (*(none_to_nan(x) for x in row[6:9]), *counts)
        return cls(ints[0], ints[1], none_to_nan(row[2]), ints[2], float(row[4]), ints[3], *new)


def _int(x: Any) -> int:
    if type(x) is not int:
        raise TypeError(f"expected an int but got {x!r:.40}")
    return x


@dataclass(frozen=True, slots=True)
class Result:
    """The outcome of a run.  ``interactions`` counts trials until the target was first
    reached, or all trials used when it was not (a ``keep_going`` run's every trial is
    ``spent``); ``best`` is the first controller that
    reached the target, else the best one found; ``history`` has one record per
    exploration generation.  ``wall_time`` (seconds spent by this call, so about 0 for a
    run that had finished before :func:`~eantlang.evolution.resume`) is the one
    measurement: it is written into no file, so that a seed always gives the same files."""

    task: str
    seed: int
    solved: bool
    interactions: int
    best: Genome
    best_fitness: float
    generations: int
    history: tuple[GenerationRecord, ...]
    config: EvolutionConfig
    wall_time: float
    #: The task's held-out test of ``best`` (:meth:`GymTask.test`: ``test_mean``,
    #: ``test_episodes``...), None for tasks without one; ``solved`` then requires it.
    test: dict[str, Any] | None = None
    #: Every interaction spent by a run that went on past its first solving trial
    #: (``keep_going``), when that is more than ``interactions``; None otherwise.
    spent: int | None = None

    def summary(self) -> dict[str, Any]:
        """The content of ``summary.json`` (results only: no wall time)."""
        return {
            "task": self.task,
            "seed": self.seed,
            "solved": self.solved,
            "interactions": self.interactions,
            **({} if self.spent is None else {"interactions_spent": self.spent}),
            "best_fitness": nan_to_none(self.best_fitness),
            "strategy": self.config.strategy,
            "budget": self.config.budget,
            "generations": self.generations,
            "best_size": len(self.best),
            "best_neurons": sum(1 for g in self.best.genes if type(g) is Neuron),
            **(self.test or {}),
        }


class ProgressScan:
    """The reading of a history by :func:`eantlang.evolution.exploration.restart_due`,
    carried from one generation to the next so that each record is read once (a run's cost
    stays linear in its generations): the records read, the last of them, the best level so
    far and the interactions when it was reached.  Not part of a checkpoint: a resumed run
    reads its history once, anew."""

    __slots__ = ("best", "last", "seen", "since")

    def __init__(self) -> None:
        self.seen = 0
        self.last: GenerationRecord | None = None
        self.best = -math.inf
        self.since = 0
