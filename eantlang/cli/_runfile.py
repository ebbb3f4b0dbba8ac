"""Run files: ``eant evolve --config run.toml`` and ``--dump-config``.

A run file sets every field of a run, in TOML (read with the standard library's
:mod:`tomllib`)::

    task = "crawler"          # crawler, xor, dpole, dpole-nv or gym:<environment id>
    seed = 0
    workers = 1
    out = "runs/crawler-0"    # optional: runs/<task>-<seed> by default
    from = "mine.eant"        # optional: start from this genome (or initial = '''...''')
    genome = "mine"           # optional: the block of `from` to start from

    [task_options]            # the task's options, as `make_task` takes them
    steps = 50
    backend = "compiled"      # crawler, dpole, dpole-nv: the evaluation backend

    [evolution]               # every field of EvolutionConfig
    budget = 10000
    strategy = "es"

Validation is declared, not written out per field: the top-level keys are a table of
:class:`Key` (a name and one validator each), each task's options its own schema (the
:class:`~eantlang.tasks.options.Option` records of its module, whose value kinds also make
the command line's flags), and ``[evolution]`` is checked by
:class:`~eantlang.evolution.EvolutionConfig` itself — one validator per field, each field
alone first (so that an error points at its line), then all together. Unknown keys and bad
values are errors naming the file and the key's line, exit 2.

:func:`dump` writes the TOML of a run such that ``--config`` on it reproduces the run bit
for bit (every task option with its effective value, the backend among them, and every
EvolutionConfig field explicit, as the run recorded it in settings.json).
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..limits import MAX_COUNT
from ._common import USAGE, CliError, integer
from ._options import MAX_SEED

__all__ = ["Key", "RunSpec", "dump", "read"]


@dataclass(frozen=True, slots=True)
class Key:
    """One key of a run file: its name and the validator of its value (returns the value,
    normalised, or raises ValueError with the reason)."""

    name: str
    check: Callable[[Any], Any]
    doc: str = ""


def _of_type(kinds: tuple[type, ...], what: str) -> Callable[[Any], Any]:
    def check(value: Any) -> Any:
        if isinstance(value, bool) and bool not in kinds:
            raise ValueError(f"expected {what} but got {value!r}")
        if not isinstance(value, kinds):
            raise ValueError(f"expected {what} but got {value!r}")
        return value

    return check


def _int(low: int, high: int | None = None, what: str = "an integer") -> Callable[[Any], int]:
    # The command line's type, on the value's decimal spelling: one rule for both.
    parse = integer(low, high, what)

    def check(value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"expected {what} but got {value!r}")
        try:
            return parse(str(value))
        except argparse.ArgumentTypeError as exc:
            raise ValueError(str(exc)) from None

    return check


def _task_name(value: Any) -> str:
    from ..tasks.registry import TaskError, expected_names, kind_of

    value = _of_type((str,), "a task name")(value)
    try:
        kind_of(value)
    except TaskError:
        raise ValueError(f"expected {expected_names()} but got {value!r}") from None
    return value


_text = _of_type((str,), "a string")


#: The top-level keys of a run file.
TOP: tuple[Key, ...] = (
    Key("task", _task_name, "crawler, xor, dpole, dpole-nv or gym:<environment id>"),
    Key("seed", _int(0, MAX_SEED, "a seed"), "the run's seed"),
    Key("workers", _int(1, 1024, "a number of workers"), "worker processes"),
    Key("out", _text, "the run directory"),
    Key("from", _text, "a genome file to start from"),
    Key("genome", _text, "the block of `from` to start from"),
    Key("initial", _text, "the genome to start from, as text"),
)

@dataclass
class RunSpec:
    """What a run file (and the flags over it) says of a run; None: not said."""

    task: str | None = None
    seed: int | None = None
    workers: int | None = None
    out: str | None = None
    from_file: str | None = None
    genome: str | None = None
    initial: str | None = None
    task_options: dict[str, Any] = field(default_factory=dict)
    evolution: dict[str, Any] = field(default_factory=dict)


def read(path: str) -> RunSpec:
    """The :class:`RunSpec` of the run file at ``path``; a :class:`CliError` (exit 2) naming
    the file and line for an unreadable file, a TOML error, an unknown key or a bad value."""
    from ..evolution.config import FIELDS, ConfigError, EvolutionConfig
    from ..fileio import read_bytes
    from ..limits import MAX_TEXT_BYTES

    try:
        raw = read_bytes(path, limit=MAX_TEXT_BYTES)
        text = raw.decode("utf-8")
    except FileNotFoundError:
        raise CliError(f"{path}: no such file", USAGE) from None
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise CliError(f"{path}:{line}: not UTF-8 text (byte {exc.start})", USAGE) from None
    except OSError as exc:
        raise CliError(f"{path}: cannot read: {exc.strerror or exc}", USAGE) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        # "Invalid value (at line 3, column 7)": the line first, as every file error.
        message = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", message)
        where = f"{path}:{m[1]}:{m[2]}" if m else path
        reason = re.sub(r"\s*\(at line \d+, column \d+\)", "", message) or "invalid TOML"
        raise CliError(f"{where}: not a TOML run file: {reason}", USAGE) from None
    except ValueError:  # an integer of more digits than Python converts
        long = max(re.finditer(r"[0-9][0-9_]*", text), key=lambda m: len(m[0]))
        line = text.count("\n", 0, long.start()) + 1
        digits = len(long[0].replace("_", ""))
        raise CliError(
            f"{path}:{line}: an integer of {digits:,} digits; a run file's numbers have at "
            f"most {sys.get_int_max_str_digits():,}",
            USAGE,
        ) from None

    def bad(table: str | None, key: str | None, reason: str) -> CliError:
        line = _line_of(text, table, key)
        where = f"{path}:{line}" if line else path
        name = key if table is None else (f"[{table}]" if key is None else f"{table}.{key}")
        return CliError(f"{where}: {name}: {reason}", USAGE)

    # A count of more digits than an option takes (30, :func:`._common.integer`) is of no
    # use, and one of more than 100 would start a run whose settings.json no resume reads.
    evolution = data.get("evolution")
    for key, value in evolution.items() if type(evolution) is dict else ():
        if type(value) is int and abs(value) >= MAX_COUNT:
            digits = len(str(abs(value)))
            raise bad("evolution", key, f"expected at most 30 digits but got {digits:,}")

    spec = RunSpec()
    top = {k.name: k for k in TOP}
    tables = ("task_options", "evolution")
    for key, value in data.items():
        if key in tables:
            if not isinstance(value, dict):
                raise bad(None, key, "expected a table")
            continue
        if key not in top:
            close = difflib.get_close_matches(key, [*top, *tables], n=1)
            known = f"did you mean {close[0]!r}?" if close else (
                ", ".join([*top, *(f"[{t}]" for t in tables)])
            )
            raise bad(None, key, f"unknown key (a run file has {known})")
        try:
            checked = top[key].check(value)
        except ValueError as exc:
            raise bad(None, key, str(exc)) from None
        setattr(spec, "from_file" if key == "from" else key, checked)
    if spec.from_file is not None and spec.initial is not None:
        raise bad(None, "initial", "give either `from` (a file) or `initial` (its text)")

    options = data.get("task_options", {})
    if options:
        if spec.task is None:
            raise bad("task_options", None, "task options without a `task`")
        from ..tasks.registry import kind_of

        keys = {o.name: o for o in kind_of(spec.task).options}
        for key, value in options.items():
            if key not in keys:
                takes = ", ".join(keys) or "no options"
                raise bad("task_options", key, f"unknown option of {spec.task} (it takes {takes})")
            try:
                spec.task_options[key] = keys[key].check(value)
            except ValueError as exc:
                raise bad("task_options", key, str(exc)) from None

    evolution = data.get("evolution", {})
    names = list(FIELDS)
    for key, value in evolution.items():
        if key not in names:
            close = difflib.get_close_matches(key, names, n=1)
            known = f"did you mean {close[0]!r}?" if close else ", ".join(names)
            raise bad("evolution", key, f"unknown field of EvolutionConfig ({known})")
        try:
            EvolutionConfig(**_alone(key, value, evolution))  # the field's own validator
        except ConfigError as exc:
            reason = str(exc).removeprefix("EvolutionConfig: ").removeprefix(f"{key}: ")
            raise bad("evolution", key, reason) from None
        spec.evolution[key] = value
    try:
        EvolutionConfig(**spec.evolution)  # the checks across fields (mu <= lam)
    except ConfigError as exc:
        raise bad("evolution", None, str(exc).removeprefix("EvolutionConfig: ")) from None
    return spec


def _alone(key: str, value: Any, table: dict[str, Any]) -> dict[str, Any]:
    # A field checked on its own; mu and lam also check mu <= lam: give the other one room.
    # The sizes of a generation are bounded by the budget: the table's, if it is one.
    budget = table.get("budget")
    sized = {}
    generation = ("lam", "cmaes_popsize", "initial_structures", "offspring", "mu")
    if key in generation and type(budget) is int and budget >= 1:
        sized = {"budget": budget}
    if key == "mu":
        return {"mu": value, "lam": value if isinstance(value, int) and value > 6 else 6, **sized}
    if key == "lam":
        return {"lam": value, "mu": 1, **sized}
    return {key: value, **sized}


def _line_of(text: str, table: str | None, key: str | None) -> int | None:
    """The line (1-based) of ``key`` in ``[table]`` (None: the top level), or of the table's
    header when ``key`` is None."""
    current: str | None = None
    header = re.compile(r"\s*\[\s*([A-Za-z0-9_.\"-]+)\s*\]")
    for n, line in enumerate(text.split("\n"), 1):
        m = header.match(line)
        if m:
            current = m[1].strip('"')
            if key is None and current == table:
                return n
            continue
        if key is not None and current == table and re.match(
            rf"\s*(\"{re.escape(key)}\"|'{re.escape(key)}'|{re.escape(key)})\s*=", line
        ):
            return n
    return None


# -- writing ---------------------------------------------------------------------------------


def _toml(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)  # shortest round-trip spelling, valid TOML for finite floats
    if isinstance(value, str):
        import json

        return json.dumps(value, ensure_ascii=False)  # a TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):  # an inline table (EvolutionConfig.operation_weights)
        return "{" + ", ".join(f"{_toml(str(k))} = {_toml(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write {value!r} as TOML")


def dump(
    *,
    task: str,
    seed: int,
    task_options: dict[str, Any],
    config: dict[str, Any],
    workers: int | None = None,
    out: str | None = None,
    initial: str | None = None,
    note: str | None = None,
) -> str:
    """The run file of a run: ``task_options`` every option with its effective value
    (:func:`eantlang.tasks.registry.explicit_options`), ``config`` the full EvolutionConfig
    dict as the run records it (fields left None are written as comments: the task decides
    them)."""
    lines = ["# eantlang run file: eant evolve --config FILE"]
    if note:
        lines.append(f"# {note}")
    lines += [f"task = {_toml(task)}", f"seed = {seed}"]
    if workers is not None:
        lines.append(f"workers = {workers}")
    if out is not None:
        lines.append(f"out = {_toml(out)}")
    else:
        lines.append("# out: runs/<task>-<seed> (the next free name) unless given")
    if initial is not None:
        if "'''" in initial:
            lines.append(f"initial = {_toml(initial)}")
        else:
            lines.append(f"initial = '''\n{initial}'''")
    lines += ["", "[task_options]"]
    lines += [f"{k} = {_toml(v)}" for k, v in task_options.items()]
    lines += ["", "[evolution]"]
    for k, v in config.items():
        if v is None:
            lines.append(f"# {k}: not set (the default: the task's choice, or CMA-ES's)")
        else:
            lines.append(f"{k} = {_toml(v)}")
    return "\n".join(lines) + "\n"
