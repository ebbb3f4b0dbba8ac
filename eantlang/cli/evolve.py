"""``eant evolve TASK``: evolve a controller by EANT (reference: ``docs/cli.md``).

``eant evolve TASK [--seed S] [--budget TRIALS] [--strategy es|cmaes] [--workers N]
[--out DIR] [--force] [--resume DIR] [--quiet | -v] [--tensorboard DIR] [TASK OPTIONS]``.
TASK is ``crawler``, ``xor``, ``dpole``, ``dpole-nv`` or ``gym:<id>``.  The run directory
(default ``runs/<task>-<seed>``) gets ``settings.json`` first, a line of ``history.csv`` and
``timings.csv`` after every exploration generation, a checkpoint every few seconds, after
the last generation and when the run is stopped, and at the end ``timings.json``,
``best.eant``, ``fitness.png``, ``best.svg``, for the crawler ``waveforms.png``, and
``summary.json``.  ``-v`` prints a line per generation, ``--tensorboard DIR`` writes
TensorBoard's event files.  ``--resume DIR`` continues an interrupted run with the settings
recorded in DIR (a finished one is only reported: nothing is recomputed); a flag given with
it that names a setting must say what the record says, but a larger ``--budget`` extends
the run.  A directory holding a run is refused; ``--force`` replaces a finished run, never
an unfinished one.  The wall time goes into no result file and not into the result line
(the progress bar shows it; ``timings.csv`` records it).  Exit 0 when the run completes
(solved or not), 2 for usage errors and bad run directories.  The engine is
:mod:`eantlang.evolution` (thesis §5.3.5–5.3.6, seed paper section 2).
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import sys
import warnings
from pathlib import Path

from ..language.printer import dumps
from . import _cluster
from ._common import (
    OK,
    USAGE,
    CliError,
    add_backend_option,
    integer,
    nonnegative_int,
    positive_int,
    shown,
)
from ._control import Terminated, TimeLimit, TimeUp, flag_observers, seconds, terminate
from ._genome import initial_genome
from ._options import add_task_flags, flag_options, has_backend, task_options
from ._resume import check_resume_flags, dump_resume, refuse_resume_flags, stopped_by

_DEFAULT_BUDGET = 10_000


def register(sub: argparse._SubParsersAction) -> None:
    from ..evolution.strategies import REGISTRY  # the strategies' names: their registry's
    p = sub.add_parser(
        "evolve",
        help="evolve a controller by EANT",
        description="Evolve a neural controller by EANT: structures are explored on a large "
        "time-scale, their weights exploited by an evolution strategy on a small one. TASK "
        "is crawler, xor, dpole, dpole-nv or gym:<environment id>. Writes DIR/best.eant, "
        "DIR/summary.json, history.csv, fitness.png, best.svg (and the task's own plots: "
        "waveforms.png for the crawler, dpole.png for the double pole), timings.csv and "
        "timings.json (the measurements); checkpoints every few seconds and when stopped "
        "so that --resume DIR continues an interrupted run to the same result.",
    )
    p.add_argument(
        "task", nargs="?", metavar="TASK", help="crawler, xor, dpole, dpole-nv or gym:<id>"
    )
    p.add_argument("--seed", type=nonnegative_int, default=None, help="random seed (default 0)")
    p.add_argument(
        "--budget",
        type=positive_int,
        default=None,
        metavar="TRIALS",
        help=f"interactions (trials) to spend at most (default {_DEFAULT_BUDGET:,})",
    )
    p.add_argument(
        "--keep-going",
        action="store_true",
        default=None,
        help="evolve past the target to the budget (recorded in settings.json)",
    )
    p.add_argument(
        "--time-limit",
        type=seconds,
        default=None,
        metavar="SECONDS",
        help="stop at the first generation boundary after SECONDS, with a checkpoint "
        "(continue with --resume DIR)",
    )
    p.add_argument(
        "--strategy",
        choices=tuple(REGISTRY),
        default=None,
        help="exploitation: self-adaptive (µ,λ)-ES or CMA-ES (EANT2); default the task's "
        "choice (the ES; CMA-ES for dpole and dpole-nv)",
    )
    p.add_argument(
        "--preset",
        choices=("default", "thesis"),
        default=None,
        help="start from a named configuration: thesis = the thesis' algorithm as written "
        "(three structural operations at 1/3, p_m 0.1, no forced mutation, new structure at "
        "weight 0, 3 CMA-ES runs per structure); the run file and the flags go over it",
    )
    p.add_argument(
        "--workers",
        type=integer(1, 1024, bounds="a number of workers in 1..1,024"),
        default=None,
        metavar="N",
        help="evaluate in N worker processes (default 1: in this process)",
    )
    _cluster.add_scheduler_option(p)
    p.add_argument("--out", metavar="DIR", help="run directory (default runs/<task>-<seed>)")
    p.add_argument(
        "--resume",
        metavar="DIR",
        help="continue the interrupted run in DIR with its recorded settings (a finished one: "
        "print its result); flags naming a setting must agree with the record, except a larger "
        "--budget, which extends the run",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace the run in DIR if it is finished (an unfinished run is never replaced)",
    )
    shown_progress = p.add_mutually_exclusive_group()
    shown_progress.add_argument("--quiet", action="store_true", help="no progress bar")
    shown_progress.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="one line per exploration generation on stderr (best, mean, median and std of "
        "the fitness, structures, genes, trials, time) instead of the progress bar",
    )
    p.add_argument(
        "--tensorboard",
        metavar="DIR",
        help="also log the history and timings as TensorBoard scalars into DIR (needs pip "
        "install 'eantlang[tensorboard]')",
    )
    add_backend_option(p)
    p.set_defaults(backend=None)  # not given: the run file's, the recorded one, or compiled
    p.add_argument(
        "--from",
        dest="from_file",
        metavar="FILE.eant",
        help="start from this genome (and structural mutations of it) instead of the task's "
        "initial structure; its inputs are matched to the task's by name",
    )
    p.add_argument("--genome", metavar="NAME", help="the block of --from's file to start from")
    p.add_argument(
        "--config",
        metavar="RUN.toml",
        help="read the run's settings from a TOML run file (flags given override it)",
    )
    p.add_argument(
        "--dump-config",
        action="store_true",
        help="print the TOML run file of this run (or of --resume DIR's) and do not run",
    )
    p.add_argument(
        "--gym-module",
        action="store_true",
        help="allow TASK gym:<module>:<id>, which imports <module> to register the environment; "
        "without this flag no task (and no settings.json read by --resume) imports a module",
    )
    from ..tasks.registry import KINDS

    g = p.add_argument_group(
        "task options (each task's own; --steps, the most steps of an episode, and --target "
        "also for gym)"
    )
    add_task_flags(g, KINDS, skip=("--backend",))
    p.set_defaults(func=run)


def _spec(args: argparse.Namespace):
    """The run's settings: the run file's (``--config``), then the flags over them."""
    from . import _runfile

    spec = _runfile.read(args.config) if args.config is not None else _runfile.RunSpec()
    if args.task is not None and spec.task is not None and args.task != spec.task:
        # Another task: the file's task options are not its options.
        spec.task_options = {}
    for name in ("task", "seed", "workers", "out", "genome"):
        if getattr(args, name) is not None:
            setattr(spec, name, getattr(args, name))
    if args.from_file is not None:
        spec.from_file, spec.initial = args.from_file, None
    if spec.task is None:
        raise CliError(
            "eant evolve: error: give a TASK (crawler, xor, dpole, dpole-nv, gym:<id>) or --resume"
        )
    flags = flag_options(args)
    if "--backend" in flags and not has_backend(spec.task):
        del flags["--backend"]  # the others evaluate on numpy, whichever is named
    spec.task_options = task_options(spec.task, spec.task_options, flags)
    if args.preset is not None:
        from ..evolution.config import PRESETS

        spec.evolution = {**PRESETS[args.preset], **spec.evolution}
    if args.budget is not None:
        spec.evolution["budget"] = args.budget
    if args.strategy is not None:
        spec.evolution["strategy"] = args.strategy
    if args.keep_going:
        spec.evolution["keep_going"] = True
    spec.evolution.setdefault("budget", _DEFAULT_BUDGET)
    from ..tasks.registry import explicit_options

    episodes = explicit_options(spec.task, spec.task_options).get("episodes", 1)
    if spec.evolution["budget"] < episodes:
        raise CliError(
            f"eant evolve: error: a budget of {spec.evolution['budget']} interactions is less "
            f"than one trial of {episodes} episodes",
            USAGE,
        )
    return spec


def _default_out(task: str, seed: int, *, replace: bool = False) -> Path:
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "-", task).strip("-") or "run"
    base = Path("runs") / f"{stem}-{seed}"
    if replace:  # --force: runs/<task>-<seed> itself, replaced if its run is finished
        return base
    out, k = base, 2
    # Never overwrite an earlier run: the next free name.
    while (out / "settings.json").exists():
        out = base.with_name(f"{base.name}.{k}")
        k += 1
    return out


def _check_out(name: str) -> None:
    """``--out`` must name a directory, existing or to be made (not a file, not /dev/null,
    not ``''``): checked before any work, exit 2."""
    if name == "":
        raise CliError("eant evolve: error: --out '': an empty name; give a directory", USAGE)
    out = Path(name)
    if out.exists() and not out.is_dir():
        kind = "a file" if out.is_file() else "not a directory"
        raise CliError(f"eant evolve: error: --out {out}: is {kind}; give a directory", USAGE)
    parent = next((p for p in out.parents if p.exists()), Path("."))
    if not parent.is_dir():
        raise CliError(f"eant evolve: error: --out {out}: {parent} is not a directory", USAGE)


def _task_maker(args: argparse.Namespace):
    """make_task, or make_task_importing behind the explicit --gym-module flag."""
    from ..tasks.registry import make_task, make_task_importing

    return make_task_importing if args.gym_module else make_task


def run(args: argparse.Namespace) -> int:
    from ..evolution import EvolutionConfig, evolve, resume
    from ..evolution.config import ConfigError
    from ..evolution.progress import progress_bar

    initial = None
    if args.scheduler is not None and args.workers is not None:
        raise CliError("eant evolve: error: give --workers N or --scheduler ADDRESS, not both")
    if args.resume is not None:
        refuse_resume_flags(args)
        out = Path(args.resume)
        from ..evolution.resuming import read_run

        # The run as recorded, read once: its task (the backend among its options), its
        # configuration, its checkpoint.
        record = read_run(out, allow_imports=args.gym_module)
        settings, recorded, task = record.settings, record.config, record.task
        budget = check_resume_flags(args, settings, recorded, task)
        if args.dump_config:
            return dump_resume(args, settings, budget)
        label = settings["task"]
        done = record.checkpoint
        start = 0 if done is None else done["interactions"]
        finished = done is not None and done["finished"]
        extending = budget != recorded.budget and finished
        if extending and done["solved"] and not recorded.keep_going:
            raise CliError(
                f"eant evolve: error: --budget {budget} does not continue the run in {out}: it "
                f"is solved (after {done['interactions']:,} interactions, whatever the budget)",
                USAGE,
            )
        if extending:
            before = done.get("before")
            start, finished = (0, False) if before is None else (before["interactions"], False)
            if before is None:  # an older run's checkpoint: computed again from the start
                how = "it runs again from its start"
            elif before["interactions"] == done["interactions"]:
                how = f"it continues from generation {before['generation']}, where it was stopped"
            else:
                how = (f"it continues from the start of generation {before['generation']} "
                       "(which the budget cut short)")
            if not args.quiet:
                print(
                    f"eant evolve: the run in {shown(out)} ended at {done['interactions']:,} of "
                    f"{recorded.budget:,} interactions; {how}, to {budget:,}",
                    file=sys.stderr,
                )
        workers = 1 if args.workers is None else args.workers
    else:
        spec = _spec(args)
        task = _task_maker(args)(spec.task, **spec.task_options)
        seed = 0 if spec.seed is None else spec.seed
        workers = 1 if spec.workers is None else spec.workers
        try:
            config = EvolutionConfig(**spec.evolution)
        except ConfigError as exc:
            raise CliError(f"eant evolve: error: {exc}", USAGE) from None
        initial = initial_genome(spec, task)
        if args.dump_config:
            from ..tasks.registry import explicit_options
            from . import _runfile

            sys.stdout.write(
                _runfile.dump(
                    task=task.name,
                    seed=seed,
                    task_options=explicit_options(task.name, task.options),
                    config=config.for_task(task).to_dict(),
                    workers=spec.workers,
                    out=spec.out,
                    initial=None if initial is None else dumps(initial),
                )
            )
            return OK
        if spec.out is not None:
            _check_out(spec.out)
            out = Path(spec.out)
        else:
            out = _default_out(spec.task, seed, replace=args.force)
        label, budget, start, finished = task.name, config.budget, 0, False
    executor = None
    if args.scheduler is not None and not finished:  # the run file's workers give way
        executor = _cluster.connect(args.scheduler)
    elif workers > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        from ..procs import worker_init

        # Workers die with this process (SIGKILL included) and leave Ctrl-C to it.
        executor = ProcessPoolExecutor(
            workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=worker_init,
            initargs=(os.getpid(),),
        )
    from concurrent.futures.process import BrokenProcessPool

    observers = flag_observers(args, budget, label)
    if args.time_limit is not None:
        observers.append(TimeLimit(args.time_limit))
    previous = signal.signal(signal.SIGTERM, terminate)
    stopped = False
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RuntimeWarning)
            quiet = args.quiet or args.verbose or finished
            with progress_bar(budget, label=label, quiet=quiet, start=start) as update:
                if args.resume is not None:
                    result = resume(
                        out,
                        executor=executor,
                        callback=update,
                        observers=observers,
                        allow_imports=args.gym_module,
                        budget=budget,
                        recorded=record,
                    )
                else:
                    result = evolve(
                        task,
                        config,
                        seed=seed,
                        executor=executor,
                        out=out,
                        callback=update,
                        observers=observers,
                        force=args.force,
                        initial=initial,
                    )
        # Numerical warnings of evolved networks (overflow...) are expected and dropped.
        for w in caught:
            if str(w.message).startswith("best.svg"):
                print(f"eant evolve: warning: {w.message}", file=sys.stderr)
    except TimeUp as exc:
        stopped = True
        print(
            f"eant evolve: time limit of {args.time_limit:g} s reached after generation "
            f"{exc.args[0]}; continue with: eant evolve --resume {shown(out)}",
            file=sys.stderr,
        )
        return OK
    except (KeyboardInterrupt, Terminated) as exc:
        stopped = True
        what = "terminated" if isinstance(exc, Terminated) else "interrupted"
        print(
            f"eant evolve: {what}; continue with: eant evolve --resume {shown(out)}",
            file=sys.stderr,
        )
        # One line: the status of the signal, without main's "interrupted" after it.
        return 128 + (signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT)
    except _cluster.lost_errors(executor) as exc:
        stopped = True
        raise CliError(
            f"eant evolve: error: the Dask cluster at {shown(args.scheduler)} could not finish "
            f"the work ({type(exc).__name__}); continue with: eant evolve --resume {shown(out)} "
            f"--scheduler {shown(args.scheduler)}",
            USAGE,
        ) from None
    except (BrokenProcessPool, OSError) as exc:  # a worker died, a write failed (a full disk)
        stopped = True
        raise stopped_by(exc, out) from None
    finally:
        signal.signal(signal.SIGTERM, previous)
        if executor is not None:
            if stopped:  # their jobs are of no use: do not wait for them
                for process in list(getattr(executor, "_processes", {}).values()):
                    process.kill()
            executor.shutdown(wait=True, cancel_futures=True)
    outcome = (
        f"solved after {result.interactions:,} interactions"
        + ("" if result.spent is None else f" ({result.spent:,} spent)")
        if result.solved
        else f"not solved in {result.interactions:,} interactions"
    )
    # No wall time here: the same seed prints the same line (the progress bar shows it).
    when = "; finished earlier" if finished else ""
    test = result.test or {}
    tested = (
        f", test mean {test['test_mean']:.6g} over {test['test_episodes']:,} fresh episodes"
        if "test_mean" in test and "test_episodes" in test
        else ""
    )
    print(
        f"{result.task} seed {result.seed}: {outcome}, best fitness {result.best_fitness:.6g} "
        f"({len(result.best)} genes){tested}{when}; results in {shown(out)}"
    )
    return OK
