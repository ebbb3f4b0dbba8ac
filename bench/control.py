"""EANT, EANT2 and baselines on control tasks (MuJoCo, Box2D), on the gym protocol.

    .venv/bin/python bench/control.py --out /tmp/control.json            # every env, 5 seeds
    .venv/bin/python bench/control.py --envs Swimmer-v5 --methods eant random \\
        --budget 200 --seeds 1 --out /tmp/control.json                     # a quick check

Every method gets the same episode budget per environment (``--budget``, episodes) and the
same seeds (0..N-1), on the protocol of ``docs/gym.md`` (:mod:`eantlang.tasks.gym`): a
trial is ``--episodes`` seeded episodes, its fitness their mean return, every episode one
interaction; a trial solves only when its network also passes the held-out test (100 fresh
episodes, the same for every network); each run's champion is reported with that test.

Methods:

- ``eant``: :func:`eantlang.evolve` with ``EvolutionConfig(budget=...)`` (EANT's
  self-adaptive ES);
- ``eant2``: the same with ``strategy="cmaes"`` (EANT2's CMA-ES);
- ``cmaes``: CMA-ES on a fixed network (one linear output neuron per action component
  reading every observation: :mod:`bench.baselines.cmaes_fixed`, the project's CMA-ES with
  restarts), weights started at the engine's scale 1;
- ``neat``: neat-python (:func:`bench.gym.neat_run`: population 25, recurrent networks);
- ``random``: random search over the weights of that fixed network
  (:mod:`bench.baselines.random_search`).

The fixed-network methods count trials; each trial is ``--episodes`` episodes, so they get
``budget // episodes`` trials: the same episodes.  Rows ``{env, method, seed, episodes,
test_mean, ...}`` (``episodes`` the training episodes used) go to ``--out`` as JSON,
rewritten after every run (a run already in the file is skipped), and every EANT champion
beside it as ``ENV.SEED.eant`` (``eant``) and ``ENV.SEED.eant2.eant`` (``eant2``).  An
environment is written ``ID`` or ``ID:key=value,...`` for its constructor's arguments
(``LunarLander-v3:continuous=true``), the values JSON.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from eantlang.evolution import EvolutionConfig, evolve
from eantlang.language.parser import loads
from eantlang.language.printer import dumps
from eantlang.tasks.gym import GymTask

ENVS = (
    "Swimmer-v5",
    "Hopper-v5",
    "HalfCheetah-v5",
    "InvertedDoublePendulum-v5",
    "LunarLander-v3:continuous=true",
    "BipedalWalker-v3",
)
METHODS = ("eant", "eant2", "cmaes", "neat", "random")


def parse_env(text: str) -> tuple[str, dict]:
    """``ID`` or ``ID:key=value,...`` -> (id, constructor arguments)."""
    env_id, _, rest = text.partition(":")
    kwargs = {}
    for item in filter(None, rest.split(",")):
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"bench/control.py: error: {text!r}: expected key=value in {item!r}")
        kwargs[key] = json.loads(value)
    return env_id, kwargs


def _name(text: str) -> str:
    return text.replace("/", "_").replace(":", "_").replace(",", "_").replace("=", "-")


def _task(env: str, episodes: int) -> GymTask:
    env_id, kwargs = parse_env(env)
    return GymTask(env_id, episodes=episodes, env_kwargs=kwargs or None)


def _eant(env: str, seed: int, budget: int, episodes: int, strategy: str, out: Path) -> dict:
    task = _task(env, episodes)
    r = evolve(task, EvolutionConfig(budget=budget, strategy=strategy), seed=seed)
    suffix = "" if strategy == "es" else ".eant2"
    champion = out.parent / f"{_name(env)}.{seed}{suffix}.eant"
    champion.write_text(dumps([r.best.replace(name=f"champion_{seed}")]))
    test = r.test or task.test(r.best)
    return {
        "solved": bool(r.solved),
        "episodes": int(r.interactions),
        "train_best": float(r.best_fitness),
        "test_mean": test["test_mean"],
        "size": len(r.best),
        "champion": champion.name,
    }


def _fixed(env: str, seed: int, budget: int, episodes: int, method: str) -> dict:
    from bench.baselines import cmaes_fixed, random_search

    task = _task(env, episodes)
    trials = max(1, budget // episodes)
    if method == "cmaes":
        record = cmaes_fixed.run(task, seed, trials, scale=1.0)
    else:
        record = random_search.run(task, seed, trials, scale=1.0)
    best = loads(record.info["genome"])[0]
    return {
        "solved": bool(record.solved),
        "episodes": int(record.trials) * episodes,
        "train_best": float(record.best_fitness),
        "test_mean": task.test(best)["test_mean"],
        "size": len(best),
    }


def _neat(env: str, seed: int, budget: int, episodes: int) -> dict:
    from bench.gym import neat_run

    env_id, kwargs = parse_env(env)
    run = neat_run(env_id, seed, budget, episodes, env_kwargs=kwargs or None)
    return {
        "solved": run["solved"],
        "episodes": run["interactions"],
        "train_best": run["train_best"],
        "test_mean": run["test_mean"],
        "size": run["size"],
    }


def one_run(env: str, method: str, seed: int, budget: int, episodes: int, out: Path) -> dict:
    """One row: ``method`` on ``env`` with ``seed`` and ``budget`` episodes."""
    began = time.perf_counter()
    if method in ("eant", "eant2"):
        facts = _eant(env, seed, budget, episodes, "es" if method == "eant" else "cmaes", out)
    elif method in ("cmaes", "random"):
        facts = _fixed(env, seed, budget, episodes, method)
    elif method == "neat":
        facts = _neat(env, seed, budget, episodes)
    else:
        raise SystemExit(f"bench/control.py: error: unknown method {method!r} ({METHODS})")
    return {
        "env": env,
        "method": method,
        "seed": seed,
        **facts,
        "seconds": round(time.perf_counter() - began, 2),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--envs", nargs="+", default=list(ENVS))
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    p.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 (default 5)")
    p.add_argument("--budget", type=int, default=20_000, help="episodes per run")
    p.add_argument("--episodes", type=int, default=5, help="episodes per trial")
    p.add_argument("--out", required=True, help="the JSON file of the rows")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    if out.exists():
        with contextlib.suppress(ValueError, OSError):
            rows = json.loads(out.read_text())["rows"]
    done = {(r["env"], r["method"], r["seed"]) for r in rows}
    for env in args.envs:
        for method in args.methods:
            for seed in range(args.seeds):
                if (env, method, seed) in done:
                    continue
                row = one_run(env, method, seed, args.budget, args.episodes, out)
                rows.append(row)
                print(json.dumps(row), flush=True)
                protocol = {k: v for k, v in vars(args).items() if k != "out"}
                tmp = out.with_name(out.name + ".tmp")
                tmp.write_text(json.dumps({"protocol": protocol, "rows": rows}, indent=1) + "\n")
                tmp.replace(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
