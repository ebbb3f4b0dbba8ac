"""Tests of the EANT engine: configuration, exploitation, counting, selection, determinism."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import eantlang
from eantlang.evolution import ConfigError, EvolutionConfig, RunError, evolve
from eantlang.evolution.exploitation import Job, exploit, rank
from eantlang.evolution.parallel import schedule as _schedule
from eantlang.evolution.strategies import batch_size
from eantlang.tasks.base import Evaluation, Task
from eantlang.tasks.registry import make_task

CRAWLER = make_task("crawler")
XOR = make_task("xor")


# -- configuration -------------------------------------------------------------------------


def test_config_defaults_are_complete_and_round_trip():
    cfg = EvolutionConfig()
    assert cfg.budget == 10_000 and cfg.strategy is None  # the task's choice, else "es"
    assert cfg.for_task(XOR).strategy == "es"
    assert EvolutionConfig.from_dict(cfg.to_dict()) == cfg
    assert cfg.replace(lam=20).lam == 20
    assert batch_size(cfg.replace(strategy="es"), 8) == cfg.lam
    # CMA-ES' default population, 4 + ⌊3 ln n⌋.
    assert batch_size(EvolutionConfig(strategy="cmaes"), 8) == 4 + int(3 * math.log(8))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("strategy", "ga"),
        ("budget", 0),
        ("mu", 0),
        ("lam", 2.5),
        ("sigma0", -1.0),
        ("p_m", 1.5),
        ("recombination", "mean"),
        ("initial_bias", 1),
        ("max_structures", 0),
        ("subnetwork_weight_scale", -1.0),  # 0 is the thesis: new structure at weight 0
        ("cmaes_sigma0", float("nan")),
        ("initial_weight_scale", "1"),
    ],
)
def test_config_rejects_bad_values_naming_the_field(field, value):
    with pytest.raises(ConfigError, match=field):
        EvolutionConfig(**{field: value})


def test_config_takes_step_sizes_and_initial_weights_from_the_task_scale():
    class Scaled(Task):
        weight_scale = 3.0

    cfg = EvolutionConfig()
    assert cfg.sigma0 is None and cfg.cmaes_sigma0 is None and cfg.initial_weight_scale is None
    got = cfg.for_task(Scaled())
    assert (got.sigma0, got.cmaes_sigma0, got.initial_weight_scale) == (1.5, 3.0, 1.5)
    assert got.for_task(Scaled()) is got  # nothing left to fill in
    # Without a weight_scale (the crawler), the default scale 2.
    assert cfg.for_task(CRAWLER).sigma0 == 1.0 and cfg.for_task(CRAWLER).cmaes_sigma0 == 2.0
    # Values given are kept.
    mine = EvolutionConfig(sigma0=0.25).for_task(Scaled())
    assert mine.sigma0 == 0.25 and mine.initial_weight_scale == 1.5
    bad = Scaled()
    bad.weight_scale = -1
    with pytest.raises(ConfigError, match="weight_scale=-1"):
        cfg.for_task(bad)


def test_settings_record_the_step_sizes_used(tmp_path):
    import json

    evolve(XOR, EvolutionConfig(budget=50), seed=1, out=tmp_path / "r")
    config = json.loads((tmp_path / "r" / "settings.json").read_text())["config"]
    assert config["sigma0"] == 0.5 and config["initial_weight_scale"] == 0.5
    assert config["cmaes_sigma0"] == 1.0 and config["subnetwork_weight_scale"] == 8.0


def test_new_subnetworks_get_the_configured_input_weights(monkeypatch):
    import eantlang.operators as operators

    seen = []
    real = operators.mutate_structure

    def spy(*args, **kwargs):
        seen.append(kwargs.get("init_scale"))
        return real(*args, **kwargs)

    monkeypatch.setattr(operators, "mutate_structure", spy)
    evolve(make_task("crawler", target=1.2), EvolutionConfig(budget=300), seed=1)
    evolve(XOR, EvolutionConfig(budget=300, subnetwork_weight_scale=3.0), seed=1)
    assert seen and set(seen) == {8.0, 3.0}


def test_config_needs_mu_at_most_lambda():
    with pytest.raises(ConfigError, match="mu <= lam"):
        EvolutionConfig(mu=5, lam=4)


def test_config_from_dict_rejects_unknown_keys():
    with pytest.raises(ConfigError, match="unknown"):
        EvolutionConfig.from_dict({"lamda": 3})


# -- exploitation ----------------------------------------------------------------------------


def test_rank_puts_nan_last_and_keeps_ties_in_order():
    assert rank(np.array([1.0, np.nan, 3.0, 1.0])).tolist() == [2, 0, 3, 1]


@pytest.mark.parametrize("strategy", ["es", "cmaes"])
def test_exploit_is_deterministic_and_improves(strategy):
    g = eantlang.load("examples/crawler_initial.eant")[0]
    cfg = EvolutionConfig(strategy=strategy)
    sig = np.full(len(g), 0.5)
    sched = (10,) * 8 if strategy == "es" else (batch_size(cfg, len(g)),) * 8
    start = float(CRAWLER.evaluate(g, g.weights[None], 0).fitness[0])
    a = exploit(Job.of(CRAWLER, g, sig, cfg, (1, 2, 3), sched))
    b = exploit(Job.of(CRAWLER, g, sig, cfg, (1, 2, 3), sched))
    c = exploit(Job.of(CRAWLER, g, sig, cfg, (1, 2, 4), sched))
    assert np.array_equal(a.trial_fitness, b.trial_fitness)
    assert np.array_equal(a.weights, b.weights)
    assert not np.array_equal(a.trial_fitness, c.trial_fitness)
    assert a.fitness > start
    # The best weights really have the reported fitness.
    again = CRAWLER.evaluate(g, a.weights[None], 0).fitness[0]
    assert again == a.fitness


def test_exploit_honours_a_short_last_generation():
    g = eantlang.load("examples/crawler_initial.eant")[0]
    cfg = EvolutionConfig(lam=10)
    ph = exploit(Job.of(CRAWLER, g, np.full(len(g), 0.5), cfg, (0,), (10, 10, 3)))
    assert ph.sizes == (10, 10, 3) and ph.trial_fitness.size == 23


def test_exploit_stops_after_the_generation_that_solves():
    g = eantlang.load("examples/crawler_handmade.eant")[0]
    lam = EvolutionConfig().lam
    ph = exploit(Job.of(CRAWLER, g, np.full(len(g), 1e-3), EvolutionConfig(), (0,), (lam,) * 3))
    assert ph.sizes == (lam,)
    assert ph.solved_weights is not None
    assert CRAWLER.evaluate(g, ph.solved_weights[None], 0).solved[0]


def test_schedule_interleaves_structures_and_cuts_at_the_budget():
    assert _schedule([3, 2], 2, 100) == [(3, 3), (2, 2)]
    # Budget 7 in the counting order: gen 0 takes 3 + 2, gen 1 takes 2 of structure 0.
    assert _schedule([3, 2], 2, 7) == [(3, 2), (2,)]
    assert _schedule([3, 2], 2, 2) == [(2,), ()]


# -- the meta-level loop -----------------------------------------------------------------------


def test_crawler_is_learned_in_a_small_seeded_run():
    r = evolve(CRAWLER, EvolutionConfig(budget=10_000), seed=3)
    assert r.solved
    assert 0 < r.interactions <= 10_000
    assert r.best_fitness >= CRAWLER.target
    # The reported controller really reaches the target.
    assert CRAWLER.evaluate(r.best, r.best.weights[None], 0).solved[0]
    assert eantlang.problems(r.best) == []
    h = r.history
    assert [x.generation for x in h] == list(range(len(h)))
    assert all(a.interactions < b.interactions for a, b in itertools.pairwise(h))
    assert h[-1].interactions == r.interactions


def test_xor_is_learned_in_a_small_seeded_run():
    r = evolve(XOR, EvolutionConfig(), seed=5)
    assert r.solved, r.summary()
    assert XOR.evaluate(r.best, r.best.weights[None], 0).solved[0]
    y = XOR.outputs_of(r.best, r.best.weights[None])[0]
    assert (y[[1, 2]] > 0.5).all() and (y[[0, 3]] < 0.5).all()


def test_same_seed_same_run_and_another_seed_another():
    cfg = EvolutionConfig(budget=600)
    a = evolve(CRAWLER, cfg, seed=11)
    b = evolve(CRAWLER, cfg, seed=11)
    c = evolve(CRAWLER, cfg, seed=12)
    assert a.history == b.history and a.best == b.best
    assert a.history != c.history


def test_interactions_are_exact_the_budget_test():
    """The count is the position of the first solving trial: with one trial less of budget
    the very same run ends unsolved, having used all of that budget."""
    r = evolve(CRAWLER, EvolutionConfig(), seed=3)
    assert r.solved
    k = r.interactions
    same = evolve(CRAWLER, EvolutionConfig(budget=k), seed=3)
    assert same.solved and same.interactions == k and same.best == r.best
    short = evolve(CRAWLER, EvolutionConfig(budget=k - 1), seed=3)
    assert not short.solved and short.interactions == k - 1


def test_unsolved_run_spends_exactly_its_budget():
    r = evolve(make_task("crawler", target=1.2), EvolutionConfig(budget=333), seed=1)
    assert not r.solved and r.interactions == 333
    assert not math.isnan(r.best_fitness)


def test_population_is_capped_and_grows_structures():
    cfg = EvolutionConfig(budget=1500, max_structures=4)
    r = evolve(make_task("crawler", target=1.2), cfg, seed=2)
    assert max(x.structures for x in r.history) <= 4
    assert max(x.structures for x in r.history) > 1
    assert r.history[-1].mean_size > r.history[0].mean_size


def test_cmaes_strategy_runs_and_is_deterministic():
    cfg = EvolutionConfig(strategy="cmaes", budget=800)
    a = evolve(CRAWLER, cfg, seed=4)
    b = evolve(CRAWLER, cfg, seed=4)
    assert a.history == b.history and a.interactions == b.interactions
    assert a.summary()["strategy"] == "cmaes"


class _Parity:
    """A user task of a few lines: one output, wants it to be the parity of three bits."""

    name = "parity"
    inputs = ("a", "b", "c")
    outputs = 1
    activation = "sigmoid"

    def evaluate(self, genome, weights, seed):
        from eantlang.evaluation import Network

        bits = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)], dtype=float)
        net = Network(genome, weights=weights)
        err = np.zeros(len(weights))
        for row in bits:
            net.reset()
            err += (net.step(row)[:, 0] - row.sum() % 2) ** 2
        return Evaluation(8 - err, err < 0.5)


def test_a_user_task_of_a_few_lines_evolves():
    r = evolve(_Parity(), EvolutionConfig(budget=300), seed=0)
    assert r.interactions <= 300 and r.task == "parity"
    assert r.best.inputs == ("a", "b", "c")


def test_bad_seed_and_bad_task_are_clear_errors():
    with pytest.raises(RunError, match="seed"):
        evolve(CRAWLER, seed=-1)
    with pytest.raises(TypeError, match="has no 'name'"):
        evolve(object())
