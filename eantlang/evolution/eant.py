"""EANT behind ask/tell: :class:`EANT`, the one implementation of the engine's loop.

pycma's and evosax's interface for EANT's two time-scales: :meth:`EANT.ask` gives the
trials of one *batch* — the offspring of one ES generation (or CMA-ES' asks) of every
structure of the current exploration generation, structure after structure, each a
:class:`Candidate` (the structure, one weight vector, the task seed) — and
:meth:`EANT.tell` takes their fitness (and their solved flags).  After the exploration
generation's last batch, :meth:`tell` ranks the structures and explores (thesis
§5.3.5–5.3.6); the next :meth:`ask` is the first batch of the next generation.
:func:`eantlang.evolution.evolve` is this loop, with the batches evaluated by the task in
this process or through an executor (:mod:`.parallel`) and observers told after every
generation.

The batch order is the engine's counting order (ES generation, structure, row): when a
trial solves the task, the run's ``interactions`` is its position in that order plus every
trial of earlier generations.  A generation in which a trial solves is told to its end (the
structures' phases are independent; the trials after the solving one are evaluated, count
no interaction, and shape the population the run ends with), then the run is finished —
unless ``keep_going``, which counts every trial and goes on to the budget.

The state of an :class:`EANT` is JSON (:meth:`EANT.to_json`): the run's state at the start
of the current exploration generation (the checkpoint's document) and the batches told
since; :meth:`EANT.from_json` rebuilds it and tells them again (every random number is a
function of that state, so the strategies ask the same candidates), resuming to the same
result bit for bit.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model import Genome
from ..tasks.base import Task, as_task
from .checkpoint import RunState
from .config import EvolutionConfig
from .exploitation import Phase
from .exploration import explore
from .parallel import Request, count, generation_jobs, generation_steps
from .population import check_initial, initial_state
from .records import GenerationRecord, Result, Species, nan_to_none, none_to_nan
from .rundir import RunError

__all__ = ["EANT", "STOP", "Candidate"]

_FORMAT = "eantlang-eant"
_VERSION = 1


class _Stop:
    """The value a callback or an observer's ``generation`` returns to stop the run."""

    _instance: _Stop | None = None

    def __new__(cls) -> _Stop:
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "eantlang.STOP"

    def __reduce__(self) -> str:
        return "STOP"


#: Returned by a callback (or an :class:`~.observers.Observer`'s ``generation``): the run
#: ends after this generation, finished, with its result files written.
STOP = _Stop()


@dataclass(frozen=True, slots=True)
class Candidate:
    """One trial to evaluate: the ``structure`` (a genome), one full weight vector
    ``weights`` (one weight per gene) and the task ``seed`` of the trial.  ``genome`` is
    the structure with these weights."""

    structure: Genome
    weights: np.ndarray
    seed: int

    @property
    def genome(self) -> Genome:
        return self.structure.with_weights(self.weights)


