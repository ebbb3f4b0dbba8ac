"""Tasks by name: ``make_task(name, **options)``, ``name`` one of :data:`TASKS`.

The names are those of ``eant evolve TASK`` (``docs/cli.md``).  Every task made here
has an ``options`` dict (a field of :class:`~eantlang.tasks.base.Task`, computed by the task
itself) such that ``make_task(task.name, **task.options)`` makes it again: that is how a run
directory records its task for ``--resume``.

Options:

- ``crawler``: ``delta_max`` (degrees), ``steps`` (N), ``theta0`` ((θ1, θ2) in degrees),
  ``target`` (the fraction of v* that counts as learned, default 0.8) — seed paper
  section 3, ``docs/crawler.md``;
- ``xor``: none;
- ``dpole``, ``dpole-nv``: ``backend`` (``"compiled"``, the default, or ``"numpy"``) —
  double pole balancing with and without velocities, ``docs/dpole.md``;
- ``gym:<id>``: ``target`` (the return that solves), ``max_steps`` (episode length cap),
  ``episodes`` (episodes per trial, default 5).
"""

from __future__ import annotations

from typing import Any

from ..errors import EantError
from .base import Task

__all__ = ["TASKS", "TaskError", "make_task", "make_task_importing"]

#: The task names (``gym:`` takes an environment id after the colon).
TASKS: tuple[str, ...] = ("crawler", "xor", "dpole", "dpole-nv", "gym:<id>")

_GYM_OPTIONS = ("target", "max_steps", "episodes")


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
        f"unknown task {name!r}; expected crawler, xor, dpole, dpole-nv or gym:<environment id>"
    )


def _known(name: str, options: dict[str, Any], allowed: tuple[str, ...]) -> None:
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        takes = ", ".join(allowed) if allowed else "no options"
        raise TaskError(f"task {name} does not take option {unknown[0]!r} (it takes {takes})")


def _crawler(**options: Any) -> Task:
    from .crawler import CrawlerParams, CrawlerTask

    target = options.pop("target", 0.8)
    if "theta0" in options:
        options["theta0"] = tuple(options["theta0"])
    return CrawlerTask(CrawlerParams(**options), target_fraction=target)
