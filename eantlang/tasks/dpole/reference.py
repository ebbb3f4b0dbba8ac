"""The double pole in plain Python: the readable oracle of the compiled simulation.

The double pole's specification (``docs/dpole.md``, "The simulator"), written out with
:mod:`math` and tuples only, gene for gene the same formulas as
:mod:`eantlang.tasks.dpole.physics` but without numba: the tests hold the compiled
functions, the trial runners and the fitness functions to it.
A policy here is any Python function from the observation (a list) to the network output.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ...evaluation import fpmath

__all__ = ["advance", "damping_fitness", "derivatives", "failed", "force", "observe", "trial"]

M, M1, M2, L1, L2, G, MUP, FMAX, TAU = 1.0, 0.1, 0.01, 0.5, 0.05, 9.8, 0.000002, 10.0, 0.01


def derivatives(s: Sequence[float], f: float) -> tuple[float, ...]:
    """(ẋ, ẍ, θ̇1, θ̈1, θ̇2, θ̈2) under the force ``f``."""
    _, xd, t1, t1d, t2, t2d = s
    fe, me = [], []
    for th, om, m, length in ((t1, t1d, M1, L1), (t2, t2d, M2, L2)):
        fe.append(
            m * length * om * om * fpmath.sin(th)
            + 0.75 * m * fpmath.cos(th) * (MUP * om / (m * length) - G * fpmath.sin(th))
        )
        me.append(m * (1.0 - 0.75 * (c := fpmath.cos(th)) * c))
    xdd = (f + fe[0] + fe[1]) / (M + me[0] + me[1])
    t1dd = -(3.0 / (4.0 * L1)) * (xdd * fpmath.cos(t1) - G * fpmath.sin(t1) + MUP * t1d / (M1 * L1))
    t2dd = -(3.0 / (4.0 * L2)) * (xdd * fpmath.cos(t2) - G * fpmath.sin(t2) + MUP * t2d / (M2 * L2))
    return (xd, xdd, t1d, t1dd, t2d, t2dd)


def advance(s: Sequence[float], f: float) -> tuple[float, ...]:
    """The state after one action: two classical RK4 steps of τ = 0.01 s, ``f`` held."""
    s = tuple(s)
    for _ in range(2):
        k1 = derivatives(s, f)
        k2 = derivatives([a + TAU / 2 * k for a, k in zip(s, k1, strict=True)], f)
        k3 = derivatives([a + TAU / 2 * k for a, k in zip(s, k2, strict=True)], f)
        k4 = derivatives([a + TAU * k for a, k in zip(s, k3, strict=True)], f)
        s = tuple(
            a + TAU / 6 * (p + 2 * q + 2 * r + u)
            for a, p, q, r, u in zip(s, k1, k2, k3, k4, strict=True)
        )
    return s


def failed(s: Sequence[float]) -> bool:
    """Outside the limits: |x| > 2.4 m or a pole beyond 0.628329 rad."""
    return s[0] < -2.4 or s[0] > 2.4 or abs(s[2]) > 0.628329 or abs(s[4]) > 0.628329


def observe(s: Sequence[float], velocities: bool) -> list[float]:
    """The normalised observation the network sees."""
    if velocities:
        return [s[0] / 4.8, s[1] / 2.0, s[2] / 0.52, s[3] / 2.0, s[4] / 0.52, s[5] / 2.0]
    return [s[0] / 4.8, s[2] / 0.52, s[4] / 0.52]


def force(y: float, sigmoid: bool = False) -> float:
    """The force of the output ``y`` (linear/tanh: 10·clip(y); sigmoid: 10·clip(2y − 1))."""
    if math.isnan(y):
        return 0.0
    if sigmoid:
        y = 2 * y - 1
    return FMAX * min(1.0, max(-1.0, y))


def trial(
    policy: Callable[[list[float]], float],
    *,
    velocities: bool = True,
    steps: int = 100_000,
    start: Sequence[float] = (0.0, 0.0, 0.07, 0.0, 0.0, 0.0),
    sigmoid: bool = False,
) -> tuple[int, list[tuple[float, ...]]]:
    """One trial: (T, states) with states[0] the start, states[i] after action i, and the
    failing state last when the trial fails."""
    s = tuple(float(v) for v in start)
    states = [s]
    for _ in range(steps):
        s = advance(s, force(policy(observe(s, velocities)), sigmoid))
        states.append(s)
        if failed(s):
            return len(states) - 2, states
    return steps, states


def damping_fitness(balanced: int, states: Sequence[Sequence[float]]) -> float:
    """Gruau's damping fitness 0.1·T/1000 + 0.9·f2, f2 = 0.75 / Σ over the last 100
    balanced states (i = T−99 … T) of |x| + |ẋ| + |θ1| + |θ̇1|, 0 when T ≤ 100."""
    f1 = balanced / 1000
    if balanced <= 100:
        return 0.1 * f1
    total = 0.0
    for i in range(balanced - 99, balanced + 1):
        x, xd, t1, t1d = states[i][:4]
        total += abs(x) + abs(xd) + abs(t1) + abs(t1d)
    f2 = 0.75 / total if total > 0 else math.inf
    return 0.1 * f1 + 0.9 * f2
