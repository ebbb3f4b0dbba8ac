"""``eant trial TASK FILE [--json] [--start ...] [TASK OPTIONS]``: one trial of a genome on a task.

TASK is any task of ``eant evolve``: ``crawler`` (seed paper, section 3), ``xor``,
``dpole``/``dpole-nv`` (double pole balancing, ``docs/dpole.md``) or
``gym:<environment id>``.  Prints the trial's fitness as the task defines it; ``--json``
prints its record:

- double pole: ``{"fitness": f, "balanced": T, "states": [[x, ẋ, θ1, θ̇1, θ2, θ̇2], ...]}``
  with ``states[0]`` the start, ``states[i]`` the state after action i and the failing state
  last; ``--start x,ẋ,θ1,θ̇1[,θ2,θ̇2]`` (θ2 = θ̇2 = 0 when 4 values), ``--steps N`` actions at
  most (default 100,000 with velocities, 1,000 without); ``--generalization`` runs the 625
  starts instead and prints the score (``--json``: every start's T); ``--animate GIF`` and
  ``--plot PNG`` draw the trial;
- crawler: the keys of ``eant crawl --json``; ``--start T1,T2`` (degrees, as ``--theta0``);
- xor: ``{"fitness", "outputs", "solved"}`` (the four patterns);
- gym: ``{"fitness", "solved"}``, the task's episodes seeded by ``--seed`` (default 0);
  ``--plot PNG`` draws the trial's first episode (its reward per step and its return so
  far) and ``--animate GIF`` animates it (an environment with an ``rgb_array`` render
  mode, at most :data:`eantlang.limits.MAX_FRAMES` frames; :mod:`eantlang.tasks.gymtrial`).

The task's options are flags made from its schema (:mod:`eantlang.tasks.options`), as
``eant evolve``'s are, and checked alike: the crawler's ``--delta-max``, ``--steps``,
``--theta0``; a gym task's ``--steps``, ``--target``, ``--episodes``.

``--backend compiled|numpy`` (default compiled) evaluates the controller on the numba
kernel or on the numpy backend, as ``eant crawl`` and ``eant evolve`` do; xor and gym
trials have the numpy path only and run it on either.

Exit status: 0 success, 1 a genome that does not fit the task (its inputs, its outputs),
2 usage errors and unreadable files (``docs/cli.md``).
"""

from __future__ import annotations

import argparse
import json
import math

from ..errors import EantError
from ._common import (
    OK,
    PICTURE_FORMATS,
    PROBLEMS,
    USAGE,
    CliError,
    add_backend_option,
    draw_file,
    nonnegative_int,
    read_genome,
)
from ._options import add_task_flags, crawler_params, flag_options, has_backend, task_options

__all__ = ["register", "run"]


def _start(text: str) -> list[float]:
    try:
        values = [float(p) for p in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas but got {text!r}"
        ) from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers but got {text!r}")
    return values


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "trial",
        help="run one trial of a genome on a task and print its fitness",
        description="Run one trial of the controller in FILE on TASK (crawler, xor, dpole, "
        "dpole-nv or gym:<environment id>) and print its fitness. With --json, print the "
        "trial's record; for the double pole "
        '{"fitness", "balanced", "states"} with states[0] the start and the failing state '
        "last.",
    )
    p.add_argument("task", metavar="TASK", help="crawler, xor, dpole, dpole-nv or gym:<id>")
    p.add_argument("file", metavar="FILE", help="the controller's genome file")
    p.add_argument("--genome", metavar="NAME", help="the genome to use, in a file of several")
    p.add_argument("--json", action="store_true", help="print the trial's record as JSON")
    p.add_argument(
        "--start",
        type=_start,
        metavar="A,B,C,D[,E,F]",
        help="start state: double pole x,x_dot,theta1,theta1_dot[,theta2,theta2_dot] "
        "(default 0,0,0.07,0,0,0); crawler T1,T2 in degrees",
    )
    p.add_argument(
        "--generalization",
        action="store_true",
        help="double pole: the generalisation test (625 starts of 1,000 actions); prints "
        "the number balanced throughout",
    )
    p.add_argument("--seed", type=nonnegative_int, help="gym: the episode's seed (default 0)")
    p.add_argument(
        "--plot",
        metavar="PNG",
        help="double pole, crawler: draw the trial; gym: the first episode's rewards and "
        "return over its steps; the format follows the extension "
        f"({', '.join('.' + f for f in PICTURE_FORMATS)})",
    )
    p.add_argument(
        "--animate",
        metavar="GIF",
        help="double pole, crawler: animate the trial; gym: animate its first episode (an "
        "environment with an rgb_array render mode)",
    )
    add_backend_option(p)
    p.set_defaults(backend=None)  # not given: compiled
    from ..tasks.registry import KINDS

    g = p.add_argument_group(
        "task options (each task's own, as eant evolve takes them; --steps also caps the "
        "double pole's trial)"
    )
    add_task_flags(g, KINDS, skip=("--backend",))
    p.set_defaults(func=run)


