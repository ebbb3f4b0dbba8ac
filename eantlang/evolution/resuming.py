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
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigurationError, EantError
from ..model import Genome
from ..tasks.base import Task, as_task
from . import rundir
from .checkpoint import (
    CHECKPOINT,
    SETTINGS,
    CheckpointError,
    RunState,
    read_checkpoint,
    read_settings,
    write_checkpoint,
    write_settings,
)
from .config import ConfigError, EvolutionConfig
from .engine import CallbackFunction, _observers, run_loop
from .observers import Observer
from .population import check_initial, initial_state
from .recheck import check_run
from .records import Result
from .rundir import RunError

__all__ = ["RecordedRun", "read_run", "resume"]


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
    # Its fitness values, under whichever settings it was written.
    check_run(out, task, seed, keep_going=config.keep_going)
    return RecordedRun(out, settings, task, config, seed, initial, checkpoint, stamp, error)


def resume(
    out: str | Path,
    *,
    task: Task | None = None,
    executor: Executor | None = None,
    callback: CallbackFunction | None = None,
    observers: Sequence[Observer] = (),
    allow_imports: bool = False,
    budget: int | None = None,
    recorded: RecordedRun | None = None,
) -> Result:
    """Continue the run recorded in the directory ``out`` to the result the uninterrupted
    run gives (from its last checkpoint, or from the start if it has none yet).

    The task is rebuilt from ``settings.json`` by :func:`eantlang.tasks.make_task`; pass
    ``task`` for a task of your own: it must have the run's name and take the options the
    run recorded (compared by :func:`eantlang.tasks.registry.explicit_options`, the
    defaults filled in: the crawler's ``steps``, a backend...), else
    :class:`CheckpointError` names the first option that differs, with the given and the
    recorded value.  A corrupt, edited or foreign directory raises
    :class:`CheckpointError`; a directory another run holds, :class:`RunError`.  A task
    name read back from ``settings.json`` never makes eantlang import a module (a gym id
    is a registered id) unless ``allow_imports`` — the command line's explicit flag — says
    so.

    ``budget``: a budget larger than the recorded one extends the run to it, to the files
    of a run started with that budget, and is recorded in ``settings.json`` (so that a
    later resume goes on to it).  An unfinished run continues from its checkpoint; a run
    that spent its budget continues from the start of its last generation (which the
    budget cut short, and the longer run's does not), one stopped by
    :data:`~eantlang.evolution.STOP` from where it stopped — both states its checkpoint
    keeps (``before``); a finished run of an older eantlang, whose checkpoint keeps none,
    is computed again from its start.  A solved run (unless ``keep_going``), or a smaller
    budget, raises :class:`RunError`.  None or the recorded budget: the run as recorded.

    ``recorded``: the run as :func:`~.resuming.read_run` read it already (the command line
    does, to check its flags): used as it is while the directory's files are unchanged.
    """
    with rundir.reopen(out) as rd:
        return _resume(
            rd, task, executor, callback, observers, allow_imports, budget, recorded
        )


def _resume(
    rd: rundir.RunDirectory,
    task: Task | None,
    executor: Executor | None,
    callback: CallbackFunction | None,
    observers: Sequence[Observer],
    allow_imports: bool,
    budget: int | None = None,
    recorded: RecordedRun | None = None,
) -> Result:
    out = rd.path
    if recorded is None or recorded.out != out or not recorded.current():
        # Read here, under the run's lock (a record read before it is used when the
        # directory's files are still those it was read from).
        recorded = read_run(out, task=task, allow_imports=allow_imports)
    task, config, seed, initial = recorded.task, recorded.config, recorded.seed, recorded.initial
    settings, data = recorded.settings, recorded.checkpoint
    if budget is not None and budget != config.budget:
        settings = _extend(out, settings, config.budget, budget, task)
        config = config.replace(budget=budget)
        data = read_checkpoint(out, task=task.name, seed=seed, settings=settings)
    elif recorded.checkpoint_error is not None:
        raise recorded.checkpoint_error
    if data is None:
        state = initial_state(task, config, seed, initial)
    else:
        state = RunState.from_json(data, str(out / CHECKPOINT), fitness_bound=task.fitness_bound,
                                   keep_going=config.keep_going)
        if state.interactions > config.budget:
            raise CheckpointError(
                f"{out / CHECKPOINT}: corrupt checkpoint (interactions "
                f"{state.interactions} exceed the budget {config.budget})"
            )
    files = (out, settings)
    obs = _observers(task, files, callback, observers)
    return run_loop(task, config, state, executor, obs, initial=initial)


def _extend(out: Path, settings: dict[str, Any], recorded: int, budget: int, run_task: Task):
    """Record ``budget``, larger than the ``recorded`` one, in the settings of the run in
    ``out`` (see :func:`resume`); the settings as read back."""
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < recorded:
        raise RunError(
            f"resume: expected a budget >= the run's {recorded} (in {out / SETTINGS}) but got "
            f"budget={budget!r}"
        )
    extended = {k: v for k, v in settings.items() if k not in ("format", "version", "digest")}
    extended["config"] = {**settings["config"], "budget": budget}
    seed, task = settings["seed"], run_task.name
    going = bool(settings["config"].get("keep_going"))
    try:  # an extension interrupted between its two writes below: the checkpoint is new
        data = read_checkpoint(out, task=task, seed=seed, settings=extended)
    except CheckpointError:
        data = read_checkpoint(out, task=task, seed=seed, settings=settings)
    if data is not None:  # every value checked before anything is written
        RunState.from_json(data, str(out / CHECKPOINT), fitness_bound=run_task.fitness_bound,
                           keep_going=going)
    if data is not None and data["solved"] and not going:
        raise RunError(
            f"{out}: the run is solved (after {data['interactions']:,} interactions); a larger "
            "budget does not continue it"
        )
    if data is not None and data["finished"] and "before" in data:
        # The state a run of the larger budget passes through too (the start of the
        # generation the budget cut short, or where a stop was asked): continued from there.
        RunState.from_json(data["before"], str(out / CHECKPOINT),
                           fitness_bound=run_task.fitness_bound, keep_going=going)
        write_checkpoint(out, data["before"], extended)
    elif data is not None and data["finished"]:
        # A run of an older eantlang, whose checkpoint keeps no such state: start again.
        rundir.remove_run_files(out, settings["task"])
    elif data is not None:
        # The same state under the new settings first, then the settings: interrupted
        # between the two, the same extension finds the checkpoint above.
        meta = ("format", "version", "settings", "digest")
        write_checkpoint(out, {k: v for k, v in data.items() if k not in meta}, extended)
    write_settings(out, extended)
    return read_settings(out)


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
