"""The results of a run, written into its directory (seed paper section 3, figure 9).

- ``best.eant``: the best controller in eantlang text;
- ``summary.json``: ``{"task", "seed", "solved", "interactions", "best_fitness", ...}``
  (``shared/spec/cli.md``), written last: its presence marks a complete set of results;
- ``history.csv``: one row per exploration generation — interactions so far, best fitness,
  number of structures, their mean size (genes), the size of the best;
- ``fitness.png``: the best fitness against interactions (matplotlib, Agg);
- ``best.svg``: the drawing of the best network (:func:`eantlang.draw.topology`); skipped
  with a warning when graphviz's ``dot`` is missing;
- ``waveforms.png`` for the crawler: figure 9(c), the joint angles and touch sensor of the
  best controller's trial.

Every file is written atomically (temporary file, then rename), and every one is a function
of the run's settings alone: the same seed gives the same bytes (the wall time goes into
no file).
"""

from __future__ import annotations

import csv
import io
import json
import os
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from .checkpoint import atomic_write

if TYPE_CHECKING:
    from ..tasks.base import Task
    from .engine import GenerationRecord, Result

__all__ = ["plot_fitness", "write_history", "write_results"]


def write_history(path: str | os.PathLike[str], history: Sequence[GenerationRecord]) -> None:
    """Write the history as CSV (header :data:`eantlang.evolution.engine.HISTORY_FIELDS`)."""
    from .engine import HISTORY_FIELDS

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(HISTORY_FIELDS)
    for rec in history:
        w.writerow(["" if x is None else x for x in rec.row()])
    atomic_write(path, buf.getvalue())


def plot_fitness(
    history: Sequence[GenerationRecord], path: str | os.PathLike[str], *, title: str = ""
) -> None:
    """Plot the best fitness against interactions into ``path`` (format from extension)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    x = [r.interactions for r in history]
    y = [r.best_fitness for r in history]
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    try:
        ax.step(x, y, where="post", marker="o", ms=3)
        ax.set_xlabel("interactions (trials)")
        ax.set_ylabel("best fitness")
        ax.set_title(title or "EANT: best fitness")
        ax.grid(True, alpha=0.3)
        tmp = Path(path).with_name(f".{Path(path).name}.tmp{Path(path).suffix}")
        fig.savefig(tmp, dpi=100)
        os.replace(tmp, path)
    finally:
        plt.close(fig)


def write_results(out: str | os.PathLike[str], result: Result, task: Task) -> list[str]:
    """Write every result file of ``result`` into ``out``; returns the warnings issued
    (files skipped because a tool is missing), which also go to :mod:`warnings`."""
    from ..printer import dumps

    out = Path(out)
    skipped: list[str] = []
    atomic_write(out / "best.eant", dumps([result.best]))
    write_history(out / "history.csv", result.history)
    plot_fitness(result.history, out / "fitness.png", title=f"EANT on {result.task}")
    try:
        from ..draw import topology

        svg = topology(result.best).pipe(format="svg")
        atomic_write(out / "best.svg", svg.decode("utf-8") if isinstance(svg, bytes) else svg)
    except Exception as exc:  # graphviz raises ExecutableNotFound and others
        msg = f"best.svg skipped: cannot draw with graphviz ({type(exc).__name__})"
        skipped.append(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    if result.task == "crawler":
        _waveforms(out / "waveforms.png", result, task)
    # Task hooks (tasks/base.py): result files of the task's own, and what it reports of
    # the champion beside the run's results (the double pole's tests).
    artifacts = getattr(task, "artifacts", None)
    if callable(artifacts):
        artifacts(result.best, out)
    summary = result.summary()
    report = getattr(task, "report", None)
    if callable(report):
        summary["champion"] = report(result.best)
    # Last: its presence says that every result file is written (resume relies on it).
    atomic_write(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return skipped


def _waveforms(path: Path, result: Result, task: Task) -> None:
    from ..tasks import crawler

    params = getattr(task, "params", crawler.CrawlerParams())
    trial = crawler.run_trial(result.best, params)
    tmp = path.with_name(f".{path.name}.tmp.png")
    crawler.plot_waveforms(trial, tmp, title="Best controller")
    os.replace(tmp, path)