def _refuse(args: argparse.Namespace, task: str, flags: tuple[str, ...]) -> None:
    for flag in flags:
        value = getattr(args, flag.lstrip("-").replace("-", "_"))
        if value not in (None, False):
            raise CliError(f"eant trial: error: task {task} does not take {flag}", USAGE)


def run(args: argparse.Namespace) -> int:
    from .crawl import check_extensions

    check_extensions(args)
    task = args.task
    if task in ("dpole", "dpole-nv"):
        _refuse(args, task, ("--seed",))
        return _dpole(args, _options(args, own=("--steps",)), velocities=task == "dpole")
    if task == "crawler":
        _refuse(args, task, ("--generalization", "--seed", "--target"))
        return _crawler(args, _options(args))
    if task == "xor":
        _refuse(args, task, ("--start", "--generalization", "--seed", "--plot", "--animate"))
        return _xor(args, _options(args))
    from ..tasks.registry import TaskError, kind_of

    try:
        kind_of(task)
    except TaskError as exc:
        raise CliError(f"eant trial: error: {exc}", USAGE) from None
    # Any other task (gym:<id>, a task registered later): one evaluation of the genome.
    drawn = ("--plot", "--animate") if not task.startswith("gym:") else ()
    _refuse(args, task, ("--start", "--generalization", *drawn))
    return _evaluate(args, _options(args))


def _options(args: argparse.Namespace, *, own: tuple[str, ...] = ()) -> dict[str, object]:
    """The task's options from its schema's flags, checked as ``eant evolve`` checks them
    (``own``: flags the trial reads itself; ``--backend`` for a task without the option:
    its trial runs numpy either way)."""
    flags = {f: v for f, v in flag_options(args).items() if f not in own}
    if not has_backend(args.task):
        flags.pop("--backend", None)
    return task_options(args.task, {}, flags, command="trial")


def _dpole(args: argparse.Namespace, options: dict, *, velocities: bool) -> int:
    from ..tasks.dpole import DoublePoleError, generalization_starts, run_trial
    from ..tasks.registry import make_task

    if args.start is not None and len(args.start) not in (4, 6):
        raise CliError(
            "eant trial: error: --start takes 4 or 6 numbers "
            f"(x,x_dot,theta1,theta1_dot[,theta2,theta2_dot]) but got {len(args.start)}",
            USAGE,
        )
    genome = read_genome(args.file, args.genome)
    if args.generalization:
        _refuse(args, args.task, ("--steps", "--start", "--plot", "--animate"))
        task = make_task(args.task, **options)
        try:
            score, balanced = task.generalization(genome)
        except DoublePoleError as exc:
            raise CliError(f"{args.file}: error: {exc}", PROBLEMS) from None
        if args.json:
            steps = 1_000
            record = {
                "score": score,
                "trials": [
                    {"start": s.tolist(), "balanced": int(t), "passed": bool(t == steps)}
                    for s, t in zip(generalization_starts(), balanced, strict=True)
                ],
            }
            print(json.dumps(record))
        else:
            print(score)
        return OK
    try:
        trial = run_trial(
            genome,
            velocities=velocities,
            steps=args.steps,
            start=args.start,
            backend=options.get("backend", "compiled"),
        )
    except DoublePoleError as exc:
        raise CliError(f"{args.file}: error: {exc}", PROBLEMS) from None
    if args.plot:
        from ..tasks.dpole.plots import plot_trial

        draw_file(lambda: plot_trial(trial, args.plot, title=genome.name or args.file), args.plot)
    if args.animate:
        from ..tasks.dpole.plots import animate

        draw_file(lambda: animate(trial, args.animate), args.animate)
    if args.json:
        print(json.dumps(trial.to_json()))
    else:
        print(repr(float(trial.fitness)))
    return OK


