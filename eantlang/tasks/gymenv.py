"""eantlang's own Gymnasium environments by id, and making an environment for a task.

:func:`register_own` registers ``eantlang/Crawler-v0`` and ``eantlang/DoublePole-v0`` by
entry-point name (the modules of :mod:`eantlang.envs` are imported by ``gymnasium.make``,
not here: the environments import the tasks, never the reverse); :func:`check_id` refuses
an id that would import a module or that is not registered; :func:`make_env` makes one
environment, its failures as one :class:`GymTaskError` line.
"""

from __future__ import annotations

from typing import Any

from ..errors import EantError

__all__ = ["MUJOCO_HINT", "OWN_ENVS", "GymTaskError", "check_id", "make_env", "register_own"]

#: eantlang's own environments, id -> entry point.  They are registered by name, as
#: Gymnasium registers its own: the module is imported by ``gym.make``, not here.
OWN_ENVS = {
    "eantlang/Crawler-v0": "eantlang.envs:CrawlerEnv",
    "eantlang/DoublePole-v0": "eantlang.envs.dpole:DoublePoleEnv",
}


class GymTaskError(EantError, ValueError):
    """The environment is unknown or its spaces do not fit the mapping."""


def register_own() -> None:
    """Register eantlang's environments (:data:`OWN_ENVS`) with Gymnasium; idempotent.

    Each with its ``max_episode_steps`` and ``reward_threshold``: the crawler's 50 steps
    and the return of its learned criterion, 0.8 v* per step over 50 steps (the contract's
    fitness is the mean reward, the return its sum); the double pole's 100,000 actions, all
    of which a solving controller balances (the return is the actions balanced).

    Gymnasium >= 1.0 loads no plugin entry points, so a ``gym:eantlang/...`` task calls this
    before making its environment, and ``import eantlang.envs`` calls it too."""
    import gymnasium as gym

    from .crawler import CrawlerParams, optimal_velocity
    from .dpole.spec import MARKOV_STEPS

    crawler = CrawlerParams()
    limits = {
        "eantlang/Crawler-v0": (crawler.steps, 0.8 * optimal_velocity(crawler) * crawler.steps),
        "eantlang/DoublePole-v0": (MARKOV_STEPS, float(MARKOV_STEPS)),
    }
    for env_id, entry_point in OWN_ENVS.items():
        if env_id not in gym.registry:
            steps, threshold = limits[env_id]
            gym.register(
                id=env_id,
                entry_point=entry_point,
                max_episode_steps=steps,
                reward_threshold=threshold,
            )


def make_env(env_id: str, max_steps: int | None = None) -> Any:
    """``gymnasium.make(env_id)`` (with ``max_episode_steps=max_steps`` when given), its
    failures as one :class:`GymTaskError` line; a missing MuJoCo names eantlang's extra."""
    import gymnasium as gym

    kwargs = {} if max_steps is None else {"max_episode_steps": max_steps}
    if env_id in OWN_ENVS:
        register_own()
    try:
        return gym.make(env_id, **kwargs)
    except gym.error.DependencyNotInstalled as exc:
        if "mujoco" in str(exc).lower():
            raise GymTaskError(
                f"gym: {env_id} needs MuJoCo, which is not installed; install it with: "
                f"{MUJOCO_HINT}"
            ) from None
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise GymTaskError(f"gym: cannot make environment {env_id!r}: {first}") from None
    except Exception as exc:  # gymnasium raises several kinds for unknown ids
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise GymTaskError(f"gym: cannot make environment {env_id!r}: {first}") from None


#: How to install the MuJoCo environments' dependency.
MUJOCO_HINT = "pip install 'eantlang[mujoco]'"


def check_id(env_id: str, allow_imports: bool) -> None:
    """Refuse an id that would make Gymnasium import a module (``module:Name-vN``) unless
    ``allow_imports``, and an id that is not registered: no module is ever imported
    because a name said so (ids read back from ``settings.json`` included)."""
    if ":" in env_id:
        if allow_imports:
            return
        raise GymTaskError(
            f"gym: {env_id!r} names a module to import ({env_id.split(':', 1)[0]!r}); "
            "eantlang imports no module named by a task id unless the command line allows "
            "it explicitly (--gym-module)"
        )
    import gymnasium as gym

    if env_id in OWN_ENVS:
        register_own()
    if env_id not in gym.registry:
        import difflib

        # Gymnasium's own did-you-mean is in the error of gym.make, which is not called for
        # an unknown id: the closest registered id instead (CartPol-v1: CartPole-v1).
        known = list(dict.fromkeys([*gym.registry, *OWN_ENVS]))
        close = difflib.get_close_matches(env_id, known, n=1)
        hint = f" (did you mean 'gym:{close[0]}'?)" if close else ""
        raise GymTaskError(
            f"gym: cannot make environment {env_id!r}: not a registered environment id{hint}"
        )
