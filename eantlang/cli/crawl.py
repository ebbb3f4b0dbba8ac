"""``eant crawl FILE [TASK OPTIONS] [--json] [--plot PNG] [--animate GIF]`` and
``eant crawl --optimum [TASK OPTIONS]``: one trial of the crawling robot (seed paper,
section 3; ``docs/crawler.md`` and the ``eant crawl`` section of
``docs/cli.md``).

The crawler's TASK OPTIONS (``--delta-max``, ``--steps``, ``--theta0``) are defined once, in
:mod:`eantlang.cli._options`, and shared with ``eant evolve crawler``.
"""

from __future__ import annotations

import argparse
import json

from ..limits import MAX_FRAMES
from ..tasks.crawler import CrawlerError, CrawlerParams, optimal_velocity
from ._common import (
    ANIMATION_FORMATS,
    OK,
    PICTURE_FORMATS,
    PROBLEMS,
    USAGE,
    CliError,
    add_backend_option,
    draw_file,
    output_format,
    read_genome,
)
from ._options import add_crawler_options, crawler_params

__all__ = ["add_task_options", "register", "run", "run_and_report", "task_params"]

def add_task_options(parser: argparse.ArgumentParser) -> None:
    """Add the crawler's TASK OPTIONS (``--delta-max``, ``--steps``, ``--theta0``)."""
    add_crawler_options(parser.add_argument_group("crawler task options"))


def task_params(args: argparse.Namespace, *, optimum: bool = False) -> CrawlerParams:
    """The :class:`CrawlerParams` of the parsed TASK OPTIONS (defaults for those not given);
    values the task rejects (a start pose outside the joint ranges) and, with ``optimum``,
    a v* table too large for memory raise a usage :class:`CliError`."""
    return crawler_params(args, "crawl", optimum=optimum)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "crawl",
        help="run one trial of the crawling robot, or print its optimum v*",
        description="Run one trial of the crawling robot (seed paper, section 3) with the "
        "controller in FILE and print its fitness, the average velocity in cm per step. "
        "The genome reads inputs named theta1, theta2, touch (any subset) and has 2 outputs. "
        "With --optimum (and no FILE), print v*, the best average velocity reachable on the "
        "1-degree grid (dynamic programming); a trial at 0.8 v* counts as learned.",
    )
    p.add_argument("file", nargs="?", metavar="FILE", help="the controller's genome file")
    p.add_argument("--genome", metavar="NAME", help="the genome to use, in a file of several")
    p.add_argument(
        "--optimum", action="store_true", help="print v* of the task instead of running FILE"
    )
    add_task_options(p)
    p.add_argument(
        "--json",
        action="store_true",
        help='print {"fitness", "theta1", "theta2", "touch", "x0"}, lists for t = 0..N',
    )
    p.add_argument(
        "--plot",
        metavar="PNG",
        help="draw the waveforms of figure 9(c) to this file; the format follows its "
        f"extension ({', '.join('.' + f for f in PICTURE_FORMATS)})",
    )
    p.add_argument(
        "--animate",
        metavar="GIF",
        help=f"write an animation of the trial (.gif): one frame per step, at most "
        f"{MAX_FRAMES:,} (--steps {MAX_FRAMES - 1:,})",
    )
    add_backend_option(p)
    p.set_defaults(func=run)


def check_extensions(args: argparse.Namespace) -> None:
    """``--plot`` and ``--animate`` name formats the commands write (``eant crawl``, ``eant
    trial``), checked before anything runs."""
    if args.plot is not None:
        output_format("--plot", args.plot)
    if args.animate is not None:
        output_format("--animate", args.animate, ANIMATION_FORMATS)


def run(args: argparse.Namespace) -> int:
    check_extensions(args)
    if args.optimum:
        extra = [
            opt
            for opt, value in (
                ("FILE", args.file),
                ("--genome", args.genome),
                ("--json", args.json or None),
                ("--plot", args.plot),
                ("--animate", args.animate),
            )
            if value is not None
        ]
        if extra:
            raise CliError(f"eant crawl: error: --optimum takes no {extra[0]}", USAGE)
        print(repr(optimal_velocity(task_params(args, optimum=True))))
        return OK
    if args.file is None:
        raise CliError("eant crawl: error: give a genome FILE, or --optimum", USAGE)
    params = task_params(args)
    return run_and_report(args, read_genome(args.file, args.genome), params)


def run_and_report(args: argparse.Namespace, genome, params: CrawlerParams) -> int:
    """One crawler trial of ``genome`` on ``args.backend`` (eant crawl, eant trial): its
    ``--plot`` and ``--animate`` files, then its fitness, or its record with ``--json``."""
    from ..tasks.crawler import run_trial

    if args.animate and params.steps + 1 > MAX_FRAMES:
        # Before the trial: matplotlib holds every frame in memory until the GIF is written.
        raise CliError(
            f"eant {args.command}: error: argument --animate: a trial of {params.steps:,} "
            f"steps makes {params.steps + 1:,} frames, at most {MAX_FRAMES:,} (every frame "
            f"is held in memory until the GIF is written); use --steps {MAX_FRAMES - 1} "
            "or fewer",
            USAGE,
        )
    try:
        trial = run_trial(genome, params, backend=args.backend)
    except CrawlerError as exc:
        raise CliError(f"{args.file}: error: {exc}", PROBLEMS) from None
    # Files first: when one cannot be written, stdout holds nothing half-done.
    _write_trial_files(args, trial, genome, params)
    print(json.dumps(trial.to_json()) if args.json else repr(float(trial.fitness)))
    return OK


def _write_trial_files(args: argparse.Namespace, trial, genome, params) -> None:
    """The crawler trial's ``--plot`` and ``--animate`` files (eant crawl, eant trial)."""
    if args.plot:
        from ..tasks.crawler import plot_waveforms

        title = genome.name or args.file
        draw_file(lambda: plot_waveforms(trial, args.plot, title=title), args.plot)
    if args.animate:
        from ..tasks.crawler import animate

        draw_file(lambda: animate(trial, args.animate, params), args.animate)
