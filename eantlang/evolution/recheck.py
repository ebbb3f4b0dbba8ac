"""A checkpoint's fitness values checked against what they claim, on resume.

A digest catches an edited checkpoint, not a forged one whose digest was recomputed, and
a task without a finite :attr:`~eantlang.tasks.base.Task.fitness_bound` (``dpole-nv``,
``gym:``) cannot refuse a champion of fitness 1e308 by its bound.  So what the record
claims is checked against what a run can have written:

- for a deterministic task (:attr:`~eantlang.tasks.base.Task.ignores_seeds`: ``crawler``,
  ``xor``, ``dpole``, ``dpole-nv``) the engine evaluated every trial with seed 0, so the
  fitness a checkpoint records for a genome is that genome's trial: the champion and every
  species are evaluated again, in one batch, and must give the recorded fitness to a
  relative :data:`TOLERANCE` (this eantlang gives it bit for bit; the tolerance lets a
  crawler or XOR run of an eantlang whose arithmetic differed in the last bits, before it
  became the same on every CPU, resume as it always could);
- for every task, the recorded values must agree with each other as the engine writes
  them: the history's best fitness never decreases; in a run that is not solved the last
  history row's best is the champion's fitness and no species is better than the
  champion; a solved run's champion (the first trial that solved, not the fittest) is no
  better than the last history row's best.

A ``gym:`` task's fitness is the mean of episodes whose starts the generation's seed and
the row of its batch chose, neither of which the checkpoint records: its champion cannot
be evaluated again, only checked for consistency (a forger who changes the champion's
fitness and the last history row's best together, and no species above them, is not
caught).
"""

from __future__ import annotations

import math
from pathlib import Path

from ..tasks.base import Task
from .checkpoint import CHECKPOINT, CheckpointError, RunState, read_checkpoint

__all__ = ["TOLERANCE", "check_fitness", "check_run"]

#: The relative difference between a recorded fitness and its genome's trial that is
#: taken for the same value (an earlier arithmetic's last bits: at most 4e-16 measured).
TOLERANCE = 1e-9


def check_run(out: Path, task: Task, seed: int, *, keep_going: bool = False) -> None:
    """Refuse the checkpoint of the run directory ``out`` if its fitness values fail
    :func:`check_fitness` — whichever settings it was written under (a budget extension
    interrupted between its writes leaves one of the extended settings).  A checkpoint
    that is missing, corrupt or foreign is left to the reader that reports it.
    ``keep_going``: the run goes on past its target (a solved checkpoint that is not
    finished is then one it writes)."""
    where = str(out / CHECKPOINT)
    try:
        data = read_checkpoint(out, task=task.name, seed=seed)
        if data is None:
            return
        state = RunState.from_json(
            data, where, fitness_bound=task.fitness_bound, keep_going=keep_going
        )
    except CheckpointError:
        return
    check_fitness(state, task, where)


def check_fitness(state: RunState, task: Task, where: str) -> None:
    """Refuse (:class:`CheckpointError` naming ``where`` and the field) a checkpoint whose
    recorded fitness values no run of ``task`` writes (see the module docstring)."""
    problem = _inconsistent(state) or (_reevaluated(state, task) if task.ignores_seeds else None)
    if problem is not None:
        raise CheckpointError(f"{where}: corrupt checkpoint ({problem})")


def _inconsistent(state: RunState) -> str | None:
    last, last_field = -math.inf, ""
    for k, row in enumerate(state.history):
        field = f"history[{k}][2]"
        if row.best_fitness < last:  # NaN compares False: no fitness yet
            return (
                f"field {field!r} is {row.best_fitness!r}, below {last!r} in {last_field!r}: "
                "a run's best fitness never decreases"
            )
        if not math.isnan(row.best_fitness):
            last, last_field = row.best_fitness, field
    if math.isnan(state.best_fitness) or not state.history:
        return None
    k, top = len(state.history) - 1, state.history[-1].best_fitness
    if state.solved:  # the first solver: no better than the best trial counted
        if not state.best_fitness <= top:
            return (
                f"field 'best.fitness' is {state.best_fitness!r}, above {top!r} in "
                f"'history[{k}][2]', the best trial of its generation"
            )
        return None
    if not _same(top, state.best_fitness):
        return (
            f"field 'history[{k}][2]' is {top!r} but 'best.fitness' is "
            f"{state.best_fitness!r}: the last generation's best is the champion's"
        )
    for k, sp in enumerate(state.population):
        if sp.fitness > state.best_fitness:
            return (
                f"field 'population[{k}].fitness' is {sp.fitness!r}, above the champion's "
                f"{state.best_fitness!r} ('best.fitness')"
            )
    return None


def _reevaluated(state: RunState, task: Task) -> str | None:
    claims = [
        (f"population[{k}].fitness", sp.genome, sp.fitness)
        for k, sp in enumerate(state.population)
        if not math.isnan(sp.fitness)  # a species not evaluated yet
    ]
    if state.best is not None and not math.isnan(state.best_fitness):
        claims.insert(0, ("best.fitness", state.best, state.best_fitness))
    if not claims:
        return None
    genomes = [g for _, g, _ in claims]
    weights = [g.weights[None, :] for g in genomes]
    fitness = task.evaluate_all(genomes, weights, [0] * len(genomes)).fitness
    for (field, _, claimed), got in zip(claims, fitness.tolist(), strict=True):
        if not (_same(claimed, got) or math.isclose(claimed, got, rel_tol=TOLERANCE)):
            return (
                f"field {field!r} is {claimed!r} but its genome's trial of task "
                f"{task.name!r} gives {got!r}"
            )
    return None


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))
