"""eantlang's two Gymnasium environments: :mod:`.crawler` (``eantlang/Crawler-v0``) and
:mod:`.dpole` (``eantlang/DoublePole-v0``).

Importing this package registers both (by entry-point name: the double pole's module is
imported by ``gymnasium.make``), so that Gymnasium's ``module:id`` form works::

    import gymnasium as gym

    env = gym.make("eantlang.envs:eantlang/Crawler-v0")

``eantlang.envs:register_envs`` is the package's ``gymnasium.envs`` plugin entry point.
"""

from __future__ import annotations

from .crawler import ENV_ID, CrawlerEnv, register_envs, render_frame

__all__ = ["ENV_ID", "CrawlerEnv", "DoublePoleEnv", "register_envs", "render_frame"]


def __getattr__(name: str) -> object:
    if name == "DoublePoleEnv":  # its module compiles the double pole's physics: on use
        from .dpole import DoublePoleEnv

        return DoublePoleEnv
    raise AttributeError(f"module 'eantlang.envs' has no attribute {name!r}")
