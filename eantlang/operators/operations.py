"""The structural operations of :mod:`eantlang.operators.structural`, one record each in
:data:`OPERATION_TABLE` (name, applicable, plan, why): what each one adds to or removes from
one chosen neuron's inputs, planned on a read-only view of the genome (:class:`_View`) as an
edit of that neuron (:class:`_Edit`), and the named groups and thesis weights of the table.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..evaluation import fpmath_arrays
from ..model import Bias, ForwardJumper, Gene, Genome, Input, Neuron, RecurrentJumper
from .errors import OperatorError
from .ids import IdSource

__all__ = ["OPERATIONS", "OPERATION_GROUPS", "OPERATION_TABLE", "THESIS_WEIGHTS", "Operation"]


@dataclass(slots=True)
class _Edit:
    """What happens to one neuron: genes appended to its sub-genome, or one input removed."""

    insert: tuple[Gene, ...] = ()
    remove: int | None = None


class _View:
    """Lookups on one genome shared by every edit of a call: neurons in gene order and by
    depth, so that picking a jumper source costs O(arity log n), not O(n)."""

    def __init__(self, genome: Genome) -> None:
        self.genome = genome
        s = self.s = genome.structure
        genes = genome.genes
        self.neurons = [i for i, g in enumerate(genes) if type(g) is Neuron]
        self.gene_rank = {i: r for r, i in enumerate(self.neurons)}
        self.by_depth = sorted(self.neurons, key=s.depth.__getitem__)
        self.depths = [s.depth[i] for i in self.by_depth]
        self.depth_rank = {i: r for r, i in enumerate(self.by_depth)}
        self.top = max(s.neurons, default=-1)

    def children(self, i: int) -> tuple[int, ...]:
        return self.s.children[i]

    def forward_taken(self, i: int) -> set[int]:
        """Neurons (gene indices) that neuron ``i`` already reads forward: children, JF."""
        genes, s = self.genome.genes, self.s
        taken: set[int] = set()
        for c in s.children[i]:
            g = genes[c]
            if type(g) is Neuron:
                taken.add(c)
            elif type(g) is ForwardJumper:
                taken.add(s.neurons[g.source])
        return taken

    def recurrent_taken(self, i: int) -> set[int]:
        genes, s = self.genome.genes, self.s
        return {
            s.neurons[genes[c].source]  # type: ignore[union-attr]
            for c in s.children[i]
            if type(genes[c]) is RecurrentJumper
        }

    def deeper_start(self, i: int) -> int:
        """Rank in ``by_depth`` of the first neuron strictly deeper than neuron ``i``."""
        return bisect_right(self.depths, self.s.depth[i])

    def removable(self, i: int) -> list[int]:
        genes = self.genome.genes
        if genes[i].arity <= 1:  # type: ignore[union-attr]
            return []
        return [c for c in self.s.children[i] if type(genes[c]) is not Neuron]


def _kth_free(order: list[int], start: int, taken_ranks: list[int], k: int) -> int:
    """The ``k``-th element of ``order[start:]`` skipping the (sorted) ranks taken."""
    pos = start + k
    for r in taken_ranks:
        if r <= pos:
            pos += 1
        else:
            break
    return order[pos]


def _subnetwork_inputs(n: int, rng: np.random.Generator) -> np.ndarray:
    """Which of ``n`` inputs a new sub-network reads: ``k`` uniform in 1..n, then ``k``
    distinct inputs chosen at random, in header order.  On average (n + 1)/2 of them, about
    half (EANT2); every subset can be drawn, so with XOR's two inputs a new neuron reads
    both half of the time (reading one binary input, a neuron adds nothing the direct
    input connection could not compute)."""
    k = int(rng.integers(1, n + 1))
    return np.sort(rng.choice(n, size=k, replace=False))


# -- the operations: when each applies to neuron i, and the edit it plans there ---------------


def _subnetwork_applies(view: _View, i: int) -> bool:
    return bool(view.genome.inputs)


def _subnetwork_plan(
    view: _View, i: int, rng: np.random.Generator, ids: IdSource, init_scale: float
) -> _Edit:
    # A source behind the genome's ids would hand out an id that is already taken.
    if ids.next_id <= view.top:
        raise OperatorError(
            f"the id source would hand out {ids.next_id}, but the genome already has "
            f"neurons up to N{view.top}; use IdSource.above(genome) or the run's shared source"
        )
    names = view.genome.inputs
    chosen = _subnetwork_inputs(len(names), rng)
    w = fpmath_arrays.normal(rng, 0.0, init_scale, len(chosen))
    sub = [Neuron(ids.fresh(), len(chosen), 0.0)]
    sub.extend(Input(names[j], float(x)) for j, x in zip(chosen, w, strict=True))
    return _Edit(insert=tuple(sub))


def _forward_applies(view: _View, i: int) -> bool:
    free = len(view.by_depth) - view.deeper_start(i)
    return free > len(view.forward_taken(i))


def _forward_plan(
    view: _View, i: int, rng: np.random.Generator, ids: IdSource, init_scale: float
) -> _Edit:
    start = view.deeper_start(i)
    taken = sorted(view.depth_rank[t] for t in view.forward_taken(i))
    free = len(view.by_depth) - start - len(taken)
    src = _kth_free(view.by_depth, start, taken, int(rng.integers(free)))
    return _Edit(insert=(ForwardJumper(view.genome.genes[src].id, 0.0),))  # type: ignore[union-attr]


def _recurrent_applies(view: _View, i: int) -> bool:
    return len(view.neurons) > len(view.recurrent_taken(i))


def _recurrent_plan(
    view: _View, i: int, rng: np.random.Generator, ids: IdSource, init_scale: float
) -> _Edit:
    taken = sorted(view.gene_rank[t] for t in view.recurrent_taken(i))
    free = len(view.neurons) - len(taken)
    src = _kth_free(view.neurons, 0, taken, int(rng.integers(free)))
    return _Edit(insert=(RecurrentJumper(view.genome.genes[src].id, 0.0),))  # type: ignore[union-attr]


def _bias_applies(view: _View, i: int) -> bool:
    genes = view.genome.genes
    return not any(type(genes[c]) is Bias for c in view.children(i))


def _bias_plan(
    view: _View, i: int, rng: np.random.Generator, ids: IdSource, init_scale: float
) -> _Edit:
    return _Edit(insert=(Bias(0.0),))


def _removal_applies(view: _View, i: int) -> bool:
    return bool(view.removable(i))


def _removal_plan(
    view: _View, i: int, rng: np.random.Generator, ids: IdSource, init_scale: float
) -> _Edit:
    options = view.removable(i)
    return _Edit(remove=options[int(rng.integers(len(options)))])


@dataclass(frozen=True, slots=True)
class Operation:
    """One structural mutation.

    ``name`` is what the CLI's ``--op`` takes; ``applicable(view, i)`` tells whether it can
    apply to the neuron of gene index ``i``; ``plan(view, i, rng, ids, init_scale)`` draws
    the edit it makes there (on the genome as it was); ``why`` says, for an error message,
    why it applies nowhere.
    """

    name: str
    applicable: Callable[[_View, int], bool]
    plan: Callable[[_View, int, np.random.Generator, IdSource, float], _Edit]
    why: str


#: The structural mutations by name, in the order of :data:`OPERATIONS`.
OPERATION_TABLE: dict[str, Operation] = {
    op.name: op
    for op in (
        Operation(
            "add-subnetwork",
            _subnetwork_applies,
            _subnetwork_plan,
            "it declares no inputs to read",
        ),
        Operation(
            "add-forward",
            _forward_applies,
            _forward_plan,
            "no neuron has a deeper neuron that it does not read yet",
        ),
        Operation(
            "add-recurrent",
            _recurrent_applies,
            _recurrent_plan,
            "every neuron already reads every neuron by a recurrent jumper",
        ),
        Operation("add-bias", _bias_applies, _bias_plan, "every neuron already has a bias"),
        Operation(
            "remove-connection",
            _removal_applies,
            _removal_plan,
            "no neuron with more than one input has an input, bias or jumper to remove; "
            "sub-networks are never removed",
        ),
    )
}

#: The structural mutations, by the names the CLI's ``--op`` takes.
OPERATIONS: tuple[str, ...] = tuple(OPERATION_TABLE)

#: Names that a weighted choice (``mutate_structure(weights=...)``) can give one weight for
#: several operations: the thesis' "add connection" is a forward or a recurrent jumper.
OPERATION_GROUPS: dict[str, tuple[str, ...]] = {
    "add-connection": ("add-forward", "add-recurrent"),
}

#: The thesis' structural mutation (§5.3.4): add connection (a forward or recurrent jumper),
#: add sub-network and remove connection, each with probability 1/3; no bias operation.
THESIS_WEIGHTS: dict[str, float] = {
    "add-connection": 1.0,
    "add-subnetwork": 1.0,
    "remove-connection": 1.0,
}
