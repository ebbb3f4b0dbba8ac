"""The compiled kernel: linear genomes as flat arrays, evaluated by one compiled loop.

Seed paper, section 2: a linear genome is a postfix program, evaluated by a stack machine.
Here a genome becomes flat integer arrays, and one function compiled once by numba
(``@njit(cache=True)``) evaluates any genome of a :class:`Packed` batch, one time step, one
weight vector, one input vector:

- per neuron, in an order where every neuron follows the values it reads this step
  (deepest level first, as the numpy population plan): ``term`` (its first term), ``arity``
  and ``act`` (activation code, :data:`ACTIVATION_CODES`);
- per term (one input of a neuron, left to right): ``kind`` (:data:`INPUT`, :data:`BIAS`,
  :data:`VALUE` — a child neuron or a forward jumper, both read the value computed this
  step — or :data:`RECURRENT`), ``source`` (input column, neuron slot or recurrent slot)
  and ``weight`` (the gene whose weight scales it: an index into the genome's weight row);
- per output: the neuron slot and the gene of its weight; per recurrent source: the slot
  whose value the next step reads;
- per genome: offsets into those arrays, and its number of genes.

A neuron pops its ``arity`` terms and sums them from left to right (the stack machine's
order: ``t0 + t1 + ...``), applies its activation and stores ``o``; a term is its value
times its weight; output k is ``o * w`` of output neuron k.  After a step, each recurrent
source's ``o`` moves into ``state``, which the recurrent jumpers of the next step read
(0 before the first step).

Agreement with the numpy population path (:class:`eantlang.Network` with a weight
population, which the crawler uses): the same terms, products and left-to-right sums, so
genomes whose neurons are ``linear`` or ``relu`` give the same bits, NaN and infinities
included (IEEE arithmetic in both; the kernel is compiled without fast-math).  ``sigmoid``,
``tanh`` and ``gauss`` call ``exp``/``tanh`` of the C library, where numpy uses its own
vectorised functions (SVML on AVX-512 machines): on this machine they differ in the last
bit for about 5% (``exp``) and 19% (``tanh``) of random arguments, at most 1 ulp (relative
2.2e-16 and 4.2e-16); an error of that size passes through the rest of the network as any
rounding does.  The one-row path of ``Network`` (generated Python, ``math.exp``) uses the
C library too but sums terms of neurons of more than 64 inputs in chunks and computes
``sigmoid`` of a negative sum as ``e^s / (1 + e^s)``: it may differ from both in the last
bit.

Only this module and the tasks' compiled episode loops import numba (the numpy backend never
does); numba caches the machine code next to the sources, so only the first call after an
install compiles.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numba import njit

from ..errors import EantError
from ..model import Bias, ForwardJumper, Genome, Input, Neuron
from ..validate import validate

__all__ = [
    "ACTIVATION_CODES",
    "BIAS",
    "INPUT",
    "RECURRENT",
    "VALUE",
    "KernelError",
    "Packed",
    "evaluate",
    "flat_weights",
    "forward",
    "pack",
    "run_sequences",
]

#: Term kinds: an input gene, a bias gene, a value computed this step (child neuron or
#: forward jumper), the previous step's value of a neuron (recurrent jumper).
INPUT, BIAS, VALUE, RECURRENT = 0, 1, 2, 3

#: Activation codes of the kernel, in the order of :data:`eantlang.model.ACTIVATIONS`.
ACTIVATION_CODES: dict[str, int] = {"linear": 0, "sigmoid": 1, "tanh": 2, "relu": 3, "gauss": 4}

_INT = np.int64


class KernelError(EantError, ValueError):
    """Genomes or weights that do not fit the kernel's inputs or shapes."""


class Packed(NamedTuple):
    """Genomes as flat arrays (see the module documentation); passed as one argument to the
    compiled functions.  Indices of genome ``g``'s neurons are ``neuron_off[g]:
    neuron_off[g + 1]`` (and likewise for terms, outputs and recurrent sources); ``source``
    of a :data:`VALUE` term and ``out_slot``/``rec_slot`` are slots local to the genome
    (0 = its first neuron in evaluation order); ``term`` and ``weight`` are global and
    local indices, respectively."""

    neuron_off: np.ndarray
    term_off: np.ndarray
    out_off: np.ndarray
    rec_off: np.ndarray
    genes: np.ndarray
    term: np.ndarray
    arity: np.ndarray
    act: np.ndarray
    kind: np.ndarray
    source: np.ndarray
    weight: np.ndarray
    out_slot: np.ndarray
    out_weight: np.ndarray
    rec_slot: np.ndarray
    #: The most neurons, outputs and recurrent sources of any genome (buffer sizes).
    max_neurons: int
    max_outputs: int
    max_recurrent: int

    @property
    def n_genomes(self) -> int:
        """The number of genomes packed."""
        return len(self.genes)


