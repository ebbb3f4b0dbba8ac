"""Contract audit: ``docs/crawler.md`` and the ``crawl``/``evolve`` rows of
``docs/cli.md``, checked against an independent reference written from the contract.

The reference below (``ref_*``) uses plain Python and the ``math`` module only, nothing of
:mod:`eantlang.tasks.crawler`; its network is :func:`eantlang.evaluation.evaluate_reference`,
fed the observation by input name.  The optimum v* has its own dynamic programme over every
pair of joint changes (no decomposition by joint) and a brute-force enumeration for tiny
configurations.  The command line is run as a subprocess, as a tester of the contracts would.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import eantlang
from eantlang.cli import main
from eantlang.evaluation import Network, evaluate_reference
from eantlang.tasks.crawler import CrawlerParams, optimal_velocity, run_trial
from eantlang.testing import strategies as es

ROOT = Path(__file__).resolve().parents[2]
EANT = str(Path(sys.executable).with_name("eant"))
HANDMADE = str(ROOT / "examples" / "crawler_handmade.eant")

# -- the reference, straight from crawler.md -----------------------------------------------

L1, L2, H = 34.0, 20.0, 18.0
RANGE1, RANGE2 = (55.0, 94.0), (-34.0, 135.0)
DEFAULT_THETA0, DEFAULT_DELTA, DEFAULT_STEPS = (75.0, 50.0), 10.0, 50


def ref_dx(t1: float, t2: float) -> float:
    return L1 * math.sin(math.radians(t1)) + L2 * math.sin(math.radians(t2))


def ref_dy(t1: float, t2: float) -> float:
    return L1 * math.cos(math.radians(t1)) - L2 * math.cos(math.radians(t2))


def ref_touch(t1: float, t2: float) -> int:
    return 1 if -ref_dy(t1, t2) >= H else 0  # the contract's rule, no slack


def ref_clip(v: float, lo: float, hi: float) -> float:
    return min(max(v, lo), hi)


def ref_change(o: float, delta_max: float) -> float:
    if math.isnan(o):
        o = 0.0
    return delta_max * ref_clip(o, -1.0, 1.0)


def ref_simulate(controller, theta0=DEFAULT_THETA0, delta_max=DEFAULT_DELTA, steps=DEFAULT_STEPS):
    """One trial: ``controller(obs)`` maps the observation (a dict by input name) to
    (o1, o2).  Returns the record of t = 0..N (lists), ``y0`` and the fitness."""
    t1, t2 = float(theta0[0]), float(theta0[1])
    x0, y0 = 0.0, H
    rec = {"theta1": [t1], "theta2": [t2], "touch": [ref_touch(t1, t2)], "x0": [x0], "y0": [y0]}
    rewards = []
    for _ in range(steps):
        phi = ref_touch(t1, t2)
        obs = {"theta1": (t1 - 55) / 39, "theta2": (t2 + 34) / 169, "touch": float(phi)}
        o1, o2 = controller(obs)
        n1 = ref_clip(t1 + ref_change(o1, delta_max), *RANGE1)
        n2 = ref_clip(t2 + ref_change(o2, delta_max), *RANGE2)
        if phi:  # equation 2: the tip stays, the body is dragged
            nx = x0 + ref_dx(t1, t2) - ref_dx(n1, n2)
            y0 = max(H, -ref_dy(n1, n2))
        else:  # equation 1: the body stays
            nx = x0
        rewards.append(nx - x0)
        t1, t2, x0 = n1, n2, nx
        for key, value in zip(rec, (t1, t2, ref_touch(t1, t2), x0, y0), strict=True):
            rec[key].append(value)
    rec["fitness"] = sum(rewards) / steps
    rec["rewards"] = rewards
    return rec


def ref_controller(genome):
    """The genome as a closed-loop controller: the outputs of the last of all observations
    so far (the recurrent state is carried by re-running the history)."""
    rows: list[dict[str, float]] = []

    def controller(obs):
        rows.append({name: obs[name] for name in genome.inputs})
        with np.errstate(all="ignore"):
            out = evaluate_reference(genome, rows)[-1]
        return float(out[0]), float(out[1])

    return controller


def ref_lattice(v0: float, lo: float, hi: float, d: int) -> list[float]:
    """Every angle one joint reaches from v0 by integer moves in [-d, d], clipped."""
    seen = {round(v0, 9): v0}
    frontier = [v0]
    while frontier:
        new = []
        for v in frontier:
            for k in range(-d, d + 1):
                w = ref_clip(v + k, lo, hi)
                if round(w, 9) not in seen:
                    seen[round(w, 9)] = w
                    new.append(w)
        frontier = new
    return sorted(seen.values())


def ref_optimum(theta0=DEFAULT_THETA0, delta_max=DEFAULT_DELTA, steps=DEFAULT_STEPS) -> float:
    """v* by dynamic programming over poses and every pair of integer joint changes."""
    d = math.floor(delta_max)
    g1 = ref_lattice(float(theta0[0]), *RANGE1, d)
    g2 = ref_lattice(float(theta0[1]), *RANGE2, d)
    where1 = {round(v, 9): i for i, v in enumerate(g1)}
    where2 = {round(v, 9): i for i, v in enumerate(g2)}
    s1 = [[where1[round(ref_clip(v + k, *RANGE1), 9)] for v in g1] for k in range(-d, d + 1)]
    s2 = [[where2[round(ref_clip(v + k, *RANGE2), 9)] for v in g2] for k in range(-d, d + 1)]
    reach = np.array([[ref_dx(a, b) for b in g2] for a in g1])
    touch = np.array([[ref_touch(a, b) for b in g2] for a in g1], dtype=bool)
    value = np.zeros(reach.shape)
    for _ in range(steps):
        best = np.full(reach.shape, -np.inf)
        for i1, i2 in itertools.product(s1, s2):
            ix = np.ix_(i1, i2)
            np.maximum(best, value[ix] + np.where(touch, reach - reach[ix], 0.0), out=best)
        value = best
    return float(value[where1[round(theta0[0], 9)], where2[round(theta0[1], 9)]]) / steps


def ref_brute_optimum(theta0, delta_max, steps) -> float:
    """v* by enumerating every sequence of integer joint changes with the reference step."""
    d = math.floor(delta_max)
    moves = [(a / delta_max, b / delta_max) for a in range(-d, d + 1) for b in range(-d, d + 1)]
    best = -math.inf
    for seq in itertools.product(moves, repeat=steps):
        control = iter(seq).__next__
        best = max(
            best, ref_simulate(lambda _obs, c=control: c(), theta0, delta_max, steps)["fitness"]
        )
    return best


# -- helpers -------------------------------------------------------------------------------


def eant_process(*args: str) -> subprocess.CompletedProcess:
    """``eant ARGS`` as a subprocess of the installed console script."""
    return subprocess.run([EANT, *args], capture_output=True, text=True, timeout=300)


def eant(*args: str) -> subprocess.CompletedProcess:
    """``eant ARGS`` in this process (the same ``main`` the console script calls), to keep
    the tests fast; :func:`eant_process` checks the real command for a few cases."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(list(args))
    return subprocess.CompletedProcess(["eant", *args], status, out.getvalue(), err.getvalue())


