"""Tasks by name: ``make_task(name, **options)``, ``name`` one of :data:`TASKS`.

The names are those of ``eant evolve TASK`` (``docs/cli.md``).  Every task made here
has an ``options`` dict (a field of :class:`~eantlang.tasks.base.Task`, computed by the task
itself) such that ``make_task(task.name, **task.options)`` makes it again: that is how a run
directory records its task for ``--resume``.

Options:

- ``crawler``: ``delta_max`` (degrees), ``steps`` (N), ``theta0`` ((θ1, θ2) in degrees),
  ``target`` (the fraction of v* that counts as learned, default 0.8), ``backend``
  (``"compiled"``, the default, or ``"numpy"``) — seed paper section 3,
  ``docs/crawler.md``;
- ``xor``: none;
- ``dpole``, ``dpole-nv``: ``backend`` (``"compiled"``, the default, or ``"numpy"``) —
  double pole balancing with and without velocities, ``docs/dpole.md``;
- ``gym:<id>``: ``target`` (the return that solves), ``max_steps`` (episode length cap),
  ``episodes`` (episodes per trial, default 5).

:func:`explicit_options` spells out every option of a task with its effective value (the
defaults filled in): what ``eant evolve --dump-config`` writes, and what a resumed run's
task is compared on.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import EantError
from .base import Task

__all__ = ["TASKS", "TaskError", "explicit_options", "make_task", "make_task_importing"]

#: The task names (``gym:`` takes an environment id after the colon).
TASKS: tuple[str, ...] = ("crawler", "xor", "dpole", "dpole-nv", "gym:<id>")

_GYM_OPTIONS = ("target", "max_steps", "episodes")
#: The crawler's default ``target``: the fraction of v* that counts as learned.
_CRAWLER_TARGET = 0.8


class TaskError(EantError, ValueError):
    """An unknown task name or an option the task does not take."""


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
    if name == "crawler":
        from .crawler.task import OPTIONS

        _known(name, options, OPTIONS)
        return _crawler(**options)
    if name == "xor":
        _known(name, options, ())
        from .xor import XorTask

        return XorTask()
    if name in ("dpole", "dpole-nv"):
        _known(name, options, ("backend",))
        from .dpole import DoublePoleTask

        return DoublePoleTask(velocities=name == "dpole", **options)
    if name.startswith("gym:"):
        _known(name, options, _GYM_OPTIONS)
        from .gym import GymTask

        return GymTask(name[4:], allow_imports=allow_imports, **options)
    raise TaskError(
        f"unknown task {name!r}{did_you_mean(name, TASK_NAMES)}; expected crawler, xor, "
        "dpole, dpole-nv or gym:<environment id>"
    )


#: The task names of the registry (besides ``gym:<environment id>``).
TASK_NAMES = ("crawler", "xor", "dpole", "dpole-nv")


def did_you_mean(word: str, choices: Sequence[str]) -> str:
    """``" (did you mean 'x'?)"`` for the closest of ``choices`` (difflib), or ``""``."""
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def explicit_options(name: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """Every option of the task called ``name`` with its effective value: ``options`` (a
    task's :attr:`~eantlang.tasks.base.Task.options`, or the ones a run recorded) with the
    default of each option left out filled in, in a fixed order.  Two tasks of one name
    take the same options exactly when their explicit options are equal.

    The defaults are known without building the task for the crawler (every
    :class:`~eantlang.tasks.crawler.CrawlerParams` option, ``target``, ``backend``) and
    the double pole (``backend``); XOR has no options.  A ``gym:`` task's unset options
    are the environment's own (its reward threshold, its step limit): they stay unset.
    Options the task does not take are kept as given, for its checks to report."""
    rest = dict(options)
    if name == "crawler":
        from ..evaluation.backends import DEFAULT_BACKEND
        from .crawler import CrawlerParams

        default = CrawlerParams()
        out: dict[str, Any] = {
            "delta_max": rest.pop("delta_max", default.delta_max),
            "steps": rest.pop("steps", default.steps),
            "theta0": list(rest.pop("theta0", default.theta0)),
            "target": rest.pop("target", _CRAWLER_TARGET),
            "backend": rest.pop("backend", DEFAULT_BACKEND),
        }
        return {**out, **rest}
    if name in ("dpole", "dpole-nv"):
        from ..evaluation.backends import DEFAULT_BACKEND

        return {"backend": rest.pop("backend", DEFAULT_BACKEND), **rest}
    return rest


def _known(name: str, options: dict[str, Any], allowed: tuple[str, ...]) -> None:
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        takes = ", ".join(allowed) if allowed else "no options"
        raise TaskError(f"task {name} does not take option {unknown[0]!r} (it takes {takes})")


def _crawler(**options: Any) -> Task:
    from ..evaluation.backends import DEFAULT_BACKEND
    from .crawler import CrawlerParams, CrawlerTask

    target = options.pop("target", _CRAWLER_TARGET)
    backend = options.pop("backend", DEFAULT_BACKEND)
    if "theta0" in options:
        options["theta0"] = tuple(options["theta0"])
    return CrawlerTask(CrawlerParams(**options), target_fraction=target, backend=backend)
