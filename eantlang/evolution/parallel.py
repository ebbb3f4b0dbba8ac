"""The exploitation phases of one generation, in this process or through an executor.

In this process, every structure's phase runs side by side
(:func:`~eantlang.evolution.exploitation.exploit_side_by_side`): each ES generation of all
the structures is one ``Task.evaluate_all`` call (one compiled call for the crawler).
Through an executor (``--workers N``: a process pool; a thread pool; Dask), the
structures are split into one chunk per worker, in order, and each chunk is one job that
runs its structures side by side the same way: one kernel call per ES generation and
worker, not one job per structure.

Every structure's phase is a function of its own job alone (its generator and task seeds
derive from its seed words; :class:`~eantlang.evolution.strategies.es_many.ManyES` gives
each structure the numbers its own ES gives; a task's ``evaluate_all`` gives each row what
``evaluate`` gives it), so any split gives the same phases, bit for bit: the result does
not depend on the number of workers.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Sequence
from concurrent.futures import Executor

from ..tasks.base import Task
from .exploitation import Job, Phase, exploit_side_by_side

__all__ = ["chunks", "run_phases", "workers"]

def workers(executor: Executor) -> int:
    """The number of workers of ``executor``: its ``_max_workers`` (process and thread
    pools), else the machine's CPU count."""
    n = getattr(executor, "_max_workers", None)
    if isinstance(n, int) and not isinstance(n, bool) and n >= 1:
        return n
    return os.cpu_count() or 1


def chunks(jobs: Sequence[Job | None], n: int) -> list[list[Job | None]]:
    """``jobs`` split in order into at most ``n`` consecutive chunks of nearly equal
    numbers of jobs that run (None: no job), each holding at least one; no chunk when
    none runs."""
    live = [i for i, job in enumerate(jobs) if job is not None]
    k = min(max(n, 1), len(live))
    if not k:
        return []
    cuts = [0] + [live[(len(live) * c) // k] for c in range(1, k)] + [len(jobs)]
    return [list(jobs[a:b]) for a, b in itertools.pairwise(cuts)]


def run_phases(
    task: Task, jobs: Sequence[Job | None], executor: Executor | None
) -> list[Phase | None]:
    """The phase of every job (:class:`~eantlang.evolution.exploitation.Job`; None: a
    structure without trials, whose phase is None), in order."""
    if executor is None:
        return exploit_side_by_side(task, jobs)
    parts = chunks(jobs, workers(executor))
    if not parts:  # no job runs
        return [None] * len(jobs)
    futures = [executor.submit(exploit_side_by_side, task, part) for part in parts]
    # Results are taken in submission order: completion order never matters.  The chunks
    # hold every job, in order, and each gives a phase (or None) per job.
    return [phase for future in futures for phase in future.result()]
