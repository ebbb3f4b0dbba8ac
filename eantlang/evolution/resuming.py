"""Resuming a run: its directory read once into a frozen :class:`RecordedRun`.

:func:`read_run` reads a run directory's ``settings.json`` and ``checkpoint.json`` once,
checks them and rebuilds what they record: the task (by
:func:`eantlang.tasks.registry.make_task`, or the caller's own, checked against the recorded
options), the configuration (resolved for the task as recorded), the seed, the genome the
run started from and the checkpoint.  The command line reads it to check its flags against
the record and to dump the run file; :func:`eantlang.evolution.resume` continues the run
from the same record (reading the directory again only if its files changed meanwhile).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigurationError, EantError
from ..model import Genome
from ..tasks.base import Task, as_task
from .checkpoint import CHECKPOINT, SETTINGS, CheckpointError, read_checkpoint, read_settings
from .config import ConfigError, EvolutionConfig
from .population import check_initial

__all__ = ["RecordedRun", "read_run"]


@dataclass(frozen=True)
class RecordedRun:
    """A run directory as read once: ``settings`` (as ``settings.json`` holds them), the
    rebuilt ``task``, the recorded ``config`` resolved for it, the ``seed``, the ``initial``
    genome (None: the task's initial structure) and the ``checkpoint`` (None: none yet);
    ``stamp`` tells whether the files changed since (:meth:`current`)."""

    out: Path
    settings: dict[str, Any]
    task: Task
    config: EvolutionConfig
    seed: int
    initial: Genome | None
    checkpoint: dict[str, Any] | None
    stamp: tuple[Any, ...]
    #: Why the checkpoint does not belong to these settings (None: it does, or there is
    #: none); a budget extension interrupted between its two writes leaves one that
    #: belongs to the extended settings, which :func:`~eantlang.evolution.resume` finds.
    checkpoint_error: CheckpointError | None = None

    def current(self) -> bool:
        """True while the run's files are those this record was read from."""
        return _stamp(self.out) == self.stamp


def _stamp(out: Path) -> tuple[Any, ...]:
    def one(path: Path) -> tuple[int, int, int] | None:
        try:
            st = os.stat(path)
        except OSError:
            return None
        return (st.st_ino, st.st_size, st.st_mtime_ns)

    return (one(out / SETTINGS), one(out / CHECKPOINT))


def read_run(
    out: str | os.PathLike[str], *, task: Task | None = None, allow_imports: bool = False
) -> RecordedRun:
    """The run recorded in ``out``, read once (see :func:`eantlang.evolution.resume` for
    ``task`` and ``allow_imports``); :class:`CheckpointError` for a corrupt, edited or
    foreign directory or a task that cannot be rebuilt."""
    out = Path(out)
    stamp = _stamp(out)
    settings = read_settings(out)
    where = out / SETTINGS
    if task is None:
        from ..tasks.registry import make_task, make_task_importing

        make = make_task_importing if allow_imports else make_task
        try:
            task = make(settings["task"], **settings["task_options"])
        except ConfigurationError:
            raise
        except EantError as exc:
            raise CheckpointError(f"{where}: cannot rebuild the task: {exc}") from None
    else:
        task = as_task(task, where="resume")
    if task.name != settings["task"]:
        raise CheckpointError(
            f"{where}: the run is of task {settings['task']!r}, not {task.name!r}"
        )
    _check_options(task, settings["task_options"], where)
    try:
        config = EvolutionConfig.from_dict(settings["config"]).for_task(task, recorded=True)
    except ConfigError as exc:
        raise CheckpointError(f"{where}: corrupt settings: {exc}") from None
    seed = settings["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        from .rundir import RunError

        raise RunError(f"evolve: expected an int >= 0 but got seed={seed!r}")
    initial = None
    if "initial" in settings:
        from ..language.parser import loads

        try:
            (initial,) = loads(settings["initial"], file=str(where))
            check_initial(initial, task)
        except ConfigurationError:
            raise
        except (TypeError, ValueError, EantError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise CheckpointError(f"{where}: corrupt settings (initial: {first})") from None
    checkpoint, error = None, None
    try:
        checkpoint = read_checkpoint(out, task=task.name, seed=seed, settings=settings)
    except CheckpointError as exc:
        error = exc
    return RecordedRun(out, settings, task, config, seed, initial, checkpoint, stamp, error)


def _check_options(task: Task, recorded: dict[str, Any], where: Path) -> None:
    """A task given to :func:`eantlang.evolution.resume` takes the options its run
    recorded, or :class:`CheckpointError` names the first that differs (given and recorded
    value)."""
    from ..tasks.registry import explicit_options

    try:  # as settings.json holds them (tuples as lists)
        given = json.loads(json.dumps(task.options, allow_nan=False))
    except (TypeError, ValueError):
        given = dict(task.options)
    given = explicit_options(task.name, given)
    recorded = explicit_options(task.name, recorded)
    for key in dict.fromkeys([*recorded, *given]):
        if given.get(key, _UNSET) != recorded.get(key, _UNSET):
            raise CheckpointError(
                f"{where}: the task given has {_said(given, key)} but the run recorded "
                f"{_said(recorded, key)}; a run resumes only under the settings it started with"
            )


_UNSET = object()


def _said(options: dict[str, Any], key: str) -> str:
    return f"{key}={options[key]!r}" if key in options else f"no {key}"
