"""The crawling robot as a Gymnasium environment (seed paper, section 3;
``docs/crawler.md``).

Importing this module registers ``eantlang/Crawler-v0``::

    import gymnasium as gym
    import eantlang.envs  # noqa: F401  (registers the environment)

    env = gym.make("eantlang/Crawler-v0", delta_max=5.0, render_mode="rgb_array")

The environment is :func:`eantlang.tasks.crawler.step` for a batch of one robot:

- observation: ``Box(0, 1, (3,), float64)``, the contract's ``(θ1', θ2', φ)`` (angles scaled
  by the joint ranges).  float64 so that an episode matches
  :func:`~eantlang.tasks.crawler.run_trial` to the last bit.
- action: ``Box(-1, 1, (2,), float64)``; δ = δmax · clip(a, −1, 1) (NaN counts as 0).
- reward: the step's Δx0 (cm).  The sum over an episode divided by N is the fitness.
- episodes end by truncation after N steps (``max_episode_steps`` of the registration is
  the default N = 50; the environment also truncates by itself after its own ``steps``);
  the robot never terminates.
- keyword arguments are the fields of :class:`~eantlang.tasks.crawler.CrawlerParams`
  (``delta_max=``, ``steps=``, ``theta0=``, ...) or ``params=`` one such object.
- ``reset(seed=..., options={"theta0": (t1, t2)})``: the robot is deterministic, so the
  seed only seeds ``np_random`` (for wrappers that want it); ``options["theta0"]`` starts
  this episode from another pose.
- ``render_mode="rgb_array"``: an (H, W, 3) uint8 picture drawn with numpy: ground (with
  marks every 10 cm, so motion shows), body, arm, and the tip in red while it touches.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..pictures.frames import BODY, EDGE, FAILED, GROUND_MARK, SKY, segment_mask
from ..tasks.crawler import (
    CrawlerError,
    CrawlerParams,
    CrawlerState,
    initial_state,
    observe,
    robot_points,
    step,
)

__all__ = ["ENV_ID", "CrawlerEnv", "register_envs", "render_frame"]

#: The id the environment is registered under.
ENV_ID = "eantlang/Crawler-v0"

_GROUND = np.array([205, 195, 175], dtype=np.uint8)
_ARM = np.array([30, 30, 30], dtype=np.uint8)
_FREE = np.array([40, 170, 70], dtype=np.uint8)


def render_frame(
    theta1: float,
    theta2: float,
    x0: float,
    y0: float,
    params: CrawlerParams | None = None,
    *,
    touch: bool | None = None,
    width: int = 360,
    height: int = 200,
) -> np.ndarray:
    """A picture of the robot, shape ``(height, width, 3)``, uint8.

    The view follows the body; the ground marks stay at multiples of 10 cm, so a crawling
    robot is seen to pass them.  ``params`` default to the contract's; ``touch`` colours
    the tip (default: computed from the pose).
    """
    from ..tasks.crawler import touching

    if params is None:
        params = CrawlerParams()
    if touch is None:
        touch = bool(touching(np.array([theta1]), np.array([theta2]), params)[0])
    reach = params.l1 + params.l2
    span_x = params.width + reach + 20.0
    span_y = params.H + params.l1 + 16.0
    scale = min(width / span_x, height / span_y)  # pixels per cm
    left = x0 - params.width - 8.0
    bottom = -8.0

    def to_px(p: np.ndarray) -> np.ndarray:
        return np.stack([(p[..., 0] - left) * scale, height - (p[..., 1] - bottom) * scale], -1)

    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    img = np.empty((height, width, 3), dtype=np.uint8)
    img[:] = SKY
    ground_y = height - (0.0 - bottom) * scale
    img[py >= ground_y] = _GROUND
    world_x = px / scale + left
    mark = (
        (np.abs((world_x + 5.0) % 10.0 - 5.0) * scale < 1.0)
        & (py >= ground_y)
        & (py < ground_y + 3 * scale)
    )
    img[mark] = GROUND_MARK

    pts = robot_points(theta1, theta2, x0, y0, params)
    body = to_px(pts["body"])
    (bx0, by1), (bx1, by0) = body[0], body[2]  # lower left, upper right (pixel y flips)
    inside = (px >= bx0) & (px <= bx1) & (py >= by0) & (py <= by1)
    img[inside] = BODY
    for i in range(4):
        img[segment_mask(px, py, body[i], body[(i + 1) % 4], 1.0)] = EDGE
    arm = to_px(pts["arm"])
    thick = max(1.5, 1.2 * scale)
    for i in range(2):
        img[segment_mask(px, py, arm[i], arm[i + 1], thick)] = _ARM
    for joint in arm[:2]:
        img[segment_mask(px, py, joint, joint, thick * 1.6)] = EDGE
    img[segment_mask(px, py, arm[2], arm[2], thick * 2.2)] = FAILED if touch else _FREE
    return img


class CrawlerEnv(gym.Env):
    """The crawling robot of the seed paper as a Gymnasium environment (see the module
    documentation for spaces, reward and options)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 8}  # noqa: RUF012 - gymnasium's API

    def __init__(
        self,
        render_mode: str | None = None,
        params: CrawlerParams | None = None,
        **kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise CrawlerError(
                f"CrawlerEnv: render_mode must be one of {self.metadata['render_modes']} or "
                f"None but got render_mode={render_mode!r}"
            )
        if params is None:
            params = CrawlerParams(**kwargs)
        elif kwargs:
            params = dataclasses.replace(params, **kwargs)
        if not isinstance(params, CrawlerParams):
            raise CrawlerError(f"CrawlerEnv: expected CrawlerParams but got params={params!r}")
        self.params = params
        self.render_mode = render_mode
        self.observation_space = spaces.Box(0.0, 1.0, shape=(3,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)
        self._state: CrawlerState = initial_state(params, 1)
        self._t = 0

    def _obs(self) -> np.ndarray:
        return observe(self._state.theta1, self._state.theta2, self.params)[0]

    def _info(self, obs: np.ndarray) -> dict[str, Any]:
        s = self._state
        return {
            "theta1": float(s.theta1[0]),
            "theta2": float(s.theta2[0]),
            "touch": int(obs[2]),
            "x0": float(s.x0[0]),
            "y0": float(s.y0[0]),
            "t": self._t,
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Put the robot in the start pose θ(0) (or ``options["theta0"]``) at x0 = 0."""
        super().reset(seed=seed)
        params = self.params
        options = dict(options or {})
        theta0 = options.pop("theta0", None)
        if options:
            raise CrawlerError(
                f"CrawlerEnv.reset: unknown options {sorted(options)}; the only option is 'theta0'"
            )
        if theta0 is not None:
            params = dataclasses.replace(params, theta0=theta0)  # validated by CrawlerParams
        self._state = initial_state(params, 1)
        self._t = 0
        obs = self._obs()
        return obs, self._info(obs)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Move the joints by δmax · clip(action, −1, 1); the reward is the step's Δx0."""
        a = np.asarray(action, dtype=np.float64).reshape(1, 2)
        self._state, reward = step(self._state, a, self.params)
        self._t += 1
        obs = self._obs()
        truncated = self._t >= self.params.steps
        return obs, float(reward[0]), False, truncated, self._info(obs)

    def render(self) -> np.ndarray | None:
        """The current frame, (200, 360, 3) uint8, for ``render_mode="rgb_array"``."""
        if self.render_mode != "rgb_array":
            return None
        s = self._state
        return render_frame(
            float(s.theta1[0]), float(s.theta2[0]), float(s.x0[0]), float(s.y0[0]), self.params
        )


def register_envs() -> None:
    """Register eantlang's environments with Gymnasium (idempotent,
    :func:`eantlang.tasks.gym.register_own`); also the package's ``gymnasium.envs`` plugin
    entry point, which Gymnasium < 1.0 calls at import."""
    from ..tasks.gym import register_own

    register_own()


register_envs()
