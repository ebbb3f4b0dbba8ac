"""``eant evolve --resume DIR``: the flags given beside it checked against the recorded
run, and its run file (``--dump-config``)."""

from __future__ import annotations

import argparse
import errno
import os
import sys
from pathlib import Path

from ..language.printer import dumps
from ._common import OK, USAGE, CliError
from ._genome import initial_genome
from ._options import flag_options, shown, task_options

__all__ = ["check_resume_flags", "dump_resume", "refuse_resume_flags", "stopped_by"]


def stopped_by(exc: BaseException, out: Path) -> BaseException:
    """The one line of a run that a worker's death or a failed write (a full disk, a
    failing device) stopped, with the resume hint: its files are whole (each write is
    atomic), its last checkpoint too.  A failed write before the run started: ``exc``."""
    from concurrent.futures.process import BrokenProcessPool

    hint = f"continue with: eant evolve --resume {shown(out)}"
    if isinstance(exc, BrokenProcessPool):
        why = "a worker process died (killed, or out of memory)"
        return CliError(f"eant evolve: error: {why}; {hint}", USAGE)
    if not isinstance(exc, OSError) or not (Path(out) / "settings.json").is_file():
        return exc  # the run never started: nothing to continue
    where = f"{shown(os.fspath(exc.filename))}: " if exc.filename else ""
    full = " once there is space" if exc.errno == errno.ENOSPC else ""
    why = f"{where}cannot write: {exc.strerror or exc}"
    return CliError(f"eant evolve: error: {why}; {hint}{full}", USAGE)


def refuse_resume_flags(args: argparse.Namespace) -> None:
    """The flags that have no place beside ``--resume`` whatever the run (before the run
    directory is read)."""
    for flag, value in (("--force", args.force or None), ("--config", args.config)):
        if value is not None:
            raise CliError(
                f"eant evolve: error: --resume continues the run recorded in {args.resume}; "
                f"do not give {flag}",
                USAGE,
            )


def check_resume_flags(args: argparse.Namespace, settings: dict, config, task) -> int:
    """Every flag given beside ``--resume`` that names a setting must agree with the record
    (one line naming the flag and the recorded value, exit 2), except a larger
    ``--budget``, which extends the run; the budget to run to.  ``--workers``,
    ``--quiet``, ``--time-limit``, ``--gym-module`` and ``--dump-config`` only steer how
    the run is carried out."""
    from ..evolution.config import PRESETS
    from ..tasks.registry import explicit_options, kind_of

    where = Path(args.resume) / "settings.json"

    def clash(flag: str, value: object, name: str, recorded: object) -> CliError:
        return CliError(
            f"eant evolve: error: {flag} {shown(value)} contradicts the recorded {name} "
            f"{shown(recorded)} in {where}",
            USAGE,
        )

    name = settings["task"]
    if args.task is not None and args.task != name:
        raise clash("TASK", args.task, "task", name)
    if args.seed is not None and args.seed != settings["seed"]:
        raise clash("--seed", args.seed, "seed", settings["seed"])
    if args.strategy is not None and args.strategy != config.strategy:
        raise clash("--strategy", args.strategy, "strategy", config.strategy)
    if args.keep_going and not config.keep_going:
        raise CliError(
            f"eant evolve: error: --keep-going contradicts the recorded run in {where}, which "
            "stops at the target (keep_going is not set)",
            USAGE,
        )
    if args.preset is not None:
        for key, value in PRESETS[args.preset].items():
            held = settings["config"].get(key)
            if held != value:
                scalar = all(isinstance(v, (int, float, str)) for v in (held, value))
                values = f" {shown(held)}" if scalar else ""
                sets = f"the preset sets {shown(value)}" if scalar else "the preset's differs"
                raise CliError(
                    f"eant evolve: error: --preset {args.preset} contradicts the recorded "
                    f"{key}{values} in {where} ({sets})",
                    USAGE,
                )
    if args.out is not None and Path(args.out).resolve() != Path(args.resume).resolve():
        raise CliError(
            f"eant evolve: error: --out {args.out} contradicts the run directory "
            f"{args.resume} (--resume continues a run where it is)",
            USAGE,
        )
    recorded = explicit_options(name, settings["task_options"])
    flags = flag_options(args)
    if "--backend" in flags and "backend" not in recorded:
        del flags["--backend"]  # a task without a backend: evaluated on numpy
    kind = kind_of(name)
    for key, value in task_options(name, {}, flags).items():
        if key not in recorded or recorded[key] != value:
            flag = kind.option(key).flag
            raise clash(flag, value, key, recorded.get(key, "(not set: the task's default)"))
    if args.from_file is not None or args.genome is not None:
        check_resume_initial(args, settings, task, where)
    budget = config.budget
    if args.budget is not None:
        if args.budget < config.budget:
            raise CliError(
                f"eant evolve: error: --budget {args.budget} is less than the recorded budget "
                f"{config.budget} in {where} (a resumed run keeps its budget or extends it)",
                USAGE,
            )
        budget = args.budget
    return budget


def check_resume_initial(args: argparse.Namespace, settings: dict, task, where: Path) -> None:
    """``--from FILE [--genome NAME]`` beside ``--resume``: the genome the run started from."""
    from . import _runfile

    if task is None:  # the task cannot be rebuilt: resume says why
        return
    genome = initial_genome(_runfile.RunSpec(from_file=args.from_file, genome=args.genome), task)
    if dumps(genome) != settings.get("initial"):
        what = "initial genome" if "initial" in settings else "start (the task's initial structure)"
        raise CliError(
            f"eant evolve: error: --from {args.from_file} contradicts the recorded {what} "
            f"in {where}",
            USAGE,
        )


def dump_resume(args: argparse.Namespace, settings: dict, budget: int) -> int:
    from ..tasks.registry import explicit_options
    from . import _runfile

    sys.stdout.write(
        _runfile.dump(
            task=settings["task"],
            seed=settings["seed"],
            task_options=explicit_options(settings["task"], settings["task_options"]),
            config={**settings["config"], "budget": budget},
            workers=args.workers,
            initial=settings.get("initial"),
            note=f"the settings of the run in {args.resume}",
        )
    )
    return OK
