"""The cart with two poles: constants, equations of motion, RK4 steps, failure, observation.

Wieland's (1991) double pole balancing in the convention of Gomez's simulator as shipped in
Stanley's NEAT package (class ``CartPole`` of ``experiments.cpp``), which produced the
figures of the thesis' Table 5.1; the specification is in ``docs/dpole.md``.  The state
is ``s = (x, ẋ, θ1, θ̇1, θ2, θ̇2)`` (m, m/s, rad, rad/s); pole 1 is the long one.

Every function here is compiled by numba (``@njit(cache=True)``) and works on plain floats
and float64 arrays, so that the episode loops of :mod:`eantlang.tasks.dpole.compiled` call
them without leaving machine code.  They stay callable from Python (numba compiles them on
first use and caches the machine code on disk).  :mod:`eantlang.tasks.dpole.reference` is
the same physics in plain Python, the oracle the tests hold these functions to.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...evaluation.fpmath_jit import cos as _cos
from ...evaluation.fpmath_jit import sin as _sin

__all__ = [
    "FORCE_MAG",
    "GRAVITY",
    "LENGTH_1",
    "LENGTH_2",
    "MASS_CART",
    "MASS_POLE_1",
    "MASS_POLE_2",
    "MU_P",
    "NV_SCALE",
    "START",
    "TAU",
    "THETA_LIMIT",
    "V_SCALE",
    "X_LIMIT",
    "advance",
    "derivatives",
    "failed",
    "force",
    "rk4_step",
]

#: Cart mass M (kg).
MASS_CART = 1.0
#: Pole masses m1, m2 (kg).
MASS_POLE_1 = 0.1
MASS_POLE_2 = 0.01
#: Pole half-lengths l1, l2 (m).
LENGTH_1 = 0.5
LENGTH_2 = 0.05
#: Gravity g (m/s², positive; NEAT's code stores −9.8 and flips the signs).
GRAVITY = 9.8
#: Pivot friction μp of each pole (the cart's friction is 0: NEAT declares but never uses it).
MU_P = 0.000002
#: Force magnitude Fmax (N).
FORCE_MAG = 10.0
#: One RK4 step (s); an action lasts two of them.
TAU = 0.01
#: Failure limits: |x| > 2.4 m, or |θ1| or |θ2| > 0.628329 rad (36°, as NEAT's code writes it).
X_LIMIT = 2.4
THETA_LIMIT = 0.628329
#: The start state s0: the long pole at 0.07 rad (NEAT's and Shark's start).
START: tuple[float, ...] = (0.0, 0.0, 0.07, 0.0, 0.0, 0.0)
#: Divisors of the observation with velocities (x, ẋ, θ1, θ̇1, θ2, θ̇2), as NEAT scales it.
V_SCALE: tuple[float, ...] = (4.8, 2.0, 0.52, 2.0, 0.52, 2.0)
#: Divisors of the observation without velocities (x, θ1, θ2).
NV_SCALE: tuple[float, ...] = (4.8, 0.52, 0.52)


@njit(cache=True)
def _pole(theta: float, omega: float, m: float, half: float) -> tuple[float, float, float]:
    """One pole's effective force F̃, effective mass m̃ and the friction term μp θ̇/(m l)."""
    s = _sin(theta)
    c = _cos(theta)
    friction = MU_P * omega / (m * half)
    f_eff = m * half * omega * omega * s + 0.75 * m * c * (friction - GRAVITY * s)
    m_eff = m * (1.0 - 0.75 * c * c)
    return f_eff, m_eff, friction


