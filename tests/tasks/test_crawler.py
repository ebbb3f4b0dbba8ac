"""The crawler's simulation core and its optimum (contract: docs/crawler.md)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eantlang.errors import EantError
from eantlang.tasks.crawler import (
    CrawlerError,
    CrawlerParams,
    CrawlerState,
    arm_vector,
    initial_state,
    joint_changes,
    observe,
    optimal_actions,
    optimal_velocity,
    run_policy,
    step,
    step_deltas,
    touching,
)

P = CrawlerParams()


def one(t1: float, t2: float, x0: float = 0.0, y0: float = 18.0) -> CrawlerState:
    return CrawlerState(*(np.array([v], dtype=float) for v in (t1, t2, x0, y0)))


def dx_(t1: float, t2: float) -> float:
    return 34 * math.sin(math.radians(t1)) + 20 * math.sin(math.radians(t2))


def dy_(t1: float, t2: float) -> float:
    return 34 * math.cos(math.radians(t1)) - 20 * math.cos(math.radians(t2))


# -- parameters ----------------------------------------------------------------------------


def test_defaults_are_the_contracts():
    assert (P.l1, P.l2, P.H) == (34.0, 20.0, 18.0)
    assert P.theta1_range == (55.0, 94.0) and P.theta2_range == (-34.0, 135.0)
    assert P.theta0 == (75.0, 50.0) and P.delta_max == 10.0 and P.steps == P.N == 50
    assert hash(P) == hash(CrawlerParams())
    assert CrawlerParams(theta0=[75, 50]) == P  # lists become tuples of floats


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"steps": 0}, "steps=0"),
        ({"steps": -3}, "steps=-3"),
        ({"steps": 2.5}, "steps=2.5"),
        ({"delta_max": 0}, "delta_max=0"),
        ({"delta_max": float("nan")}, "delta_max=nan"),
        ({"l1": -1}, "l1=-1"),
        ({"H": "18"}, "H='18'"),
        ({"theta0": (100, 50)}, "joint 1 is 100"),
        ({"theta0": (75, -40)}, "joint 2 is -40"),
        ({"theta0": (75,)}, "theta0=(75,)"),
        ({"theta1_range": (94, 55)}, "theta1_range=(94, 55)"),
        ({"theta2_range": "ab"}, "theta2_range='ab'"),
    ],
)
def test_bad_parameters_name_argument_and_value(kwargs, needle):
    with pytest.raises(CrawlerError) as info:
        CrawlerParams(**kwargs)
    assert needle in str(info.value)
    assert isinstance(info.value, EantError) and isinstance(info.value, ValueError)


# -- one step ------------------------------------------------------------------------------


def test_arm_and_touch_hand_computed():
    dx, dy = arm_vector(np.array([75.0]), np.array([50.0]), P)
    assert dx[0] == pytest.approx(34 * 0.9659258 + 20 * 0.7660444, abs=1e-5)
    assert dy[0] == pytest.approx(34 * 0.2588190 - 20 * 0.6427876, abs=1e-5)
    assert not touching(np.array([75.0]), np.array([50.0]), P)[0]  # tip 13.9 cm up
    assert touching(np.array([90.0]), np.array([10.0]), P)[0]  # -dy = 19.7 >= 18


def test_touch_exactly_at_the_ground_counts():
    # theta1 = 90, theta2 = 0: -dy = 20 - 34 cos 90° = 20 exactly; cos 90° rounds to 6e-17.
    params = CrawlerParams(H=20.0, theta1_range=(55, 94), theta2_range=(-34, 135))
    assert touching(np.array([90.0]), np.array([0.0]), params)[0]
    assert not touching(np.array([90.0]), np.array([1.0]), params)[0]


def test_observation_is_scaled_by_the_ranges():
    obs = observe(np.array([55.0, 94.0, 75.0]), np.array([-34.0, 135.0, 50.0]), P)
    assert obs.shape == (3, 3) and obs.dtype == np.float64
    np.testing.assert_allclose(obs[:, 0], [0, 1, 20 / 39])
    np.testing.assert_allclose(obs[:, 1], [0, 1, 84 / 169])
    other = CrawlerParams(theta1_range=(50, 100), theta2_range=(0, 100), theta0=(60, 20))
    np.testing.assert_allclose(
        observe(np.array([60.0]), np.array([20.0]), other)[0, :2], [0.2, 0.2]
    )


def test_step_not_touching_moves_only_the_arm():
    new, reward = step(one(75, 50, 3.0, 18.0), np.array([[0.5, -0.3]]), P)
    assert (new.theta1[0], new.theta2[0]) == (80.0, 47.0)
    assert (new.x0[0], new.y0[0], reward[0]) == (3.0, 18.0, 0.0)


def test_step_touching_drags_the_body():
    new, reward = step(one(90, 10, 1.0, 18.0), np.array([[-0.2, 0.1]]), P)
    assert (new.theta1[0], new.theta2[0]) == (88.0, 11.0)
    x0 = 1.0 + dx_(90, 10) - dx_(88, 11)
    assert new.x0[0] == pytest.approx(x0, abs=1e-12)
    assert new.x0[0] == pytest.approx(1.0 - 0.32251, abs=1e-4)
    assert new.y0[0] == pytest.approx(max(18.0, -dy_(88, 11)), abs=1e-12)
    assert new.y0[0] == pytest.approx(18.4460, abs=1e-4)
    assert reward[0] == pytest.approx(x0 - 1.0, abs=1e-12)


def test_step_touching_body_never_below_its_height():
    # Touching at (90, 20); the move lifts the tip: y0 = max(H, -dy) = H.
    assert touching(np.array([90.0]), np.array([20.0]), P)[0]
    new, reward = step(one(90, 20), np.array([[0.0, 1.0]]), P)
    assert -dy_(90, 30) < 18 and new.y0[0] == 18.0
    assert reward[0] == pytest.approx(dx_(90, 20) - dx_(90, 30), abs=1e-12) and reward[0] < 0


def test_clipping_at_the_joint_limits():
    new, _ = step(one(92, -30), np.array([[1.0, -1.0]]), P)
    assert (new.theta1[0], new.theta2[0]) == (94.0, -34.0)
    new, _ = step(one(57, 130), np.array([[-1.0, 1.0]]), P)
    assert (new.theta1[0], new.theta2[0]) == (55.0, 135.0)


def test_nan_infinite_and_huge_outputs():
    out = np.array([[np.nan, np.inf], [-np.inf, 1e300], [-1e300, np.nan], [0.25, -2.0]])
    np.testing.assert_array_equal(joint_changes(out, P), [[0, 10], [-10, 10], [-10, 0], [2.5, -10]])
    state = initial_state(P, 4)
    new, reward = step(state, out, P)
    np.testing.assert_array_equal(new.theta1, [75, 65, 65, 77.5])
    np.testing.assert_array_equal(new.theta2, [60, 60, 50, 40])
    assert np.all(np.isfinite(reward))


def test_batch_rows_are_independent():
    rng = np.random.default_rng(1)
    t1 = rng.uniform(55, 94, 20)
    t2 = rng.uniform(-34, 135, 20)
    state = CrawlerState(t1, t2, rng.normal(size=20), np.full(20, 18.0))
    out = rng.uniform(-1.5, 1.5, (20, 2))
    new, reward = step(state, out, P)
    for i in range(20):
        s1, r1 = step(CrawlerState(*(a[i : i + 1] for a in state)), out[i : i + 1], P)
        assert tuple(a[0] for a in s1) == tuple(a[i] for a in new) and r1[0] == reward[i]


# -- trials with a policy function ---------------------------------------------------------


def reflex(obs: np.ndarray) -> np.ndarray:
    """Touching: sweep both joints back; else head for the pose (87, 4), just touching."""
    touch = obs[:, 2] > 0.5
    t1 = 55 + 39 * obs[:, 0]
    t2 = -34 + 169 * obs[:, 1]
    reach = np.stack([(87 - t1) / 10, (4 - t2) / 10], axis=1)
    return np.where(touch[:, None], -1.0, reach)


def test_run_policy_records_every_time_step():
    trial = run_policy(reflex, P, batch=2)
    n = P.steps
    for arr in (trial.theta1, trial.theta2, trial.touch, trial.x0, trial.y0):
        assert arr.shape == (2, n + 1)
    one_trial = trial.row(0)
    assert one_trial.theta1[0] == 75 and one_trial.theta2[0] == 50
    assert one_trial.x0[0] == 0 and one_trial.y0[0] == 18
    assert one_trial.fitness == pytest.approx(np.mean(np.diff(one_trial.x0)), abs=1e-12)
    assert one_trial.fitness == pytest.approx(one_trial.x0[-1] / n, abs=1e-12)
    assert one_trial.fitness > 0
    np.testing.assert_array_equal(
        one_trial.touch, touching(one_trial.theta1, one_trial.theta2, P).astype(int)
    )
    rec = one_trial.to_json()
    assert set(rec) == {"fitness", "theta1", "theta2", "touch", "x0"}
    assert all(len(rec[k]) == n + 1 for k in ("theta1", "theta2", "touch", "x0"))


def test_run_policy_rejects_wrong_output_shape():
    with pytest.raises(CrawlerError, match="2 outputs"):
        run_policy(lambda obs: np.zeros((len(obs), 3)), P)


def test_still_robot_has_zero_fitness():
    trial = run_policy(lambda obs: np.zeros((len(obs), 2)), P).row(0)
    assert trial.fitness == 0.0 and np.all(trial.theta1 == 75)


# -- the optimum ---------------------------------------------------------------------------


def test_v_star_of_the_defaults():
    assert round(optimal_velocity(), 4) == 2.2234
    assert optimal_velocity(CrawlerParams()) == optimal_velocity()


@pytest.mark.parametrize("n", [1, 2, 7, 30])
def test_one_more_step_never_loses_distance(n):
    # The robot may always stand still for a step, so the best total distance grows with N.
    shorter, longer = CrawlerParams(steps=n), CrawlerParams(steps=n + 1)
    assert optimal_velocity(longer) * (n + 1) >= optimal_velocity(shorter) * n - 1e-12


def replay(actions: np.ndarray, params: CrawlerParams) -> float:
    state = initial_state(params, 1)
    total = 0.0
    for d in actions:
        state, r = step_deltas(state, d[None, :], params)
        total += r[0]
    return total / params.steps


@pytest.mark.parametrize(
    "params",
    [
        CrawlerParams(),
        CrawlerParams(delta_max=5, steps=20),
        CrawlerParams(theta0=(90, 0), steps=7),
        CrawlerParams(theta0=(75.5, 50.25), delta_max=3.7, steps=12),
    ],
)
def test_optimal_actions_reach_v_star_in_the_real_simulation(params):
    actions = optimal_actions(params)
    d = math.floor(params.delta_max)
    assert actions.shape == (params.steps, 2)
    assert np.all(actions == np.round(actions)) and np.all(np.abs(actions) <= d)
    assert replay(actions, params) == pytest.approx(optimal_velocity(params), abs=1e-9)


def brute_force(params: CrawlerParams) -> float:
    """The best mean reward over every sequence of integer joint changes, all simulated
    at once with the real step."""
    d = math.floor(params.delta_max)
    moves = [(a, b) for a in range(-d, d + 1) for b in range(-d, d + 1)]
    seqs = np.array(list(itertools.product(moves, repeat=params.steps)), dtype=float)
    state = initial_state(params, len(seqs))
    total = np.zeros(len(seqs))
    for t in range(params.steps):
        state, r = step_deltas(state, seqs[:, t, :], params)
        total += r
    return float(total.max()) / params.steps


TINY = dict(theta1_range=(86, 94), theta2_range=(10, 40))


@pytest.mark.parametrize(
    "params",
    [
        CrawlerParams(**TINY, theta0=(90, 20), delta_max=2, steps=4),
        CrawlerParams(**TINY, theta0=(88, 30), delta_max=1, steps=5),
        CrawlerParams(**TINY, theta0=(90.5, 24.3), delta_max=1.5, steps=5),
        CrawlerParams(**TINY, theta0=(90, 14), delta_max=2, steps=3),
    ],
)
def test_dynamic_programme_equals_brute_force(params):
    v = optimal_velocity(params)
    assert v > 0
    assert v == pytest.approx(brute_force(params), abs=1e-12)


@settings(max_examples=25, deadline=None)
@given(
    lo1=st.integers(55, 90),
    w1=st.integers(1, 6),
    lo2=st.integers(-34, 40),
    w2=st.integers(1, 8),
    f1=st.floats(0, 1),
    f2=st.floats(0, 1),
    d=st.sampled_from([1, 1.5, 2]),
    n=st.integers(1, 3),
)
def test_dynamic_programme_equals_brute_force_property(lo1, w1, lo2, w2, f1, f2, d, n):
    params = CrawlerParams(
        theta1_range=(lo1, lo1 + w1),
        theta2_range=(lo2, lo2 + w2),
        theta0=(lo1 + round(f1 * w1), lo2 + round(f2 * w2)),
        delta_max=d,
        steps=n,
    )
    assert optimal_velocity(params) == pytest.approx(brute_force(params), abs=1e-12)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.integers(-10, 10), st.integers(-10, 10)), min_size=50, max_size=50))
def test_no_integer_sequence_beats_v_star(moves):
    assert replay(np.array(moves, dtype=float), P) <= optimal_velocity(P) + 1e-12


def test_optimum_is_cached():
    # Speed is measured in bench/, not here: this checks only that a second call with equal
    # parameters reuses the dynamic programme instead of recomputing it.
    from eantlang.tasks.crawler.optimum import _programme

    v = optimal_velocity(CrawlerParams(steps=49))
    hits = _programme.cache_info().hits
    assert optimal_velocity(CrawlerParams(steps=49)) == v
    assert _programme.cache_info().hits == hits + 1


outputs = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=60, deadline=None)
@given(
    t1=st.floats(55, 94),
    t2=st.floats(-34, 135),
    o1=outputs,
    o2=outputs,
    y0=st.floats(18, 40),
    d=st.floats(0.5, 30),
)
def test_step_invariants(t1, t2, o1, o2, y0, d):
    params = CrawlerParams(delta_max=d)
    state = one(t1, t2, 5.0, y0)
    new, reward = step(state, np.array([[o1, o2]]), params)
    assert 55 <= new.theta1[0] <= 94 and -34 <= new.theta2[0] <= 135
    assert abs(new.theta1[0] - t1) <= d + 1e-9 and abs(new.theta2[0] - t2) <= d + 1e-9
    assert np.all(np.isfinite([new.x0[0], new.y0[0], reward[0]]))
    assert reward[0] == new.x0[0] - 5.0
    if touching(state.theta1, state.theta2, params)[0]:
        assert new.y0[0] >= 18.0
        assert reward[0] == pytest.approx(dx_(t1, t2) - dx_(new.theta1[0], new.theta2[0]))
    else:
        assert reward[0] == 0.0 and new.y0[0] == y0
    obs = observe(new.theta1, new.theta2, params)
    assert np.all((obs >= 0) & (obs <= 1)) and obs[0, 2] in (0.0, 1.0)
