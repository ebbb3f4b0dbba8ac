"""The one way eantlang makes a matplotlib figure: :func:`figure` and :func:`save`.

Every plot of a run (``fitness.png``, the crawler's ``waveforms.png``, the double pole's
``dpole.png``) and of a trial is drawn on a :class:`matplotlib.figure.Figure` with the Agg
canvas, built directly rather than through :mod:`matplotlib.pyplot`: no global figure
manager, no backend switch, nothing to close, safe in threads and in worker processes.

The margins are fractions of the figure (:data:`MARGINS`, with room for a title, tick
labels and axis labels) rather than computed by matplotlib's constrained layout, which
measures every text's extent in an extra drawing pass: that pass cost about as much as the
drawing itself, and a run writes its plots each time it finishes.  The left margin grows
with the widest y tick label (:func:`fit_left_margin`, estimated from the labels' text
without drawing), so that a y label beside labels like ``100000`` is never cut.

matplotlib is imported when :func:`figure` is first called, never when this module is.
This module is in the bottom layer: it imports nothing of eantlang but the atomic writer.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from ..fileio import atomic_path

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["MARGINS", "figure", "fit_left_margin", "fitness_figure", "save"]

#: The subplot parameters of every figure (fractions of its width and height).
MARGINS: dict[str, float] = {
    "left": 0.12,
    "right": 0.97,
    "bottom": 0.12,
    "top": 0.91,
    "hspace": 0.12,
}


def figure(
    rows: int = 1, *, figsize: tuple[float, float] = (6, 4), sharex: bool = False, **margins: float
) -> tuple[Figure, Any]:
    """A new figure of ``rows`` axes stacked vertically and its axes (one ``Axes`` when
    ``rows`` is 1, else an array of them); ``margins`` override :data:`MARGINS`."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=sharex, squeeze=True)
    fig.subplots_adjust(**{**MARGINS, **margins})
    return fig, axes


def save(fig: Figure, path: str | os.PathLike[str], *, dpi: int = 100) -> None:
    """Write ``fig`` to ``path`` atomically (the format follows the extension)."""
    fmt = os.path.splitext(os.fspath(path))[1].lstrip(".").lower() or "png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=fmt)


def fit_left_margin(fig: Figure, axes: Any, *, pad: float = 0.02) -> None:
    """Widen the left margin of ``fig`` to hold the y tick labels and the y label of
    ``axes`` (one ``Axes`` or several), estimated from the labels' text and font size (a
    character at most 0.62 em wide) rather than measured in a drawing pass."""
    import numpy as np

    width = fig.get_figwidth() * 72.0  # points
    need = 0.0
    for ax in np.atleast_1d(axes):
        ticks = [t for t in ax.get_yticks() if ax.get_ylim()[0] <= t <= ax.get_ylim()[1]]
        labels = ax.yaxis.get_major_formatter().format_ticks(ticks) if ticks else []
        size = ax.yaxis.get_ticklabels()[0].get_fontsize() if ax.yaxis.get_ticklabels() else 10
        chars = max((len(label) for label in labels), default=1)
        label = ax.yaxis.label.get_fontsize() * 1.3 if ax.get_ylabel() else 0.0
        # tick labels, the tick marks and their pad (about 7 points), the y label's line
        need = max(need, chars * 0.62 * size + 7.0 + label + 6.0)
    fig.subplots_adjust(left=max(fig.subplotpars.left, need / width + pad))


def fitness_figure(
    x: list[float],
    y: list[float],
    path: str | os.PathLike[str],
    *,
    title: str,
    xlabel: str,
    ylabel: str,
    target: float | None = None,
) -> None:
    """The best fitness ``y`` against the interactions ``x`` as a step plot, with the
    ``target`` as a dashed line where given, written to ``path``."""
    import math

    fig, ax = figure(figsize=(6, 4))
    ax.step(x, y, where="post", marker="o", ms=3, label="best fitness")
    if target is not None and math.isfinite(target):
        ax.axhline(target, color="tab:red", ls="--", lw=1, label=f"target {target:.4g}")
        ax.legend(loc="best")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    fit_left_margin(fig, ax)
    save(fig, path, dpi=100)
