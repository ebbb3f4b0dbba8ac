"""Gymnasium environments as tasks: ``gym:<environment id>`` (e.g. ``gym:CartPole-v1``).

Any environment with a ``Box`` observation and a ``Box`` or ``Discrete`` action space works.
The mapping (documented in ``docs/evolution.md``):

- inputs: the observation's components, flattened, named ``o0, o1, ...``, fed unscaled;
- ``Box`` action of d components: d outputs; where both bounds are finite, output o becomes
  ``low + (tanh(o) + 1) / 2 · (high − low)``; an unbounded component takes o as it is;
- ``Discrete(n)`` action: n outputs, the action is the index of the largest (NaN loses);
- a trial is ``episodes`` episodes (default 5), each one interaction; its fitness is the
  mean return (sum of rewards) over them, so that one lucky episode decides nothing;
- a trial reaches the target when its mean return reaches ``target`` (default: the
  environment's ``reward_threshold``; without one the run spends its budget), which stops
  the run; the task is *solved* only if the champion's mean return over
  :data:`TEST_EPISODES` fresh episodes reaches it too (:meth:`GymTask.test`, recorded in
  ``summary.json`` as ``test_mean`` and ``test_episodes``);
- reproducible: episode k of row p of a batch resets its environment with seed number
  p·episodes + k drawn from ``numpy.random.SeedSequence(seed)``, made even; the test's
  seeds are odd, so training and test episodes never share a start.

This realises the reinforcement-learning setting of the seed paper (section 1, figure 1) on
standard benchmarks.  Environments are made inside :meth:`GymTask.evaluate`, so the task
itself is a small picklable value that any executor can ship to its workers.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import EantError
from ..evaluation import fpmath_arrays
from ..model import Genome
from .base import Evaluation, Task
from .options import MAX_STEPS, Int, Number, Option, TaskKind

__all__ = [
    "DEFAULT_EPISODES",
    "KIND",
    "OWN_ENVS",
    "TEST_EPISODES",
    "GymTask",
    "GymTaskError",
    "register_own",
]

#: Episodes per trial unless given (``--episodes``).
DEFAULT_EPISODES = 5
#: Fresh episodes of the held-out test of a run's champion.
TEST_EPISODES = 100

#: The schema of a ``gym:<id>`` task's options; ``target`` and ``max_steps`` left out are
#: the environment's own (its reward threshold, its step limit).
SCHEMA: tuple[Option, ...] = (
    Option("target", Number(), None, "the return that solves", "--target", "RETURN"),
    Option(
        "max_steps",
        Int(1, MAX_STEPS, "a number of steps"),
        None,
        "the most steps of an episode",
        "--steps",
        "N",
    ),
    Option(
        "episodes",
        Int(1, 10_000, "a number of episodes"),
        DEFAULT_EPISODES,
        "episodes per trial; the fitness is their mean return",
        "--episodes",
        "K",
    ),
)


def _make(name: str, options: dict, allow_imports: bool) -> GymTask:
    return GymTask(name[4:], allow_imports=allow_imports, **options)


#: Gymnasium's environments in the registry of tasks: ``gym:<environment id>``.
KIND = TaskKind("gym", SCHEMA, _make, prefix=True)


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

    Gymnasium >= 1.0 loads no plugin entry points, so a ``gym:eantlang/...`` task calls this
    before making its environment, and ``import eantlang.envs`` calls it too."""
    import gymnasium as gym

    from .crawler import CrawlerParams

    steps = {"eantlang/Crawler-v0": CrawlerParams().steps}
    for env_id, entry_point in OWN_ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, max_episode_steps=steps.get(env_id))


def _check_id(env_id: str, allow_imports: bool) -> None:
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


