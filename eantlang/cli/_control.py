"""How ``eant evolve`` is watched and stopped: ``--time-limit SECONDS`` (the run stopped at
the first generation boundary after the limit, its checkpoint written, to be continued by
``--resume``), SIGTERM, and the observers of ``-v`` and ``--tensorboard``."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from ._common import USAGE, CliError, shown

__all__ = ["Terminated", "TimeLimit", "TimeUp", "flag_observers", "seconds", "terminate"]


def seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number of seconds > 0 but got {text!r}")
    return value


class TimeUp(Exception):
    """The time limit passed: raised at a generation boundary, after the checkpoint."""


class TimeLimit:
    """An observer that ends the run at the first generation boundary after ``seconds``
    (after the checkpoint: it comes after the run's writers), unless the run is finished.
    It has every hook of :class:`eantlang.evolution.observers.Observer` without importing it
    (``eant --help`` loads no numpy)."""

    def __init__(self, seconds: float) -> None:
        self.seconds, self.start = seconds, time.monotonic()

    def generation(self, state, record) -> None:
        if not state.finished and time.monotonic() - self.start >= self.seconds:
            raise TimeUp(record.generation)

    def started(self, state) -> None:
        pass

    def stopped(self, state) -> None:
        pass

    def finished(self, result) -> None:
        pass

    def interrupted(self) -> None:
        pass


class Terminated(Exception):
    """SIGTERM during a run: stopped as Ctrl-C stops it (workers ended, a resume hint)."""


def terminate(signum, frame) -> None:
    raise Terminated


def flag_observers(args: argparse.Namespace, budget: int, label: str) -> list:
    """The observers the flags ask for: ``-v``'s lines, ``--tensorboard``'s event files."""
    observers: list = []
    if args.verbose:
        from ..evolution.progress import GenerationLines

        observers.append(GenerationLines(budget, label=label))
    if args.tensorboard is not None:
        from ..evolution.monitoring import (
            INSTALL_HINT,
            TensorBoardWriter,
            tensorboard_available,
        )

        if not tensorboard_available():
            raise CliError(
                "eant evolve: error: --tensorboard needs tensorboardX, which is not "
                f"installed; install it with: {INSTALL_HINT}",
                USAGE,
            )
        where = Path(args.tensorboard)
        if args.tensorboard == "" or (where.exists() and not where.is_dir()):
            raise CliError(
                f"eant evolve: error: --tensorboard {shown(where)}: not a directory; give a "
                "directory for the event files",
                USAGE,
            )
        observers.append(TensorBoardWriter(where))
    return observers
