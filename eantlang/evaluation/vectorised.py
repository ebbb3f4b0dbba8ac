"""The numpy plan: many rows of one topology at once, one depth level at a time.

For batches of input rows (B robots driven by one network) and populations of weight
vectors (a species in the exploitation step, seed paper, section 3).  The values live in a
table of shape ``(slots, columns)``; the neurons of one depth level are computed together,
deepest level first (every value a neuron reads this step lies deeper: the ``forward-depth``
rule of ``docs/language.md``).

Each neuron's terms are summed from left to right, as the stack machine pops them and as the
contract's "Evaluation" says, in every case: a batch of rows gives each row the bits that
one row gives alone (but for the last-bit differences of numpy's vectorised ``exp`` and
``tanh``).  No matrix product (BLAS sums in its own order, and merging a neuron's repeated
reads of one value into one weight changes the sum: ``N0/3 Ix=-1 Iy Ix`` at x = 1e300,
y = 1 gives 0 left to right and 1 merged).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .activations import ACTIVATION_TABLE
from .plan import Plan

__all__ = ["VectorPlan"]

Vector = Callable[[np.ndarray, np.ndarray], np.ndarray]


class _Level:
    """One depth level of the numpy plan: the neurons of table rows ``lo:hi``.

    The level's terms are gathered at once from the table (``term_slots``) and scaled by
    their weights; the neurons are sorted by decreasing arity, so the k-th terms of the
    neurons that have more than k inputs are contiguous (``adds``) and each neuron's terms
    are summed left to right.
    """

    __slots__ = ("acts", "adds", "hi", "lo", "m0", "term_slots", "uniform", "weights")

    def __init__(self) -> None:
        self.lo = 0
        self.hi = 0
        self.m0 = 0
        self.term_slots: np.ndarray = np.empty(0, dtype=np.intp)
        self.adds: list[tuple[int, int, int]] = []  # (neurons, term offset, term end)
        self.weights: np.ndarray = np.empty((0, 1))
        self.uniform: Vector | None = None
        self.acts: list[tuple[Vector, np.ndarray]] = []


class VectorPlan:
    """The plan of the numpy path: values in a table ``A`` of shape ``(slots, columns)``.

    Slot 0 holds the constant 1 (bias genes read it), slots ``1..n_in`` the inputs, then one
    slot per neuron, level after level (deepest first), then the recurrent sources' previous
    outputs.  ``weights`` has one row per weight vector (1 row: every column uses it).
    """

    def __init__(self, plan: Plan, n_inputs: int, weights: np.ndarray) -> None:
        base = 1 + n_inputs
        by_depth: dict[int, list[int]] = {}
        for i in plan.order:
            by_depth.setdefault(plan.depth[i], []).append(i)  # type: ignore[arg-type]
        slot: dict[int, int] = {}
        levels_neurons = []
        for d in sorted(by_depth, reverse=True):
            ns = sorted(by_depth[d], key=lambda i: -len(plan.terms[i]))
            for i in ns:
                slot[i] = base + len(slot)
            levels_neurons.append(ns)
        prev = base + len(slot)
        self.n_slots = prev + len(plan.recurrent)
        self.prev = slice(prev, self.n_slots)
        self.sources = np.array([slot[i] for i in plan.recurrent], dtype=np.intp)
        self.inputs = slice(1, base)
        wt = np.ascontiguousarray(weights.T)  # (genes, columns of weights)
        # Where each kind of term reads its value in the table.
        where = {"x": lambda op: 1 + op, "b": lambda op: 0, "v": slot.__getitem__}
        where["r"] = lambda op: prev + op
        self.levels: list[_Level] = []
        for ns in levels_neurons:
            lv = _Level()
            lv.lo, lv.hi = slot[ns[0]], slot[ns[-1]] + 1
            arity = [len(plan.terms[i]) for i in ns]
            t_slots: list[int] = []
            t_genes: list[int] = []
            for k in range(arity[0]):
                m = sum(1 for a in arity if a > k)  # a prefix, arity is decreasing
                start = len(t_slots)
                for i in ns[:m]:
                    kind, operand, gene = plan.terms[i][k]
                    t_slots.append(where[kind](operand))
                    t_genes.append(gene)
                if k == 0:
                    lv.m0 = m
                else:
                    lv.adds.append((m, start, start + m))
            lv.term_slots = np.array(t_slots, dtype=np.intp)
            lv.weights = wt[np.array(t_genes, dtype=np.intp)]
            names = [plan.activation[i] for i in ns]
            if len(set(names)) == 1:
                lv.uniform = ACTIVATION_TABLE[names[0]].vector
            else:
                for name in sorted(set(names)):
                    f = ACTIVATION_TABLE[name].vector
                    if f is not None:
                        idx = np.array([j for j, n in enumerate(names) if n == name], np.intp)
                        lv.acts.append((f, idx))
            self.levels.append(lv)
        self.out_slots = np.array([slot[i] for i in plan.outputs], dtype=np.intp)
        self.out_weights = wt[np.array(plan.outputs, dtype=np.intp)]  # (outputs, columns)

    def table(self, columns: int) -> np.ndarray:
        """A fresh value table for ``columns`` rows: recurrent state 0, slot 0 = 1."""
        a = np.zeros((self.n_slots, columns), dtype=np.float64)
        a[0] = 1.0
        return a

    def step(self, a: np.ndarray) -> np.ndarray:
        """One step on table ``a`` (inputs already in place); returns ``(outputs, columns)``."""
        with np.errstate(over="ignore", invalid="ignore"):
            for lv in self.levels:
                t = a[lv.term_slots]
                t *= lv.weights
                total = t[: lv.m0]
                for m, start, end in lv.adds:
                    total[:m] += t[start:end]
                self._activate(lv, total, a[lv.lo : lv.hi])
            out = a[self.out_slots] * self.out_weights
            if len(self.sources):
                a[self.prev] = a[self.sources]
        return out

    @staticmethod
    def _activate(lv: _Level, total: np.ndarray, out: np.ndarray) -> None:
        f = lv.uniform
        if f is not None:
            f(total, out)
            return
        out[...] = total
        for f, idx in lv.acts:
            out[idx] = f(out[idx], out[idx])
