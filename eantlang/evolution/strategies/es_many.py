"""The self-adaptive ES of many structures at once: the exploitation phases of a whole
generation stepped together (:func:`eantlang.evolution.parallel.generation_steps`).

Each structure keeps its own generator and draws exactly what its own
:class:`~eantlang.evolution.strategies.es.SelfAdaptiveES` draws, in one call instead of
three (``standard_normal`` fills its output in order, so one draw of ``λ(1 + 2n)`` values
is the three draws of λ, λn and λn one after the other).  Every other step — the parents'
means, the mutation, the selection — is one numpy operation over the candidates of all the
structures, the same operations element by element as the one-structure ES, so that each
structure gets the same candidates, bit for bit, as on its own: the Python per structure and
generation is one draw instead of some thirty numpy calls.

The candidates of the structures ``active`` (in that order) lie in one flat array,
structure after structure, each a row-major block ``(λ, n_i)`` of its free weights.  Only the
intermediate recombination (the default) is stepped together; the engine runs the others
structure by structure.
"""

from __future__ import annotations

import itertools
import math
import sys
from collections.abc import Generator, Sequence
from typing import NamedTuple

import numpy as np

from ...evaluation import fpmath_arrays
from ...operators import OperatorError, learning_rates

__all__ = ["ManyES", "Outcome", "run_together_steps"]

_INT = np.int64


def _flat(v: np.ndarray) -> np.ndarray:
    if type(v) is np.ndarray and v.dtype == np.float64 and v.ndim == 1:
        return v
    return np.asarray(v, dtype=np.float64).reshape(-1)


class Layout(NamedTuple):
    """Where the candidates of the structures ``active`` lie: ``start[j]`` is the offset of
    structure ``active[j]``'s block (``start[-1]``: the candidates of all), and per
    element, the index of its weight in the parameter arrays (``column``), its structure's
    learning rates and where its normal numbers lie in the concatenated draws
    (``common``, ``own``, ``step``); per free weight of the active structures, its
    parameter index (``param``), its structure's position (``owner``) and its column in
    its structure's block (``col``)."""

    start: np.ndarray
    column: np.ndarray
    tau_prime: np.ndarray
    tau: np.ndarray
    common: np.ndarray
    own: np.ndarray
    step: np.ndarray
    param: np.ndarray
    owner: np.ndarray
    col: np.ndarray
    #: (structure, start, stop) of each active structure's normal numbers in the draws.
    draws: tuple[tuple[int, int, int], ...]
    #: Per free weight of the active structures, its structure's number of free weights.
    n_param: np.ndarray


