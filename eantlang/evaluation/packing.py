"""Linear genomes as the compiled kernel's flat arrays (:mod:`eantlang.evaluation.kernel`).

:func:`pack` turns genomes into one :class:`Packed` batch — per genome a header and its
records, see :class:`Packed` — and :func:`flat_weights` the weight rows of a batch of
(genome, weight vector) pairs into one flat array.  Pure numpy: numba is imported only by
the kernel that reads them.

The neurons come in an order where every neuron follows the values it reads this step: a
depth-first post-order from the outputs, then sorted (stably) by height — 1 + the highest
neuron read this step — and within a height by arity and activation, so that the kernel's
loops meet long runs of neurons of one arity and activation.  The order of independent
neurons changes no value: each neuron's terms are summed in the genome's order.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from ..errors import EantError
from ..language.validate import validate
from ..model import ACTIVATIONS, Bias, ForwardJumper, Genome, Input, Neuron
from .mapping import unfed_input

__all__ = [
    "ACTIVATION_CODES",
    "BIAS",
    "HEADER",
    "INPUT",
    "RECURRENT",
    "VALUE",
    "KernelError",
    "Packed",
    "flat_weights",
    "pack",
]

#: Term kinds: an input gene, a bias gene, a value computed this step (child neuron or
#: forward jumper), the previous step's value of a neuron (recurrent jumper).
INPUT, BIAS, VALUE, RECURRENT = 0, 1, 2, 3

#: Activation codes of the kernel, in the order of :data:`eantlang.model.ACTIVATIONS`.
ACTIVATION_CODES: dict[str, int] = {name: k for k, name in enumerate(ACTIVATIONS)}

_INT = np.int64


class KernelError(EantError, ValueError):
    """Genomes or weights that do not fit the kernel's inputs or shapes."""


#: Ints per genome in the header of :attr:`Packed.code`.
HEADER = 8
_CODE = np.int32


class _Piece(NamedTuple):
    """One genome: its header (pointers relative to its body), body and descriptive arrays."""

    header: np.ndarray
    body: np.ndarray
    neurons: np.ndarray  # (2, neurons): arity, act
    terms: np.ndarray  # (3, terms): kind, source, weight


class Packed:
    """Genomes as flat arrays, made by :func:`pack`.

    ``code`` is what :func:`forward` reads: one int32 array, a header of :data:`HEADER`
    ints per genome (inputs, neurons, outputs, recurrent sources, where its neuron records,
    outputs and recurrent sources start, its number of genes), then each genome's records:
    per neuron ``arity, activation code`` and ``arity`` pairs ``(buffer slot, weight
    index)``; per output ``(slot, weight index)``; per recurrent source its slot.  A slot
    indexes the buffer of one step: the inputs, the constant 1, the neurons' values (in
    evaluation order), the recurrent state.  ``genes``, ``n_inputs``, ``n_outputs``: per
    genome; ``max_outputs``, ``max_recurrent``, ``max_buffer``: the sizes of the buffers
    a caller allocates.

    The same genomes for inspection, concatenated (computed on first use): ``arity`` and
    ``act`` per neuron in evaluation order (genome g's at ``neuron_off[g]:neuron_off[g +
    1]``); ``kind``, ``source`` (input column, neuron in evaluation order, or recurrent
    source) and ``weight`` (gene index) per term (``term_off[g]:term_off[g + 1]``).
    """

    def __init__(self, pieces: list[_Piece]) -> None:
        n = len(pieces)
        headers = (
            np.concatenate([p.header for p in pieces]).reshape(n, HEADER)
            if n
            else np.zeros((0, HEADER), _CODE)
        )
        sizes = [len(p.body) for p in pieces]
        if HEADER * n + sum(sizes) >= 2**31:
            raise KernelError("kernel: the genomes are too large to pack at once")
        if n:
            headers[:, 4:7] += np.cumsum([HEADER * n, *sizes[:-1]], dtype=_CODE)[:, None]
        self.code: np.ndarray = np.concatenate([headers.reshape(-1), *(p.body for p in pieces)])
        h = headers.astype(np.int64)
        self.genes: np.ndarray = h[:, 7]
        self.n_inputs: np.ndarray = h[:, 0]
        self.n_outputs: np.ndarray = h[:, 2]
        top = h.max(axis=0) if n else np.zeros(HEADER, np.int64)
        self.max_outputs, self.max_recurrent = int(top[2]), int(top[3])
        self.max_buffer = int((h[:, 0] + h[:, 1] + h[:, 3]).max()) + 1 if n else 0
        self._pieces = pieces

    @property
    def n_genomes(self) -> int:
        """The number of genomes packed."""
        return len(self.genes)

    def _cat(self, field: str, row: int) -> np.ndarray:
        parts = [getattr(p, field)[row] for p in self._pieces]
        return np.concatenate(parts).astype(np.int64) if parts else np.empty(0, np.int64)

    def _offsets(self, field: str) -> np.ndarray:
        return np.cumsum([0, *(getattr(p, field).shape[1] for p in self._pieces)])

    neuron_off = property(lambda self: self._offsets("neurons"), doc="Neuron offsets.")
    term_off = property(lambda self: self._offsets("terms"), doc="Term offsets per genome.")
    arity = property(lambda self: self._cat("neurons", 0), doc="Inputs of each neuron.")
    act = property(lambda self: self._cat("neurons", 1), doc="Activation code of each neuron.")
    kind = property(lambda self: self._cat("terms", 0), doc="Kind of each term.")
    source = property(lambda self: self._cat("terms", 1), doc="Source of each term.")
    weight = property(lambda self: self._cat("terms", 2), doc="Weight index of each term.")


