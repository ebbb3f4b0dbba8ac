"""Parametric mutation and recombination of weight vectors (thesis §5.3.5).

EANT optimises the weights of each structure by an evolution strategy with the
uncorrelated self-adaptive mutation of Schwefel: one step size per weight,

    σ'_i = σ_i · exp(τ' · N(0, 1) + τ · N_i(0, 1)),   w'_i = w_i + σ'_i · N_i(0, 1),

with τ' = 1/sqrt(2n), τ = 1/sqrt(2 sqrt(n)) and σ' floored at ε0.  The global N(0, 1) is
drawn once per weight vector (per row of a batch).  Within one structure, weight vectors
recombine intermediately (the mean) or discretely (each coordinate from a random parent).
These functions work on arrays, apart from the genome; ``genome.weights`` and
``genome.with_weights`` connect them to genomes.
"""

from __future__ import annotations

import math

import numpy as np

from ..evaluation import fpmath_arrays
from .errors import OperatorError

__all__ = [
    "learning_rates",
    "recombine_discrete",
    "recombine_intermediate",
    "self_adaptive_mutation",
]


def learning_rates(n: int) -> tuple[float, float]:
    """``(τ', τ)`` for ``n`` weights: ``(1/sqrt(2n), 1/sqrt(2 sqrt(n)))``."""
    if isinstance(n, bool) or not hasattr(n, "__index__") or n.__index__() < 1:
        raise OperatorError(f"learning_rates: expected an int >= 1 but got n={n!r}")
    n = n.__index__()
    return 1.0 / math.sqrt(2.0 * n), 1.0 / math.sqrt(2.0 * math.sqrt(n))


def self_adaptive_mutation(
    weights: np.ndarray,
    sigmas: np.ndarray,
    rng: np.random.Generator,
    *,
    eps0: float = 1e-4,
    tau_prime: float | None = None,
    tau: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Mutate weight vectors and their step sizes: ``(new_weights, new_sigmas)``.

    ``weights`` and ``sigmas`` have one shape ``(..., n)``: one vector or a batch of them.
    Both results are new float64 arrays of that shape; the step sizes are mutated first
    and the weights use the new ones.  ``tau_prime``/``tau`` default to
    :func:`learning_rates` of ``n``; step sizes below ``eps0`` are raised to it.
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            f"self_adaptive_mutation: expected a numpy.random.Generator but got rng={rng!r:.60}"
        )
    w = np.asarray(weights, dtype=np.float64)
    s = np.asarray(sigmas, dtype=np.float64)
    if w.ndim < 1 or w.shape[-1] < 1:
        raise OperatorError(
            f"self_adaptive_mutation: expected weights of shape (..., n) with n >= 1 but got "
            f"shape {w.shape}"
        )
    if s.shape != w.shape:
        raise OperatorError(
            f"self_adaptive_mutation: sigmas must have the shape of weights {w.shape} but "
            f"have shape {s.shape}"
        )
    if not np.all(np.isfinite(w)):
        raise OperatorError("self_adaptive_mutation: weights must be finite")
    if not (np.all(np.isfinite(s)) and np.all(s > 0)):
        raise OperatorError("self_adaptive_mutation: sigmas must be finite and > 0")
    if not (isinstance(eps0, (int, float)) and 0 < eps0 < math.inf):
        raise OperatorError(f"self_adaptive_mutation: expected a float > 0 but got eps0={eps0!r}")
    default_tp, default_t = learning_rates(w.shape[-1])
    tp = default_tp if tau_prime is None else float(tau_prime)
    t = default_t if tau is None else float(tau)
    common = fpmath_arrays.standard_normal(rng, (*w.shape[:-1], 1))
    own = fpmath_arrays.standard_normal(rng, w.shape)
    new_s = np.maximum(s * fpmath_arrays.exp_array(tp * common + t * own), eps0)
    new_w = w + new_s * fpmath_arrays.standard_normal(rng, w.shape)
    return new_w, new_s


def _parents(where: str, parents: np.ndarray) -> np.ndarray:
    p = np.asarray(parents, dtype=np.float64)
    if p.ndim != 2 or p.shape[0] < 1:
        raise OperatorError(
            f"{where}: expected parents of shape (k, n) with k >= 1 but got shape {p.shape}"
        )
    return p


def recombine_intermediate(parents: np.ndarray) -> np.ndarray:
    """Intermediate recombination: the mean of ``k`` parent vectors (shape ``(k, n)``)."""
    return _parents("recombine_intermediate", parents).mean(axis=0)


def recombine_discrete(parents: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Discrete recombination: coordinate ``i`` from a parent drawn at random for each ``i``."""
    p = _parents("recombine_discrete", parents)
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            f"recombine_discrete: expected a numpy.random.Generator but got rng={rng!r:.60}"
        )
    pick = rng.integers(p.shape[0], size=p.shape[1])
    return p[pick, np.arange(p.shape[1])]
