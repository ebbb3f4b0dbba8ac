"""Statistics of the comparison: trials to learn, where an unsolved run counts its whole
budget (mean, median, 90th percentile, runs solved), and best-so-far curves."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import METHODS, XOR_METHODS

__all__ = ["best_at", "select", "stats", "table"]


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


def select(rows: list[dict], task: str, variant: str, method: str) -> list[dict]:
    return [r for r in rows if r["task"] == task and r["variant"] == variant and r["key"] == method]


def table(rows: list[dict], task: str = "crawler", variant: str = "default") -> dict[str, dict]:
    """The ``--json`` table: method label -> stats, for one task variant."""
    names = METHODS if task == "crawler" else XOR_METHODS
    out = {}
    for key, label in names.items():
        sel = select(rows, task, variant, key)
        if sel:
            out[label] = stats(sel)
    return out


def best_at(curve: list, grid: np.ndarray) -> np.ndarray:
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
