"""Episodes of a Gymnasium environment run side by side, for :class:`~.gym.GymTask`.

Every episode of a batch (all its structures, weight rows and episodes) is one *slot* of a
``gymnasium.vector`` environment: :class:`gymnasium.vector.SyncVectorEnv` in this process
(``vector="sync"``) or :class:`gymnasium.vector.AsyncVectorEnv`, one process per slot
(``vector="async"``).  Each environment step is one ``step`` of the vector environment and
one call of the compiled kernel (:func:`eantlang.evaluation.kernel.run_pairs`) for the
networks of every slot.

The vector environment runs with ``autoreset_mode=DISABLED``: nothing is reset behind the
task's back.  Each sub-environment is wrapped in :class:`_Held`, which reports the end of
its episode in ``info["ended"]`` instead of ``terminated``/``truncated`` and then stands
still (it is not stepped again, its reward is 0) until the task resets it with the seed of
the next episode waiting for a slot (``reset(seed=..., options={"reset_mask": ...})``).  So
every episode starts from exactly the seed it has one episode at a time, runs exactly its
own steps, and its return is the same sum of the same rewards in the same order.

The environments are kept per process (:data:`_MADE` the in-process ones, :data:`_KEPT` a
few across-process vector environments), so that a task shipped to a worker process with
every generation does not make its environments again.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import multiprocessing
import os
import signal
import threading
from collections import OrderedDict
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv

from ..evaluation import Network
from ..model import Genome
from .gymenv import REMADE_ON_RESET, GymTaskError

__all__ = ["ASYNC_SLOTS", "SYNC_SLOTS", "run_one_by_one", "run_vector"]

#: Slots of an in-process vector environment, at most (more episodes wait for a slot).
SYNC_SLOTS = 32
#: Slots (processes) of an across-process vector environment, at most: the CPUs.
ASYNC_SLOTS = max(1, os.cpu_count() or 1)
#: Across-process vector environments kept per process, at most.
_KEEP = 4
_KEPT: OrderedDict[tuple, Any] = OrderedDict()
#: In-process environments kept per process, by environment id, step limit and thread (a
#: thread pool's threads never share one).
_MADE: dict[tuple, list[Any]] = {}


class _Held(gym.Wrapper):
    """A sub-environment whose episode's end is reported in ``info["ended"]``, after which
    it is not stepped again (its reward 0, its observation the last) until it is reset.

    With ``remake`` (for the environments of :data:`~.gymenv.REMADE_ON_RESET`), every reset
    but the first closes the environment and starts the episode in a new one made by
    ``remake()``."""

    def __init__(self, env: Any, remake: Callable[[], Any] | None = None) -> None:
        super().__init__(env)
        self._over = False
        self._last: Any = None
        self._remake = remake
        self._fresh = True  # never reset: as new as a remade one

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._over = False
        if self._remake is not None and not self._fresh:
            self.env.close()
            self.env = self._remake()
        self._fresh = False
        obs, _ = self.env.reset(seed=seed, options=options)
        return obs, {}

    def step(self, action: Any):
        if self._over:
            return self._last, 0.0, False, False, {}
        obs, reward, terminated, truncated, _ = self.env.step(action)
        if terminated or truncated:
            self._over = True
            self._last = obs
            return obs, reward, False, False, {"ended": True}
        return obs, reward, False, False, {}


def _held_env(make: Callable[[], Any]) -> _Held:
    env = make()
    spec = getattr(env, "spec", None)
    return _Held(env, make if spec is not None and spec.id in REMADE_ON_RESET else None)


def _held_env_in_child(make: Callable[[], Any]) -> _Held:
    """:func:`_held_env` in a process of an ``AsyncVectorEnv``: a forked child inherits its
    parent's signal handlers (``eant evolve`` turns SIGTERM into a stop with a resume hint),
    which are not its own: SIGTERM ends it, SIGINT is its parent's to handle."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    return _held_env(make)


def _given(env: Any) -> Any:
    return env


def _vector(key: tuple, make: Callable[[], Any], mode: str, slots: int) -> Any:
    """A vector environment of ``slots`` sub-environments for ``key``: in process, a
    ``SyncVectorEnv`` over environments kept per process (:data:`_MADE`, made once: making
    a MuJoCo environment costs about 15 ms); across processes, a kept ``AsyncVectorEnv``
    (:data:`_KEPT`, the oldest closed)."""
    if mode == "sync":
        made = _MADE.setdefault((*key, threading.get_ident()), [])
        while len(made) < slots:
            made.append(_held_env(make))
        fns = [functools.partial(_given, env) for env in made[:slots]]
        return SyncVectorEnv(fns, copy=False, autoreset_mode=AutoresetMode.DISABLED)
    if multiprocessing.current_process().daemon:
        raise GymTaskError(
            "gym: vector 'async' starts processes, which this daemonic process (a Dask "
            "worker's, a multiprocessing pool's) cannot: use vector 'sync'"
        )
    key = (*key, slots)
    env = _KEPT.get(key)
    if env is not None:
        _KEPT.move_to_end(key)
        return env
    fns = [functools.partial(_held_env_in_child, make)] * slots
    env = AsyncVectorEnv(fns, copy=False, autoreset_mode=AutoresetMode.DISABLED)
    _KEPT[key] = env
    while len(_KEPT) > _KEEP:
        _KEPT.popitem(last=False)[1].close()
    return env


