"""Progress of a run: interactions, best fitness, structures, time.

Progress is counted in interactions (trials) towards the budget, as the paper counts it
(seed paper section 3).  On a terminal it is a live rich bar; elsewhere (CI logs, ``nohup``,
a pipe) one plain log line every few seconds; nothing when asked to be quiet.
:class:`GenerationLines` (``eant evolve -v``) writes one line per exploration generation
instead.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, TextIO

from .checkpoint import RunState
from .monitoring import Stopwatch
from .observers import Observer
from .records import GenerationRecord

__all__ = ["GenerationLines", "progress_bar", "progress_lines"]

#: Seconds between two plain log lines when stderr is not a terminal.
LOG_INTERVAL = 5.0


@contextmanager
def progress_bar(
    budget: int,
    *,
    label: str = "evolving",
    quiet: bool = False,
    start: int = 0,
    stream: TextIO | None = None,
) -> Iterator[Callable[[GenerationRecord], Any]]:
    """A context giving a callback for :func:`eantlang.evolve` that shows progress.

    A rich bar when ``stream`` (default stderr) is a terminal, plain log lines
    (:func:`progress_lines`) when it is not, nothing when ``quiet``.  ``start`` is the
    interactions already spent (a resumed run).
    """
    stream = sys.stderr if stream is None else stream
    if quiet:
        yield lambda record: None
        return
    if not stream.isatty():
        yield progress_lines(budget, label=label, stream=stream)
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("interactions"),
        TextColumn("best {task.fields[best]}"),
        TextColumn("structures {task.fields[structures]}"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=Console(file=stream), transient=False) as bar:
        tid = bar.add_task(label, total=budget, completed=start, best="-", structures="-")

        def update(record: GenerationRecord) -> None:
            best = record.best_fitness
            bar.update(
                tid,
                completed=min(record.interactions, budget),
                best="-" if math.isnan(best) else f"{best:.4g}",
                structures=record.structures,
            )

        yield update


def progress_lines(
    budget: int,
    *,
    label: str = "evolving",
    stream: TextIO | None = None,
    interval: float = LOG_INTERVAL,
    clock: Callable[[], float] = time.monotonic,
) -> Callable[[GenerationRecord], None]:
    """A callback writing one plain line to ``stream`` at most every ``interval`` seconds::

        crawler: 1,200/5,000 interactions (24%), best 1.234, 5 structures, 10 s

    For logs that are not a terminal: no control characters, one line per report, flushed.
    """
    stream = sys.stderr if stream is None else stream
    began = clock()
    last = began

    def report(record: GenerationRecord) -> None:
        nonlocal last
        now = clock()
        if now - last < interval:
            return
        last = now
        done = min(record.interactions, budget)
        best = "-" if math.isnan(record.best_fitness) else f"{record.best_fitness:.4g}"
        print(
            f"{label}: {done:,}/{budget:,} interactions ({100 * done // max(budget, 1)}%), "
            f"best {best}, {record.structures} structures, {now - began:.0f} s",
            file=stream,
            flush=True,
        )

    return report


def _number(x: float) -> str:
    return "-" if math.isnan(x) else f"{x:.4g}"


class GenerationLines(Observer):
    """One plain line per exploration generation on ``stream`` (default stderr), flushed::

        crawler: generation 12, 3,400/40,000 interactions, best 1.234, mean 0.8012, median
        0.7933, std 0.2101, 10 structures, 230 genes, 240 trials in 0.081 s (2,963/s)

    (on one line): the history's columns, then the generation's trials, wall time and
    trials per second.
    """

    def __init__(self, budget: int, *, label: str = "evolving", stream: TextIO | None = None):
        self.budget, self.label = budget, label
        self.stream = sys.stderr if stream is None else stream
        self.clock = Stopwatch()

    def started(self, state: RunState) -> None:
        self.clock = Stopwatch()

    def generation(self, state: RunState, record: GenerationRecord) -> None:
        wall, _ = self.clock.lap()
        r, trials = record, record.evaluations or 0
        rate = f"{trials / wall:,.0f}/s" if wall > 0 else "-/s"
        print(
            f"{self.label}: generation {r.generation}, {min(r.interactions, self.budget):,}/"
            f"{self.budget:,} interactions, best {_number(r.best_fitness)}, mean "
            f"{_number(r.mean_fitness)}, median {_number(r.median_fitness)}, std "
            f"{_number(r.std_fitness)}, {r.structures} structures, {r.genes} genes, "
            f"{trials:,} trials in {wall:.3f} s ({rate})",
            file=self.stream,
            flush=True,
        )
