"""A task's own defaults of engine parameters (``Task.evolution_defaults``, the fields of
``eantlang.evolution.config.TASK_FIELDS``): filled in where a configuration leaves them None,
never over a value given; the engine's defaults otherwise."""

from __future__ import annotations

import json
from types import MappingProxyType

import pytest

from eantlang.evolution import ConfigError, EvolutionConfig, evolve
from eantlang.evolution.config import TASK_FIELDS
from eantlang.tasks.registry import make_task
from eantlang.tasks.xor import XorTask


class _ShortXor(XorTask):
    evolution_defaults = MappingProxyType(
        {"exploitation_generations": 3, "max_structures": 4, "p_m": 0.2}
    )


class _Plain(XorTask):
    evolution_defaults = MappingProxyType({})


def test_engine_defaults_fill_the_fields_a_task_leaves():
    cfg = EvolutionConfig()
    assert all(getattr(cfg, name) is None for name in TASK_FIELDS)
    plain = _Plain()  # a task that chooses none of them
    filled = cfg.for_task(plain)
    engine = {**TASK_FIELDS, "cmaes_sigma0": 1.0}  # (None: the task's weight scale, XOR's 1)
    assert {name: getattr(filled, name) for name in TASK_FIELDS} == engine
    assert filled.for_task(plain) is filled  # nothing left to fill in
    crawler = cfg.for_task(make_task("crawler"))  # the crawler chooses three
    assert crawler.stagnation_trials == 500 and crawler.operation_weights is not None
    assert crawler.for_task(make_task("crawler")) is crawler


def test_a_task_chooses_and_a_given_value_wins():
    task = _ShortXor()
    got = EvolutionConfig().for_task(task)
    assert (got.exploitation_generations, got.max_structures, got.p_m) == (3, 4, 0.2)
    assert got.force_mutation is True  # not chosen: the engine's
    mine = EvolutionConfig(exploitation_generations=2, p_m=0.05).for_task(task)
    assert (mine.exploitation_generations, mine.p_m, mine.max_structures) == (2, 0.05, 4)


def test_a_task_cannot_choose_other_fields():
    class Bad(XorTask):
        evolution_defaults = MappingProxyType({"budget": 5})

    with pytest.raises(ConfigError, match="'budget'"):
        EvolutionConfig().for_task(Bad())

    class Wrong(XorTask):
        evolution_defaults = MappingProxyType({"max_structures": 0})

    with pytest.raises(ConfigError, match="max_structures=0"):
        EvolutionConfig().for_task(Wrong())


def test_a_run_records_the_values_used(tmp_path):
    evolve(_ShortXor(), EvolutionConfig(budget=40), seed=1, out=tmp_path / "r")
    config = json.loads((tmp_path / "r" / "settings.json").read_text())["config"]
    assert (config["exploitation_generations"], config["max_structures"]) == (3, 4)
    assert config["force_mutation"] is True


class _Outside:
    """A task that does not derive from Task, choosing a parameter read-only."""

    name, inputs, outputs = "outside", ("a", "b"), 1
    evolution_defaults = MappingProxyType({"stagnation_trials": 7})

    def evaluate(self, genome, weights, seed):  # pragma: no cover - never evaluated here
        raise AssertionError


def test_a_task_holding_its_parameters_in_a_mapping_proxy_pickles_to_workers():
    # The dpole tasks and an adapted task hold the proxy on the instance; pickle refuses
    # a proxy, so a task sent to a worker process goes with a dict and comes back a proxy.
    import pickle

    from eantlang.tasks.base import as_task

    for task in (make_task("dpole"), make_task("dpole-nv"), as_task(_Outside())):
        assert type(vars(task)["evolution_defaults"]) is MappingProxyType
        back = pickle.loads(pickle.dumps(task))
        assert type(back.evolution_defaults) is MappingProxyType
        assert dict(back.evolution_defaults) == dict(task.evolution_defaults)
        assert EvolutionConfig().for_task(back) == EvolutionConfig().for_task(task)
