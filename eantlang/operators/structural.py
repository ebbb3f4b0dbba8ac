"""Structural mutation of linear genomes (thesis §5.3.4; seed paper section 2, figure 6).

Each neuron is chosen with probability ``p_m``; a chosen neuron gets one of the operations
of :data:`OPERATIONS`, with equal probability among those that can apply to it (or, given
``weights``, with probability proportional to its weight among those that apply; see
:func:`mutate_structure`):

``add-subnetwork``
    a new neuron with a fresh id, reading a random half of the genome's inputs with random
    weights ``N(0, init_scale²)``, becomes a new input of the chosen neuron.  Its own
    weight — the weight of its link to the chosen neuron — is 0.  "Half" as in EANT2 (a
    new hidden neuron reads about half of the inputs, chosen at random): the number read
    is uniform in 1..n (mean (n + 1)/2), the inputs are chosen at random, any subset can
    come up.
``add-forward``
    a forward jumper ``JF<s>=0`` from a neuron ``s`` strictly deeper than the chosen
    neuron (the contract's ``forward-depth`` rule, so forward connections never loop),
    which the chosen neuron does not read yet (neither as a child nor by a jumper).
``add-recurrent``
    a recurrent jumper ``JR<s>=0`` from any neuron, the chosen one included, that the
    chosen neuron does not read by a recurrent jumper yet.
``add-bias``
    a bias gene ``B=0`` (EANT2), when the chosen neuron has none.
``remove-connection``
    removes one input, bias or jumper of a neuron with more than one input; sub-networks
    (child neurons) are never removed.

New genes go to the end of the chosen neuron's sub-genome and its arity grows by one (the
structure is in the order of the genes).  No operation moves a neuron or changes its depth,
so every forward jumper stays valid, and everything added has weight 0: adding structure
never changes what the network computes.  The edits of one call are planned on the genome
as it was and applied in one pass (they never interfere: each touches only the inputs of
its own neuron), so a call costs time linear in the genome's length.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TypeVar

import numpy as np

from ..language.validate import validate
from ..model import ACTIVATIONS, Gene, Genome, Neuron
from .errors import OperatorError, StructureError
from .ids import IdSource
from .operations import (
    OPERATION_GROUPS,
    OPERATION_TABLE,
    OPERATIONS,
    THESIS_WEIGHTS,
    Operation,
    _Edit,
    _View,
)

__all__ = [
    "OPERATIONS",
    "OPERATION_GROUPS",
    "OPERATION_TABLE",
    "THESIS_WEIGHTS",
    "Operation",
    "applicable_operations",
    "apply_operation",
    "check_weights",
    "mutate_structure",
]

#: Default standard deviation of the input weights of a new sub-network (small; the engine
#: passes its own, :attr:`eantlang.evolution.EvolutionConfig.subnetwork_weight_scale`).
INIT_SCALE = 0.1

_T = TypeVar("_T")


def _apply(genome: Genome, edits: dict[int, _Edit]) -> Genome:
    """The genome with every edit made, built from slices of the gene tuple in one pass."""
    if not edits:
        return genome
    genes, s = genome.genes, genome.structure
    changed: dict[int, Gene] = {}
    removed: set[int] = set()
    inserts: dict[int, list[tuple[int, tuple[Gene, ...]]]] = {}
    for i, edit in edits.items():
        n = genes[i]
        if edit.remove is not None:
            removed.add(edit.remove)
            changed[i] = Neuron(n.id, n.arity - 1, n.weight, n.activation)  # type: ignore[union-attr]
        else:
            changed[i] = Neuron(n.id, n.arity + 1, n.weight, n.activation)  # type: ignore[union-attr]
            # Nested neurons can end at the same position: the inner (deeper) one first.
            inserts.setdefault(s.end[i], []).append((-s.depth[i], edit.insert))  # type: ignore[operator]
    out: list[Gene] = []
    prev = 0
    for p in sorted(changed.keys() | removed | inserts.keys()):
        out.extend(genes[prev:p])
        for _, new in sorted(inserts.get(p, ()), key=lambda t: t[0]):
            out.extend(new)
        if p in removed:
            prev = p + 1
        elif p in changed:
            out.append(changed[p])
            prev = p + 1
        else:
            prev = p
    out.extend(genes[prev:])
    return genome.replace(genes=tuple(out))


def _check_args(
    where: str, genome: Genome, rng: np.random.Generator, ids: IdSource, init_scale: float
) -> None:
    if not isinstance(genome, Genome):
        raise TypeError(f"{where}: expected a Genome but got genome={genome!r:.60}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"{where}: expected a numpy.random.Generator but got rng={rng!r:.60}")
    if not isinstance(ids, IdSource):
        raise TypeError(f"{where}: expected an IdSource but got ids={ids!r:.60}")
    if not (isinstance(init_scale, (int, float)) and 0 <= init_scale < float("inf")):
        raise OperatorError(
            f"{where}: expected a finite float >= 0 but got init_scale={init_scale!r}"
        )
    validate(genome)


def _check_op(where: str, op: object) -> str:
    if op not in OPERATIONS:
        raise OperatorError(
            f"{where}: unknown operation {op!r}; expected one of " + ", ".join(OPERATIONS)
        )
    return op  # type: ignore[return-value]


def _check_neuron(where: str, genome: Genome, neuron_index: int) -> int:
    if isinstance(neuron_index, bool) or not hasattr(neuron_index, "__index__"):
        raise TypeError(f"{where}: expected int but got neuron_index={neuron_index!r}")
    i = neuron_index.__index__()
    if not 0 <= i < len(genome.genes) or type(genome.genes[i]) is not Neuron:
        raise OperatorError(
            f"{where}: gene {neuron_index} is no neuron of the genome "
            f"(it has {len(genome.genes)} genes)"
        )
    return i


def applicable_operations(genome: Genome, neuron_index: int) -> tuple[str, ...]:
    """The operations of :data:`OPERATIONS` that can apply to neuron ``neuron_index``."""
    if not isinstance(genome, Genome):
        raise TypeError(f"applicable_operations: expected a Genome but got {genome!r:.60}")
    validate(genome)
    i = _check_neuron("applicable_operations", genome, neuron_index)
    view = _View(genome)
    return tuple(op.name for op in OPERATION_TABLE.values() if op.applicable(view, i))


def apply_operation(
    genome: Genome,
    neuron_index: int,
    op: str,
    rng: np.random.Generator,
    ids: IdSource,
    *,
    init_scale: float = INIT_SCALE,
) -> Genome | None:
    """One structural mutation ``op`` at the neuron with gene index ``neuron_index``.

    Returns a new genome, or None when ``op`` cannot apply there (no deeper neuron to jump
    from, a single input, every source already read, a bias already present, a genome
    without inputs for ``add-subnetwork``).  ``ids`` gives the id of a new sub-network's
    neuron; ``init_scale`` is the standard deviation of its input weights.
    """
    _check_args("apply_operation", genome, rng, ids, init_scale)
    operation = OPERATION_TABLE[_check_op("apply_operation", op)]
    i = _check_neuron("apply_operation", genome, neuron_index)
    view = _View(genome)
    if not operation.applicable(view, i):
        return None
    return _apply(genome, {i: operation.plan(view, i, rng, ids, init_scale)})


def check_weights(where: str, weights: object) -> list[tuple[float, tuple[Operation, ...]]]:
    """The entries of a weighted choice of operations (``mutate_structure(weights=...)``):
    (weight, its operations) for each weight > 0; :class:`OperatorError` (its message
    starting with ``where``) for a bad mapping."""
    if not isinstance(weights, Mapping) or not weights:
        raise OperatorError(
            f"{where}: expected a non-empty mapping of operation names to weights but got "
            f"weights={weights!r:.80}"
        )
    entries = []
    for name, w in weights.items():
        if name in OPERATION_GROUPS:
            members = OPERATION_GROUPS[name]
        elif name in OPERATION_TABLE:
            members = (name,)
        else:
            raise OperatorError(
                f"{where}: unknown operation {name!r} in weights; expected some of "
                + ", ".join((*OPERATIONS, *OPERATION_GROUPS))
            )
        ok = isinstance(w, (int, float)) and not isinstance(w, bool)
        if not ok or not 0.0 <= w < float("inf"):
            raise OperatorError(f"{where}: expected a finite weight >= 0 but got {name}={w!r}")
        if w > 0:
            entries.append((float(w), tuple(OPERATION_TABLE[m] for m in members)))
    if not entries:
        raise OperatorError(f"{where}: every weight is 0; give some operation a weight > 0")
    return entries


def _draw_weighted(options: list[tuple[float, _T]], rng: np.random.Generator) -> _T:
    """The payload of one of ``options`` (weight, payload), with probability proportional
    to its weight."""
    total = sum(w for w, _ in options)
    u = rng.random() * total
    for w, ops in options:
        u -= w
        if u < 0:
            return ops
    return options[-1][1]


def _with_activation(edit: _Edit, activation: str) -> _Edit:
    """A new sub-network's edit with its neuron given ``activation``."""
    head = edit.insert[0]
    assert type(head) is Neuron
    return _Edit(insert=(Neuron(head.id, head.arity, head.weight, activation), *edit.insert[1:]))


