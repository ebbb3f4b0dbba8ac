"""EANT against neat-python on Gymnasium tasks, on one honest protocol.

    .venv/bin/python bench/gym.py                          # 4 environments, 10 seeds each
    .venv/bin/python bench/gym.py --envs CartPole-v1 --seeds 3 --budget 500
    .venv/bin/python bench/gym.py --table bench/results/gym-*.json   # the docs' table

The protocol, the same for both methods (:mod:`eantlang.tasks.gym`):

- a trial is ``--episodes`` seeded episodes (default 5), its fitness their mean return;
  every episode is one interaction; a trial whose mean reaches the environment's
  ``reward_threshold`` (none for Pendulum-v1: the whole budget) has its network tested on
  100 fresh episodes (the same odd seeds for every network; training's are even), and the
  run stops at the first trial whose test mean reaches the threshold too (solved), or when
  ``--budget`` interactions are spent; the test episodes are not counted in the budget
  (each run's ``tests`` says how many networks were tested, 100 episodes each);
- the run's champion (the solving trial's controller, else the best trial's) is reported
  with its test.

EANT runs :func:`eantlang.evolve` with its defaults.  neat-python runs its own loop with a
configuration built from ``bench/baselines/neat_crawler.cfg`` (pop_size 25, recurrent
networks, tanh outputs) for the environment's inputs and outputs; its networks drive the
environment through the same action mapping as EANT's (:meth:`GymTask.action`).

Prints, per environment and method: runs solved (test), mean test return, mean
interactions, and writes every run to ``--out`` as JSON.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from bench.baselines.neat_crawler import load_config
from eantlang.evolution import EvolutionConfig, evolve
from eantlang.tasks.gym import TEST_ENTROPY, TEST_EPISODES, GymTask
from eantlang.tasks.gymenv import REMADE_ON_RESET

ENVS = ("CartPole-v1", "Acrobot-v1", "MountainCarContinuous-v0", "Pendulum-v1")
NEAT_TEMPLATE = Path(__file__).with_name("baselines") / "neat_crawler.cfg"


def eant_run(env_id: str, seed: int, budget: int, episodes: int) -> dict:
    """One EANT run under the protocol."""
    task = GymTask(env_id, episodes=episodes)
    began = time.perf_counter()
    r = evolve(task, EvolutionConfig(budget=budget), seed=seed)
    test = r.test or {}
    return {
        "method": "EANT",
        "env": env_id,
        "seed": seed,
        "solved": bool(r.solved),
        "interactions": int(r.interactions),
        "train_best": float(r.best_fitness),
        "test_mean": test.get("test_mean"),
        "test_min": test.get("test_min"),
        "tests": task.tests_run,
        "size": len(r.best),
        "seconds": round(time.perf_counter() - began, 1),
    }


class _Spent(Exception):
    pass


def _neat_config(task: GymTask, path: Path, settings: dict | None = None):
    import re

    text = NEAT_TEMPLATE.read_text()
    for key, value in (settings or {}).items():
        text, n = re.subn(rf"(?m)^{re.escape(key)}\s*=.*$", f"{key} = {value}", text)
        if n != 1:
            raise SystemExit(f"bench/gym.py: error: no neat-python setting {key!r}")
    text = re.sub(r"(?m)^num_inputs\s*=.*$", f"num_inputs = {len(task.inputs)}", text)
    text = re.sub(r"(?m)^num_outputs\s*=.*$", f"num_outputs = {task.outputs}", text)
    path.write_text(text)
    return load_config(path)


def _episode_return(task: GymTask, net, seed: int, env=None) -> float:
    """One episode's return; ``env`` an environment of ``task`` to reuse (a reset with a
    seed starts it afresh), else one is made for the episode."""
    own = env is None
    env = task._make() if own else env
    try:
        obs, _ = env.reset(seed=int(seed))
        net.reset()
        total, done = 0.0, False
        while not done:
            out = np.asarray(net.activate(np.asarray(obs, dtype=float).reshape(-1).tolist()))
            obs, r, terminated, truncated, _ = env.step(task.action(out))
            total += float(r)
            done = terminated or truncated
        return total
    finally:
        if own:
            env.close()


def _test(task: GymTask, net, env=None) -> list[float]:
    """The held-out test's returns of a neat-python network: the episodes of
    :meth:`GymTask.test` (the same odd seeds for every network)."""
    seeds = np.random.SeedSequence(TEST_ENTROPY).generate_state(TEST_EPISODES, dtype=np.uint32)
    return [_episode_return(task, net, s | 1, env) for s in seeds]


def neat_run(
    env_id: str,
    seed: int,
    budget: int,
    episodes: int,
    env_kwargs: dict | None = None,
    settings: dict | None = None,
) -> dict:
    """One neat-python run under the protocol (trials of ``episodes`` even-seeded episodes;
    the champion tested on 100 odd-seeded ones); ``env_kwargs`` the environment's
    constructor arguments, ``settings`` keys of the configuration file to change.  The
    result's ``curve`` holds (episodes so far, best trial so far) where the best changed, and
    at the end."""
    import neat

    task = GymTask(env_id, episodes=episodes, env_kwargs=env_kwargs)
    began = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        config = _neat_config(task, Path(tmp) / "neat.cfg", settings)
    random.seed(seed)
    population = neat.Population(config, seed=seed)
    state = {"used": 0, "best": -np.inf, "champion": None, "solved": False, "tests": 0}
    curve: list[tuple[int, float]] = []
    streams = np.random.SeedSequence([seed, 3])
    # One environment for the run, except where a reset does not start afresh.
    env = None if env_id in REMADE_ON_RESET else task._make()

    def fitness(items, cfg) -> None:
        for _, g in items:
            if budget - state["used"] < episodes:
                raise _Spent
            net = neat.nn.RecurrentNetwork.create(g, cfg)
            seeds = streams.spawn(1)[0].generate_state(episodes, dtype=np.uint32) & ~np.uint32(1)
            mean = float(np.mean([_episode_return(task, net, s, env) for s in seeds]))
            g.fitness = mean
            state["used"] += episodes
            if mean > state["best"]:
                state["best"], state["champion"] = mean, (g, cfg)
                curve.append((state["used"], mean))
            if task.target is not None and mean >= task.target:
                # As EANT's trials: solving needs the test too, else the run goes on.
                returns = _test(task, neat.nn.RecurrentNetwork.create(g, cfg), env)
                state["tests"] += 1
                if float(np.mean(returns)) >= task.target:
                    state["champion"], state["solved"] = (g, cfg), True
                    state["returns"] = returns
                    raise _Spent

    try:
        with contextlib.suppress(_Spent):
            population.run(fitness, None)
        g, cfg = state["champion"]
        returns = state.get("returns") or _test(task, neat.nn.RecurrentNetwork.create(g, cfg), env)
    finally:
        if env is not None:
            env.close()
    curve.append((state["used"], state["best"]))
    mean = float(np.mean(returns))
    passed = task.target is not None and mean >= task.target
    return {
        "method": "neat-python",
        "env": env_id,
        "seed": seed,
        "solved": bool(state["solved"] and passed),
        "interactions": int(state["used"]),
        "train_best": float(state["best"]),
        "test_mean": mean,
        "test_min": float(np.min(returns)),
        "tests": state["tests"],
        "size": len(g.connections),
        "curve": curve,
        "seconds": round(time.perf_counter() - began, 1),
    }


def table(runs: list[dict]) -> str:
    """A Markdown table: per environment and method, solved, test mean, interactions."""
    lines = [
        "| environment | method | runs | solved (test) | mean test return | mean interactions |",
        "|---|---|---|---|---|---|",
    ]
    keys = sorted(
        {(r["env"], r["method"]) for r in runs},
        key=lambda k: (ENVS.index(k[0]) if k[0] in ENVS else 99, k[1]),
    )
    for env, method in keys:
        rs = [r for r in runs if r["env"] == env and r["method"] == method]
        solved = sum(r["solved"] for r in rs)
        test = np.mean([r["test_mean"] for r in rs])
        inter = np.mean([r["interactions"] for r in rs])
        lines.append(
            f"| {env} | {method} | {len(rs)} | {solved}/{len(rs)} | {test:.1f} | {inter:,.0f} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--envs", nargs="+", default=list(ENVS))
    p.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default 10)")
    p.add_argument("--budget", type=int, default=2000, help="interactions per run")
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--methods", nargs="+", default=["EANT", "neat-python"])
    p.add_argument("--out", default="bench/results/gym.json")
    p.add_argument(
        "--table",
        nargs="+",
        metavar="JSON",
        help="print the Markdown table of these result files and run nothing",
    )
    args = p.parse_args(argv)
    if args.table:
        merged = [r for f in args.table for r in json.loads(Path(f).read_text())["runs"]]
        print(table(merged), end="")
        return 0
    runs: list[dict] = []
    if os.path.exists(args.out):
        with contextlib.suppress(ValueError, OSError):
            runs = json.loads(Path(args.out).read_text())["runs"]
    done = {(r["env"], r["method"], r["seed"]) for r in runs}
    for env in args.envs:
        for method in args.methods:
            for seed in range(args.seeds):
                if (env, method, seed) in done:
                    continue
                run = (eant_run if method == "EANT" else neat_run)(
                    env, seed, args.budget, args.episodes
                )
                runs.append(run)
                print(json.dumps(run), flush=True)
                Path(args.out).write_text(
                    json.dumps({"protocol": vars(args), "runs": runs}, indent=1) + "\n"
                )
    print(table(runs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
