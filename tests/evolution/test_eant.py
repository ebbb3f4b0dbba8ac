"""EANT behind ask/tell: a plain loop over the task's evaluation gives evolve's result bit
for bit; the state goes to JSON and back mid-run to the same result; a user's own fitness
function drives it with tell(list of floats)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import eantlang
from eantlang.evolution import EANT, STOP, CheckpointError, EvolutionConfig, evolve
from eantlang.tasks.registry import make_task


def _same(a, b):
    assert a.best.genes == b.best.genes and a.best.inputs == b.best.inputs
    assert eantlang.dumps([a.best]) == eantlang.dumps([b.best])
    assert (a.solved, a.interactions, a.generations) == (b.solved, b.interactions, b.generations)
    assert [r.row() for r in a.history] == [r.row() for r in b.history]
    assert a.best_fitness == b.best_fitness or (
        math.isnan(a.best_fitness) and math.isnan(b.best_fitness)
    )


def _by_hand(eant, task):
    """A plain loop: every candidate evaluated alone by Task.evaluate."""
    while not eant.done:
        fitness, solved = [], []
        for c in eant.ask():
            ev = task.evaluate(c.structure, c.weights[None, :], c.seed)
            fitness.append(float(np.asarray(ev.fitness)[0]))
            solved.append(bool(np.asarray(ev.solved)[0]))
        eant.tell(fitness, solved)
    return eant.result


@pytest.mark.parametrize("strategy", ["es", "cmaes"])
@pytest.mark.parametrize("name", ["crawler", "xor"])
def test_a_loop_by_hand_gives_evolves_result(name, strategy):
    task = make_task(name)
    config = EvolutionConfig(budget=500, strategy=strategy)
    _same(_by_hand(EANT(task, config, seed=3), task), evolve(task, config, seed=3))


@pytest.mark.parametrize("strategy", ["es", "cmaes"])
def test_the_state_round_trips_through_json_mid_run(strategy):
    task = make_task("xor")
    config = EvolutionConfig(budget=600, strategy=strategy)
    whole = evolve(task, config, seed=1)
    eant = EANT(task, config, seed=1)
    for k in range(7):  # into the second exploration generation, between two batches
        batch = eant.ask()
        eant.tell(
            task.evaluate_all(
                [c.structure for c in batch],
                [c.weights[None, :] for c in batch],
                [c.seed for c in batch],
            ).fitness
        )
        if k == 4:
            mid = json.dumps(eant.to_json(), allow_nan=False)
    again = EANT.from_json(json.loads(mid))
    twice = EANT.from_json(json.loads(mid))
    assert again.ask()[0].weights.tobytes() == twice.ask()[0].weights.tobytes()
    _same(_by_hand(again, task), whole)
    _same(_by_hand(eant, task), whole)


def test_tell_takes_a_list_of_floats_for_a_fitness_of_ones_own():
    # XOR's inputs and outputs, a fitness function of the user's: no Task.evaluate called.
    task = make_task("xor")
    eant = EANT(task, EvolutionConfig(budget=300), seed=0)
    cases = [(0, 0, 0), (0, 1, 1), (1, 0, 1), (1, 1, 0)]
    calls = 0
    while not eant.done:
        fitness = []
        for c in eant.ask():
            net = eantlang.Network(c.genome)
            out = [float(np.ravel(net.step({"a": a, "b": b}))[0]) for a, b, _ in cases]
            fitness.append(-sum((o - y) ** 2 for o, (_, _, y) in zip(out, cases, strict=True)))
            calls += 1
        eant.tell(fitness)
    assert eant.result.interactions == 300 == calls
    assert eant.stop() == {"budget": 300}
    assert eant.ask() == []


def test_tell_refuses_a_wrong_number_of_values_and_infinities():
    eant = EANT(make_task("xor"), EvolutionConfig(budget=100), seed=0)
    n = len(eant.ask())
    with pytest.raises(ValueError, match=f"expected {n} fitness values but got {n - 1}"):
        eant.tell([0.0] * (n - 1))
    with pytest.raises(ValueError, match="infinite"):
        eant.tell([math.inf] * n)
    with pytest.raises(ValueError, match="solved flags"):
        eant.tell([0.0] * n, [True])
    eant.tell([math.nan] * n)  # NaN: the worst, allowed


def test_a_stop_asked_ends_the_run_finished():
    task = make_task("crawler")
    seen = []

    def callback(record):
        seen.append(record.generation)
        return STOP if record.generation == 1 else None

    r = evolve(task, EvolutionConfig(budget=5_000), seed=2, callback=callback)
    assert seen == [0, 1] and r.generations == 2
    eant = EANT(task, EvolutionConfig(budget=5_000), seed=2)
    eant.tell(np.zeros(len(eant.ask())))
    eant.request_stop()  # mid-generation: ends at the generation's start
    assert eant.done and eant.stop() == {"requested": 0}
    with pytest.raises(eantlang.evolution.RunError, match="without evaluating"):
        eant.result  # noqa: B018  nothing was counted


def test_from_json_refuses_foreign_data():
    with pytest.raises(CheckpointError, match="not an EANT state"):
        EANT.from_json({"format": "other"})
    data = EANT(make_task("xor"), EvolutionConfig(budget=100), seed=0).to_json()
    del data["state"]
    with pytest.raises(CheckpointError, match="corrupt state"):
        EANT.from_json(data)
