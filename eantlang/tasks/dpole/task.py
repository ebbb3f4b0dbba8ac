"""The double pole as tasks of the evolution engine: ``dpole`` and ``dpole-nv``.

Specified in ``docs/dpole.md``; the thesis' Table 5.1 compares EANT with CE, ESP,
NEAT and CMA-ES on both (Kassahun's thesis §5.4.2).

- ``dpole`` (Markov): inputs ``x x_dot theta1 theta1_dot theta2 theta2_dot``; one evaluation
  is one trial of at most 100,000 actions from s0; fitness T, solved at T = 100,000.
- ``dpole-nv`` (non-Markov): inputs ``x theta1 theta2``; one evaluation is one trial of at
  most 1,000 actions scored by Gruau's damping fitness.  After each generation — here each
  evaluated batch, i.e. one ES generation of one structure — its best network by f (the
  first of the best) is tested without velocities: 100,000 actions from s0, and if it
  balances throughout, the 625 starts of the generalisation grid.  A score of at least 200
  solves the task, and that network's trial is the solving evaluation, so the engine counts
  the f-evaluations up to and including it (NEAT's pop × (gen − 1) + index).  The tests are
  not evaluations: they cost no interactions.

Both tasks are deterministic (``seed`` is ignored).  ``backend="compiled"`` (default) runs
whole trials in numba (:mod:`eantlang.tasks.dpole.compiled`), ``"numpy"`` steps the numpy
network action by action (:func:`eantlang.tasks.dpole.trial.run_population`).
"""

from __future__ import annotations

import math
import os
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from ...model import Genome
from ..base import Evaluation, Task, network_key
from . import physics
from .champion import _KNOWN, ChampionTests
from .spec import (
    DAMPING_STEPS,
    INPUTS,
    INPUTS_NV,
    MARKOV_STEPS,
    TEST_STEPS,
    DoublePoleError,
    generalization_starts,
)
from .trial import run_population, run_trial

__all__ = ["BACKENDS", "DPOLE_EVOLUTION", "DPOLE_NV_EVOLUTION", "DoublePoleTask"]

#: The engine's parameters of ``dpole`` and of ``dpole-nv`` (``Task.evolution_defaults``;
#: the values, their grids and the tuning seeds are in docs/dpole.md, "Tuning").
DPOLE_EVOLUTION: dict[str, Any] = {
    **{"strategy": "cmaes", "cmaes_carry": True, "cmaes_popsize": 28, "initial_structures": 1},
    **{"exploitation_generations": 20, "p_m": 0.05, "force_mutation": False},
    **{"max_structures": 2, "stagnation_trials": 500},
}
DPOLE_NV_EVOLUTION: dict[str, Any] = {
    **{"strategy": "cmaes", "cmaes_carry": True, "cmaes_sigma0": 1.0, "stagnation_trials": 2000}
}
#: The ways to run trials: whole trials compiled (numba), or the numpy network.
BACKENDS: tuple[str, ...] = ("compiled", "numpy")


