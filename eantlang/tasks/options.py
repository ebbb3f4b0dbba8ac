"""The schema of a task's options: one :class:`Option` per option, one :class:`TaskKind` per
task, declared in the task's own module and registered in :mod:`eantlang.tasks.registry`.

Everything that reads a task's options reads this schema: :func:`~.registry.make_task`
(which options a task takes), :func:`~.registry.explicit_options` (their defaults), the run
file's reader and writer and ``eant evolve --dump-config`` (their names and checks), the
flags of ``eant evolve`` (an option with a ``flag`` is a flag, its value parsed by the
option's :class:`Kind`), and ``--resume`` (a flag compared with the recorded option).

A value kind (:class:`Int`, :class:`Number`, :class:`Pair`, :class:`Choice`) checks a value
read from a file (:meth:`Kind.check`: the value, normalised to what ``settings.json``
records, or ValueError with the reason) and declares its bounds, from which the command
line builds its argparse type; one rule for both.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..evaluation.backends import BACKENDS, DEFAULT_BACKEND
from ..limits import MAX_STEPS as _MAX_STEPS

if TYPE_CHECKING:
    from .base import Task

__all__ = [
    "BACKEND",
    "MAX_STEPS",
    "Choice",
    "Int",
    "Kind",
    "Kwargs",
    "Number",
    "Option",
    "Pair",
    "TaskKind",
]

#: Steps of one trial or episode, at most (a trial's arrays grow linearly with it): the
#: project's one limit of steps (:mod:`eantlang.limits`).
MAX_STEPS = _MAX_STEPS


class Kind:
    """The kind of an option's value: :meth:`check` a value read from a file."""

    def check(self, value: Any) -> Any:  # pragma: no cover - every kind overrides it
        raise NotImplementedError


@dataclass(frozen=True, slots=True)
class Int(Kind):
    """An integer in ``[low, high]`` (``high`` None: unbounded); ``what`` names it."""

    low: int = 0
    high: int | None = None
    what: str = "an integer"

    @property
    def bounds(self) -> str:
        if self.high is None:
            return f"{self.what} >= {self.low}"
        return f"{self.what} in {self.low}..{self.high:,}"

    def check(self, value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"expected {self.what} but got {value!r}")
        if value < self.low or (self.high is not None and value > self.high):
            raise ValueError(f"expected {self.bounds} but got {str(value)!r}")
        return value


@dataclass(frozen=True, slots=True)
class Number(Kind):
    """A finite number, ``>= low`` (``> low`` when ``low_open``) and ``<= high`` where given;
    ``what`` names it in the flag's messages."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    what: str = "a number"

    def check(self, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"expected a number but got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"expected a finite number but got {value!r}")
        low, high = self.low, self.high
        if low is not None and (value <= low if self.low_open else value < low):
            raise ValueError(
                f"expected a number {'>' if self.low_open else '>='} {low:g} but got {value!r}"
            )
        if high is not None and value > high:
            raise ValueError(f"expected a number <= {high:g} but got {value!r}")
        return value


@dataclass(frozen=True, slots=True)
class Pair(Kind):
    """Two finite numbers, recorded as a list ``[a, b]``; ``what`` words the flag's form."""

    what: str = "two angles in degrees as T1,T2 (e.g. 75,50)"

    def check(self, value: Any) -> list[float]:
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise ValueError(f"expected two angles [T1, T2] but got {value!r}")
        return [Number().check(v) for v in value]


@dataclass(frozen=True, slots=True)
class Choice(Kind):
    """One of ``choices`` (strings); ``what`` names it."""

    choices: tuple[str, ...]
    what: str = "a name"

    def check(self, value: Any) -> str:
        if not isinstance(value, str):
            raise ValueError(f"expected {self.what} but got {value!r}")
        if value not in self.choices:
            raise ValueError(f"expected {' or '.join(self.choices)} but got {value!r}")
        return value


#: The JSON scalars a :class:`Kwargs` value may hold (TOML has no null, so none here).
SCALARS = (bool, int, float, str)


@dataclass(frozen=True, slots=True)
class Kwargs(Kind):
    """Keyword arguments: a table of names (Python identifiers) to scalars (booleans,
    integers, finite numbers, strings), recorded as a JSON object with its keys sorted;
    ``what`` words the flag's form."""

    what: str = 'a JSON object of names to scalars (e.g. {"continuous": true})'

    def check(self, value: Any) -> dict[str, Any]:
        if not isinstance(value, Mapping):
            raise ValueError(f"expected {self.what} but got {value!r}")
        out: dict[str, Any] = {}
        for key in sorted(value, key=str):
            item = value[key]
            if not isinstance(key, str) or not key.isidentifier():
                raise ValueError(f"expected names that are identifiers but got {key!r}")
            if not isinstance(item, SCALARS):
                raise ValueError(
                    f"expected a boolean, a number or a string for {key!r} but got {item!r}"
                )
            if isinstance(item, float) and not math.isfinite(item):
                raise ValueError(f"expected a finite number for {key!r} but got {item!r}")
            out[key] = item
        return out


@dataclass(frozen=True, slots=True)
class Option:
    """One option of a task: ``name`` (the keyword of ``make_task`` and the key of a run
    file's ``[task_options]``), its value's ``kind``, its ``default`` (None: the task
    decides, e.g. a Gymnasium environment's own step limit: left out of a dumped run
    file), its ``help`` and its command-line ``flag`` (None: none)."""

    name: str
    kind: Kind
    default: Any = None
    help: str = ""
    flag: str | None = None
    metavar: str | None = None

    def check(self, value: Any) -> Any:
        return self.kind.check(value)


@dataclass(frozen=True, slots=True)
class TaskKind:
    """A task as the registry knows it: its ``name`` (``crawler``; ``gym`` for the
    ``gym:<id>`` names), its :class:`Option` schema and ``make(name, options,
    allow_imports)``, which builds it from checked options.  ``prefix``: the names are
    ``name:<id>`` (Gymnasium), not ``name`` itself."""

    name: str
    options: tuple[Option, ...]
    make: Callable[[str, dict[str, Any], bool], Task]
    prefix: bool = False

    def matches(self, name: str) -> bool:
        return name.startswith(self.name + ":") if self.prefix else name == self.name

    @property
    def spelling(self) -> str:
        """The name as the command line's help writes it (``gym:<id>``)."""
        return f"{self.name}:<id>" if self.prefix else self.name

    def option(self, name: str) -> Option | None:
        return next((o for o in self.options if o.name == name), None)

    def by_flag(self, flag: str) -> Option | None:
        return next((o for o in self.options if o.flag == flag), None)

    def explicit(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """Every option with its effective value: ``options`` with the default of each
        option left out filled in (schema order), the options without a default kept only
        where given, and options the task does not take kept as given (for its checks)."""
        rest = dict(options)
        out: dict[str, Any] = {}
        for o in self.options:
            value = rest.pop(o.name, o.default)
            if value is not None:
                out[o.name] = list(value) if isinstance(value, tuple) else value
        return {**out, **rest}


#: The option of the tasks with an evaluation backend (the crawler, the double pole).
BACKEND = Option(
    "backend", Choice(BACKENDS, "a backend"), DEFAULT_BACKEND, "the evaluation backend", "--backend"
)
