"""The argument types and task options shared by every subcommand.

One definition per kind of value, so that ``eant crawl`` and ``eant evolve`` (and any later
command taking the same TASK OPTIONS) accept, bound and explain them alike:

- integers are parsed strictly: ASCII digits only, an optional ``-`` (so that a negative
  count is reported as such), nothing else — no blanks (``' 5 '``), no ``_`` (``1_000``), no
  other scripts' digits (``'٥'``), all of which :class:`int` would take;
- numbers are finite decimals in the same strict spelling (no ``inf``, ``nan``, ``1_0``);
- every bound is stated in ``--help`` and enforced here, as an argparse error
  (``eant CMD: error: argument --steps: ...``, exit 2);
- the crawler's options (``--delta-max``, ``--steps``, ``--theta0``) are checked by
  :class:`~eantlang.tasks.crawler.CrawlerParams` itself, their errors reported with the
  command's prefix, and the memory of the dynamic programme for v* (crawler contract,
  "Interactions and learned") is estimated before it is allocated.
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable

from ..limits import MAX_STEPS
from ._common import USAGE, CliError, integer

__all__ = [
    "MAX_COUNT",
    "MAX_GENES",
    "MAX_SEED",
    "MAX_STEPS",
    "OPTIMUM_MEMORY",
    "add_crawler_options",
    "crawler_params",
    "fraction",
    "integer",
    "number",
    "pair",
]

#: Structural mutations of one ``eant mutate``.  Each costs time linear in the genome's size;
#: the size compounds (every neuron is chosen with probability P), so it is bounded too.
MAX_COUNT = 1_000
#: Genes of the genome ``eant mutate`` may grow to (a few seconds of mutations, MBs of text).
MAX_GENES = 20_000
#: Seeds are NumPy SeedSequence entropy; 2^63 − 1 keeps them in a signed 64-bit integer.
MAX_SEED = 2**63 - 1
#: Bytes the table of v*'s dynamic programme may take (N + 1 layers of the pose grid).
OPTIMUM_MEMORY = 2 * 1024**3

_DECIMAL = re.compile(r"[-+]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][-+]?[0-9]{1,4})?", re.ASCII)


def _decimal(text: str) -> float | None:
    if not _DECIMAL.fullmatch(text):
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def number(
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    what: str = "a number",
) -> Callable:
    """An argparse type: a finite, strictly spelt decimal, in the bounds given (``low``
    excluded when ``low_open``)."""
    if low is None and high is None:
        bounds = f"a finite {what.removeprefix('a ')}"
    elif high is None:
        bounds = f"{what} {'>' if low_open else '>='} {low:g}"
    else:
        bounds = f"{what} in {'(' if low_open else '['}{low:g}, {high:g}]"

    def parse(text: str) -> float:
        value = _decimal(text)
        if (
            value is None
            or (low is not None and (value <= low if low_open else value < low))
            or (high is not None and value > high)
        ):
            raise argparse.ArgumentTypeError(f"expected {bounds} but got {text!r}")
        return value

    parse.__name__ = "number"
    return parse


#: A fraction in (0, 1]: the crawler's ``--target`` (of v*; above 1 is unreachable).
fraction = number(0.0, 1.0, low_open=True, what="a fraction")


def pair(what: str = "two angles in degrees as T1,T2 (e.g. 75,50)") -> Callable:
    """An argparse type: two finite decimals separated by a comma."""

    def parse(text: str) -> tuple[float, float]:
        parts = text.split(",")
        values = [_decimal(p) for p in parts] if len(parts) == 2 else [None]
        if any(v is None for v in values):
            raise argparse.ArgumentTypeError(f"expected {what} but got {text!r}")
        return (values[0], values[1])  # type: ignore[return-value]

    parse.__name__ = "pair"
    return parse


def add_crawler_options(group: argparse._ArgumentGroup | argparse.ArgumentParser) -> None:
    """Add the crawler's TASK OPTIONS: ``--delta-max``, ``--steps``, ``--theta0``."""
    from ..tasks.crawler import CrawlerParams

    defaults = CrawlerParams()
    group.add_argument(
        "--delta-max",
        type=number(0.0, low_open=True, what="a number of degrees"),
        metavar="DEG",
        help=f"largest joint change per time step, degrees > 0 (default {defaults.delta_max:g})",
    )
    group.add_argument(
        "--steps",
        type=integer(1, MAX_STEPS, what="a number of steps"),
        metavar="N",
        help=f"time steps per trial, 1..{MAX_STEPS:,} (default {defaults.steps}); v* takes "
        f"(N+1) × {_grid_cells(defaults) * 8 / 1024:.0f} KiB of memory, at most "
        f"{_size(OPTIMUM_MEMORY)} (N up to {max_optimum_steps(defaults):,})",
    )
    group.add_argument(
        "--theta0",
        type=pair(),
        metavar="T1,T2",
        help="start pose, degrees (default {:g},{:g})".format(*defaults.theta0),
    )


def crawler_params(args: argparse.Namespace, command: str, *, optimum: bool = True):
    """The :class:`~eantlang.tasks.crawler.CrawlerParams` of the parsed options (defaults for
    those not given).  Values the task rejects, and a v* table (``optimum``) that would not
    fit in :data:`OPTIMUM_MEMORY`, are usage errors with the command's prefix."""
    from ..tasks.crawler import CrawlerError, CrawlerParams

    changes = {
        key: getattr(args, key)
        for key in ("delta_max", "steps", "theta0")
        if getattr(args, key, None) is not None
    }
    try:
        params = CrawlerParams(**changes)
    except CrawlerError as exc:
        # "CrawlerParams: theta0 must ..." reads better with the option's name.
        message = str(exc).removeprefix("CrawlerParams: ")
        raise CliError(f"eant {command}: error: {message}", USAGE) from None
    if optimum:
        need = optimum_memory(params)
        if need > OPTIMUM_MEMORY:
            raise CliError(
                f"eant {command}: error: argument --steps: v* over {params.steps:,} steps "
                f"needs about {_size(need)} of memory (at most {_size(OPTIMUM_MEMORY)}); "
                f"use at most {max_optimum_steps(params):,} steps",
                USAGE,
            )
    return params


def optimum_memory(params) -> int:
    """Bytes of the table of v*'s dynamic programme: N + 1 layers of the pose grid (float64),
    the grid being the poses on the 1° grid within the joint ranges."""
    return (params.steps + 1) * _grid_cells(params) * 8


def max_optimum_steps(params) -> int:
    """The most steps whose v* table fits in :data:`OPTIMUM_MEMORY`."""
    return OPTIMUM_MEMORY // (_grid_cells(params) * 8) - 1


def _grid_cells(params) -> int:
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    # One pose per degree within each range (+1 for both ends, +1 for an off-grid start).
    return (math.floor(hi1 - lo1) + 2) * (math.floor(hi2 - lo2) + 2)


def _size(n: int) -> str:
    for unit, scale in (("TiB", 1024**4), ("GiB", 1024**3), ("MiB", 1024**2)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n / 1024:.0f} KiB"
