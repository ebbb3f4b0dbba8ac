"""The crawler's optimum v*, by dynamic programming (``docs/crawler.md``,
"The optimum v*"): the best average velocity reachable from θ(0) over N steps with
poses on the 1° grid and integer joint changes in [−δmax, δmax].  It defines when the task
counts as learned (seed paper section 3: 0.8 v*).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .physics import DEFAULT_PARAMS, CrawlerParams, arm_vector, touching

__all__ = ["optimal_actions", "optimal_velocity"]


def _joint_values(v0: float, lo: float, hi: float, moves: np.ndarray) -> np.ndarray:
    """The angles one joint can reach from ``v0`` by the integer changes ``moves`` with
    clipping at [lo, hi], sorted.  With integer v0, lo, hi: the integers in [lo, hi]; else
    also the lattices through v0, lo and hi (a clipped move lands on a limit)."""
    found = {round(v0, 9): v0}
    frontier = [v0]
    while frontier:
        new = []
        for v in frontier:
            for w in np.clip(v + moves, lo, hi).tolist():
                key = round(w, 9)
                if key not in found:
                    found[key] = w
                    new.append(w)
        frontier = new
    return np.array(sorted(found.values()), dtype=np.float64)


def _successors(values: np.ndarray, lo: float, hi: float, moves: np.ndarray) -> np.ndarray:
    """``index[i, k]``: where ``clip(values[i] + moves[k])`` lies in ``values``."""
    targets = np.clip(values[:, None] + moves[None, :], lo, hi)
    index = np.searchsorted(values, targets)
    # Rounding may put an exact neighbour one place off: pick the nearer of the two.
    lower = np.clip(index - 1, 0, len(values) - 1)
    upper = np.clip(index, 0, len(values) - 1)
    nearer = np.abs(values[lower] - targets) <= np.abs(values[upper] - targets)
    return np.where(nearer, lower, upper)


@dataclass(frozen=True, slots=True)
class _Programme:
    t1: np.ndarray  # (n1,) the first joint's grid
    t2: np.ndarray  # (n2,) the second joint's grid
    moves: np.ndarray  # (m,) the integer joint changes
    next1: np.ndarray  # (n1, m) successor indices
    next2: np.ndarray  # (n2, m)
    dx: np.ndarray  # (n1, n2)
    touch: np.ndarray  # (n1, n2) bool
    values: np.ndarray  # (N+1, n1, n2): best total reward from each pose with k steps left
    start: tuple[int, int]


def max_useful_move(params: CrawlerParams) -> int:
    """The largest integer joint change that can matter: the width of the wider joint
    range, rounded up (any larger change ends on a limit, as this one does)."""
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    return math.ceil(max(hi1 - lo1, hi2 - lo2))


@functools.lru_cache(maxsize=64)
def _programme(params: CrawlerParams) -> _Programme:
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    # A change beyond a joint's whole range lands on its limit, as the change of the range's
    # width (rounded up) does: the moves up to that width reach every pose that larger ones
    # reach, so v* is the same and the arrays stay small whatever δmax (10^9, 1e308).
    d = min(math.floor(params.delta_max), max_useful_move(params))
    moves = np.arange(-d, d + 1, dtype=np.float64)
    t1 = _joint_values(params.theta0[0], lo1, hi1, moves)
    t2 = _joint_values(params.theta0[1], lo2, hi2, moves)
    next1 = _successors(t1, lo1, hi1, moves)
    next2 = _successors(t2, lo2, hi2, moves)
    g1, g2 = np.meshgrid(t1, t2, indexing="ij")
    dx, _ = arm_vector(g1, g2, params)
    touch = touching(g1, g2, params)
    n = params.steps
    values = np.zeros((n + 1, len(t1), len(t2)))

    def best_successor(a: np.ndarray) -> np.ndarray:
        # The joints move independently, so the max over the joint pairs is a max over
        # the second joint's successors, then over the first's.
        return a[:, next2].max(axis=2)[next1, :].max(axis=1)

    for k in range(1, n + 1):
        # The reward of a move depends only on where it starts (its touch, its dx) and
        # where it ends (dx): touching, dx(θ) − dx(θ'); else 0.  y0 never enters it.
        v = values[k - 1]
        values[k] = np.where(touch, best_successor(v - dx) + dx, best_successor(v))
    start = (
        int(np.argmin(np.abs(t1 - params.theta0[0]))),
        int(np.argmin(np.abs(t2 - params.theta0[1]))),
    )
    for arr in (t1, t2, moves, next1, next2, dx, touch, values):
        arr.flags.writeable = False
    return _Programme(t1, t2, moves, next1, next2, dx, touch, values, start)


def optimal_velocity(params: CrawlerParams = DEFAULT_PARAMS) -> float:
    """v*: the best average velocity (cm/step) reachable from θ(0) over N steps, with poses
    on the 1° grid and integer joint changes in [−δmax, δmax] (contract, "Interactions and
    learned"), by dynamic programming backwards over time.  Cached per parameters; for
    the defaults 2.2234 cm/step."""
    if not isinstance(params, CrawlerParams):
        raise TypeError(f"optimal_velocity: expected CrawlerParams but got params={params!r}")
    p = _programme(params)
    return float(p.values[params.steps][p.start]) / params.steps


def optimal_actions(params: CrawlerParams = DEFAULT_PARAMS) -> np.ndarray:
    """A sequence of integer joint changes (N, 2), in degrees, that reaches v* from θ(0)
    (one of the optimal ones).  Fed to :func:`step_deltas` it gives fitness v*."""
    p = _programme(params)
    i, j = p.start
    out = np.empty((params.steps, 2))
    for t in range(params.steps):
        k = params.steps - t  # steps left, this one included
        ni, nj = p.next1[i], p.next2[j]
        future = p.values[k - 1][np.ix_(ni, nj)]
        gain = (p.dx[i, j] - p.dx[np.ix_(ni, nj)]) if p.touch[i, j] else 0.0
        a, b = np.unravel_index(np.argmax(future + gain), future.shape)
        out[t] = p.moves[a], p.moves[b]
        i, j = int(ni[a]), int(nj[b])
    return out
