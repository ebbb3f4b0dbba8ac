"""Double pole balancing side by side: EANT, EANT2, CMA-ES on a fixed net, neat-python.

The thesis' Table 5.1 (Kassahun, §5.4.2) compares EANT with CE, ESP, NEAT and CMA-ES on
double pole balancing with and without velocities; the task is specified in
``docs/dpole.md`` (evaluations counted up to the solving network, the tests
not).  This benchmark measures, on the one simulator of :mod:`eantlang.tasks.dpole`:

- EANT as ``eant evolve dpole`` runs it (``eant``: the task's own choices,
  ``Task.evolution_defaults``: EANT2 whose CMA-ES carries on from phase to phase, on the
  task's minimal network with a tanh output), the thesis' EANT (``thesis``: its
  self-adaptive ES, ``--preset thesis``), and the task's choices with a CMA-ES that starts
  afresh in every phase (``eant2``: ``--strategy cmaes`` with ``cmaes_carry`` false, EANT2
  as Siebel and Sommer run it);
- CMA-ES on Igel's fixed networks and neat-python (:mod:`bench.baselines.dpole`);

each over ``--runs`` seeded runs (seeds 0..N-1; tuning used seeds ≥ 1000 only): mean,
median and 90th percentile of evaluations (an unsolved run counts its budget), runs solved,
the solving champions' generalisation scores (of 625) and network sizes::

    .venv/bin/python bench/dpole.py --task dpole --runs 50 --workers 2 --write-docs
    .venv/bin/python bench/compare.py --task dpole-nv --runs 50   # the same, via compare.py

``--write-docs`` writes ``bench/results/<task>.json`` and the distribution plot
``docs/results/<task>_evaluations.png``; the tables go to stdout (markdown) and into
``bench/results/<task>.md`` (``docs/dpole.md`` quotes them).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

#: The thesis' Table 5.1: evaluations with / without velocities.
PUBLISHED = {
    "CE (Gruau et al.)": (34_000, 840_000),
    "ESP (Gomez & Miikkulainen)": (3_800, 169_466),
    "NEAT (Stanley & Miikkulainen)": (3_600, 33_184),
    "CMA-ES (Igel)": (895, 6_061),
    "EANT (Kassahun)": (1_580, 15_762),
}
METHODS = {
    "eant": "EANT, the task's default",
    "thesis": "EANT, the thesis' ES",
    "eant2": "EANT2, CMA-ES not carried",
    "cmaes": "CMA-ES, Igel's fixed net",
    "neat": "neat-python",
}


def run_one(method: str, task: str, seed: int, budget: int) -> dict[str, Any]:
    """One seeded run of ``method`` on ``task``; the facts of the run as a dict."""
    start = time.perf_counter()
    cpu = time.process_time()
    if method in ("eant", "thesis", "eant2"):
        from eantlang.evolution import EvolutionConfig, evolve
        from eantlang.model import Neuron
        from eantlang.tasks.registry import make_task

        t = make_task(task)
        if method == "thesis":  # the thesis' EANT, its self-adaptive ES
            config = EvolutionConfig.preset("thesis", budget=budget)
        elif method == "eant2":  # the task's choices, a fresh CMA-ES in every phase
            config = EvolutionConfig(budget=budget, strategy="cmaes", cmaes_carry=False)
        else:  # the task's own choices (eant evolve dpole)
            config = EvolutionConfig(budget=budget)
        r = evolve(t, config, seed=seed)
        test = r.test or {}
        row = {
            "method": method,
            "seed": seed,
            "solved": r.solved,
            "evaluations": r.interactions,
            "best_fitness": r.best_fitness,
            "generalization": test.get("generalization") if r.solved else None,
            "test_balanced": test.get("test_balanced"),
            "genes": len(r.best),
            "neurons": sum(1 for g in r.best.genes if type(g) is Neuron),
            # The champion itself, re-checked by tests/tasks/test_dpole_champions.py.
            "champion": str(r.best.replace(name=f"{method}_{seed}")) if r.solved else None,
        }
    else:
        from bench.baselines.dpole import run_cmaes, run_neat

        row = (run_cmaes if method == "cmaes" else run_neat)(task, seed, budget)
        if not row["solved"]:
            row["generalization"] = None
    row["task"] = task
    row["wall_s"] = round(time.perf_counter() - start, 3)
    # The run's own CPU time (this process): less dependent on the machine's load.
    row["cpu_s"] = round(time.process_time() - cpu, 3)
    return row


def stats(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean, median, p90 evaluations, solved runs, generalisation and sizes of some rows."""
    ev = np.array([r["evaluations"] for r in rows], dtype=float)
    gen = [r["generalization"] for r in rows if r["solved"] and r["generalization"] is not None]
    size = [r.get("genes", r.get("connections")) for r in rows if r["solved"]]
    # The runs' own CPU seconds (rows measured before they were recorded have none).
    cpu = [r["cpu_s"] for r in rows if "cpu_s" in r]
    return {
        "runs": len(rows),
        "solved": sum(r["solved"] for r in rows),
        "mean": float(ev.mean()),
        "median": float(np.median(ev)),
        "p90": float(np.percentile(ev, 90)),
        "generalization_mean": float(np.mean(gen)) if gen else None,
        "generalization_min": int(min(gen)) if gen else None,
        "size_mean": float(np.mean([s for s in size if s is not None])) if size else None,
        "wall_s": float(sum(r["wall_s"] for r in rows)),
        "cpu_runs": len(cpu),
        "cpu_mean": float(np.mean(cpu)) if cpu else None,
    }


