"""The tasks dpole and dpole-nv: registry, fitness and solving, the champion's tests, what
counts as an evaluation, and the results of eant evolve (docs/dpole.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import eantlang
from eantlang.evolution import EvolutionConfig, evolve
from eantlang.tasks.dpole import DoublePoleError, DoublePoleTask, run_trial
from eantlang.tasks.registry import TaskError, make_task

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
LINEAR = eantlang.load(EXAMPLES / "dpole_linear.eant")[0]
NV = eantlang.load(EXAMPLES / "dpole_nv_champion.eant")[0]


def test_registry():
    task = make_task("dpole")
    assert task.name == "dpole" and task.outputs == 1
    assert task.inputs == ("x", "x_dot", "theta1", "theta1_dot", "theta2", "theta2_dot")
    nv = make_task("dpole-nv")
    assert nv.name == "dpole-nv" and nv.inputs == ("x", "theta1", "theta2")
    assert make_task(nv.name, **nv.options) == nv
    numpy_task = make_task("dpole", backend="numpy")
    assert numpy_task.options == {"backend": "numpy"}
    assert make_task("dpole", **numpy_task.options) == numpy_task
    with pytest.raises(TaskError):
        make_task("dpole", steps=3)
    with pytest.raises(DoublePoleError):
        make_task("dpole", backend="gpu")


@pytest.mark.parametrize("backend", ["compiled", pytest.param("numpy", marks=pytest.mark.slow)])
def test_markov_fitness_is_t_and_solved_at_100000(backend):
    task = DoublePoleTask(True, backend=backend)
    w = np.stack([LINEAR.weights, np.zeros(len(LINEAR)), LINEAR.weights])
    ev = task.evaluate(LINEAR, w, seed=5)
    assert ev.fitness.tolist() == [100_000.0, 22.0, 100_000.0]
    assert ev.solved.tolist() == [True, False, True]


@pytest.mark.parametrize("velocities", [True, False])
def test_the_tasks_ignore_their_seeds(velocities):
    # The engine draws no task seeds for them (Task.ignores_seeds): a trial's outcome must
    # not depend on the seed it is given.
    task = DoublePoleTask(velocities)
    assert task.ignores_seeds
    genome = LINEAR if velocities else NV
    rng = np.random.default_rng(4)
    w = genome.weights * rng.uniform(0.5, 1.5, (6, len(genome)))
    first = task.evaluate(genome, w, seed=0)
    again = task.evaluate(genome, w, seed=2**31 - 1)
    assert first.fitness.tolist() == again.fitness.tolist()
    assert first.solved.tolist() == again.solved.tolist()
    assert len(set(first.fitness.tolist())) > 1  # the rows are different controllers


def test_non_markov_fitness_is_the_damping_fitness_and_only_the_best_is_tested():
    task = DoublePoleTask(False)
    bad = NV.weights * 0.0
    w = np.stack([bad, NV.weights, bad, NV.weights])
    ev = task.evaluate(NV, w, seed=0)
    trial = run_trial(NV, velocities=False)
    assert ev.fitness[1] == pytest.approx(trial.fitness, rel=1e-12)
    assert ev.fitness[0] == pytest.approx(
        0.1 * run_trial(NV.with_weights(bad), velocities=False).balanced / 1000
    )
    # The first of the best is the batch's champion: it passes both tests; no other row is.
    assert ev.solved.tolist() == [False, True, False, False]


def test_champion_tests():
    task = DoublePoleTask(False)
    test = task.champion_test(NV, early=False)
    assert test == {
        "test_balanced": 100_000,
        "perturbed": [100_000, 100_000],
        "generalization": 383,
        "solved": True,
    }
    score, balanced = task.generalization(NV)
    assert score == 383 and balanced.shape == (625,) and int(np.sum(balanced == 1000)) == 383
    early = task.champion_test(NV)
    assert early["solved"] and early["generalization"] >= 200
    weak = task.champion_test(NV.with_weights(NV.weights * 0))
    assert weak == {
        "test_balanced": 22,
        "perturbed": None,
        "generalization": None,
        "solved": False,
    }
    assert task.test(NV, 0) == {
        "test_actions": 100_000,
        "test_balanced": 100_000,
        "test_perturbed": [100_000, 100_000],
        "generalization": 383,
        "generalization_starts": 625,
        "passed": True,
    }
    assert not task.test(NV.with_weights(NV.weights * 0))["passed"]


# Two champions evolved before the arithmetic was the same on every CPU: each balances the
# 100,000 actions here but fails them with another implementation of tanh (the C library's
# baseline variant), and one of the perturbed tests (forces scaled by 1 ± 2^-40) shows it.
FRAGILE_NV = eantlang.loads(
    """genome cmaes_21 {
  inputs x theta1 theta2
  outputs 1
  activation tanh
  N0/6 Ix=-6.318986898665835 Itheta1=-20.299968155060675 Itheta2=13.494439999117937
  B=0.19460737985427007 JR0=-1.3588535210938768 N1/6=0.1576186760304566
  Ix=4.7959411012051945 Itheta1=-9.445783550804192 Itheta2=2.3423259416481725
  B=1.5406655829696836 JR0=-7.986334976890995 JR1=0.46750735032511925
}"""
)[0]
FRAGILE = eantlang.loads(
    """genome eant2c_29 {
  inputs x x_dot theta1 theta1_dot theta2 theta2_dot
  outputs 1
  activation tanh
  N0/7 Ix=-62.742233965492986 Ix_dot=-16.939452014489262 Itheta1=-241.66386718515625
  Itheta1_dot=-245.69342884175583 Itheta2=162.46645841819156
  Itheta2_dot=84.23201349243996 B=1.7608296016575136
}"""
)[0]


@pytest.mark.parametrize(
    ("velocities", "genome", "perturbed"),
    [(False, FRAGILE_NV, [19498, 100_000]), (True, FRAGILE, [100_000, 32549])],
)
def test_a_balance_that_hangs_on_the_last_bits_does_not_solve(velocities, genome, perturbed):
    task = DoublePoleTask(velocities)
    test = task.champion_test(genome, early=False)
    assert test["test_balanced"] == 100_000 and test["perturbed"] == perturbed
    assert not test["solved"] and not task.test(genome)["passed"]
    assert not task.robust(genome) and task.robust(NV if not velocities else LINEAR)
    # Its evaluation is no solving one (with velocities: T = 100,000, yet not solved).
    ev = task.evaluate(genome, genome.weights[None, :], 0)
    assert not ev.solved[0]
    assert ev.fitness[0] == 100_000.0 if velocities else ev.fitness[0] > 0


def test_the_markov_champion_generalises_with_velocities():
    score, _ = DoublePoleTask(True).generalization(LINEAR)
    assert score == 521


class Counting:
    """A task that counts the trials it is asked for (the champion tests are not trials)."""

    def __init__(self, task):
        self.task = task
        self.trials = 0
        for name in (
            "name",
            "inputs",
            "outputs",
            "activation",
            "initial_bias",
            "optimise_outputs",
            "weight_scale",
            "options",
        ):
            setattr(self, name, getattr(task, name))

    def evaluate(self, genome, weights, seed):
        self.trials += len(weights)
        return self.task.evaluate(genome, weights, seed)


@pytest.mark.parametrize(("name", "seed"), [("dpole", 1003), ("dpole-nv", 1005)])
def test_evaluations_count_up_to_the_winner(name, seed):
    counting = Counting(make_task(name))
    result = evolve(counting, EvolutionConfig(budget=20_000), seed=seed)
    assert result.solved
    # Every trial of the generations before the winner's, and at most the winner's
    # generation: the tests of champions (100,000 + 625 trials each) cost nothing.
    last = max(6, 4 + int(3 * np.log(40))) * 6
    assert counting.trials - last <= result.interactions <= counting.trials
    if name == "dpole":
        assert result.best_fitness == 100_000.0
        assert run_trial(result.best).balanced == 100_000
    else:
        assert counting.task.champion_test(result.best)["solved"]


@pytest.mark.parametrize(("name", "seed"), [("dpole", 1003), ("dpole-nv", 1005)])
def test_evolve_writes_the_champions_tests(tmp_path, name, seed):
    out = tmp_path / "run"
    result = evolve(make_task(name), EvolutionConfig(budget=20_000), seed=seed, out=out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["solved"] and summary["interactions"] == result.interactions
    champion = summary
    assert champion["test_actions"] == 100_000 and champion["generalization_starts"] == 625
    assert (out / "dpole.png").stat().st_size > 0
    best = eantlang.load(out / "best.eant")[0]
    velocities = name == "dpole"
    assert run_trial(best, velocities=velocities, steps=100_000).balanced == 100_000
    assert champion["test_balanced"] == 100_000
    if not velocities:
        score, _ = DoublePoleTask(False).generalization(best)
        assert champion["generalization"] == score >= 200


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_every_solving_champion_generalises(tmp_path, seed):
    """The reported seeds' solving champions of dpole-nv, re-checked on the saved best.eant:
    100,000 actions from s0 and at least 200 of the 625 starts."""
    out = tmp_path / "run"
    result = evolve(make_task("dpole-nv"), EvolutionConfig(budget=40_000), seed=seed, out=out)
    if not result.solved:  # (every seed of 0-49 solves within 9,363: docs/dpole.md)
        pytest.skip(f"seed {seed}: no solving champion within 40,000 evaluations")
    best = eantlang.load(out / "best.eant")[0]
    assert run_trial(best, velocities=False, steps=100_000).balanced == 100_000
    score, _ = DoublePoleTask(False).generalization(best)
    assert score >= 200
    assert json.loads((out / "summary.json").read_text())["generalization"] == score


def test_a_resumed_trial_is_the_uninterrupted_trial():
    from eantlang.tasks.dpole.compiled import resume, run_pairs

    s0 = np.array([[0.0, 0.0, 0.07, 0.0, 0.0, 0.0]])
    # One balances the 5,000 actions, one fails after 3,132 (as uninterrupted).
    for genome, expected in ((NV, 5000), (NV.with_weights(NV.weights * 1.25), 3132)):
        b, _, ends = run_pairs(
            [genome], [genome.weights[None]], s0, velocities=False, steps=700, ends=True
        )
        assert b[0] == 700
        more, there = resume(genome, ends.states[0], ends.nets[0], velocities=False, steps=4300)
        (full,), _, whole = run_pairs(
            [genome], [genome.weights[None]], s0, velocities=False, steps=5000, ends=True
        )
        assert 700 + more == full == expected
        if full == 5000:  # the same bits where both ended
            assert there.states.tobytes() == whole.states.tobytes()
            assert there.nets[0, :1].tobytes() == whole.nets[0, :1].tobytes()


def test_the_batch_champions_outcome_is_the_champion_test():
    """The shortcuts of the non-Markov task's batch test (not running again a trial that
    failed in its evaluation, continuing one that did not, deciding the generalisation
    early) give champion_test's outcome."""
    rng = np.random.default_rng(3)
    w = NV.weights * (1 + 0.05 * rng.standard_normal((40, len(NV))))
    w[:5] *= 0.2
    task = DoublePoleTask(False)
    outcomes = [bool(task.evaluate(NV, row[None, :], 0).solved[0]) for row in w]
    assert outcomes == [task.champion_test(NV.with_weights(row))["solved"] for row in w]
    assert 0 < sum(outcomes) < len(outcomes)


