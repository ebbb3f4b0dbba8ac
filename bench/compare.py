"""Reproduce the seed paper's crawler result and compare EANT side by side with baselines.

Kassahun & Sommer, section 3: EANT learned the crawling robot's forward motion in 3,520
interactions on average over 50 runs, GA-IS (Tsuchiya et al.) in 10,000.  This benchmark
measures, on the same task with the same counting (``shared/spec/crawler.md``: one trial of
N = 50 steps is one interaction; learned when a trial reaches 0.8 v*), every method of
``bench/baselines`` beside EANT and EANT2 as built here:

    .venv/bin/python bench/compare.py --runs 50 --workers 2 --write-docs   # the results page
    .venv/bin/python bench/compare.py --runs 5 --json                      # a quick table
    .venv/bin/python bench/compare.py --quick                              # smoke test
    .venv/bin/python bench/compare.py --task dpole-nv --runs 50            # double pole

Per method: N seeded runs (seeds 0..N-1) with a budget of ``--budget`` trials; reported are
the mean, median and 90th percentile of trials to learn — **an unsolved run counts its whole
budget** — and the number of runs solved.  Then XOR (EANT, EANT2, neat-python; evaluations
to solve) and the generalisation check: the same comparison with fewer runs on task
variants (δmax 5° and 15°, start pose θ0 = (60°, 100°)).

``--json`` prints ``{"method": {"mean", "median", "p90", "solved", "runs"}, ...}`` for the
default crawler.  ``--write-docs`` also writes the raw measurements to
``bench/results/compare.json`` and generates ``docs/results.md`` with its plots in
``docs/results/``; ``--from-json FILE`` regenerates the page from saved measurements.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import shlex
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.baselines import RunRecord  # noqa: E402
from eantlang.tasks.registry import make_task  # noqa: E402

#: The paper's figures (seed paper section 3; thesis §5.4.1 for XOR).
PUBLISHED = {
    "crawler": (("EANT (paper, 50 runs)", 3520), ("GA-IS (Tsuchiya et al., as cited)", 10000)),
    "xor": (("EANT (thesis, 100 runs)", 1234), ("NEAT (as cited in the thesis)", 4755)),
}

#: Crawler methods, in table order: key -> label.
METHODS = {
    "eant": "EANT (ES)",
    "eant2": "EANT2 (CMA-ES)",
    "cmaes": "CMA-ES, fixed net 9(a)",
    "neat": "neat-python",
    "ga-is": "GA-IS policy + plain GA",
    "random": "random search, net 9(a)",
}
XOR_METHODS = {"eant": "EANT (ES)", "eant2": "EANT2 (CMA-ES)", "neat": "neat-python"}

#: Task variants of the generalisation check (make_task options of the crawler).
VARIANTS: dict[str, dict[str, Any]] = {
    "default": {},
    "delta_max=5": {"delta_max": 5.0},
    "delta_max=15": {"delta_max": 15.0},
    "theta0=(60,100)": {"theta0": (60.0, 100.0)},
}

DOCS = ROOT / "docs"
FIGURES = DOCS / "results"
RAW = ROOT / "bench" / "results" / "compare.json"


# -- one run -----------------------------------------------------------------------------


def _genome_facts(text: str) -> dict[str, Any]:
    """Size, hidden neurons and jumpers of a genome given as eantlang text."""
    from eantlang.model import Bias, ForwardJumper, Neuron, RecurrentJumper
    from eantlang.parser import loads

    (g,) = loads(text)
    neurons = sum(1 for x in g.genes if type(x) is Neuron)
    return {
        "size": len(g),
        "neurons": neurons,
        "hidden": neurons - g.n_outputs,
        "recurrent": sum(1 for x in g.genes if type(x) is RecurrentJumper),
        "forward": sum(1 for x in g.genes if type(x) is ForwardJumper),
        "bias": sum(1 for x in g.genes if type(x) is Bias),
    }


def _eant(task_name: str, options: dict[str, Any], strategy: str, seed: int, budget: int):
    from eantlang.evolution import EvolutionConfig, evolve
    from eantlang.printer import dumps

    task = make_task(task_name, **options)
    r = evolve(task, EvolutionConfig(strategy=strategy, budget=budget), seed=seed)
    text = dumps([r.best])
    return RunRecord(
        "EANT2" if strategy == "cmaes" else "EANT",
        seed,
        r.solved,
        r.interactions if r.solved else budget,
        r.best_fitness,
        [(h.interactions, h.best_fitness) for h in r.history],
        {"genome": text, "generations": r.generations, **_genome_facts(text)},
    )


def run_job(task_name: str, variant: str, method: str, seed: int, budget: int) -> dict:
    """One seeded run of ``method`` on a task variant, as a JSON-able dict (with its wall
    time).  A module-level function, so that a process pool can run it."""
    from bench.baselines import cmaes_fixed, ga_is, neat_crawler, random_search

    t0 = time.perf_counter()
    options = VARIANTS[variant] if task_name == "crawler" else {}
    if method in ("eant", "eant2"):
        rec = _eant(task_name, options, "cmaes" if method == "eant2" else "es", seed, budget)
    elif task_name == "xor":
        if method != "neat":
            raise ValueError(f"no XOR run for method {method!r}")
        rec = neat_crawler.run_xor(seed, budget)
    else:
        task = make_task("crawler", **options)
        runner: dict[str, Callable[..., RunRecord]] = {
            "cmaes": cmaes_fixed.run,
            "neat": neat_crawler.run,
            "ga-is": ga_is.run,
            "random": random_search.run,
        }
        rec = runner[method](task, seed, budget)
    out = rec.to_json()
    out.update(task=task_name, variant=variant, key=method, budget=budget)
    out["wall_s"] = round(time.perf_counter() - t0, 3)
    return out


# -- statistics --------------------------------------------------------------------------


def stats(rows: list[dict]) -> dict[str, Any]:
    """mean / median / p90 of trials to learn (unsolved: the whole budget), runs solved."""
    trials = np.array([r["trials"] if r["solved"] else r["budget"] for r in rows], dtype=float)
    return {
        "mean": round(float(trials.mean()), 1),
        "median": float(np.median(trials)),
        "p90": float(np.quantile(trials, 0.9)),
        "solved": int(sum(r["solved"] for r in rows)),
        "runs": len(rows),
    }


def _select(rows: list[dict], task: str, variant: str, method: str) -> list[dict]:
    return [r for r in rows if r["task"] == task and r["variant"] == variant and r["key"] == method]


def table(rows: list[dict], task: str = "crawler", variant: str = "default") -> dict[str, dict]:
    """The ``--json`` table: method label -> stats, for one task variant."""
    names = METHODS if task == "crawler" else XOR_METHODS
    out = {}
    for key, label in names.items():
        sel = _select(rows, task, variant, key)
        if sel:
            out[label] = stats(sel)
    return out


# -- measuring ---------------------------------------------------------------------------


def plan(args: argparse.Namespace) -> list[tuple[str, str, str, int, int]]:
    """Every job (task, variant, method, seed, budget) the options ask for."""
    jobs = []
    for method in args.methods:
        runs = args.runs_for.get(method, args.runs)
        jobs += [("crawler", "default", method, s, args.budget) for s in range(runs)]
    if args.xor_runs:
        for method in XOR_METHODS:
            if method in args.methods:
                jobs += [
                    ("xor", "default", method, s, args.xor_budget) for s in range(args.xor_runs)
                ]
    if args.variant_runs:
        for variant in VARIANTS:
            if variant == "default":
                continue
            for method in args.methods:
                jobs += [
                    ("crawler", variant, method, s, args.budget) for s in range(args.variant_runs)
                ]
    return jobs


def measure(jobs, workers: int, progress: bool = True) -> tuple[list[dict], float]:
    """Run the jobs (in a process pool for ``workers`` > 1); the rows in job order."""
    t0 = time.perf_counter()
    rows: list[dict] = []
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            futures = [pool.submit(run_job, *job) for job in jobs]
            for i, f in enumerate(futures):
                rows.append(f.result())
                if progress:
                    _progress(i + 1, len(jobs), rows[-1], t0)
    else:
        for i, job in enumerate(jobs):
            rows.append(run_job(*job))
            if progress:
                _progress(i + 1, len(jobs), rows[-1], t0)
    return rows, time.perf_counter() - t0


def _progress(done: int, total: int, row: dict, t0: float) -> None:
    print(
        f"[{done}/{total} {time.perf_counter() - t0:6.0f}s] {row['task']} {row['variant']} "
        f"{row['key']} seed {row['seed']}: {'solved' if row['solved'] else 'unsolved'} "
        f"{row['trials']} ({row['wall_s']:.1f}s)",
        file=sys.stderr,
        flush=True,
    )


def machine() -> dict[str, str]:
    """The machine and software of the measurement."""
    from importlib.metadata import PackageNotFoundError, version

    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for pkg in ("eantlang", "numpy", "cma", "neat-python", "matplotlib", "graphviz"):
        try:
            versions[pkg] = version(pkg)
        except PackageNotFoundError:
            versions[pkg] = "not installed"
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=False,
        ).stdout.strip()
    except OSError:
        commit = ""
    return {
        "nproc": str(os.cpu_count()),
        "cpu": cpu,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "packages": ", ".join(f"{k} {v}" for k, v in versions.items()),
        "commit": commit or "unknown",
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
    }


# -- the page ----------------------------------------------------------------------------


def _fmt(x: float) -> str:
    return f"{x:,.0f}"


def _stats_table(rows: list[dict], task: str, variant: str, published: bool) -> list[str]:
    names = METHODS if task == "crawler" else XOR_METHODS
    head = "| method | runs | solved | mean | median | p90 | mean wall s |"
    lines = [head, "|---|---:|---:|---:|---:|---:|---:|"]
    if published:
        for label, value in PUBLISHED[task]:
            lines.append(f"| {label} | | | {_fmt(value)} | | | |")
    for key, label in names.items():
        sel = _select(rows, task, variant, key)
        if not sel:
            continue
        s = stats(sel)
        wall = np.mean([r["wall_s"] for r in sel])
        lines.append(
            f"| **{label}** (measured) | {s['runs']} | {s['solved']} | {_fmt(s['mean'])} | "
            f"{_fmt(s['median'])} | {_fmt(s['p90'])} | {wall:.2f} |"
        )
    return lines


def _ecdf_plot(rows: list[dict], path: Path, task: str = "crawler") -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    names = METHODS if task == "crawler" else XOR_METHODS
    fig, ax = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
    try:
        for key, label in names.items():
            sel = _select(rows, task, "default", key)
            if not sel:
                continue
            solved = np.sort([r["trials"] for r in sel if r["solved"]])
            budget = sel[0]["budget"]
            x = np.concatenate([[1], solved, [budget]])
            y = np.concatenate([[0], np.arange(1, len(solved) + 1), [len(solved)]]) / len(sel)
            ax.step(x, y, where="post", label=f"{label} ({len(solved)}/{len(sel)})")
        if task == "crawler":
            for label, value in PUBLISHED[task]:
                ax.axvline(value, color="0.5", ls=":", lw=1)
                ax.text(value, 1.01, label.split(" (")[0], fontsize=7, ha="center", color="0.3")
        ax.set_xscale("log")
        ax.set_xlim(left=30)
        ax.set_xlabel("trials (interactions)" if task == "crawler" else "evaluations")
        ax.set_ylabel("fraction of runs solved")
        ax.set_ylim(0, 1.06)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
        fig.savefig(path, dpi=100)
    finally:
        plt.close(fig)


def _curves_plot(rows: list[dict], path: Path, target: float, budget: int) -> None:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    grid = np.unique(np.geomspace(10, budget, 120).astype(int))
    fig, ax = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
    try:
        for key, label in METHODS.items():
            sel = _select(rows, "crawler", "default", key)
            if not sel:
                continue
            curves = np.array([_best_at(r["curve"], grid) for r in sel])
            # A run with no record yet counts as worse than any: the median is drawn from
            # where half of the runs have a record, the quartile band from where 75% do.
            curves = np.where(np.isnan(curves), -np.inf, curves)
            with np.errstate(invalid="ignore"):  # -inf - -inf between two unrecorded runs
                lo, med, hi = np.quantile(curves, [0.25, 0.5, 0.75], axis=0)
            lo, med, hi = (np.where(np.isfinite(a), a, np.nan) for a in (lo, med, hi))
            (line,) = ax.plot(grid, med, label=label)
            ax.fill_between(grid, lo, hi, color=line.get_color(), alpha=0.15)
        ax.axhline(target, color="k", ls="--", lw=1, label="target 0.8 v*")
        ax.set_xscale("log")
        ax.set_xlabel("trials (interactions)")
        ax.set_ylabel("best fitness so far (cm/step)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
        fig.savefig(path, dpi=100)
    finally:
        plt.close(fig)


def _best_at(curve: list, grid: np.ndarray) -> np.ndarray:
    """Best fitness found by each interaction count of ``grid`` (NaN before the first
    record; a run that stopped solved keeps its last value)."""
    if not curve:
        return np.full(len(grid), np.nan)
    n = np.array([c[0] for c in curve], dtype=float)
    f = np.array([np.nan if c[1] is None else c[1] for c in curve], dtype=float)
    f = np.fmax.accumulate(np.where(np.isnan(f), -np.inf, f))
    idx = np.searchsorted(n, grid, side="right") - 1
    out = np.where(idx >= 0, f[np.clip(idx, 0, None)], np.nan)
    return np.where(np.isinf(out), np.nan, out)


def _controllers(rows: list[dict], key: str) -> list[str]:
    sel = [r for r in _select(rows, "crawler", "default", key) if "size" in r["info"]]
    if not sel:
        return []
    lines = [
        "| of the best controllers | mean | min | max |",
        "|---|---:|---:|---:|",
    ]
    for field, what in (
        ("size", "genes"),
        ("hidden", "hidden neurons"),
        ("recurrent", "recurrent jumpers"),
        ("forward", "forward jumpers"),
        ("bias", "bias genes"),
    ):
        v = np.array([r["info"][field] for r in sel], dtype=float)
        lines.append(f"| {what} | {v.mean():.2f} | {v.min():.0f} | {v.max():.0f} |")
    with_rec = sum(1 for r in sel if r["info"]["recurrent"] > 0)
    with_hid = sum(1 for r in sel if r["info"]["hidden"] > 0)
    lines += [
        "",
        f"{with_hid} of {len(sel)} runs ended with at least one hidden neuron, {with_rec} with "
        "at least one recurrent jumper.",
    ]
    return lines


def figure9(rows: list[dict], figures: Path) -> dict[str, str]:
    """Draw figure 9: (a) the initial structure, (b) the best EANT controller, (c) its
    waveforms over the first 20 steps.  Returns facts for the page."""
    from eantlang.draw import topology
    from eantlang.parser import loads
    from eantlang.printer import dumps
    from eantlang.tasks.crawler import CrawlerParams, Trial, plot_waveforms, run_trial

    facts: dict[str, str] = {}
    (initial,) = loads((ROOT / "examples" / "crawler_initial.eant").read_text())
    sel = [r for r in _select(rows, "crawler", "default", "eant") if r["solved"]]
    sel = sel or _select(rows, "crawler", "default", "eant")
    if not sel:
        return facts
    best = max(sel, key=lambda r: (r["best_fitness"] or -math.inf, -r["seed"]))
    (genome,) = loads(best["info"]["genome"])
    trial = run_trial(genome, CrawlerParams())
    k = 21  # t = 0..20, the paper's "first 20 time steps"
    head = Trial(trial.fitness, trial.theta1[:k], trial.theta2[:k], trial.touch[:k],
                 trial.x0[:k], trial.y0[:k])  # fmt: skip
    plot_waveforms(head, figures / "fig9c_waveforms.png", title="Best EANT controller")
    for name, g in (("fig9a_initial.svg", initial), ("fig9b_best.svg", genome)):
        try:
            svg = topology(g).pipe(format="svg")
            (figures / name).write_bytes(svg if isinstance(svg, bytes) else svg.encode())
            facts[name] = name
        except Exception as exc:  # graphviz's ExecutableNotFound and others
            facts[name] = f"(not drawn: {type(exc).__name__})"
    facts.update(
        seed=str(best["seed"]),
        trials=str(best["trials"]),
        fitness=f"{float(trial.fitness):.4f}",
        genome=dumps([genome]).strip(),
        initial=dumps([initial]).strip(),
    )
    return facts


def write_docs(data: dict, docs: Path = DOCS) -> Path:
    """Generate ``docs/results.md`` and its figures from the measurements ``data``."""
    from eantlang.tasks.crawler import CrawlerParams, optimal_velocity

    figures = docs / "results"
    figures.mkdir(parents=True, exist_ok=True)
    rows = data["rows"]
    budget = data["options"]["budget"]
    v_star = optimal_velocity(CrawlerParams())
    _ecdf_plot(rows, figures / "ecdf_crawler.png")
    _curves_plot(rows, figures / "fitness_crawler.png", 0.8 * v_star, budget)
    if any(r["task"] == "xor" for r in rows):
        _ecdf_plot(rows, figures / "ecdf_xor.png", task="xor")
    fig9 = figure9(rows, figures)
    m = data["machine"]
    runs_note = ""
    if data["options"].get("runs_for"):
        runs_note = (
            " Fewer runs for the slowest methods to keep the measurement short: "
            + ", ".join(f"{METHODS[k]} {v}" for k, v in data["options"]["runs_for"].items())
            + "."
        )
    wall = {}
    for r in rows:
        wall[r["key"]] = wall.get(r["key"], 0.0) + r["wall_s"]
    out: list[str] = [
        "# Results: the paper reproduced, side by side",
        "",
        "<!-- GENERATED by bench/compare.py from bench/results/compare.json; do not edit. -->",
        "",
        "The seed paper (Kassahun & Sommer, section 3) reports that EANT learned the crawling "
        "robot's forward motion in 3,520 interactions on average over 50 runs, against 10,000 "
        "for GA-IS (Tsuchiya et al.). This page is generated by one command from measurements "
        "of EANT as built here and of the methods a reader might pick instead, all on the same "
        "task with the same counting: one interaction is one trial of N = 50 steps "
        f"([crawler.md](crawler.md)); the task counts as learned when a trial reaches "
        f"0.8 · v* = {0.8 * v_star:.4f} cm/step (v* = {v_star:.4f}). Every method gets the "
        f"same budget of {budget:,} trials per run; **an unsolved run counts its whole "
        "budget** in the mean, median and 90th percentile (p90).",
        "",
        "```sh",
        data["command"],
        "```",
        "",
        f"Measured {m['date']} on {m['nproc']} × {m['cpu']} (shared with other work), Python "
        f"{m['python']}, {m['packages']}; commit {m['commit']}; {data['wall_s'] / 60:.1f} "
        f"minutes with {data['options']['workers']} worker process(es). Seeds 0..N−1 for "
        f"every method.{runs_note}",
        "",
        "## The crawler: trials to learn",
        "",
        *_stats_table(rows, "crawler", "default", True),
        "",
        "The first two rows are the published figures (means only); the others are measured "
        "here. The engine's configuration is `EvolutionConfig()` with its defaults "
        '(`strategy="cmaes"` for EANT2); see [evolution.md](evolution.md).',
        "",
        "![ECDF of trials to learn](results/ecdf_crawler.png)",
        "",
        "The distribution of trials to learn: for each method, the fraction of its runs that "
        "had learned the task by a given number of trials (log scale; a curve that stays "
        "below 1 has unsolved runs).",
        "",
        "![Best fitness against interactions](results/fitness_crawler.png)",
        "",
        "Best fitness found so far against interactions: the median over the runs, with the "
        "band between the quartiles (a run counts as below every value until its first "
        "record, so a curve starts where half of its runs have one). EANT's curve comes "
        "from the engine's history (one point per exploration generation), the baselines' "
        "from their own logs (one point per batch or generation). A run that learned the "
        "task stops and keeps its last value.",
        "",
        "## The methods",
        "",
        '- **EANT (ES)**, **EANT2 (CMA-ES)**: `eantlang.evolution.evolve(make_task("crawler"), '
        "EvolutionConfig(strategy=...))`, from copies of the minimal structure of figure 9(a).",
        "- **CMA-ES, fixed net 9(a)** (`bench/baselines/cmaes_fixed.py`): the `cma` package "
        "on the six input weights of the initial structure, population 4 + ⌊3 ln 6⌋ = 9, "
        "σ0 = 1, start N(0, 2²), restarted from fresh weights when `cma` stops; every "
        "candidate is a trial.",
        "- **neat-python** (`bench/baselines/neat_crawler.py`, `neat_crawler.cfg`): NEAT with "
        "3 inputs and 2 tanh outputs (δ = δmax · clip(o, −1, 1)), recurrent connections "
        "allowed, population 25; every genome evaluated is a trial. The configuration file "
        "documents each setting.",
        "- **GA-IS policy + plain GA** (`bench/baselines/ga_is.py`): the policy of Tsuchiya "
        "et al. as the seed paper describes it — features F = [x1, x2, x3, 1−x1, 1−x2, 1−x3, "
        "1], Gaussian actions with mean sigmoid(Σ θk,i xk) and standard deviation "
        "sigmoid(θ7,i) + 0.1, resampled outside [0, 1], 14 parameters; an action a maps to "
        "δ = δmax · (2a − 1). Trained by a plain GA (population 20, 2 elites re-evaluated "
        "every generation, tournaments of 3, uniform crossover with probability 0.5, "
        "Gaussian mutation σ = 0.5). **The importance sampling of GA-IS is not reproduced**: "
        "every fitness is one fresh trial, so this row measures the policy class under a "
        "plain GA, not GA-IS itself. The policy is stochastic: a run stops at its first "
        "trial reaching the target, which may be a lucky one.",
        "- **random search, net 9(a)** (`bench/baselines/random_search.py`): each trial draws "
        "the six input weights of the initial structure from N(0, 2²).",
        "",
        "The baselines' settings were tuned on seeds 1000..1007, not on the reported ones "
        "(`python -m bench.baselines.tune --method cmaes|neat|ga-is`; the modules' docstrings "
        "and the configuration file give the grid and its results). The engine's defaults "
        "are tuned by `bench/evolve.py`, also on other seeds.",
        "",
        "## Figure 9 reproduced",
        "",
    ]
    if fig9:
        a, b = fig9["fig9a_initial.svg"], fig9["fig9b_best.svg"]
        out += [
            "**(a) The initial structure** (`examples/crawler_initial.eant`): two output "
            "neurons, one per joint, each reading the three inputs.",
            "",
            f"![Figure 9(a)](results/{a})" if a.endswith(".svg") else a,
            "",
            "```",
            fig9["initial"],
            "```",
            "",
            f"**(b) The best controller found** by EANT over the runs above (the run of seed "
            f"{fig9['seed']}, learned after {int(fig9['trials']):,} trials; its trial's "
            f"fitness {fig9['fitness']} cm/step, {float(fig9['fitness']) / v_star:.1%} of "
            "v*):",
            "",
            f"![Figure 9(b)](results/{b})" if b.endswith(".svg") else b,
            "",
            "```",
            fig9["genome"],
            "```",
            "",
            "**(c) Its waveforms**: the joint angles and the touch sensor over the first 20 "
            "time steps.",
            "",
            "![Figure 9(c)](results/fig9c_waveforms.png)",
            "",
        ]
    out += [
        "## What the evolved controllers look like",
        "",
        "The paper notes that the best controller is more complex than the initial "
        "structure. Over the runs above, the controller each run ended with (the first that "
        "reached the target, else its best):",
        "",
        "**EANT (ES)**",
        "",
        *_controllers(rows, "eant"),
        "",
        "**EANT2 (CMA-ES)**",
        "",
        *_controllers(rows, "eant2"),
        "",
    ]
    if any(r["task"] == "xor" for r in rows):
        xb = next(r["budget"] for r in rows if r["task"] == "xor")
        out += [
            "## XOR: evaluations to solve",
            "",
            "Kassahun's thesis (§5.4.1) compares EANT with NEAT on XOR. One evaluation is one "
            "network shown the four patterns; solved when every output lies on the right side "
            "of 0.5 (`eantlang.tasks.xor`). Budget "
            f"{xb:,} evaluations; an unsolved run counts it whole. neat-python runs its "
            "own XOR example configuration (`bench/baselines/neat_xor.cfg`).",
            "",
            *_stats_table(rows, "xor", "default", True),
            "",
            "![ECDF of XOR evaluations](results/ecdf_xor.png)",
            "",
        ]
    variants = [v for v in VARIANTS if v != "default" and any(r["variant"] == v for r in rows)]
    if variants:
        out += [
            "## Generalisation: other task variants",
            "",
            "The same comparison with fewer runs on variants of the task, to check that the "
            "defaults are not tuned to one configuration. Each variant has its own optimum v* "
            "and target 0.8 v*.",
            "",
        ]
        for v in variants:
            params = make_task("crawler", **VARIANTS[v]).params
            vs = optimal_velocity(params)
            out += [
                f"### {v}",
                "",
                f"v* = {vs:.4f} cm/step, target {0.8 * vs:.4f}.",
                "",
                *_stats_table(rows, "crawler", v, False),
                "",
            ]
    for name in ("dpole", "dpole-nv"):
        # The double pole's tables, measured by bench/dpole.py (docs/dpole.md explains them).
        part = ROOT / "bench" / "results" / f"{name}.md"
        if part.exists():
            out += [
                f"## Double pole balancing: `{name}`",
                "",
                part.read_text(encoding="utf-8").strip(),
                "",
                f"![Evaluations of each method on {name}](results/{name}_evaluations.png)",
                "",
                "Task, counting and set-ups: [Double pole](dpole.md).",
                "",
            ]
    out += [
        "## Time per method",
        "",
        "Total CPU-side wall time of all runs of each method (every task and variant), "
        "summed over the worker processes:",
        "",
        "| method | seconds |",
        "|---|---:|",
        *[f"| {METHODS.get(k, k)} | {s:.0f} |" for k, s in wall.items()],
        "",
        "The raw measurements, one record per run with its curve and final controller, are "
        "in `bench/results/compare.json`.",
        "",
    ]
    page = docs / "results.md"
    page.write_text("\n".join(out), encoding="utf-8")
    return page


# -- the command -------------------------------------------------------------------------


def dump(data: dict) -> str:
    """The raw measurements as JSON text: the header indented, one line per run."""
    head = {k: v for k, v in data.items() if k != "rows"}
    text = json.dumps(head, indent=1)[:-2]
    rows = ",\n".join(json.dumps(r, separators=(",", ":")) for r in data["rows"])
    return f'{text},\n "rows": [\n{rows}\n ]\n}}\n'


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=50, help="seeded runs per crawler method")
    p.add_argument("--budget", type=int, default=10_000, help="trials per run")
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    p.add_argument(
        "--methods",
        nargs="+",
        choices=tuple(METHODS),
        default=list(METHODS),
        help="crawler methods (default: all)",
    )
    p.add_argument(
        "--runs-for",
        action="append",
        default=[],
        metavar="METHOD=N",
        help="fewer runs for one method (e.g. ga-is=20)",
    )
    p.add_argument("--xor-runs", type=int, default=None, help="XOR runs (default: --runs)")
    p.add_argument("--xor-budget", type=int, default=50_000, help="XOR evaluations per run")
    p.add_argument(
        "--variant-runs", type=int, default=None, help="runs per variant (default: runs/5)"
    )
    p.add_argument("--json", action="store_true", help="print the crawler table as JSON")
    p.add_argument("--write-docs", action="store_true", help="write docs/results.md + raw JSON")
    p.add_argument("--from-json", metavar="FILE", help="regenerate the page from saved data")
    p.add_argument("--quick", action="store_true", help="a smoke test: 2 runs, small budgets")
    args = p.parse_args(argv)
    if args.quick:
        args.runs, args.budget, args.xor_budget = 2, 600, 600
        args.xor_runs = 1 if args.xor_runs is None else args.xor_runs
        args.variant_runs = 1 if args.variant_runs is None else args.variant_runs
    if args.xor_runs is None:
        args.xor_runs = args.runs
    if args.variant_runs is None:
        args.variant_runs = max(1, args.runs // 5)
    runs_for = {}
    for item in args.runs_for:
        key, _, value = item.partition("=")
        if key not in METHODS or not value.isdigit():
            p.error(f"--runs-for expects METHOD=N with METHOD in {', '.join(METHODS)}: {item!r}")
        runs_for[key] = int(value)
    args.runs_for = runs_for
    for name in ("runs", "budget", "workers", "xor_budget"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be at least 1")
    return args


def main(argv: list[str] | None = None) -> int:
    given = sys.argv[1:] if argv is None else argv
    if any(a == "--task" or a.startswith("--task=") for a in given):
        # The double pole (--task dpole|dpole-nv) has its own methods and table.
        from bench.dpole import main as dpole_main

        return dpole_main(given)
    args = parse_args(argv)
    if args.from_json:
        data = json.loads(Path(args.from_json).read_text())
        print(write_docs(data))
        return 0
    command = "bench/compare.py " + shlex.join(sys.argv[1:] if argv is None else argv)
    rows, wall = measure(plan(args), args.workers, progress=not args.json)
    data = {
        "command": f".venv/bin/python {command}".strip(),
        "machine": machine(),
        "wall_s": round(wall, 1),
        "options": {
            "runs": args.runs,
            "budget": args.budget,
            "workers": args.workers,
            "methods": args.methods,
            "runs_for": args.runs_for,
            "xor_runs": args.xor_runs,
            "xor_budget": args.xor_budget,
            "variant_runs": args.variant_runs,
        },
        "rows": rows,
    }
    if args.json:
        print(json.dumps(table(rows), indent=2))
    else:
        for task, variant in [("crawler", "default"), ("xor", "default")] + [
            ("crawler", v) for v in VARIANTS if v != "default"
        ]:
            t = table(rows, task, variant)
            if not t:
                continue
            print(f"\n{task} {variant}: trials to learn (unsolved runs count the budget)")
            print(f"{'method':28} {'solved':>8} {'mean':>8} {'median':>8} {'p90':>8}")
            for label, s in t.items():
                print(
                    f"{label:28} {s['solved']:>3}/{s['runs']:<4} {s['mean']:8.0f} "
                    f"{s['median']:8.0f} {s['p90']:8.0f}"
                )
        print(f"\n{wall:.1f} s")
    if args.write_docs:
        RAW.parent.mkdir(parents=True, exist_ok=True)
        RAW.write_text(dump(data), encoding="utf-8")
        page = write_docs(data)
        if not args.json:
            print(f"wrote {RAW.relative_to(ROOT)} and {page.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
