"""The interface of an exploitation strategy: ask for weight vectors, tell their fitness.

evosax's ``ask``/``tell`` (Lange 2022) with eantlang's explicit RNG: a strategy is built
from a start point, its parameters and a ``numpy.random.Generator`` that it alone draws
from; :meth:`Strategy.ask` gives a batch of candidate weight vectors (one per row, over the
*free* weights of a structure, :class:`eantlang.evolution.exploitation.Problem`);
:meth:`Strategy.tell` takes the fitness of that batch (higher is better, NaN the worst).
One loop drives every strategy (:func:`eantlang.evolution.exploitation.drive`): it
evaluates, counts the trials (:class:`eantlang.evolution.trials.Trials`), cuts a batch at
the budget and stops at the first solving trial.

A new strategy is one module of this package defining a subclass with a ``name``, the
dataclass of its ``parameters`` and a :meth:`Strategy.from_config`, listed in
:data:`eantlang.evolution.strategies.REGISTRY`.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

__all__ = ["Config", "Strategy"]

#: The run's parameters: an :class:`eantlang.evolution.config.EvolutionConfig`, of which a
#: strategy reads the fields it needs (the configuration, above, holds each registered
#: strategy's ``parameters``; a strategy imports nothing of it).
Config = Any


class Strategy:
    """A weight optimiser behind ``ask``/``tell``.

    ``name`` is its key in ``EvolutionConfig.strategy``; ``popsize`` the rows of every
    :meth:`ask`.
    """

    name: ClassVar[str]
    #: The dataclass of the strategy's own parameters (fields of ``EvolutionConfig``, made
    #: by :func:`eantlang.evolution.checks.param`): a strategy of the registry has one.
    parameters: ClassVar[type]
    popsize: int

    @classmethod
    def batch_size(cls, config: Config, n: int) -> int:
        """Trials per generation for a structure of ``n`` genes under ``config`` (the
        engine's counting order needs it before any strategy is built)."""
        raise NotImplementedError

    @classmethod
    def from_config(
        cls,
        config: Config,
        x0: np.ndarray,
        sigmas: np.ndarray,
        rng: np.random.Generator,
        *,
        genes: int,
    ) -> Strategy:
        """The strategy of one exploitation phase: start point ``x0`` (the free weights),
        their step sizes ``sigmas``, the job's generator ``rng``, ``genes`` the structure's
        size (all genes, free or not)."""
        raise NotImplementedError

    def ask(self) -> np.ndarray:
        """The next batch of candidates, shape ``(popsize, n)``."""
        raise NotImplementedError

    def tell(self, fitness: np.ndarray) -> None:
        """The fitness of the last :meth:`ask`'s candidates, in order."""
        raise NotImplementedError

    def step_sizes(self, row: int) -> np.ndarray | None:
        """The step sizes that candidate ``row`` of the last :meth:`ask` carries (a
        self-adaptive ES); None for a strategy whose candidates carry none."""
        return None

    def stopped(self) -> bool:
        """True when the strategy has converged or is stuck (a driver may restart it)."""
        return False

    def to_json(self) -> dict[str, Any]:
        """The strategy's state as a JSON-able dict (the generator is the caller's: it
        checkpoints it itself)."""
        raise NotImplementedError

    @classmethod
    def from_json(cls, data: dict[str, Any], rng: np.random.Generator) -> Strategy:
        """The strategy of :meth:`to_json`'s dict, drawing from ``rng``."""
        raise NotImplementedError


def as_matrix(rows: Any, name: str) -> np.ndarray:
    """``rows`` as a float64 matrix (for from_json), or ValueError naming the field."""
    a = np.asarray(rows, dtype=np.float64)
    if a.ndim != 2 or not np.all(np.isfinite(a)):
        raise ValueError(f"strategy state: {name} is not a finite matrix")
    return a
