"""EANT, EANT2 and baselines on control tasks (MuJoCo, Box2D), on the gym protocol.

    MUJOCO_GL=egl .venv/bin/python bench/control.py --jobs 2 --out /tmp/control.json
    .venv/bin/python bench/control.py --envs Swimmer-v5 --methods eant random \\
        --budget 200 --seeds 1 --out /tmp/control.json                     # a quick check
    .venv/bin/python bench/control.py --table bench/results/control.json   # the docs' table
    .venv/bin/python bench/control.py --plot docs/control.png bench/results/control.json

Every method gets the same episode budget per environment and the same seeds
(``--first``..``--first + --seeds - 1``), on the protocol of ``docs/gym.md``
(:mod:`eantlang.tasks.gym`): a trial is K seeded episodes, its fitness their mean return,
every episode one interaction; a trial solves only when its network also passes the
held-out test (100 fresh episodes, the same for every network); each run's champion is
reported with that test.  The budget and K of each environment are :data:`PLAN`'s unless
``--budget`` / ``--episodes`` are given.

Methods:

- ``eant``: :func:`eantlang.evolve` with ``EvolutionConfig(budget=...)`` (EANT's
  self-adaptive ES);
- ``eant2``: the same with ``strategy="cmaes"`` (EANT2's CMA-ES);
- ``cmaes``: CMA-ES on a fixed network (one linear output neuron per action component
  reading every observation: :mod:`bench.baselines.cmaes_fixed`, the project's CMA-ES with
  restarts), weights started at scale 1, step size ``sigma0`` 1;
- ``neat``: neat-python (:func:`bench.gym.neat_run`: population 25, recurrent networks);
- ``random``: random search over the weights of that fixed network, scale 1
  (:mod:`bench.baselines.random_search`).

``--set METHOD.KEY=VALUE`` changes one setting of one method (repeatable): for ``eant`` and
``eant2`` any :class:`~eantlang.evolution.EvolutionConfig` field, for ``cmaes``
``sigma0`` and ``scale``, for ``random`` ``scale``, for ``neat`` any key of its
configuration file; ``--tuned FILE`` gives settings per environment and method, a JSON
object ``{env: {method: {key: value}}}`` (``bench/results/control-tuned.json``, chosen on
tuning seeds: docs/control.md).  Every run's settings are recorded in the file's
``protocol``.

The fixed-network methods count trials; each trial is K episodes, so they get
``budget // K`` trials: the same episodes.  Rows ``{env, method, seed, episodes,
test_mean, curve, ...}`` (``episodes`` the training episodes used, ``curve`` the pairs
(episodes so far, best trial so far) where the best changed) go to ``--out`` as JSON in a
fixed order, rewritten after every run (a run already in the file is skipped); every EANT
champion is written beside it as ``ENV.SEED.eant`` (``eant``) and ``ENV.SEED.eant2.eant``
(``eant2``).  ``--jobs N`` runs N rows at once in worker processes (each row is one seeded
run, so the rows do not depend on N).  An environment is written ``ID`` or
``ID:key=value,...`` for its constructor's arguments (``LunarLander-v3:continuous=true``),
the values JSON.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import json
import math
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from eantlang.evolution import EvolutionConfig, evolve
from eantlang.language.parser import loads
from eantlang.language.printer import dumps
from eantlang.tasks.gym import GymTask

#: Environment -> (episode budget of a run, episodes per trial K): the table's sizing
#: (docs/control.md, "How the budgets were sized").
PLAN = {
    "Swimmer-v5": (1_200, 1),
    "Hopper-v5": (2_500, 1),
    "HalfCheetah-v5": (2_000, 1),
    "InvertedDoublePendulum-v5": (15_000, 5),
    "LunarLander-v3:continuous=true": (10_000, 5),
    "BipedalWalker-v3": (1_200, 1),
}
ENVS = tuple(PLAN)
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


def parse_sets(items: list[str]) -> dict[str, dict]:
    """``METHOD.KEY=VALUE`` items -> {method: {key: value}} (values JSON, else strings)."""
    out: dict[str, dict] = {}
    for item in items:
        name, sep, value = item.partition("=")
        method, dot, key = name.partition(".")
        if not sep or not dot or method not in METHODS:
            raise SystemExit(f"bench/control.py: error: --set {item!r}: expected METHOD.KEY=VALUE")
        try:
            out.setdefault(method, {})[key] = json.loads(value)
        except ValueError:
            out.setdefault(method, {})[key] = value
    return out


def _name(text: str) -> str:
    return text.replace("/", "_").replace(":", "_").replace(",", "_").replace("=", "-")


def _task(env: str, episodes: int) -> GymTask:
    env_id, kwargs = parse_env(env)
    return GymTask(env_id, episodes=episodes, env_kwargs=kwargs or None)


def _thin(curve) -> list[list[float]]:
    from bench.baselines import thin_curve

    return [[int(n), float(f)] for n, f in thin_curve(list(curve)) if not math.isnan(f)]


def _grew(genome, outputs: int) -> bool:
    """Whether a champion has more than the minimal structure: a hidden neuron or a jumper."""
    from eantlang.genes import ForwardJumper, Neuron, RecurrentJumper

    neurons = sum(isinstance(g, Neuron) for g in genome)
    return neurons > outputs or any(isinstance(g, ForwardJumper | RecurrentJumper) for g in genome)


def _eant(env, seed, budget, episodes, strategy, out, settings) -> dict:
    task = _task(env, episodes)
    config = EvolutionConfig(budget=budget, strategy=strategy, **settings)
    r = evolve(task, config, seed=seed)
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
        "grew": _grew(r.best, task.outputs),
        "champion": champion.name,
        "curve": _thin((h.interactions, h.best_fitness) for h in r.history),
    }


def _fixed(env, seed, budget, episodes, method, settings) -> dict:
    from bench.baselines import cmaes_fixed, random_search

    task = _task(env, episodes)
    trials = max(1, budget // episodes)
    options = {"scale": 1.0, **settings}
    if method == "cmaes":
        record = cmaes_fixed.run(task, seed, trials, **options)
    else:
        record = random_search.run(task, seed, trials, **options)
    best = loads(record.info["genome"])[0]
    return {
        "solved": bool(record.solved),
        "episodes": int(record.trials) * episodes,
        "train_best": float(record.best_fitness),
        "test_mean": task.test(best)["test_mean"],
        "size": len(best),
        "curve": _thin((n * episodes, f) for n, f in record.curve),
    }


def _neat(env, seed, budget, episodes, settings) -> dict:
    from bench.gym import neat_run

    env_id, kwargs = parse_env(env)
    run = neat_run(env_id, seed, budget, episodes, env_kwargs=kwargs or None, settings=settings)
    return {
        "solved": run["solved"],
        "episodes": run["interactions"],
        "train_best": run["train_best"],
        "test_mean": run["test_mean"],
        "size": run["size"],
        "curve": _thin(run["curve"]),
    }


def one_run(
    env: str,
    method: str,
    seed: int,
    budget: int,
    episodes: int,
    out: Path,
    settings: dict | None = None,
) -> dict:
    """One row: ``method`` on ``env`` with ``seed``, ``budget`` episodes, trials of
    ``episodes`` episodes and the method's ``settings``."""
    settings = settings or {}
    began = time.perf_counter()
    if method in ("eant", "eant2"):
        strategy = "es" if method == "eant" else "cmaes"
        facts = _eant(env, seed, budget, episodes, strategy, out, settings)
    elif method in ("cmaes", "random"):
        facts = _fixed(env, seed, budget, episodes, method, settings)
    elif method == "neat":
        facts = _neat(env, seed, budget, episodes, settings)
    else:
        raise SystemExit(f"bench/control.py: error: unknown method {method!r} ({METHODS})")
    return {
        "env": env,
        "method": method,
        "seed": seed,
        **facts,
        "seconds": round(time.perf_counter() - began, 2),
    }


