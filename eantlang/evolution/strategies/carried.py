"""A CMA-ES that carries on from one exploitation phase of a structure to the next
(``EvolutionConfig.cmaes_carry``).

EANT2 as Siebel & Sommer describe it starts CMA-ES afresh in every phase from the
structure's weights; with ``cmaes_carry`` a structure's CMA-ES continues instead — its
mean, step size, covariance and paths — and a child that copies its parent's structure
continues a copy of its parent's.  Each phase draws its samples from its own job's
generator (:meth:`~.cmaes.CMAES.rebind`), so the result does not depend on the workers.

What a checkpoint keeps is how the state came about: the start point, the step size, the
population and, for every phase, its seed words and the fitness told after each ask (None:
asked but not told).  :meth:`CarriedCMAES.strategy` rebuilds the state from that by
replaying the same asks and tells — no trial runs again — whenever the live object is
missing: after a resume.  The CMA-ES computes the same bits on every CPU, so the replay
equals the run on any machine.  Between this process and its workers the live object travels
as it is (pickled in memory, never read from a file), so a worker does not replay.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from .. import seeding
from ..trials import nan_to_none, none_to_nan
from .base import Strategy
from .cmaes import CMAES

__all__ = ["CarriedCMAES"]


class CarriedCMAES:
    """The carried CMA-ES of one structure: its start, its log of phases and (in memory,
    pickled as it is to a worker) the live CMA-ES."""

    def __init__(
        self,
        x0: np.ndarray,
        sigma0: float,
        popsize: int,
        phases: list[tuple[tuple[int, ...], list[list[float] | None]]] | None = None,
    ) -> None:
        self.x0 = np.array(x0, dtype=np.float64)
        self.sigma0, self.popsize = float(sigma0), int(popsize)
        #: Per phase: its seed words and the fitness told after each ask (None: untold).
        self.phases = [] if phases is None else phases
        self._es: CMAES | None = None

    @property
    def size(self) -> int:
        """The number of weights it searches."""
        return int(self.x0.size)

    def copy(self) -> CarriedCMAES:
        """An independent copy (a child's), the live CMA-ES included."""
        other = CarriedCMAES(self.x0, self.sigma0, self.popsize, copy.deepcopy(self.phases))
        other._es = copy.deepcopy(self._es)
        return other

    def _new(self, rng: np.random.Generator) -> CMAES:
        return CMAES(self.x0, self.sigma0, rng, popsize=self.popsize)

    def _replay(self) -> CMAES | None:
        es = None
        for seed, told in self.phases:
            rng = seeding.generator(seed, 0)
            if es is None:
                es = self._new(rng)
            else:
                es.rebind(rng)
            for fitness in told:
                es.ask()
                if fitness is not None:
                    es.tell(np.array(fitness))
        return es

    def strategy(self, seed: tuple[int, ...], rng: np.random.Generator) -> Strategy:
        """The CMA-ES of the phase with seed words ``seed`` and generator ``rng`` (the
        phase's own): the carried one pointed at ``rng``, or a new one from ``x0`` in the
        first phase; its asks and tells are logged."""
        if self._es is None and self.phases:
            self._es = self._replay()
        if self._es is None:
            self._es = self._new(rng)
        else:
            self._es.rebind(rng)
        told: list[list[float] | None] = []
        self.phases.append((tuple(int(s) for s in seed), told))
        return _Logged(self._es, told)

    def to_json(self) -> dict[str, Any]:
        return {
            "x0": self.x0.tolist(),
            "sigma0": self.sigma0,
            "popsize": self.popsize,
            "phases": [
                {
                    "seed": list(seed),
                    "told": [None if f is None else [nan_to_none(x) for x in f] for f in told],
                }
                for seed, told in self.phases
            ],
        }

    @classmethod
    def from_json(cls, data: Any) -> CarriedCMAES:
        """The state of :meth:`to_json` (ValueError on a malformed document)."""
        if not isinstance(data, dict) or set(data) != {"x0", "sigma0", "popsize", "phases"}:
            raise ValueError("carried CMA-ES: expected x0, sigma0, popsize and phases")
        x0 = np.array(_numbers(data["x0"], "x0"), dtype=np.float64)  # null: NaN, refused
        sigma0, popsize = data["sigma0"], data["popsize"]
        if isinstance(sigma0, bool) or not isinstance(sigma0, (int, float)) or not sigma0 > 0:
            raise ValueError("carried CMA-ES: sigma0 is not a number > 0")
        if type(popsize) is not int or popsize < 2 or x0.size < 1 or not np.isfinite(x0).all():
            raise ValueError("carried CMA-ES: bad popsize or start point")
        if not isinstance(data["phases"], list):
            raise ValueError("carried CMA-ES: phases is not a list")
        phases = []
        for item in data["phases"]:
            if not isinstance(item, dict) or set(item) != {"seed", "told"}:
                raise ValueError("carried CMA-ES: a phase needs its seed and told values")
            seed = item["seed"]
            if not isinstance(seed, list) or not all(type(s) is int and s >= 0 for s in seed):
                raise ValueError("carried CMA-ES: a phase's seed is not a list of ints >= 0")
            if not isinstance(item["told"], list):
                raise ValueError("carried CMA-ES: a phase's told values are not a list")
            told = [None if f is None else _numbers(f, "told", popsize) for f in item["told"]]
            phases.append((tuple(seed), told))
        return cls(x0, float(sigma0), popsize, phases)


def _numbers(values: Any, name: str, size: int | None = None) -> list[float]:
    """A JSON list of numbers (null: NaN) as floats (ValueError if it is not)."""
    if not isinstance(values, list) or (size is not None and len(values) != size):
        raise ValueError(f"carried CMA-ES: {name} is not a list of the right length")
    try:
        return [none_to_nan(v) for v in values]
    except TypeError as exc:
        raise ValueError(f"carried CMA-ES: {name}: {exc}") from None


class _Logged(Strategy):
    """A CMA-ES whose asks and tells are appended to ``told``."""

    name = "cmaes"

    def __init__(self, es: CMAES, told: list[list[float] | None]) -> None:
        self.es, self.told, self.popsize = es, told, es.popsize

    def ask(self) -> np.ndarray:
        x = self.es.ask()
        self.told.append(None)
        return x

    def tell(self, fitness: np.ndarray) -> None:
        f = np.asarray(fitness, dtype=np.float64)
        self.es.tell(f)
        self.told[-1] = f.tolist()

    def to_json(self) -> dict[str, Any]:
        return self.es.to_json()
