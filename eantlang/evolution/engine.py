"""The EANT meta-level loop: exploration of structures, exploitation of their weights.

Kassahun's thesis §5.3.5–5.3.6 and the seed paper, section 2 (figure 7).  A population of
structures (species) evolves on two time-scales:

1. *Exploitation* (small time-scale): the weights of every structure are optimised by an
   evolution strategy for ``exploitation_generations`` generations
   (:mod:`eantlang.evolution.exploitation`).  The structures' phases are independent jobs
   that run side by side, each ES generation of the structures in one
   ``Task.evaluate_all`` call (one compiled call for the crawler): in this process, or
   through any ``concurrent.futures.Executor`` in one chunk of structures per worker
   (:mod:`.parallel`), with the same result.
2. *Structural selection*: the structures are ranked by fitness; the better half survives,
   and so does every structure younger than ``protection_age`` exploration generations —
   always: the worst non-protected survivors make room (:mod:`.exploration`).
3. *Exploration* (large time-scale, :func:`.exploration.explore`): each survivor (best
   first, while the population is below ``max_structures``) yields a structurally mutated
   offspring; with probability ``p_crossover`` the offspring is first the crossover child
   of its parent and another survivor.  Offspring start with their parent's weights (new
   genes have weight 0), or, with probability ``restart_fraction``, fresh ones.

The run stops when a trial reaches the task's target (its ``solved`` flag) or when the
budget of interactions is spent.

Counting (seed paper section 3: interactions with the environment).  Every trial is one
interaction.  Within one exploration generation the trials are ordered generation by
generation of the ES, and within one ES generation structure by structure, row by row: the
order in which structures exploited side by side would meet the environment.  When a trial
solves the task, ``interactions`` is its position in that order plus every trial of earlier
generations — exact and reproducible, whatever the order in which jobs complete.

Determinism: every job's random numbers derive from ``SeedSequence([seed, 1, generation,
structure id])``; exploration draws from one generator whose state is checkpointed.  The
same seed gives the same run bit for bit, in process, in a process pool or on Dask.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..model import Genome
from ..tasks.base import Task, as_task
from . import rundir
from .checkpoint import (
    RunState,
)
from .config import EvolutionConfig
from .exploitation import Job, Phase
from .exploration import explore
from .monitoring import TimingsWriter
from .observers import Callback, CheckpointWriter, HistoryWriter, Observer, ResultsWriter
from .parallel import run_phases
from .population import check_initial, initial_state
from .records import GenerationRecord, Result, Species
from .rundir import RunError
from .strategies import batch_size
from .trials import Trials

__all__ = ["evolve", "run_loop"]

CallbackFunction = Callable[[GenerationRecord], Any]


# -- the public API --------------------------------------------------------------------------


def evolve(
    task: Task,
    config: EvolutionConfig | None = None,
    *,
    seed: int = 0,
    executor: Executor | None = None,
    out: str | Path | None = None,
    callback: CallbackFunction | None = None,
    force: bool = False,
    observers: Sequence[Observer] = (),
    version: str = __version__,
    initial: Genome | None = None,
) -> Result:
    """Evolve a controller for ``task`` by EANT and return the :class:`Result`.

    ``config`` defaults to :class:`EvolutionConfig()`; ``seed`` (an int >= 0) fixes the
    run.  ``executor`` (any ``concurrent.futures.Executor``, e.g. a process pool or a Dask
    ``Client.get_executor()``) runs the exploitation jobs; None runs them in this process.
    With ``out``, the run directory gets ``settings.json`` first, ``checkpoint.json``
    after every exploration generation, and the results at the end (see
    :func:`resume`).  ``callback(record)`` is called after every generation (after the
    checkpoint), and so are the ``observers`` (:class:`~.observers.Observer`); an
    exception they raise stops the run, which can then be resumed.  ``version`` is the
    eantlang version recorded in ``settings.json``.

    A directory that already holds a run is refused (:class:`RunError`): work is never
    lost.  With ``force``, a *finished* run there is replaced (its run files are deleted
    first; other files stay); an unfinished one is still refused — resume it, or delete it.

    ``initial``: a genome to start from instead of the task's initial structure (the
    population is it and structural mutations of it, its weights the starting point); its
    inputs must be the task's (in the task's order) and its outputs as many.  Recorded in
    ``settings.json`` (as text, key ``initial``) so that :func:`resume` starts from it too.
    """
    config = EvolutionConfig() if config is None else config
    if not isinstance(config, EvolutionConfig):
        raise TypeError(f"evolve: expected an EvolutionConfig but got config={config!r:.60}")
    _check_seed(seed)
    task = as_task(task)
    if initial is not None:
        check_initial(initial, task)
    # The task's step sizes and initial weight scale, recorded in settings.json as used.
    config = config.for_task(task)
    rd = None
    settings: dict[str, Any] = {}
    if out is not None:
        settings = {
            "task": task.name,
            "task_options": task.options,
            "seed": seed,
            "config": config.to_dict(),
            "eantlang": version,
        }
        if initial is not None:  # only then: the settings of other runs stay as they were
            from ..language.printer import dumps

            settings["initial"] = dumps(initial)
        rd = rundir.create(out, settings, force=force)
    try:
        state = initial_state(task, config, seed, initial)
        files = None if rd is None else (rd.path, settings)
        obs = _observers(task, files, callback, observers)
        return run_loop(task, config, state, executor, obs, initial=initial)
    finally:
        if rd is not None:
            rd.close()


def _observers(
    task: Task,
    files: tuple[Path, dict[str, Any]] | None,
    callback: CallbackFunction | None,
    extra: Sequence[Observer],
) -> list[Observer]:
    """The run's observers, in calling order: its files first (the directory and the
    settings the checkpoints are written under), then the caller's."""
    writers: list[Observer] = []
    if files is not None:
        out, settings = files
        writers = [
            CheckpointWriter(out, settings),
            HistoryWriter(out),
            TimingsWriter(out),
            ResultsWriter(out, task),
        ]
    return writers + list(extra) + ([] if callback is None else [Callback(callback)])


