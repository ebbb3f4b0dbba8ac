"""The crawler as a task of the evolution engine (:class:`eantlang.tasks.base.Task`).

Seed paper section 3 and ``docs/crawler.md`` ("What the paper leaves open"): one trial
of N steps is one interaction; a trial solves the task when its fitness reaches
``target_fraction · v*`` (:func:`~eantlang.tasks.crawler.optimum.optimal_velocity`).  The
task's own result file is figure 9(c), the waveforms of the best controller's trial
(:meth:`CrawlerTask.artifacts`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from ...evaluation.backends import DEFAULT_BACKEND, check_backend
from ...fileio import atomic_path
from ...model import Genome
from ..base import Evaluation, Task
from ..options import BACKEND, MAX_STEPS, Int, Number, Option, Pair, TaskKind
from .optimum import optimal_velocity
from .physics import DEFAULT_PARAMS, INPUTS, CrawlerError, CrawlerParams
from .trial import run_batch, run_population, run_trial

__all__ = ["KIND", "OPERATION_WEIGHTS", "OPTIONS", "CrawlerTask"]

#: The crawler's structural operations (``Task.operation_weights``): a recurrent jumper
#: 12 times as likely as each of the other four.  A reactive controller of the minimal
#: structure mostly makes one stroke and stops (fitness ~0.47 cm/step, a plateau where the
#: ES sees no gradient); a recurrent jumper gives an output memory, and is the operation
#: that most often turns such a controller into a gait (docs/evolution.md, "The crawler's
#: plateau").  Tuned on seeds 1000-1199 (grid 1, 2, 3, 6, 12, 24, recurrent alone).
OPERATION_WEIGHTS: dict[str, float] = {
    "add-recurrent": 12.0,
    "add-forward": 1.0,
    "add-subnetwork": 1.0,
    "add-bias": 1.0,
    "remove-connection": 1.0,
}

#: The crawler's default ``target``: the fraction of v* that counts as learned.
TARGET_FRACTION = 0.8

#: The schema of the options of ``make_task("crawler", ...)``: the :class:`CrawlerParams`
#: fields a user may set, ``target`` (the fraction of v* that counts as learned) and
#: ``backend``.
SCHEMA: tuple[Option, ...] = (
    Option(
        "delta_max",
        Number(0.0, low_open=True, what="a number of degrees"),
        DEFAULT_PARAMS.delta_max,
        "largest joint change per time step, degrees",
        "--delta-max",
        "DEG",
    ),
    Option(
        "steps",
        Int(1, MAX_STEPS, "a number of steps"),
        DEFAULT_PARAMS.steps,
        "time steps per trial",
        "--steps",
        "N",
    ),
    Option("theta0", Pair(), DEFAULT_PARAMS.theta0, "start pose, degrees", "--theta0", "T1,T2"),
    Option(
        "target",
        Number(0.0, 1.0, low_open=True, what="a fraction"),
        TARGET_FRACTION,
        "the fraction of v* that counts as learned, in (0, 1]",
        "--target",
        "FRACTION",
    ),
    BACKEND,
)
#: The names of the options (``make_task("crawler", **options)``).
OPTIONS: tuple[str, ...] = tuple(o.name for o in SCHEMA)
_PARAMS = OPTIONS[:3]


def fitness_bound(params: CrawlerParams) -> float:
    """The largest fitness a crawler trial can give, in cm per step, from the arm's geometry.

    The fitness is the mean of the steps' rewards ``dx(θ(t)) − dx(θ(t+1))`` (0 when the tip
    does not touch), ``dx = l1 sin θ1 + l2 sin θ2``.  Joint j moves by at most δmax in one
    step (the joint limits only shorten a move) and stays in its range, and
    ``|sin a − sin b| <= min(|a − b|, 2)``: so ``l_j · sin θj`` changes by at most
    ``l_j · min(δmax, hi_j − lo_j, 2 rad)`` per step, and no step's reward, nor their mean,
    exceeds the sum over both joints.  A relative 1e-9 covers the rounding of the
    arithmetic (the defaults: 54 cm × 10° = 9.42478 cm per step; v* is 2.2)."""
    bound = 0.0
    for length, (lo, hi) in ((params.l1, params.theta1_range), (params.l2, params.theta2_range)):
        bound += length * min(math.radians(params.delta_max), math.radians(hi - lo), 2.0)
    return bound * (1 + 1e-9)


def _make(name: str, options: dict[str, Any], allow_imports: bool) -> Task:
    options = dict(options)
    target = options.pop("target", TARGET_FRACTION)
    backend = options.pop("backend", DEFAULT_BACKEND)
    if "theta0" in options:
        options["theta0"] = tuple(options["theta0"])
    return CrawlerTask(CrawlerParams(**options), target_fraction=target, backend=backend)


#: The crawler in the registry of tasks (:mod:`eantlang.tasks.registry`).
KIND = TaskKind("crawler", SCHEMA, _make)


class CrawlerTask(Task):
    """The crawler as a task for the evolution engine (:class:`eantlang.tasks.base.Task`).

    A trial solves the task when its fitness reaches ``target_fraction · v*``
    (contract, "Interactions and learned"); ``v_star`` is :func:`optimal_velocity` and
    ``target`` the fitness to reach.  Deterministic: ``seed`` is ignored.  Linear neurons,
    the default weight scale (2) and every weight evolved: the protocol's defaults.

    ``backend``: ``"compiled"`` (default; :meth:`evaluate_many` then runs every structure's
    trials in one compiled call) or ``"numpy"``.  Both give the same bits for linear
    networks (the crawler's own); a network started from a genome of other activations
    (``eant evolve --from``) may differ in the last bit, so the backend is an option of the
    task (recorded when it is not the default), as the double pole's: a resumed run
    evaluates on the backend it started on.
    """

    name = "crawler"
    inputs: tuple[str, ...] = INPUTS
    outputs = 2
    params: CrawlerParams
    fitness_unit = "average velocity, cm per step"
    #: Deterministic (``seed`` is ignored): the engine draws no task seeds for it.
    ignores_seeds = True
    #: The engine's fields the crawler chooses (``EvolutionConfig.for_task``): its
    #: structural operations (:data:`OPERATION_WEIGHTS`) and a restart after 500 trials
    #: without progress, then after 1,000, 2,000, ... while none comes (``stagnation_trials``,
    #: ``stagnation_growth``; docs/evolution.md, "The crawler's plateau").
    evolution_defaults = MappingProxyType(
        {
            "operation_weights": OPERATION_WEIGHTS,
            "stagnation_trials": 500,
            "stagnation_growth": 2.0,
        }
    )

    def __init__(
        self,
        params: CrawlerParams = DEFAULT_PARAMS,
        target_fraction: float = TARGET_FRACTION,
        backend: str = DEFAULT_BACKEND,
    ):
        self.backend = check_backend(backend, "CrawlerTask")
        if not isinstance(params, CrawlerParams):
            raise TypeError(f"CrawlerTask: expected CrawlerParams but got params={params!r}")
        if (
            isinstance(target_fraction, bool)
            or not isinstance(target_fraction, (int, float))
            or not math.isfinite(target_fraction)
            or target_fraction <= 0
        ):
            raise CrawlerError(
                "CrawlerTask: expected a positive finite fraction of v* but got "
                f"target_fraction={target_fraction!r}"
            )
        self.params = params
        self.target_fraction = float(target_fraction)
        self.v_star = optimal_velocity(params)
        self.target = self.target_fraction * self.v_star
        self.fitness_bound = fitness_bound(params)

    def __repr__(self) -> str:
        return f"CrawlerTask({self.params!r}, target_fraction={self.target_fraction!r})"

    @property
    def options(self) -> dict[str, Any]:
        """The options of ``make_task("crawler", ...)`` that make this task again: the
        parameters among :data:`OPTIONS` that differ from the defaults, ``target``, and
        ``backend`` when it is not the default.  (Other parameters, such as the link
        lengths, are not options: a task with those changed is rebuilt by passing it to
        :func:`eantlang.evolution.resume`.)"""
        default = CrawlerParams()
        out: dict[str, Any] = {}
        for name in _PARAMS:
            value = getattr(self.params, name)
            if value != getattr(default, name):
                out[name] = list(value) if isinstance(value, tuple) else value
        out["target"] = self.target_fraction
        if self.backend != DEFAULT_BACKEND:
            out["backend"] = self.backend
        return out

    def evaluate(self, genome: Genome, weights: np.ndarray, seed: int) -> Evaluation:
        """One trial per row of ``weights`` (P, len(genome)); solved where the fitness
        reaches :attr:`target`."""
        fitness = np.asarray(run_population(genome, weights, self.params, backend=self.backend))
        return Evaluation(fitness, fitness >= self.target)

    def evaluate_many(
        self, genomes: Sequence[Genome], weights_list: Sequence[np.ndarray], seeds: Sequence[int]
    ) -> list[Evaluation]:
        """:meth:`evaluate` of each genome with its weights; on the compiled backend all
        the trials in one compiled call."""
        if self.backend != "compiled":
            return super().evaluate_many(genomes, weights_list, seeds)
        if not len(genomes) == len(weights_list) == len(seeds):
            return super().evaluate_many(genomes, weights_list, seeds)  # its error
        fitness = np.asarray(run_batch(genomes, weights_list, self.params))
        out = []
        start = 0
        for w in weights_list:
            f = fitness[start : start + len(w)]
            start += len(w)
            out.append(Evaluation(f, f >= self.target))
        return out

    def evaluate_all(
        self, genomes: Sequence[Genome], weights_list: Sequence[np.ndarray], seeds: Sequence[int]
    ) -> Evaluation:
        """:meth:`evaluate_many`'s trials concatenated; on the compiled backend as the one
        compiled call gives them."""
        if self.backend != "compiled" or not len(genomes) == len(weights_list) == len(seeds):
            return super().evaluate_all(genomes, weights_list, seeds)
        fitness = np.asarray(run_batch(genomes, weights_list, self.params))
        return Evaluation(fitness, fitness >= self.target)

    def artifacts(self, best: Genome, out: str | Path) -> list[str]:
        """Figure 9(c) for the best controller: ``waveforms.png``, the joint angles and the
        touch sensor of its trial."""
        from .plots import plot_waveforms

        name = "waveforms.png"
        with atomic_path(Path(out) / name) as tmp:
            trial = run_trial(best, self.params, backend=self.backend)
            plot_waveforms(trial, tmp, title="Best controller")
        return [name]