def option_args(theta0=None, delta_max=None, steps=None) -> list[str]:
    out: list[str] = []
    if delta_max is not None:
        out += ["--delta-max", str(delta_max)]
    if steps is not None:
        out += ["--steps", str(steps)]
    if theta0 is not None:
        out += ["--theta0", f"{theta0[0]},{theta0[1]}"]
    return out


def params_of(theta0=None, delta_max=None, steps=None) -> CrawlerParams:
    given = {"theta0": theta0, "delta_max": delta_max, "steps": steps}
    return CrawlerParams(**{k: v for k, v in given.items() if v is not None})


def assert_matches_reference(record: dict, ref: dict, steps: int) -> None:
    """A trial record (the CLI's JSON or a Trial's lists) against the reference."""
    for key in ("theta1", "theta2", "touch", "x0"):
        assert len(record[key]) == steps + 1, key
    assert record["touch"] == ref["touch"]
    assert all(v in (0, 1) and type(v) is int for v in record["touch"])
    for key in ("theta1", "theta2", "x0"):
        np.testing.assert_allclose(record[key], ref[key], rtol=0, atol=1e-9, err_msg=key)
    assert record["fitness"] == pytest.approx(ref["fitness"], abs=1e-12)
    # The fitness is the mean reward, and the rewards are the steps of x0.
    assert record["fitness"] == pytest.approx(record["x0"][-1] / steps, abs=1e-12)