def _plan(args) -> dict[str, tuple[int, int]]:
    plan = {}
    for env in args.envs:
        budget, k = PLAN.get(env, (20_000, 5))
        budget, k = args.budget or budget, args.episodes or k
        plan[env] = (max(k, round(budget * args.fraction / k) * k), k)
    return plan


#: The settings of the fixed-network methods (their ``run`` functions' keywords).
FIXED_SETTINGS = {"cmaes": {"sigma0", "scale", "popsize_factor"}, "random": {"scale"}}


def _read_tuned(path: str) -> dict:
    try:
        tuned = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise SystemExit(f"bench/control.py: error: --tuned {path}: {exc}") from None
    if not isinstance(tuned, dict) or not all(
        isinstance(v, dict) and all(isinstance(m, dict) for m in v.values()) for v in tuned.values()
    ):
        raise SystemExit(
            f"bench/control.py: error: --tuned {path}: expected {{env: {{method: {{key: value}}}}}}"
        )
    return tuned


def _check_settings(method: str, settings: dict) -> None:
    """A method's settings, refused in one line when it does not take them (neat-python's
    are checked against its configuration file when its run starts)."""
    problem = None
    if method in ("eant", "eant2"):
        try:
            EvolutionConfig(budget=1_000, **settings)
        except (TypeError, ValueError) as exc:
            problem = str(exc)
    elif method in FIXED_SETTINGS:
        unknown = sorted(set(settings) - FIXED_SETTINGS[method])
        if unknown:
            problem = f"{method} takes {sorted(FIXED_SETTINGS[method])}, not {unknown[0]!r}"
    if problem:
        raise SystemExit(f"bench/control.py: error: {method} settings {settings}: {problem}")


