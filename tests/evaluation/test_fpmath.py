"""eantlang.evaluation.fpmath: one algorithm in three forms (Python, numpy, numba) with the
same bits, close to the true functions, and the same bits on every CPU (pinned digests)."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

from eantlang.evaluation import fpmath, fpmath_arrays

SPECIAL = [
    0.0,
    -0.0,
    1e-300,
    -1e-300,
    5e-324,
    1e-8,
    -1e-8,
    0.3465735902799726,
    0.34657359027997264,
    0.3466,
    22.0,
    22.000000000000004,
    -22.5,
    709.78,
    709.782712893384,
    709.8,
    -745.13,
    -745.2,
    800.0,
    -800.0,
    math.pi,
    -math.pi / 2,
    1e15,
    -1e15,
    1.0000000000000002e15,
    math.inf,
    -math.inf,
    math.nan,
]


def sample() -> np.ndarray:
    rng = np.random.default_rng(1)
    return np.concatenate(
        [
            rng.standard_normal(4000) * 3,
            rng.standard_normal(1000) * 60,
            rng.uniform(-745, 710, 1000),
            np.array(SPECIAL),
        ]
    )


def bits(a) -> bytes:
    a = np.array(a, dtype=np.float64)
    a[np.isnan(a)] = np.nan  # one NaN pattern: the forms may differ in a NaN's sign bit
    return a.tobytes()


FUNCTIONS = ["exp", "tanh", "sigmoid", "gauss", "sin", "cos", "log"]


def domain(name: str, x: np.ndarray) -> np.ndarray:
    if name == "log":  # positive arguments over the whole range, zero and inf included
        return np.abs(x) * np.where(np.arange(len(x)) % 5 == 0, 1e-300, 1.0)
    return x


@pytest.mark.parametrize("name", FUNCTIONS)
def test_the_python_numpy_and_compiled_forms_give_the_same_bits(name):
    from eantlang.evaluation import fpmath_jit

    x = domain(name, sample())
    scalar = [getattr(fpmath, name)(float(v)) for v in x]
    array = getattr(fpmath_arrays, f"{name}_array")(x)
    jitted = [getattr(fpmath_jit, name)(float(v)) for v in x]
    assert bits(scalar) == bits(array)
    assert bits(scalar) == bits(jitted)


def _reference(name: str, v: float) -> float:
    if math.isnan(v):
        return v
    try:
        if name == "sigmoid":
            return 1 / (1 + math.exp(-v)) if v >= 0 else math.exp(v) / (1 + math.exp(v))
        if name == "gauss":
            return math.exp(-v * v)
        if name == "log" and v == 0:
            return -math.inf
        return getattr(math, name)(v)
    except OverflowError:
        return math.inf
    except ValueError:
        return math.nan


@pytest.mark.parametrize(
    ("name", "ulps"),
    [("exp", 1), ("tanh", 3), ("sigmoid", 2), ("gauss", 2), ("sin", 2), ("cos", 3), ("log", 2)],
)
def test_close_to_the_c_library(name, ulps):
    x = domain(name, sample())
    if name in ("sin", "cos"):  # the documented accuracy: |x| < 10 (the physics' angles)
        x = x[~(np.abs(x) >= 10)]
    got = np.array([getattr(fpmath, name)(float(v)) for v in x])
    want = np.array([_reference(name, float(v)) for v in x])
    assert np.array_equal(np.isnan(got), np.isnan(want))
    ok = ~np.isnan(want)
    assert np.array_equal(np.isinf(got[ok]), np.isinf(want[ok]))
    finite = ok & np.isfinite(want) & (want != 0)
    err = np.abs(got[finite] - want[finite]) / np.spacing(np.abs(want[finite]))
    assert err.max() <= ulps


def test_exact_values_and_signs():
    assert fpmath.exp(0.0) == 1.0 and fpmath.log(1.0) == 0.0 and fpmath.cos(0.0) == 1.0
    assert fpmath.tanh(0.0) == 0.0 and math.copysign(1, fpmath.tanh(-0.0)) == -1
    assert fpmath.sigmoid(0.0) == 0.5 and fpmath.gauss(0.0) == 1.0
    assert fpmath.tanh(30.0) == 1.0 and fpmath.tanh(-30.0) == -1.0
    assert fpmath.exp(-800.0) == 0.0 and fpmath.exp(710.0) == math.inf
    assert fpmath.sigmoid(-800.0) == 0.0 and fpmath.sigmoid(800.0) == 1.0
    assert math.isnan(fpmath.sin(math.inf)) and math.isnan(fpmath.log(-1.0))
    assert fpmath.log(0.0) == -math.inf
    # the boundary of exp's range: finite just below, through the 2^1024 scaling
    assert 1.7e308 < fpmath.exp(709.782712893384) < math.inf


# Digests of each function over the sample, computed once: the same bits on any CPU (a
# machine where they differ fails here, whatever numpy, C library or numba it has).
DIGESTS = {
    "exp": "7e40029ddd80e5e3",
    "tanh": "bc0aef482f29da5f",
    "sigmoid": "cf201068f4fa2a6d",
    "gauss": "08b501f07022726c",
    "sin": "565c20e9c669bbeb",
    "cos": "bd0bc610ad019e3c",
    "log": "25980c3132835593",
}


def digest(name: str) -> str:
    x = domain(name, sample())
    return hashlib.sha256(bits(getattr(fpmath_arrays, f"{name}_array")(x))).hexdigest()[:16]


@pytest.mark.parametrize("name", FUNCTIONS)
def test_the_bits_are_the_pinned_ones(name):
    assert digest(name) == DIGESTS[name]


def test_normal_numbers_follow_the_normal_law_and_concatenate():
    a = fpmath_arrays.standard_normal(np.random.default_rng(7), 200_000)
    assert abs(a.mean()) < 0.01 and abs(a.std() - 1) < 0.01
    # the share within one and two standard deviations
    assert abs(np.mean(np.abs(a) < 1) - 0.6827) < 0.005
    assert abs(np.mean(np.abs(a) < 2) - 0.9545) < 0.003
    rng = np.random.default_rng(7)
    draw = fpmath_arrays.standard_normal
    parts = np.concatenate([draw(rng, 5), draw(rng, 11)])
    assert bits(parts) == bits(a[:16])
    out = np.empty((2, 3))
    fpmath_arrays.standard_normal(np.random.default_rng(7), out=out)
    assert bits(out.ravel()) == bits(a[:6])
    one = fpmath_arrays.standard_normal(np.random.default_rng(7))
    assert isinstance(one, float) and one == a[0]
    scaled = fpmath_arrays.normal(np.random.default_rng(7), 1.0, 0.5, (2, 2))
    assert bits(scaled.ravel()) == bits(1.0 + 0.5 * a[:4])
