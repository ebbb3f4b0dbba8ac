"""Random search: every candidate drawn afresh from ``N(x0, scale²)``, independently of
every earlier trial — the baseline that shows how much of a task is solved by luck in the
space a structure starts from (``bench/baselines/random_search.py`` on figure 9(a)).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...evaluation import fpmath_arrays
from .base import Config, Strategy

__all__ = ["RandomSearch"]


class RandomSearch(Strategy):
    """``popsize`` candidates per batch, each ``center + scale · N(0, I)``; learns nothing."""

    name = "random"

    def __init__(
        self, center: np.ndarray, scale: float, rng: np.random.Generator, *, popsize: int
    ) -> None:
        self.center = np.asarray(center, dtype=np.float64)
        self.scale, self.rng, self.popsize = float(scale), rng, popsize

    @classmethod
    def batch_size(cls, config: Config, n: int) -> int:
        return config.lam

    @classmethod
    def from_config(cls, config, x0, sigmas, rng, *, genes):
        return cls(x0, config.initial_weight_scale, rng, popsize=config.lam)

    def ask(self) -> np.ndarray:
        shape = (self.popsize, self.center.size)
        return self.center + fpmath_arrays.normal(self.rng, 0.0, self.scale, shape)

    def tell(self, fitness: np.ndarray) -> None:
        pass

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "center": self.center.tolist(),
            "scale": self.scale,
            "popsize": self.popsize,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any], rng: np.random.Generator) -> RandomSearch:
        return cls(np.asarray(data["center"]), float(data["scale"]), rng, popsize=data["popsize"])