class GymTask(Task):
    """A Gymnasium environment as a task of :mod:`eantlang.tasks.base`.

    ``target``: the return that solves the task (default: the environment's
    ``reward_threshold``, None if it has none); ``max_steps``: cap on the steps of an
    episode (default: the environment's own limit); ``episodes``: episodes per trial, its
    fitness their mean return (default :data:`DEFAULT_EPISODES`).
    """

    activation = "linear"
    fitness_unit = "return per episode"

    def __init__(
        self,
        env_id: str,
        *,
        target: float | None = None,
        max_steps: int | None = None,
        episodes: int | None = None,
        allow_imports: bool = False,
    ) -> None:
        if not isinstance(env_id, str) or not env_id:
            raise GymTaskError(f"gym: expected an environment id but got {env_id!r}")
        _check_id(env_id, allow_imports)
        if max_steps is not None and (
            isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1
        ):
            raise GymTaskError(f"gym: expected max_steps >= 1 but got max_steps={max_steps!r}")
        if target is not None and (
            isinstance(target, bool)
            or not isinstance(target, (int, float))
            or not math.isfinite(target)
        ):
            raise GymTaskError(f"gym: expected a finite target but got target={target!r}")
        if episodes is not None and (
            isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1
        ):
            raise GymTaskError(f"gym: expected episodes >= 1 but got episodes={episodes!r}")
        self.env_id = env_id
        self.max_steps = max_steps
        self.episodes = DEFAULT_EPISODES if episodes is None else episodes
        self.name = f"gym:{env_id}"
        env = self._make()
        try:
            obs, act = env.observation_space, env.action_space
            self._spaces(obs, act)
            threshold = env.spec.reward_threshold if env.spec is not None else None
        finally:
            env.close()
        self._target_option = None if target is None else float(target)
        self.target = self._target_option if target is not None else threshold
        self.inputs = tuple(f"o{i}" for i in range(int(np.prod(obs.shape))))
        if self._discrete:
            self.outputs = int(act.n)
        else:
            self.outputs = int(np.prod(act.shape))
            low = np.asarray(act.low, dtype=np.float64).reshape(-1)
            high = np.asarray(act.high, dtype=np.float64).reshape(-1)
            self._bounded = np.isfinite(low) & np.isfinite(high)
            self._low = np.where(self._bounded, low, 0.0)
            self._span = np.where(self._bounded, high - low, 1.0)
            self._shape = act.shape

    @property
    def options(self) -> dict[str, object]:
        """The options to rebuild this task with :func:`eantlang.tasks.registry.make_task`."""
        out: dict[str, object] = {}
        if self._target_option is not None:
            out["target"] = self._target_option
        if self.max_steps is not None:
            out["max_steps"] = self.max_steps
        out["episodes"] = self.episodes
        return out

    def __repr__(self) -> str:
        return (
            f"GymTask({self.env_id!r}, target={self.target!r}, max_steps={self.max_steps!r}, "
            f"episodes={self.episodes!r})"
        )

    def _make(self):
        import gymnasium as gym

        kwargs = {} if self.max_steps is None else {"max_episode_steps": self.max_steps}
        if self.env_id in OWN_ENVS:
            register_own()
        try:
            return gym.make(self.env_id, **kwargs)
        except Exception as exc:  # gymnasium raises several kinds for unknown ids
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise GymTaskError(f"gym: cannot make environment {self.env_id!r}: {first}") from None

    def _spaces(self, obs, act) -> None:
        from gymnasium import spaces

        if not isinstance(obs, spaces.Box):
            raise GymTaskError(
                f"gym: {self.env_id} has a {type(obs).__name__} observation space; "
                "only Box observations are supported"
            )
        if isinstance(act, spaces.Discrete):
            self._discrete = True
        elif isinstance(act, spaces.Box):
            self._discrete = False
        else:
            raise GymTaskError(
                f"gym: {self.env_id} has a {type(act).__name__} action space; "
                "only Box and Discrete actions are supported"
            )

    def action(self, out: np.ndarray):
        """The environment action for one row of network outputs (the documented mapping)."""
        out = np.asarray(out, dtype=np.float64)
        if self._discrete:
            return int(np.argmax(np.where(np.isnan(out), -np.inf, out)))
        o = np.nan_to_num(out, nan=0.0)
        squashed = self._low + (fpmath_arrays.tanh_array(o) + 1.0) / 2.0 * self._span
        return np.where(self._bounded, squashed, o).reshape(self._shape).astype(np.float32)

    def evaluate(self, genome: Genome, weights: np.ndarray, seed: int) -> Evaluation:
        """:attr:`episodes` episodes per row of ``weights`` (P, len(genome)), all stepped in
        lockstep; fitness is the mean return, solved where it reaches :attr:`target`."""
        w = np.asarray(weights, dtype=np.float64)
        k = self.episodes
        seeds = np.random.SeedSequence(int(seed)).generate_state(w.shape[0] * k, dtype=np.uint32)
        returns = self.returns(genome, np.repeat(w, k, axis=0), seeds & ~np.uint32(1))
        mean = returns.reshape(-1, k).mean(axis=1)
        solved = np.zeros(len(mean), dtype=bool) if self.target is None else mean >= self.target
        return Evaluation(mean, solved)

    def test(self, genome: Genome, seed: int, episodes: int = TEST_EPISODES) -> dict:
        """The held-out test of a run's champion: its mean return over ``episodes`` fresh
        episodes (odd seeds, drawn apart from training's), and whether it reaches
        :attr:`target` (``passed``; False without a target)."""
        seeds = np.random.SeedSequence([int(seed), 7]).generate_state(episodes, dtype=np.uint32)
        w = np.asarray(genome.weights, dtype=np.float64)[None, :]
        returns = self.returns(genome, np.repeat(w, episodes, axis=0), seeds | np.uint32(1))
        mean = float(np.mean(returns))
        return {
            "test_mean": mean,
            "test_min": float(np.min(returns)),
            "test_episodes": episodes,
            "passed": self.target is not None and mean >= self.target,
        }

    def returns(self, genome: Genome, weights: np.ndarray, seeds: np.ndarray) -> np.ndarray:
        """The return of one episode per row of ``weights``, row p started from ``seeds[p]``."""
        from ..evaluation import Network

        w = np.asarray(weights, dtype=np.float64)
        if w.ndim != 2 or w.shape[1] != len(genome):
            raise GymTaskError(f"gym: expected weights of shape (P, {len(genome)}), got {w.shape}")
        if genome.n_outputs != self.outputs:
            raise GymTaskError(
                f"gym: {self.env_id} needs {self.outputs} outputs but the network has "
                f"{genome.n_outputs}"
            )
        unknown = [n for n in genome.inputs if n not in self.inputs]
        if unknown:
            raise GymTaskError(f"gym: the network reads input {unknown[0]!r}, not an observation")
        columns = np.array([self.inputs.index(n) for n in genome.inputs], dtype=np.intp)
        p = w.shape[0]
        envs = [self._make() for _ in range(p)]
        try:
            obs = np.zeros((p, len(self.inputs)))
            for i, env in enumerate(envs):
                o, _ = env.reset(seed=int(seeds[i]))
                obs[i] = np.asarray(o, dtype=np.float64).reshape(-1)
            returns = np.zeros(p)
            alive = np.ones(p, dtype=bool)
            network = Network(genome, weights=w)
            while alive.any():
                out = np.asarray(network.step(obs[:, columns]), dtype=np.float64).reshape(p, -1)
                for i in np.flatnonzero(alive):
                    o, r, terminated, truncated, _ = envs[i].step(self.action(out[i]))
                    returns[i] += float(r)
                    obs[i] = np.asarray(o, dtype=np.float64).reshape(-1)
                    if terminated or truncated:
                        alive[i] = False
        finally:
            for env in envs:
                env.close()
        return returns
