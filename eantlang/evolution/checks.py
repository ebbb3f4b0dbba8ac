"""The declared checks of a run's parameters: every field of a parameter group (the parts of
:class:`eantlang.evolution.config.EvolutionConfig`, and each strategy's own parameters in
its module) is made by :func:`param`, which puts its check into the field's metadata, and
one function, :func:`check_fields`, runs them all.

A check (:class:`Int`, :class:`Number`, :class:`Probability`, :class:`Flag`,
:class:`OneOf`, or any callable ``check(name, value) -> value``) raises :class:`ConfigError`
with one line naming the field and the value, or gives the value back (normalised, for
:data:`operation_weights <eantlang.evolution.config.Exploration>`).  None is a field's value
exactly where it is its default: there it means "the task or the strategy decides".

The metadata also says what a field means beyond its value: ``task`` (the engine's value of
a field the task may choose, :data:`eantlang.evolution.config.TASK_FIELDS`), ``scale`` (a
field left None takes this multiple of the task's weight scale) and ``generation`` (a size
of one generation, bounded by the budget).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import EantError

__all__ = [
    "ConfigError",
    "Flag",
    "Int",
    "Number",
    "OneOf",
    "Probability",
    "check_fields",
    "param",
]

#: What the messages name: the configuration whose part a parameter group is.
OWNER = "EvolutionConfig"
#: Why a step size or an initial weight has an upper bound.
STEP_BOUND = "a larger step size or weight overflows the first mutation"
#: ``task`` of a field that no task chooses.
NO_TASK: Any = dataclasses.MISSING


class ConfigError(EantError, ValueError):
    """A parameter of :class:`EvolutionConfig` has a bad value (names the field and value)."""


def fail(message: str) -> ConfigError:
    """The error of one bad parameter: ``EvolutionConfig: message``."""
    return ConfigError(f"{OWNER}: {message}")


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


@dataclass(frozen=True, slots=True)
class Int:
    """An int (never a bool) ``>= low``."""

    low: int

    def __call__(self, name: str, value: Any) -> Any:
        if type(value) is not int or value < self.low:
            raise fail(f"expected an int >= {self.low} but got {name}={value!r}")
        return value


@dataclass(frozen=True, slots=True)
class Number:
    """A finite number ``> low`` (``>= low`` when not ``low_open``) and ``<= high`` where
    given (``why``: the reason for the upper bound, in its message)."""

    low: float = 0.0
    low_open: bool = True
    high: float | None = None
    why: str = ""

    def __call__(self, name: str, value: Any) -> Any:
        low = self.low
        if (
            not _is_number(value)
            or not math.isfinite(value)
            or (value <= low if self.low_open else value < low)
        ):
            raise fail(
                f"expected a finite number {'>' if self.low_open else '>='} {low:g} but got "
                f"{name}={value!r}"
            )
        if self.high is not None and value > self.high:
            why = f" ({self.why})" if self.why else ""
            raise fail(f"expected {name} <= {self.high:g}{why} but got {name}={value!r}")
        return value


@dataclass(frozen=True, slots=True)
class Probability:
    """A number in [0, 1]."""

    def __call__(self, name: str, value: Any) -> Any:
        if not _is_number(value) or not 0.0 <= value <= 1.0:
            raise fail(f"expected a probability in [0, 1] but got {name}={value!r}")
        return value


@dataclass(frozen=True, slots=True)
class Flag:
    """True or False (not 0 or 1)."""

    def __call__(self, name: str, value: Any) -> Any:
        if type(value) is not bool:
            raise fail(f"expected bool but got {name}={value!r}")
        return value


@dataclass(frozen=True, slots=True)
class OneOf:
    """One of ``choices``: a tuple, or a function giving it (read when checking, so that a
    registry's entries are the choices)."""

    choices: tuple[str, ...] | Callable[[], tuple[str, ...]]

    def __call__(self, name: str, value: Any) -> Any:
        choices = self.choices() if callable(self.choices) else self.choices
        if not isinstance(value, str) or value not in choices:
            raise fail(f"expected {name} in {tuple(choices)} but got {name}={value!r}")
        return value


def param(
    default: Any,
    check: Callable[[str, Any], Any],
    *,
    task: Any = NO_TASK,
    scale: float | None = None,
    generation: bool = False,
) -> Any:
    """A field of a parameter group: its ``default``, its ``check`` and what it means (see
    the module documentation).  A field whose default is None also takes None."""
    return dataclasses.field(
        default=default,
        metadata={"check": check, "task": task, "scale": scale, "generation": generation},
    )


def check_fields(group: Any) -> None:
    """Run the check of every field of the dataclass ``group`` (frozen: a normalised value is
    stored with ``object.__setattr__``)."""
    for f in dataclasses.fields(group):
        value = getattr(group, f.name)
        if value is None and f.default is None:
            continue
        checked = f.metadata["check"](f.name, value)
        if checked is not value:
            object.__setattr__(group, f.name, checked)
