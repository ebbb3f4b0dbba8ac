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
import json
import math
import re
from collections.abc import Callable, Mapping

from ..tasks.options import MAX_STEPS, Choice, Int, Kind, Kwargs, Number, Option, Pair, TaskKind
from ._common import USAGE, CliError, integer

__all__ = [
    "MAX_COUNT",
    "MAX_GENES",
    "MAX_SEED",
    "MAX_STEPS",
    "OPTIMUM_MEMORY",
    "add_crawler_options",
    "add_task_flags",
    "argtype",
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


def argtype(kind: Kind) -> Callable:
    """The argparse type of a task option's value kind (:mod:`eantlang.tasks.options`):
    the value strictly spelt, in the kind's bounds."""
    if isinstance(kind, Int):
        return integer(kind.low, kind.high, kind.what)
    if isinstance(kind, Number):
        return number(kind.low, kind.high, low_open=kind.low_open, what=kind.what)
    if isinstance(kind, Pair):
        return pair(kind.what)
    if isinstance(kind, Kwargs):
        return kwargs(kind)
    if isinstance(kind, Choice):

        def parse(text: str) -> str:
            if text not in kind.choices:
                raise argparse.ArgumentTypeError(
                    f"expected {' or '.join(kind.choices)} but got {text!r}"
                )
            return text

        parse.__name__ = "choice"
        return parse
    raise TypeError(f"no argparse type for {kind!r}")


def _no_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")


def kwargs(kind: Kwargs) -> Callable:
    """An argparse type: a JSON object of names to scalars (``{"continuous": true}``),
    checked by ``kind`` (no NaN or Infinity, no null, no nested values)."""

    def parse(text: str) -> dict:
        try:
            value = json.loads(text, parse_constant=_no_constant)
        except ValueError as exc:
            reason = str(exc).splitlines()[0] if str(exc) else "not JSON"
            raise argparse.ArgumentTypeError(
                f"expected {kind.what} but got {text!r} ({reason})"
            ) from None
        try:
            return kind.check(value)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(f"{exc} in {text!r}") from None

    parse.__name__ = "kwargs"
    return parse


def _bounds(kind: Kind) -> str:
    if isinstance(kind, Int):
        return f"{kind.low}..{kind.high:,}" if kind.high is not None else f">= {kind.low}"
    if isinstance(kind, Number) and kind.low is not None:
        if kind.high is None:
            return f"{'>' if kind.low_open else '>='} {kind.low:g}"
        return f"in {'(' if kind.low_open else '['}{kind.low:g}, {kind.high:g}]"
    return ""


def _shown(value: object) -> str:
    if isinstance(value, (tuple, list)):
        return ",".join(f"{v:g}" for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def option_help(kind: TaskKind, option: Option) -> str:
    """The help of a task option's flag: what it is, its bounds and its default."""
    parts = [option.help]
    bounds = _bounds(option.kind)
    if bounds and bounds not in option.help:
        parts.append(bounds)
    text = ", ".join(parts)
    if option.default is not None:
        text += f" (default {_shown(option.default)})"
    if kind.name == "crawler" and option.name == "delta_max":
        from ..tasks.crawler import CrawlerParams
        from ..tasks.crawler.optimum import max_useful_move

        width = max_useful_move(CrawlerParams())
        text += (
            f"; any size: a change beyond {width} (the wider joint range) lands on the "
            f"joint's limit, so v* takes the memory and gives the value of {width}"
        )
    if kind.name == "crawler" and option.name == "steps":
        from ..tasks.crawler import CrawlerParams

        defaults = CrawlerParams()
        text += (
            f"; v* takes (N+1) × {_grid_cells(defaults) * 8 / 1024:.0f} KiB of memory, at most "
            f"{_size(OPTIMUM_MEMORY)} (N up to {max_optimum_steps(defaults):,})"
        )
    return text


def add_task_flags(
    group: argparse._ArgumentGroup | argparse.ArgumentParser,
    kinds: tuple[TaskKind, ...],
    *,
    skip: tuple[str, ...] = (),
) -> dict[str, str]:
    """Add a flag for every option of ``kinds`` that has one (one flag for the options of
    several tasks that share it, its help naming each task's meaning); returns flag ->
    argparse dest.  A flag's value is parsed by its option's kind where every task that
    takes it agrees on the kind, else only as a number, to be checked against the task's
    own option once the task is known (:func:`task_flag_options`)."""
    flags: dict[str, list[tuple[TaskKind, Option]]] = {}
    for kind in kinds:
        for option in kind.options:
            if option.flag is not None and option.flag not in skip:
                flags.setdefault(option.flag, []).append((kind, option))
    dests = {}
    for flag, owners in flags.items():
        kinds_of = {o.kind for _, o in owners}
        first = owners[0][1]
        if len(kinds_of) == 1:
            parse = argtype(first.kind)
        else:
            parse = number() if isinstance(first.kind, Number) else argtype(first.kind)
        seen: dict[str, list[str]] = {}
        for kind, option in owners:
            seen.setdefault(option_help(kind, option), []).append(kind.name)
        help_ = "; ".join(f"{'/'.join(names)}: {text}" for text, names in seen.items())
        dest = flag.removeprefix("--").replace("-", "_")
        group.add_argument(flag, dest=dest, type=parse, metavar=first.metavar, help=help_)
        dests[flag] = dest
    return dests


def add_crawler_options(group: argparse._ArgumentGroup | argparse.ArgumentParser) -> None:
    """Add the crawler's TASK OPTIONS: ``--delta-max``, ``--steps``, ``--theta0`` (from the
    crawler's schema of options)."""
    from ..tasks.crawler.task import KIND

    for option in KIND.options:
        if option.name in ("delta_max", "steps", "theta0"):
            group.add_argument(
                option.flag,
                type=argtype(option.kind),
                metavar=option.metavar,
                help=option_help(KIND, option),
            )


def crawler_params(args: argparse.Namespace | Mapping, command: str, *, optimum: bool = True):
    """The :class:`~eantlang.tasks.crawler.CrawlerParams` of the parsed options or of a
    task's options (defaults for those not given).  Values the task rejects, and a v*
    table (``optimum``) that would not fit in :data:`OPTIMUM_MEMORY`, are usage errors with
    the command's prefix."""
    from ..tasks.crawler import CrawlerError, CrawlerParams

    values = args if isinstance(args, Mapping) else vars(args)
    changes = {
        key: tuple(values[key]) if key == "theta0" else values[key]
        for key in ("delta_max", "steps", "theta0")
        if values.get(key) is not None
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


# -- the task options of eant evolve (their schema: eantlang.tasks.options) ----------------


def task_flags() -> dict[str, str]:
    """Every task option's flag -> its argparse dest (the flags of :func:`register`)."""
    from ..tasks.registry import KINDS

    return {
        o.flag: o.flag.removeprefix("--").replace("-", "_")
        for kind in KINDS
        for o in kind.options
        if o.flag is not None
    }


def task_options(
    name: str, given: dict[str, object], flags: dict[str, object], *, command: str = "evolve"
) -> dict:
    """The task's options: the run file's (``given``, already checked) with the flags'
    (flag -> value) over them, each checked by the task's schema; the names are
    make_task's.  ``command`` (``evolve``, ``trial``) words the errors; the crawler's v*
    memory is checked for ``evolve`` only (a trial computes no v*)."""
    from ..tasks.registry import kind_of

    kind = kind_of(name)
    options = {k: v for k, v in given.items() if v is not None}
    for flag, value in flags.items():
        if value is None:
            continue
        option = kind.by_flag(flag)
        if option is None:
            raise CliError(f"eant {command}: error: task {name} does not take {flag}", USAGE)
        try:
            options[option.name] = option.check(value)
        except ValueError as exc:
            reason = str(exc)
            try:  # the flag's own words, as argparse says them for a single task's flag
                argtype(option.kind)(shown(value))
            except argparse.ArgumentTypeError as words:
                reason = str(words)
            raise CliError(
                f"eant {command}: error: argument {flag}: {reason} for task {name} "
                f"(see 'eant {command} --help')",
                USAGE,
            ) from None
    if kind.name == "crawler":
        # The options' checks and v*'s memory, as eant crawl's.
        crawler_params(options, command, optimum=command == "evolve")
    return options


def flag_options(args: argparse.Namespace) -> dict[str, object]:
    """The task options' flags given (flag -> value), the backend among them."""
    return {
        flag: getattr(args, dest)
        for flag, dest in task_flags().items()
        if getattr(args, dest, None) is not None
    }


def has_backend(task: str) -> bool:
    """True for the tasks whose backend is an option (recorded in ``settings.json``)."""
    from ..tasks.registry import kind_of

    return kind_of(task).option("backend") is not None


def shown(value: object) -> str:
    """A recorded or given value as a flag would spell it (``8``, ``0.8``, ``70,40``)."""
    if isinstance(value, dict):
        return json.dumps(value, sort_keys=True)
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    if isinstance(value, (list, tuple)):
        return ",".join(shown(v) for v in value)
    return str(value)