def _check_seed(seed: object) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise RunError(f"evolve: expected an int >= 0 but got seed={seed!r}")


# -- the loop ----------------------------------------------------------------------------------


def run_loop(
    task: Task,
    config: EvolutionConfig,
    state: RunState,
    executor: Executor | None,
    observers: Sequence[Observer],
    *,
    initial: Genome | None = None,
) -> Result:
    """Run exploration generations from ``state`` until the run is finished, telling every
    observer; the :class:`Result`.  ``initial``: the genome the run started from, if not
    the task's initial structure (a restart, ``stagnation_trials``, starts from it again)."""
    start = time.perf_counter()
    for ob in observers:
        ob.started(state)

    def root() -> Genome:
        # The run's initial structure (its generation-0 structure 0), replayed from its seed.
        return initial_state(task, config, state.seed, initial).population[0].genome

    try:
        while not state.finished:
            record = _generation(task, config, state, executor, root)
            for ob in observers:
                ob.generation(state, record)
    except BaseException:  # Ctrl-C, SIGTERM, an observer's: the checkpoint is written
        for ob in observers:
            ob.interrupted()
        raise
    best = state.best
    if best is None:  # a budget too small for a single trial cannot happen (budget >= 1)
        raise RunError("evolve: the run ended without evaluating any controller")
    result = Result(
        task=task.name,
        seed=state.seed,
        solved=state.solved,
        interactions=state.interactions,
        best=best.replace(name="best"),
        best_fitness=state.best_fitness,
        generations=state.generation,
        history=tuple(state.history),
        config=config,
        wall_time=time.perf_counter() - start,
    )
    test = task.test(result.best, state.seed)
    if test is not None:
        # "Solved" by a task with a held-out test (gym: the mean return over fresh episodes,
        # seeds disjoint from training) only when the champion also passes it.
        test = dict(test)
        passed = bool(test.pop("passed"))
        result = dataclasses.replace(result, solved=result.solved and passed, test=test)
    for ob in observers:
        ob.finished(result)
    return result