class ManyES:
    """The (µ,λ)-ES of :class:`~eantlang.evolution.strategies.es.SelfAdaptiveES` with
    intermediate recombination for every structure i, started from µ copies of
    ``x0s[i]`` with step sizes ``sigmas[i]``, drawing from ``rngs[i]``."""

    def __init__(
        self,
        x0s: Sequence[np.ndarray],
        sigmas: Sequence[np.ndarray],
        rngs: Sequence[np.random.Generator],
        *,
        mu: int,
        lam: int,
        eps0: float,
    ) -> None:
        self.mu, self.lam, self.eps0, self.rngs = mu, lam, eps0, list(rngs)
        sizes = [np.size(x) for x in x0s]
        if min(sizes, default=1) < 1:
            raise OperatorError("self_adaptive_mutation: expected weights of shape (..., n)")
        self.n = np.array(sizes, _INT)
        self.offset = np.array([0, *itertools.accumulate(sizes)], _INT)
        x = np.concatenate([_flat(v) for v in x0s]) if sizes else np.zeros(0)
        s = np.concatenate([_flat(v) for v in sigmas]) if sizes else np.zeros(0)
        self.parents_w = np.repeat(x[None, :], mu, axis=0)
        self.parents_s = np.repeat(s[None, :], mu, axis=0)
        self._rates = [learning_rates(n) for n in sizes]  # (τ', τ) of each structure
        # numpy's mean of a single column (mu, 1) sums its rows pairwise, not in order.
        at = self.offset.tolist()
        self._single = [at[i] for i, n in enumerate(sizes) if n == 1] if mu > 2 else []
        self._layouts: dict[tuple[int, ...], Layout] = {}

    def layout(self, active: tuple[int, ...]) -> Layout:
        """The :class:`Layout` of the structures ``active`` (computed once per set)."""
        got = self._layouts.get(active)
        if got is None:
            got = self._layouts[active] = self._layout(active)
        return got

    def _layout(self, active: tuple[int, ...]) -> Layout:
        if "numba" in sys.modules:  # loaded already (a compiled backend): one call
            return self._compiled_layout(active)
        return self._numpy_layout(active)

    def _numpy_layout(self, active: tuple[int, ...]) -> Layout:
        lam = self.lam
        sizes = self.n.tolist()
        n_list = [sizes[i] for i in active]
        starts = [0, *itertools.accumulate(lam * n for n in n_list)]
        draws = [0, *itertools.accumulate(lam * (1 + 2 * n) for n in n_list)]
        n = np.array(n_list, _INT)
        start = np.array(starts, _INT)
        size = lam * n
        owner = np.repeat(np.arange(len(active)), size)  # structure position of each element
        within = np.arange(starts[-1]) - start[owner]  # r * n + c inside its block
        n_e = n[owner]
        row, col = np.divmod(within, n_e)
        at = np.repeat(np.array(draws[:-1], _INT), size)
        own = at + lam + within
        p_owner = np.repeat(np.arange(len(active)), n)
        firsts = [0, *itertools.accumulate(n_list)][:-1]
        p_col = np.arange(sum(n_list)) - np.repeat(np.array(firsts, _INT), n)
        offset = self.offset[list(active)]
        rates = self._rates
        return Layout(
            start=start,
            column=np.repeat(offset, size) + col,
            tau_prime=np.repeat(np.array([rates[i][0] for i in active]), size),
            tau=np.repeat(np.array([rates[i][1] for i in active]), size),
            common=at + row,
            own=own,
            step=own + lam * n_e,
            param=np.repeat(offset, n) + p_col,
            owner=p_owner,
            col=p_col,
            draws=tuple(zip(active, draws[:-1], draws[1:], strict=True)),
            n_param=n[p_owner],
        )

    def _compiled_layout(self, active: tuple[int, ...]) -> Layout:
        from ..compiled import layout_arrays

        idx = list(active)
        got = layout_arrays(self.n[idx], self.offset[idx], self.lam)
        start, draws, column, common, own, step, elem, param, owner, col, n_param = got
        rates = self._rates
        marks = draws.tolist()
        return Layout(
            start=start,
            column=column,
            tau_prime=np.array([rates[i][0] for i in active])[elem],
            tau=np.array([rates[i][1] for i in active])[elem],
            common=common,
            own=own,
            step=step,
            param=param,
            owner=owner,
            col=col,
            draws=tuple(zip(active, marks[:-1], marks[1:], strict=True)),
            n_param=n_param,
        )

    def _mean(self, parents: np.ndarray) -> np.ndarray:
        m = np.add.reduce(parents, axis=0) / self.mu
        for p in self._single:
            m[p] = parents[:, p : p + 1].mean(axis=0)[0]
        return m

    def ask(self, active: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
        """The next candidates of the structures ``active`` and their step sizes, flat (see
        the module's documentation): what :meth:`SelfAdaptiveES.ask` gives each."""
        lay = self.layout(active)
        w = self._mean(self.parents_w)[lay.column]
        s = self._mean(self.parents_s)[lay.column]
        if not np.isfinite(w).all():
            raise OperatorError("self_adaptive_mutation: weights must be finite")
        if not (np.isfinite(s).all() and (s > 0).all()):
            raise OperatorError("self_adaptive_mutation: sigmas must be finite and > 0")
        rngs = self.rngs
        d = np.empty(lay.draws[-1][2] if lay.draws else 0)
        for i, a, b in lay.draws:  # what standard_normal(b - a) gives, in place
            fpmath_arrays.standard_normal(rngs[i], out=d[a:b])
        e = fpmath_arrays.exp_array(lay.tau_prime * d[lay.common] + lay.tau * d[lay.own])
        new_s = np.maximum(s * e, self.eps0)
        new_w = w + new_s * d[lay.step]
        return new_w, new_s

    def tell(
        self, active: tuple[int, ...], ranks: np.ndarray, w: np.ndarray, s: np.ndarray
    ) -> None:
        """Select the parents of the structures ``active``: ``ranks[j]`` orders structure
        ``active[j]``'s candidates best first (:func:`eantlang.evolution.trials.rank`);
        ``w``, ``s`` are the candidates of :meth:`ask`."""
        lay = self.layout(active)
        best = ranks[:, : self.mu].T[:, lay.owner]  # (mu, free weights of the active)
        at = lay.start[:-1][lay.owner] + best * lay.n_param + lay.col
        self.parents_w[:, lay.param] = w[at]
        self.parents_s[:, lay.param] = s[at]

    def block(self, j: int, lay: Layout, flat: np.ndarray) -> np.ndarray:
        """Structure ``active[j]``'s block of ``flat`` as ``(λ, n)``."""
        return flat[lay.start[j] : lay.start[j + 1]].reshape(self.lam, -1)


class Outcome(NamedTuple):
    """What :func:`run_together_steps` found for one structure: its best candidate (None if no
    candidate had a fitness), that candidate's step sizes and fitness (NaN: none), every
    generation's (fitness, solved flags) and the first solving candidate (or None)."""

    best: np.ndarray | None
    best_sigmas: np.ndarray | None
    best_fitness: float
    batches: list[tuple[np.ndarray, np.ndarray]]
    solved: np.ndarray | None


Request = tuple[tuple[int, ...], list[np.ndarray], list[int], int]


def run_together_steps(
    es: ManyES, schedules: Sequence[Sequence[int]]
) -> Generator[Request, tuple[np.ndarray, np.ndarray], list[Outcome]]:
    """Drive every structure of ``es`` through its ``schedule`` (trials per generation), as
    :func:`eantlang.evolution.exploitation.drive_steps` drives one with its own
    :class:`~eantlang.evolution.trials.Trials`: each generation ``g`` yields ``(active,
    candidates, rows, g)`` and is sent the (fitness, solved flags) of the first ``rows[j]``
    candidates of each structure ``active[j]``, concatenated (flat); a structure stops
    after its schedule, a short generation (not selected from) or a generation with a
    solving trial.  The best
    candidate is the first of the highest fitness (NaN the worst), kept when strictly
    better than the best before."""
    k, lam = len(schedules), es.lam
    best = [math.nan] * k
    best_x: list[np.ndarray | None] = [None] * k
    best_s: list[np.ndarray | None] = [None] * k
    solved: list[np.ndarray | None] = [None] * k
    batches: list[list[tuple[np.ndarray, np.ndarray]]] = [[] for _ in range(k)]
    active = tuple(j for j in range(k) if len(schedules[j]))
    g = 0
    while active:
        w, s = es.ask(active)
        lay = es.layout(active)
        xs = [es.block(a, lay, w) for a in range(len(active))]
        rows = [int(schedules[j][g]) for j in active]
        f_flat, ok_flat = yield active, xs, rows, g
        if all(r == lam for r in rows):
            f_all = f_flat.reshape(-1, lam)
            ok_all = ok_flat.reshape(-1, lam)
            answers = list(zip(f_all, ok_all, strict=True))
        else:  # short rows padded with NaN, the worst: the best stays among the real ones
            f_all = np.full((len(active), lam), np.nan)
            ok_all = np.zeros((len(active), lam), dtype=bool)
            answers = []
            at = 0
            for a, r in enumerate(rows):
                f, ok = f_flat[at : at + r], ok_flat[at : at + r]
                at += r
                f_all[a, :r], ok_all[a, :r] = f, ok
                answers.append((f, ok))
        ranks = np.argsort(-np.where(np.isnan(f_all), -np.inf, f_all), axis=1, kind="stable")
        top = ranks[:, 0]
        f_top = f_all[np.arange(len(active)), top].tolist()  # the same doubles, as floats
        top = top.tolist()
        hit = ok_all.any(axis=1).tolist()
        first = ok_all.argmax(axis=1).tolist() if any(hit) else hit
        going = []
        for a, j in enumerate(active):
            batches[j].append(answers[a])
            f, before = f_top[a], best[j]
            if f == f and (before != before or f > before):  # not NaN, and better (or first)
                best[j] = f
                best_x[j] = xs[a][top[a]].copy()
                best_s[j] = es.block(a, lay, s)[top[a]].copy()
            if hit[a]:
                solved[j] = xs[a][first[a]].copy()
            elif rows[a] == lam and g + 1 < len(schedules[j]):
                going.append(j)
        if going:
            es.tell(active, ranks, w, s)  # the stopped structures' parents are not used again
        active = tuple(going)
        g += 1
    return [Outcome(best_x[j], best_s[j], float(best[j]), batches[j], solved[j]) for j in range(k)]
