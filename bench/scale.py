"""Episodes per second of evolution on Gymnasium tasks, by workers, executor and vector mode.

::

    .venv/bin/python bench/scale.py --json                 # small: about 2-3 minutes
    .venv/bin/python bench/scale.py --size full --json     # larger budgets, longer episodes
    .venv/bin/python bench/scale.py --envs CartPole-v1 --workers 1 2 4

Needs the ``mujoco`` extra for Swimmer-v5 (``pip install -e '.[mujoco,test]'``), ``distributed``
(the ``dask`` extra) for the Dask rows and neat-python (the ``bench`` extra) for its rows.

For each environment (CartPole-v1, Swimmer-v5) every run spends a whole budget of episodes
(the target is set out of reach, so no trial solves and no champion test runs during the
run), and the figure is its episodes per second: training episodes divided by the wall
time from the run's start to the end of its last generation (observer hooks; the final
held-out test of the champion, 100 episodes in the main process, is not timed).  Before
the timed runs of an executor a short run warms it up (the compiled kernel loaded, the
environment's modules imported, the workers started), as a long run is warm.  Episodes
per second compare methods fairly where episodes have one length (Swimmer-v5: no
termination, every episode runs its steps); on CartPole-v1 a better controller's episodes
are longer, so its figure is lower for the same speed.  Runs:

- EANT (:func:`eantlang.evolve`, default settings) with ``--workers`` N: 1 in process, N > 1
  a ``ProcessPoolExecutor(N)``; at 1 and at the largest N with ``vector="sync"`` and
  ``vector="none"`` (the batch's episodes side by side in ``gymnasium.vector`` with the
  compiled kernel, or one environment at a time with the numpy network);
- EANT on a local Dask cluster of N worker processes of one thread each
  (``distributed.LocalCluster(n_workers=N, threads_per_worker=1)``,
  ``client.get_executor()`` passed to ``evolve``), for the largest N;
- neat-python 2.0.0 with the configuration of ``bench/gym.py`` (population 25, recurrent
  networks, the same action mapping, episodes of the same even seeds' kind), its
  generations evaluated serially at 1 worker and by ``neat.ParallelEvaluator(N)`` at N,
  for as many generations as the budget holds (population × episodes per generation;
  one at least).

Reported per environment: each run's episodes/s, the speed-up over one worker and the
efficiency (speed-up / workers) of EANT's process pool and of Dask, the vector mode's
speed-up, and EANT's episodes/s over neat-python's at equal workers.  The JSON's top level
carries ``efficiency_2_workers`` and ``eant_vs_neat_episodes_per_s`` for the MuJoCo task
(Swimmer-v5; targets: at least 0.8 and at least 1), ``dask_overhead`` (Dask's per-task
microseconds and bytes from ``bench/dask_overhead.py``'s ``measure``, when that module is
there; else null with the reason), and the machine's load average before and after (the
figures are wall times: on a loaded machine they are noisy).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench.gym import _neat_config  # noqa: E402
from eantlang.evolution import EvolutionConfig, evolve  # noqa: E402
from eantlang.evolution.observers import Observer  # noqa: E402
from eantlang.tasks.gym import GymTask  # noqa: E402

#: The sizes: per environment the budget of episodes of a run and the steps of an episode
#: (None: the environment's own, 500 for CartPole-v1, 1,000 for Swimmer-v5).
SIZES: dict[str, dict[str, tuple[int, int | None]]] = {
    "small": {"CartPole-v1": (500, None), "Swimmer-v5": (1000, 100)},
    "full": {"CartPole-v1": (3000, None), "Swimmer-v5": (2000, None)},
    "tiny": {"CartPole-v1": (60, 40), "Swimmer-v5": (30, 20)},  # for the tests
}
#: A target no trial reaches: every run spends its whole budget.
UNREACHED = 1e12


class _Clock(Observer):
    """Wall time from the run's start to the end of its last generation, and the episodes
    counted by then."""

    def __init__(self) -> None:
        self.start = self.end = time.perf_counter()
        self.episodes = 0

    def started(self, state) -> None:
        self.start = time.perf_counter()

    def generation(self, state, record) -> None:
        self.end = time.perf_counter()
        self.episodes = record.interactions


def _task(env_id: str, steps: int | None, vector: str) -> GymTask:
    return GymTask(env_id, target=UNREACHED, max_steps=steps, vector=vector)


def eant_run(
    env_id: str, steps: int | None, budget: int, *, workers: int, vector: str, executor=None
) -> dict[str, Any]:
    """One EANT run of ``budget`` episodes: its episodes per second.  ``executor``: the
    pool of ``workers`` (None at 1 worker: in process), warmed up before by
    :func:`warm_up`."""
    task = _task(env_id, steps, vector)
    clock = _Clock()
    evolve(task, EvolutionConfig(budget=budget), seed=0, executor=executor, observers=[clock])
    seconds = clock.end - clock.start
    kind = _kind(executor)
    return {
        "method": "EANT",
        "workers": workers,
        "executor": kind,
        "vector": vector,
        "episodes": clock.episodes,
        "seconds": round(seconds, 3),
        "episodes_per_s": round(clock.episodes / seconds, 2),
    }


def _kind(executor) -> str:
    if executor is None:
        return "none"
    return "dask" if "distributed" in type(executor).__module__ else "process"


def warm_up(env_id: str, steps: int | None, executor=None) -> None:
    """A short run, so that the timed ones find the compiled kernel loaded, the
    environment's modules imported and the workers started (as in a long run)."""
    for vector in ("sync", "none"):
        evolve(_task(env_id, steps, vector), EvolutionConfig(budget=60), seed=1, executor=executor)


