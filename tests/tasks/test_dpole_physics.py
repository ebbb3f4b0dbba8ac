"""The double pole's physics against the contract (docs/dpole.md), re-derived.

The equations of motion are re-derived here independently, from the Lagrangian of a cart
with two uniform rods (mass-matrix form, solved by numpy), and integrated by a generic RK4;
the compiled functions of eantlang.tasks.dpole.physics and the plain-Python reference must
agree with them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eantlang.tasks.dpole import physics, reference

M, M1, M2, L1, L2, G, MUP = 1.0, 0.1, 0.01, 0.5, 0.05, 9.8, 0.000002


def lagrangian_derivatives(s, f):
    """ṡ from the mass matrix of the cart and two uniform rods (inertia m l²/3 about the
    centre, so 4/3 m l² about the pivot), with pivot friction torques −μp θ̇."""
    _, xd, t1, t1d, t2, t2d = s
    c1, s1, c2, s2 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2)
    mass = np.array(
        [
            [M + M1 + M2, M1 * L1 * c1, M2 * L2 * c2],
            [M1 * L1 * c1, 4 / 3 * M1 * L1**2, 0.0],
            [M2 * L2 * c2, 0.0, 4 / 3 * M2 * L2**2],
        ]
    )
    rhs = np.array(
        [
            f + M1 * L1 * s1 * t1d**2 + M2 * L2 * s2 * t2d**2,
            M1 * G * L1 * s1 - MUP * t1d,
            M2 * G * L2 * s2 - MUP * t2d,
        ]
    )
    xdd, t1dd, t2dd = np.linalg.solve(mass, rhs)
    return np.array([xd, xdd, t1d, t1dd, t2d, t2dd])


def rk4(deriv, s, f, h):
    k1 = deriv(s, f)
    k2 = deriv(s + h / 2 * k1, f)
    k3 = deriv(s + h / 2 * k2, f)
    k4 = deriv(s + h * k3, f)
    return s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


states = st.tuples(
    st.floats(-2.4, 2.4),
    st.floats(-3, 3),
    st.floats(-0.63, 0.63),
    st.floats(-3, 3),
    st.floats(-0.63, 0.63),
    st.floats(-10, 10),
)
forces = st.floats(-10, 10)


@settings(max_examples=40)
@given(states, forces)
def test_derivatives_match_the_lagrangian(s, f):
    want = lagrangian_derivatives(np.array(s), f)
    got = np.array(physics.derivatives(*s, f))
    assert np.allclose(got, want, rtol=1e-10, atol=1e-10)
    assert np.allclose(reference.derivatives(s, f), want, rtol=1e-10, atol=1e-10)


@settings(max_examples=25)
@given(states, forces)
def test_one_action_is_two_rk4_steps_of_10_ms(s, f):
    want = rk4(lagrangian_derivatives, rk4(lagrangian_derivatives, np.array(s), f, 0.01), f, 0.01)
    got = np.array(s, dtype=np.float64)
    physics.advance(got, f)
    assert np.allclose(got, want, rtol=1e-10, atol=1e-11)
    assert np.allclose(reference.advance(s, f), got, rtol=1e-13, atol=1e-14)


def test_a_hundred_actions_follow_the_lagrangian():
    s = np.array(physics.START)
    want = s.copy()
    for k in range(100):
        f = 10.0 * math.sin(k / 7)
        physics.advance(s, f)
        want = rk4(lagrangian_derivatives, rk4(lagrangian_derivatives, want, f, 0.01), f, 0.01)
    assert np.allclose(s, want, rtol=1e-9, atol=1e-10)


def test_constants_of_the_contract():
    assert physics.START == (0.0, 0.0, 0.07, 0.0, 0.0, 0.0)
    assert (physics.MASS_CART, physics.MASS_POLE_1, physics.MASS_POLE_2) == (1.0, 0.1, 0.01)
    assert (physics.LENGTH_1, physics.LENGTH_2) == (0.5, 0.05)
    assert (physics.GRAVITY, physics.MU_P, physics.FORCE_MAG, physics.TAU) == (
        9.8,
        0.000002,
        10.0,
        0.01,
    )
    assert (physics.X_LIMIT, physics.THETA_LIMIT) == (2.4, 0.628329)


def test_no_cart_friction():
    # At rest and upright, a push accelerates the cart by F / (M + m̃1 + m̃2) exactly.
    xdd = physics.derivatives(0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 10.0)[1]
    assert xdd == pytest.approx(10.0 / (1.0 + 0.1 * 0.25 + 0.01 * 0.25), rel=1e-14)


@pytest.mark.parametrize(
    ("state", "out"),
    [
        ((2.4, 0, 0, 0, 0, 0), False),
        ((-2.4, 0, 0, 0, 0, 0), False),
        ((2.4000001, 0, 0, 0, 0, 0), True),
        ((-2.4000001, 0, 0, 0, 0, 0), True),
        ((0, 0, 0.628329, 0, 0, 0), False),
        ((0, 0, -0.628329, 0, 0, 0), False),
        ((0, 0, 0.6283291, 0, 0, 0), True),
        ((0, 0, 0, 0, -0.6283291, 0), True),
        ((0, 0, 0, 0, 0.628329, 0), False),
        ((0, 100.0, 0, 100.0, 0, 100.0), False),
    ],
)
def test_failure_limits(state, out):
    assert bool(physics.failed(np.array(state, dtype=np.float64))) is out
    assert reference.failed(state) is out


@pytest.mark.parametrize(
    ("y", "sigmoid", "f"),
    [
        (0.5, False, 5.0),
        (-0.25, False, -2.5),
        (3.0, False, 10.0),
        (-7.0, False, -10.0),
        (float("nan"), False, 0.0),
        (0.75, True, 5.0),
        (0.5, True, 0.0),
        (0.0, True, -10.0),
        (1.0, True, 10.0),
        (float("nan"), True, 0.0),
    ],
)
def test_action_mapping(y, sigmoid, f):
    assert physics.force(y, sigmoid) == pytest.approx(f, abs=1e-15)
    assert reference.force(y, sigmoid) == pytest.approx(f, abs=1e-15)


def test_observation_normalisation():
    s = np.array([1.2, -0.5, 0.13, 1.0, -0.26, 4.0])
    out6, out3 = np.empty(6), np.empty(3)
    physics.observe(s, True, out6)
    physics.observe(s, False, out3)
    assert out6.tolist() == [1.2 / 4.8, -0.25, 0.13 / 0.52, 0.5, -0.5, 2.0]
    assert out3.tolist() == [1.2 / 4.8, 0.13 / 0.52, -0.5]
