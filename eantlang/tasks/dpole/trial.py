"""Trials of the double pole: fitness functions, the generalisation grid, the runners.

The contract ``shared/spec/double-pole.md`` ("Trials, fitness, evaluations"): a trial
repeats observe, act, advance, check until the first failure or its maximum number of
actions; ``T`` (balanced) counts the actions completed inside the limits before the first
failure.  The Markov fitness is ``T``; the non-Markov one is Gruau's damping fitness
(Gruau, Whitley & Pyeatt 1996) ``0.1·T/1000 + 0.9·f2`` with ``f2 = 0.75 / Σ`` of
``|x| + |ẋ| + |θ1| + |θ̇1|`` over the last 100 balanced states (0 for ``T ≤ 100``).

Two ways to run the networks, one result: :func:`run_population` drives P weight vectors
of one topology with the numpy :class:`~eantlang.interpreter.Network` (one Python step per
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

from ...errors import EantError
from ...model import Genome
from . import physics
from .physics import advance, failed, force, observe

__all__ = [
    "GENERALIZATION_STEPS",
    "INPUTS",
    "INPUTS_NV",
    "MARKOV_STEPS",
    "TEST_STEPS",
    "WINDOW",
    "DoublePoleError",
    "Trial",
    "damping_fitness",
    "generalization_starts",
    "input_columns",
    "output_is_sigmoid",
    "run_population",
    "run_trial",
]

#: Input names with velocities (Markov) and without (non-Markov), in observation order.
INPUTS: tuple[str, ...] = ("x", "x_dot", "theta1", "theta1_dot", "theta2", "theta2_dot")
INPUTS_NV: tuple[str, ...] = ("x", "theta1", "theta2")
#: Actions of a Markov trial (its fitness, solved at this many), of a damping-fitness
#: trial, of the champion's test without velocities and of each generalisation trial.
MARKOV_STEPS = 100_000
DAMPING_STEPS = 1_000
TEST_STEPS = 100_000
GENERALIZATION_STEPS = 1_000
#: The damping fitness looks at the last this many balanced states.
WINDOW = 100
#: The generalisation test: the score of 625 needed to solve the non-Markov task.
GENERALIZATION_TARGET = 200


class DoublePoleError(EantError, ValueError):
    """A genome that does not fit the double pole (its inputs, its outputs), or a bad
    start state or number of actions."""


def damping_fitness(balanced: int, window_sum: float) -> float:
    """Gruau's damping fitness of a trial that balanced ``balanced`` actions, with
    ``window_sum`` the sum of ``|x| + |ẋ| + |θ1| + |θ̇1|`` over its last 100 balanced
    states (ignored for ``balanced ≤ 100``).  A sum of 0 (the system at rest) is infinite."""
    f1 = balanced / 1000.0
    if balanced <= WINDOW:
        return 0.1 * f1
    f2 = 0.75 / window_sum if window_sum > 0 else math.inf
    return 0.1 * f1 + 0.9 * f2


def generalization_starts() -> np.ndarray:
    """The 625 starts of the generalisation test, shape (625, 6): x, ẋ, θ1, θ̇1 each take
    ``v·span − span/2`` for v in 0.05, 0.25, 0.5, 0.75, 0.95 (x slowest, then ẋ, θ1, θ̇1);
    θ2 = θ̇2 = 0.  Spans 4.32 m, 2.70 m/s, 0.12566304 rad, 0.30019504 rad/s (NEAT's)."""
    levels = (0.05, 0.25, 0.5, 0.75, 0.95)
    spans = (4.32, 2.70, 0.12566304, 0.30019504)
    out = np.zeros((625, 6))
    k = 0
    for a in levels:
        for b in levels:
            for c in levels:
                for d in levels:
                    out[k, :4] = [
                        v * span - span / 2 for v, span in zip((a, b, c, d), spans, strict=True)
                    ]
                    k += 1
    return out


def input_columns(genome: Genome, velocities: bool) -> np.ndarray:
    """Which observation column feeds each of the genome's inputs (by name, any subset)."""
    names = INPUTS if velocities else INPUTS_NV
    unknown = [n for n in genome.inputs if n not in names]
    if unknown:
        task = "dpole" if velocities else "dpole-nv"
        raise DoublePoleError(
            f"{task}: the network reads input {unknown[0]!r}; the inputs are {', '.join(names)}"
        )
    return np.array([names.index(n) for n in genome.inputs], dtype=np.intp)


def output_is_sigmoid(genome: Genome) -> bool:
    """Check that ``genome`` has one output; True when that output neuron is a sigmoid
    (its force is ``10·(2o − 1)``), False for any other activation (``10·clip(y)``)."""
    outs = genome.structure.outputs
    if len(outs) != 1:
        raise DoublePoleError(
            f"double pole: the network must have 1 output (the force) but has {len(outs)}"
        )
    return genome.activation_of(outs[0]) == "sigmoid"


def start_rows(start: Sequence[float] | np.ndarray | None, rows: int) -> np.ndarray:
    """``rows`` start states (rows, 6) from one start (4 or 6 values; θ2 = θ̇2 = 0 when 4),
    one per row, or None (s0)."""
    if start is None:
        return np.tile(np.array(physics.START), (rows, 1))
    s = np.asarray(start, dtype=np.float64)
    if s.ndim == 1:
        s = s[None, :]
    if s.ndim != 2 or s.shape[1] not in (4, 6) or s.shape[0] not in (1, rows):
        raise DoublePoleError(
            f"double pole: a start is (x, x_dot, theta1, theta1_dot[, theta2, theta2_dot]), "
            f"got shape {np.shape(start)}"
        )
    if not np.all(np.isfinite(s)):
        raise DoublePoleError("double pole: the start state must be finite")
    if s.shape[1] == 4:
        s = np.concatenate([s, np.zeros((s.shape[0], 2))], axis=1)
    return np.ascontiguousarray(np.broadcast_to(s, (rows, 6)), dtype=np.float64).copy()


def _check_steps(steps: int) -> int:
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise DoublePoleError(f"double pole: expected steps >= 1 but got steps={steps!r}")
    return int(steps)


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
) -> int:
    """Action ``t`` (0-based) of every live row: advance, check, count, keep the window;
    returns the number of rows still alive."""
    n = 0
    for b in range(states.shape[0]):
        if not alive[b]:
            continue
        s = states[b]
        advance(s, force(y[b], sigmoid))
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


def damping_of(balanced: np.ndarray, sums: np.ndarray) -> np.ndarray:
    """:func:`damping_fitness` of every row."""
    return np.array(
        [damping_fitness(int(t), float(s)) for t, s in zip(balanced, sums, strict=True)]
    )


def run_population(
    genome: Genome,
    weights: np.ndarray,
    *,
    velocities: bool = True,
    steps: int = MARKOV_STEPS,
    start: Sequence[float] | np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Trials of the topology of ``genome`` with each row of ``weights`` (P, len(genome)),
    simulated together by the numpy network: returns ``(balanced, damping)``, each (P,):
    the actions balanced (of at most ``steps``) and Gruau's damping fitness.

    ``start``: one state (4 or 6 values; θ2 = θ̇2 = 0 when 4) for every row, or one per
    row (P, 4|6); default s0.  Every row's recurrent state starts at 0.
    """
    from ...interpreter import Network

    steps = _check_steps(steps)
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
        if _act_rows(states, np.ascontiguousarray(y), sigmoid, alive, balanced, window, t) == 0:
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
    steps = _check_steps(steps)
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
    from ...interpreter import Network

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