def prepare(
    task: Any, config: EvolutionConfig | None, seed: object, initial: Genome | None
) -> tuple[Task, EvolutionConfig]:
    """A run's arguments checked: the task adapted (:func:`~eantlang.tasks.base.as_task`)
    and the configuration (default :class:`EvolutionConfig()`) resolved for it — the task's
    step sizes and initial weight scale, recorded in ``settings.json`` as used."""
    config = EvolutionConfig() if config is None else config
    if not isinstance(config, EvolutionConfig):
        raise TypeError(f"evolve: expected an EvolutionConfig but got config={config!r:.60}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise RunError(f"evolve: expected an int >= 0 but got seed={seed!r}")
    task = as_task(task)
    if initial is not None:
        check_initial(initial, task)
    return task, config.for_task(task)


class EANT:
    """EANT on ``task`` (a :class:`~eantlang.tasks.base.Task`, or an object
    :func:`~eantlang.tasks.base.as_task` adapts) under ``config`` (default
    :class:`EvolutionConfig()`) from ``seed``; ``initial``: a genome to start from (see
    :func:`~eantlang.evolution.evolve`).

    ::

        eant = EANT(task, EvolutionConfig(budget=2_000), seed=0)
        while not eant.done:
            candidates = eant.ask()
            eant.tell([my_fitness(c.genome) for c in candidates])
        print(eant.result.best_fitness)
    """

    def __init__(
        self,
        task: Any,
        config: EvolutionConfig | None = None,
        *,
        seed: int = 0,
        initial: Genome | None = None,
    ) -> None:
        task, config = prepare(task, config, seed, initial)
        self._setup(task, config, initial_state(task, config, seed, initial), initial)

    @classmethod
    def from_state(
        cls, task: Task, config: EvolutionConfig, state: RunState, initial: Genome | None = None
    ) -> EANT:
        """The run continued from ``state`` (a checkpoint's :class:`RunState`; ``config``
        resolved for ``task`` already, ``initial`` the genome the run started from)."""
        self = cls.__new__(cls)
        self._setup(as_task(task), config, state, initial)
        return self

    def _setup(
        self, task: Task, config: EvolutionConfig, state: RunState, initial: Genome | None
    ) -> None:
        self.task, self.config, self.state, self.initial = task, config, state, initial
        self._start = time.perf_counter()
        self._told: list[tuple[np.ndarray, np.ndarray]] = []
        self._steps: Any = None
        self._batch: list[Request] | None = None
        self._batches: list[list[tuple[int, int]]] = []  # (structure, rows) of each batch
        self._records: list[GenerationRecord] = []
        self._result: Result | None = None
        self._reason: dict[str, Any] = {}
        self._before: dict[str, Any] | None = None
        if state.finished:  # a finished run read back: why it ended
            stopped = state.before is not None and state.before["generation"] == state.generation
            self._reason = (
                {"requested": state.generation} if stopped
                else {"solved": state.interactions} if state.solved and not config.keep_going
                else {"budget": config.budget}
            )

    # -- ask/tell ------------------------------------------------------------------------------

    def ask_batch(self) -> list[Request]:
        """The current batch, one :class:`~.parallel.Request` per structure (its genome,
        weight rows and task seed): what :meth:`ask` gives row by row.  Empty when done."""
        if self._batch is None:
            # The next generation starts here, not in tell: its phases may carry on state
            # (cmaes_carry) that observers checkpoint after the generation before.
            self._begin()
        return [] if self._batch is None else list(self._batch)

    def ask(self) -> list[Candidate]:
        """The trials of the current batch, in order (the same batch until :meth:`tell`);
        empty once the run is :attr:`done`."""
        return [Candidate(r.genome, row, r.seed) for r in self.ask_batch() for row in r.weights]

    def tell(
        self, fitness: Sequence[float] | np.ndarray, solved: Sequence[bool] | None = None
    ) -> list[GenerationRecord]:
        """The fitness of every trial of the last :meth:`ask`, in order (higher is better,
        NaN the worst) and, optionally, whether each solved the task (default: its fitness
        reaches the task's ``target``, where it has one; else none solves).  Returns the
        records of the exploration generations this completed (usually none, or one)."""
        if self._batch is None:
            self._begin()
        if self._batch is None:
            raise RunError("EANT.tell: the run is done; there is nothing to tell")
        rows = sum(len(r.weights) for r in self._batch)
        f = _floats(fitness, rows)
        if solved is None:
            target = self.task.target
            ok = f >= target if target is not None else np.zeros(rows, dtype=bool)
        else:
            ok = np.asarray(solved, dtype=bool).reshape(-1)
            if ok.shape != (rows,):
                raise ValueError(f"EANT.tell: expected {rows} solved flags but got {ok.size}")
        self._told.append((f, ok))
        self._batches.append([(r.index, len(r.weights)) for r in self._batch])
        try:
            self._batch = self._steps.send((f, ok))
        except StopIteration as stop:
            self._batch = None
            self._finish(stop.value)
        records, self._records = self._records, []
        return records

    def stop(self) -> dict[str, Any]:
        """Why the run ended (pycma's ``stop()``): ``{"solved": interactions}``,
        ``{"budget": budget}`` or ``{"requested": generation}``; empty while it runs."""
        return dict(self._reason)

    @property
    def done(self) -> bool:
        """True once the run is finished (solved, budget spent, or a stop requested)."""
        return self.state.finished

    def request_stop(self) -> None:
        """End the run: at once between two generations; in the middle of one, at its
        start (the trials told since are not counted).  It then ends finished, and a larger
        budget (:func:`~eantlang.evolution.resume`) continues it."""
        st = self.state
        if st.finished:
            return
        if self._steps is not None:
            self._steps.close()
        self._told, self._batches, self._batch = [], [], None
        st.before = st.to_json()  # where a longer run continues (resume with a budget)
        st.finished = True
        self._reason = {"requested": st.generation}

    @property
    def result(self) -> Result:
        """The run's :class:`Result` (once :attr:`done`; the task's held-out test, if it
        has one, runs on first access)."""
        if not self.done:
            raise RunError("EANT.result: the run is not done yet")
        if self._result is None:
            self._result = self._make_result()
        return self._result

    # -- a generation ---------------------------------------------------------------------------

    def _begin(self) -> None:
        """Start the next exploration generation: its jobs and first batch."""
        while not self.state.finished and self._batch is None:
            st, task, config = self.state, self.task, self.config
            jobs, scheduled = generation_jobs(task, config, st)
            after = st.interactions + task.episodes * scheduled
            # The generation the budget ends: a longer run continues from its start.
            self._before = st.to_json() if config.budget - after < task.episodes else None
            self._told, self._batches = [], []
            self._steps = generation_steps(task, jobs)
            try:
                self._batch = self._steps.send(None)
            except StopIteration as stop:
                self._finish(stop.value)

    def _finish(self, phases: list[Phase | None]) -> None:
        """End the exploration generation whose phases are ``phases``: count, keep each
        structure's best, rank, and explore (or finish)."""
        task, config, st = self.task, self.config, self.state
        gen, pop = st.generation, st.population
        trials, solver = count(self._told, self._batches, stop_at_solved=not config.keep_going,
                               solved_before=st.solved)
        if solver is not None and config.keep_going and trials.solved_at is not None:
            # The contract's count: the trials up to the first solving one, though the run
            # goes on (summary.json's interactions; interactions_spent: every trial).
            st.solved_interactions = st.interactions + task.episodes * trials.solved_at
        st.interactions += task.episodes * trials.used
        if solver is not None:
            s1, t1 = solver
            ph = phases[s1]
            assert ph is not None and ph.solved_weights is not None
            counted_best = -math.inf if math.isnan(trials.best_fitness) else trials.best_fitness
            st.solved = True
            st.best = pop[s1].genome.with_weights(ph.solved_weights)
            solver_fitness = float(ph.trial_fitness[t1])
            prev = st.best_fitness
            st.best_fitness = solver_fitness
        # Each structure keeps the best weights it has ever had (elitism across phases),
        # and its carried CMA-ES as the phase left it (cmaes_carry).
        new_pop = []
        for sp, ph in zip(pop, phases, strict=True):
            if ph is not None and ph.carried is not None:
                sp = dataclasses.replace(sp, carried=ph.carried)
            if (
                ph is not None
                and not math.isnan(ph.fitness)
                and (math.isnan(sp.fitness) or ph.fitness > sp.fitness)
            ):
                sp = dataclasses.replace(
                    sp,
                    genome=sp.genome.with_weights(ph.weights),
                    sigmas=ph.sigmas,
                    fitness=ph.fitness,
                )
            new_pop.append(sp)
        pop = new_pop
        ranked = sorted(pop, key=_key)
        if solver is None:
            top = ranked[0]
            if not math.isnan(top.fitness) and (
                st.best is None or math.isnan(st.best_fitness) or top.fitness > st.best_fitness
            ):
                st.best, st.best_fitness = top.genome, top.fitness
            elif st.best is None:
                st.best = top.genome
            history_best = st.best_fitness
        else:
            history_best = max(x for x in (counted_best, prev, solver_fitness) if not math.isnan(x))
        record = GenerationRecord.of(
            gen, st.interactions, history_best, pop, len(st.best), evaluations=trials.used
        )
        st.history.append(record)
        st.generation = gen + 1
        self._records.append(record)
        self._told, self._batches, self._steps = [], [], None
        if st.solved and not config.keep_going:
            st.population, st.finished = pop, True
            self._reason = {"solved": st.interactions}
        elif config.budget - st.interactions < task.episodes:
            st.population, st.finished = pop, True
            st.before = self._before
            self._reason = {"budget": config.budget}
        else:
            st.population = explore(ranked, config, st, gen, self._root)
        self._before = None

    def _root(self) -> Genome:
        # The run's initial structure (its generation-0 structure 0), replayed from its seed.
        return (
            initial_state(self.task, self.config, self.state.seed, self.initial)
            .population[0]
            .genome
        )

    def _make_result(self) -> Result:
        st = self.state
        if st.best is None:  # a budget too small for a single trial cannot happen
            raise RunError("evolve: the run ended without evaluating any controller")
        result = Result(
            task=self.task.name,
            seed=st.seed,
            solved=st.solved,
            interactions=st.interactions
            if st.solved_interactions is None
            else st.solved_interactions,
            best=st.best.replace(name="best"),
            best_fitness=st.best_fitness,
            generations=st.generation,
            history=tuple(st.history),
            config=self.config,
            wall_time=time.perf_counter() - self._start,
            spent=None if st.solved_interactions is None else st.interactions,
        )
        test = self.task.test(result.best, st.seed)
        if test is not None:
            # "Solved" by a task with a held-out test (gym: the mean return over fresh
            # episodes, seeds disjoint from training) only when the champion also passes it.
            test = dict(test)
            passed = bool(test.pop("passed"))
            result = dataclasses.replace(result, solved=result.solved and passed, test=test)
        return result

    # -- JSON --------------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        """The whole state as a JSON-able dict (:meth:`from_json` reads it back)."""
        from ..language.printer import dumps

        return {
            "format": _FORMAT,
            "version": _VERSION,
            "task": self.task.name,
            "task_options": self.task.options,
            "config": self.config.to_dict(),
            "initial": None if self.initial is None else dumps(self.initial),
            "state": self.state.to_json(),
            "reason": self._reason,
            "told": [[[nan_to_none(float(x)) for x in f], s.tolist()] for f, s in self._told],
        }

    @classmethod
    def from_json(cls, data: dict[str, Any], task: Any = None) -> EANT:
        """The :class:`EANT` of :meth:`to_json`'s dict; ``task``: the task object (a task of
        your own), else rebuilt by :func:`eantlang.tasks.make_task` from the recorded
        name and options.  Ill-formed data raises :class:`~.checkpoint.CheckpointError`."""
        from .checkpoint import CheckpointError

        if not isinstance(data, dict) or data.get("format") != _FORMAT:
            raise CheckpointError(f"EANT.from_json: not an EANT state (format is not {_FORMAT!r})")
        if data.get("version") != _VERSION:
            raise CheckpointError(
                f"EANT.from_json: version {data.get('version')!r} is not "
                f"supported (this eantlang reads version {_VERSION})"
            )
        try:
            if task is None:
                from ..tasks.registry import make_task

                task = make_task(data["task"], **data["task_options"])
            task = as_task(task)
            if task.name != data["task"]:
                raise ValueError(f"the state is of task {data['task']!r}, not {task.name!r}")
            config = EvolutionConfig.from_dict(data["config"]).for_task(task, recorded=True)
            initial = None
            if data["initial"] is not None:
                from ..language.parser import loads

                (initial,) = loads(data["initial"])
            state = RunState.from_json(data["state"], "EANT.from_json",
                                       fitness_bound=task.fitness_bound,
                                       keep_going=config.keep_going)
            told = [
                (np.array([none_to_nan(x) for x in f], dtype=np.float64), np.array(s, dtype=bool))
                for f, s in data["told"]
            ]
            reason = dict(data["reason"])
        except CheckpointError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"EANT.from_json: corrupt state ({exc})") from None
        self = cls.from_state(task, config, state, initial)
        for f, s in told:
            self.tell(f, s)
        if reason:
            self._reason = reason
        return self


def _floats(fitness: Any, rows: int) -> np.ndarray:
    try:
        f = np.asarray(fitness, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError("EANT.tell: expected a sequence of numbers as fitness") from None
    if f.shape != (rows,):
        raise ValueError(f"EANT.tell: expected {rows} fitness values but got {f.size}")
    if np.isinf(f).any():
        raise ValueError("EANT.tell: a fitness is infinite (NaN stands for the worst)")
    return f


def _key(sp: Species) -> tuple[float, int]:
    return (-sp.fitness if not math.isnan(sp.fitness) else math.inf, sp.id)
