"""``eant evolve --time-limit SECONDS``: the run stopped at the first generation boundary
after the limit, its checkpoint written, to be continued by ``--resume``."""

from __future__ import annotations

import argparse
import math
import time

__all__ = ["TimeLimit", "TimeUp", "seconds"]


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
    (after the checkpoint: it comes after the run's writers), unless the run is finished."""

    def __init__(self, seconds: float) -> None:
        self.seconds, self.start = seconds, time.monotonic()

    def started(self, state) -> None:
        pass

    def generation(self, state, record) -> None:
        if not state.finished and time.monotonic() - self.start >= self.seconds:
            raise TimeUp(record.generation)

    def stopped(self, state) -> None:
        pass

    def finished(self, result) -> None:
        pass
