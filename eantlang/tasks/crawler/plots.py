"""Drawing crawler trials: figure 9(c) of the seed paper (the joint angles and the touch
sensor over time) and an animation of the robot.  matplotlib is imported only when called.
"""

from __future__ import annotations

import os

import numpy as np

from ...fileio import atomic_path
from .physics import DEFAULT_PARAMS, CrawlerParams, robot_points
from .trial import Trial

__all__ = ["animate", "plot_waveforms"]


def plot_waveforms(
    trial: Trial, path: str | os.PathLike[str], *, title: str | None = None, dpi: int = 100
) -> None:
    """Figure 9(c): the joint angles and the touch sensor over time, written to ``path``
    (the format follows its extension)."""
    from ...pictures.plotting import figure, save

    t = np.arange(len(trial.theta1))
    fig, axes = figure(3, sharex=True, figsize=(7, 5), top=0.93, bottom=0.1)
    axes[0].plot(t, trial.theta1, "o-", ms=3, color="tab:blue")
    axes[0].set_ylabel("θ1 (°)")
    axes[1].plot(t, trial.theta2, "o-", ms=3, color="tab:orange")
    axes[1].set_ylabel("θ2 (°)")
    axes[2].step(t, trial.touch, where="post", color="tab:red")
    axes[2].set_ylim(-0.15, 1.15)
    axes[2].set_yticks([0, 1])
    axes[2].set_ylabel("touch φ")
    axes[2].set_xlabel("time step t")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    head = title if title is not None else "Crawler waveforms"
    axes[0].set_title(f"{head} (fitness {float(trial.fitness):.4f} cm/step)")
    save(fig, path, dpi=dpi)


def animate(
    trial: Trial,
    path: str | os.PathLike[str],
    params: CrawlerParams = DEFAULT_PARAMS,
    *,
    fps: int = 8,
    dpi: int = 60,
) -> None:
    """A GIF of the robot crawling through ``trial`` (written with the pillow writer).
    The tip is drawn red while it touches the ground."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Polygon

    reach = params.l1 + params.l2
    lo = float(np.min(trial.x0)) - params.width - 5
    hi = float(np.max(trial.x0)) + reach + 5
    fig, ax = plt.subplots(figsize=(max(4.0, min(9.0, (hi - lo) / 25)), 2.6))
    try:
        ax.set_xlim(lo, hi)
        ax.set_ylim(-6, params.H + reach + 4)
        ax.set_aspect("equal")
        ax.axhspan(-6, 0, color="0.85", zorder=0)
        ax.axhline(0, color="0.4", lw=1)
        ax.set_xlabel("x (cm)")
        ax.set_yticks([])
        body = Polygon(np.zeros((4, 2)), closed=True, fc="tab:blue", ec="k", alpha=0.8)
        ax.add_patch(body)
        (arm,) = ax.plot([], [], "-o", color="k", lw=3, ms=4)
        (tip,) = ax.plot([], [], "o", ms=7)
        label = ax.text(0.01, 0.95, "", transform=ax.transAxes, va="top", fontsize=8)

        def draw(t: int) -> tuple:
            pts = robot_points(
                float(trial.theta1[t]),
                float(trial.theta2[t]),
                float(trial.x0[t]),
                float(trial.y0[t]),
                params,
            )
            body.set_xy(pts["body"])
            arm.set_data(pts["arm"][:, 0], pts["arm"][:, 1])
            tip.set_data(pts["arm"][2:, 0], pts["arm"][2:, 1])
            tip.set_color("tab:red" if trial.touch[t] else "tab:green")
            label.set_text(f"t = {t}   x0 = {float(trial.x0[t]):.1f} cm")
            return body, arm, tip, label

        anim = FuncAnimation(fig, draw, frames=len(trial.theta1), blit=False)
        with atomic_path(path) as tmp:  # whole or not at all, as every file eantlang writes
            anim.save(str(tmp), writer=PillowWriter(fps=fps), dpi=dpi)
    finally:
        plt.close(fig)
