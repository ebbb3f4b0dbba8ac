"""The eigendecomposition of a symmetric matrix by cyclic Jacobi rotations, the same bits on
every CPU: CMA-ES' ``C = B·diag(λ)·Bᵀ`` (:mod:`.cmaes`).

``numpy.linalg.eigh`` calls LAPACK, whose kernels (and those of the BLAS beneath it) are
picked by the CPU, so its bits change from machine to machine.  Jacobi's method needs only
``+ − × ÷`` and ``√``, which IEEE-754 rounds correctly everywhere.

The algorithm (Jacobi 1846; Golub & Van Loan, *Matrix Computations*, §8.5): a rotation in
the plane ``(p, q)`` with ``τ = (a_qq − a_pp)/(2 a_pq)``, ``t = sign(τ)/(|τ| + √(1 + τ²))``
(sign(0) = +1), ``c = 1/√(1 + t²)``, ``s = t·c`` sets ``a_pq`` to 0, ``a_pp`` to
``a_pp − t·a_pq`` and ``a_qq`` to ``a_qq + t·a_pq``, and rotates the other entries of rows and
columns p and q.  The pairs are taken in the round-robin ("parallel") order of Brent and
Luk (1985): each of the n − 1 rounds of a sweep pairs every index with another (n odd: one
sits out), so a round's ⌊n/2⌋ rotations touch disjoint rows and columns and are applied
together — the column rotations of all pairs, then the row rotations, then the exact
values of each rotated 2×2 block, then the lower triangle copied from the upper one (so the
matrix stays exactly symmetric); the rotations accumulate in ``V``.  A pair is rotated only
when ``|a_pq| > ε·√|a_pp|·√|a_qq|`` (ε = 2⁻⁵²: Demmel and Veselić's criterion, which gives
the eigenvalues to high relative accuracy); the iteration ends after a sweep that rotated
nothing (at most :data:`MAX_SWEEPS`).  Every decision is a comparison of single values and
every new entry depends on its own inputs only, so the order in which the entries of one
step are computed does not change a bit.

Two forms of the one algorithm: numpy, each round's rotations as whole-array elementwise
operations (:func:`_jacobi_numpy`), and numba, the same operations as loops
(:func:`_jacobi_numba`, compiled on first use when numba is already loaded: an
evaluation run has it, the language commands do not).  The tests hold them equal bit for
bit.
"""

from __future__ import annotations

import sys
from functools import lru_cache

import numpy as np

__all__ = ["MAX_SWEEPS", "symmetric_eigen"]

#: The threshold of a rotation, relative to √|a_pp|·√|a_qq|.
EPS = float(np.finfo(np.float64).eps)  # 2⁻⁵²
#: Sweeps before giving up (a sweep at n = 100 converges in about 10).
MAX_SWEEPS = 60