def _dependency_order(genome: Genome) -> list[int]:
    """The neurons (gene indices) in an order where each follows every value it reads this
    step (its child neurons and its forward jumpers' sources): a depth-first post-order
    from the outputs, iterative.  A value is then read soon after it is computed, and a
    neuron's terms are neighbours in the genome: the kernel's loads stay in the cache."""
    genes = genome.genes
    s = genome.structure

    def deps(i: int) -> list[int]:
        out = []
        for c in s.children[i]:
            t = type(genes[c])
            if t is Neuron:
                out.append(c)
            elif t is ForwardJumper:
                out.append(s.neurons[genes[c].source])  # type: ignore[union-attr]
        return out

    done: set[int] = set()
    order: list[int] = []
    for root in s.outputs:
        stack = [(root, deps(root), 0)]
        while stack:
            node, ds, k = stack[-1]
            while k < len(ds) and ds[k] in done:
                k += 1
            if k < len(ds):
                stack[-1] = (node, ds, k + 1)
                stack.append((ds[k], deps(ds[k]), 0))
            else:
                stack.pop()
                if node not in done:
                    done.add(node)
                    order.append(node)
    # Then by height (1 + the highest neuron read this step), and within a height by
    # arity and activation: the kernel's loops then meet long runs of neurons of one
    # arity and activation, whose branches the processor predicts however large the
    # genome (in post-order alone, a genome of 10^5 genes mispredicts about every neuron).
    height: dict[int, int] = {}
    for node in order:
        height[node] = 1 + max((height[d] for d in deps(node)), default=0)
    return sorted(order, key=lambda i: (height[i], len(s.children[i]), genome.activation_of(i)))


def _piece(genome: Genome, columns: dict[str, int]) -> _Piece:
    validate(genome)
    genes = genome.genes
    s = genome.structure
    order = _dependency_order(genome)
    slot = {i: k for k, i in enumerate(order)}
    n_in = len(columns)
    values = n_in + 1  # buffer slots: inputs, the constant 1, the values, the state
    state = values + len(order)
    rec: dict[int, int] = {}
    arity, act = [], []
    kind, source, weight = [], [], []
    body: list[int] = []  # neuron records: arity, act, then (slot, weight) per term
    for i in order:
        children = s.children[i]
        a = ACTIVATION_CODES[genome.activation_of(i)]
        arity.append(len(children))
        act.append(a)
        body += (len(children), a)
        for c in children:
            g = genes[c]
            t = type(g)
            if t is Input:
                k, src, at = INPUT, columns[g.name], columns[g.name]
            elif t is Bias:
                k, src, at = BIAS, 0, n_in
            elif t is Neuron:
                k, src = VALUE, slot[c]
                at = values + src
            elif t is ForwardJumper:
                k, src = VALUE, slot[s.neurons[g.source]]
                at = values + src
            else:
                k, src = RECURRENT, rec.setdefault(slot[s.neurons[g.source]], len(rec))
                at = state + src
            kind.append(k)
            source.append(src)
            weight.append(c)
            body += (at, c)
    n_records = len(body)
    for i in s.outputs:
        body += (values + slot[i], i)
    n_outputs = len(body)
    body += (values + r for r in sorted(rec, key=rec.__getitem__))
    header = [n_in, len(order), len(s.outputs), len(rec), 0, n_records, n_outputs, len(genes)]
    return _Piece(
        np.array(header, _CODE),
        np.array(body, _CODE),
        np.array([arity, act], _CODE).reshape(2, -1),
        np.array([kind, source, weight], _CODE).reshape(3, -1),
    )


# The pieces of recently packed genomes, by topology: the engine packs the same structures
# with new weights every ES generation (a genome's own weights are not in its piece).  At
# most _CACHE_CODE ints of code in all (a piece costs about 20 bytes per gene).  Before the
# topology, a genome is looked up by identity (genomes are immutable): the engine packs the
# very same genome objects in every ES generation of a phase.
_CACHE: OrderedDict[tuple, _Piece] = OrderedDict()
_CACHE_CODE = 4_000_000
_cached_code = 0
_BY_ID: dict[int, tuple[Genome, tuple[str, ...] | None, _Piece]] = {}
_BY_ID_GENES = 200_000  # the genes of the genomes kept alive by _BY_ID, at most
_by_id_genes = 0
_last: tuple[list[_Piece], Packed] | None = None