class DoublePoleTask(ChampionTests, Task):
    """Double pole balancing with velocities (``dpole``) or without (``dpole-nv``).

    The initial structure is the minimal one: the output neuron reads every input, no
    bias.  The output is a ``tanh`` neuron whose own weight stays 1, so that the force
    ``10·tanh(s)`` is smooth and inside ±10 N (Igel's and Shark's networks).
    """

    outputs = 1
    activation = "tanh"
    fitness_unit = "actions balanced"
    interaction_unit = "evaluations"
    #: No bias gene (tuned on seeds >= 1000, docs/dpole.md "Tuning": a controller that
    #: balances is odd in the state, and a bias is one more weight to search).
    initial_bias = False
    optimise_outputs = False
    #: Every trial starts from s0 (the champion tests from their own starts): no seed.
    ignores_seeds = True

    def __init__(self, velocities: bool = True, *, backend: str = "compiled") -> None:
        if type(velocities) is not bool:
            raise DoublePoleError(f"double pole: expected a bool but got velocities={velocities!r}")
        if backend not in BACKENDS:
            raise DoublePoleError(
                f"double pole: expected backend in {BACKENDS} but got backend={backend!r}"
            )
        self.velocities = velocities
        self.backend = backend
        self.name = "dpole" if velocities else "dpole-nv"
        self.inputs: tuple[str, ...] = INPUTS if velocities else INPUTS_NV
        #: The Markov fitness that solves (None: solving is the champion's test).
        self.target: float | None = float(MARKOV_STEPS) if velocities else None
        #: The largest fitness a trial gives.  With velocities the fitness is T, the
        #: actions balanced, of at most MARKOV_STEPS.  Without, it is Gruau's damping
        #: fitness 0.1 · T/1000 + 0.9 · 0.75 / Σ (spec.damping_fitness): its first term is
        #: at most 0.1, but Σ, the sum of |x| + |ẋ| + |θ1| + |θ̇1| over the last 100
        #: states, has no lower bound above 0 (a controller that brings the cart and the
        #: first pole to rest makes it as small as it likes), so neither has the fitness.
        self.fitness_bound: float = float(MARKOV_STEPS) if velocities else math.inf
        if not velocities:
            self.fitness_unit = "Gruau's damping fitness"
        self.weight_scale = 2.0
        self.evolution_defaults = MappingProxyType(
            DPOLE_EVOLUTION if velocities else DPOLE_NV_EVOLUTION
        )
        self.steps = MARKOV_STEPS if velocities else DAMPING_STEPS
        self._tested: tuple[Genome, dict[str, Any]] | None = None
        # The T of solving Markov trials by network (see network_key and _remember).
        self._known: OrderedDict[tuple, int] = OrderedDict()
        # The perturbed tests of networks tested before (a solving evaluation's, then the
        # champion's own test): computed once.
        self._perturbed: OrderedDict[tuple, tuple[int, ...]] = OrderedDict()
        # The order of the batch champions' tests (_solves): only what they cost depends
        # on it.  Each start's T in the latest test that ran it, and which test goes first.
        self._grid_key = np.zeros(len(generalization_starts()))
        self._grid_first = 0

    @property
    def options(self) -> dict[str, object]:
        """The options to rebuild this task with :func:`eantlang.tasks.registry.make_task`."""
        return {} if self.backend == "compiled" else {"backend": self.backend}

    def __repr__(self) -> str:
        return f"DoublePoleTask(velocities={self.velocities!r}, backend={self.backend!r})"

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, DoublePoleTask)
            and other.velocities == self.velocities
            and other.backend == self.backend
        )

    __hash__ = object.__hash__

    # -- running trials ------------------------------------------------------------------

    def run(
        self,
        genomes: Sequence[Genome],
        weights_list: Sequence[np.ndarray],
        *,
        starts: np.ndarray | None = None,
        steps: int | None = None,
        velocities: bool | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(balanced, damping)`` of every (genome, weight row) pair (genome 0's rows first),
        from ``starts`` (pairs, 6) or s0, for at most ``steps`` actions (default the task's),
        observed with or without velocities (default the task's)."""
        velocities = self.velocities if velocities is None else velocities
        steps = self.steps if steps is None else steps
        ws = [np.atleast_2d(np.asarray(w, dtype=np.float64)) for w in weights_list]
        n = sum(len(w) for w in ws)
        if starts is None:
            starts = np.tile(np.array(physics.START), (n, 1))
        if self.backend == "compiled":
            from .compiled import run_pairs

            return run_pairs(genomes, ws, starts, velocities=velocities, steps=steps)
        out_b, out_d = [], []
        k = 0
        for genome, w in zip(genomes, ws, strict=True):
            b, d = run_population(
                genome, w, velocities=velocities, steps=steps, start=starts[k : k + len(w)]
            )
            out_b.append(b)
            out_d.append(d)
            k += len(w)
        return np.concatenate(out_b), np.concatenate(out_d)

    # -- the protocol ----------------------------------------------------------------------

    def evaluate(self, genome: Genome, weights: np.ndarray, seed: int) -> Evaluation:
        """One trial per row of ``weights`` (P, len(genome)); see the module documentation
        for fitness and solving."""
        return self.evaluate_many([genome], [weights], [seed])[0]

    def evaluate_many(
        self,
        genomes: Sequence[Genome],
        weights_list: Sequence[np.ndarray],
        seeds: Sequence[int],
    ) -> list[Evaluation]:
        """:meth:`evaluate` of several structures at once (one compiled call for all)."""
        ws = [np.asarray(w, dtype=np.float64) for w in weights_list]
        for genome, w in zip(genomes, ws, strict=True):
            if w.ndim != 2 or w.shape[1] != len(genome):
                raise DoublePoleError(
                    f"{self.name}: expected weights of shape (P, {len(genome)}) but got {w.shape}"
                )
        ends = None
        if self.backend == "compiled":
            from .compiled import run_pairs

            n = sum(len(w) for w in ws)
            starts = np.tile(np.array(physics.START), (n, 1))
            balanced, damping, ends = run_pairs(
                genomes, ws, starts, velocities=self.velocities, steps=self.steps, ends=True
            )
        else:
            balanced, damping = self.run(genomes, ws)
        out = []
        k = 0
        for genome, w in zip(genomes, ws, strict=True):
            b, d = balanced[k : k + len(w)], damping[k : k + len(w)]
            if self.velocities:
                solved = b == MARKOV_STEPS
                for i in np.flatnonzero(solved):
                    # The champion's 100,000-action test repeats this trial: known.
                    winner = genome.with_weights(w[i])
                    self._remember(winner, MARKOV_STEPS)
                    if self.robust(winner):
                        break  # the first solving trial; those after it do not count
                    solved[i] = False  # its balance hangs on the last bits: not solved
                out.append(Evaluation(b.astype(np.float64), solved))
                k += len(w)
                continue
            solved = np.zeros(len(w), dtype=bool)
            if len(w):
                best = int(np.argmax(d))  # the first of the best; f is never NaN
                row = k + best
                state = ends.states[row] if ends is not None else np.zeros(6)
                net = ends.nets[row] if ends is not None else np.zeros(1)
                solved[best] = self._solves(genome.with_weights(w[best]), int(b[best]), state, net)
            out.append(Evaluation(d.copy(), solved))
            k += len(w)
        return out

    def _remember(self, genome: Genome, balanced: int) -> None:
        """Keep the T of ``genome``'s trial of the Markov task from s0 (its fitness)."""
        self._known[network_key(genome)] = balanced
        if len(self._known) > _KNOWN:
            self._known.popitem(last=False)

    def test(self, best: Genome, seed: int = 0) -> dict[str, Any]:
        """The tests of a run's champion ``best``, which ``summary.json`` records (the
        engine's held-out test hook; ``seed`` is not needed: the task is deterministic):
        ``test_balanced``, T of its trial of ``test_actions`` = 100,000 actions from s0,
        ``test_perturbed``, T of the same test with the forces scaled by 1 ± 2^-40, and
        ``generalization``, its score of the 625 starts, all observed as the task observes;
        ``passed`` the task's solving criterion (T = 100,000 in all three long tests; also a
        score of at least 200 without velocities)."""
        cached = self._tested
        if cached is not None and cached[0] == best:
            return dict(cached[1])
        test = self.champion_test(best, early=False)
        passed = test["solved"]
        out = {
            "test_actions": TEST_STEPS,
            "test_balanced": test["test_balanced"],
            "test_perturbed": test["perturbed"],
            "generalization": test["generalization"],
            "generalization_starts": len(generalization_starts()),
            "passed": bool(passed),
        }
        # The engine asks once per run, artifacts() may ask again: computed once.
        self._tested = (best, out)
        return dict(out)

    def artifacts(self, best: Genome, out: str | os.PathLike[str]) -> list[str]:
        """Write ``dpole.png``: the champion's cart position and pole angles over its
        trial from s0 (the first 1,000 actions)."""
        from ...fileio import atomic_path
        from .plots import plot_trial

        trial = run_trial(best, velocities=self.velocities, steps=TEST_STEPS, backend=self.backend)
        with atomic_path(Path(out) / "dpole.png") as tmp:
            plot_trial(trial, tmp, title=f"EANT champion on {self.name}")
        return ["dpole.png"]
