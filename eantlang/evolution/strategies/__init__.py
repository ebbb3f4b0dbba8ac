"""Exploitation strategies behind one ask/tell interface (:class:`Strategy`), one module
each, as evosax keeps them:

- :mod:`~eantlang.evolution.strategies.es`: the self-adaptive (µ,λ)-ES of EANT (thesis
  §5.3.4), ``"es"``;
- :mod:`~eantlang.evolution.strategies.cmaes`: CMA-ES of EANT2 (Siebel & Sommer §5.2),
  ``"cmaes"``;
- :mod:`~eantlang.evolution.strategies.es_many`: the self-adaptive ES of many structures
  stepped as one (the engine's exploitation in process; the same bits as ``"es"`` per
  structure, less Python per generation);
- :mod:`~eantlang.evolution.strategies.side_by_side`: several runs of a strategy as one
  (EANT2's several CMA-ES runs per structure, ``EvolutionConfig.cmaes_runs``);
- :mod:`~eantlang.evolution.strategies.random_search`: random search, a baseline (used by
  ``bench/baselines``; not an engine strategy).

:data:`REGISTRY` maps ``EvolutionConfig.strategy`` to the class: the one list of the
strategies' names.  A new strategy is a new module here (its class with the dataclass of its
``parameters``) and one entry in it; ``EvolutionConfig`` then has its fields.
"""

from __future__ import annotations

from .base import Strategy
from .cmaes import CMAES, cmaes_lambda
from .es import SelfAdaptiveES
from .random_search import RandomSearch
from .side_by_side import SideBySide

__all__ = [
    "CMAES",
    "REGISTRY",
    "RandomSearch",
    "SelfAdaptiveES",
    "SideBySide",
    "Strategy",
    "batch_size",
    "cmaes_lambda",
]

#: The engine's strategies by name (``EvolutionConfig.strategy``).
REGISTRY: dict[str, type[Strategy]] = {cls.name: cls for cls in (SelfAdaptiveES, CMAES)}


def batch_size(config, n: int) -> int:
    """Trials per exploitation generation of a structure with ``n`` weights under
    ``config`` (an :class:`~eantlang.evolution.EvolutionConfig`): its strategy's
    :meth:`Strategy.batch_size`."""
    return REGISTRY[config.strategy].batch_size(config, n)
