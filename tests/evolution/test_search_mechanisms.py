"""The search's mechanisms: protection in a run, the thesis preset, forced
mutation off, weight restarts, the activation of new neurons, several CMA-ES runs per
structure.  Small budgets: each run takes well under a second."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from eantlang.evolution import EvolutionConfig, evolve
from eantlang.evolution.config import PRESETS, ConfigError
from eantlang.evolution.exploitation import Job, exploit
from eantlang.evolution.exploration import explore, restart_weights
from eantlang.evolution.observers import Observer
from eantlang.evolution.population import initial_state
from eantlang.evolution.strategies import SideBySide, batch_size, cmaes_lambda
from eantlang.model import Neuron
from eantlang.operators import THESIS_WEIGHTS
from eantlang.tasks.registry import make_task


class Populations(Observer):
    """The population (id -> born) each generation starts from."""

    def __init__(self) -> None:
        self.pops: list[dict[int, int]] = []

    def started(self, state):
        self.pops.append({sp.id: sp.born for sp in state.population})

    def generation(self, state, record):
        self.pops.append({sp.id: sp.born for sp in state.population})


@pytest.mark.parametrize("task", ["crawler", "xor"])
def test_protected_structures_survive_in_a_run(task):
    # A small cap and a long protection: protection has to push out older structures.
    config = EvolutionConfig(budget=600, max_structures=4, protection_age=2, p_crossover=0.3)
    seen = Populations()
    for seed in (0, 1):
        seen.pops.clear()
        evolve(make_task(task), config, seed=seed, observers=[seen])
        for gen, (before, after) in enumerate(zip(seen.pops, seen.pops[1:], strict=False)):
            if gen == len(seen.pops) - 2:
                break  # the last generation ends the run: no selection
            young = {i for i, born in before.items() if gen - born < config.protection_age}
            assert young <= set(after), (seed, gen)


def test_thesis_preset():
    c = EvolutionConfig.preset("thesis")
    assert dict(c.operation_weights) == THESIS_WEIGHTS
    assert (c.p_m, c.force_mutation, c.subnetwork_weight_scale, c.cmaes_runs) == (0.1, False, 0, 3)
    assert c.mu == EvolutionConfig().mu and c.cmaes_popsize is None
    assert EvolutionConfig.preset("thesis", strategy="cmaes").strategy == "cmaes"
    assert EvolutionConfig.preset("default") == EvolutionConfig()
    with pytest.raises(ConfigError, match="unknown preset"):
        EvolutionConfig.preset("neat")
    # settings.json's dict gives the same configuration back
    assert EvolutionConfig.from_dict(c.to_dict()) == c
    assert c.to_dict()["operation_weights"] == THESIS_WEIGHTS
    hash(c)


def test_the_cli_offers_every_preset():
    import argparse

    from eantlang.cli import evolve as cli_evolve

    p = argparse.ArgumentParser()
    cli_evolve.register(p.add_subparsers())
    action = next(
        a
        for a in p._subparsers._group_actions[0].choices["evolve"]._actions
        if "--preset" in a.option_strings
    )
    assert tuple(action.choices) == tuple(PRESETS)


def test_new_fields_are_checked():
    for bad in (
        {"operation_weights": {"add-nothing": 1}},
        {"operation_weights": {"add-bias": 0}},
        {"operation_weights": [("add-bias", 1), ("add-bias", 2)]},
        {"force_mutation": 1},
        {"restart_fraction": 1.5},
        {"hidden_activation": "cubic"},
        {"cmaes_runs": 0},
        {"subnetwork_weight_scale": -1.0},
    ):
        with pytest.raises(ConfigError):
            EvolutionConfig(**bad)
    pairs = EvolutionConfig(operation_weights=[("add-subnetwork", 2), ("add-connection", 1)])
    assert pairs == EvolutionConfig(operation_weights={"add-subnetwork": 2.0, "add-connection": 1})


def _state(task, config, seed=0):
    config = config.for_task(task)
    st = initial_state(task, config, seed)
    ranked = [
        type(sp)(sp.id, sp.genome, sp.sigmas, float(-k), sp.born)
        for k, sp in enumerate(st.population)
    ]
    return config, st, ranked


def test_without_forced_mutation_an_unchanged_child_is_its_parents_copy():
    task = make_task("crawler")
    config, st, ranked = _state(task, EvolutionConfig(p_m=0.0, force_mutation=False))
    pop = explore(ranked, config, st, 0)
    children = [sp for sp in pop if sp.born == 1]
    assert children
    for child in children:
        parent = next(sp for sp in ranked if sp.genome.genes == child.genome.genes)
        assert child.id != parent.id and np.array_equal(child.genome.weights, parent.genome.weights)


def test_restart_redraws_all_but_the_output_weights():
    task = make_task("crawler")
    # Children are copies of their parents' structures (p_m 0, no forced mutation).
    base = EvolutionConfig(restart_fraction=1.0, p_m=0.0, force_mutation=False, p_crossover=0.0)
    config, st, ranked = _state(task, base)
    pop = explore(ranked, config, st, 0)
    outputs = list(ranked[0].genome.structure.outputs)
    others = [i for i in range(len(ranked[0].genome)) if i not in outputs]
    children = [sp for sp in pop if sp.born == 1]
    assert children
    for child in children:
        w = child.genome.weights
        assert np.array_equal(w[outputs], ranked[0].genome.weights[outputs])
        assert all(np.all(w[others] != p.genome.weights[others]) for p in ranked)
    r = restart_weights(ranked[0].genome, np.random.default_rng(0), 0.0)
    assert np.count_nonzero(r.weights) == len(outputs)


def test_hidden_activation_of_new_subnetworks():
    config = EvolutionConfig(budget=600, hidden_activation="tanh", p_m=0.5)
    seen = []

    class Hidden(Observer):
        def generation(self, state, record):
            for sp in state.population:
                g = sp.genome
                seen.extend(
                    g.genes[i].activation
                    for i, x in enumerate(g.genes)
                    if type(x) is Neuron and i not in g.structure.outputs
                )

    evolve(make_task("crawler"), config, seed=0, observers=[Hidden()])
    assert seen and set(seen) == {"tanh"}


def test_restarts_and_weighted_operations_are_deterministic():
    config = EvolutionConfig.preset("thesis", budget=800, restart_fraction=0.3)
    task = make_task("crawler")
    a = evolve(task, config, seed=5)
    b = evolve(task, config, seed=5)
    assert (a.interactions, a.best_fitness, a.best) == (b.interactions, b.best_fitness, b.best)


def test_several_cmaes_runs_per_structure():
    task = make_task("crawler")
    config = EvolutionConfig(strategy="cmaes", cmaes_runs=3).for_task(task)
    st = initial_state(task, config, 0)
    sp = st.population[0]
    lam = cmaes_lambda(config, len(sp.genome))
    assert batch_size(config, len(sp.genome)) == 3 * lam
    schedule = (3 * lam, 3 * lam)
    ph = exploit(Job.of(task, sp.genome, sp.sigmas, config, (0, 1, 0, 0), schedule))
    assert ph.sizes == schedule and ph.trial_fitness.size == 6 * lam
    assert ph.fitness == np.nanmax(ph.trial_fitness)
    again = exploit(Job.of(task, sp.genome, sp.sigmas, config, (0, 1, 0, 0), schedule))
    assert np.array_equal(ph.trial_fitness, again.trial_fitness)
    # The runs start apart: the first run's first batch is not the others'.
    one = exploit(
        Job.of(task, sp.genome, sp.sigmas, config.replace(cmaes_runs=1), (0, 1, 0, 0), (lam,))
    )
    assert not np.array_equal(one.trial_fitness, ph.trial_fitness[:lam])  # other draws first
    # Whole runs: the same in process and in a pool.
    run = EvolutionConfig(strategy="cmaes", cmaes_runs=2, budget=300)
    a = evolve(task, run, seed=2)
    with ThreadPoolExecutor(2) as pool:
        b = evolve(task, run, seed=2, executor=pool)
    assert (a.interactions, a.best_fitness) == (b.interactions, b.best_fitness)
    assert a.history == b.history


def test_side_by_side_splits_asks_and_tells():
    from eantlang.evolution.strategies.random_search import RandomSearch

    rng = np.random.default_rng(0)
    runs = [RandomSearch(np.zeros(2), 1.0, rng, popsize=k) for k in (2, 3)]
    s = SideBySide(runs)
    assert s.popsize == 5 and s.ask().shape == (5, 2)
    s.tell(np.arange(5.0))
    assert s.step_sizes(4) is None and not s.stopped()
    assert [r["popsize"] for r in s.to_json()["runs"]] == [2, 3]
    assert math.isfinite(float(np.sum(s.ask())))


def test_preset_thesis_round_trips_through_the_run_file(tmp_path, capsys):
    from eantlang.cli import main

    assert main(["evolve", "xor", "--preset", "thesis", "--budget", "50", "--dump-config"]) == 0
    toml = capsys.readouterr().out
    assert 'operation_weights = {"add-connection" = 1.0' in toml
    assert "force_mutation = false" in toml and "cmaes_runs = 3" in toml
    (tmp_path / "run.toml").write_text(toml)
    assert main(["evolve", "--config", str(tmp_path / "run.toml"), "--dump-config"]) == 0
    assert capsys.readouterr().out == toml
    # flags go over the preset; the run records the preset's fields
    out = tmp_path / "r"
    assert (
        main(
            ["evolve", "xor", "--preset", "thesis", "--budget", "60", "--out", str(out), "--quiet"]
        )
        == 0
    )
    import json

    config = json.loads((out / "settings.json").read_text())["config"]
    assert config["budget"] == 60 and config["operation_weights"] == THESIS_WEIGHTS


def _history(points):
    from eantlang.evolution.records import GenerationRecord

    return [GenerationRecord(g, t, f, 3, 8.0, 8) for g, (t, f) in enumerate(points)]


def test_restart_due_counts_trials_without_progress():
    from eantlang.evolution.exploration import restart_due

    flat = [(100, 0.4), (200, 0.47), (300, 0.47), (400, 0.4702), (500, 0.47), (600, 0.47)]
    # Progress at 200 (0.4 -> 0.47); 0.4702 is within 0.1 % of 0.47: no progress.
    due = [restart_due(_history(flat[: n + 1]), 300) for n in range(len(flat))]
    assert due == [False, False, False, False, True, False]
    # Again 300 trials later, and the clock starts again at a rise.
    more = [*flat, (700, 0.47), (800, 0.47), (900, 0.6), (1100, 0.6), (1250, 0.6)]
    due = [restart_due(_history(more[: n + 1]), 300) for n in range(len(more))]
    assert [t for (t, _), d in zip(more, due, strict=True) if d] == [500, 800, 1250]
    assert not restart_due([], 300)
    assert restart_due(_history([(50, math.nan), (400, math.nan)]), 300)


def test_a_stagnating_run_restarts_from_the_initial_structure():
    task = make_task("crawler", target=1.2)  # never reached: the run stagnates
    config = EvolutionConfig(budget=1500, stagnation_trials=150, p_m=0.0, force_mutation=False)
    root = initial_state(task, config.for_task(task), 3).population[0].genome
    seen = []

    class Restarts(Observer):
        def generation(self, state, record):
            fresh = [sp for sp in state.population if sp.born == state.generation]
            if len(fresh) == len(state.population) == config.for_task(task).initial_structures:
                seen.append([sp.genome for sp in fresh])

    a = evolve(task, config, seed=3, observers=[Restarts()])
    assert seen, "no restart happened"
    for fresh in seen:
        for g in fresh:
            assert g.structure == root.structure
            outputs = list(g.structure.outputs)
            assert np.array_equal(g.weights[outputs], root.weights[outputs])
            assert not np.array_equal(g.weights, root.weights)
    with ThreadPoolExecutor(2) as pool:
        b = evolve(task, config, seed=3, executor=pool)
    assert (a.interactions, a.best_fitness, a.best) == (b.interactions, b.best_fitness, b.best)
    with pytest.raises(ConfigError):
        EvolutionConfig(stagnation_trials=-1)
    assert EvolutionConfig.preset("thesis").stagnation_trials == 0
    assert EvolutionConfig().for_task(task).stagnation_trials == 500
    assert EvolutionConfig().for_task(make_task("dpole")).stagnation_trials == 500
    plain = make_task("dpole")
    plain.evolution_defaults = {}  # a task that chooses nothing: the engine never restarts
    assert EvolutionConfig().for_task(plain).stagnation_trials == 0


def test_the_crawler_chooses_its_structural_operations():
    from eantlang.tasks.crawler import task as crawler_task

    OPERATION_WEIGHTS = crawler_task.OPERATION_WEIGHTS

    crawler, xor = make_task("crawler"), make_task("xor")
    assert dict(EvolutionConfig().for_task(crawler).operation_weights) == OPERATION_WEIGHTS
    assert EvolutionConfig().for_task(xor).operation_weights is None
    mine = EvolutionConfig(operation_weights={"add-bias": 1}).for_task(crawler)
    assert dict(mine.operation_weights) == {"add-bias": 1.0}
    thesis = EvolutionConfig.preset("thesis").for_task(crawler)
    assert dict(thesis.operation_weights) == THESIS_WEIGHTS
