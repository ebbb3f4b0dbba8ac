"""Gymnasium environments as tasks: ``gym:<environment id>`` (e.g. ``gym:CartPole-v1``).

Any environment with a ``Box`` observation and a ``Box`` or ``Discrete`` action space works.
The mapping (documented in ``docs/gym.md``):

- inputs: the observation's components, flattened, named ``o0, o1, ...``, fed unscaled;
- ``Box`` action of d components: d outputs; where both bounds are finite, output o becomes
  ``low + (tanh(o) + 1) / 2 · (high − low)``; an unbounded component takes o as it is; the
  action has the action space's dtype;
- ``Discrete(n)`` action: n outputs, the action is the index of the largest (NaN loses);
- a trial is ``episodes`` episodes (default 5), each one interaction; its fitness is the
  mean return (sum of rewards) over them, so that one lucky episode decides nothing;
- a trial *solves* the task when its mean return reaches ``target`` (default: the
  environment's ``reward_threshold``; without one no trial solves and the run spends its
  budget) **and** its network passes the held-out test (:meth:`GymTask.test`): a mean
  return of at least ``target`` over :data:`TEST_EPISODES` fresh episodes.  The first
  solving trial ends the run; a trial that reaches the target but fails the test does not,
  and the run goes on.  The test's episodes are not trials: the budget and ``interactions``
  count training episodes (docs/gym.md says so and what the tests cost);
- reproducible: episode k of row p of a batch resets its environment with seed number
  p·episodes + k drawn from ``numpy.random.SeedSequence(seed)``, made even; the test's
  seeds are the same odd ones for every network (:data:`TEST_ENTROPY`), so training and
  test episodes never share a start and every network is tested on the same episodes;
- ``vector`` (default ``"sync"``): a batch's episodes run side by side in a
  ``gymnasium.vector`` environment, in process (``"sync"``) or one process per slot
  (``"async"``), the networks evaluated by the compiled kernel in one call per environment
  step (:mod:`.episodes`); ``"none"`` steps one environment at a time with the numpy
  network.  All three give the same returns, bit for bit.
- ``env_kwargs`` (default none): keyword arguments of the environment's constructor
  (``{"continuous": True}`` for LunarLander-v3), checked against its signature where it
  tells (:func:`.gymenv.check_kwargs`), recorded in :attr:`GymTask.options` only when
  given.  No observation is scaled: the network sees what the environment returns.

This realises the reinforcement-learning setting of the seed paper (section 1, figure 1) on
standard benchmarks.  Environments are made where the episodes run, so the task itself is a
small picklable value that any executor can ship to its workers.
"""

from __future__ import annotations

import functools
import math
from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..evaluation import fpmath_arrays
from ..model import Genome
from .base import Evaluation, Task, network_key
from .gymenv import (
    MUJOCO_HINT,
    OWN_ENVS,
    GymTaskError,
    check_id,
    check_kwargs,
    make_env,
    register_own,
)
from .options import MAX_STEPS, Choice, Int, Kwargs, Number, Option, TaskKind

__all__ = [
    "DEFAULT_EPISODES",
    "KIND",
    "MUJOCO_HINT",
    "OWN_ENVS",
    "TEST_ENTROPY",
    "TEST_EPISODES",
    "VECTOR_MODES",
    "GymTask",
    "GymTaskError",
    "make_env",
    "register_own",
]

#: Episodes per trial unless given (``--episodes``).
DEFAULT_EPISODES = 5
#: Fresh episodes of the held-out test of a network.
TEST_EPISODES = 100
#: The entropy of the test's seeds (``numpy.random.SeedSequence(TEST_ENTROPY)``, made odd):
#: the same episodes for every network of every run.
TEST_ENTROPY = 7
#: Tested networks a task keeps the test of (the oldest dropped).
_KNOWN = 1024

#: The ways to run a batch's episodes (``vector``): a ``gymnasium.vector`` environment in
#: process, one across processes, or one environment at a time in a Python loop.
VECTOR_MODES: tuple[str, ...] = ("sync", "async", "none")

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
    Option(
        "vector",
        Choice(VECTOR_MODES, "a way to run episodes"),
        "sync",
        "run a batch's episodes in a gymnasium.vector environment in process (sync), across "
        "processes (async), or one at a time (none); the same returns",
        "--vector",
    ),
    Option(
        "env_kwargs",
        Kwargs(),
        None,
        "keyword arguments of the environment's constructor, a JSON object of scalars "
        '(e.g. {"continuous": true})',
        "--env-kwargs",
        "JSON",
    ),
)


def _make(name: str, options: dict, allow_imports: bool) -> GymTask:
    return GymTask(name[4:], allow_imports=allow_imports, **options)