class _Piece(NamedTuple):
    """One genome's arrays with local indices (``term`` relative to its first term)."""

    genes: int
    term: np.ndarray
    arity: np.ndarray
    act: np.ndarray
    kind: np.ndarray
    source: np.ndarray
    weight: np.ndarray
    out_slot: np.ndarray
    out_weight: np.ndarray
    rec_slot: np.ndarray


def _piece(genome: Genome, columns: dict[str, int]) -> _Piece:
    validate(genome)
    genes = genome.genes
    s = genome.structure
    depth = s.depth
    neurons = [i for i, g in enumerate(genes) if type(g) is Neuron]
    # Deepest level first, gene order within a level: every value a neuron reads this step
    # (children one level deeper, forward jumpers' sources deeper by the depth rule) is
    # computed before it.
    order = sorted(neurons, key=lambda i: -depth[i])  # type: ignore[operator]
    slot = {i: k for k, i in enumerate(order)}
    rec: dict[int, int] = {}
    term, arity, act = [], [], []
    kind, source, weight = [], [], []
    for i in order:
        term.append(len(kind))
        arity.append(genes[i].arity)
        act.append(ACTIVATION_CODES[genome.activation_of(i)])
        for c in s.children[i]:
            g = genes[c]
            t = type(g)
            if t is Input:
                kind.append(INPUT)
                source.append(columns[g.name])
            elif t is Bias:
                kind.append(BIAS)
                source.append(0)
            elif t is Neuron:
                kind.append(VALUE)
                source.append(slot[c])
            elif t is ForwardJumper:
                kind.append(VALUE)
                source.append(slot[s.neurons[g.source]])
            else:
                kind.append(RECURRENT)
                source.append(rec.setdefault(slot[s.neurons[g.source]], len(rec)))
            weight.append(c)
    rec_slot = sorted(rec, key=rec.__getitem__)
    a = np.array
    return _Piece(
        len(genes),
        a(term, _INT),
        a(arity, _INT),
        a(act, _INT),
        a(kind, _INT),
        a(source, _INT),
        a(weight, _INT),
        a([slot[i] for i in s.outputs], _INT),
        a(list(s.outputs), _INT),
        a(rec_slot, _INT),
    )


# Pieces of recently packed genomes, by identity (the engine packs the same genome objects
# every ES generation of a phase).  The entry holds the genome, so its id stays its own.
_CACHE: OrderedDict[tuple[int, tuple[str, ...] | None], tuple[Genome, _Piece]] = OrderedDict()
_CACHE_SIZE = 512


def _cached_piece(genome: Genome, inputs: tuple[str, ...] | None) -> _Piece:
    key = (id(genome), inputs)
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is genome:
        _CACHE.move_to_end(key)
        return hit[1]
    names = genome.inputs if inputs is None else inputs
    unknown = [n for n in genome.inputs if n not in names]
    if unknown:
        what = f"genome {genome.name!r}" if genome.name else "the genome"
        raise KernelError(
            f"kernel: {what} reads input {unknown[0]!r}, but the inputs fed are "
            f"{', '.join(names) or 'none'}"
        )
    piece = _piece(genome, {n: k for k, n in enumerate(names)})
    _CACHE[key] = (genome, piece)
    if len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return piece


def pack(genomes: Sequence[Genome], inputs: Sequence[str] | None = None) -> Packed:
    """The genomes (validated, raising :class:`~eantlang.GenomeValidationError`) as one
    :class:`Packed` batch.

    ``inputs``: the names of the input vector fed to :func:`forward` (a task's observation,
    e.g. the crawler's ``theta1 theta2 touch``), shared by all the genomes, each of which may
    read any of them; None: each genome is fed its own ``genome.inputs`` in order.
    """
    names = None if inputs is None else tuple(inputs)
    pieces = [_cached_piece(g, names) for g in genomes]

    def offsets(sizes: list[int]) -> np.ndarray:
        out = np.zeros(len(sizes) + 1, _INT)
        np.cumsum(sizes, out=out[1:])
        return out

    def cat(field: str) -> np.ndarray:
        parts = [getattr(p, field) for p in pieces]
        return np.concatenate(parts) if parts else np.empty(0, _INT)

    neuron_off = offsets([len(p.arity) for p in pieces])
    term_off = offsets([len(p.kind) for p in pieces])
    out_off = offsets([len(p.out_slot) for p in pieces])
    rec_off = offsets([len(p.rec_slot) for p in pieces])
    term = cat("term")
    term += np.repeat(term_off[:-1], np.diff(neuron_off))
    return Packed(
        neuron_off,
        term_off,
        out_off,
        rec_off,
        np.array([p.genes for p in pieces], _INT),
        term,
        cat("arity"),
        cat("act"),
        cat("kind"),
        cat("source"),
        cat("weight"),
        cat("out_slot"),
        cat("out_weight"),
        cat("rec_slot"),
        max((len(p.arity) for p in pieces), default=0),
        max((len(p.out_slot) for p in pieces), default=0),
        max((len(p.rec_slot) for p in pieces), default=0),
    )


