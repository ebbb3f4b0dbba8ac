"""``eant evolve TASK``: evolve a controller by EANT (contract: ``shared/spec/cli.md``).

``eant evolve TASK [--seed S] [--budget TRIALS] [--strategy es|cmaes] [--workers N]
[--out DIR] [--force] [--resume DIR] [--quiet] [TASK OPTIONS]``.  TASK is ``crawler``, ``xor`` or
``gym:<environment id>``.  The run directory (default ``runs/<task>-<seed>``) gets
``settings.json`` first, a checkpoint after every exploration generation, and at the end
``best.eant``, ``summary.json``, ``history.csv``, ``fitness.png``, ``best.svg`` and, for the
crawler, ``waveforms.png``.  ``--resume DIR`` continues an interrupted run with the
settings recorded in DIR (a finished one is only reported: nothing is recomputed).  A
directory holding a run is refused; ``--force`` replaces a finished run, never an unfinished
one.  The wall time goes into no file and not into the result line (the progress bar
shows it).  Exit 0 when the run completes
(solved or not), 2 for usage errors and bad run directories.  The engine is
:mod:`eantlang.evolution` (thesis §5.3.5–5.3.6, seed paper section 2).
"""

from __future__ import annotations

import argparse
import re
import sys
import warnings
from pathlib import Path

from ._common import OK, USAGE, CliError, nonnegative_int, positive_int
from ._options import add_crawler_options, crawler_params, number

_DEFAULT_BUDGET = 10_000


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "evolve",
        help="evolve a controller by EANT",
        description="Evolve a neural controller by EANT: structures are explored on a large "
        "time-scale, their weights exploited by an evolution strategy on a small one. TASK "
        "is crawler, xor or gym:<environment id>. Writes DIR/best.eant, DIR/summary.json, "
        "history.csv, fitness.png, best.svg (and waveforms.png for the crawler); checkpoints "
        "after every exploration generation so that --resume DIR continues an interrupted "
        "run to the same result.",
    )
    p.add_argument("task", nargs="?", metavar="TASK", help="crawler, xor or gym:<id>")
    p.add_argument("--seed", type=nonnegative_int, default=None, help="random seed (default 0)")
    p.add_argument(
        "--budget",
        type=positive_int,
        default=None,
        metavar="TRIALS",
        help=f"interactions (trials) to spend at most (default {_DEFAULT_BUDGET:,})",
    )
    p.add_argument(
        "--strategy",
        choices=("es", "cmaes"),
        default=None,
        help="exploitation: self-adaptive (µ,λ)-ES (default) or CMA-ES (EANT2)",
    )
    p.add_argument(
        "--workers",
        type=positive_int,
        default=1,
        metavar="N",
        help="evaluate in N worker processes (default 1: in this process)",
    )
    p.add_argument("--out", metavar="DIR", help="run directory (default runs/<task>-<seed>)")
    p.add_argument(
        "--resume",
        metavar="DIR",
        help="continue the interrupted run in DIR (a finished one: print its result)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace the run in DIR if it is finished (an unfinished run is never replaced)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    g = p.add_argument_group(
        "task options (crawler; --steps, the most steps of an episode, and --target also for gym)"
    )
    add_crawler_options(g)
    g.add_argument(
        "--target",
        type=number(),
        metavar="FRACTION",
        help="crawler: the fraction of v* that counts as learned, in (0, 1] (default 0.8); "
        "gym: the return that solves (default: the environment's reward threshold)",
    )
    p.set_defaults(func=run)