#: Gymnasium's environments in the registry of tasks: ``gym:<environment id>``.
KIND = TaskKind("gym", SCHEMA, _make, prefix=True)



class GymTask(Task):
    """A Gymnasium environment as a task of :mod:`eantlang.tasks.base`.

    ``target``: the return that solves the task (default: the environment's
    ``reward_threshold``, None if it has none); ``max_steps``: cap on the steps of an
    episode (default: the environment's own limit); ``episodes``: episodes per trial, its
    fitness their mean return (default :data:`DEFAULT_EPISODES`); ``vector``: how a batch's
    episodes run (:data:`~.episodes.VECTOR_MODES`, default ``"sync"``).
    """

    activation = "linear"
    fitness_unit = "return per episode"
    interaction_unit = "episodes"

    def __init__(
        self,
        env_id: str,
        *,
        target: float | None = None,
        max_steps: int | None = None,
        episodes: int | None = None,
        vector: str = "sync",
        env_kwargs: dict[str, Any] | None = None,
        allow_imports: bool = False,
    ) -> None:
        if not isinstance(env_id, str) or not env_id:
            raise GymTaskError(f"gym: expected an environment id but got {env_id!r}")
        check_id(env_id, allow_imports)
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
        if vector not in VECTOR_MODES:
            raise GymTaskError(
                f"gym: expected vector in {', '.join(VECTOR_MODES)} but got vector={vector!r}"
            )
        try:
            kwargs = Kwargs().check({} if env_kwargs is None else env_kwargs)
        except ValueError as exc:
            raise GymTaskError(f"gym: env_kwargs: {exc}") from None
        check_kwargs(env_id, kwargs)
        self.env_id = env_id
        #: Keyword arguments of the environment's constructor (sorted; empty: none given).
        self.env_kwargs = kwargs
        self.max_steps = max_steps
        self.episodes = DEFAULT_EPISODES if episodes is None else episodes
        self.vector = vector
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
        self._dtype = np.dtype(act.dtype) if act.dtype is not None else np.dtype(np.int64)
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
        #: The tests this task object ran (networks, in this process; bench/ reads it).
        self.tests_run = 0
        self._tested: OrderedDict[tuple, dict[str, Any]] = OrderedDict()

    @property
    def options(self) -> dict[str, object]:
        """The options to rebuild this task with :func:`eantlang.tasks.registry.make_task`."""
        out: dict[str, object] = {}
        if self._target_option is not None:
            out["target"] = self._target_option
        if self.max_steps is not None:
            out["max_steps"] = self.max_steps
        out["episodes"] = self.episodes
        out["vector"] = self.vector
        if self.env_kwargs:  # recorded only when given: other runs' settings unchanged
            out["env_kwargs"] = dict(self.env_kwargs)
        return out

    def __repr__(self) -> str:
        return (
            f"GymTask({self.env_id!r}, target={self.target!r}, max_steps={self.max_steps!r}, "
            f"episodes={self.episodes!r}, vector={self.vector!r}, env_kwargs={self.env_kwargs!r})"
        )

    def _make(self, render_mode: str | None = None):
        return make_env(self.env_id, self.max_steps, self.env_kwargs, render_mode)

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
        return self.actions(out.reshape(1, -1))[0]

    def actions(self, out: np.ndarray) -> np.ndarray:
        """The actions of rows of network outputs (rows, outputs): :meth:`action` of each."""
        out = np.asarray(out, dtype=np.float64)
        if self._discrete:
            return np.argmax(np.where(np.isnan(out), -np.inf, out), axis=1)
        o = np.nan_to_num(out, nan=0.0)
        squashed = self._low + (fpmath_arrays.tanh_array(o) + 1.0) / 2.0 * self._span
        mapped = np.where(self._bounded, squashed, o)
        return mapped.reshape(len(out), *self._shape).astype(self._dtype)

    # -- the protocol ----------------------------------------------------------------------

    def evaluate(self, genome: Genome, weights: np.ndarray, seed: int) -> Evaluation:
        """:attr:`episodes` episodes per row of ``weights`` (P, len(genome)); fitness is the
        mean return, solved where it reaches :attr:`target` and the row's network passes
        :meth:`test` (the first such row: those after it do not count)."""
        return self.evaluate_many([genome], [weights], [seed])[0]

    def evaluate_many(
        self,
        genomes: Sequence[Genome],
        weights_list: Sequence[np.ndarray],
        seeds: Sequence[int],
    ) -> list[Evaluation]:
        """:meth:`evaluate` of several structures, every episode of all of them side by
        side (one vector environment, one kernel call per step)."""
        if not len(genomes) == len(weights_list) == len(seeds):
            raise ValueError(
                "evaluate_many: expected as many weight batches and seeds as genomes but got "
                f"{len(genomes)} genomes, {len(weights_list)} batches, {len(seeds)} seeds"
            )
        k = self.episodes
        ws = [np.asarray(w, dtype=np.float64) for w in weights_list]
        starts = [
            np.random.SeedSequence(int(s)).generate_state(len(w) * k, dtype=np.uint32)
            & ~np.uint32(1)
            for w, s in zip(ws, seeds, strict=True)
        ]
        returns = self._returns(genomes, ws, starts, repeat=k)
        out = []
        at = 0
        for genome, w in zip(genomes, ws, strict=True):
            mean = returns[at : at + len(w) * k].reshape(-1, k).mean(axis=1)
            at += len(w) * k
            solved = np.zeros(len(mean), dtype=bool)
            if self.target is not None:
                for i in np.flatnonzero(mean >= self.target):
                    if self.test(genome.with_weights(w[i]))["passed"]:
                        solved[i] = True
                        break  # the first solving trial; those after it do not count
            out.append(Evaluation(mean, solved))
        return out

    def test(self, genome: Genome, seed: int = 0, episodes: int = TEST_EPISODES) -> dict:
        """The held-out test of a network (its own weights): its mean return over
        ``episodes`` fresh episodes, the same for every network (odd seeds from
        :data:`TEST_ENTROPY`, apart from training's even ones), and whether it reaches
        :attr:`target` (``passed``; False without a target).  ``seed`` (the run's) is not
        used: the test is a function of the network alone, so a run's champion gets the
        result that decided its trial, in any process.  Kept per network: run once."""
        key = (network_key(genome), episodes)
        known = self._tested.get(key)
        if known is not None:
            return dict(known)
        seeds = np.random.SeedSequence(TEST_ENTROPY).generate_state(episodes, dtype=np.uint32)
        w = np.asarray(genome.weights, dtype=np.float64)[None, :]
        returns = self._returns([genome], [w], [seeds | np.uint32(1)], repeat=episodes)
        self.tests_run += 1
        mean = float(np.mean(returns))
        out = {
            "test_mean": mean,
            "test_min": float(np.min(returns)),
            "test_episodes": episodes,
            "passed": self.target is not None and mean >= self.target,
        }
        self._tested[key] = out
        if len(self._tested) > _KNOWN:
            self._tested.popitem(last=False)
        return dict(out)

    def __getstate__(self):
        plain, proxies = super().__getstate__()
        return {**plain, "_tested": OrderedDict()}, proxies

    # -- running episodes ------------------------------------------------------------------

    def returns(self, genome: Genome, weights: np.ndarray, seeds: np.ndarray) -> np.ndarray:
        """The return of one episode per row of ``weights``, row p started from ``seeds[p]``."""
        w = np.asarray(weights, dtype=np.float64)
        return self._returns([genome], [w], [np.asarray(seeds)], repeat=1)

    def _check(self, genome: Genome, w: np.ndarray) -> None:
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

    def _returns(
        self,
        genomes: Sequence[Genome],
        ws: Sequence[np.ndarray],
        seeds: Sequence[np.ndarray],
        *,
        repeat: int,
    ) -> np.ndarray:
        """The returns of the episodes of every (genome, weight row) pair, ``repeat`` per
        pair, pair j's episodes started from ``seeds[genome][j·repeat:]``, in that order."""
        for genome, w in zip(genomes, ws, strict=True):
            self._check(genome, w)
        every = np.concatenate([np.asarray(s) for s in seeds]) if seeds else np.zeros(0)
        if self.vector == "none" or not all(np.isfinite(w).all() for w in ws):
            from .episodes import run_one_by_one

            parts = [
                run_one_by_one(
                    self._make, self.action, g, self.inputs, np.repeat(w, repeat, axis=0), s
                )
                for g, w, s in zip(genomes, ws, seeds, strict=True)
            ]
            return np.concatenate(parts) if parts else np.zeros(0)
        from ..evaluation.kernel import flat_weights, pack, run_pairs
        from .episodes import run_vector

        def unfed(problem: str) -> Exception:
            return GymTaskError(f"gym: {problem}")

        packed = pack(genomes, self.inputs, fed="the observations are", unfed=unfed)
        pair_genome, pair_offset, flat = flat_weights(packed, ws)
        n_out = self.outputs

        def step(x: np.ndarray, pairs: np.ndarray, state: np.ndarray) -> np.ndarray:
            out = run_pairs(packed, (pair_genome[pairs], pair_offset[pairs], flat), x[None], state)
            return self.actions(out[0, :, :n_out])

        pairs = np.repeat(np.arange(len(pair_genome)), repeat)
        key = (self.env_id, self.max_steps, tuple(self.env_kwargs.items()))
        make = functools.partial(make_env, self.env_id, self.max_steps, self.env_kwargs)
        return run_vector(key, make, self.vector, step, packed.max_recurrent, every, pairs)