def run_table(args) -> int:
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    if out.exists():
        with contextlib.suppress(ValueError, OSError, KeyError):
            rows = json.loads(out.read_text())["rows"]
    plan = _plan(args)
    sets = parse_sets(args.set)
    tuned = _read_tuned(args.tuned) if args.tuned else {}
    unknown = sorted(set(tuned) - set(args.envs))
    if unknown:
        raise SystemExit(f"bench/control.py: error: --tuned names {unknown[0]!r}, not in --envs")

    def settings(env: str, method: str) -> dict:
        return {**sets.get(method, {}), **tuned.get(env, {}).get(method, {})}

    for env in args.envs:  # a bad setting is one line before any run, not a traceback after
        for method in args.methods:
            _check_settings(method, settings(env, method))

    order = [
        (e, m, s)
        for e in args.envs
        for m in args.methods
        for s in range(args.first, args.first + args.seeds)
    ]
    rank = {key: i for i, key in enumerate(order)}
    done = {(r["env"], r["method"], r["seed"]) for r in rows}
    todo = [key for key in order if key not in done]
    protocol = {
        "envs": args.envs,
        "methods": args.methods,
        "seeds": list(range(args.first, args.first + args.seeds)),
        "budget": {e: b for e, (b, _) in plan.items()},
        "episodes": {e: k for e, (_, k) in plan.items()},
        "settings": {e: {m: settings(e, m) for m in args.methods} for e in args.envs},
    }

    def save(row: dict) -> None:
        rows.append(row)
        rows.sort(key=lambda r: rank.get((r["env"], r["method"], r["seed"]), len(rank)))
        print(json.dumps({k: v for k, v in row.items() if k != "curve"}), flush=True)
        tmp = out.with_name(out.name + ".tmp")
        tmp.write_text(json.dumps({"protocol": protocol, "rows": rows}, indent=1) + "\n")
        tmp.replace(out)

    def arguments(key: tuple[str, str, int]) -> tuple:
        env, method, seed = key
        budget, k = plan[env]
        return (env, method, seed, budget, k, out, settings(env, method))

    if args.jobs <= 1:
        for key in todo:
            save(one_run(*arguments(key)))
        return 0
    with concurrent.futures.ProcessPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(one_run, *arguments(key)) for key in todo]
        for future in concurrent.futures.as_completed(futures):
            save(future.result())
    return 0


def summarise(rows: list[dict]) -> dict:
    """Per (env, method): the test means' mean, sd, min, max, the runs at the threshold
    and their episodes."""
    import gymnasium

    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["env"], r["method"]), []).append(r)
    out = {}
    for (env, method), rs in groups.items():
        target = gymnasium.spec(parse_env(env)[0]).reward_threshold  # no environment made
        means = [r["test_mean"] for r in rs]
        reached = [r for r in rs if target is not None and r["test_mean"] >= target]
        out[(env, method)] = {
            "runs": len(rs),
            "mean": statistics.fmean(means),
            "sd": statistics.stdev(means) if len(means) > 1 else 0.0,
            "min": min(means),
            "max": max(means),
            "target": target,
            "reached": len(reached),
            "reached_episodes": [r["episodes"] for r in reached],
            "grew": sum(bool(r.get("grew")) for r in rs),
        }
    return out