# -- the compiled step -------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def forward(k, g, w, x, state, values, out):  # pragma: no cover - compiled
    """One time step of genome ``g`` of the packed batch ``k``.

    ``w``: its weight row (one weight per gene, gene order); ``x``: the input vector;
    ``state``: its recurrent state (one value per recurrent source, 0 at the start), updated
    in place; ``values``: scratch of at least ``k.max_neurons``; ``out``: receives the
    outputs (at least as many as the genome has).
    """
    n0 = k.neuron_off[g]
    r0 = k.rec_off[g]
    for n in range(n0, k.neuron_off[g + 1]):
        t = k.term[n]
        total = 0.0
        for j in range(t, t + k.arity[n]):
            kind = k.kind[j]
            src = k.source[j]
            if kind == 0:
                v = x[src] * w[k.weight[j]]
            elif kind == 1:
                v = w[k.weight[j]]
            elif kind == 2:
                v = values[src] * w[k.weight[j]]
            else:
                v = state[src] * w[k.weight[j]]
            # The first term starts the sum (0.0 + -0.0 would lose the sign of zero).
            total = v if j == t else total + v
        a = k.act[n]
        if a == 1:
            total = 1.0 / (1.0 + math.exp(-total))
        elif a == 2:
            total = math.tanh(total)
        elif a == 3:
            if total <= 0.0:  # NaN stays NaN, -0.0 becomes 0.0 (as numpy's maximum)
                total = 0.0
        elif a == 4:
            total = math.exp(-(total * total))
        values[n - n0] = total
    o0 = k.out_off[g]
    for j in range(o0, k.out_off[g + 1]):
        out[j - o0] = values[k.out_slot[j]] * w[k.out_weight[j]]
    for j in range(r0, k.rec_off[g + 1]):
        state[j - r0] = values[k.rec_slot[j]]


@njit(cache=True, error_model="numpy")
def _sequences(k, pair_genome, pair_offset, weights, xs, outs):  # pragma: no cover - compiled
    """Pair b (genome ``pair_genome[b]``, weights ``weights[pair_offset[b]:]``) over the
    time steps ``xs[:, b]`` from a fresh state; outputs into ``outs[:, b]``."""
    values = np.empty(k.max_neurons)
    state = np.empty(k.max_recurrent)
    for b in range(len(pair_genome)):
        g = pair_genome[b]
        w = weights[pair_offset[b] : pair_offset[b] + k.genes[g]]
        state[:] = 0.0
        for t in range(xs.shape[0]):
            forward(k, g, w, xs[t, b], state, values, outs[t, b])


# -- helpers -----------------------------------------------------------------------------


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
    for g, weights in enumerate(weights_list):
        n = int(packed.genes[g])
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
    sizes = packed.genes[pair_genome]
    pair_offset = np.zeros(len(pair_genome), _INT)
    np.cumsum(sizes[:-1], out=pair_offset[1:])
    return pair_genome, pair_offset, np.ascontiguousarray(flat)


def run_sequences(
    packed: Packed,
    weights_list: Sequence[np.ndarray],
    xs: np.ndarray,
) -> np.ndarray:
    """Every (genome, weight row) pair over the same time steps ``xs`` (T, n_inputs) or
    its own ``xs`` (T, pairs, n_inputs), from a fresh state: outputs (T, pairs, max outputs)
    (a genome of fewer outputs leaves its later columns 0)."""
    pair_genome, pair_offset, flat = flat_weights(packed, weights_list)
    x = np.asarray(xs, dtype=np.float64)
    if x.ndim == 2:
        x = np.broadcast_to(x[:, None, :], (x.shape[0], len(pair_genome), x.shape[1]))
    x = np.ascontiguousarray(x)
    outs = np.zeros((x.shape[0], len(pair_genome), packed.max_outputs))
    _sequences(packed, pair_genome, pair_offset, flat, x, outs)
    return outs


def evaluate(genome: Genome, xs: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    """``genome`` with its own weights over the time steps ``xs`` (T, n_inputs), fed in
    the order of ``genome.inputs``, from a fresh state: outputs (T, n_outputs)."""
    x = np.asarray(xs, dtype=np.float64)
    n = len(genome.inputs)
    if x.ndim == 1 and x.size == 0:
        x = x.reshape(0, n)
    if x.ndim != 2 or x.shape[1] != n:
        raise KernelError(f"kernel: expected inputs of shape (T, {n}) but got shape {x.shape}")
    packed = pack([genome])
    return run_sequences(packed, [genome.weights], x)[:, 0, : genome.n_outputs]