def test_early_generalisation_decides_as_the_full_test():
    task = DoublePoleTask(False)
    scores = []
    for factor in (1.0, 0.97, 1.1, 0.5):
        genome = NV.with_weights(NV.weights * factor)
        full, balanced = task.generalization(genome)
        scores.append(full)
        early, part = task.generalization(genome, early=True)
        assert (early >= 200) == (full >= 200)
        ran = part >= 0
        assert np.array_equal(part[ran], balanced[ran])
    assert min(scores) < 200 <= max(scores)  # both decisions


def test_the_order_of_the_grid_changes_its_cost_not_its_decision():
    from eantlang.tasks.dpole.compiled import grid
    from eantlang.tasks.dpole.spec import generalization_starts

    starts = generalization_starts()
    order = np.random.default_rng(5).permutation(len(starts))
    scores = []
    for factor in (1.0, 0.8, 1.2, 0.5):
        genome = NV.with_weights(NV.weights * factor)
        full, balanced = grid(genome, starts, velocities=False, steps=1000)
        scores.append(full)
        again, same = grid(genome, starts, velocities=False, steps=1000, order=order)
        assert again == full and np.array_equal(same, balanced)
        early, part = grid(genome, starts, velocities=False, steps=1000, target=200, order=order)
        assert (early >= 200) == (full >= 200)
        ran = part >= 0
        assert np.array_equal(part[ran], balanced[ran])
    assert min(scores) < 200 <= max(scores)  # both early stops: reached, out of reach
    with pytest.raises(DoublePoleError):
        grid(NV, starts, velocities=False, steps=1000, order=order[:-1])


