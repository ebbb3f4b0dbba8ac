"""A CMA-ES carried from phase to phase (EvolutionConfig.cmaes_carry): it continues, a
copying child continues a copy, checkpoints rebuild it bit for bit, workers give the same
run, and a corrupt record is a clear error."""

from __future__ import annotations

import json
import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from test_evolution_runs import _files, _Stop, _stop_after  # the run-directory helpers

from eantlang.evolution import (
    CheckpointError,
    ConfigError,
    EvolutionConfig,
    evolve,
    resume,
    seeding,
)
from eantlang.evolution.strategies import CMAES
from eantlang.evolution.strategies.carried import CarriedCMAES
from eantlang.tasks.registry import make_task

# An unlearnable crawler spends its whole budget over several generations.
HARD = {"target": 1.2}
CARRY = EvolutionConfig(
    budget=900, strategy="cmaes", cmaes_carry=True, max_structures=2, initial_structures=1
)


def _two_phases(carried: CarriedCMAES, fitness) -> np.ndarray:
    """Run one phase of two generations, then ask the first batch of the next phase."""
    first = carried.strategy((5, 1, 0, 0), seeding.generator((5, 1, 0, 0), 0))
    for _ in range(2):
        x = first.ask()
        first.tell(fitness(x))
    return carried.strategy((5, 1, 1, 0), seeding.generator((5, 1, 1, 0), 0)).ask()


def test_a_carried_cma_es_continues_and_its_record_rebuilds_it_bit_for_bit():
    def fitness(x):
        return -np.sum((x - 3.0) ** 2, axis=1)

    carried = CarriedCMAES(np.zeros(4), 1.0, 8)
    carried_next = _two_phases(carried, fitness)
    # The next phase continues: not what a fresh CMA-ES from the start would ask.
    fresh = CMAES(np.zeros(4), 1.0, seeding.generator((5, 1, 1, 0), 0), popsize=8).ask()
    assert not np.array_equal(carried_next, fresh)
    # Its record (a checkpoint's JSON) replays to the same state: the same next batch.
    record = json.loads(json.dumps(carried.to_json()))
    rebuilt = CarriedCMAES.from_json(record)
    rebuilt.phases.pop()  # the record holds the next phase's untold ask: replay before it
    again = rebuilt.strategy((5, 1, 1, 0), seeding.generator((5, 1, 1, 0), 0)).ask()
    assert np.array_equal(again, carried_next)
    # A copy continues independently of its original.
    twin = carried.copy()
    assert twin.phases == carried.phases and twin.phases is not carried.phases


def test_an_interrupted_carried_run_resumes_to_the_uninterrupted_files(tmp_path):
    task = make_task("crawler", **HARD)
    evolve(task, CARRY, seed=4, out=tmp_path / "whole")
    for k in (1, 3):
        cut = tmp_path / f"cut{k}"
        with pytest.raises(_Stop):
            evolve(task, CARRY, seed=4, out=cut, callback=_stop_after(k))
        saved = json.loads((cut / "checkpoint.json").read_text())
        assert all("carried" in sp for sp in saved["population"][:1])
        resume(cut)
        assert _files(cut) == _files(tmp_path / "whole")


def test_a_copying_child_continues_a_copy_of_its_parents_cma_es(tmp_path):
    cfg = CARRY.replace(p_m=0.0, force_mutation=False, p_crossover=0.0)
    with pytest.raises(_Stop):
        evolve(make_task("crawler", **HARD), cfg, seed=2, out=tmp_path, callback=_stop_after(0))
    pop = json.loads((tmp_path / "checkpoint.json").read_text())["population"]
    parent, child = pop  # the one initial structure and its copy, born in generation 1
    assert child["born"] == 1 and "carried" in parent and "carried" in child
    assert child["carried"] == parent["carried"]  # not run yet: its parent's phases so far
    assert parent["carried"]["phases"][0]["seed"][-1] == parent["id"]


def test_workers_give_the_same_carried_run():
    task = make_task("crawler", **HARD)
    here = evolve(task, CARRY, seed=7)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(2, mp_context=ctx) as pool:  # each worker replays the record
        there = evolve(task, CARRY, seed=7, executor=pool)
    assert there.history == here.history and there.best == here.best


def test_without_cmaes_carry_a_checkpoint_records_no_carried_state(tmp_path):
    cfg = CARRY.replace(cmaes_carry=False, budget=200)
    evolve(make_task("crawler", **HARD), cfg, seed=1, out=tmp_path)
    pop = json.loads((tmp_path / "checkpoint.json").read_text())["population"]
    assert pop and not any("carried" in sp for sp in pop)


@pytest.mark.parametrize("changes", [{"cmaes_carry": 1}, {"cmaes_carry": True, "cmaes_runs": 2}])
def test_cmaes_carry_is_checked(changes):
    with pytest.raises(ConfigError, match="cmaes_carry"):
        EvolutionConfig(strategy="cmaes", **changes)


def test_a_corrupt_carried_record_is_a_clear_error(tmp_path):
    task = make_task("crawler", **HARD)
    with pytest.raises(_Stop):
        evolve(task, CARRY, seed=3, out=tmp_path, callback=_stop_after(1))
    path = tmp_path / "checkpoint.json"
    from eantlang.evolution.checkpoint import digest

    good = path.read_text()
    lam = json.loads(good)["population"][0]["carried"]["popsize"]
    for bad, says in ((["x"], "right length"), (["x"] * lam, "'x'")):
        data = json.loads(good)
        data["population"][0]["carried"]["phases"][0]["told"][0] = bad
        data["digest"] = digest(data)
        path.write_text(json.dumps(data))
        with pytest.raises(CheckpointError, match=rf"checkpoint\.json.*carried CMA-ES.*{says}"):
            resume(tmp_path)
