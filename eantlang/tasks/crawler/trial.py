"""Trials of the crawler: a policy, a genome or a population of weight vectors driving
the robot for N steps (seed paper section 3, equation 3: the fitness is the body's average
velocity, the mean reward over the N steps).

:func:`run_policy` runs any batched policy function; :func:`run_trial` one genome;
:func:`run_population` one topology with P weight vectors, simulated together; and
:func:`run_batch` many topologies with their weight vectors in one compiled call (the
structures of a whole ES generation).  Each row of a population gives exactly what
:func:`run_trial` gives for its weights.

``backend``: ``"compiled"`` (the default: the numba kernel and :mod:`.compiled`, no Python
per step) or ``"numpy"`` (a numpy step per time step, the oracle).  The two give the same
bits for ``linear`` and ``relu`` networks and differ at most in the last bit of
``exp``/``tanh`` otherwise (:mod:`eantlang.evaluation.kernel`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ...evaluation.backends import DEFAULT_BACKEND, check_backend
from ...evaluation.mapping import unfed_input
from ...model import Genome
from .physics import (
    DEFAULT_PARAMS,
    INPUTS,
    TOUCH_TOLERANCE,
    CrawlerError,
    CrawlerParams,
    initial_state,
    observe,
    step,
)

__all__ = ["Policy", "Trial", "run_batch", "run_policy", "run_population", "run_trial"]


@dataclass(frozen=True, slots=True)
class Trial:
    """The record of one trial, or of a batch of B trials.

    ``fitness``: the mean reward over the N steps (a float; (B,) for a batch).
    ``theta1``, ``theta2``, ``touch``, ``x0``, ``y0``: the state at t = 0..N, arrays of
    length N+1 (shape (B, N+1) for a batch); ``touch`` holds 0 and 1 as int8.
    """

    fitness: float | np.ndarray
    theta1: np.ndarray
    theta2: np.ndarray
    touch: np.ndarray
    x0: np.ndarray
    y0: np.ndarray

    def __len__(self) -> int:
        """The number of trials in a batch (a single trial is not a batch)."""
        if self.theta1.ndim != 2:
            raise TypeError("a single Trial has no len(); it is not a batch")
        return self.theta1.shape[0]

    def row(self, i: int) -> Trial:
        """Trial ``i`` of a batch, as a single trial."""
        return Trial(
            float(self.fitness[i]),  # type: ignore[index]
            self.theta1[i],
            self.theta2[i],
            self.touch[i],
            self.x0[i],
            self.y0[i],
        )

    @property
    def rewards(self) -> np.ndarray:
        """The reward of each step, ``x0(t) − x0(t−1)`` for t = 1..N."""
        return np.diff(self.x0, axis=-1)

    def to_json(self) -> dict[str, object]:
        """The single trial as the CLI's JSON record (``fitness``, ``theta1``, ``theta2``,
        ``touch``, ``x0``; angles in degrees)."""
        return {
            "fitness": float(self.fitness),  # type: ignore[arg-type]
            "theta1": self.theta1.tolist(),
            "theta2": self.theta2.tolist(),
            "touch": [int(v) for v in self.touch],
            "x0": self.x0.tolist(),
        }


Policy = Callable[[np.ndarray], np.ndarray]


def run_policy(policy: Policy, params: CrawlerParams = DEFAULT_PARAMS, batch: int = 1) -> Trial:
    """Run ``batch`` trials at once with ``policy``, which maps the observations (B, 3) of a
    time step to the outputs (B, 2) (it may keep state of its own between calls).

    Returns a batched :class:`Trial` (arrays of shape (B, N+1), fitness (B,)).
    """
    n = params.steps
    state = initial_state(params, batch)
    t1 = np.empty((batch, n + 1))
    t2 = np.empty((batch, n + 1))
    x0 = np.empty((batch, n + 1))
    y0 = np.empty((batch, n + 1))
    touch = np.empty((batch, n + 1), dtype=np.int8)
    rewards = np.empty((batch, n))
    for t in range(n + 1):
        t1[:, t], t2[:, t], x0[:, t], y0[:, t] = state
        obs = observe(state.theta1, state.theta2, params)
        touch[:, t] = obs[:, 2]
        if t == n:
            break
        out = np.asarray(policy(obs), dtype=np.float64)
        if out.shape != (batch, 2):
            raise CrawlerError(
                f"crawler: the controller must give 2 outputs per robot, shape ({batch}, 2), "
                f"but gave shape {out.shape}"
            )
        state, rewards[:, t] = step(state, out, params)
    return Trial(rewards.mean(axis=1), t1, t2, touch, x0, y0)


_FED = "the crawler's inputs are"


def _unfed(problem: str) -> CrawlerError:
    return CrawlerError(f"crawler: {problem}")


def _input_columns(genome: Genome) -> np.ndarray:
    """Which observation column feeds each of the genome's inputs, in its input order."""
    problem = unfed_input(genome, INPUTS, _FED)
    if problem is not None:
        raise _unfed(problem)
    return np.array([INPUTS.index(name) for name in genome.inputs], dtype=np.intp)


