"""Crawler trials driven by genomes through the interpreter, and the crawler task."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import eantlang
from eantlang.errors import EantError, GenomeValidationError
from eantlang.tasks.base import Evaluation, Task
from eantlang.tasks.crawler import (
    INPUTS,
    CrawlerError,
    CrawlerParams,
    CrawlerTask,
    optimal_velocity,
    run_policy,
    run_population,
    run_trial,
    touching,
)

HANDMADE = eantlang.load("examples/crawler_handmade.eant")[0]
INITIAL = eantlang.load("examples/crawler_initial.eant")[0]
# A recurrent controller: each joint also reads its own previous output.
RECURRENT = eantlang.parse(
    "N0/4:tanh Itheta1=-2 Itouch=-3 JR0=0.7 B=1.1 N1/4:tanh Itheta2=-3 Itouch=-4 JR1=0.5 B=1"
)


def test_handmade_controller_moves_forward():
    trial = run_trial(HANDMADE)
    assert trial.fitness == pytest.approx(1.98284, abs=1e-5)
    assert trial.fitness >= 0.8 * optimal_velocity()
    n = CrawlerParams().steps
    for arr in (trial.theta1, trial.theta2, trial.touch, trial.x0, trial.y0):
        assert arr.shape == (n + 1,)
    # The two-step cycle of the optimum: touching at (87, 4), free at (77, -6).
    np.testing.assert_allclose(trial.theta1[5:9], [87, 77, 87, 77], atol=1e-9)
    np.testing.assert_allclose(trial.theta2[5:9], [4, -6, 4, -6], atol=1e-9)
    assert list(trial.touch[5:9]) == [1, 0, 1, 0]
    np.testing.assert_array_equal(
        trial.touch, touching(trial.theta1, trial.theta2, CrawlerParams())
    )


def test_trial_matches_the_policy_it_computes():
    def policy(obs):
        o1 = 3.2 - 3.9 * obs[:, 0] - 10 * obs[:, 2]
        o2 = 3.8 - 16.9 * obs[:, 1] - 30 * obs[:, 2]
        return np.stack([o1, o2], axis=1)

    by_policy = run_policy(policy).row(0)
    by_genome = run_trial(HANDMADE)
    np.testing.assert_allclose(by_genome.x0, by_policy.x0, atol=1e-9)
    np.testing.assert_array_equal(by_genome.touch, by_policy.touch)


def test_inputs_are_fed_by_name_in_any_order():
    reordered = HANDMADE.replace(inputs=("touch", "theta2", "theta1"))
    a, b = run_trial(HANDMADE), run_trial(reordered)
    assert a.fitness == b.fitness
    np.testing.assert_array_equal(a.theta1, b.theta1)


def test_a_subset_of_the_inputs():
    only_touch = eantlang.parse("N0/2 Itouch=-2 B=0.8 N1/2 Itouch=-2 B=-0.5")

    def policy(obs):
        return np.stack([0.8 - 2 * obs[:, 2], -0.5 - 2 * obs[:, 2]], axis=1)

    assert only_touch.inputs == ("touch",)
    a, b = run_trial(only_touch), run_policy(policy).row(0)
    np.testing.assert_allclose(a.x0, b.x0, atol=1e-9)
    no_inputs = eantlang.parse("N0/1 B=0.3 N1/1 B=-0.2")
    trial = run_trial(no_inputs)
    assert trial.theta1[1] == 78 and trial.theta2[1] == 48


def test_unknown_input_is_a_clear_error():
    g = eantlang.parse("N0/2 Itheta1 Ispeed N1/1 Itouch")
    with pytest.raises(CrawlerError, match="'speed'") as info:
        run_trial(g)
    assert isinstance(info.value, EantError)
    assert all(name in str(info.value) for name in INPUTS)
    with pytest.raises(CrawlerError, match="'speed'"):
        run_population(g, g.weights[None, :])


@pytest.mark.parametrize("text", ["N0/1 Itheta1", "N0/1 Itheta1 N1/1 Itouch N2/1 B"])
def test_exactly_two_outputs(text):
    g = eantlang.parse(text)
    with pytest.raises(CrawlerError, match="exactly 2"):
        run_trial(g)
    with pytest.raises(CrawlerError, match="exactly 2"):
        CrawlerTask().evaluate(g, g.weights[None, :], 0)


def test_invalid_genome_is_refused():
    with pytest.raises(GenomeValidationError):
        run_trial(eantlang.parse("N0/2 Itheta1 N1/1 Itouch Itheta2"))


def test_weights_shape_is_checked():
    with pytest.raises(CrawlerError, match="shape"):
        run_population(HANDMADE, np.zeros((3, len(HANDMADE) + 1)))
    with pytest.raises(CrawlerError, match="shape"):
        run_population(HANDMADE, np.zeros(len(HANDMADE)))


def test_non_finite_network_outputs():
    # Joint 1: inf - inf = NaN, which counts as 0; joint 2: an overflow to +inf, as +1.
    g = eantlang.parse("N0/2 N2/2 B=1e308 B=1e308 N3/2 B=-1e308 B=-1e308 N1/2 B=1e308 B=1e308")
    with np.errstate(all="ignore"):
        trial = run_trial(g)
    assert np.all(trial.theta1 == 75)
    assert list(trial.theta2[:4]) == [50, 60, 70, 80] and trial.theta2[-1] == 135
    assert trial.fitness == 0.0


def test_recurrent_state_restarts_with_each_trial():
    a, b = run_trial(RECURRENT), run_trial(RECURRENT)
    assert a.fitness == b.fitness
    np.testing.assert_array_equal(a.x0, b.x0)


@pytest.mark.parametrize("genome", [HANDMADE, INITIAL, RECURRENT], ids=["hand", "init", "rec"])
def test_batched_equals_one_by_one_exactly(genome):
    rng = np.random.default_rng(7)
    weights = genome.weights + rng.normal(scale=2.0, size=(12, len(genome)))
    weights[0] = genome.weights
    params = CrawlerParams(delta_max=7.5, steps=30, theta0=(80, 10))
    fitness, trials = run_population(genome, weights, params, trajectories=True)
    assert fitness.shape == (12,)
    for p in range(12):
        one = run_trial(genome.with_weights(weights[p]), params)
        assert one.fitness == fitness[p]
        for name in ("theta1", "theta2", "touch", "x0", "y0"):
            np.testing.assert_array_equal(getattr(one, name), getattr(trials.row(p), name))


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-20, 20), min_size=len(RECURRENT), max_size=len(RECURRENT)))
def test_population_of_one_equals_the_trial(ws):
    w = np.array(ws)
    assert run_population(RECURRENT, w[None, :])[0] == run_trial(RECURRENT.with_weights(w)).fitness


def test_the_task():
    task = CrawlerTask()
    assert isinstance(task, Task)
    assert (task.name, task.inputs, task.outputs) == ("crawler", INPUTS, 2)
    assert round(task.v_star, 4) == 2.2234 and task.target == pytest.approx(0.8 * task.v_star)
    weights = np.stack([HANDMADE.weights, HANDMADE.weights * 0.0])
    ev = task.evaluate(HANDMADE, weights, seed=123)
    assert isinstance(ev, Evaluation)
    assert ev.fitness.dtype == np.float64 and ev.solved.dtype == bool
    assert list(ev.solved) == [True, False]
    assert ev.fitness[0] == run_trial(HANDMADE).fitness and ev.fitness[1] == 0.0
    # Deterministic: the seed changes nothing.
    again = task.evaluate(HANDMADE, weights, seed=9)
    np.testing.assert_array_equal(ev.fitness, again.fitness)
    strict = CrawlerTask(target_fraction=0.95)
    assert not strict.evaluate(HANDMADE, weights, 0).solved[0]
    short = CrawlerTask(CrawlerParams(steps=10))
    assert short.v_star == optimal_velocity(CrawlerParams(steps=10))


def test_initial_structure_does_not_solve():
    ev = CrawlerTask().evaluate(INITIAL, INITIAL.weights[None, :], 0)
    assert 0 < ev.fitness[0] < CrawlerTask().target and not ev.solved[0]


@pytest.mark.parametrize("bad", [0, -0.5, float("nan"), float("inf"), "0.8", True])
def test_bad_target_fraction(bad):
    with pytest.raises(CrawlerError, match="target_fraction"):
        CrawlerTask(target_fraction=bad)
