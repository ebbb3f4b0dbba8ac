"""The exploitation phases of one generation as generation-wide batches of trials.

Every structure's exploitation phase is stepped together with the others
(:func:`generation_steps`): ES generation ``g`` of the exploration generation is one batch,
the ``g``-th batch of every structure still running, in structure order — a list of
:class:`Request` (one structure's genome, its weight rows and their task seed).  The
batch's trials lie in the engine's counting order (ES generation, structure, row), which is
also the order of :meth:`eantlang.evolution.eant.EANT.ask`.  The self-adaptive ES of all the
structures is stepped as one (:class:`~eantlang.evolution.strategies.es_many.ManyES`)
when they share its parameters; any other strategy runs as
:func:`~eantlang.evolution.exploitation.exploit_steps` per structure.

:func:`evaluate` gives a batch's (fitness, solved flags), flat: in this process one
``Task.evaluate_all`` call (one compiled call for the crawler); through any
``concurrent.futures.Executor`` (``--workers N``: a process pool; a thread pool; Dask) the
batch is split into one chunk per worker (:func:`split`) — at any row for a task that
ignores its seeds (a row's trial is then a function of its genome and weights alone), at
structure boundaries for the others (a trial's episodes are seeded by its row's position in
its structure's batch) — so that up to λ × structures workers are busy.  A chunk is
:func:`evaluate_chunk` of (task, genomes, weight rows, seeds): a pure function of its
inputs, so a lost one can be computed again, and any split gives the same trials, bit for
bit: the result does not depend on the number of workers or the executor.
"""

from __future__ import annotations

import os
from collections.abc import Generator, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model import Genome
from ..tasks.base import Task
from . import seeding
from .checkpoint import RunState
from .config import EvolutionConfig
from .exploitation import Job, Phase, _phase, _start, exploit_steps, flat
from .strategies import batch_size
from .trials import Trials

__all__ = [
    "Request",
    "count",
    "evaluate",
    "evaluate_chunk",
    "exploit_in_lockstep",
    "generation_jobs",
    "generation_steps",
    "run_phases",
    "schedule",
    "split",
    "workers",
]


@dataclass(frozen=True, slots=True)
class Request:
    """One structure's trials of one batch: ``index`` its position in the population,
    ``genome`` the structure, ``weights`` one full weight vector per row (shape ``(rows,
    len(genome))``), ``seed`` the task seed of these trials."""

    index: int
    genome: Genome
    weights: np.ndarray
    seed: int


Answer = tuple[np.ndarray, np.ndarray]
Steps = Generator[list[Request], Answer, list[Phase | None]]


def workers(executor: Executor) -> int:
    """The number of workers of ``executor``: its ``_max_workers`` (process and thread
    pools), else the machine's CPU count."""
    n = getattr(executor, "_max_workers", None)
    if isinstance(n, int) and not isinstance(n, bool) and n >= 1:
        return n
    return os.cpu_count() or 1


def schedule(sizes: list[int], generations: int, budget_left: int) -> list[tuple[int, ...]]:
    """Trials per ES generation of each structure, in the counting order, within budget."""
    rows = [[0] * generations for _ in sizes]
    left = budget_left
    for g in range(generations):
        for s, lam in enumerate(sizes):
            r = min(lam, left)
            rows[s][g] = r
            left -= r
    return [tuple(r for r in rs if r > 0) for rs in rows]


def generation_jobs(
    task: Task, config: EvolutionConfig, st: RunState
) -> tuple[list[Job | None], int]:
    """The jobs of the exploitation phases of generation ``st.generation`` (None for a
    structure the budget leaves no trial; ``config`` is the run's, resolved for ``task``)
    and the number of trials they schedule."""
    sizes = [batch_size(config, len(sp.genome)) for sp in st.population]
    # A trial of several episodes (gym: --episodes) counts one interaction per episode.
    left = (config.budget - st.interactions) // task.episodes
    rows = schedule(sizes, config.exploitation_generations, left)
    jobs = [
        Job(task, sp.genome, sp.sigmas, config, (st.seed, 1, st.generation, sp.id), r, sp.carried)
        if r
        else None
        for sp, r in zip(st.population, rows, strict=True)
    ]
    return jobs, sum(sum(r) for r in rows)