# -- neat-python -------------------------------------------------------------------------

_NEAT: dict[str, Any] = {}


def _neat_episodes(genome, config) -> float:
    """The mean return of ``genome`` over the run's episodes per trial (module globals set
    before the worker pool forks), one environment kept per process."""
    import neat

    task: GymTask = _NEAT["task"]
    env = _NEAT.get("env")
    if env is None:
        env = _NEAT["env"] = task._make()
    net = neat.nn.RecurrentNetwork.create(genome, config)
    seeds = np.random.SeedSequence([_NEAT["seed"], genome.key]).generate_state(
        task.episodes, dtype=np.uint32
    ) & ~np.uint32(1)
    total = 0.0
    for seed in seeds:
        obs, _ = env.reset(seed=int(seed))
        net.reset()
        done = False
        while not done:
            out = np.asarray(net.activate(np.asarray(obs, dtype=float).reshape(-1).tolist()))
            obs, r, terminated, truncated, _ = env.step(task.action(out))
            total += float(r)
            done = terminated or truncated
    return total / len(seeds)


def _serial(genomes, config) -> None:
    for _, g in genomes:
        g.fitness = _neat_episodes(g, config)


def neat_run(env_id: str, steps: int | None, budget: int, *, workers: int) -> dict[str, Any]:
    """neat-python for the generations ``budget`` holds: its episodes per second."""
    import neat

    task = _task(env_id, steps, "none")
    with tempfile.TemporaryDirectory() as tmp:
        config = _neat_config(task, Path(tmp) / "neat.cfg")
    _NEAT.clear()
    _NEAT.update(task=task, seed=0)
    population = neat.Population(config, seed=0)
    size = config.pop_size
    generations = max(1, budget // (size * task.episodes))
    evaluator = neat.ParallelEvaluator(workers, _neat_episodes) if workers > 1 else None
    counted = {"episodes": 0}

    def fitness(genomes, cfg) -> None:
        if evaluator is None:
            _serial(genomes, cfg)
        else:
            evaluator.evaluate(genomes, cfg)
        counted["episodes"] += len(genomes) * task.episodes

    began = time.perf_counter()
    try:
        population.run(fitness, generations)
    finally:
        if evaluator is not None:
            evaluator.close()
    seconds = time.perf_counter() - began
    return {
        "method": "neat-python",
        "workers": workers,
        "executor": "process" if workers > 1 else "none",
        "vector": "none",
        "episodes": counted["episodes"],
        "seconds": round(seconds, 3),
        "episodes_per_s": round(counted["episodes"] / seconds, 2),
    }


# -- the measurement ---------------------------------------------------------------------


def _dask_overhead(client) -> dict[str, Any]:
    """Dask's per-task cost from ``bench/dask_overhead.py`` when it is there."""
    try:
        from bench.dask_overhead import measure
    except ImportError as exc:
        return {"figures": None, "reason": f"bench/dask_overhead.py not importable: {exc}"}
    return {"figures": measure(n_tasks=300, client=client, repeat=2)}


def _pick(runs: list[dict], **where: Any) -> dict | None:
    return next((r for r in runs if all(r[k] == v for k, v in where.items())), None)


def _ratios(runs: list[dict], most: int) -> dict[str, Any]:
    one = _pick(runs, method="EANT", workers=1, vector="sync", executor="none")
    out: dict[str, Any] = {}
    if one is None:
        return out
    base = one["episodes_per_s"]
    for executor in ("process", "dask"):
        r = _pick(runs, method="EANT", workers=most, vector="sync", executor=executor)
        if r is not None and most > 1:
            speed = r["episodes_per_s"] / base
            out[f"{executor}_speedup_{most}_workers"] = round(speed, 3)
            out[f"{executor}_efficiency_{most}_workers"] = round(speed / most, 3)
    none = _pick(runs, method="EANT", workers=1, vector="none")
    if none is not None:
        out["vector_sync_over_none_1_worker"] = round(base / none["episodes_per_s"], 3)
    for workers in sorted({r["workers"] for r in runs}):
        pool = "none" if workers == 1 else "process"
        eant = _pick(runs, method="EANT", workers=workers, vector="sync", executor=pool)
        neat = _pick(runs, method="neat-python", workers=workers)
        if eant is not None and neat is not None:
            out[f"eant_vs_neat_{workers}_workers"] = round(
                eant["episodes_per_s"] / neat["episodes_per_s"], 3
            )
    return out


def measure(
    envs: list[str], size: str, workers: list[int], *, dask: bool, neat: bool, log=print
) -> dict[str, Any]:
    """Every run of the module docstring; returns the JSON's figures."""
    most = max(workers)
    figures: dict[str, Any] = {
        "size": size,
        "load_average_before": " ".join(f"{x:.2f}" for x in os.getloadavg()),
        "cpus": os.cpu_count(),
        "envs": {},
    }
    client = cluster = None
    if dask and most > 1:
        import distributed

        cluster = distributed.LocalCluster(
            n_workers=most, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = distributed.Client(cluster, set_as_default=False)
    pools = {w: ProcessPoolExecutor(w) for w in workers if w > 1}
    try:
        for env_id in envs:
            budget, steps = SIZES[size][env_id]
            runs = []
            executors = [(1, None), *pools.items()]
            if client is not None:
                executors.append((most, client.get_executor()))
            for w, executor in executors:
                warm_up(env_id, steps, executor)
                both = executor is None or (w == most and _kind(executor) == "process")
                for vector in ("sync", "none") if both else ("sync",):
                    runs.append(
                        eant_run(env_id, steps, budget, workers=w, vector=vector, executor=executor)
                    )
                    log(env_id, runs[-1])
            if neat:
                for w in workers:
                    runs.append(neat_run(env_id, steps, budget, workers=w))
                    log(env_id, runs[-1])
            figures["envs"][env_id] = {
                "budget": budget,
                "steps": steps,
                "runs": runs,
                **_ratios(runs, most),
            }
        if client is not None:
            figures["dask_overhead"] = _dask_overhead(client)
        else:
            figures["dask_overhead"] = {"figures": None, "reason": "no Dask cluster (--no-dask)"}
    finally:
        for pool in pools.values():
            pool.shutdown()
        if client is not None:
            client.close()
            cluster.close()
    mujoco = figures["envs"].get("Swimmer-v5", {})
    figures["efficiency_2_workers"] = mujoco.get("process_efficiency_2_workers")
    figures["eant_vs_neat_episodes_per_s"] = mujoco.get("eant_vs_neat_2_workers")
    figures["load_average_after"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    figures["versions"] = {"python": platform.python_version()}
    return figures


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--envs", nargs="+", default=["CartPole-v1", "Swimmer-v5"])
    ap.add_argument("--size", choices=sorted(SIZES), default="small", help="default small")
    ap.add_argument("--workers", nargs="+", type=int, default=[1, 2], help="default 1 2")
    ap.add_argument("--no-dask", action="store_true", help="no Dask cluster rows")
    ap.add_argument("--no-neat", action="store_true", help="no neat-python rows")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args(argv)
    unknown = [e for e in args.envs if e not in SIZES[args.size]]
    if unknown or 1 not in args.workers:
        what = f"unknown environment {unknown[0]}" if unknown else "--workers must include 1"
        print(f"scale.py: error: {what}", file=sys.stderr)
        return 2

    def log(*parts: Any) -> None:
        print(*parts, file=sys.stderr)

    figures = measure(
        args.envs, args.size, args.workers, dask=not args.no_dask, neat=not args.no_neat, log=log
    )
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        for env_id, f in figures["envs"].items():
            print(f"{env_id} (budget {f['budget']}, steps {f['steps']}):")
            for r in f["runs"]:
                print(
                    f"  {r['method']:12} workers {r['workers']} {r['executor']:8} "
                    f"vector {r['vector']:5} {r['episodes_per_s']:10.1f} episodes/s"
                )
            for k, v in f.items():
                if k not in ("budget", "steps", "runs"):
                    print(f"  {k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