def markdown(
    task: str, rows: list[dict[str, Any]], wall: float, command: str, load: str = ""
) -> str:
    """The results as markdown tables: measured rows, then the thesis' figures."""
    k = 0 if task == "dpole" else 1
    how = f"measured by `{command}` in {wall:.0f} s{load}."
    if load.startswith("; in parts"):
        how = f"tabulated by `{command}` from runs of {wall:.0f} s in all{load}."
    lines = [
        f"Task `{task}` ({'with' if k == 0 else 'without'} velocities), {how}",
        "",
        "| method | solved | mean | median | p90 | generalisation (mean, min of 625) | "
        "network size | run time (s) | CPU per run (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for method, label in METHODS.items():
        sel = [r for r in rows if r["method"] == method]
        if not sel:
            continue
        s = stats(sel)
        gen = (
            f"{s['generalization_mean']:.0f}, {s['generalization_min']}"
            if s["generalization_mean"] is not None
            else "–"
        )
        unit = "connections" if method == "neat" else "genes"
        size = f"{s['size_mean']:.1f} {unit}" if s["size_mean"] is not None else "–"
        cpu = "–" if s["cpu_mean"] is None else f"{s['cpu_mean']:,.1f}"
        if s["cpu_mean"] is not None and s["cpu_runs"] < s["runs"]:
            cpu += f" ({s['cpu_runs']} runs)"
        lines.append(
            f"| {label} | {s['solved']}/{s['runs']} | {s['mean']:,.0f} | {s['median']:,.0f} | "
            f"{s['p90']:,.0f} | {gen} | {size} | {s['wall_s']:,.0f} | {cpu} |"
        )
    # The thesis' figures beside the measured rows (published means only).
    for label, pair in PUBLISHED.items():
        lines.append(f"| *{label}, thesis Table 5.1* | – | {pair[k]:,} | – | – | – | – | – | – |")
    lines += [
        "",
        "Evaluations to solve (an unsolved run counts its budget); generalisation: the "
        "solving champions' scores of the 625 starts; run time: the runs' own wall time "
        "summed; CPU per run: the mean of the runs' own CPU time (of the runs that recorded "
        "it, when not all did).",
    ]
    return "\n".join(lines) + "\n"


def plot(task: str, rows: list[dict[str, Any]], path: Path) -> None:
    """Box plots of the evaluations per method (log scale)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels, data = [], []
    for method, label in METHODS.items():
        ev = [r["evaluations"] for r in rows if r["method"] == method]
        if ev:
            labels.append(label)
            data.append(ev)
    fig, ax = plt.subplots(figsize=(7, 3.8), constrained_layout=True)
    try:
        ax.boxplot(data, showmeans=True)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=8)
        for i, ev in enumerate(data, start=1):
            jitter = np.linspace(-0.15, 0.15, len(ev))
            ax.plot(i + jitter, ev, ".", color="0.4", ms=3, alpha=0.6)
        k = 0 if task == "dpole" else 1
        for label, pair in PUBLISHED.items():
            if "CMA" in label or "EANT" in label:
                ax.axhline(pair[k], ls="--", lw=0.8, color="tab:red" if "CMA" in label else "0.5")
                ax.text(0.55, pair[k], label, fontsize=7, va="bottom")
        ax.set_yscale("log")
        ax.set_ylabel("evaluations to solve")
        ax.set_title(f"Double pole {'with' if k == 0 else 'without'} velocities ({task})")
        ax.grid(True, axis="y", alpha=0.3)
        fig.savefig(path, dpi=100)
    finally:
        plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", choices=("dpole", "dpole-nv"), required=True)
    p.add_argument("--runs", type=int, default=50)
    p.add_argument("--seed0", type=int, default=0, help="first seed (tuning: >= 1000)")
    p.add_argument("--budget", type=int, default=None, help="default 40,000 / 100,000")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--methods", nargs="+", choices=tuple(METHODS), default=list(METHODS))
    p.add_argument(
        "--runs-for", action="append", default=[], metavar="METHOD=N", help="fewer runs for one"
    )
    p.add_argument("--write-docs", action="store_true")
    p.add_argument(
        "--from-rows", nargs="+", metavar="JSONL", help="tabulate saved runs instead of running"
    )
    p.add_argument("--tag", default="", help="suffix of the rows file (parallel measurements)")
    args = p.parse_args(argv)
    budget = args.budget or (40_000 if args.task == "dpole" else 100_000)
    runs_for = {k: int(v) for k, _, v in (item.partition("=") for item in args.runs_for)}
    jobs = [
        (m, args.task, s, budget)
        for m in args.methods
        for s in range(args.seed0, args.seed0 + runs_for.get(m, args.runs))
    ]
    start = time.perf_counter()
    load0 = os.getloadavg()
    rows: list[dict[str, Any]] = []
    log = ROOT / "bench" / "results" / f"{args.task}{args.tag}.rows.jsonl"
    if args.from_rows:
        rows = [
            json.loads(line) for f in args.from_rows for line in Path(f).read_text().splitlines()
        ]
        jobs = []
    if jobs:
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text("", encoding="utf-8")

    def keep(row: dict[str, Any]) -> None:
        # Each run as it completes: a long measurement interrupted keeps what it measured.
        rows.append(row)
        with log.open("a", encoding="utf-8") as fh:
            fh.write(json.dumps(row) + "\n")

    if args.workers > 1 and jobs:
        import multiprocessing

        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(args.workers, mp_context=ctx) as pool:
            for row in pool.map(run_one, *zip(*jobs, strict=True)):
                keep(row)
    else:
        for job in jobs:
            keep(run_one(*job))
    wall = time.perf_counter() - start
    command = "bench/dpole.py " + " ".join(argv if argv is not None else sys.argv[1:])
    # Other jobs share the machine: the 1-minute load average at the start and the end.
    load = f" (load average {load0[0]:.1f} at the start, {os.getloadavg()[0]:.1f} at the end)"
    if args.from_rows:
        # Measured in parts: each part's command, wall time and load (its .run.json).
        parts = [Path(f.replace(".rows.jsonl", ".run.json")) for f in args.from_rows]
        parts = [json.loads(f.read_text()) for f in parts if f.exists()]
        wall = sum(part["wall_s"] for part in parts)
        load = "; in parts: " + "; ".join(
            f"`{part['command']}` in {part['wall_s']:.0f} s ({part['load']})" for part in parts
        )
        if not parts:  # older rows: the runs' own wall time, over the workers
            wall, load = sum(r["wall_s"] for r in rows) / max(args.workers, 1), ""
    else:
        run = {"command": command, "wall_s": round(wall, 1), "load": load.strip(" ()")}
        log.with_name(log.name.replace(".rows.jsonl", ".run.json")).write_text(
            json.dumps(run) + "\n", encoding="utf-8"
        )
    text = markdown(args.task, rows, wall, command, load)
    print(text)
    if args.write_docs:
        raw = ROOT / "bench" / "results" / f"{args.task}.json"
        raw.parent.mkdir(parents=True, exist_ok=True)
        data = {
            "command": command,
            "wall_s": round(wall, 1),
            "load": load.strip(" ()"),
            "budget": budget,
            "rows": rows,
        }
        raw.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
        figures = ROOT / "docs" / "results"
        figures.mkdir(parents=True, exist_ok=True)
        plot(args.task, rows, figures / f"{args.task}_evaluations.png")
        raw.with_suffix(".md").write_text(text, encoding="utf-8")
        champions = [r["champion"] for r in rows if r.get("champion")]
        (raw.parent / f"{args.task}.champions.eant").write_text(
            f"# The solving champions of bench/dpole.py --task {args.task} (rows in "
            f"{raw.name}),\n# named method_seed; re-checked by "
            "tests/tasks/test_dpole_champions.py.\n\n"
            + "\n".join(c.rstrip("\n") + "\n" for c in champions),
            encoding="utf-8",
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