def generation_steps(task: Task, jobs: Sequence[Job | None]) -> Steps:
    """The phases of a generation's structures (each a :class:`Job`, or None: a structure
    without trials) as a generator of batches: it yields each batch (a non-empty list of
    :class:`Request`, in structure order), is sent its (fitness, solved flags), flat in the
    batch's order, and returns every structure's :class:`Phase` (or None)."""
    live = [job for job in jobs if job is not None]
    kinds = {
        (j.config.strategy, j.config.recombination, j.config.mu, j.config.lam, j.config.eps0)
        for j in live
    }
    together = all(job.task is task for job in live)
    if together and len(kinds) == 1 and next(iter(kinds))[:2] == ("es", "intermediate"):
        return (yield from _es_steps(jobs))
    return (yield from _each_steps(jobs))


def _each_steps(jobs: Sequence[Job | None]) -> Steps:
    steps = [None if job is None else exploit_steps(job) for job in jobs]
    phases: list[Phase | None] = [None] * len(jobs)
    pending: dict[int, tuple[Genome, np.ndarray, int]] = {}

    def advance(i: int, answer: Answer | None) -> None:
        try:
            pending[i] = next(steps[i]) if answer is None else steps[i].send(answer)
        except StopIteration as stop:
            phases[i] = stop.value
            pending.pop(i, None)

    for i, s in enumerate(steps):
        if s is not None:
            advance(i, None)
    while pending:
        order = list(pending)
        batch = [Request(i, *pending[i]) for i in order]
        fitness, solved = yield batch
        at = 0
        for r in batch:
            n = len(r.weights)
            advance(r.index, (fitness[at : at + n], solved[at : at + n]))
            at += n
    return phases


def _es_steps(jobs: Sequence[Job | None]) -> Steps:
    """:func:`generation_steps` for jobs of the self-adaptive ES with intermediate
    recombination and the same µ, λ and ε0: what :func:`exploit_steps` does per structure
    (the same draws, operations and bookkeeping as
    :func:`~eantlang.evolution.exploitation.drive_steps` and
    :class:`~eantlang.evolution.trials.Trials`), done for all the structures at once."""
    from .strategies.es_many import ManyES, run_together_steps

    idx = [i for i, job in enumerate(jobs) if job is not None]
    live = [jobs[i] for i in idx]
    rngs = seeding.generators([job.seed for job in live], 0)  # type: ignore[union-attr]
    starts = [_start(job, r) for job, r in zip(live, rngs, strict=True)]  # type: ignore[arg-type]
    schedules = [job.schedule for job in live]  # type: ignore[union-attr]
    problems = [st[3] for st in starts]
    cfg = live[0].config if live else None  # type: ignore[union-attr]  # shared parameters
    es = ManyES(
        [p.x0 for p in problems],
        [st[2] if p.every else st[2][p.free] for st, p in zip(starts, problems, strict=True)],
        [st[0] for st in starts],
        mu=cfg.mu if cfg else 1,
        lam=cfg.lam if cfg else 1,
        eps0=cfg.eps0 if cfg else 1e-3,
    )
    steps = run_together_steps(es, schedules)
    try:
        request = next(steps)
        while True:
            active, xs, rows, g = request
            batch = [
                Request(
                    idx[j],
                    problems[j].genome,
                    x[:r] if problems[j].every else problems[j].full(x[:r]),
                    int(starts[j][1][g]),
                )
                for x, r, j in zip(xs, rows, active, strict=True)
            ]
            request = steps.send((yield batch))
    except StopIteration as stop:
        outcomes = stop.value
    phases: list[Phase | None] = [None] * len(jobs)
    for j, i in enumerate(idx):
        out = outcomes[j]
        done = out.batches
        phases[i] = _phase(
            problems[j],
            starts[j][2],
            out.best,
            out.best_sigmas,
            out.best_fitness,
            np.concatenate([b[0] for b in done]) if done else np.zeros(0),
            np.concatenate([b[1] for b in done]) if done else np.zeros(0, dtype=bool),
            tuple(int(b[0].size) for b in done),
            out.solved,
        )
    return phases