def _crawler(args: argparse.Namespace, options: dict) -> int:
    if args.start is not None:
        if len(args.start) != 2:
            raise CliError(
                "eant trial: error: the crawler's --start is the pose T1,T2 (degrees), "
                f"2 numbers, but got {len(args.start)}",
                USAGE,
            )
        if args.theta0 is not None:
            raise CliError("eant trial: error: give --start or --theta0, not both", USAGE)
        options = {**options, "theta0": tuple(args.start)}
    params = crawler_params(options, "trial", optimum=False)
    args.backend = options.get("backend", "compiled")
    from .crawl import run_and_report

    return run_and_report(args, read_genome(args.file, args.genome), params)


def _xor(args: argparse.Namespace, options: dict) -> int:
    from ..tasks.registry import make_task

    genome = read_genome(args.file, args.genome)
    task = make_task("xor", **options)
    try:
        outputs = task.outputs_of(genome, genome.weights[None, :])[0]
        ev = task.evaluate(genome, genome.weights[None, :], 0)
    except EantError as exc:
        raise CliError(f"{args.file}: error: {exc}", PROBLEMS) from None
    fitness = float(ev.fitness[0])
    if args.json:
        record = {
            "fitness": fitness if math.isfinite(fitness) else None,
            "outputs": [v if math.isfinite(v) else None for v in outputs.tolist()],
            "solved": bool(ev.solved[0]),
        }
        print(json.dumps(record))
    else:
        print(repr(fitness))
    return OK


def _evaluate(args: argparse.Namespace, options: dict) -> int:
    """One evaluation of the genome's own weights by the task (its episodes seeded by
    ``--seed``): prints the fitness, or ``{"fitness", "solved"}``."""
    from ..tasks.registry import make_task

    genome = read_genome(args.file, args.genome)
    seed = 0 if args.seed is None else args.seed
    try:
        task = make_task(args.task, **options)
        if args.animate:
            from ..tasks.gymtrial import check_animation

            check_animation(task)
    except EantError as exc:
        raise CliError(f"eant trial: error: {exc}", USAGE) from None
    try:
        ev = task.evaluate(genome, genome.weights[None, :], seed)
    except EantError as exc:
        raise CliError(f"{args.file}: error: {exc}", PROBLEMS) from None
    if args.plot or args.animate:
        _draw_episode(args, task, genome, seed)
    fitness = float(ev.fitness[0])
    if args.json:
        print(json.dumps({"fitness": fitness, "solved": bool(ev.solved[0])}))
    else:
        print(repr(fitness))
    return OK


def _draw_episode(args: argparse.Namespace, task, genome, seed: int) -> None:
    """``--plot`` and ``--animate`` of a gym trial: its first episode, recorded once."""
    from ..tasks.gymtrial import animate_episode, plot_episode, record_episode

    try:
        episode = record_episode(task, genome, seed, render=bool(args.animate))
    except EantError as exc:
        raise CliError(f"eant trial: error: {exc}", USAGE) from None
    if args.plot:
        title = genome.name or args.file
        draw_file(lambda: plot_episode(episode, args.plot, title=title), args.plot)
    if args.animate:
        draw_file(lambda: animate_episode(episode, args.animate), args.animate)
