"""Observers of a run: what happens beside the loop, after every exploration generation and
at the end (neat-python's reporters are the model; genomes stay immutable and every random
number stays the loop's own).

The engine (:func:`eantlang.evolution.engine.run_loop`) calls every observer's
:meth:`Observer.started` once, :meth:`Observer.generation` after each exploration
generation, :meth:`Observer.finished` with the :class:`~.records.Result` — or, when an
exception stops the run (an observer's, Ctrl-C, SIGTERM, a worker that died),
:meth:`Observer.interrupted` before the exception goes on.  A run with a directory is
observed by a :class:`CheckpointWriter`, a :class:`HistoryWriter`, a
:class:`~.monitoring.TimingsWriter` and a :class:`ResultsWriter`, in that order; a user's
``callback(record)`` is a :class:`Callback`, and the CLI's progress display
(:mod:`eantlang.evolution.progress`) is one.  An exception an observer raises stops the run,
which can then be resumed; a callback or an observer's ``generation`` that returns
:data:`eantlang.STOP` ends it finished (every observer's :meth:`Observer.stopped` is then
called, and the checkpoint rewritten).

What each writer costs stays flat in the length of the run: ``history.csv`` grows by one
appended line a generation, and ``checkpoint.json`` is written on a schedule
(:class:`CheckpointWriter`), not after every generation.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

from ..tasks.base import Task
from .checkpoint import RunState, settings_fields, write_checkpoint
from .records import GenerationRecord, Result

__all__ = [
    "CHECKPOINT_INTERVAL",
    "CHECKPOINT_SHARE",
    "Callback",
    "CheckpointWriter",
    "HistoryWriter",
    "LineFile",
    "Observer",
    "ResultsWriter",
]

#: Seconds of a run between two checkpoints at least (a crash loses at most about this
#: much work, or :data:`CHECKPOINT_SHARE` times the last checkpoint's writing time).
CHECKPOINT_INTERVAL = 2.0
#: A checkpoint waits at least this many times as long as the last one took to write: the
#: checkpoints cost at most 1/CHECKPOINT_SHARE of the run's time, however large they grow.
CHECKPOINT_SHARE = 50


class Observer:
    """Does nothing by default; override the hooks you need."""

    def started(self, state: RunState) -> None:
        """Before the first generation this call runs (``state`` may be resumed)."""

    def generation(self, state: RunState, record: GenerationRecord) -> Any:
        """After exploration generation ``record.generation``; ``state`` is the state the
        next generation starts from.  Returning :data:`eantlang.STOP` ends the run after
        this generation (finished, its result files written)."""

    def stopped(self, state: RunState) -> None:
        """The run was asked to stop after the last generation (:data:`eantlang.STOP`):
        ``state`` is its final state, now finished."""

    def finished(self, result: Result) -> None:
        """At the end of the run."""

    def interrupted(self) -> None:
        """The run was stopped by an exception (raised on after this call): save what must
        survive, close what is open.  The state may be half-way through a generation."""


class Callback(Observer):
    """``function(record)`` after every generation."""

    def __init__(self, function: Callable[[GenerationRecord], Any]) -> None:
        self.function = function

    def generation(self, state: RunState, record: GenerationRecord) -> Any:
        return self.function(record)


class CheckpointWriter(Observer):
    """Writes ``checkpoint.json`` in ``out`` (with the digests of the run's ``settings``):
    after the last generation, when the run is interrupted (:meth:`interrupted`: the state
    after the last complete generation), and otherwise once ``interval`` seconds (default
    :data:`CHECKPOINT_INTERVAL`; 0: after every generation) and :data:`CHECKPOINT_SHARE`
    times the last write's time have passed since the last write.  Between two writes the
    state after each generation is kept as a :meth:`~.checkpoint.RunState.frozen` copy,
    not encoded.  Which generations are written depends on the clock, what is written does
    not: a run resumed from any of its checkpoints ends with the uninterrupted run's files."""

    def __init__(
        self,
        out: str | Path,
        settings: dict[str, Any],
        *,
        interval: float | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.out, self.settings = Path(out), settings
        self.fields = settings_fields(settings)
        self.interval = CHECKPOINT_INTERVAL if interval is None else interval
        self.clock = clock
        self.pending: RunState | None = None
        self.last = clock()
        self.cost = 0.0

    def started(self, state: RunState) -> None:
        self.pending, self.last = None, self.clock()

    def generation(self, state: RunState, record: GenerationRecord) -> None:
        self.pending = state.frozen()
        wait = max(self.interval, CHECKPOINT_SHARE * self.cost)
        if state.finished or self.clock() - self.last >= wait:
            self.write()

    def interrupted(self) -> None:
        self.write()

    def stopped(self, state: RunState) -> None:
        self.pending = state.frozen()
        self.write()

    def write(self) -> None:
        """Write the state kept since the last write, if any."""
        if self.pending is None:
            return
        began = self.clock()
        write_checkpoint(self.out, self.pending.to_json(), self.settings, fields=self.fields)
        self.pending = None
        self.last = self.clock()
        self.cost = self.last - began


class LineFile:
    """A text file that lines are appended to: opened at the first, flushed after each
    (not synced), closed by :meth:`close`."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.file: IO[str] | None = None

    def append(self, line: str) -> None:
        if self.file is None:
            self.file = open(self.path, "a", encoding="utf-8", newline="")  # noqa: SIM115
        self.file.write(line)
        self.file.flush()

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self.file is not None:
            self.file.close()
            self.file = None


class HistoryWriter(Observer):
    """Appends each generation's row to ``history.csv`` in ``out`` (a :class:`LineFile`:
    a resumed run writes the file anew from its checkpoint, dropping rows written after it;
    the results rewrite it whole, atomically, at the end)."""

    def __init__(self, out: str | Path) -> None:
        self.path = Path(out) / "history.csv"
        self.lines = LineFile(self.path)
        self.anew = True

    def started(self, state: RunState) -> None:
        from .results import write_history

        self.anew = not state.history
        if state.history and not state.finished:  # resumed: the rows of the checkpoint
            write_history(self.path, state.history)

    def generation(self, state: RunState, record: GenerationRecord) -> None:
        from .results import history_line, write_history

        if self.anew:  # the first row: the header with it, over whatever was there
            write_history(self.path, state.history)
            self.anew = False
        else:
            self.lines.append(history_line(record))

    def finished(self, result: Result) -> None:
        self.lines.close()

    def interrupted(self) -> None:
        self.lines.close()


class ResultsWriter(Observer):
    """Writes the result files into ``out`` at the end — unless the run had finished and
    its results were all written (``summary.json`` comes last) before this call: a run
    resumed after its end recomputes and rewrites nothing."""

    def __init__(self, out: str | Path, task: Task) -> None:
        self.out, self.task = Path(out), task
        self.written = False

    def started(self, state: RunState) -> None:
        self.written = state.finished and (self.out / "summary.json").exists()

    def finished(self, result: Result) -> None:
        if not self.written:
            from .results import write_results

            write_results(self.out, result, self.task)
            self.written = True
