"""One episode of a Gymnasium task, recorded: its rewards step by step and, for an
animation, its frames (``eant trial gym:<id> FILE --plot PNG --animate GIF``).

The episode is the first of the trial ``eant trial`` runs (the trial's first seed: the seed
sequence of ``--seed``, made even, as :meth:`~.gym.GymTask.evaluate` draws it), stepped
with the numpy :class:`~eantlang.evaluation.Network` and the task's own action mapping, so
its return is the first episode's return of the trial, bit for bit.  Rendering draws the
state and changes none of it.

Frames are bounded as every animation of eantlang is (:data:`eantlang.limits.MAX_FRAMES`):
an episode that may run longer than that many steps is refused before it runs (give
``--steps``), and each frame is kept scaled down to :data:`FRAME_SIDE` pixels on its longer
side, in a palette of 256 colours (about 100 KB a frame), until the GIF is written.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..evaluation import Network
from ..fileio import atomic_path
from ..limits import MAX_FRAMES
from ..model import Genome
from .gym import GymTask
from .gymenv import GymTaskError

__all__ = [
    "FRAME_SIDE",
    "Episode",
    "animate_episode",
    "check_animation",
    "first_seed",
    "plot_episode",
    "record_episode",
]

#: Pixels of a kept frame's longer side, at most (larger renders are scaled down).
FRAME_SIDE = 320
#: What headless MuJoCo needs to render (its default, GLFW, needs a display).
MUJOCO_RENDER_HINT = "headless MuJoCo renders with MUJOCO_GL=egl (or osmesa) in the environment"


@dataclass
class Episode:
    """One recorded episode: its start ``seed``, the reward of every step (``rewards``),
    and its frames (``frames``: the start and the state after every step, as PIL images;
    empty unless rendered) at ``fps`` frames per second of simulated time."""

    seed: int
    rewards: np.ndarray
    frames: list[Any] = field(default_factory=list)
    fps: float = 50.0

    @property
    def total(self) -> float:
        """The episode's return (the sum of its rewards, in order)."""
        total = 0.0
        for r in self.rewards:
            total += float(r)
        return total


def first_seed(task: GymTask, seed: int) -> int:
    """The seed of the first episode of a trial of ``task`` seeded by ``seed``."""
    draws = np.random.SeedSequence(int(seed)).generate_state(task.episodes, dtype=np.uint32)
    return int(draws[0] & ~np.uint32(1))


def _limit(task: GymTask) -> int | None:
    if task.max_steps is not None:
        return task.max_steps
    env = task._make()
    try:
        return env.spec.max_episode_steps if env.spec is not None else None
    finally:
        env.close()


def check_animation(task: GymTask) -> None:
    """Refuse, before anything runs, an animation the environment cannot draw (no
    ``rgb_array`` render mode) or whose episode may hold more than
    :data:`~eantlang.limits.MAX_FRAMES` frames."""
    env = task._make()
    try:
        modes = list(env.metadata.get("render_modes", []) or [])
    finally:
        env.close()
    if "rgb_array" not in modes:
        shown = ", ".join(modes) if modes else "none"
        raise GymTaskError(
            f"gym: {task.env_id} has no rgb_array render mode (its modes: {shown}), so it "
            "cannot be animated"
        )
    limit = _limit(task)
    if limit is None or limit + 1 > MAX_FRAMES:
        steps = "no step limit" if limit is None else f"episodes of up to {limit:,} steps"
        raise GymTaskError(
            f"gym: {task.env_id} has {steps}; an animation holds at most {MAX_FRAMES:,} "
            f"frames in memory, so give --steps N with N at most {MAX_FRAMES - 1:,}"
        )


def _frame(env: Any, env_id: str) -> Any:
    from PIL import Image

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pixels = env.render()
    except Exception as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        hint = f" ({MUJOCO_RENDER_HINT})" if "mujoco" in type(exc).__module__.lower() else ""
        raise GymTaskError(f"gym: cannot render {env_id}: {first}{hint}") from None
    image = Image.fromarray(np.asarray(pixels, dtype=np.uint8))
    scale = FRAME_SIDE / max(image.size)
    if scale < 1:
        size = (max(1, round(image.width * scale)), max(1, round(image.height * scale)))
        image = image.resize(size, Image.Resampling.BILINEAR)
    return image.convert("P", palette=Image.Palette.ADAPTIVE, colors=256)


def record_episode(task: GymTask, genome: Genome, seed: int, *, render: bool = False) -> Episode:
    """The first episode of the trial of ``genome``'s own weights seeded by ``seed``: its
    rewards, and its frames when ``render`` (check :func:`check_animation` first)."""
    task._check(genome, np.asarray(genome.weights, dtype=np.float64)[None, :])
    start = first_seed(task, seed)
    if render:
        # pygame's environments (CartPole, LunarLander, ...) draw off screen: no display, no
        # sound device, and no line from SDL about them on stderr (a value given is kept).
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    columns = np.array([task.inputs.index(n) for n in genome.inputs], dtype=np.intp)
    env = task._make("rgb_array" if render else None)
    try:
        fps = float(env.metadata.get("render_fps") or 50.0)
        obs, _ = env.reset(seed=start)
        frames = [_frame(env, task.env_id)] if render else []
        network = Network(genome, weights=np.asarray(genome.weights, dtype=np.float64)[None, :])
        rewards: list[float] = []
        while True:
            x = np.asarray(obs, dtype=np.float64).reshape(1, -1)[:, columns]
            out = np.asarray(network.step(x), dtype=np.float64).reshape(-1)
            obs, reward, terminated, truncated, _ = env.step(task.action(out))
            rewards.append(float(reward))
            if render:
                frames.append(_frame(env, task.env_id))
            if terminated or truncated:
                break
    finally:
        env.close()
    return Episode(start, np.asarray(rewards, dtype=np.float64), frames, fps)


def plot_episode(episode: Episode, path: str | os.PathLike[str], *, title: str = "") -> None:
    """The episode's reward per step and its return so far over the steps."""
    from ..pictures.plotting import figure, fit_left_margin, save

    fig, (top, bottom) = figure(2, figsize=(7, 5), sharex=True)
    steps = np.arange(1, len(episode.rewards) + 1)
    top.plot(steps, episode.rewards, color="tab:blue", linewidth=1)
    top.set_ylabel("reward")
    bottom.plot(steps, np.cumsum(episode.rewards), color="tab:green", linewidth=1.5)
    bottom.set_ylabel("return so far")
    bottom.set_xlabel("step")
    heading = f"{title}: " if title else ""
    counts = f"return {episode.total:.6g} in {len(steps):,} steps (seed {episode.seed})"
    fig.suptitle(heading + counts)
    fit_left_margin(fig, [top, bottom])
    save(fig, path)


def animate_episode(episode: Episode, path: str | os.PathLike[str]) -> None:
    """A GIF of the episode's frames at the environment's speed (written whole or not at
    all, as every file eantlang writes)."""
    if not episode.frames:
        raise GymTaskError("gym: the episode was not rendered; record it with render=True")
    ms = max(20, round(1000 / episode.fps))
    first, rest = episode.frames[0], episode.frames[1:]
    with atomic_path(path) as tmp:
        first.save(tmp, format="GIF", save_all=True, append_images=rest, duration=ms, loop=0)