def test_the_batch_champions_outcome_does_not_depend_on_which_test_runs_first():
    """After a best that balances the 100,000 actions but fails the generalisation, the
    next is tried on the grid first: the same outcomes as champion_test."""
    rng = np.random.default_rng(4)
    # Row 1 of the wider spread balances the 100,000 actions but fails the generalisation.
    wide = NV.weights * (1 + 0.3 * rng.standard_normal((3, len(NV))))
    rng = np.random.default_rng(4)
    w = np.vstack([wide, NV.weights * (1 + 0.15 * rng.standard_normal((30, len(NV))))])
    task = DoublePoleTask(False)
    expected = [task.champion_test(NV.with_weights(row)) for row in w]
    long_only = [e["test_balanced"] == 100_000 and not e["solved"] for e in expected]
    assert long_only[1] and any(e["solved"] for e in expected)
    for first in (0, 1, 16):
        task._grid_first = first
        outcomes, grid_first = [], []
        for row in w:
            grid_first.append(task._grid_first)
            outcomes.append(bool(task.evaluate(NV, row[None, :], 0).solved[0]))
        assert outcomes == [e["solved"] for e in expected]
        # The grid went first for the bests after row 1 (until one failed the long test).
        assert grid_first[2] > 0


@pytest.mark.parametrize("name", ["dpole", "dpole-nv"])
def test_evolution_with_worker_processes_is_the_same_run(name):
    # The task pickles to the workers (it once did not: its parameters' mapping proxy).
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # (short phases: dpole's own 20 generations of 28 solve seed 1 in its first phase)
    cfg = EvolutionConfig(budget=400, exploitation_generations=2)
    here = evolve(make_task(name), cfg, seed=1)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        there = evolve(make_task(name), cfg, seed=1, executor=pool)
    assert there.history == here.history and there.best == here.best
    assert len(here.history) > 1


@pytest.mark.parametrize(
    ("name", "file"), [("dpole", "dpole_eant2"), ("dpole-nv", "dpole_nv_eant2")]
)
def test_the_eant2_run_files_write_out_the_tasks_choices(name, file):
    import tomllib

    run = tomllib.loads((EXAMPLES / f"{file}.toml").read_text())
    assert run["task"] == name
    settings = dict(run["evolution"])
    budget = settings.pop("budget")
    assert budget == (40_000 if name == "dpole" else 100_000)
    assert settings == dict(make_task(name).evolution_defaults)
    task = make_task(name)
    given = EvolutionConfig(budget=budget, **settings).for_task(task)
    assert given == EvolutionConfig(budget=budget).for_task(task)  # eant evolve's run
