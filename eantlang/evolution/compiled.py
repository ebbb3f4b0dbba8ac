"""Integer bookkeeping of a generation compiled: seeding states and the ES' layout.

Used only when numba is loaded already — when the compiled backend of a task loaded it (the
callers look in ``sys.modules``: importing this module imports numba): the numpy backend
never imports numba.  Both functions are integer arithmetic only, so they give exactly what
their Python and numpy versions give (the tests compare them): :func:`states` the seed
words of :mod:`.seeding` for the structures of one generation, :func:`layout_arrays` the
index arrays of :meth:`eantlang.evolution.strategies.es_many.ManyES.layout`.  Each replaces
a few dozen numpy or Python operations on small arrays by one call (a compiled crawler run
makes one of each per generation).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["layout_arrays", "states"]


@njit(cache=True)
def _states(prefix, spawned, last, a, b, out):  # pragma: no cover - compiled
    m = np.uint64(0xFFFFFFFF)
    ml = np.uint64(0xCA01F9DD)
    mr = np.uint64(0x4973F715)
    sh = np.uint64(16)
    pool = np.empty(4, np.uint64)
    for j in range(last.shape[0]):
        v = ((last[j] ^ a[0, 0]) * a[0, 1]) & m
        p3 = v ^ (v >> sh)
        for h in range(3):  # sources 0, 1 and 2 into word 3
            r = (ml * p3 - mr * prefix[3 + h]) & m
            p3 = r ^ (r >> sh)
        for dst in range(3):  # source 3 into 0, 1, 2
            v = ((p3 ^ a[1 + dst, 0]) * a[1 + dst, 1]) & m
            r = (ml * prefix[dst] - mr * (v ^ (v >> sh))) & m
            pool[dst] = r ^ (r >> sh)
        pool[3] = p3
        for dst in range(4):  # the spawn key
            r = (ml * pool[dst] - mr * spawned[dst]) & m
            pool[dst] = r ^ (r >> sh)
        for i in range(out.shape[1]):
            v = ((pool[i & 3] ^ b[i, 0]) * b[i, 1]) & m
            out[j, i] = v ^ (v >> sh)


def states(
    prefix: np.ndarray, spawned: np.ndarray, last: list[int], a: np.ndarray, b: np.ndarray
) -> np.ndarray:
    """The seed words (len(last), len(b)) uint32 of the structures whose fourth entropy word
    is ``last[j]``: ``prefix`` (6 uint64: the shared mixing, see :func:`.seeding._prefix`),
    ``spawned`` (4 uint64: the spawn key's hashes), ``a`` (4, 2) uint64 the (xor,
    multiplier) of hash steps 3, 13, 14 and 15, ``b`` (n, 2) those of the output."""
    out = np.empty((len(last), len(b)), np.uint32)
    _states(prefix, spawned, np.array(last, np.uint64), a, b, out)
    return out


@njit(cache=True)
def _layout(n, offset, lam):  # pragma: no cover - compiled
    k = n.shape[0]
    start = np.zeros(k + 1, np.int64)
    draws = np.zeros(k + 1, np.int64)
    firsts = np.zeros(k + 1, np.int64)
    for j in range(k):
        start[j + 1] = start[j] + lam * n[j]
        draws[j + 1] = draws[j] + lam * (1 + 2 * n[j])
        firsts[j + 1] = firsts[j] + n[j]
    e = start[k]
    column = np.empty(e, np.int64)
    common = np.empty(e, np.int64)
    own = np.empty(e, np.int64)
    step = np.empty(e, np.int64)
    elem_owner = np.empty(e, np.int64)
    p = firsts[k]
    param = np.empty(p, np.int64)
    owner = np.empty(p, np.int64)
    col = np.empty(p, np.int64)
    n_param = np.empty(p, np.int64)
    for j in range(k):
        nj = n[j]
        at = draws[j]
        for within in range(lam * nj):
            x = start[j] + within
            r = within // nj
            c = within - r * nj
            column[x] = offset[j] + c
            common[x] = at + r
            own[x] = at + lam + within
            step[x] = at + lam + lam * nj + within
            elem_owner[x] = j
        for c in range(nj):
            y = firsts[j] + c
            param[y] = offset[j] + c
            owner[y] = j
            col[y] = c
            n_param[y] = nj
    return start, draws, column, common, own, step, elem_owner, param, owner, col, n_param


def layout_arrays(n: np.ndarray, offset: np.ndarray, lam: int) -> tuple[np.ndarray, ...]:
    """For active structures of ``n`` free weights at parameter offsets ``offset`` (int64):
    ``(start, draws, column, common, own, step, element owner, param, owner, col,
    n_param)`` — the arrays :meth:`ManyES._layout` computes (``draws``: the offsets of
    each structure's normal numbers)."""
    return _layout(n, offset, lam)
