"""The task protocol: everything the evolution engine reads of a task, declared once.

A task names the network's inputs and its number of outputs, evaluates a batch of weight
vectors of one topology (one species of EANT's exploitation step, seed paper section 2) and
says when the task is solved.  One row of the batch costs one *interaction* (one trial or
episode; crawler contract, "Interactions and learned").

:class:`Task` is the base class of every task of eantlang.  Its class attributes are the
protocol's fields with their defaults; a task overrides those it needs:

============================  ============  ==========================================
field                         default       meaning
============================  ============  ==========================================
``name``                      (required)    as on the command line: ``crawler``, ``xor``
``inputs``                    (required)    input names, in the order values are fed
``outputs``                   (required)    number of network outputs
``activation``                ``"linear"``  activation of the initial structure's neurons
``initial_bias``              ``False``     a bias gene on each initial output neuron
``weight_scale``              ``2.0``       the scale of the weights the task needs
``optimise_outputs``          ``True``      evolve the output neurons' own weights
``target``                    ``None``      the fitness that solves the task (None: none)
``fitness_target``            ``target``    the target line of ``fitness.png`` (None: none)
``fitness_unit``              ``None``      what the fitness measures (``fitness.png``)
``interaction_unit``          ``"trials"``  what one interaction is (``fitness.png``'s x
                                            label: trials, evaluations, episodes)
``params``                    ``None``      the task's parameters (the crawler's
                                            :class:`~eantlang.tasks.crawler.CrawlerParams`)
``options``                   ``{}``        ``make_task(name, **options)`` rebuilds it
``episodes``                  ``1``         interactions one trial costs (gym: episodes)
``evolution_defaults``        ``{}``        the task's values of the engine's fields
                                            that a configuration leaves None
``ignores_seeds``             ``False``     ``evaluate`` ignores its seed (a deterministic
                                            task): the engine draws none and passes 0
``fitness_bound``             ``inf``       the largest fitness a trial can give: a
                                            checkpoint recording more is refused
============================  ============  ==========================================

and its methods: :meth:`Task.evaluate` (required), :meth:`Task.evaluate_many` (batched across
structures; by default a loop over ``evaluate``) and :meth:`Task.evaluate_all` (the same,
concatenated), :meth:`Task.initial` (the initial
structure; None for the engine's minimal network), :meth:`Task.test` (a held-out test of the
champion; None by default) and :meth:`Task.artifacts` (the task's own result files, e.g.
the crawler's waveforms).

A class of your own that does not derive from :class:`Task` still works: :func:`as_task`
reads it through these defaults (the one place where a task's attributes are looked up by
name).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model import Genome

if TYPE_CHECKING:
    from ..operators import IdSource

__all__ = ["DEFAULT_WEIGHT_SCALE", "Evaluation", "Task", "as_task", "network_key"]

#: The weight scale of a task that does not give its own: the crawler's linear, clipped
#: outputs need weights of several units (``examples/crawler_handmade.eant``: up to 30).
DEFAULT_WEIGHT_SCALE = 2.0


@dataclass(frozen=True, slots=True)
class Evaluation:
    """The result of evaluating P weight vectors: ``fitness`` (P,) float64, higher is
    better (NaN is the worst); ``solved`` (P,) bool, True where that trial solved the task."""

    fitness: np.ndarray
    solved: np.ndarray


class Task:
    """The base class of tasks: the fields the engine reads, with their defaults (see the
    module docstring's table), and the methods it calls.

    A subclass sets ``name``, ``inputs``, ``outputs`` and implements :meth:`evaluate`; it
    may set any other field (as a class attribute, an instance attribute or a property).
    """

    name: str
    inputs: tuple[str, ...]
    outputs: int
    #: The activation of the neurons of the engine's minimal initial structure.
    activation: str = "linear"
    #: Give each output neuron of the initial structure a bias gene (EANT2's bias).
    initial_bias: bool = False
    #: The scale of the weights: the ES' σ0 and the initial weights are half of it, CMA-ES'
    #: σ0 all of it (:meth:`eantlang.evolution.EvolutionConfig.for_task`).
    weight_scale: float = DEFAULT_WEIGHT_SCALE
    #: Evolve the output neurons' own weights too (EANT2 leaves them at 1).
    optimise_outputs: bool = True
    #: The fitness that solves the task, where it has one (informational for the engine,
    #: which reads ``Evaluation.solved``).
    target: float | None = None
    #: What the fitness measures, for the y label of ``fitness.png`` (None: unlabelled).
    fitness_unit: str | None = None
    #: What one interaction is, for the x label of ``fitness.png`` (gym: episodes).
    interaction_unit: str = "trials"
    #: The task's parameters, when it has a parameter record (the crawler's).
    params: Any = None
    #: Interactions (episodes) one trial costs: the engine counts ``episodes`` per row.
    episodes: int = 1
    #: The task's own values of engine parameters, for the fields of
    #: :data:`eantlang.evolution.config.TASK_FIELDS` that a configuration leaves None (any
    #: key of that table, e.g. ``exploitation_generations`` or ``stagnation_trials``);
    #: empty: the engine's.
    evolution_defaults: Mapping[str, Any] = MappingProxyType({})
    #: True for a deterministic task, whose :meth:`evaluate` ignores ``seed``: the engine
    #: then draws no task seeds (it passes 0), which changes no result of such a task.
    ignores_seeds: bool = False
    #: The largest finite fitness a trial of the task can give, from the task's definition
    #: (the crawler's arm, XOR's 4): a checkpoint that records a larger one was not written
    #: by a run of this task and is refused.  Infinite (no bound) by default.
    fitness_bound: float = math.inf

    def __getstate__(self) -> tuple[dict[str, Any], dict[str, dict]]:
        # A task sent to worker processes pickles; a mapping proxy (read-only parameters
        # such as ``evolution_defaults`` held by an instance) does not, so it goes as a dict.
        proxies = {k: dict(v) for k, v in self.__dict__.items() if type(v) is MappingProxyType}
        return {k: v for k, v in self.__dict__.items() if k not in proxies}, proxies

    def __setstate__(self, state: tuple[dict[str, Any], dict[str, dict]]) -> None:
        plain, proxies = state
        self.__dict__.update(plain)
        self.__dict__.update({k: MappingProxyType(v) for k, v in proxies.items()})

    @property
    def fitness_target(self) -> float | None:
        """The fitness drawn as the target line of ``fitness.png``: :attr:`target` unless
        the task says otherwise (XOR: None, since its solved test is not a fitness)."""
        return self.target

    @property
    def options(self) -> dict[str, Any]:
        """The options such that ``make_task(self.name, **self.options)`` makes this task
        again (how a run directory records its task); none by default."""
        return {}

    def evaluate(self, genome: Genome, weights: np.ndarray, seed: int) -> Evaluation:
        """Evaluate the topology of ``genome`` with each row of ``weights`` (shape
        ``(P, len(genome))``), one trial per row.  ``seed`` makes stochastic tasks
        reproducible; a deterministic task ignores it.  Must be a pure function of its
        arguments, so that any executor and worker count give the same result."""
        raise NotImplementedError(f"{type(self).__name__} does not implement evaluate()")

    def evaluate_many(
        self,
        genomes: Sequence[Genome],
        weights_list: Sequence[np.ndarray],
        seeds: Sequence[int],
    ) -> list[Evaluation]:
        """Evaluate several structures at once: ``evaluate(genomes[k], weights_list[k],
        seeds[k])`` for every k, in order.  A task with a compiled backend overrides it to
        batch across structures; the result must be the same."""
        if not len(genomes) == len(weights_list) == len(seeds):
            raise ValueError(
                "evaluate_many: expected as many weight batches and seeds as genomes but got "
                f"{len(genomes)} genomes, {len(weights_list)} batches, {len(seeds)} seeds"
            )
        return [
            self.evaluate(g, w, s) for g, w, s in zip(genomes, weights_list, seeds, strict=True)
        ]

    def evaluate_all(
        self,
        genomes: Sequence[Genome],
        weights_list: Sequence[np.ndarray],
        seeds: Sequence[int],
    ) -> Evaluation:
        """Every trial of :meth:`evaluate_many` in one flat :class:`Evaluation`: genome 0's
        rows, then genome 1's, ... (by default :meth:`evaluate_many`, concatenated).  A task
        with a compiled backend overrides it to skip the splitting; the same result."""
        evaluations = self.evaluate_many(genomes, weights_list, seeds)
        fitness = [
            np.asarray(ev.fitness, dtype=np.float64).reshape(len(w))
            for ev, w in zip(evaluations, weights_list, strict=True)
        ]
        solved = [
            np.asarray(ev.solved, dtype=bool).reshape(len(w))
            for ev, w in zip(evaluations, weights_list, strict=True)
        ]
        if not fitness:
            return Evaluation(np.zeros(0), np.zeros(0, dtype=bool))
        return Evaluation(np.concatenate(fitness), np.concatenate(solved))

    def initial(self, ids: IdSource, rng: np.random.Generator) -> Genome | None:
        """The initial structure of a run, drawing new gene ids from ``ids`` and random
        numbers from ``rng``; None (the default) for the engine's minimal network: one
        neuron of :attr:`activation` per output reading every input."""
        return None

    def test(self, genome: Genome, seed: int) -> dict[str, Any] | None:
        """A held-out test of a run's champion (gym: fresh episodes): a dict of JSON values
        for ``summary.json`` with a key ``passed`` (a run counts as solved only if it
        passes), or None (the default) for a task without one."""
        return None

    def artifacts(self, best: Genome, out: str | Path) -> list[str]:
        """Write the task's own result files for the best controller ``best`` into the
        run directory ``out`` (atomically, a function of ``best`` alone); returns their
        names.  None by default; the crawler writes ``waveforms.png``."""
        return []


class _Adapted(Task):
    """A task object that does not derive from :class:`Task`, seen through its defaults."""

    def __init__(self, inner: object) -> None:
        self.inner = inner
        self.name = inner.name  # type: ignore[attr-defined]
        self.inputs = tuple(inner.inputs)  # type: ignore[attr-defined]
        self.outputs = inner.outputs  # type: ignore[attr-defined]
        fields = (
            "activation",
            "initial_bias",
            "weight_scale",
            "optimise_outputs",
            "fitness_unit",
            "interaction_unit",
        )
        for field in (*fields, "episodes", "evolution_defaults", "ignores_seeds", "fitness_bound"):
            if hasattr(inner, field):
                setattr(self, field, getattr(inner, field))
        self.target = getattr(inner, "target", None)
        self.params = getattr(inner, "params", None)

    @property
    def fitness_target(self) -> float | None:
        return getattr(self.inner, "fitness_target", self.target)

    def __repr__(self) -> str:
        return repr(self.inner)

    @property
    def options(self) -> dict[str, Any]:
        return dict(getattr(self.inner, "options", None) or {})

    def evaluate(self, genome: Genome, weights: np.ndarray, seed: int) -> Evaluation:
        return self.inner.evaluate(genome, weights, seed)  # type: ignore[attr-defined]

    def evaluate_many(self, genomes, weights_list, seeds) -> list[Evaluation]:
        many = getattr(self.inner, "evaluate_many", None)
        if many is not None:
            return list(many(genomes, weights_list, seeds))
        return super().evaluate_many(genomes, weights_list, seeds)

    def initial(self, ids: IdSource, rng: np.random.Generator) -> Genome | None:
        make = getattr(self.inner, "initial", None)
        return None if make is None else make(ids=ids, rng=rng)

    def test(self, genome: Genome, seed: int) -> dict[str, Any] | None:
        held_out = getattr(self.inner, "test", None)
        return None if held_out is None else held_out(genome, seed)

    def artifacts(self, best: Genome, out: str | Path) -> list[str]:
        write = getattr(self.inner, "artifacts", None)
        return [] if write is None else list(write(best, out))


def as_task(task: object, *, where: str = "evolve") -> Task:
    """``task`` as a :class:`Task`: itself when it derives from :class:`Task`, else an
    adapter reading its attributes through the protocol's defaults.  Raises ``TypeError``
    naming the first missing required attribute (``name``, ``inputs``, ``outputs``,
    ``evaluate``)."""
    if isinstance(task, Task):
        return task
    for attr in ("name", "inputs", "outputs", "evaluate"):
        if not hasattr(task, attr):
            raise TypeError(f"{where}: the task {task!r:.60} has no {attr!r} (see Task)")
    return _Adapted(task)


def network_key(genome: Genome) -> tuple:
    """A network's identity, for the test results a task keeps: its genes, inputs, default
    activation, outputs and its weights' bytes (which also tell 0.0 from -0.0); its name
    left out."""
    return (
        genome.genes,
        genome.inputs,
        genome.activation,
        genome.outputs,
        genome.weights.tobytes(),
    )
