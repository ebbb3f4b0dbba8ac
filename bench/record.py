"""Record the results of a fixed set of runs, to show a change leaves them unchanged.

    python bench/record.py OUT.json [--dir DIR] [--jobs N] [--eant PATH]

runs ``eant evolve`` for seeds 0-9 of ``crawler`` and ``xor`` with ``--strategy es`` and
``--strategy cmaes``, and seeds 0-4 of ``dpole`` and ``dpole-nv`` (the default strategy),
each into its own directory under DIR (a temporary one by default), and writes OUT.json: the
SHA-256 digest of every result file, by ``run/file``.  Files that hold measurements (wall
times) are left out by name (:data:`MEASUREMENTS`): ``timings.csv`` and ``timings.json``.

    python bench/record.py after.json --compare before.json

also compares the two records and exits 1 when any file differs, is missing or is new.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

#: Result files that hold measurements, not results: left out of the record.
MEASUREMENTS: frozenset[str] = frozenset({"timings.csv", "timings.json"})


def runs() -> list[tuple[str, list[str]]]:
    """(directory name, arguments of ``eant evolve``) of every recorded run."""
    out = []
    for task in ("crawler", "xor"):
        for strategy in ("es", "cmaes"):
            for seed in range(10):
                args = [task, "--strategy", strategy, "--seed", str(seed)]
                out.append((f"{task}-{strategy}-{seed}", args))
    for task in ("dpole", "dpole-nv"):
        for seed in range(5):
            out.append((f"{task}-{seed}", [task, "--seed", str(seed)]))
    return out


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def record(base: Path, eant: str, jobs: int) -> dict[str, str]:
    def one(item: tuple[str, list[str]]) -> dict[str, str]:
        name, args = item
        out = base / name
        subprocess.run(
            [eant, "evolve", *args, "--out", str(out), "--quiet"],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        return {
            f"{name}/{f.name}": digest(f)
            for f in sorted(out.iterdir())
            if f.is_file() and f.name not in MEASUREMENTS
        }

    files: dict[str, str] = {}
    with ThreadPoolExecutor(jobs) as pool:
        for part in pool.map(one, runs()):
            files.update(part)
    return dict(sorted(files.items()))


def compare(before: dict[str, str], after: dict[str, str]) -> list[str]:
    lines = []
    for key in sorted(set(before) | set(after)):
        if key not in after:
            lines.append(f"missing: {key}")
        elif key not in before:
            lines.append(f"new: {key}")
        elif before[key] != after[key]:
            lines.append(f"differs: {key}")
    return lines


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("record", help="the JSON record to write")
    p.add_argument("--dir", help="where the runs go (default: a temporary directory, removed)")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    p.add_argument("--eant", default=shutil.which("eant") or "eant", help="the eant command")
    p.add_argument("--compare", metavar="BEFORE.json", help="a record to compare with")
    args = p.parse_args(argv)
    if args.dir is not None:
        base = Path(args.dir)
        if base.exists():
            p.error(f"--dir {base}: exists; give a new directory")
        files = record(base, args.eant, args.jobs)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            files = record(Path(tmp), args.eant, args.jobs)
    Path(args.record).write_text(json.dumps(files, indent=1) + "\n")
    print(f"{len(files)} result files of {len(runs())} runs recorded in {args.record}")
    if args.compare is not None:
        before = json.loads(Path(args.compare).read_text())
        problems = compare(before, files)
        for line in problems:
            print(line)
        if problems:
            print(f"{len(problems)} of {len(before)} files differ")
            return 1
        print(f"all {len(before)} result files identical")
    return 0


if __name__ == "__main__":
    sys.exit(main())