def _check_outputs(genome: Genome) -> None:
    if genome.n_outputs != 2:
        what = f"genome {genome.name!r}" if genome.name else "the genome"
        raise CrawlerError(
            f"crawler: {what} has {genome.n_outputs} output neurons; the crawler needs "
            "exactly 2 (one joint change per joint)"
        )


def _network_policy(network: object, columns: np.ndarray) -> Policy:
    def policy(obs: np.ndarray) -> np.ndarray:
        return network.step(obs[:, columns])  # type: ignore[attr-defined]

    return policy


def run_population(
    genome: Genome,
    weights: np.ndarray,
    params: CrawlerParams = DEFAULT_PARAMS,
    *,
    trajectories: bool = False,
    backend: str = DEFAULT_BACKEND,
) -> np.ndarray | tuple[np.ndarray, Trial]:
    """The fitness of each of P weight vectors (``weights`` of shape (P, len(genome))) of
    the topology of ``genome``, one trial each, simulated together.

    With ``trajectories=True``, returns ``(fitness, trials)`` with the batched
    :class:`Trial`.  Each row gives exactly what :func:`run_trial` gives for
    ``genome.with_weights(row)``.
    """
    from ...evaluation import Network

    columns = _input_columns(genome)
    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != len(genome):
        raise CrawlerError(
            f"crawler: expected weights of shape (P, {len(genome)}) but got shape {w.shape}"
        )
    if check_backend(backend) == "compiled":
        return run_batch([genome], [w], params, trajectories=trajectories)
    network = Network(genome, weights=w)
    _check_outputs(genome)
    trials = run_policy(_network_policy(network, columns), params, batch=w.shape[0])
    fitness = np.asarray(trials.fitness, dtype=np.float64)
    return (fitness, trials) if trajectories else fitness


def run_trial(
    genome: Genome, params: CrawlerParams = DEFAULT_PARAMS, *, backend: str = DEFAULT_BACKEND
) -> Trial:
    """One trial of the controller ``genome`` (validated by the interpreter): the inputs
    named ``theta1``, ``theta2``, ``touch`` are fed by name (any subset, any order); the
    genome must have exactly 2 outputs.  Returns the :class:`Trial` record."""
    from ...evaluation import Network

    columns = _input_columns(genome)
    if check_backend(backend) == "compiled":
        _, trials = run_batch([genome], [genome.weights[None, :]], params, trajectories=True)
        return trials.row(0)  # type: ignore[union-attr]
    # A population of one: the same evaluation path as run_population, so that a trial
    # gives bit for bit what the same weights give inside a population (the batched path
    # of one network sums dense levels with BLAS, which may differ in the last bit).
    network = Network(genome, weights=genome.weights[np.newaxis, :])
    _check_outputs(genome)
    return run_policy(_network_policy(network, columns), params, batch=1).row(0)


def run_batch(
    genomes: Sequence[Genome],
    weights_list: Sequence[np.ndarray],
    params: CrawlerParams = DEFAULT_PARAMS,
    *,
    trajectories: bool = False,
) -> np.ndarray | tuple[np.ndarray, Trial]:
    """The fitness of every (genome, weight row) pair on the compiled backend:
    ``weights_list[i]`` holds the rows (P_i, len(genomes[i])) to try with genome i; the
    result has one fitness per pair, genome 0's rows first.  One compiled call runs all the
    trials (:mod:`.compiled`): the structures of a whole ES generation at once.

    With ``trajectories=True``, returns ``(fitness, trials)``, the batched :class:`Trial`
    of all pairs.  Each pair gives what :func:`run_population` gives for its row.
    """
    from ...evaluation.kernel import pack
    from .compiled import run_packed

    packed = pack(genomes, INPUTS, fed=_FED, unfed=_unfed)  # validates
    for genome in genomes:
        _check_outputs(genome)
    fitness, rec = run_packed(
        packed, weights_list, params, TOUCH_TOLERANCE, trajectories=trajectories
    )
    if rec is None:
        return fitness
    return fitness, Trial(fitness, rec[0], rec[1], rec[4].astype(np.int8), rec[2], rec[3])
