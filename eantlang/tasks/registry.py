"""Tasks by name: ``make_task(name, **options)``, ``name`` one of :data:`TASKS`.

The names are those of ``eant evolve TASK`` (``docs/cli.md``).  Every task made here
has an ``options`` dict (a field of :class:`~eantlang.tasks.base.Task`, computed by the task
itself) such that ``make_task(task.name, **task.options)`` makes it again: that is how a run
directory records its task for ``--resume``.

Each task declares its :class:`~eantlang.tasks.options.TaskKind` (its name, the schema of
its options, its maker) in its own module, and :data:`KINDS` lists them, one line each:

- ``crawler`` (:mod:`.crawler.task`): ``delta_max`` (degrees), ``steps`` (N), ``theta0``
  ((θ1, θ2) in degrees), ``target`` (the fraction of v* that counts as learned, default
  0.8), ``backend`` — seed paper section 3, ``docs/crawler.md``;
- ``xor`` (:mod:`.xor`): none;
- ``dpole``, ``dpole-nv`` (:mod:`.dpole.options`): ``backend`` — double pole balancing with
  and without velocities, ``docs/dpole.md``;
- ``gym:<id>`` (:mod:`.gym`): ``target`` (the return that solves), ``max_steps`` (episode
  length cap, flag ``--steps``), ``episodes`` (episodes per trial, default 5), ``vector``
  (how a batch's episodes run), ``env_kwargs`` (the environment's constructor arguments).

:func:`explicit_options` spells out every option of a task with its effective value (the
defaults filled in): what ``eant evolve --dump-config`` writes, and what a resumed run's
task is compared on.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import EantError
from .base import Task
from .crawler.task import KIND as CRAWLER
from .dpole.options import KIND as DPOLE
from .dpole.options import KIND_NV as DPOLE_NV
from .gym import KIND as GYM
from .options import TaskKind
from .xor import KIND as XOR

__all__ = [
    "KINDS",
    "TASKS",
    "TaskError",
    "expected_names",
    "explicit_options",
    "kind_of",
    "make_task",
    "make_task_importing",
]

#: The registered tasks, one line each: a task's module declares its :class:`TaskKind`
#: (name, option schema, maker).
KINDS: tuple[TaskKind, ...] = (CRAWLER, XOR, DPOLE, DPOLE_NV, GYM)

#: The task names (``gym:`` takes an environment id after the colon).
TASKS: tuple[str, ...] = tuple(k.spelling for k in KINDS)


class TaskError(EantError, ValueError):
    """An unknown task name or an option the task does not take."""


def expected_names() -> str:
    """The task names as an error message lists them."""
    names = [k.name if not k.prefix else f"{k.name}:<environment id>" for k in KINDS]
    return ", ".join(names[:-1]) + " or " + names[-1]


def kind_of(name: str) -> TaskKind:
    """The :class:`TaskKind` of the task called ``name``; :class:`TaskError` if none."""
    if isinstance(name, str):
        for kind in KINDS:
            if kind.matches(name):
                return kind
    raise TaskError(
        f"unknown task {name!r}{did_you_mean(str(name), TASK_NAMES)}; expected {expected_names()}"
    )


def make_task(name: str, **options: Any) -> Task:
    """The task called ``name`` with its ``options`` (None values count as not given).

    Never imports a module named by ``name``: a ``gym:`` id must be a registered
    environment id (``namespace/Name-vN``); the ``gym:module:Name-vN`` form, which makes
    Gymnasium import ``module``, is refused (see :func:`make_task_importing`)."""
    return _make(name, options, allow_imports=False)


def make_task_importing(name: str, **options: Any) -> Task:
    """:func:`make_task` that also accepts ``gym:module:Name-vN`` (Gymnasium imports
    ``module`` to register the environment): only for a name the user gave on the command
    line with its explicit flag, never for one read back from a file."""
    return _make(name, options, allow_imports=True)


def _make(name: str, options: dict[str, Any], *, allow_imports: bool) -> Task:
    options = {k: v for k, v in options.items() if v is not None}
    if not isinstance(name, str):
        raise TaskError(f"make_task: expected a task name but got {name!r}")
    kind = kind_of(name)
    allowed = [o.name for o in kind.options]
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        takes = ", ".join(allowed) if allowed else "no options"
        raise TaskError(f"task {name} does not take option {unknown[0]!r} (it takes {takes})")
    return kind.make(name, options, allow_imports)


#: The task names of the registry (besides ``gym:<environment id>``).
TASK_NAMES: tuple[str, ...] = tuple(k.name for k in KINDS if not k.prefix)


def did_you_mean(word: str, choices: Sequence[str]) -> str:
    """``" (did you mean 'x'?)"`` for the closest of ``choices`` (difflib), or ``""``."""
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def explicit_options(name: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """Every option of the task called ``name`` with its effective value: ``options`` (a
    task's :attr:`~eantlang.tasks.base.Task.options`, or the ones a run recorded) with the
    default of each option left out filled in, in the schema's order.  Two tasks of one
    name take the same options exactly when their explicit options are equal.

    A ``gym:`` task's unset ``target`` and ``max_steps`` are the environment's own (its
    reward threshold, its step limit): they stay unset.  Options the task does not take
    are kept as given, for its checks to report."""
    return kind_of(name).explicit(options)
