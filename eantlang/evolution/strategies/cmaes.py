"""CMA-ES (Hansen & Ostermeier 2001) through the ``cma`` package: EANT2's exploitation
(Siebel & Sommer 2007, §5.2).

The engine starts CMA-ES afresh in every exploitation phase from the structure's current
weights, population ``4 + ⌊3 ln n⌋`` (``EvolutionConfig.cmaes_lambda``), with every stop
criterion off (the engine's schedule ends a phase).  Its normal samples come from the
job's own ``numpy.random.Generator`` (``cma``'s ``randn`` option; ``seed = nan`` leaves
``np.random`` alone), so the result is the same bit for bit in threads, processes and any
number of workers.  ``cma`` minimises: fitness is negated, and NaN (a broken controller)
becomes the worst finite value less one.

``cma`` refuses one-dimensional problems: for n < 2, :class:`CMAES.from_config` gives the
natural reduction, a (1,λ)-ES step around the best point so far (:class:`_OnePoint`).

State (:meth:`CMAES.to_json`): the mean and the global step size — a restart point, which is
what the engine carries between phases; the covariance matrix is not kept.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from ..trials import rank
from .base import Config, Strategy
from .side_by_side import SideBySide

__all__ = ["CMAES", "Normals"]

#: ``cma`` options that turn off every stop criterion and all output.
_ENDLESS = {
    "maxiter": np.inf,
    "tolfun": 0,
    "tolfunhist": 0,
    "tolx": 0,
    "tolflatfitness": np.inf,
    "tolstagnation": np.inf,
}


class Normals:
    """``cma``'s ``randn`` option: ``(k, m)`` standard normal numbers from ``rng`` (a class,
    not a closure, so that a CMA-ES pickles and can be pointed at another generator)."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def __call__(self, k: int, m: int) -> np.ndarray:
        return self.rng.standard_normal((k, m))


class CMAES(Strategy):
    """CMA-ES from ``x0`` with step size ``sigma0``; ``popsize`` None for cma's default
    ``4 + ⌊3 ln n⌋``; ``stopping``: keep cma's stop criteria (:meth:`stopped`), else none."""

    name = "cmaes"

    def __init__(
        self,
        x0: np.ndarray,
        sigma0: float,
        rng: np.random.Generator,
        *,
        popsize: int | None = None,
        stopping: bool = False,
    ) -> None:
        import cma

        self.rng, self.sigma0, self.stopping = rng, float(sigma0), stopping
        self._normals = Normals(rng)
        opts: dict[str, Any] = {} if popsize is None else {"popsize": popsize}
        opts.update(
            {
                "seed": np.nan,  # "do nothing": sampling uses the generator below
                "randn": self._normals,
                "verbose": -9,
                "verb_log": 0,
                "verb_disp": 0,
                "verb_filenameprefix": "",
            }
        )
        if not stopping:
            opts.update(_ENDLESS)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es = cma.CMAEvolutionStrategy(
                np.asarray(x0, dtype=np.float64).tolist(), self.sigma0, opts
            )
        self.popsize = int(self.es.popsize)
        self._x: np.ndarray | None = None

    def rebind(self, rng: np.random.Generator) -> None:
        """Draw the samples from ``rng`` from now on (a carried CMA-ES' next phase)."""
        self.rng = self._normals.rng = rng

    @classmethod
    def batch_size(cls, config: Config, n: int) -> int:
        return config.cmaes_runs * config.cmaes_lambda(n)

    @classmethod
    def from_config(cls, config, x0, sigmas, rng, *, genes):
        """One CMA-ES from ``x0``; with ``config.cmaes_runs`` k > 1 (EANT2's several runs
        per structure), k side by side (:class:`~.side_by_side.SideBySide`): the first from
        ``x0``, the others from ``x0 + N(0, cmaes_sigma0²)`` (drawn from ``rng`` first, in
        run order)."""
        lam = config.cmaes_lambda(genes)
        x0 = np.asarray(x0, dtype=np.float64)
        starts = [x0]
        starts += [
            x0 + config.cmaes_sigma0 * rng.standard_normal(x0.size)
            for _ in range(config.cmaes_runs - 1)
        ]
        if x0.size < 2:
            runs: list[Strategy] = [
                _OnePoint(x, config.cmaes_sigma0, rng, popsize=lam) for x in starts
            ]
        else:
            runs = [cls(x, config.cmaes_sigma0, rng, popsize=lam) for x in starts]
        return runs[0] if len(runs) == 1 else SideBySide(runs)

    def ask(self) -> np.ndarray:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._x = np.asarray(self.es.ask(), dtype=np.float64)
        return self._x

    def tell(self, fitness: np.ndarray) -> None:
        assert self._x is not None, "tell() before ask()"
        fitness = np.asarray(fitness, dtype=np.float64)
        finite = fitness[np.isfinite(fitness)]
        worst = float(finite.min()) - 1.0 if finite.size else 0.0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es.tell(list(self._x), list(-np.where(np.isfinite(fitness), fitness, worst)))

    def stopped(self) -> bool:
        return self.stopping and bool(self.es.stop())

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "mean": np.asarray(self.es.mean, dtype=np.float64).tolist(),
            "sigma": float(self.es.sigma),
            "popsize": self.popsize,
            "stopping": self.stopping,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any], rng: np.random.Generator) -> CMAES:
        sigma = float(data["sigma"])
        if not math.isfinite(sigma) or sigma <= 0:
            raise ValueError("strategy state: sigma is not a finite number > 0")
        return cls(
            np.asarray(data["mean"], dtype=np.float64),
            sigma,
            rng,
            popsize=int(data["popsize"]),
            stopping=bool(data["stopping"]),
        )


class _OnePoint(Strategy):
    """The (1,λ)-ES that stands in for CMA-ES on fewer than two weights: λ normal steps
    of size ``sigma0`` around the best point seen so far (NaN the worst, the first of equal
    values, strict improvement)."""

    name = "cmaes"

    def __init__(self, x0: np.ndarray, sigma0: float, rng: np.random.Generator, *, popsize: int):
        self.best = np.asarray(x0, dtype=np.float64)
        self.best_fitness = math.nan
        self.sigma0, self.rng, self.popsize = float(sigma0), rng, popsize
        self._x: np.ndarray | None = None

    def ask(self) -> np.ndarray:
        self._x = self.best[None, :] + self.sigma0 * self.rng.standard_normal(
            (self.popsize, self.best.size)
        )
        return self._x

    def tell(self, fitness: np.ndarray) -> None:
        assert self._x is not None, "tell() before ask()"
        f = np.asarray(fitness, dtype=np.float64)
        i = int(rank(f)[0])
        if not math.isnan(f[i]) and (math.isnan(self.best_fitness) or f[i] > self.best_fitness):
            self.best, self.best_fitness = self._x[i].copy(), float(f[i])

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "mean": self.best.tolist(), "sigma": self.sigma0}
