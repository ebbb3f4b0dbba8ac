"""The results of a run, written into its directory (seed paper section 3, figure 9).

- ``best.eant``: the best controller in eantlang text;
- ``summary.json``: ``{"task", "seed", "solved", "interactions", "best_fitness", ...}``
  (``docs/cli.md``), written last: its presence marks a complete set of results;
- ``history.csv``: one row per exploration generation (:data:`~.records.HISTORY_FIELDS`) —
  interactions so far, best fitness, number of structures, their mean size (genes), the
  size of the best, the mean, median and standard deviation of the structures' fitness,
  the trials of the generation and the genes of the population (appended during the run,
  rewritten whole here);
- ``fitness.png``: the best fitness (in the task's unit) against interactions, with the
  task's target as a dashed line (matplotlib, Agg);
- ``best.svg``: the drawing of the best network (:func:`eantlang.pictures.draw.topology`); skipped
  with a warning when graphviz's ``dot`` is missing;
- the task's own files (:meth:`eantlang.tasks.base.Task.artifacts`): for the crawler,
  ``waveforms.png``, figure 9(c), the joint angles and touch sensor of the best
  controller's trial.

Every file is written atomically (:mod:`eantlang.fileio`), and every one is a function
of the run's settings alone: the same seed gives the same bytes (the wall time goes into
no file).
"""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ..fileio import atomic_write

if TYPE_CHECKING:
    from ..tasks.base import Task
    from .records import GenerationRecord, Result

__all__ = [
    "METHODS",
    "fitness_unit",
    "history_line",
    "method_name",
    "plot_fitness",
    "write_history",
    "write_results",
]


def history_line(record: GenerationRecord) -> str:
    """The line of ``history.csv`` of one record (NaN an empty field)."""
    return ",".join("" if x is None else str(x) for x in record.row()) + "\n"


def write_history(path: str | os.PathLike[str], history: Sequence[GenerationRecord]) -> None:
    """Write the history as CSV (header :data:`eantlang.evolution.records.HISTORY_FIELDS`)."""
    from .records import HISTORY_FIELDS

    lines = [",".join(HISTORY_FIELDS) + "\n", *(history_line(rec) for rec in history)]
    atomic_write(path, "".join(lines))


#: A strategy's method as the titles name it (EANT's self-adaptive ES, EANT2's CMA-ES).
METHODS = {"es": "EANT (self-adaptive ES)", "cmaes": "EANT2 (CMA-ES)"}


def method_name(strategy: str) -> str:
    """The method of ``strategy`` (``EvolutionConfig.strategy``) as a title names it."""
    return METHODS.get(strategy, f"EANT ({strategy})")


def fitness_unit(task: Task) -> str | None:
    """The unit of ``task``'s fitness (its field ``fitness_unit``), for the y label."""
    return task.fitness_unit


def plot_fitness(
    history: Sequence[GenerationRecord],
    path: str | os.PathLike[str],
    *,
    title: str = "",
    target: float | None = None,
    unit: str | None = None,
    counts: str = "trials",
) -> None:
    """Plot the best fitness against interactions into ``path`` (format from extension).

    ``target``: the fitness that solves the task, drawn as a dashed line (a task's
    ``fitness_target``, by default its ``target``); ``unit``: what the fitness measures, in the y
    label (:func:`fitness_unit`); ``counts``: what one interaction is, in the x label (a
    task's ``interaction_unit``: trials, evaluations, episodes).
    """
    from ..pictures.plotting import fitness_figure

    fitness_figure(
        [r.interactions for r in history],
        [r.best_fitness for r in history],
        path,
        title=title or "EANT: best fitness",
        xlabel=f"interactions ({counts})",
        ylabel=f"best fitness ({unit})" if unit else "best fitness",
        target=target,
    )


def write_results(out: str | os.PathLike[str], result: Result, task: Task) -> list[str]:
    """Write every result file of ``result`` into ``out``; returns the warnings issued
    (files skipped because a tool is missing), which also go to :mod:`warnings`."""
    from ..language.printer import dumps

    out = Path(out)
    skipped: list[str] = []
    atomic_write(out / "best.eant", dumps([result.best]))
    write_history(out / "history.csv", result.history)
    plot_fitness(
        result.history,
        out / "fitness.png",
        title=f"{method_name(result.config.strategy)} on {result.task}",
        target=task.fitness_target,
        unit=fitness_unit(task),
        counts=task.interaction_unit,
    )
    try:
        from ..pictures.draw import topology

        svg = topology(result.best).pipe(format="svg")
        atomic_write(out / "best.svg", svg.decode("utf-8") if isinstance(svg, bytes) else svg)
    except Exception as exc:  # graphviz raises ExecutableNotFound and others
        msg = f"best.svg skipped: cannot draw with graphviz ({type(exc).__name__})"
        skipped.append(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    task.artifacts(result.best, out)
    # Last: its presence says that every result file is written (resume relies on it).
    atomic_write(out / "summary.json", json.dumps(result.summary(), indent=2) + "\n")
    return skipped
