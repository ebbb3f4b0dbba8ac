"""Double-pole trials: counting, fitness formulas, the 625-start grid, the runners agreeing
with the plain-Python reference (docs/dpole.md, "Trials, fitness,
evaluations")."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import eantlang
from eantlang.tasks.dpole import (
    DoublePoleError,
    damping_fitness,
    generalization_starts,
    reference,
    run_population,
    run_trial,
)
from eantlang.tasks.dpole.compiled import run_pairs

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
V = "x x_dot theta1 theta1_dot theta2 theta2_dot"


def genome(body: str, inputs: str = V, activation: str = "linear"):
    (g,) = eantlang.loads(
        f"genome g {{\n  inputs {inputs}\n  outputs 1\n  activation {activation}\n  {body}\n}}\n"
    )
    return g


ZERO = genome("N0/2 Ix=0 B=0")
LINEAR = eantlang.load(EXAMPLES / "dpole_linear.eant")[0]
NV = eantlang.load(EXAMPLES / "dpole_nv_champion.eant")[0]


def linear_policy(g):
    """The policy of a one-neuron genome whose genes are inputs and a bias."""
    w = {}
    bias = 0.0
    for gene in g.genes[1:]:
        if isinstance(gene, eantlang.Bias):
            bias += gene.weight
        else:
            w[gene.name] = w.get(gene.name, 0.0) + gene.weight
    names = V.split() if "x_dot" in g.inputs else ["x", "theta1", "theta2"]
    act = math.tanh if g.activation == "tanh" else (lambda s: s)

    def policy(obs):
        return act(sum(w.get(n, 0.0) * o for n, o in zip(names, obs, strict=True)) + bias)

    return policy


@pytest.mark.parametrize("backend", ["compiled", "numpy"])
def test_counting_the_failing_action_does_not_count(backend):
    trial = run_trial(ZERO, backend=backend)
    t, states = reference.trial(lambda o: 0.0)
    assert trial.balanced == t == 22
    assert trial.fitness == 22.0
    assert len(trial.states) == t + 2 == len(states)
    assert np.array_equal(trial.states, np.array(states))
    assert reference.failed(trial.states[-1]) and not reference.failed(trial.states[-2])
    assert trial.states[0].tolist() == [0.0, 0.0, 0.07, 0.0, 0.0, 0.0]


def test_a_failure_on_the_last_action():
    last = run_trial(ZERO, steps=23)
    assert last.balanced == 22 and len(last.states) == 24 and last.failed
    full = run_trial(ZERO, steps=22)
    assert full.balanced == 22 and len(full.states) == 23 and not full.failed


@pytest.mark.parametrize("backend", ["compiled", "numpy"])
def test_a_controller_against_the_reference(backend):
    trial = run_trial(LINEAR, steps=400, backend=backend, start=(0.5, -0.3, -0.02, 0.1))
    t, states = reference.trial(
        linear_policy(LINEAR), steps=400, start=(0.5, -0.3, -0.02, 0.1, 0, 0)
    )
    assert trial.balanced == t == 400 and len(trial.states) == 401
    assert np.allclose(trial.states, np.array(states), rtol=1e-9, atol=1e-12)


def test_the_markov_controller_balances_100000_actions():
    trial = run_trial(LINEAR)
    assert trial.balanced == 100_000 and trial.fitness == 100_000.0 and not trial.failed
    assert len(trial.states) == 100_001


def test_damping_fitness_formula():
    assert damping_fitness(50, 123.0) == pytest.approx(0.1 * 50 / 1000)
    assert damping_fitness(100, 1.0) == pytest.approx(0.1 * 100 / 1000)
    assert damping_fitness(101, 7.5) == pytest.approx(0.1 * 0.101 + 0.9 * 0.1)
    assert damping_fitness(1000, 0.0) == math.inf


@pytest.mark.parametrize("steps", [60, 100, 101, 250, 1000])
def test_damping_fitness_of_a_trial_sums_the_last_100_balanced_states(steps):
    trial = run_trial(NV, velocities=False, steps=steps)
    s = trial.states
    t = trial.balanced
    if t > 100:
        window = s[t - 99 : t + 1, :4]
        assert len(window) == 100
        want = 0.1 * t / 1000 + 0.9 * 0.75 / float(np.sum(np.abs(window)))
    else:
        want = 0.1 * t / 1000
    assert trial.fitness == pytest.approx(want, rel=1e-12)
    assert trial.fitness == pytest.approx(reference.damping_fitness(t, s.tolist()), rel=1e-12)


def test_damping_window_of_a_failed_trial_excludes_the_failing_state():
    # The champion started near the track's end fails after more than 100 actions: the
    # window ends at s_T, the last state inside the limits.
    start = (2.08, 0.3, 0.0, 0.0)
    trial = run_trial(NV, velocities=False, start=start)
    assert 100 < trial.balanced < 1000 and trial.failed
    t = trial.balanced
    window = np.abs(trial.states[t - 99 : t + 1, :4]).sum()
    assert trial.fitness == pytest.approx(0.1 * t / 1000 + 0.9 * 0.75 / window, rel=1e-12)
    starts = trial.states[:1]
    (b,), (d,) = run_pairs([NV], [NV.weights[None]], starts, velocities=False, steps=1000)
    assert b == t and d == pytest.approx(trial.fitness, rel=1e-12)


def test_generalization_grid():
    starts = generalization_starts()
    assert starts.shape == (625, 6)
    assert np.all(starts[:, 4:] == 0)
    levels = (0.05, 0.25, 0.5, 0.75, 0.95)
    spans = (4.32, 2.70, 0.12566304, 0.30019504)
    for i, span in enumerate(spans):
        values = sorted(set(starts[:, i].tolist()))
        assert values == sorted(v * span - span / 2 for v in levels)
    assert starts[0, :4].tolist() == [v * 0.05 - v / 2 for v in spans]
    assert starts[1, :4].tolist() == [
        0.05 * 4.32 - 2.16,
        0.05 * 2.70 - 1.35,
        0.05 * 0.12566304 - 0.12566304 / 2,
        0.25 * 0.30019504 - 0.30019504 / 2,
    ]
    # x varies slowest, then x_dot, theta1, theta1_dot.
    assert len(set(starts[:125, 0].tolist())) == 1 and len(set(starts[:25, 1].tolist())) == 1
    assert len(set(starts[:5, 2].tolist())) == 1
    assert np.allclose(
        sorted(set(np.round(starts[:, 0], 9))), [-1.944, -1.08, 0.0, 1.08, 1.944], atol=1e-12
    )
    assert np.allclose(
        sorted(set(np.round(starts[:, 3], 12))),
        [-0.135087768, -0.07504876, 0.0, 0.07504876, 0.135087768],
    )


def test_population_rows_match_single_trials_and_both_backends():
    # Linear neurons: the kernel and the numpy network give the same bits (tanh may differ
    # in the last bit, which 1,000 actions near the limits can amplify).
    g = LINEAR.replace(activation="linear")
    rng = np.random.default_rng(3)
    w = g.weights[None, :] * rng.uniform(0.3, 1.5, (6, len(g)))
    starts = generalization_starts()[::100][:6]
    b_np, d_np = run_population(g, w, steps=1000, start=starts)
    b_c, d_c = run_pairs([g], [w], starts, velocities=True, steps=1000)
    assert np.array_equal(b_np, b_c) and len(set(b_np.tolist())) > 1
    assert np.array_equal(d_np, d_c)
    for p in range(6):
        for backend in ("compiled", "numpy"):
            trial = run_trial(
                g.with_weights(w[p]), steps=1000, start=starts[p], damping=True, backend=backend
            )
            assert trial.balanced == b_np[p]
            assert trial.fitness == pytest.approx(d_np[p], rel=1e-12)


def test_sigmoid_output_maps_to_ten_times_two_o_minus_one():
    g = genome("N0/2 Ix=0 B=0", activation="sigmoid")  # o = 1/2: no force at all
    assert run_trial(g).balanced == run_trial(ZERO).balanced
    t, _ = reference.trial(lambda o: 1 / (1 + math.exp(-(2.0 * o[0] + 0.3))), sigmoid=True)
    g = genome("N0/2 Ix=2.0 B=0.3", activation="sigmoid")
    assert run_trial(g).balanced == t


def test_recurrent_state_resets_every_trial():
    g = genome(
        "N0/3 Itheta1=-6.8 Itheta2=6.4 JR0=-1.3", inputs="x theta1 theta2", activation="tanh"
    )
    a = run_trial(g, velocities=False)
    b = run_trial(g, velocities=False)
    assert np.array_equal(a.states, b.states)
    starts = np.tile(np.array([0.0, 0.0, 0.07, 0.0, 0.0, 0.0]), (3, 1))
    balanced, _ = run_pairs(
        [g], [np.repeat(g.weights[None], 3, 0)], starts, velocities=False, steps=1000
    )
    assert (balanced == a.balanced).all()


def test_inputs_are_fed_by_name_in_any_order():
    a = genome("N0/3 Itheta1=-0.5 Ix=0.2 B=0.1", inputs="theta1 x")
    b = genome("N0/3 Ix=0.2 Itheta1=-0.5 B=0.1", inputs="x theta1")
    assert np.array_equal(run_trial(a, steps=200).states, run_trial(b, steps=200).states)


def test_genomes_that_do_not_fit():
    with pytest.raises(DoublePoleError, match="x_dot"):
        run_trial(LINEAR, velocities=False)
    (two,) = eantlang.loads("genome t {\n  inputs x\n  N0/1 Ix=1\n  N1/1 Ix=1\n}\n")
    with pytest.raises(DoublePoleError, match="1 output"):
        run_trial(two)
    with pytest.raises(DoublePoleError, match="start"):
        run_trial(ZERO, start=(1.0, 2.0, 3.0))
    with pytest.raises(DoublePoleError, match="steps"):
        run_trial(ZERO, steps=0)
