"""Measuring: one seeded run of one method on one task variant, and many in a process
pool (the rows of ``bench/results/compare.json``)."""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from bench.baselines import RunRecord
from eantlang.tasks.registry import make_task

from . import ROOT, VARIANTS, XOR_METHODS

__all__ = ["machine", "measure", "plan", "run_job"]


def _genome_facts(text: str) -> dict[str, Any]:
    """Size, hidden neurons and jumpers of a genome given as eantlang text."""
    from eantlang.language.parser import loads
    from eantlang.model import Bias, ForwardJumper, Neuron, RecurrentJumper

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
    from eantlang.language.printer import dumps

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
    for pkg in ("eantlang", "numpy", "neat-python", "matplotlib", "graphviz"):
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
