"""Reproduce the seed paper's crawler result and compare EANT side by side with baselines.

Kassahun & Sommer, section 3: EANT learned the crawling robot's forward motion in 3,520
interactions on average over 50 runs, GA-IS (Tsuchiya et al.) in 10,000.  This benchmark
measures, on the same task with the same counting (``docs/crawler.md``: one trial of
N = 50 steps is one interaction; learned when a trial reaches 0.8 v*), every method of
``bench/baselines`` beside EANT and EANT2 as built here:

    .venv/bin/python bench/compare.py --runs 50 --workers 2 --write-docs   # the results page
    .venv/bin/python bench/compare.py --runs 5 --json                      # a quick table
    .venv/bin/python bench/compare.py --quick                              # smoke test

Per method: N seeded runs (seeds 0..N-1) with a budget of ``--budget`` trials; reported are
the mean, median and 90th percentile of trials to learn — **an unsolved run counts its whole
budget** — and the number of runs solved.  Then XOR (EANT, EANT2, neat-python; evaluations
to solve) and the generalisation check: the same comparison with fewer runs on task
variants (δmax 5° and 15°, start pose θ0 = (60°, 100°)).

``--json`` prints ``{"method": {"mean", "median", "p90", "solved", "runs"}, ...}`` for the
default crawler.  ``--write-docs`` also writes the raw measurements to
``bench/results/compare.json`` and generates ``docs/results.md`` with its plots in
``docs/results/``; ``--from-json FILE`` regenerates the page from saved measurements.

The work is in :mod:`bench.comparison` (``run``, ``statistics``, ``report``); this module is
the command.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench.comparison import (  # noqa: E402
    DOCS,
    FIGURES,
    METHODS,
    PUBLISHED,
    RAW,
    VARIANTS,
    XOR_METHODS,
)
from bench.comparison.report import dump, figure9, write_docs  # noqa: E402
from bench.comparison.run import machine, measure, plan, run_job  # noqa: E402
from bench.comparison.statistics import best_at, stats, table  # noqa: E402

__all__ = [
    "DOCS",
    "FIGURES",
    "METHODS",
    "PUBLISHED",
    "RAW",
    "VARIANTS",
    "XOR_METHODS",
    "best_at",
    "dump",
    "figure9",
    "machine",
    "main",
    "measure",
    "parse_args",
    "plan",
    "run_job",
    "stats",
    "table",
    "write_docs",
]

#: The old private name, kept for callers of the single-module version.
_best_at = best_at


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
