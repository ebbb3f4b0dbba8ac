"""The results page: ``docs/results.md`` with its plots and figure 9, generated from the
measurements; and the raw measurements as JSON text."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from eantlang.tasks.registry import make_task

from . import DOCS, METHODS, PUBLISHED, ROOT, VARIANTS, XOR_METHODS
from .statistics import best_at, select, stats

__all__ = ["dump", "figure9", "write_docs"]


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
        sel = select(rows, task, variant, key)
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
            sel = select(rows, task, "default", key)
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
            sel = select(rows, "crawler", "default", key)
            if not sel:
                continue
            curves = np.array([best_at(r["curve"], grid) for r in sel])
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


def _controllers(rows: list[dict], key: str) -> list[str]:
    sel = [r for r in select(rows, "crawler", "default", key) if "size" in r["info"]]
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
    from eantlang.language.parser import loads
    from eantlang.language.printer import dumps
    from eantlang.pictures.draw import topology
    from eantlang.tasks.crawler import CrawlerParams, Trial, plot_waveforms, run_trial

    facts: dict[str, str] = {}
    (initial,) = loads((ROOT / "examples" / "crawler_initial.eant").read_text())
    sel = [r for r in select(rows, "crawler", "default", "eant") if r["solved"]]
    sel = sel or select(rows, "crawler", "default", "eant")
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
        "- **CMA-ES, fixed net 9(a)** (`bench/baselines/cmaes_fixed.py`): the project's "
        "CMA-ES on the six input weights of the initial structure, population "
        "4 + ⌊3 ln 6⌋ = 9, σ0 = 1, start N(0, 2²), restarted from fresh weights when it "
        "stops; every candidate is a trial.",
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
        "Total CPU-side wall time of all runs of each method (the crawler, its variants and "
        "XOR; the double pole's run times are in its tables above), "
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


def dump(data: dict) -> str:
    """The raw measurements as JSON text: the header indented, one line per run."""
    head = {k: v for k, v in data.items() if k != "rows"}
    text = json.dumps(head, indent=1)[:-2]
    rows = ",\n".join(json.dumps(r, separators=(",", ":")) for r in data["rows"])
    return f'{text},\n "rows": [\n{rows}\n ]\n}}\n'
