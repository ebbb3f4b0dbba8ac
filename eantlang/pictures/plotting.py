"""The one way eantlang makes a matplotlib figure: :func:`figure` and :func:`save`.

Every plot of a run (``fitness.png``, the crawler's ``waveforms.png``, the double pole's
``dpole.png``) and of a trial is drawn on a :class:`matplotlib.figure.Figure` with the Agg
canvas, built directly rather than through :mod:`matplotlib.pyplot`: no global figure
manager, no backend switch, nothing to close, safe in threads and in worker processes.

The margins are fixed fractions of the figure (:data:`MARGINS`, with room for a title, tick
labels and axis labels) rather than computed by matplotlib's constrained layout, which
measures every text's extent in an extra drawing pass: that pass cost about as much as the
drawing itself, and a run writes its plots each time it finishes.

matplotlib is imported when :func:`figure` is first called, never when this module is.
This module is in the bottom layer: it imports nothing of eantlang but the atomic writer.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from ..fileio import atomic_path

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["MARGINS", "figure", "save"]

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
