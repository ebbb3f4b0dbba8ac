"""The self-adaptive (µ,λ)-ES of EANT (Kassahun's thesis §5.3.4; Schwefel's uncorrelated
self-adaptation).

Each generation recombines the µ parents' weights (``"intermediate"``: their mean;
``"discrete"``: each weight from a random parent; ``"none"``: one random parent), their
step sizes intermediately, then applies :func:`eantlang.operators.self_adaptive_mutation`
to λ offspring; the best µ offspring become the parents (comma selection).  The parents'
weights and step sizes are the state a structure carries from one exploitation phase to the
next (the best candidate's step sizes, :meth:`SelfAdaptiveES.step_sizes`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...limits import MAX_STEP_SIZE
from ..checks import STEP_BOUND, Int, Number, OneOf, check_fields, fail, param
from ..trials import rank
from .base import Config, Strategy, as_matrix

__all__ = ["ESParameters", "SelfAdaptiveES"]

#: How the parents' weights are recombined (step sizes: always intermediately).
RECOMBINATIONS: tuple[str, ...] = ("intermediate", "discrete", "none")


@dataclass(frozen=True, slots=True)
class ESParameters:
    """The self-adaptive (µ,λ)-ES' parameters (thesis §5.3.4), fields of ``EvolutionConfig``.

    - ``mu``, ``lam``: parents and offspring per structure and generation (µ <= λ).
    - ``recombination``: of the parents' weights, ``"intermediate"`` (their mean),
      ``"discrete"`` (each weight from a random parent) or ``"none"`` (one random parent);
      step sizes are always recombined intermediately.
    - ``sigma0``: initial step size of every weight (None: half the task's weight scale);
      ``eps0``: the floor of step sizes.
    """

    mu: int = param(2, Int(1))
    lam: int = param(6, Int(1), generation=True)
    recombination: str = param("intermediate", OneOf(RECOMBINATIONS))
    sigma0: float | None = param(
        None, Number(high=MAX_STEP_SIZE, why=STEP_BOUND), scale=0.5
    )
    eps0: float = param(1e-3, Number())

    def __post_init__(self) -> None:
        check_fields(self)
        if self.mu > self.lam:
            raise fail(
                f"a (µ,λ)-ES needs mu <= lam but got mu={self.mu!r}, lam={self.lam!r}"
            )


class SelfAdaptiveES(Strategy):
    """(µ,λ)-ES with one step size per weight, started from µ copies of ``x0`` with step
    sizes ``sigmas``."""

    name = "es"
    parameters = ESParameters

    def __init__(
        self,
        x0: np.ndarray,
        sigmas: np.ndarray,
        rng: np.random.Generator,
        *,
        mu: int,
        lam: int,
        recombination: str = "intermediate",
        eps0: float = 1e-3,
    ) -> None:
        self.mu, self.lam, self.popsize = mu, lam, lam
        self.recombination, self.eps0, self.rng = recombination, eps0, rng
        self.parents_w = np.repeat(np.asarray(x0, dtype=np.float64)[None, :], mu, axis=0)
        self.parents_s = np.repeat(np.asarray(sigmas, dtype=np.float64)[None, :], mu, axis=0)
        self._w: np.ndarray | None = None
        self._s: np.ndarray | None = None

    @classmethod
    def batch_size(cls, config: Config, n: int) -> int:
        return config.lam

    @classmethod
    def from_config(cls, config, x0, sigmas, rng, *, genes):
        return cls(
            x0,
            sigmas,
            rng,
            mu=config.mu,
            lam=config.lam,
            recombination=config.recombination,
            eps0=config.eps0,
        )

    def ask(self) -> np.ndarray:
        from ...operators import recombine_discrete, recombine_intermediate, self_adaptive_mutation

        lam, mu, rng = self.lam, self.mu, self.rng
        if self.recombination == "intermediate":
            mean = recombine_intermediate(self.parents_w)
            w = np.repeat(mean[None, :], lam, axis=0)
        elif self.recombination == "discrete":
            w = np.stack([recombine_discrete(self.parents_w, rng) for _ in range(lam)])
        else:
            w = self.parents_w[rng.integers(0, mu, size=lam)]
        s = np.repeat(recombine_intermediate(self.parents_s)[None, :], lam, axis=0)
        self._w, self._s = self_adaptive_mutation(w, s, rng, eps0=self.eps0)
        return self._w

    def tell(self, fitness: np.ndarray) -> None:
        assert self._w is not None and self._s is not None, "tell() before ask()"
        best = rank(np.asarray(fitness, dtype=np.float64))[: self.mu]
        self.parents_w, self.parents_s = self._w[best], self._s[best]

    def step_sizes(self, row: int) -> np.ndarray | None:
        return None if self._s is None else self._s[row]

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "mu": self.mu,
            "lam": self.lam,
            "recombination": self.recombination,
            "eps0": self.eps0,
            "parents_w": self.parents_w.tolist(),
            "parents_s": self.parents_s.tolist(),
        }

    @classmethod
    def from_json(cls, data: dict[str, Any], rng: np.random.Generator) -> SelfAdaptiveES:
        w = as_matrix(data["parents_w"], "parents_w")
        s = as_matrix(data["parents_s"], "parents_s")
        if w.shape != s.shape or w.shape[0] != data["mu"] or not np.all(s > 0):
            raise ValueError("strategy state: parents do not fit mu and their step sizes")
        es = cls(
            w[0],
            s[0],
            rng,
            mu=int(data["mu"]),
            lam=int(data["lam"]),
            recombination=str(data["recombination"]),
            eps0=float(data["eps0"]),
        )
        es.parents_w, es.parents_s = w, s
        return es