def _task_options(args: argparse.Namespace) -> dict[str, object]:
    name = args.task
    given = {
        "delta_max": args.delta_max,
        "steps": args.steps,
        "theta0": args.theta0,
        "target": args.target,
    }
    given = {k: v for k, v in given.items() if v is not None}
    if name == "crawler":
        if "target" in given and not 0 < given["target"] <= 1:
            # A fraction of v*: above 1 no trial can reach it.
            raise CliError(
                f"eant evolve: error: argument --target: expected a fraction in (0, 1] of v* "
                f"for the crawler but got {given['target']:g} (see 'eant evolve --help')",
                USAGE,
            )
        crawler_params(args, "evolve")  # the options' checks and v*'s memory, as eant crawl's
        return given
    if name.startswith("gym:"):
        if "steps" in given:
            given["max_steps"] = given.pop("steps")
        bad = sorted(set(given) - {"target", "max_steps"})
    else:
        bad = sorted(given)
    if bad:
        flag = "--" + bad[0].replace("_", "-")
        raise CliError(f"eant evolve: error: task {name} does not take {flag}", USAGE)
    return given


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


def run(args: argparse.Namespace) -> int:
    from ..evolution import EvolutionConfig, evolve, resume
    from ..evolution.progress import progress_bar

    if args.resume is not None:
        clash = [
            flag
            for flag, value in (
                ("TASK", args.task),
                ("--seed", args.seed),
                ("--budget", args.budget),
                ("--strategy", args.strategy),
                ("--out", args.out),
                ("--delta-max", args.delta_max),
                ("--steps", args.steps),
                ("--theta0", args.theta0),
                ("--target", args.target),
                ("--force", args.force or None),
            )
            if value is not None
        ]
        if clash:
            raise CliError(
                f"eant evolve: error: --resume takes the settings recorded in {args.resume}; "
                f"do not give {clash[0]}",
                USAGE,
            )
        out = Path(args.resume)
        from ..evolution.checkpoint import read_checkpoint, read_settings

        settings = read_settings(out)
        label, budget = settings["task"], int(settings["config"].get("budget", 0) or 1)
        done = read_checkpoint(out, task=settings["task"], seed=settings["seed"])
        start = 0 if done is None else done["interactions"]
        finished = done is not None and done["finished"]
    else:
        if args.task is None:
            raise CliError("eant evolve: error: give a TASK (crawler, xor, gym:<id>) or --resume")
        from ..tasks.registry import make_task

        options = _task_options(args)
        task = make_task(args.task, **options)
        seed = 0 if args.seed is None else args.seed
        config = EvolutionConfig(
            budget=_DEFAULT_BUDGET if args.budget is None else args.budget,
            strategy=args.strategy or "es",
        )
        if args.out is not None:
            out = Path(args.out)
        else:
            out = _default_out(args.task, seed, replace=args.force)
        label, budget, start, finished = task.name, config.budget, 0, False
    executor = None
    if args.workers > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        executor = ProcessPoolExecutor(
            args.workers, mp_context=multiprocessing.get_context("spawn")
        )
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RuntimeWarning)
            quiet = args.quiet or finished
            with progress_bar(budget, label=label, quiet=quiet, start=start) as update:
                if args.resume is not None:
                    result = resume(out, executor=executor, callback=update)
                else:
                    result = evolve(
                        task,
                        config,
                        seed=seed,
                        executor=executor,
                        out=out,
                        callback=update,
                        force=args.force,
                    )
        # Numerical warnings of evolved networks (overflow...) are expected and dropped.
        for w in caught:
            if str(w.message).startswith("best.svg"):
                print(f"eant evolve: warning: {w.message}", file=sys.stderr)
    except KeyboardInterrupt:
        print(
            f"eant evolve: interrupted; continue with: eant evolve --resume {out}", file=sys.stderr
        )
        raise
    finally:
        if executor is not None:
            executor.shutdown(cancel_futures=True)
    outcome = (
        f"solved after {result.interactions:,} interactions"
        if result.solved
        else f"not solved in {result.interactions:,} interactions"
    )
    # No wall time here: the same seed prints the same line (the progress bar shows it).
    when = "; finished earlier" if finished else ""
    print(
        f"{result.task} seed {result.seed}: {outcome}, best fitness {result.best_fitness:.6g} "
        f"({len(result.best)} genes){when}; results in {out}"
    )
    return OK