def _gene_key(g: object) -> object:
    t = type(g)
    if t is Neuron:
        return (g.id, g.arity, g.activation)  # type: ignore[attr-defined]
    if t is Input:
        return g.name  # type: ignore[attr-defined]
    if t is Bias:
        return None
    return (t is ForwardJumper, g.source)  # type: ignore[attr-defined]


def _kernel_error(problem: str) -> Exception:
    return KernelError(f"kernel: {problem}")


def _cached_piece(
    genome: Genome,
    inputs: tuple[str, ...] | None,
    fed: str = "the inputs fed are",
    unfed: Callable[[str], Exception] = _kernel_error,
) -> _Piece:
    global _cached_code, _by_id_genes
    seen = _BY_ID.get(id(genome))
    if seen is not None and seen[0] is genome and seen[1] == inputs:
        return seen[2]
    key = (inputs, genome.inputs, genome.activation, tuple(map(_gene_key, genome.genes)))
    piece = _CACHE.get(key)
    if piece is not None:
        _CACHE.move_to_end(key)
        if not all(math.isfinite(g.weight) for g in genome.genes):
            validate(genome)  # the one problem a genome of a cached topology can have
    else:
        names = genome.inputs if inputs is None else inputs
        problem = unfed_input(genome, names, fed)
        if problem is not None:
            raise unfed(problem)
        piece = _piece(genome, {n: k for k, n in enumerate(names)})
        _CACHE[key] = piece
        _cached_code += len(piece.body)
        while _cached_code > _CACHE_CODE and len(_CACHE) > 1:
            _cached_code -= len(_CACHE.popitem(last=False)[1].body)
    if _by_id_genes + len(genome.genes) > _BY_ID_GENES:
        _BY_ID.clear()
        _by_id_genes = 0
    _BY_ID[id(genome)] = (genome, inputs, piece)
    _by_id_genes += len(genome.genes)
    return piece


def pack(
    genomes: Sequence[Genome],
    inputs: Sequence[str] | None = None,
    *,
    fed: str = "the inputs fed are",
    unfed: Callable[[str], Exception] = _kernel_error,
) -> Packed:
    """The genomes (validated, raising :class:`~eantlang.GenomeValidationError`) as one
    :class:`Packed` batch.

    ``inputs``: the names of the input vector fed to :func:`forward` (a task's observation,
    e.g. the crawler's ``theta1 theta2 touch``), shared by all the genomes, each of which may
    read any of them; None: each genome is fed its own ``genome.inputs`` in order.  A genome
    that reads another input raises ``unfed(problem)`` (by default a :class:`KernelError`),
    the problem naming what is ``fed``: a task gives its own error.  A genome packed before
    is not checked again (the check is part of packing its topology).  Packing
    the genomes of the previous call again (the next ES generation of the same structures)
    gives its :class:`Packed` again: a batch is never modified.
    """
    global _last
    names = None if inputs is None else tuple(inputs)
    pieces = [_cached_piece(g, names, fed, unfed) for g in genomes]
    last = _last
    if (
        last is not None
        and len(last[0]) == len(pieces)
        and all(a is b for a, b in zip(last[0], pieces, strict=True))
    ):
        return last[1]
    packed = Packed(pieces)
    _last = (pieces, packed)
    return packed


def flat_weights(
    packed: Packed, weights_list: Sequence[np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(pair_genome, pair_offset, weights)`` for a batch of (genome, weight vector) pairs:
    ``weights_list[g]`` holds the rows (P_g, genes of genome g) to evaluate with genome g;
    the pairs are genome 0's rows, then genome 1's, ...  Weights must be finite."""
    if len(weights_list) != packed.n_genomes:
        raise KernelError(
            f"kernel: expected one weight array per genome ({packed.n_genomes}) but got "
            f"{len(weights_list)}"
        )
    rows = []
    parts = []
    genes = packed.genes.tolist()
    for g, weights in enumerate(weights_list):
        n = genes[g]
        w = weights
        if type(w) is not np.ndarray or w.dtype != np.float64:
            w = np.asarray(weights, dtype=np.float64)
        if w.ndim == 1:
            w = w[None, :]
        if w.ndim != 2 or w.shape[1] != n:
            raise KernelError(
                f"kernel: expected weights of shape (P, {n}) for genome {g} of {n} genes "
                f"but got shape {np.shape(weights)}"
            )
        rows.append(w.shape[0])
        parts.append(w.reshape(-1))
    flat = np.concatenate(parts) if parts else np.empty(0)
    if not np.isfinite(flat).all():
        raise KernelError("kernel: weights must be finite (no NaN or inf)")
    pair_genome = np.repeat(np.arange(len(rows), dtype=_INT), rows)
    pair_offset = np.zeros(len(pair_genome), _INT)
    np.cumsum(packed.genes[pair_genome][:-1], out=pair_offset[1:])
    return pair_genome, pair_offset, np.ascontiguousarray(flat)