@lru_cache(maxsize=64)
def _rounds(n: int) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """The round-robin pairs of ``n`` indices: per round, the arrays ``p < q``."""
    m = n + (n % 2)  # an odd n gets a dummy index n: its partner sits the round out
    players = list(range(m))
    rounds = []
    for _ in range(m - 1):
        pairs = [(players[i], players[m - 1 - i]) for i in range(m // 2)]
        pairs = [(min(a, b), max(a, b)) for a, b in pairs if max(a, b) < n]
        p = np.array([a for a, _b in pairs], dtype=np.int64)
        q = np.array([b for _a, b in pairs], dtype=np.int64)
        rounds.append((p, q))
        players = [players[0], players[-1], *players[1:-1]]
    return tuple(rounds)


@lru_cache(maxsize=64)
def _schedule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_rounds` as two ``(rounds, ⌊n/2⌋)`` arrays (the numba form's input)."""
    rounds = _rounds(n)
    k = max((len(p) for p, _q in rounds), default=0)
    ps = np.zeros((len(rounds), k), dtype=np.int64)
    qs = np.zeros((len(rounds), k), dtype=np.int64)
    for r, (p, q) in enumerate(rounds):
        assert len(p) == k  # every round of a given n has the same number of pairs
        ps[r], qs[r] = p, q
    return ps, qs


def _jacobi_numpy(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """The Jacobi iteration on ``a`` (a copy, changed in place): ``a`` diagonal, the
    rotations ``V``, the sweeps run."""
    n = a.shape[0]
    v = np.eye(n)
    lower = np.tril_indices(n, -1)
    upper = (lower[1], lower[0])
    rounds = _rounds(n)
    sweeps = 0
    while sweeps < MAX_SWEEPS:
        sweeps += 1
        rotated = False
        for p0, q0 in rounds:
            app, aqq, apq = a[p0, p0], a[q0, q0], a[p0, q0]
            act = np.abs(apq) > EPS * (np.sqrt(np.abs(app)) * np.sqrt(np.abs(aqq)))
            if not act.any():
                continue
            rotated = True
            p, q, app, aqq, apq = p0[act], q0[act], app[act], aqq[act], apq[act]
            tau = (aqq - app) / (2.0 * apq)
            t = np.where(tau >= 0.0, 1.0, -1.0) / (np.abs(tau) + np.sqrt(1.0 + tau * tau))
            c = 1.0 / np.sqrt(1.0 + t * t)
            s = t * c
            x, y = a[:, p], a[:, q]  # copies (fancy indexing)
            a[:, p] = c * x - s * y
            a[:, q] = s * x + c * y
            x, y = a[p, :], a[q, :]
            a[p, :] = c[:, None] * x - s[:, None] * y
            a[q, :] = s[:, None] * x + c[:, None] * y
            a[p, p] = app - t * apq
            a[q, q] = aqq + t * apq
            a[p, q] = 0.0
            a[lower] = a[upper]
            x, y = v[:, p], v[:, q]
            v[:, p] = c * x - s * y
            v[:, q] = s * x + c * y
        if not rotated:
            break
    return a, v, sweeps


def _jacobi_loops(a, v, ps, qs, eps, max_sweeps):  # pragma: no cover - compiled by numba
    """:func:`_jacobi_numpy` as loops, for numba: the same operations on each entry, in
    place on ``a`` and ``v``; returns the sweeps run."""
    n = a.shape[0]
    k = ps.shape[1]
    c = np.empty(k)
    s = np.empty(k)
    t = np.empty(k)
    bpp = np.empty(k)
    bqq = np.empty(k)
    bpq = np.empty(k)
    act = np.zeros(k, dtype=np.bool_)
    sweeps = 0
    while sweeps < max_sweeps:
        sweeps += 1
        rotated = False
        for r in range(ps.shape[0]):
            some = False
            for j in range(k):
                p = ps[r, j]
                q = qs[r, j]
                app = a[p, p]
                aqq = a[q, q]
                apq = a[p, q]
                act[j] = abs(apq) > eps * (np.sqrt(abs(app)) * np.sqrt(abs(aqq)))
                if act[j]:
                    some = True
                    tau = (aqq - app) / (2.0 * apq)
                    sign = 1.0 if tau >= 0.0 else -1.0
                    t[j] = sign / (abs(tau) + np.sqrt(1.0 + tau * tau))
                    c[j] = 1.0 / np.sqrt(1.0 + t[j] * t[j])
                    s[j] = t[j] * c[j]
                    bpp[j] = app
                    bqq[j] = aqq
                    bpq[j] = apq
            if not some:
                continue
            rotated = True
            for j in range(k):
                if act[j]:
                    p = ps[r, j]
                    q = qs[r, j]
                    for i in range(n):
                        x = a[i, p]
                        y = a[i, q]
                        a[i, p] = c[j] * x - s[j] * y
                        a[i, q] = s[j] * x + c[j] * y
            for j in range(k):
                if act[j]:
                    p = ps[r, j]
                    q = qs[r, j]
                    for i in range(n):
                        x = a[p, i]
                        y = a[q, i]
                        a[p, i] = c[j] * x - s[j] * y
                        a[q, i] = s[j] * x + c[j] * y
            for j in range(k):
                if act[j]:
                    p = ps[r, j]
                    q = qs[r, j]
                    a[p, p] = bpp[j] - t[j] * bpq[j]
                    a[q, q] = bqq[j] + t[j] * bpq[j]
                    a[p, q] = 0.0
            for i in range(n):
                for i2 in range(i):
                    a[i, i2] = a[i2, i]
            for j in range(k):
                if act[j]:
                    p = ps[r, j]
                    q = qs[r, j]
                    for i in range(n):
                        x = v[i, p]
                        y = v[i, q]
                        v[i, p] = c[j] * x - s[j] * y
                        v[i, q] = s[j] * x + c[j] * y
        if not rotated:
            break
    return sweeps


@lru_cache(maxsize=1)
def _compiled():
    """:func:`_jacobi_loops` compiled by numba (no fast-math: no fused multiply-add and
    no reordering, as the numpy form)."""
    from numba import njit

    return njit(cache=True, error_model="numpy")(_jacobi_loops)


def _jacobi_numba(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """:func:`_jacobi_numpy` through the compiled loops."""
    n = a.shape[0]
    v = np.eye(n)
    ps, qs = _schedule(n)
    sweeps = _compiled()(a, v, ps, qs, EPS, MAX_SWEEPS)
    return a, v, int(sweeps)


def symmetric_eigen(
    a: np.ndarray, *, compiled: bool | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The eigenvalues (ascending) and eigenvectors (columns, in the same order) of the
    symmetric matrix ``a`` (its upper triangle is read; finite entries).  ``compiled``:
    the numba form (True), the numpy form (False) or, None, numba's when numba is already
    imported; both give the same bits."""
    a = np.array(a, dtype=np.float64)  # a copy, C-ordered
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"symmetric_eigen: expected a square matrix, got shape {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError("symmetric_eigen: the matrix has a NaN or an infinity")
    n = a.shape[0]
    lower = np.tril_indices(n, -1)
    a[lower] = a[(lower[1], lower[0])]
    if compiled is None:
        compiled = "numba" in sys.modules and n > 1
    d, v, _sweeps = (_jacobi_numba if compiled and n > 1 else _jacobi_numpy)(a)
    values = np.diagonal(d).copy()
    order = np.argsort(values, kind="stable")
    return values[order], v[:, order]