def count(
    told: Sequence[Answer],
    batches: Sequence[Sequence[tuple[int, int]]],
    *,
    stop_at_solved: bool = True,
    solved_before: bool = False,
) -> tuple[Trials, tuple[int, int] | None]:
    """A generation's trials in the counting order — ``told[k]`` the (fitness, solved
    flags) of batch ``k``, whose structures and rows ``batches[k]`` lists — up to the first
    solving one (every one without ``stop_at_solved``); that one as (structure, trial index
    in its phase), or None (also when the run was solved before: ``solved_before``).  The
    trials are counted as one batch: the same count, best and first solver as batch by
    batch, for a fraction of the numpy calls."""
    trials = Trials(stop_at_solved=stop_at_solved)
    if not told:
        return trials, None
    trials.add(np.concatenate([f for f, _ in told]), np.concatenate([s for _, s in told]))
    if trials.solved_at is None or solved_before:
        return trials, None
    hit, at = trials.solved_at - 1, 0
    seen: dict[int, int] = {}
    for batch in batches:
        for s, n in batch:
            if at <= hit < at + n:
                return trials, (s, seen.get(s, 0) + hit - at)
            seen[s] = seen.get(s, 0) + n
            at += n
    raise AssertionError("the solving trial lies in no batch")


# -- evaluating a batch ------------------------------------------------------------------------


Chunk = tuple[list[Genome], list[np.ndarray], list[int]]


def split(task: Task, batch: Sequence[Request], n: int) -> list[Chunk]:
    """``batch`` as at most ``n`` consecutive chunks of nearly equal numbers of rows, each
    (genomes, weight rows, seeds) for :func:`evaluate_chunk`, in the batch's order.  A task
    that :attr:`~eantlang.tasks.base.Task.ignores_seeds` is cut at any row; another only
    between structures (its trial of row p may be seeded by p)."""
    total = sum(len(r.weights) for r in batch)
    k = max(1, min(n, total if task.ignores_seeds else len(batch)))
    chunks: list[Chunk] = [([], [], []) for _ in range(k)]
    at = 0
    for r in batch:
        rows = len(r.weights)
        if task.ignores_seeds:  # cut at the rows (total * c) // k
            pieces = []
            start = at
            while start < at + rows:
                c = (start * k) // total  # the chunk of row `start`
                stop = min(at + rows, -((-(c + 1) * total) // k))  # its chunk's end
                pieces.append((start, stop))
                start = stop
        else:
            pieces = [(at, at + rows)]
        for a, b in pieces:
            genomes, weights, seeds = chunks[(a * k) // total]
            genomes.append(r.genome)
            weights.append(r.weights[a - at : b - at])
            seeds.append(r.seed)
        at += rows
    return [c for c in chunks if c[0]]


def evaluate_chunk(
    task: Task, genomes: list[Genome], weights: list[np.ndarray], seeds: list[int]
) -> Answer:
    """The (fitness, solved flags) of a chunk's trials, flat: one ``Task.evaluate_all``
    call; a pure function of its arguments (what a worker runs)."""
    rows = sum(len(w) for w in weights)
    return flat(task.evaluate_all(genomes, weights, seeds), rows)


def evaluate(task: Task, batch: Sequence[Request], executor: Executor | None = None) -> Answer:
    """The (fitness, solved flags) of ``batch``'s trials, flat in its order: in this process
    one ``Task.evaluate_all`` call, else one chunk per worker of ``executor``."""
    if executor is None:
        return evaluate_chunk(
            task, [r.genome for r in batch], [r.weights for r in batch], [r.seed for r in batch]
        )
    futures = [
        executor.submit(evaluate_chunk, task, *c) for c in split(task, batch, workers(executor))
    ]
    # Taken in submission order: completion order never matters.
    answers = [future.result() for future in futures]
    return np.concatenate([a[0] for a in answers]), np.concatenate([a[1] for a in answers])


def run(steps: Steps, task: Task, executor: Executor | None = None) -> Any:
    """Run ``steps`` (:func:`generation_steps`), evaluating each batch by :func:`evaluate`;
    the phases."""
    try:
        batch = next(steps)
        while True:
            batch = steps.send(evaluate(task, batch, executor))
    except StopIteration as stop:
        return stop.value


def run_phases(
    task: Task, jobs: Sequence[Job | None], executor: Executor | None = None
) -> list[Phase | None]:
    """The phase of every job (None: a structure without trials, whose phase is None), in
    order, each batch evaluated by :func:`evaluate`."""
    return run(generation_steps(task, jobs), task, executor)


def exploit_in_lockstep(task: Task, jobs: Sequence[Job | None]) -> list[Phase | None]:
    """The phases of several structures (each a :class:`Job`, or None), run in lockstep in
    this process: each batch one :meth:`Task.evaluate_all` call.  The same phases as
    :func:`~eantlang.evolution.exploitation.exploit` job by job, whenever ``evaluate_all``
    gives each batch what ``evaluate`` gives it."""
    return run_phases(task, jobs, None)
