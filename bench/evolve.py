"""Benchmark of the EANT engine: trials to learn the crawler and XOR over many seeded runs.

    .venv/bin/python bench/evolve.py --seeds 0-49                 # crawler and XOR, es
    .venv/bin/python bench/evolve.py --seeds 500-549 --strategy both
    .venv/bin/python bench/evolve.py --seeds 1000-1019 --task crawler --set p_m=0.1
    .venv/bin/python bench/evolve.py --seeds 1000-1049 --preset thesis
    .venv/bin/python bench/evolve.py --seeds 1000-1049 --task crawler --ablation
    .venv/bin/python bench/evolve.py --seeds 0-49 --task crawler --task-option delta_max=5

Prints, per task and strategy: runs solved, mean / median / p90 / max trials to learn
(interactions until the target, or the whole budget for an unsolved run), mean size of the
best network (genes) and its mean number of hidden neurons (the thesis: 1.52 for XOR), wall
time, the ratio of the mean to the published figures (seed paper: EANT 3,520 and GA-IS
10,000 crawler interactions; thesis §5.4.1: EANT 1,234 and NEAT 4,755 XOR evaluations) —
and the engine's targets with pass or fail (:data:`TARGETS`: crawler ES mean ≤ 600, p90
≤ 1,200, max ≤ 3,520, every run solved; crawler CMA-ES mean ≤ 800; XOR ES mean ≤ 800, every
run solved; the double pole's: ``dpole`` ES mean ≤ 895, ``dpole-nv`` ES mean ≤ 6,061, every
run solved).  ``--task dpole`` / ``dpole-nv`` run the double pole with bench/dpole.py's budgets
(40,000 / 100,000 evaluations, :data:`BUDGETS`) unless ``--set budget=...``; ``both`` is
the crawler and XOR.

``--seeds A-B`` (or ``--first-seed`` and ``--runs``) gives the seeds; each run is seeded
with its seed, so the figures are reproducible.  Tune on seeds >= 1000 only; report on
0–49 and, separately, on 500–549.  ``--preset NAME`` starts from
:data:`eantlang.evolution.config.PRESETS` (``thesis``: the thesis' algorithm as written),
``--set FIELD=VALUE`` (a JSON value) changes a field over it.  ``--task-option KEY=VALUE``
(a JSON value) is an option of ``make_task`` — the crawler's variants: ``delta_max=5``,
``delta_max=15``, ``theta0=[60,100]``.

``--ablation``: the configuration (``--preset``/``--set``, by default the default) and,
one row each, that configuration with one of its departures from the thesis undone — every
field where it differs from the ``thesis`` preset, set to the thesis' value (fields the
strategy does not read are left out) — and the thesis preset itself; the last column is the
change of the mean against the first row.  Runs are spread over ``--workers`` processes,
one run per job.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from eantlang.evolution import EvolutionConfig, evolve
from eantlang.evolution.config import PRESETS
from eantlang.model import Neuron
from eantlang.tasks.registry import make_task

PUBLISHED = {
    "crawler": (("EANT (paper)", 3520), ("GA-IS", 10000)),
    "xor": (("EANT (thesis)", 1234), ("NEAT", 4755)),
    "dpole": (("CMA-ES (Igel)", 895), ("EANT (thesis)", 1580)),
    "dpole-nv": (("CMA-ES (Igel)", 6061), ("EANT (thesis)", 15762)),
}
#: The double pole's budgets (bench/dpole.py's): an unsolved run counts all of it.
BUDGETS = {"dpole": 40_000, "dpole-nv": 100_000}

#: The engine's targets, per (task, strategy): figure -> the most it may be ("solved": the
#: fraction of runs solved it must reach).
TARGETS: dict[tuple[str, str], dict[str, float]] = {
    ("crawler", "es"): {"mean": 600, "p90": 1200, "max": 3520, "solved": 1.0},
    ("crawler", "cmaes"): {"mean": 800},
    ("xor", "es"): {"mean": 800, "solved": 1.0},
    ("dpole", "es"): {"mean": 895, "solved": 1.0},
    ("dpole-nv", "es"): {"mean": 6061, "solved": 1.0},
}

#: Fields that only one strategy reads (an ablation row changing them is left out for the
#: other).
ONLY = {
    "cmaes_runs": "cmaes",
    "cmaes_popsize": "cmaes",
    "cmaes_sigma0": "cmaes",
    "mu": "es",
    "lam": "es",
    "recombination": "es",
    "sigma0": "es",
    "eps0": "es",
}


def _parse_value(text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _seed_range(text: str) -> list[int]:
    first, sep, last = text.partition("-")
    try:
        a = int(first)
        b = int(last) if sep else a
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seeds A-B but got {text!r}") from None
    if a < 0 or b < a:
        raise argparse.ArgumentTypeError(f"expected seeds A-B with 0 <= A <= B but got {text!r}")
    return list(range(a, b + 1))


def one_run(
    task_name: str, config: EvolutionConfig, seed: int, options: dict | None = None
) -> tuple[bool, int, int, int, float]:
    """One seeded run of the task ``make_task(task_name, **options)``: (solved,
    interactions, size of the best, its hidden neurons, seconds)."""
    t0 = time.perf_counter()
    r = evolve(make_task(task_name, **(options or {})), config, seed=seed)
    neurons = sum(1 for g in r.best.genes if type(g) is Neuron)
    hidden = neurons - r.best.n_outputs
    return r.solved, r.interactions, len(r.best), hidden, time.perf_counter() - t0


def bench(task_name, config, seeds, workers, options=None):
    t0 = time.perf_counter()
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            futures = [pool.submit(one_run, task_name, config, s, options) for s in seeds]
            rows = [f.result() for f in futures]
    else:
        rows = [one_run(task_name, config, s, options) for s in seeds]
    wall = time.perf_counter() - t0
    solved = np.array([r[0] for r in rows])
    trials = np.array([r[1] for r in rows], dtype=float)
    sizes = np.array([r[2] for r in rows], dtype=float)
    hidden = np.array([r[3] for r in rows], dtype=float)
    return solved, trials, sizes, hidden, wall


def figures(solved: np.ndarray, trials: np.ndarray) -> dict[str, float]:
    """The figures of a set of runs that the targets judge."""
    return {
        "solved": float(solved.mean()),
        "mean": float(trials.mean()),
        "median": float(np.median(trials)),
        "p90": float(np.quantile(trials, 0.9)),
        "max": float(trials.max()),
    }


def verdict(task_name: str, strategy: str, fig: dict[str, float]) -> str:
    """The targets of (task, strategy) with pass or fail, e.g. ``mean<=600 PASS``."""
    parts = []
    for name, bound in TARGETS.get((task_name, strategy), {}).items():
        if name == "solved":
            ok = fig[name] >= bound
            parts.append(
                f"solved {'all' if bound == 1 else f'>={bound:.0%}'} {'PASS' if ok else 'FAIL'}"
            )
        else:
            ok = fig[name] <= bound
            parts.append(f"{name}<={bound:,.0f} {'PASS' if ok else 'FAIL'}")
    return ", ".join(parts) if parts else "no targets"


def departures(config: EvolutionConfig, strategy: str) -> list[tuple[str, object, object]]:
    """Fields where ``config`` differs from the thesis preset and the strategy reads them:
    (field, config's value, the thesis' value)."""
    thesis = EvolutionConfig.preset("thesis", strategy=strategy).to_dict()
    ours = config.to_dict()
    return [
        (k, ours[k], thesis[k])
        for k in PRESETS["thesis"]
        if ours[k] != thesis[k] and ONLY.get(k, strategy) == strategy
    ]


def _label(value) -> str:
    if isinstance(value, (dict, tuple, list)):
        return "thesis"  # operation_weights: the thesis' three operations
    return json.dumps(value) if not isinstance(value, str) else value


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--task", choices=("crawler", "xor", "dpole", "dpole-nv", "both"), default="both"
    )
    p.add_argument("--strategy", choices=("es", "cmaes", "both"), default="es")
    p.add_argument("--seeds", type=_seed_range, metavar="A-B", help="the seeds A..B")
    p.add_argument("--runs", type=int, default=50, help="without --seeds: this many seeds")
    p.add_argument("--first-seed", type=int, default=0, help="without --seeds: the first")
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    p.add_argument("--preset", choices=tuple(PRESETS), default="default")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="override an EvolutionConfig field (JSON value)",
    )
    p.add_argument(
        "--task-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an option of make_task (JSON value), e.g. delta_max=5 or theta0=[60,100]",
    )
    p.add_argument(
        "--ablation",
        action="store_true",
        help="also the configuration with each departure from the thesis undone, one a row",
    )
    p.add_argument("--quiet-runs", action="store_true", help="do not list unsolved seeds")
    args = p.parse_args(argv)
    overrides = {}
    for item in args.set:
        key, _, value = item.partition("=")
        overrides[key] = _parse_value(value)
    options = {}
    for item in args.task_option:
        key, _, value = item.partition("=")
        options[key] = _parse_value(value)
    tasks = ("crawler", "xor") if args.task == "both" else (args.task,)
    strategies = ("es", "cmaes") if args.strategy == "both" else (args.strategy,)
    seeds = args.seeds or list(range(args.first_seed, args.first_seed + args.runs))
    print(
        f"seeds {seeds[0]}..{seeds[-1]} ({len(seeds)} runs), {args.workers} worker(s), "
        f"preset {args.preset}, overrides {overrides}"
        + (f", task options {options}" if options else "")
    )
    header = (
        f"{'task':8} {'strategy':8} {'config':34} {'solved':>7} {'mean':>7} {'median':>7} "
        f"{'p90':>7} {'max':>7} {'size':>5} {'hidden':>6} {'wall s':>7}  "
    )
    print(header + ("Δmean" if args.ablation else "targets; ratios of the mean"))
    for task_name in tasks:
        for strategy in strategies:
            budget = {"budget": BUDGETS[task_name]} if task_name in BUDGETS else {}
            base = EvolutionConfig.preset(
                args.preset, **{"strategy": strategy, **budget, **overrides}
            )
            rows = [(args.preset if not overrides else "given", base)]
            if args.ablation:
                for name, _, theirs in departures(base, strategy):
                    rows.append((f"{name}={_label(theirs)}", base.replace(**{name: theirs})))
                rows.append(("thesis", EvolutionConfig.preset("thesis", strategy=strategy)))
            first_mean = None
            for label, config in rows:
                solved, trials, sizes, hidden, wall = bench(
                    task_name, config, seeds, args.workers, options
                )
                fig = figures(solved, trials)
                line = (
                    f"{task_name:8} {strategy:8} {label[:34]:34} "
                    f"{solved.sum():>3}/{len(solved):<3} {fig['mean']:7.0f} "
                    f"{fig['median']:7.0f} {fig['p90']:7.0f} {fig['max']:7.0f} "
                    f"{sizes.mean():5.1f} {hidden.mean():6.2f} {wall:7.1f}  "
                )
                if args.ablation:
                    if first_mean is None:
                        first_mean = fig["mean"]
                        line += f"(base) {verdict(task_name, strategy, fig)}"
                    else:
                        line += f"{fig['mean'] - first_mean:+.0f}"
                else:
                    ratios = ", ".join(
                        f"{fig['mean'] / v:.2f}× {k} ({v})" for k, v in PUBLISHED[task_name]
                    )
                    # the targets are the default task's, not a variant's
                    judged = "a variant" if options else verdict(task_name, strategy, fig)
                    line += f"{judged}; {ratios}"
                print(line, flush=True)
                if not args.quiet_runs and not solved.all():
                    bad = [s for s, ok in zip(seeds, solved, strict=True) if not ok]
                    print(f"  unsolved seeds: {bad}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