def _schedule(sizes: list[int], generations: int, budget_left: int) -> list[tuple[int, ...]]:
    """Trials per ES generation of each structure, in the counting order, within budget."""
    rows = [[0] * generations for _ in sizes]
    left = budget_left
    for g in range(generations):
        for s, lam in enumerate(sizes):
            r = min(lam, left)
            rows[s][g] = r
            left -= r
    return [tuple(r for r in rs if r > 0) for rs in rows]


def _key(sp: Species) -> tuple[float, int]:
    return (-sp.fitness if not math.isnan(sp.fitness) else math.inf, sp.id)


def _run_phases(
    task: Task, config: EvolutionConfig, st: RunState, executor: Executor | None
) -> list[Phase | None]:
    """The exploitation phases of every structure of generation ``st.generation`` (None for
    a structure the budget leaves no trial); ``config`` is the run's, resolved for
    ``task``."""
    pop = st.population
    sizes = [batch_size(config, len(sp.genome)) for sp in pop]
    # A trial of several episodes (gym: --episodes) counts one interaction per episode.
    left = (config.budget - st.interactions) // task.episodes
    rows = _schedule(sizes, config.exploitation_generations, left)
    jobs = [
        Job(task, sp.genome, sp.sigmas, config, (st.seed, 1, st.generation, sp.id), r, sp.carried)
        if r
        else None
        for sp, r in zip(pop, rows, strict=True)
    ]
    # Side by side (each ES generation of the structures one evaluate_all call), in this
    # process or in one chunk of the structures per worker.
    return run_phases(task, jobs, executor)


def _count(phases: list[Phase | None], generations: int) -> tuple[Trials, tuple[int, int] | None]:
    """The trials of a generation's phases in the counting order (ES generation, structure,
    row), up to the first solving one; and that one as (structure, trial index in its
    phase), or None.  The trials are counted as one batch, in that order (the same count,
    best and first solver as batch by batch, for a fraction of the numpy calls)."""
    parts_f: list[np.ndarray] = []
    parts_s: list[np.ndarray] = []
    # Where each part comes from: (its first position in the order, structure, its first
    # trial's index in that structure's phase).
    origin: list[tuple[int, int, int]] = []
    at = 0
    for g in range(generations):
        for s, ph in enumerate(phases):
            if ph is None or g >= len(ph.sizes):
                continue
            f, solved = ph.generation(g)
            if not len(f):
                continue
            parts_f.append(f)
            parts_s.append(solved)
            origin.append((at, s, sum(ph.sizes[:g])))
            at += len(f)
    trials = Trials()
    if not parts_f:
        return trials, None
    trials.add(np.concatenate(parts_f), np.concatenate(parts_s))
    if trials.solved_at is None:
        return trials, None
    hit = trials.solved_at - 1
    start, s, first = max(o for o in origin if o[0] <= hit)
    return trials, (s, first + hit - start)


def _generation(
    task: Task,
    config: EvolutionConfig,
    st: RunState,
    executor: Executor | None,
    root: Callable[[], Genome],
) -> GenerationRecord:
    gen = st.generation
    pop = st.population
    phases = _run_phases(task, config, st, executor)
    trials, solver = _count(phases, config.exploitation_generations)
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

    # Each structure keeps the best weights it has ever had (elitism across phases), and
    # its carried CMA-ES as the phase left it (cmaes_carry).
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
                sp, genome=sp.genome.with_weights(ph.weights), sigmas=ph.sigmas, fitness=ph.fitness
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
    if st.solved or config.budget - st.interactions < task.episodes:
        st.population = pop
        st.finished = True
        return record
    st.population = explore(ranked, config, st, gen, root)
    return record
