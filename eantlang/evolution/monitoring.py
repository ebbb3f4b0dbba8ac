"""Measurements of a run, kept apart from its results: ``timings.csv`` and ``timings.json``
in the run directory, and TensorBoard's event files.

Every other file of a run directory is a function of its settings (the same seed, the same
bytes); the clock is not, so what it measures goes into files of its own:

- ``timings.csv``: one row per exploration generation run —
  :data:`TIMING_FIELDS`: ``generation``, ``interactions`` (so far), ``evaluations`` (the
  generation's trials), ``wall_time`` and ``cpu_time`` (seconds of the generation: wall
  clock, and CPU of this process, its threads included — with worker processes their CPU
  is not in it), ``evaluations_per_second`` (evaluations over wall time).  A resumed run
  keeps the rows of the generations its checkpoint holds and appends its own.
- ``timings.json``: the totals of those rows (``generations``, ``evaluations``,
  ``wall_time``, ``cpu_time``, ``evaluations_per_second``), written when the run finishes,
  before the results.

:class:`TensorBoardWriter` (``pip install 'eantlang[tensorboard]'``: tensorboardX) writes
the history's columns and the timings as scalars, their step the interactions so far.
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import Any

from ..errors import ConfigurationError
from ..fileio import atomic_write, read_bytes
from ..limits import MAX_JSON_BYTES
from .checkpoint import RunState
from .observers import LineFile, Observer
from .records import GenerationRecord, Result

__all__ = [
    "INSTALL_HINT",
    "TIMING_FIELDS",
    "Stopwatch",
    "TensorBoardWriter",
    "TimingsWriter",
    "tensorboard_available",
]

TIMING_FIELDS = (
    "generation",
    "interactions",
    "evaluations",
    "wall_time",
    "cpu_time",
    "evaluations_per_second",
)
INSTALL_HINT = "pip install 'eantlang[tensorboard]'"


class Stopwatch:
    """Wall and CPU seconds between two :meth:`lap` calls."""

    def __init__(self) -> None:
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def lap(self) -> tuple[float, float]:
        """(wall, CPU) seconds since the last lap, or since the stopwatch was made."""
        wall, cpu = time.perf_counter(), time.process_time()
        took = (wall - self.wall, cpu - self.cpu)
        self.wall, self.cpu = wall, cpu
        return took


def _rate(evaluations: int, wall: float) -> float:
    return evaluations / wall if wall > 0 else 0.0


class TimingsWriter(Observer):
    """Appends a generation's row to ``timings.csv`` in ``out`` and writes the totals into
    ``timings.json`` at the end (a run resumed after its end writes nothing)."""

    def __init__(self, out: str | Path) -> None:
        self.path, self.totals = Path(out) / "timings.csv", Path(out) / "timings.json"
        self.active, self.anew = False, True
        self.lines = LineFile(self.path)
        self.rows: list[list[Any]] = []
        self.clock = Stopwatch()

    def started(self, state: RunState) -> None:
        self.active = not state.finished
        if not self.active:
            return
        self.rows, self.anew = self._kept(state.generation), True
        self.clock = Stopwatch()

    def _kept(self, generations: int) -> list[list[Any]]:
        """The rows of an earlier process for the generations before ``generations``
        (those after them are run again); none when the file is missing or not ours."""
        if not generations:
            return []
        try:
            lines = read_bytes(self.path, limit=MAX_JSON_BYTES).decode("utf-8").splitlines()
        except (OSError, UnicodeDecodeError):
            return []
        rows: list[list[Any]] = []
        for line in lines[1:]:
            parts = line.split(",")
            try:
                row = [int(parts[0]), int(parts[1]), int(parts[2]), *map(float, parts[3:])]
            except ValueError:
                break
            if len(row) != len(TIMING_FIELDS) or row[0] != len(rows) or row[0] >= generations:
                break
            rows.append(row)
        return rows

    def generation(self, state: RunState, record: GenerationRecord) -> None:
        if not self.active:
            return
        wall, cpu = self.clock.lap()
        evals = record.evaluations or 0
        row = [record.generation, record.interactions, evals, wall, cpu, _rate(evals, wall)]
        self.rows.append(row)
        if self.anew:  # the header and the rows kept, with the first row
            header = ",".join(TIMING_FIELDS) + "\n"
            atomic_write(self.path, header + "".join(_line(r) for r in self.rows))
            self.anew = False
        else:
            self.lines.append(_line(row))

    def interrupted(self) -> None:
        self.lines.close()

    def finished(self, result: Result) -> None:
        self.lines.close()
        if not self.active:
            return
        evals = sum(r[2] for r in self.rows)
        wall = math.fsum(r[3] for r in self.rows)
        totals = {
            "generations": len(self.rows),
            "evaluations": evals,
            "wall_time": round(wall, 6),
            "cpu_time": round(math.fsum(r[4] for r in self.rows), 6),
            "evaluations_per_second": round(_rate(evals, wall), 3),
        }
        atomic_write(self.totals, json.dumps(totals, indent=2) + "\n")


def _line(row: list[Any]) -> str:
    g, n, e, wall, cpu, rate = row
    return f"{g},{n},{e},{wall:.6f},{cpu:.6f},{rate:.3f}\n"


def tensorboard_available() -> bool:
    """Whether tensorboardX, :class:`TensorBoardWriter`'s one requirement, can be imported."""
    try:
        import tensorboardX  # noqa: F401
    except ImportError:
        return False
    return True


class TensorBoardWriter(Observer):
    """Writes TensorBoard scalars into ``logdir`` (a directory of event files, made if it
    is missing): per generation ``history/<column>`` for every column of ``history.csv``
    but ``interactions`` (NaN left out), and ``timings/wall_time``,
    ``timings/cpu_time``, ``timings/evaluations_per_second``; the step is the
    interactions so far.  :class:`~eantlang.errors.ConfigurationError` without
    tensorboardX."""

    def __init__(self, logdir: str | os.PathLike[str]) -> None:
        if not tensorboard_available():
            raise ConfigurationError(
                f"TensorBoard logging needs tensorboardX, which is not installed; install it "
                f"with: {INSTALL_HINT}"
            )
        self.logdir = Path(logdir)
        self.writer: Any = None
        self.clock = Stopwatch()

    def started(self, state: RunState) -> None:
        from tensorboardX import SummaryWriter

        # Made here, when the run starts: a run refused before it leaves no event file.
        self.writer = SummaryWriter(logdir=str(self.logdir))
        self.clock = Stopwatch()

    def generation(self, state: RunState, record: GenerationRecord) -> None:
        from .records import HISTORY_FIELDS

        if self.writer is None:
            return
        wall, cpu = self.clock.lap()
        step = record.interactions
        for name, value in zip(HISTORY_FIELDS, record.row(), strict=True):
            if name != "interactions" and value is not None:
                self.writer.add_scalar(f"history/{name}", value, step)
        self.writer.add_scalar("timings/wall_time", wall, step)
        self.writer.add_scalar("timings/cpu_time", cpu, step)
        self.writer.add_scalar(
            "timings/evaluations_per_second", _rate(record.evaluations or 0, wall), step
        )

    def finished(self, result: Result) -> None:
        self.close()

    def interrupted(self) -> None:
        self.close()

    def close(self) -> None:
        """Flush and close the event file (idempotent)."""
        if self.writer is not None:
            self.writer.close()
            self.writer = None