# Task variants of the options: range ends, non-integer poses and δmax.
VARIANTS = [
    {},
    {"delta_max": 5},
    {"delta_max": 7.5},
    {"delta_max": 15},
    {"delta_max": 20},
    {"steps": 1},
    {"steps": 10},
    {"steps": 100},
    {"theta0": (60, 100)},
    {"theta0": (90, 10)},
    {"theta0": (55, -34)},
    {"theta0": (94, 135)},
    {"theta0": (75.5, 50.25)},
    {"delta_max": 7.5, "theta0": (75.5, 50.25), "steps": 30},
]

LINEAR = eantlang.loads("N0/4 Itheta1 Itheta2 Itouch B N1/4 Itheta1 Itheta2 Itouch B")[0]

GAITS = {
    "handmade": Path(HANDMADE).read_text(),
    # inputs in another order than the observation's: they are fed by name
    "reordered": (
        "genome rev {\n  inputs touch theta2 theta1\n"
        "  N0/3 Itheta1=-3.9 Itouch=-10 B=3.2\n  N1/3 Itheta2=-16.9 Itouch=-30 B=3.8\n}\n"
    ),
    # a bare gene list reading a subset of the inputs, saturated and fractional moves
    "subset": "N0/2 Itouch=-10 B=0.9 N1/2 Itouch=-10 Itheta2=0.3\n",
    # outputs +inf and -inf (sums that overflow): full moves
    "infinite": "N0/2 B=1e308 B=1e308\nN1/2 B=-1e308 B=-1e308\n",
    # output 0 is inf - inf = NaN: the joint stays
    "nan": "N0/2 N2/2 B=1e308 B=1e308 N3/2=-1 B=1e308 B=1e308\nN1/1 B=-0.35\n",
    # recurrent tanh neurons: fractional moves, a gait that crawls at 1.69 cm/step
    "recurrent": "N0/3:tanh JR0=-4.3 Itouch=-3.9 B=5.5 N1/3:tanh JR1=-3.9 Itheta2=-10 B=-0.1\n",
}


# -- one trial: eant crawl --json and run_trial against the reference ----------------------


FRACTIONAL = {"delta_max": 7.5, "theta0": (75.5, 50.25), "steps": 30}
CLI_CASES = [(name, FRACTIONAL, False) for name in sorted(GAITS)] + [
    ("handmade", {}, True),
    ("recurrent", {"theta0": (94, 135)}, True),
    ("infinite", {"theta0": (55, -34), "delta_max": 20, "steps": 10}, False),
]


@pytest.mark.parametrize(("name", "variant", "process"), CLI_CASES)
def test_cli_json_matches_the_reference(name, variant, process, tmp_path):
    path = tmp_path / f"{name}.eant"
    path.write_text(GAITS[name])
    genome = eantlang.load(str(path))[0]
    p = params_of(**variant)
    ref = ref_simulate(ref_controller(genome), p.theta0, p.delta_max, p.steps)
    runner = eant_process if process else eant
    run = runner("crawl", str(path), "--json", *option_args(**variant))
    assert run.returncode == 0 and run.stderr == ""
    record = json.loads(run.stdout)
    assert set(record) == {"fitness", "theta1", "theta2", "touch", "x0"}
    assert type(record["fitness"]) is float
    assert_matches_reference(record, ref, p.steps)


def test_cli_plain_form_prints_the_json_fitness():
    args = option_args(**FRACTIONAL)
    plain = eant_process("crawl", HANDMADE, *args)
    record = json.loads(eant("crawl", HANDMADE, "--json", *args).stdout)
    assert plain.returncode == 0 and plain.stderr == ""
    assert float(plain.stdout) == record["fitness"] != 0


