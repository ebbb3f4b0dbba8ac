"""Tests of the XOR and Gymnasium tasks and of the task registry."""

from __future__ import annotations

import numpy as np
import pytest

import eantlang
from eantlang.evolution import EvolutionConfig, evolve
from eantlang.tasks.base import Task
from eantlang.tasks.gym import GymTask, GymTaskError
from eantlang.tasks.registry import TaskError, make_task
from eantlang.tasks.xor import XorTask


def test_xor_example_network_solves_and_a_flat_one_does_not():
    g = eantlang.load("examples/xor.eant")[0]
    task = XorTask()
    flat = np.zeros(len(g))
    flat[0] = 1.0  # the output neuron's own weight
    w = np.stack([g.weights, flat])
    ev = task.evaluate(g, w, seed=0)
    assert ev.solved.tolist() == [True, False]
    assert ev.fitness[0] == pytest.approx(4.0, abs=1e-6)
    # Zero input weights: every output is σ(0) = 0.5 → SSE 1, and 0.5 is on no side.
    assert ev.fitness[1] == pytest.approx(3.0)


def test_xor_patterns_start_from_a_reset_state():
    # A self-recurrent output neuron: each pattern must see JR0 = 0.
    g = eantlang.loads("genome r {\n activation sigmoid\n N0/3 Ia Ib JR0=5\n}")[0]
    y = XorTask().outputs_of(g, g.weights[None])[0]
    expected = 1 / (1 + np.exp(-np.array([0.0, 1.0, 1.0, 2.0])))
    assert np.allclose(y, expected)


def test_xor_starts_from_the_minimal_network_with_a_bias():
    from eantlang.evolution.population import initial_state as _initial

    task = XorTask()
    st = _initial(task, EvolutionConfig().for_task(task), 7)
    assert len(st.population) == EvolutionConfig().for_task(task).initial_structures == 3
    for sp in st.population:
        g = sp.genome
        assert [eantlang.language.printer.gene_text(x).split("=")[0] for x in g.genes] == [
            "N0/3",
            "Ia",
            "Ib",
            "B",
        ]
        assert g.genes[0].weight == 1.0 and g.activation == "sigmoid"
    # XOR's weights start and move at half the default scale.
    cfg = EvolutionConfig().for_task(task)
    assert (cfg.sigma0, cfg.initial_weight_scale, cfg.cmaes_sigma0) == (0.5, 0.5, 1.0)


@pytest.mark.parametrize("strategy", ["es", "cmaes"])
def test_xor_is_solved_from_the_minimal_network_for_every_seed_of_a_few(strategy):
    task = XorTask()
    cfg = EvolutionConfig(strategy=strategy, budget=6000)
    for seed in range(8):
        r = evolve(task, cfg, seed=seed)
        assert r.solved, (seed, r.summary())
        assert task.evaluate(r.best, r.best.weights[None], 0).solved[0]
        # The solution needed a hidden neuron reading both inputs, directly or deeper.
        assert sum(type(x) is eantlang.Neuron for x in r.best.genes) >= 2


def test_xor_rejects_foreign_networks():
    g = eantlang.loads("N0/1 Ix")[0]
    with pytest.raises(eantlang.EantError, match="input 'x'"):
        XorTask().evaluate(g, g.weights[None], 0)


def test_tasks_follow_the_protocol():
    for name in ("xor", "crawler", "gym:CartPole-v1"):
        task = make_task(name)
        assert isinstance(task, Task)
        assert make_task(task.name, **task.options).name == task.name


def test_registry_options_and_errors():
    t = make_task("crawler", delta_max=5, steps=30, theta0=(70, 40), target=0.5)
    assert t.params.delta_max == 5 and t.params.steps == 30 and t.params.theta0 == (70, 40)
    assert t.target == pytest.approx(0.5 * t.v_star)
    again = make_task("crawler", **t.options)
    assert again.params == t.params and again.target == t.target
    with pytest.raises(TaskError, match="unknown task"):
        make_task("chess")
    with pytest.raises(TaskError, match="does not take option 'steps'"):
        make_task("xor", steps=3)
    with pytest.raises(GymTaskError, match="cannot make environment"):
        make_task("gym:NoSuchEnv-v9")


def test_gym_cartpole_mapping_and_seeded_episodes():
    task = GymTask("CartPole-v1")
    assert task.inputs == ("o0", "o1", "o2", "o3") and task.outputs == 2
    assert task.target == 475.0  # the environment's reward threshold
    assert task.action(np.array([0.1, 0.3])) == 1
    assert task.action(np.array([np.nan, -3.0])) == 1
    g = eantlang.loads("N0/4 Io0 Io1 Io2 Io3 N1/4 Io0 Io1 Io2 Io3")[0]
    w = np.random.default_rng(0).normal(size=(4, len(g)))
    a = task.evaluate(g, w, seed=7)
    b = task.evaluate(g, w, seed=7)
    assert np.array_equal(a.fitness, b.fitness)
    assert (a.fitness >= 1).all() and not a.solved.any()


def test_gym_box_actions_are_squashed_into_the_bounds():
    task = GymTask("Pendulum-v1", max_steps=20)
    assert task.outputs == 1 and task.target is None
    lo, hi = -2.0, 2.0
    for o in (-50.0, 0.0, 50.0):
        a = task.action(np.array([o]))
        assert lo <= a[0] <= hi
    assert task.action(np.array([0.0]))[0] == pytest.approx(0.0)
    g = eantlang.loads("N0/3 Io0 Io1 Io2")[0]
    ev = task.evaluate(g, np.ones((2, len(g))), seed=1)
    assert ev.fitness.shape == (2,) and not ev.solved.any()


def test_gym_cartpole_smoke_run():
    task = make_task("gym:CartPole-v1", max_steps=100, target=100)
    r = evolve(task, EvolutionConfig(budget=120), seed=0)
    assert r.interactions <= 120
    assert r.best_fitness >= 9
    assert r.task == "gym:CartPole-v1"


def test_gym_rejects_unsupported_spaces():
    with pytest.raises(GymTaskError, match="only Box observations"):
        GymTask("FrozenLake-v1")
