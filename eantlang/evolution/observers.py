"""Observers of a run: what happens beside the loop, after every exploration generation and
at the end (neat-python's reporters are the model; genomes stay immutable and every random
number stays the loop's own).

The engine (:func:`eantlang.evolution.engine.run_loop`) calls every observer's
:meth:`Observer.started` once, :meth:`Observer.generation` after each exploration
generation, and :meth:`Observer.finished` with the :class:`~.records.Result`.  A run with a
directory is observed by a :class:`CheckpointWriter`, a :class:`HistoryWriter` and a
:class:`ResultsWriter`, in that order; a user's ``callback(record)`` is a
:class:`Callback`, and the CLI's progress display (:mod:`eantlang.evolution.progress`) is
one.  An exception an observer raises stops the run, which can then be resumed; a callback
or an observer's ``generation`` that returns :data:`eantlang.STOP` ends it finished (every
observer's :meth:`Observer.stopped` is then called, and the checkpoint rewritten).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..tasks.base import Task
from .checkpoint import RunState, write_checkpoint
from .records import GenerationRecord, Result

__all__ = ["Callback", "CheckpointWriter", "HistoryWriter", "Observer", "ResultsWriter"]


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


class Callback(Observer):
    """``function(record)`` after every generation."""

    def __init__(self, function: Callable[[GenerationRecord], Any]) -> None:
        self.function = function

    def generation(self, state: RunState, record: GenerationRecord) -> Any:
        return self.function(record)


class CheckpointWriter(Observer):
    """Replaces ``checkpoint.json`` in ``out`` after every generation (with the digests of
    the run's ``settings``)."""

    def __init__(self, out: str | Path, settings: dict[str, Any]) -> None:
        self.out, self.settings = Path(out), settings

    def generation(self, state: RunState, record: GenerationRecord) -> None:
        write_checkpoint(self.out, state.to_json(), self.settings)

    def stopped(self, state: RunState) -> None:
        write_checkpoint(self.out, state.to_json(), self.settings)


class HistoryWriter(Observer):
    """Replaces ``history.csv`` in ``out`` after every generation."""

    def __init__(self, out: str | Path) -> None:
        self.out = Path(out)

    def generation(self, state: RunState, record: GenerationRecord) -> None:
        from .results import write_history

        write_history(self.out / "history.csv", state.history)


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