@njit(cache=True)
def derivatives(
    x: float, x_dot: float, t1: float, t1_dot: float, t2: float, t2_dot: float, f: float
) -> tuple[float, float, float, float, float, float]:
    """ṡ = (ẋ, ẍ, θ̇1, θ̈1, θ̇2, θ̈2) of the state under the force ``f`` (N) (the
    contract's equations: Wieland's effective forces and masses, μc = 0)."""
    f1, m1, r1 = _pole(t1, t1_dot, MASS_POLE_1, LENGTH_1)
    f2, m2, r2 = _pole(t2, t2_dot, MASS_POLE_2, LENGTH_2)
    x_acc = (f + f1 + f2) / (MASS_CART + m1 + m2)
    t1_acc = -0.75 / LENGTH_1 * (x_acc * _cos(t1) - GRAVITY * _sin(t1) + r1)
    t2_acc = -0.75 / LENGTH_2 * (x_acc * _cos(t2) - GRAVITY * _sin(t2) + r2)
    return x_dot, x_acc, t1_dot, t1_acc, t2_dot, t2_acc


@njit(cache=True)
def rk4_step(s: np.ndarray, f: float, h: float) -> None:
    """One classical RK4 step of length ``h`` of the state ``s`` (6,), in place, the force
    ``f`` held: k1 = ṡ(s), k2 = ṡ(s + h/2·k1), k3 = ṡ(s + h/2·k2), k4 = ṡ(s + h·k3),
    s ← s + h/6·(k1 + 2k2 + 2k3 + k4)."""
    a0, a1, a2, a3, a4, a5 = s[0], s[1], s[2], s[3], s[4], s[5]
    k1 = derivatives(a0, a1, a2, a3, a4, a5, f)
    half = h / 2.0
    k2 = derivatives(
        a0 + half * k1[0],
        a1 + half * k1[1],
        a2 + half * k1[2],
        a3 + half * k1[3],
        a4 + half * k1[4],
        a5 + half * k1[5],
        f,
    )
    k3 = derivatives(
        a0 + half * k2[0],
        a1 + half * k2[1],
        a2 + half * k2[2],
        a3 + half * k2[3],
        a4 + half * k2[4],
        a5 + half * k2[5],
        f,
    )
    k4 = derivatives(
        a0 + h * k3[0],
        a1 + h * k3[1],
        a2 + h * k3[2],
        a3 + h * k3[3],
        a4 + h * k3[4],
        a5 + h * k3[5],
        f,
    )
    sixth = h / 6.0
    for i in range(6):
        s[i] = s[i] + sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True)
def advance(s: np.ndarray, f: float) -> None:
    """One action: the force ``f`` held for two RK4 steps of :data:`TAU` (0.02 s), in place."""
    rk4_step(s, f, TAU)
    rk4_step(s, f, TAU)


@njit(cache=True)
def failed(s: np.ndarray) -> bool:
    """True when the state is outside the limits: x < −2.4 or x > 2.4, |θ1| or |θ2| > 0.628329."""
    return s[0] < -X_LIMIT or s[0] > X_LIMIT or abs(s[2]) > THETA_LIMIT or abs(s[4]) > THETA_LIMIT


@njit(cache=True)
def force(y: float, sigmoid: bool) -> float:
    """The force (N) of the network output ``y``: ``10·clip(y, −1, 1)`` for a linear or tanh
    output, ``10·clip(2y − 1, −1, 1)`` for a sigmoid one (NEAT's ``(o − 0.5)·2·FORCE_MAG``
    inside [0, 1]); NaN gives 0."""
    if math.isnan(y):
        return 0.0
    if sigmoid:
        y = 2.0 * y - 1.0
    if y > 1.0:
        y = 1.0
    elif y < -1.0:
        y = -1.0
    return FORCE_MAG * y


@njit(cache=True)
def observe(s: np.ndarray, velocities: bool, out: np.ndarray) -> None:
    """The normalised observation of the state ``s`` into ``out``: (x/4.8, ẋ/2, θ1/0.52,
    θ̇1/2, θ2/0.52, θ̇2/2) with velocities, (x/4.8, θ1/0.52, θ2/0.52) without."""
    if velocities:
        out[0] = s[0] / 4.8
        out[1] = s[1] / 2.0
        out[2] = s[2] / 0.52
        out[3] = s[3] / 2.0
        out[4] = s[4] / 0.52
        out[5] = s[5] / 2.0
    else:
        out[0] = s[0] / 4.8
        out[1] = s[2] / 0.52
        out[2] = s[4] / 0.52