@atexit.register
def _close_kept() -> None:
    while _KEPT:
        env = _KEPT.popitem()[1]
        # At exit its processes may be gone already (a worker pool ending): nothing to say.
        with contextlib.suppress(OSError, EOFError):
            env.close(terminate=True)
    while _MADE:
        for env in _MADE.popitem()[1]:
            env.close()


def run_vector(
    key: tuple,
    make: Callable[[], Any],
    mode: str,
    step: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    state_size: int,
    seeds: np.ndarray,
    pairs: np.ndarray,
) -> np.ndarray:
    """The return of every episode e, started with seed ``seeds[e]``, of the network of
    pair ``pairs[e]``, in the vector environment of ``key`` (``mode`` "sync" or "async";
    ``make()`` makes one environment).

    ``step(x, slot_pairs, state)`` gives the actions (one row per slot) for the
    observations ``x`` (slots, inputs, float64) of the slots' pairs from their recurrent
    states ``state`` (slots, ``state_size``), updated in place."""
    n = len(seeds)
    returns = np.zeros(n)
    if n == 0:
        return returns
    slots = min(n, SYNC_SLOTS if mode == "sync" else ASYNC_SLOTS)
    env = _vector((*key, mode), make, mode, slots)
    episode = np.arange(slots)  # the episode each slot runs; -1: none left for it
    state = np.zeros((slots, state_size))
    obs, _ = env.reset(
        seed=[int(s) for s in seeds[:slots]], options={"reset_mask": np.ones(slots, dtype=bool)}
    )
    waiting = slots
    while True:
        running = episode >= 0
        if not running.any():
            return returns
        x = np.asarray(obs, dtype=np.float64).reshape(slots, -1)
        actions = step(x, pairs[np.where(running, episode, 0)], state)
        obs, reward, _, _, info = env.step(actions)
        returns[episode[running]] += reward[running]
        ended = info.get("_ended")
        if ended is None or not (ended := ended & running).any():
            continue
        done = np.flatnonzero(ended)
        fresh = done[: max(0, n - waiting)]
        episode[done] = -1
        if len(fresh):
            episode[fresh] = np.arange(waiting, waiting + len(fresh))
            state[fresh] = 0.0
            seed: list[int | None] = [None] * slots
            for s in fresh:
                seed[s] = int(seeds[episode[s]])
            mask = np.zeros(slots, dtype=bool)
            mask[fresh] = True
            obs, _ = env.reset(seed=seed, options={"reset_mask": mask})
            waiting += len(fresh)


def run_one_by_one(
    make: Callable[[], Any],
    action: Callable[[np.ndarray], Any],
    genome: Genome,
    inputs: Sequence[str],
    w: np.ndarray,
    seeds: np.ndarray,
) -> np.ndarray:
    """The return of one episode per row of ``w`` (genome ``genome``'s weights, fed the
    observation components ``inputs`` by name), row p started from ``seeds[p]``: every
    environment stepped in turn (``vector="none"``, the reference), the networks by the numpy
    :class:`~eantlang.evaluation.Network`, ``action`` mapping one row of outputs."""
    columns = np.array([inputs.index(n) for n in genome.inputs], dtype=np.intp)
    p = w.shape[0]
    envs = [make() for _ in range(p)]
    try:
        obs = np.zeros((p, len(inputs)))
        for i, env in enumerate(envs):
            o, _ = env.reset(seed=int(seeds[i]))
            obs[i] = np.asarray(o, dtype=np.float64).reshape(-1)
        returns = np.zeros(p)
        alive = np.ones(p, dtype=bool)
        network = Network(genome, weights=w)
        while alive.any():
            out = np.asarray(network.step(obs[:, columns]), dtype=np.float64).reshape(p, -1)
            for i in np.flatnonzero(alive):
                o, r, terminated, truncated, _ = envs[i].step(action(out[i]))
                returns[i] += float(r)
                obs[i] = np.asarray(o, dtype=np.float64).reshape(-1)
                if terminated or truncated:
                    alive[i] = False
    finally:
        for env in envs:
            env.close()
    return returns
