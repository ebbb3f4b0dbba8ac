"""The double pole's baselines (bench/baselines/dpole.py): their rows are the saved ones,
and the order of the generalisation test changes its cost, never its decision."""

from __future__ import annotations

import json
import random
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.baselines import dpole as baselines  # noqa: E402
from eantlang.tasks.dpole import generalization_starts  # noqa: E402

RESULTS = ROOT / "bench" / "results"
# What a run's row says, but how long it took.
TIMES = ("wall_s", "cpu_s", "task")


def saved(name: str, method: str, seed: int) -> dict:
    rows = [json.loads(line) for line in (RESULTS / name).read_text().splitlines()]
    (row,) = [r for r in rows if r["method"] == method and r["seed"] == seed]
    return {k: v for k, v in row.items() if k not in TIMES}


@pytest.mark.parametrize(
    ("run", "name", "method", "seed"),
    [
        (baselines.run_cmaes, "dpole-nv.report-0-cmaes.rows.jsonl", "cmaes", 2),
        (baselines.run_cmaes, "dpole.report-0-cmaes.rows.jsonl", "cmaes", 7),  # restarts once
        # A run that restarts from a random start after 1,000 evaluations without progress.
        (baselines.run_cmaes, "dpole-nv.report-500-cmaes.rows.jsonl", "cmaes", 542),
    ],
)
def test_a_run_gives_its_saved_row(run, name, method, seed):
    task = name.split(".")[0]
    row = run(task, seed, 100_000 if task == "dpole-nv" else 40_000)
    if not row["solved"]:
        row["generalization"] = None
    assert {k: v for k, v in row.items() if k not in TIMES} == saved(name, method, seed)


def test_a_neat_run_repeats_its_row_on_one_machine():
    """neat-python draws its mutations with random.gauss, which uses the C library, whose
    variants differ by CPU: its rows are not pinned (docs/reliability.md), but a run repeats
    itself."""
    a = baselines.run_neat("dpole-nv", 4, 100_000)
    b = baselines.run_neat("dpole-nv", 4, 100_000)
    assert {k: v for k, v in a.items() if k not in TIMES} == {
        k: v for k, v in b.items() if k not in TIMES
    }
    assert a["method"] == "neat" and a["seed"] == 4


def _neat_networks(k: int) -> list[tuple]:
    import neat

    config = neat.Config(
        neat.DefaultGenome,
        neat.DefaultReproduction,
        neat.DefaultSpeciesSet,
        neat.DefaultStagnation,
        str(baselines.NEAT_CONFIGS["dpole-nv"]),
    )
    random.seed(3)
    pop = neat.Population(config, seed=3)
    genomes = list(pop.population.values())[:k]
    rng = np.random.default_rng(3)
    for g in genomes:  # weights large enough for some starts to balance
        for c in g.connections.values():
            c.weight = float(rng.normal(0, 4))
    return [baselines._neat_arrays(g, config) for g in genomes]


def _controller(factor: float) -> tuple:
    """A neat network of one recurrent tanh output reading the three inputs (the arrays of
    _neat_arrays): a controller that scores 271 of 625 (41 with factor 0.8, 103 with 1.5)."""
    w = np.array(
        [-0.15914415715734348, -2.6139061235685594, 3.3747753856933946, -1.0584830275785284]
    )
    one = np.array([1.0])
    links = (np.array([0, 4]), np.array([0, 1, 2, 3]), w * factor / 2.5)
    return (4, np.array([3]), np.array([1]), np.zeros(1), one, *links, 3, False)


def test_the_neat_grid_decides_as_the_whole_test_in_any_order():
    grid = generalization_starts()
    order = np.random.default_rng(1).permutation(len(grid))
    nets = [_controller(f) for f in (1.0, 0.8, 1.5)] + _neat_networks(3)
    for arrays in nets:
        full, _ = baselines._neat_eval(arrays, grid, False, 1000)
        score = int(np.sum(full == 1000))
        for o in (np.arange(len(grid)), order):
            early, part = baselines._neat_grid(*arrays, grid, o, 1000, 200)
            assert (early >= 200) == (score >= 200)
            ran = part >= 0
            assert np.array_equal(part[ran], full[ran])
            assert early == int(np.sum(part == 1000))
    # Both decisions occur (the eant_3 champion's weights; neat's tanh of 2.5 z).
    scores = [int(np.sum(baselines._neat_eval(a, grid, False, 1000)[0] == 1000)) for a in nets]
    assert scores[:3] == [271, 41, 103]


def test_cmaes_refuses_an_unknown_setting():
    with pytest.raises(TypeError, match="unknown settings"):
        baselines.run_cmaes("dpole", 0, 10, window=5)
