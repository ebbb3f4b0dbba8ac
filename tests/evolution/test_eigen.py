"""The symmetric eigendecomposition of the project's CMA-ES (strategies.eigen, cyclic
Jacobi): known decompositions recovered (eigenvalues, reconstruction, orthogonality), and
its numpy and numba forms bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eantlang.evolution.strategies import eigen


def _orthogonal(n: int, rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    return q * np.sign(np.diagonal(r))


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 7, 10, 17, 40])
def test_eigen_recovers_known_decompositions(n, compiled):
    if compiled:
        pytest.importorskip("numba")
    rng = np.random.default_rng(n)
    q = _orthogonal(n, rng)
    for values in (
        np.sort(rng.uniform(0.5, 10.0, n)),  # well conditioned
        np.logspace(-10, 2, n),  # condition 10^12
        np.sort(rng.choice([1.0, 3.0], n)),  # repeated eigenvalues
        np.sort(rng.normal(0.0, 1.0, n)),  # indefinite
    ):
        a = (q * values) @ q.T
        a = (a + a.T) / 2
        got, vectors = eigen.symmetric_eigen(a, compiled=compiled)
        scale = np.abs(values).max()
        assert np.all(np.diff(got) >= 0)
        assert np.abs(got - values).max() <= 1e-13 * scale * n
        assert np.abs(vectors.T @ vectors - np.eye(n)).max() <= 1e-14 * n
        assert np.abs((vectors * got) @ vectors.T - a).max() <= 1e-14 * scale * n


def test_eigen_of_simple_matrices():
    values, vectors = eigen.symmetric_eigen(np.diag([3.0, -1.0, 2.0]))
    assert values.tolist() == [-1.0, 2.0, 3.0]
    assert np.array_equal(np.abs(vectors), np.eye(3)[:, [1, 2, 0]])
    values, vectors = eigen.symmetric_eigen(np.array([[2.0, 1.0], [1.0, 2.0]]))
    assert np.allclose(values, [1.0, 3.0], rtol=0, atol=1e-15)
    assert np.allclose(np.abs(vectors), math.sqrt(0.5), rtol=0, atol=1e-15)
    values, vectors = eigen.symmetric_eigen(np.zeros((4, 4)))
    assert values.tolist() == [0.0] * 4 and np.array_equal(vectors, np.eye(4))
    values, _ = eigen.symmetric_eigen(np.ones((5, 5)))  # rank one
    assert np.allclose(values, [0, 0, 0, 0, 5], rtol=0, atol=1e-14)
    with pytest.raises(ValueError, match="square"):
        eigen.symmetric_eigen(np.ones((2, 3)))
    with pytest.raises(ValueError, match="NaN"):
        eigen.symmetric_eigen(np.array([[1.0, np.nan], [np.nan, 1.0]]))


def test_the_numpy_and_numba_eigen_forms_give_the_same_bits():
    pytest.importorskip("numba")
    rng = np.random.default_rng(0)
    for n in [*range(1, 16), 31, 64]:
        for _ in range(3):
            m = rng.standard_normal((n, n)) * rng.uniform(0.01, 100.0, n)
            a = m @ m.T
            one = eigen.symmetric_eigen(a, compiled=False)
            two = eigen.symmetric_eigen(a, compiled=True)
            for x, y in zip(one, two, strict=True):
                assert x.tobytes() == y.tobytes(), n