def mutate_structure(
    genome: Genome,
    rng: np.random.Generator,
    ids: IdSource,
    *,
    p_m: float = 0.05,
    op: str | None = None,
    ops: Sequence[str] = OPERATIONS,
    at_least_one: bool = True,
    init_scale: float = INIT_SCALE,
    weights: Mapping[str, float] | None = None,
    activation: str | None = None,
) -> Genome:
    """The structural mutation of EANT: a new genome (thesis §5.3.4).

    Each neuron of ``genome`` is chosen with probability ``p_m``; a chosen neuron gets one
    operation, drawn uniformly among those of ``ops`` (or just ``op``) that apply to it.
    When ``at_least_one`` is true and nothing changed, one applicable (neuron, operation)
    pair is drawn uniformly and applied; :class:`StructureError` when there is none.  With
    ``at_least_one`` false a call may change nothing: the genome comes back as it was.

    ``weights`` (instead of ``op``/``ops``) maps operation names — those of
    :data:`OPERATIONS` or of :data:`OPERATION_GROUPS` — to weights >= 0: a chosen neuron
    gets one of the entries that apply to it (a group applies when one of its operations
    does), with probability proportional to its weight, then, for a group, one of its
    applicable operations uniformly; :data:`THESIS_WEIGHTS` is the thesis' choice.  The
    forced mutation then draws a (neuron, entry) pair with probability proportional to the
    entry's weight.  ``activation`` (one of :data:`eantlang.model.ACTIVATIONS`; None: the
    genome's default) is the activation of the neuron that ``add-subnetwork`` adds.
    """
    where = "mutate_structure"
    _check_args(where, genome, rng, ids, init_scale)
    if isinstance(p_m, bool) or not isinstance(p_m, (int, float)) or not 0.0 <= p_m <= 1.0:
        raise OperatorError(f"{where}: expected a probability in [0, 1] but got p_m={p_m!r}")
    if activation is not None and activation not in ACTIVATIONS:
        raise OperatorError(
            f"{where}: unknown activation {activation!r}; expected one of "
            + ", ".join(ACTIVATIONS)
        )
    if weights is not None:
        if op is not None or tuple(ops) != OPERATIONS:
            raise OperatorError(f"{where}: give either weights or op/ops, not both")
        entries = check_weights(where, weights)
        view = _View(genome)
        return _mutate_weighted(view, rng, ids, p_m, entries, at_least_one, init_scale, activation)
    if op is not None:
        names = (_check_op(where, op),)
    else:
        if isinstance(ops, str):
            raise TypeError(f"{where}: expected a sequence of operation names but got ops={ops!r}")
        names = tuple(dict.fromkeys(_check_op(where, o) for o in ops))
        if not names:
            raise OperatorError(f"{where}: ops is empty; expected some of " + ", ".join(OPERATIONS))
    operations = [OPERATION_TABLE[name] for name in names]
    view = _View(genome)
    chosen = np.flatnonzero(rng.random(len(view.neurons)) < p_m)
    edits: dict[int, _Edit] = {}
    for r in chosen:
        i = view.neurons[r]
        avail = [o for o in operations if o.applicable(view, i)]
        if avail:
            o = avail[int(rng.integers(len(avail)))]
            edits[i] = _plan(o, view, i, rng, ids, init_scale, activation)
    if not edits and at_least_one:
        pairs = [(i, o) for i in view.neurons for o in operations if o.applicable(view, i)]
        if not pairs:
            what = f"genome {genome.name!r}" if genome.name else "the genome"
            why = f" ({operations[0].why})" if len(operations) == 1 else ""
            raise StructureError(
                f"no structural mutation of ({', '.join(names)}) applies anywhere in {what}"
                + why
            )
        i, o = pairs[int(rng.integers(len(pairs)))]
        edits[i] = _plan(o, view, i, rng, ids, init_scale, activation)
    return _apply(genome, edits)


