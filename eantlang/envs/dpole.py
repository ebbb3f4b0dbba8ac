"""Double pole balancing as a Gymnasium environment (``docs/dpole.md``).

Importing this module (or :mod:`eantlang.envs`) registers ``eantlang/DoublePole-v0``::

    import gymnasium as gym
    import eantlang.envs  # noqa: F401  (registers the environments)

    env = gym.make("eantlang/DoublePole-v0", velocities=False, render_mode="rgb_array")

The environment is the compiled simulation of :mod:`eantlang.tasks.dpole.physics`:

- observation: the contract's normalised state, a ``Box`` of shape ``(6,)`` (float64;
  positions bounded by twice their failure limits, velocities by float32's largest value,
  as Gymnasium's CartPole bounds its own, so that ``sample()`` works) with
  velocities (x/4.8, ẋ/2, θ1/0.52, θ̇1/2, θ2/0.52, θ̇2/2), ``(3,)`` without (x/4.8, θ1/0.52,
  θ2/0.52); float64 so that an episode matches the task's trials to the last bit;
- action: ``Box(-1, 1, (1,), float64)``; the force is 10·clip(a, −1, 1) N (NaN counts as 0),
  held for two RK4 steps of 0.01 s;
- reward: 1 for each action that ends inside the limits, 0 for the failing one, so the
  return of an episode is the contract's T;
- ``terminated`` when the cart leaves ±2.4 m or a pole passes 0.628329 rad; ``truncated``
  after ``steps`` actions (default 100,000 with velocities, 1,000 without); registered with
  ``max_episode_steps=100000`` and ``reward_threshold=100000`` (every action balanced);
- ``reset(options={"start": (x, ẋ, θ1, θ̇1[, θ2, θ̇2])})`` starts from another state (default
  s0 = (0, 0, 0.07, 0, 0, 0)); the system is deterministic, the seed only seeds
  ``np_random``; ``info["state"]`` is the raw state (6 floats);
- ``render_mode="rgb_array"``: an (H, W, 3) uint8 picture of the track with its limits,
  the cart and both poles, drawn with numpy (:func:`render_frame`).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..tasks.dpole import physics
from ..tasks.dpole.physics import THETA_LIMIT, X_LIMIT
from ..tasks.dpole.render import render_frame
from ..tasks.dpole.spec import DAMPING_STEPS, MARKOV_STEPS, DoublePoleError, start_rows

__all__ = ["ENV_ID", "DoublePoleEnv", "observation_space", "register", "render_frame"]

#: The id the environment is registered under.
ENV_ID = "eantlang/DoublePole-v0"


def observation_space(velocities: bool) -> spaces.Box:
    """The observation's bounds, after Gymnasium's CartPole: a position twice its failure
    limit, normalised (|x| <= 2 · 2.4 m, |θ| <= 2 · 0.628329 rad: every state of an episode
    lies inside the limits, and its failing state one action of 0.02 s past them), a
    velocity float32's largest value (no limit, finite bounds so that ``sample()`` works)."""
    x = 2 * X_LIMIT / 4.8
    theta = 2 * THETA_LIMIT / 0.52
    fast = float(np.finfo(np.float32).max)
    high = [x, fast, theta, fast, theta, fast] if velocities else [x, theta, theta]
    high = np.array(high, dtype=np.float64)
    return spaces.Box(-high, high, dtype=np.float64)


class DoublePoleEnv(gym.Env):
    """Double pole balancing as a Gymnasium environment (see the module documentation)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}  # noqa: RUF012 - gymnasium's API

    def __init__(
        self,
        render_mode: str | None = None,
        velocities: bool = True,
        steps: int | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise DoublePoleError(
                f"DoublePoleEnv: render_mode must be one of {self.metadata['render_modes']} "
                f"or None but got render_mode={render_mode!r}"
            )
        if type(velocities) is not bool:
            raise DoublePoleError(
                f"DoublePoleEnv: expected a bool but got velocities={velocities!r}"
            )
        if steps is None:
            steps = MARKOV_STEPS if velocities else DAMPING_STEPS
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
            raise DoublePoleError(f"DoublePoleEnv: expected steps >= 1 but got steps={steps!r}")
        self.render_mode = render_mode
        self.velocities = velocities
        self.steps = steps
        n = 6 if velocities else 3
        self.observation_space = observation_space(velocities)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        self._state = np.array(physics.START, dtype=np.float64)
        self._obs = np.empty(n)
        self._t = 0
        self._failed = False

    def _observation(self) -> np.ndarray:
        physics.observe(self._state, self.velocities, self._obs)
        return self._obs.copy()

    def _info(self) -> dict[str, Any]:
        return {"state": self._state.tolist(), "t": self._t}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Put the system in s0 (or ``options["start"]``)."""
        super().reset(seed=seed)
        options = dict(options or {})
        start = options.pop("start", None)
        if options:
            raise DoublePoleError(
                f"DoublePoleEnv.reset: unknown options {sorted(options)}; the only option "
                "is 'start'"
            )
        self._state = start_rows(start, 1)[0]
        self._t = 0
        self._failed = False
        return self._observation(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Push with 10·clip(action, −1, 1) N for 0.02 s; reward 1 while inside the limits."""
        if self._failed:
            raise DoublePoleError("DoublePoleEnv.step: the episode has ended; call reset()")
        a = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        physics.advance(self._state, physics.force(a, False))
        self._t += 1
        self._failed = bool(physics.failed(self._state))
        reward = 0.0 if self._failed else 1.0
        truncated = not self._failed and self._t >= self.steps
        return self._observation(), reward, self._failed, truncated, self._info()

    def render(self) -> np.ndarray | None:
        """The current frame, (200, 360, 3) uint8, for ``render_mode="rgb_array"``."""
        if self.render_mode != "rgb_array":
            return None
        return render_frame(self._state)


def register() -> None:
    """Register ``eantlang/DoublePole-v0`` (with the crawler's) with Gymnasium (idempotent)."""
    from ..tasks.gym import register_own

    register_own()


register()
