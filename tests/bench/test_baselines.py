"""The baselines of bench/compare.py: each runs a tiny budget deterministically and counts
its trials by the contract (one trial one interaction, stop at the first solving trial,
an unsolved run counts its whole budget)."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.baselines import TrialLog, child_rng, cmaes_fixed, ga_is, random_search  # noqa: E402
from eantlang.evaluation import fpmath_arrays  # noqa: E402
from eantlang.tasks.crawler import CrawlerParams, CrawlerTask, run_population  # noqa: E402

HARD = CrawlerTask()  # the default target 0.8 v*: not reached in a tiny budget
EASY = CrawlerTask(target_fraction=0.05)  # reached early by most controllers


def _compare():
    spec = importlib.util.spec_from_file_location("bench_compare", ROOT / "bench" / "compare.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# -- the counter -------------------------------------------------------------------------


def test_trial_log_counts_up_to_the_first_solving_trial():
    log = TrialLog(100, target=1.0)
    counted = log.add(np.array([0.1, 0.5, 0.2]))
    assert counted.size == 3 and log.used == 3 and not log.done
    counted = log.add(np.array([0.3, 1.2, 5.0, 0.0]))
    assert counted.tolist() == [0.3, 1.2]  # cut after the first trial reaching the target
    assert log.done and log.solved_at == 5 and log.used == 5
    assert log.best_fitness == 1.2 and log.best_index == 4
    rec = log.record("m", 7)
    assert rec.solved and rec.trials == 5 and rec.curve == [(3, 0.5), (5, 1.2)]


def test_trial_log_cuts_at_the_budget_and_unsolved_counts_it_whole():
    log = TrialLog(5, target=10.0)
    log.add(np.array([1.0, 2.0, 3.0]))
    counted = log.add(np.array([4.0, 5.0, 12.0]))  # 12 lies past the budget: not counted
    assert counted.tolist() == [4.0, 5.0]
    assert log.done and log.solved_at is None and log.used == 5 and log.best_fitness == 5.0
    rec = log.record("m", 0)
    assert not rec.solved and rec.trials == 5 and rec.info["used"] == 5
    # A short run (stopped before its budget) still counts the whole budget.
    short = TrialLog(50, target=10.0)
    short.add(np.array([1.0]))
    assert short.record("m", 0).trials == 50 and short.record("m", 0).info["used"] == 1


def test_trial_log_takes_an_explicit_solved_mask_and_rejects_bad_budgets():
    log = TrialLog(10, target=4.0)
    log.add(np.array([3.0, 3.5, 2.0]), np.array([False, False, True]))
    assert log.solved_at == 3 and log.best_fitness == 3.5
    rec = log.record("m", 0)
    assert rec.trials == 3 and rec.solved
    with pytest.raises(ValueError, match="budget"):
        TrialLog(0, 1.0)
    nan = TrialLog(3, 1.0)
    nan.add(np.array([np.nan, np.nan]))
    assert math.isnan(nan.best_fitness) and nan.used == 2
    assert json.loads(json.dumps(nan.record("m", 0).to_json()))["best_fitness"] is None


# -- the methods -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "run", [random_search.run, cmaes_fixed.run, ga_is.run], ids=["random", "cmaes", "ga-is"]
)
def test_methods_are_deterministic_and_spend_the_whole_budget_when_unsolved(run):
    a = run(HARD, 3, 45)
    b = run(HARD, 3, 45)
    assert a.to_json() == b.to_json()
    assert not a.solved and a.trials == 45 and a.info["used"] == 45
    assert a.curve[-1][0] == 45 and a.curve[-1][1] == a.best_fitness < HARD.target
    assert [n for n, _ in a.curve] == sorted(n for n, _ in a.curve)
    assert run(HARD, 4, 45).to_json() != a.to_json()


@pytest.mark.parametrize(
    "run", [random_search.run, cmaes_fixed.run, ga_is.run], ids=["random", "cmaes", "ga-is"]
)
def test_methods_stop_at_the_first_solving_trial(run):
    rec = run(EASY, 0, 2000)
    assert rec.solved and rec.trials == rec.info["used"] <= 2000
    assert rec.curve[-1] == (rec.trials, rec.best_fitness) and rec.best_fitness >= EASY.target
    # Every earlier batch stayed below the target.
    assert all(f < EASY.target for _, f in rec.curve[:-1])


def test_random_search_counts_the_exact_trial_that_solves():
    rec = random_search.run(EASY, 5, 1000, batch=7)
    genome = random_search.initial_structure()
    rng = child_rng(5, 71)
    template = np.array([g.weight for g in genome.genes])
    mask = random_search.input_weight_mask(genome)
    fitness = []
    for _ in range(3):  # the same draws, in the same batches
        w = np.tile(template, (7, 1))
        w[:, mask] = fpmath_arrays.normal(rng, 0.0, 2.0, (7, int(mask.sum())))
        fitness.extend(run_population(genome, w, EASY.params))
    first = int(np.flatnonzero(np.array(fitness) >= EASY.target)[0]) + 1
    assert rec.trials == first
    # The batch size changes the speed only.
    assert random_search.run(EASY, 5, 1000, batch=50).trials == first


def test_cmaes_searches_six_weights_with_the_default_population():
    rec = cmaes_fixed.run(HARD, 0, 30)
    assert rec.info["popsize"] == 9  # 4 + floor(3 ln 6)
    from eantlang.language.parser import loads

    (g,) = loads(rec.info["genome"])
    assert g.inputs == ("theta1", "theta2", "touch") and g.n_outputs == 2 and len(g) == 8
    assert np.allclose(run_population(g, np.array([[x.weight for x in g.genes]])), rec.best_fitness)


# -- the GA-IS policy --------------------------------------------------------------------


def test_ga_is_features_and_moments_follow_the_paper():
    obs = np.array([[0.2, 0.7, 1.0]])
    assert ga_is.features(obs) == pytest.approx(np.array([[0.2, 0.7, 1.0, 0.8, 0.3, 0.0, 1.0]]))
    theta = np.zeros((1, 7, 2))
    theta[0, 0, 0] = 2.0  # joint 1's mean reads x1 only
    theta[0, 6, 1] = 50.0  # joint 2's sigma: sigmoid(50) + 0.1
    mu, sigma = ga_is.policy_moments(theta, obs)
    assert mu[0, 0] == pytest.approx(1 / (1 + math.exp(-0.4)))
    assert mu[0, 1] == pytest.approx(0.5)
    assert sigma[0].tolist() == pytest.approx([0.6, 1.1])
    assert ga_is.PARAMETERS == theta[0].size == 14


def test_ga_is_actions_stay_in_range_and_resample_when_every_candidate_is_out():
    rng = np.random.default_rng(0)
    mu = np.full((500, 2), 0.02)
    sigma = np.full((500, 2), 1.1)
    ahead = rng.standard_normal((500, 2, 16))
    rngs = [np.random.default_rng(i) for i in range(500)]
    a = ga_is.sample_actions(mu, sigma, ahead, rngs)
    assert np.all((a >= 0) & (a <= 1))
    # All candidates far out of range: the row's own generator supplies the action.
    out = ga_is.sample_actions(np.full((1, 2), 0.5), np.full((1, 2), 0.2),
                               np.full((1, 2, 16), 50.0), [np.random.default_rng(1)])  # fmt: skip
    assert np.all((out >= 0) & (out <= 1))
    # Truncated N(0.5, 0.2²): the resampled draws are symmetric about 0.5.
    many = ga_is.sample_actions(np.full((4000, 2), 0.5), np.full((4000, 2), 0.2),
                                rng.standard_normal((4000, 2, 16)), rngs * 8)  # fmt: skip
    assert abs(many.mean() - 0.5) < 0.01


def test_ga_is_trial_does_not_depend_on_its_batch():
    theta = np.random.default_rng(3).normal(0, 1, (4, 7, 2))
    together = ga_is.evaluate(theta, HARD, seed=9, first_trial=10)
    alone = [
        ga_is.evaluate(theta[i : i + 1], HARD, seed=9, first_trial=10 + i)[0] for i in range(4)
    ]
    assert together.tolist() == alone
    # A different trial number draws different actions.
    assert ga_is.evaluate(theta[:1], HARD, seed=9, first_trial=99)[0] != together[0]


def test_ga_is_best_parameters_are_recorded():
    rec = ga_is.run(HARD, 1, 60, pop=20)
    assert rec.info["generations"] == 2  # 60 trials: 3 generations of 20, 2 reproductions
    assert np.array(rec.info["theta"]).shape == (7, 2)


# -- neat-python -------------------------------------------------------------------------


def test_neat_crawler_is_deterministic_and_counts_its_evaluations():
    pytest.importorskip("neat")
    from bench.baselines import neat_crawler

    config = neat_crawler.load_config(neat_crawler.CRAWLER_CONFIG)
    assert config.genome_config.num_inputs == 3 and config.genome_config.num_outputs == 2
    a = neat_crawler.run(HARD, 2, 120)
    assert a.to_json() == neat_crawler.run(HARD, 2, 120).to_json()
    assert not a.solved and a.trials == a.info["used"] == 120
    assert [n for n, _ in a.curve] == [25, 50, 75, 100, 120]  # pop 25: the fifth is cut
    easy = neat_crawler.run(EASY, 2, 500)
    assert easy.solved and easy.trials <= 500 and easy.best_fitness >= EASY.target
    assert all(f < EASY.target for _, f in easy.curve[:-1])


def test_neat_xor_uses_the_xor_rule():
    pytest.importorskip("neat")
    from bench.baselines import neat_crawler

    rec = neat_crawler.run_xor(0, 300)
    assert rec.to_json() == neat_crawler.run_xor(0, 300).to_json()
    assert rec.trials == 300 or rec.solved
    assert [n for n, _ in rec.curve][:2] == [150, 300][: len(rec.curve[:2])]
    assert rec.best_fitness <= 4.0


# -- bench/compare.py --------------------------------------------------------------------


def test_stats_count_unsolved_runs_at_their_budget():
    compare = _compare()
    rows = [
        {"solved": True, "trials": 100, "budget": 1000},
        {"solved": True, "trials": 300, "budget": 1000},
        {"solved": False, "trials": 1000, "budget": 1000},
    ]
    s = compare.stats(rows)
    assert s == {"mean": 466.7, "median": 300.0, "p90": 860.0, "solved": 2, "runs": 3}


def test_compare_json_table(capsys):
    compare = _compare()
    status = compare.main(
        ["--runs", "2", "--budget", "40", "--json", "--methods", "random", "cmaes",
         "--xor-runs", "0", "--variant-runs", "0", "--workers", "1"]
    )  # fmt: skip
    assert status == 0
    table = json.loads(capsys.readouterr().out)
    assert set(table) == {compare.METHODS["random"], compare.METHODS["cmaes"]}
    for row in table.values():
        assert set(row) == {"mean", "median", "p90", "solved", "runs"}
        assert row["runs"] == 2 and row["mean"] == 40.0 and row["solved"] == 0


def test_compare_writes_the_results_page(tmp_path):
    compare = _compare()
    rows = [compare.run_job("crawler", "default", "eant", 0, 3000)]
    rows.append(compare.run_job("crawler", "default", "random", 0, 200))
    rows.append(compare.run_job("crawler", "delta_max=5", "random", 0, 100))
    assert rows[0]["info"]["size"] >= 8 and "genome" in rows[0]["info"]
    data = {
        "command": "bench/compare.py --test",
        "machine": compare.machine(),
        "wall_s": 1.0,
        "options": {"budget": 200, "workers": 1, "runs_for": {}},
        "rows": rows,
    }
    page = compare.write_docs(data, docs=tmp_path).read_text()
    assert "3,520" in page and "10,000" in page and "bench/compare.py --test" in page
    assert "### delta_max=5" in page and "importance sampling" in page
    for name in ("ecdf_crawler.png", "fitness_crawler.png", "fig9c_waveforms.png"):
        assert (tmp_path / "results" / name).stat().st_size > 1000


def test_best_at_carries_the_running_maximum():
    compare = _compare()
    curve = [[10, 0.5], [20, 0.4], [30, None], [40, 1.0]]
    got = compare._best_at(curve, np.array([5, 10, 25, 35, 40, 100]))
    assert np.isnan(got[0]) and got[1:].tolist() == [0.5, 0.5, 0.5, 1.0, 1.0]


def test_variants_are_valid_tasks():
    compare = _compare()
    for options in compare.VARIANTS.values():
        task = CrawlerTask(CrawlerParams(**options))
        assert task.v_star > 0


class _Picky(CrawlerTask):
    """Solved only below ``cap`` as well as at the target: a fitter trial can fail to solve
    (as a Gymnasium trial above the threshold fails its held-out test)."""

    cap = 0.3

    def evaluate(self, genome, weights, seed):
        ev = super().evaluate(genome, weights, seed)
        f = np.asarray(ev.fitness)
        return type(ev)(f, (f >= self.target) & (f < self.cap))


@pytest.mark.parametrize("method", [random_search, cmaes_fixed], ids=["random", "cmaes"])
def test_a_solved_run_records_its_solver_not_a_fitter_trial(method):
    from eantlang.language.parser import loads

    task = _Picky(target_fraction=0.05)
    rec = method.run(task, 5, 1000)
    assert rec.solved and rec.best_fitness >= task.cap  # a fitter trial did not solve
    (genome,) = loads(rec.info["genome"])
    f = float(np.asarray(task.evaluate(genome, genome.weights[None, :], 0).fitness)[0])
    assert task.target <= f < task.cap  # the network recorded is the one that solved