def _plan(
    o: Operation,
    view: _View,
    i: int,
    rng: np.random.Generator,
    ids: IdSource,
    init_scale: float,
    activation: str | None,
) -> _Edit:
    edit = o.plan(view, i, rng, ids, init_scale)
    if activation is not None and o.name == "add-subnetwork":
        edit = _with_activation(edit, activation)
    return edit


def _mutate_weighted(
    view: _View,
    rng: np.random.Generator,
    ids: IdSource,
    p_m: float,
    entries: list[tuple[float, tuple[Operation, ...]]],
    at_least_one: bool,
    init_scale: float,
    activation: str | None,
) -> Genome:
    """:func:`mutate_structure` with a weighted choice of operations."""
    genome = view.genome

    def options(i: int) -> list[tuple[float, list[Operation]]]:
        out = []
        for w, members in entries:
            avail = [o for o in members if o.applicable(view, i)]
            if avail:
                out.append((w, avail))
        return out

    def plan(i: int, avail: list[Operation]) -> _Edit:
        o = avail[int(rng.integers(len(avail)))] if len(avail) > 1 else avail[0]
        return _plan(o, view, i, rng, ids, init_scale, activation)

    chosen = np.flatnonzero(rng.random(len(view.neurons)) < p_m)
    edits: dict[int, _Edit] = {}
    for r in chosen:
        i = view.neurons[r]
        opts = options(i)
        if opts:
            edits[i] = plan(i, _draw_weighted(opts, rng))
    if not edits and at_least_one:
        pairs = [(w, (i, avail)) for i in view.neurons for w, avail in options(i)]
        if not pairs:
            what = f"genome {genome.name!r}" if genome.name else "the genome"
            raise StructureError(f"no structural mutation of the weighted choice applies in {what}")
        i, avail = _draw_weighted(pairs, rng)
        edits[i] = plan(i, avail)
    return _apply(genome, edits)
