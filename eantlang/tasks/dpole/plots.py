"""Pictures of double-pole trials: the cart position and pole angles over time, and a GIF.

:func:`plot_trial` draws what the thesis' figures of the task show (Kassahun's thesis
§5.4.2): θ1, θ2 in degrees and x in metres against time (0.02 s per action), with the
failure limits.  :func:`animate` writes the trial as a GIF from the frames of
:func:`eantlang.tasks.dpole.render.render_frame`.  matplotlib and PIL are imported when called.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ...fileio import atomic_path
from .physics import TAU, THETA_LIMIT, X_LIMIT
from .trial import Trial

__all__ = ["animate", "plot_trial"]

#: A plot shows at most this many actions (20 s); a longer trial shows its beginning.
PLOT_ACTIONS = 1_000


def plot_trial(
    trial: Trial,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
    actions: int = PLOT_ACTIONS,
    dpi: int = 100,
) -> None:
    """Plot the first ``actions`` actions of ``trial`` (pole angles in degrees, cart
    position in m) into ``path`` (format from the extension)."""
    from ...pictures.plotting import figure, save

    states = trial.states[: actions + 1]
    t = np.arange(len(states)) * 2 * TAU
    fig, axes = figure(2, sharex=True, figsize=(7, 4.5), top=0.92)
    limit = math.degrees(THETA_LIMIT)
    axes[0].plot(t, np.degrees(states[:, 2]), color="tab:blue", label="θ1 (long pole)")
    axes[0].plot(t, np.degrees(states[:, 4]), color="tab:orange", label="θ2 (short pole)")
    for sign in (-1, 1):
        axes[0].axhline(sign * limit, color="0.5", ls="--", lw=0.8)
    axes[0].set_ylabel("pole angle (°)")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].plot(t, states[:, 0], color="tab:green")
    for sign in (-1, 1):
        axes[1].axhline(sign * X_LIMIT, color="0.5", ls="--", lw=0.8)
    axes[1].set_ylabel("cart position x (m)")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    head = title if title is not None else "Double pole"
    shown = len(states) - 1
    more = f", first {shown:,} shown" if shown < trial.balanced else ""
    axes[0].set_title(f"{head}: {trial.balanced:,} actions balanced{more}", fontsize=10)
    save(fig, path, dpi=dpi)


def animate(
    trial: Trial,
    path: str | os.PathLike[str],
    *,
    actions: int = 500,
    every: int = 2,
    width: int = 360,
    height: int = 200,
) -> None:
    """A GIF of the first ``actions`` actions of ``trial``, every ``every``-th state (at
    the simulated speed: 0.02 s per action)."""
    from PIL import Image

    from .render import render_frame

    states = trial.states[: actions + 1 : every]
    last = len(trial.states) - 1
    if trial.failed and last <= actions and last % every:
        # The failing state always shows: it is why the trial ended.
        states = np.concatenate([states, trial.states[-1:]])
    frames = [Image.fromarray(render_frame(s, width=width, height=height)) for s in states]
    ms = max(20, round(1000 * 2 * TAU * every))
    with atomic_path(path) as tmp:  # whole or not at all, as every file eantlang writes
        frames[0].save(
            tmp, format="GIF", save_all=True, append_images=frames[1:], duration=ms, loop=0
        )
