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

__all__ = [
    "BOX2D_HINT",
    "MUJOCO_HINT",
    "OWN_ENVS",
    "REMADE_ON_RESET",
    "RESERVED_KWARGS",
    "GymTaskError",
    "check_id",
    "check_kwargs",
    "make_env",
    "register_own",
]

#: eantlang's own environments, id -> entry point.  They are registered by name, as
#: Gymnasium registers its own: the module is imported by ``gym.make``, not here.
OWN_ENVS = {
    "eantlang/Crawler-v0": "eantlang.envs:CrawlerEnv",
    "eantlang/DoublePole-v0": "eantlang.envs.dpole:DoublePoleEnv",
}


#: Environments whose ``reset(seed=...)`` does not start afresh: they keep one Box2D world
#: for their lifetime and only destroy and re-create its bodies, so the order of the world's
#: contacts, and with it an episode's last bits, depends on the episodes run before.  The
#: tasks make a new one for every episode of these (about 1 ms for BipedalWalker), so an
#: episode is a function of its seed, however the episodes are spread over workers.
REMADE_ON_RESET = frozenset({"BipedalWalker-v3", "BipedalWalkerHardcore-v3", "CarRacing-v3"})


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


def make_env(
    env_id: str,
    max_steps: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    render_mode: str | None = None,
) -> Any:
    """``gymnasium.make(env_id, **env_kwargs)`` (with ``max_episode_steps=max_steps`` and
    ``render_mode`` when given), its failures as one :class:`GymTaskError` line; a missing
    MuJoCo or Box2D names eantlang's extra."""
    import gymnasium as gym

    kwargs: dict[str, Any] = dict(env_kwargs or {})
    if max_steps is not None:
        kwargs["max_episode_steps"] = max_steps
    if render_mode is not None:
        kwargs["render_mode"] = render_mode
    if env_id in OWN_ENVS:
        register_own()
    _route_mujoco_warnings(env_id)
    try:
        return gym.make(env_id, **kwargs)
    except gym.error.DependencyNotInstalled as exc:
        text = str(exc).lower()
        for word, name, hint in (("mujoco", "MuJoCo", MUJOCO_HINT), ("box2d", "Box2D", BOX2D_HINT)):
            if word in text:
                raise GymTaskError(
                    f"gym: {env_id} needs {name}, which is not installed; install it with: {hint}"
                ) from None
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise GymTaskError(f"gym: cannot make environment {env_id!r}: {first}") from None
    except Exception as exc:  # gymnasium raises several kinds for unknown ids
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise GymTaskError(f"gym: cannot make environment {env_id!r}: {first}") from None


def _route_mujoco_warnings(env_id: str) -> None:
    """Before a MuJoCo environment is made: MuJoCo's own warnings (such as the deprecated
    ``settotalmass`` of HalfCheetah's model, at every environment made) become Python
    warnings, shown once, instead of a line on stderr per environment and a
    ``MUJOCO_LOG.TXT`` in the working directory.  A handler already installed is kept."""
    import gymnasium as gym

    try:
        entry = str(gym.spec(env_id).entry_point)
    except Exception:  # an unknown id: gym.make says so
        return
    if "mujoco" not in entry:
        return
    try:
        import mujoco
    except ImportError:  # gym.make names the extra
        return
    if mujoco.get_mju_user_warning() is None:
        mujoco.set_mju_user_warning(_mujoco_warning)


def _mujoco_warning(message: str) -> None:
    import sys
    import warnings

    text = f"MuJoCo: {message.strip()}"
    try:
        warnings.warn(text, RuntimeWarning, stacklevel=2)
    except BaseException:  # warnings as errors: an exception raised into MuJoCo aborts
        sys.stderr.write(text + "\n")


#: How to install the MuJoCo environments' dependency.
MUJOCO_HINT = "pip install 'eantlang[mujoco]'"
#: How to install the Box2D environments' dependencies (LunarLander, BipedalWalker).
BOX2D_HINT = "pip install 'eantlang[box2d]'"
#: Keywords of ``gymnasium.make`` that are not the environment's to take from
#: ``env_kwargs``: the task sets them itself (``--steps``; a trial's ``--animate``).
RESERVED_KWARGS = {
    "max_episode_steps": "give --steps (max_steps) instead",
    "render_mode": "the task renders only for an animation",
    "disable_env_checker": "the task keeps Gymnasium's checks",
    "autoreset": "the task resets its episodes itself",
    "apply_api_compatibility": "not an environment argument",
}


def check_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> None:
    """Refuse a keyword the environment's constructor does not take (where its signature
    tells: a constructor taking ``**kwargs`` is asked by making the environment) and the
    keywords of :data:`RESERVED_KWARGS`, each in one :class:`GymTaskError` line."""
    import inspect

    import gymnasium as gym

    for key in env_kwargs:
        if key in RESERVED_KWARGS:
            raise GymTaskError(
                f"gym: env_kwargs: {key!r} is not an argument of {env_id}'s constructor "
                f"here: {RESERVED_KWARGS[key]}"
            )
    if not env_kwargs or ":" in env_id:
        return
    spec = gym.spec(env_id)
    try:
        creator = spec.entry_point
        if isinstance(creator, str):
            from gymnasium.envs.registration import load_env_creator

            creator = load_env_creator(creator)
        params = inspect.signature(creator).parameters
    except gym.error.DependencyNotInstalled:
        return  # make_env says what to install
    except (TypeError, ValueError, ImportError, AttributeError):
        return  # no signature to read: making the environment decides
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return
    takes = [
        name
        for name, p in params.items()
        if p.kind in (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
        and name not in ("self", *RESERVED_KWARGS)
    ]
    for key in env_kwargs:
        if key not in takes:
            import difflib

            close = difflib.get_close_matches(key, takes, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            listed = ", ".join(takes) if takes else "no arguments"
            raise GymTaskError(
                f"gym: env_kwargs: {env_id} takes no argument {key!r} ({hint}it takes {listed})"
            )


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
