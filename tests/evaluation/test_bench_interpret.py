"""The evaluation benchmark (bench/interpret.py) runs end to end (slow: it times real work)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench" / "interpret.py"


@pytest.mark.slow
def test_benchmark_runs_and_prints_every_table(capsys):
    spec = importlib.util.spec_from_file_location("bench_interpret", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    status = module.main(["--quick"])
    out = capsys.readouterr().out
    assert status in (0, 1)  # 1: a target missed on a loaded machine; the table still prints
    for title in ("1. single step", "2. batched", "3. per-gene cost", "4. the crawler"):
        assert title in out
    assert ("all targets met" in out) == (status == 0)


def test_benchmark_genomes_are_valid():
    import numpy as np

    import eantlang

    spec = importlib.util.spec_from_file_location("bench_interpret", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    rng = np.random.default_rng(0)
    for n in (50, 1_000):
        g = module.random_genome(n, rng)
        assert len(g) == n and eantlang.problems(g) == []
    for ni, nh, no in module.LAYERS.values():
        genome, neat_net = module.layered(ni, nh, no, rng)
        assert eantlang.problems(genome) == []
        kinds = [type(x) for x in genome.genes]
        # Input genes and forward jumpers, plus the hidden neurons' links to output 0.
        links = kinds.count(eantlang.Input) + kinds.count(eantlang.ForwardJumper) + nh
        assert links == ni * nh + nh * no
        assert len(neat_net.node_evals) == nh + no