def table(rows: list[dict]) -> str:
    """The docs' Markdown table of the rows."""
    lines = [
        "| environment | method | test mean | sd | range over seeds | at threshold | episodes |",
        "|---|---|---|---|---|---|---|",
    ]
    last = None
    for (env, method), s in summarise(rows).items():
        reached = f"{s['reached']}/{s['runs']}" if s["target"] is not None else "—"
        episodes = "; ".join(f"{n:,}" for n in s["reached_episodes"]) or "—"
        lines.append(
            f"| {env if env != last else ''} | {method} | {s['mean']:,.1f} | {s['sd']:,.1f} "
            f"| {s['min']:,.1f} – {s['max']:,.1f} | {reached} | {episodes} |"
        )
        last = env
    return "\n".join(lines)


def plot(path: str, rows: list[dict]) -> None:
    """Learning curves: per environment, each method's best trial so far against the
    training episodes, the mean over seeds of the step curves."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    envs = list(dict.fromkeys(r["env"] for r in rows))
    cols = min(3, len(envs))
    lines = math.ceil(len(envs) / cols)
    fig, axes = plt.subplots(lines, cols, figsize=(5 * cols, 3.6 * lines), squeeze=False)
    for ax, env in zip(axes.flat, envs, strict=False):
        mine = [r for r in rows if r["env"] == env]
        end = max(max((p[0] for p in r["curve"]), default=0) for r in mine) or 1
        grid = np.linspace(0, end, 200)
        for method in METHODS:
            curves = [r["curve"] for r in mine if r["method"] == method and r["curve"]]
            if not curves:
                continue
            ys = []
            for c in curves:
                xs, fs = np.array([p[0] for p in c]), np.array([p[1] for p in c])
                idx = np.searchsorted(xs, grid, side="right") - 1
                y = np.where(idx >= 0, fs[np.clip(idx, 0, None)], np.nan)
                ys.append(np.where(grid > xs[-1], fs[-1], y))
            with warnings.catch_warnings():  # before a run's first trial: no value yet
                warnings.simplefilter("ignore", RuntimeWarning)
                ax.plot(grid, np.nanmean(np.array(ys), axis=0), label=method)
        ax.set_title(env.replace(":continuous=true", " (continuous)"), fontsize=10)
        ax.set_xlabel("training episodes")
        ax.set_ylabel("best trial's return (mean over seeds)")
    for ax in list(axes.flat)[len(envs) :]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--envs", nargs="+", default=list(ENVS))
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    p.add_argument("--seeds", type=int, default=3, help="how many seeds (default 3)")
    p.add_argument("--first", type=int, default=0, help="the first seed (default 0)")
    p.add_argument("--budget", type=int, help="episodes per run (default: PLAN's)")
    p.add_argument("--episodes", type=int, help="episodes per trial (default: PLAN's)")
    p.add_argument("--fraction", type=float, default=1.0, help="run this part of each budget")
    p.add_argument("--set", action="append", default=[], metavar="METHOD.KEY=VALUE")
    p.add_argument(
        "--tuned", metavar="JSON", help="a file {env: {method: {key: value}}} of settings"
    )
    p.add_argument("--jobs", type=int, default=1, help="rows run at once (default 1)")
    p.add_argument("--out", help="the JSON file of the rows")
    p.add_argument("--table", metavar="ROWS", help="print the Markdown table of a rows file")
    p.add_argument("--plot", nargs=2, metavar=("PNG", "ROWS"), help="draw the learning curves")
    args = p.parse_args(argv)
    if args.table:
        print(table(json.loads(Path(args.table).read_text())["rows"]))
        return 0
    if args.plot:
        plot(args.plot[0], json.loads(Path(args.plot[1]).read_text())["rows"])
        return 0
    if not args.out:
        p.error("--out is required to run the table")
    return run_table(args)


if __name__ == "__main__":
    sys.exit(main())
