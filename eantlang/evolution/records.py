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
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model import Genome, Neuron
from .config import EvolutionConfig
from .trials import nan_to_none, none_to_nan

__all__ = [
    "HISTORY_FIELDS",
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
)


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
    """One row of the history: after exploration generation ``generation``."""

    generation: int
    interactions: int
    best_fitness: float
    structures: int
    mean_size: float
    best_size: int

    def row(self) -> list[Any]:
        """The record as a list in :data:`HISTORY_FIELDS` order (NaN as None)."""
        return [
            self.generation,
            self.interactions,
            nan_to_none(self.best_fitness),
            self.structures,
            self.mean_size,
            self.best_size,
        ]


@dataclass(frozen=True, slots=True)
class Result:
    """The outcome of a run.  ``interactions`` counts trials until the target was first
    reached, or all trials used when it was not; ``best`` is the first controller that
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

    def summary(self) -> dict[str, Any]:
        """The content of ``summary.json`` (results only: no wall time)."""
        return {
            "task": self.task,
            "seed": self.seed,
            "solved": self.solved,
            "interactions": self.interactions,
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
