"""The XOR task: the classic benchmark of neuroevolution (Kassahun's thesis §5.4.1).

Two inputs ``a``, ``b`` in {0, 1}, one output.  The initial structures use sigmoid neurons
(``activation = "sigmoid"``), so the output is ``w · σ(s)`` for the output neuron's own
weight ``w``.  One evaluation (one interaction) is one network shown all four patterns,
each from a reset state (a recurrent jumper reads 0).  The fitness is
``4 − Σ (y − t)²`` over the four patterns (higher is better, 4 at a perfect fit; NaN
outputs give NaN, the worst).  A network solves XOR when all four outputs lie on the right
side of 0.5: above for (0, 1) and (1, 0), below for (0, 0) and (1, 1).

The initial structure is the thesis' minimal one: the output neuron reads ``a``, ``b`` and
a bias (``initial_bias``); hidden neurons come from structural mutation.  The thesis
reports EANT needing 1,234 evaluations on average over 100 runs (NEAT: 4,755).
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np

from ..model import Genome
from .base import Evaluation, Task
from .options import TaskKind

__all__ = ["KIND", "PATTERNS", "TARGETS", "XorTask"]

#: The four input patterns (a, b) and the wanted outputs.
PATTERNS: np.ndarray = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
TARGETS: np.ndarray = np.array([0.0, 1.0, 1.0, 0.0])


class XorTask(Task):
    """XOR as a task of :mod:`eantlang.tasks.base`: deterministic (``seed`` is ignored);
    no options."""

    name = "xor"
    inputs: tuple[str, ...] = ("a", "b")
    outputs = 1
    activation = "sigmoid"
    #: The output neuron's own weight stays 1, so the output stays in (0, 1).
    optimise_outputs = False
    #: Sigmoid neurons saturate: weights start and move at half the default scale (the
    #: ES' σ0 and the initial weights 0.5, CMA-ES' σ0 1; ``EvolutionConfig.for_task``).
    #: With the crawler's, the minimal network's weights grow until it gives three right
    #: answers of four with outputs of exactly 0 and 1, where no new neuron can change
    #: the fitness any more: 38 of 300 runs, against none of 900 with this scale
    #: (``bench/evolve.py``, seeds 2000–2299; 1000–1299, 2000–2299 and 3000–3299).
    weight_scale = 1.0
    #: The initial structure is the minimal network of the thesis — one output neuron
    #: reading ``a`` and ``b`` — with a bias gene, as EANT2's networks have.
    initial_bias = True
    #: A restart after 1,000 evaluations without progress (``stagnation_trials``): a run
    #: whose minimal network saturated at three right answers of four starts over
    #: (docs/evolution.md; seeds 1200-1799: 599/600 solved without, 600/600 with).
    evolution_defaults = MappingProxyType({"stagnation_trials": 1000})
    #: The fitness of a perfect network (solving needs only the right side of 0.5).
    target = 4.0
    #: No fitness solves XOR (the four answers' sides of 0.5 do): no target line in plots.
    fitness_target = None
    #: ``4 − Σ (y − t)²`` with the sum of squares >= 0: no trial gives more than 4.
    fitness_bound = 4.0
    fitness_unit = "4 − sum of squared errors"
    #: Deterministic: the engine draws no task seeds for it.
    ignores_seeds = True

    def __repr__(self) -> str:
        return "XorTask()"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, XorTask)

    __hash__ = object.__hash__

    def outputs_of(self, genome: Genome, weights: np.ndarray) -> np.ndarray:
        """The network outputs, shape (P, 4): row p holds the outputs of weight vector p on
        the four patterns, each evaluated from a reset state."""
        from ..evaluation import Network

        w = _weights(genome, weights)
        columns = _columns(genome)
        network = Network(genome, weights=w)
        out = np.empty((w.shape[0], len(PATTERNS)))
        for k, pattern in enumerate(PATTERNS):
            network.reset()
            y = np.asarray(network.step(pattern[columns]), dtype=np.float64)
            out[:, k] = y.reshape(w.shape[0], -1)[:, 0]
        return out

    def evaluate(self, genome: Genome, weights: np.ndarray, seed: int) -> Evaluation:
        """One evaluation per row of ``weights`` (P, len(genome)): fitness ``4 − SSE``;
        solved where every output is on the right side of 0.5."""
        y = self.outputs_of(genome, weights)
        with np.errstate(over="ignore", invalid="ignore"):
            fitness = 4.0 - np.sum((y - TARGETS) ** 2, axis=1)
        right = np.where(TARGETS > 0.5, y > 0.5, y < 0.5)
        solved = np.all(right, axis=1) & np.isfinite(fitness)
        return Evaluation(np.where(np.isfinite(fitness), fitness, np.nan), solved)


def _weights(genome: Genome, weights: np.ndarray) -> np.ndarray:
    from ..errors import InputError

    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != len(genome):
        raise InputError(f"xor: expected weights of shape (P, {len(genome)}) but got {w.shape}")
    if genome.n_outputs != 1:
        raise InputError(f"xor: the network must have 1 output but has {genome.n_outputs}")
    return w


def _columns(genome: Genome) -> np.ndarray:
    from ..errors import InputError

    names = XorTask.inputs
    unknown = [n for n in genome.inputs if n not in names]
    if unknown:
        raise InputError(f"xor: the network reads input {unknown[0]!r}; XOR's inputs are a, b")
    return np.array([names.index(n) for n in genome.inputs], dtype=np.intp)


#: XOR in the registry of tasks (:mod:`eantlang.tasks.registry`): no options.
KIND = TaskKind("xor", (), lambda name, options, allow_imports: XorTask())
