"""Trials of the double pole run by the numpy network, and the recorded :class:`Trial`.

The double pole's specification (``docs/dpole.md``, "The simulator"): a trial
repeats observe, act, advance, check until the first failure or its maximum number of
actions; ``T`` (balanced) counts the actions completed inside the limits before the first
failure.  The Markov fitness is ``T``; the non-Markov one is Gruau's damping fitness
(:func:`eantlang.tasks.dpole.spec.damping_fitness`).

Two ways to run the networks, one result: :func:`run_population` drives P weight vectors
of one topology with the numpy :class:`~eantlang.evaluation.Network` (one Python step per
action, the physics of all rows in one compiled call), the fallback and the oracle of the
compiled episode loops of :mod:`eantlang.tasks.dpole.compiled`; :func:`run_trial` records
one trial's states for ``eant trial``, plots and animations.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from ...model import Genome
from .physics import advance, failed, force, observe
from .spec import (
    DAMPING_STEPS,
    MARKOV_STEPS,
    WINDOW,
    DoublePoleError,
    check_steps,
    damping_fitness,
    damping_of,
    input_columns,
    output_is_sigmoid,
    start_rows,
)

__all__ = ["Trial", "run_population", "run_trial", "window_sums"]

# -- the compiled per-action bookkeeping of the numpy path ---------------------------------


@njit(cache=True)
def _observe_rows(states: np.ndarray, velocities: bool, out: np.ndarray) -> None:
    for b in range(states.shape[0]):
        observe(states[b], velocities, out[b])


@njit(cache=True)
def _act_rows(
    states: np.ndarray,
    y: np.ndarray,
    sigmoid: bool,
    alive: np.ndarray,
    balanced: np.ndarray,
    window: np.ndarray,
    t: int,
    scale: float,
) -> int:
    """Action ``t`` (0-based) of every live row: advance, check, count, keep the window;
    returns the number of rows still alive.  Every force is multiplied by ``scale`` (1.0
    but in the champions' perturbed tests)."""
    n = 0
    for b in range(states.shape[0]):
        if not alive[b]:
            continue
        s = states[b]
        advance(s, force(y[b], sigmoid) * scale)
        if failed(s):
            alive[b] = False
        else:
            balanced[b] = t + 1
            window[b, (t + 1) % 100] = abs(s[0]) + abs(s[1]) + abs(s[2]) + abs(s[3])
            n += 1
    return n


@njit(cache=True)
def window_sums(balanced: np.ndarray, window: np.ndarray) -> np.ndarray:
    """Σ over the states i = T−99 … T, in that order, of each row's ring buffer (0 where
    T ≤ 100)."""
    out = np.zeros(balanced.shape[0])
    for b in range(balanced.shape[0]):
        t = balanced[b]
        if t > 100:
            total = 0.0
            for i in range(t - 99, t + 1):
                total += window[b, i % 100]
            out[b] = total
    return out


def run_population(
    genome: Genome,
    weights: np.ndarray,
    *,
    velocities: bool = True,
    steps: int = MARKOV_STEPS,
    start: Sequence[float] | np.ndarray | None = None,
    scale: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Trials of the topology of ``genome`` with each row of ``weights`` (P, len(genome)),
    simulated together by the numpy network: returns ``(balanced, damping)``, each (P,):
    the actions balanced (of at most ``steps``) and Gruau's damping fitness.

    ``start``: one state (4 or 6 values; θ2 = θ̇2 = 0 when 4) for every row, or one per
    row (P, 4|6); default s0.  Every row's recurrent state starts at 0.  ``scale`` multiplies every
    force (the champions' perturbed tests; 1.0 changes nothing).
    """
    from ...evaluation import Network

    steps = check_steps(steps)
    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != len(genome):
        raise DoublePoleError(
            f"double pole: expected weights of shape (P, {len(genome)}) but got {w.shape}"
        )
    columns = input_columns(genome, velocities)
    sigmoid = output_is_sigmoid(genome)
    p = w.shape[0]
    states = start_rows(start, p)
    network = Network(genome, weights=w)
    obs = np.empty((p, 6 if velocities else 3))
    alive = np.ones(p, dtype=np.bool_)
    balanced = np.zeros(p, dtype=np.int64)
    window = np.zeros((p, WINDOW))
    for t in range(steps):
        _observe_rows(states, velocities, obs)
        y = np.asarray(network.step(obs[:, columns]), dtype=np.float64).reshape(p, -1)[:, 0]
        y = np.ascontiguousarray(y)
        if _act_rows(states, y, sigmoid, alive, balanced, window, t, float(scale)) == 0:
            break
    return balanced, damping_of(balanced, window_sums(balanced, window))


@dataclass(frozen=True, slots=True)
class Trial:
    """The record of one trial: ``balanced`` (T), ``states`` (K, 6) with ``states[0]`` the
    start, ``states[i]`` the state after action i and, when the trial failed, the failing
    state last (K = T + 2; else K = T + 1); ``fitness`` of the task's kind (T for the
    Markov task, the damping fitness for the non-Markov one); ``velocities`` as run."""

    fitness: float
    balanced: int
    states: np.ndarray
    velocities: bool

    @property
    def failed(self) -> bool:
        """True when the trial ended by a failure (its last state is out of the limits)."""
        return len(self.states) == self.balanced + 2

    def to_json(self) -> dict[str, object]:
        """``{"fitness", "balanced", "states"}`` as ``eant trial --json`` prints it."""
        fitness = self.fitness
        return {
            "fitness": fitness if math.isfinite(fitness) else None,
            "balanced": int(self.balanced),
            "states": self.states.tolist(),
        }


def run_trial(
    genome: Genome,
    *,
    velocities: bool = True,
    steps: int | None = None,
    start: Sequence[float] | None = None,
    damping: bool | None = None,
    backend: str = "compiled",
) -> Trial:
    """One trial of the controller ``genome`` with its states recorded.

    ``velocities``: the Markov observation (6 inputs) or the non-Markov one (3);
    ``steps``: the maximum number of actions (default 100,000 with velocities, 1,000
    without); ``start``: 4 or 6 values (default s0); ``damping``: score with the damping
    fitness (default: without velocities) instead of T; ``backend``: ``"compiled"`` (the
    kernel, as evolution runs) or ``"numpy"`` (the numpy network).
    """
    if steps is None:
        steps = MARKOV_STEPS if velocities else DAMPING_STEPS
    steps = check_steps(steps)
    if damping is None:
        damping = not velocities
    columns = input_columns(genome, velocities)
    sigmoid = output_is_sigmoid(genome)
    s = start_rows(start, 1)[0]
    if backend == "compiled":
        from .compiled import record

        states = record(genome, s, velocities=velocities, steps=steps)
    elif backend == "numpy":
        states = _record_numpy(genome, s, columns, sigmoid, velocities, steps)
    else:
        raise DoublePoleError(f"double pole: unknown backend {backend!r}")
    balanced = len(states) - 2 if failed(states[-1]) else len(states) - 1
    if damping:
        total = 0.0
        if balanced > WINDOW:
            for row in np.abs(states[balanced - 99 : balanced + 1, :4]):
                total += float(row[0] + row[1] + row[2] + row[3])
        fitness = damping_fitness(balanced, total)
    else:
        fitness = float(balanced)
    return Trial(fitness, balanced, states, velocities)


def _record_numpy(
    genome: Genome, s: np.ndarray, columns: np.ndarray, sigmoid: bool, velocities: bool, steps: int
) -> np.ndarray:
    from ...evaluation import Network

    # A population of one, the path of run_population: a trial gives bit for bit what the
    # same weights give inside a population.
    network = Network(genome, weights=genome.weights[np.newaxis, :])
    obs = np.empty(6 if velocities else 3)
    states = np.empty((steps + 1, 6))
    states[0] = s
    k = 1
    for _ in range(steps):
        observe(s, velocities, obs)
        y = float(np.asarray(network.step(obs[columns][np.newaxis, :])).reshape(-1)[0])
        advance(s, force(y, sigmoid))
        states[k] = s
        k += 1
        if failed(s):
            break
    return states[:k].copy()
