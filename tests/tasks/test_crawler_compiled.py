"""The compiled crawler trials against the numpy backend (run_population, run_trial)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import eantlang
from eantlang.model import Genome, Neuron
from eantlang.tasks import crawler
from eantlang.tasks.crawler import run_batch
from eantlang.tasks.registry import make_task
from eantlang.testing.strategies import genomes

CONTROLLERS = genomes(
    inputs=crawler.INPUTS, min_outputs=2, max_outputs=2, max_neurons=8, max_depth=4
)
# Weights of every size, up to those that overflow a sum into inf and inf - inf into NaN.
WEIGHTS = st.floats(-8, 8) | st.sampled_from([0.0, -0.0, 1e308, -1e308, 1e-300])


def _exact(genome: Genome) -> bool:
    return all(
        genome.activation_of(i) in ("linear", "relu")
        for i, g in enumerate(genome.genes)
        if type(g) is Neuron
    )


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(((a == b) | (np.isnan(a) & np.isnan(b))).all())


def _check(genome: Genome, w: np.ndarray, params: crawler.CrawlerParams) -> None:
    with np.errstate(all="ignore"):
        want_f, want = crawler.run_population(genome, w, params, trajectories=True)
    got_f, got = run_batch([genome], [w], params, trajectories=True)
    fields = ("theta1", "theta2", "x0", "y0", "touch")
    if _exact(genome):
        assert _same(got_f, want_f), (got_f, want_f)
        for name in fields:
            assert _same(getattr(got, name), getattr(want, name)), name
        assert got.touch.dtype == want.touch.dtype
    else:
        np.testing.assert_allclose(got_f, want_f, rtol=1e-12, atol=1e-12)
        for name in fields:
            np.testing.assert_allclose(getattr(got, name), getattr(want, name), 1e-12, 1e-12)


@given(data=st.data(), genome=CONTROLLERS)
@settings(max_examples=40)
def test_random_controllers_agree_with_the_numpy_backend(data, genome):
    p = data.draw(st.integers(1, 3))
    n = len(genome)
    w = np.array(data.draw(st.lists(WEIGHTS, min_size=p * n, max_size=p * n))).reshape(p, n)
    _check(genome, w, crawler.CrawlerParams())


@given(
    genome=CONTROLLERS,
    steps=st.integers(1, 60),
    delta=st.floats(0.5, 40),
    theta0=st.tuples(st.floats(55, 94), st.floats(-34, 135)),
)
@settings(max_examples=20)
def test_task_parameters(genome, steps, delta, theta0):
    params = crawler.CrawlerParams(steps=steps, delta_max=delta, theta0=theta0)
    _check(genome, np.vstack([genome.weights, 3 * genome.weights]), params)


@given(gs=st.lists(CONTROLLERS, min_size=1, max_size=5))
@settings(max_examples=15)
def test_one_call_for_many_structures_gives_each_its_own_trials(gs):
    rows = [np.vstack([g.weights, 2 * g.weights]) for g in gs]
    together = run_batch(gs, rows)
    alone = np.concatenate([run_batch([g], [w]) for g, w in zip(gs, rows, strict=True)])
    assert _same(together, alone)
    assert together.shape == (2 * len(gs),)


def test_a_known_controller_and_run_trial():
    genome = eantlang.loads("N0/3:tanh Itheta1=0.5 Itouch=-1.2 B=0.3 N1/2 Itheta2=2 JR0=0.7")[0]
    want = crawler.run_trial(genome)
    (fitness,), trials = run_batch([genome], [genome.weights], trajectories=True)
    assert fitness == pytest.approx(float(want.fitness), abs=1e-12)
    np.testing.assert_allclose(trials.row(0).x0, want.x0, atol=1e-12)


def test_errors():
    one_output = eantlang.loads("N0/1 Itheta1")[0]
    with pytest.raises(crawler.CrawlerError, match="exactly 2"):
        run_batch([one_output], [one_output.weights])
    alien = eantlang.loads("N0/1 Ispeed N1/1 Itheta1")[0]
    with pytest.raises(crawler.CrawlerError, match="reads input 'speed'"):
        run_batch([alien], [alien.weights])


@pytest.mark.parametrize("name", ["crawler", "xor"])
def test_evaluate_all_is_evaluate_many_concatenated(name):
    from eantlang.evolution import EvolutionConfig
    from eantlang.evolution.population import initial_state

    task = make_task(name)
    pop = initial_state(task, EvolutionConfig().for_task(task), 3).population
    rng = np.random.default_rng(1)
    genomes = [sp.genome for sp in pop]
    weights = [rng.normal(0, 3, (k + 1, len(g))) for k, g in enumerate(genomes)]
    seeds = [0] * len(genomes)
    many = task.evaluate_many(genomes, weights, seeds)
    flat = task.evaluate_all(genomes, weights, seeds)
    assert flat.fitness.tobytes() == np.concatenate([e.fitness for e in many]).tobytes()
    assert flat.solved.tolist() == np.concatenate([e.solved for e in many]).tolist()
    assert task.ignores_seeds  # deterministic: the engine draws no task seeds for it