def test_the_gaits_exercise_the_contract():
    """The hand-written gaits are not idle: they touch, drag forward and backward, saturate,
    and meet NaN and infinite outputs."""
    fitness = {}
    for name, text in GAITS.items():
        genome = eantlang.loads(text)[0]
        fitness[name] = ref_simulate(ref_controller(genome))["fitness"]
    assert fitness["handmade"] == fitness["reordered"] == pytest.approx(1.9828395308288176)
    assert fitness["infinite"] > 0 and fitness["recurrent"] > 1.5
    nan = ref_simulate(ref_controller(eantlang.loads(GAITS["nan"])[0]), steps=3)
    assert nan["theta1"] == [75.0] * 4 and nan["theta2"] == [50.0, 46.5, 43.0, 39.5]


@pytest.mark.parametrize(
    "variant", VARIANTS, ids=[",".join(f"{k}={v}" for k, v in x.items()) or "-" for x in VARIANTS]
)
def test_handmade_gait_under_every_variant(variant):
    genome = eantlang.load(HANDMADE)[0]
    p = params_of(**variant)
    ref = ref_simulate(ref_controller(genome), p.theta0, p.delta_max, p.steps)
    trial = run_trial(genome, p)
    record = {k: getattr(trial, k).tolist() for k in ("theta1", "theta2", "touch", "x0")}
    record["fitness"] = float(trial.fitness)
    assert_matches_reference(record, ref, p.steps)
    np.testing.assert_allclose(trial.y0, ref["y0"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(trial.rewards, ref["rewards"], rtol=0, atol=1e-9)


CONTROLLERS = {
    "inputs": ("theta1", "theta2", "touch"),
    "min_outputs": 2,
    "max_outputs": 2,
    "declared": True,
}


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(genome=es.genomes(**CONTROLLERS, activations=False), variant=st.sampled_from(VARIANTS))
def test_random_linear_controllers_match_the_reference(genome, variant):
    """Linear neurons (recurrent ones too, which may overflow to ±inf and NaN): the
    reference evaluator and the interpreter's fast path agree to the last bits here."""
    p = params_of(**variant)
    ref = ref_simulate(ref_controller(genome), p.theta0, p.delta_max, p.steps)
    with np.errstate(all="ignore"):
        trial = run_trial(genome, p)
    record = {k: getattr(trial, k).tolist() for k in ("theta1", "theta2", "touch", "x0")}
    record["fitness"] = float(trial.fitness)
    assert_matches_reference(record, ref, p.steps)


def network_controller(genome):
    """The genome as the task evaluates it (a population of one of the batched numpy path,
    whose exp/tanh may differ from the math module's in the last bit: a chaotic recurrent
    controller then drifts away from :func:`ref_controller` within 30 steps)."""
    net = Network(genome, weights=genome.weights[np.newaxis, :])

    def controller(obs):
        with np.errstate(all="ignore"):
            out = net.step(np.array([[obs[name] for name in genome.inputs]]))[0]
        return float(out[0]), float(out[1])

    return controller


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(genome=es.genomes(**CONTROLLERS), variant=st.sampled_from(VARIANTS))
def test_random_controllers_any_activation_match_the_reference_simulation(genome, variant):
    p = params_of(**variant)
    ref = ref_simulate(network_controller(genome), p.theta0, p.delta_max, p.steps)
    with np.errstate(all="ignore"):
        trial = run_trial(genome, p)
    record = {k: getattr(trial, k).tolist() for k in ("theta1", "theta2", "touch", "x0")}
    record["fitness"] = float(trial.fitness)
    assert_matches_reference(record, ref, p.steps)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    scale=st.sampled_from([1.0, 3.0, 10.0, 30.0]),
    variant=st.sampled_from(VARIANTS),
)
def test_random_linear_gaits_match_the_reference(seed, scale, variant):
    """Two linear neurons over all inputs and a bias: about a quarter of them move."""
    w = np.random.default_rng(seed).normal(0.0, scale, size=len(LINEAR))
    genome = LINEAR.with_weights(w)
    p = params_of(**variant)
    ref = ref_simulate(ref_controller(genome), p.theta0, p.delta_max, p.steps)
    trial = run_trial(genome, p)
    record = {k: getattr(trial, k).tolist() for k in ("theta1", "theta2", "touch", "x0")}
    record["fitness"] = float(trial.fitness)
    assert_matches_reference(record, ref, p.steps)


def test_touch_slack_never_decides_on_the_grids():
    """ours compares −dy ≥ H − 1e-9; on the 1°, ½° and ¼° grids no pose is within 1e-4 cm
    of the ground, so the slack cannot differ from the contract's plain comparison there."""
    for step in (1.0, 0.5, 0.25):
        a = np.arange(RANGE1[0], RANGE1[1] + 1e-9, step)
        b = np.arange(RANGE2[0], RANGE2[1] + 1e-9, step)
        gap = min(abs(-ref_dy(x, y) - H) for x in a.tolist() for y in b.tolist())
        assert gap > 1e-4


def test_range_ends_and_non_integer_start_in_the_json():
    run = eant("crawl", HANDMADE, "--json", "--theta0", "94,135", "--steps", "1")
    rec = json.loads(run.stdout)
    assert rec["theta1"][0] == 94.0 and rec["theta2"][0] == 135.0 and len(rec["x0"]) == 2
    run = eant("crawl", HANDMADE, "--json", "--theta0", "75.5,50.25", "--delta-max", "7.5")
    rec = json.loads(run.stdout)
    assert rec["theta1"][:2] == [75.5, 83.0] and rec["theta2"][0] == 50.25


@pytest.mark.parametrize(
    "args",
    [
        ["--delta-max", "0"],
        ["--delta-max", "-5"],
        ["--steps", "0"],
        ["--steps", "2.5"],
        ["--theta0", "100,0"],
        ["--theta0", "75"],
        ["--theta0", "55,-34.5"],
        ["--theta0", "nan,50"],
    ],
)
def test_bad_task_options_are_one_line_usage_errors(args, tmp_path):
    out = str(tmp_path / "run")
    for argv in (
        ["crawl", HANDMADE, *args],
        ["crawl", "--optimum", *args],
        ["evolve", "crawler", "--budget", "5", "--quiet", "--out", out, *args],
    ):
        run = eant(*argv)
        assert run.returncode == 2 and run.stdout == ""
        assert run.stderr.count("\n") == 1 and "Traceback" not in run.stderr


# -- the optimum v* ------------------------------------------------------------------------


def test_optimum_defaults_on_the_command_line():
    run = eant_process("crawl", "--optimum")
    assert run.returncode == 0 and run.stderr == ""
    assert round(float(run.stdout), 4) == 2.2234
    assert float(run.stdout) == pytest.approx(ref_optimum(), abs=1e-12)


@pytest.mark.parametrize(
    "variant",
    [
        {"steps": 10},
        {"steps": 1},
        {"delta_max": 5},
        {"delta_max": 7.5, "steps": 12},
        {"theta0": (90, 10), "steps": 12},
        {"theta0": (75.5, 50.25), "delta_max": 3.5, "steps": 15},
    ],
)
def test_optimum_matches_the_reference_programme(variant):
    run = eant("crawl", "--optimum", *option_args(**variant))
    assert run.returncode == 0
    assert float(run.stdout) == pytest.approx(ref_optimum(**variant), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize(
    ("theta0", "delta_max", "steps"),
    [((90, 10), 2, 3), ((93, 30), 2, 3), ((93.5, 30.5), 1.5, 4), ((94, -34), 2, 3)],
)
def test_optimum_matches_brute_force(theta0, delta_max, steps):
    want = ref_brute_optimum(theta0, delta_max, steps)
    assert ref_optimum(theta0, delta_max, steps) == pytest.approx(want, abs=1e-12)
    p = CrawlerParams(theta0=theta0, delta_max=delta_max, steps=steps)
    assert optimal_velocity(p) == pytest.approx(want, abs=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("variant", VARIANTS)
def test_optimum_every_variant(variant):
    run = eant("crawl", "--optimum", *option_args(**variant))
    assert float(run.stdout) == pytest.approx(ref_optimum(**variant), rel=1e-12, abs=1e-12)


# -- eant evolve crawler -------------------------------------------------------------------

SUMMARY_TYPES = {"task": str, "seed": int, "solved": bool, "interactions": int}


def evolve(out: Path, *args: str, process: bool = False) -> dict:
    run = (eant_process if process else eant)("evolve", *args, "--out", str(out), "--quiet")
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr
    return json.loads((out / "summary.json").read_text())


def check_summary(summary: dict, task: str, seed: int, budget: int) -> None:
    for key, kind in SUMMARY_TYPES.items():
        assert type(summary[key]) is kind, key
    assert type(summary["best_fitness"]) is float
    assert summary["task"] == task and summary["seed"] == seed
    assert 1 <= summary["interactions"] <= budget
    if not summary["solved"]:
        assert summary["interactions"] == budget  # every trial of the budget was used


def check_best(out: Path, summary: dict, target: float, task_args: list[str]) -> None:
    """What a tester does with a run: re-evaluate DIR/best.eant with the same options."""
    v_star = float(eant("crawl", "--optimum", *task_args).stdout)
    run = eant("crawl", str(out / "best.eant"), "--json", *task_args)
    assert run.returncode == 0, run.stderr
    fitness = json.loads(run.stdout)["fitness"]
    assert fitness == summary["best_fitness"]
    assert (fitness >= target * v_star) == summary["solved"]


EVOLVE_CASES = [
    pytest.param(0, option_args(**FRACTIONAL), 0.8, id="fractional"),
    pytest.param(2, ["--theta0", "90,10"], 0.8, marks=pytest.mark.slow, id="touching-start"),
    pytest.param(1, ["--delta-max", "20"], 0.8, marks=pytest.mark.slow, id="delta-20"),
    pytest.param(1, ["--steps", "100"], 0.6, marks=pytest.mark.slow, id="steps-100-target-0.6"),
]


@pytest.mark.parametrize(("seed", "task_args", "target"), EVOLVE_CASES)
def test_evolved_controller_re_evaluates_to_its_summary(tmp_path, seed, task_args, target):
    extra = ["--target", str(target)] if target != 0.8 else []
    out = tmp_path / "run"
    summary = evolve(out, "crawler", "--seed", str(seed), "--budget", "3000", *task_args, *extra)
    check_summary(summary, "crawler", seed, 3000)
    assert summary["solved"]
    check_best(out, summary, target, task_args)


def test_unsolved_run_counts_every_trial_and_keeps_its_best(tmp_path):
    summary = evolve(tmp_path / "run", "crawler", "--seed", "5", "--budget", "30", process=True)
    check_summary(summary, "crawler", 5, 30)
    assert not summary["solved"] and summary["interactions"] == 30
    check_best(tmp_path / "run", summary, 0.8, [])


def test_same_seed_same_results_and_lower_target_solves_no_later(tmp_path):
    a = evolve(tmp_path / "a", "crawler", "--seed", "0", "--budget", "3000", process=True)
    b = evolve(tmp_path / "b", "crawler", "--seed", "0", "--budget", "3000")
    for s in (a, b):
        s.pop("wall_time_s", None)  # a measurement, not a result
    assert a == b
    assert (tmp_path / "a" / "best.eant").read_bytes() == (
        tmp_path / "b" / "best.eant"
    ).read_bytes()
    check_best(tmp_path / "a", a, 0.8, [])
    half = evolve(tmp_path / "h", "crawler", "--seed", "0", "--budget", "3000", "--target", "0.5")
    assert a["solved"] and half["solved"]
    assert half["interactions"] < a["interactions"]
    check_best(tmp_path / "h", half, 0.5, [])


def test_evolve_xor_summary(tmp_path):
    summary = evolve(tmp_path / "x", "xor", "--seed", "2", "--budget", "3000")
    check_summary(summary, "xor", 2, 3000)
    assert eantlang.load(str(tmp_path / "x" / "best.eant"))[0].n_outputs == 1


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize(
    "task_args",
    [[], *[option_args(**v) for v in VARIANTS[1:]], ["--target", "0.5"], ["--target", "0.95"]],
)
def test_evolve_sweep(tmp_path, seed, task_args):
    target = float(task_args[-1]) if "--target" in task_args else 0.8
    crawl_args = [] if "--target" in task_args else task_args
    summary = evolve(
        tmp_path / "run", "crawler", "--seed", str(seed), "--budget", "3000", *task_args
    )
    check_summary(summary, "crawler", seed, 3000)
    check_best(tmp_path / "run", summary, target, crawl_args)


# -- the Gymnasium environment -------------------------------------------------------------


@pytest.mark.parametrize(
    "variant",
    [{}, {"delta_max": 7.5, "theta0": (75.5, 50.25), "steps": 30}, {"theta0": (90, 10)}],
)
@pytest.mark.parametrize("name", ["handmade", "infinite", "recurrent"])
def test_gym_episode_matches_the_reference(variant, name):
    import gymnasium as gym

    import eantlang.envs  # registers the environment

    genome = eantlang.loads(GAITS[name])[0]
    p = params_of(**variant)
    ref = ref_simulate(ref_controller(genome), p.theta0, p.delta_max, p.steps)
    kwargs = {k: v for k, v in variant.items()}
    env = gym.make("eantlang/Crawler-v0", **kwargs)
    obs, info = env.reset(seed=3)
    control = ref_controller(genome)
    rewards, x0 = [], [info["x0"]]
    truncated = terminated = False
    while not (truncated or terminated):
        scaled = dict(zip(("theta1", "theta2", "touch"), obs.tolist(), strict=True))
        obs, reward, terminated, truncated, info = env.step(np.array(control(scaled)))
        rewards.append(reward)
        x0.append(info["x0"])
    assert not terminated and len(rewards) == p.steps
    np.testing.assert_allclose(rewards, ref["rewards"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(x0, ref["x0"], rtol=0, atol=1e-9)
    assert sum(rewards) / p.steps == pytest.approx(ref["fitness"], abs=1e-12)


def test_a_tip_exactly_on_the_ground_touches():
    """ "At or below the ground": poses solved for −dy = H touch, even where the float
    arithmetic lands a few ulps above the ground (ours has a 1e-9 cm slack; the plain
    comparison would say 0 for about 2 % of them); 1e-5° higher the tip is in the air."""
    idle = eantlang.loads("N0/1 B=0 N1/1 B=0")[0]
    for t1 in np.linspace(87.0, 94.0, 15).tolist():
        t2 = math.degrees(math.acos((H + L1 * math.cos(math.radians(t1))) / L2))
        for on_ground, pose in ((1, (t1, t2)), (0, (t1, t2 + 1e-5))):
            trial = run_trial(idle, CrawlerParams(theta0=pose, steps=1))
            assert trial.touch.tolist() == [on_ground, on_ground]
    run = eant_process("crawl", HANDMADE, "--json", "--theta0", "90,25.84193276316711")
    assert json.loads(run.stdout)["touch"][0] == 1


# Evolved by `eant evolve crawler --delta-max 7.5 --target 1.0 --strategy cmaes --seed 1`.
BEYOND = """genome best {
  inputs theta1 theta2 touch
  outputs 2
  N0/4=5.898901531247333 Itheta1=0.9144603403457323 Itheta2=4.704236321312499
  Itouch=-3.2160700643043 N2/2=5.699887602276563 Itheta1=-0.7045398383261536
  Itheta2=3.857882067551705
  N1/4=4.71621662569481 Itheta1=3.7617228231770117 Itheta2=-7.711172894118784
  Itouch=-8.369952792276246 B=-0.49605409836328124
}
"""


def test_v_star_is_over_whole_degree_moves_not_a_bound_for_fractional_delta_max(tmp_path):
    """Our reading of "integer joint changes in [−δmax, δmax]" for δmax = 7.5: moves of at
    most 7°, v* = 1.5291.  A controller moves 7.5° and beats it (1.5743, 103 % of v*):
    v* is the contract's yardstick, not an upper bound on fitness."""
    v_star = float(eant("crawl", "--optimum", "--delta-max", "7.5").stdout)
    assert v_star == pytest.approx(ref_optimum(delta_max=7), abs=1e-12)
    assert round(v_star, 4) == 1.5291
    path = tmp_path / "beyond.eant"
    path.write_text(BEYOND)
    ref = ref_simulate(ref_controller(eantlang.loads(BEYOND)[0]), delta_max=7.5)
    fitness = float(eant("crawl", str(path), "--delta-max", "7.5").stdout)
    assert fitness == pytest.approx(ref["fitness"], abs=1e-9)
    assert fitness > 1.02 * v_star
