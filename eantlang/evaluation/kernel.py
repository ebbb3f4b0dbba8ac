"""The compiled kernel: linear genomes as flat arrays, evaluated by one compiled loop.

Seed paper, section 2: a linear genome is a postfix program, evaluated by a stack machine.
Here a genome becomes flat integer arrays (:func:`pack`, :mod:`.packing`), and one function
compiled once by numba (``@njit(cache=True)``), :func:`forward`, evaluates any genome of a
:class:`Packed` batch for one time step with one weight vector on one input vector. The
tasks' episode loops (the crawler's in :mod:`eantlang.tasks.crawler.compiled`) call it from
their own compiled code, so a whole generation runs without Python per step.

The neurons come in an order where every neuron follows the values it reads this step (by
height, then arity and activation: see :mod:`.packing`). For each, :attr:`Packed.code` holds
its arity, its activation code (:data:`.packing.ACTIVATION_CODES`) and, per term (one input,
left to right), a buffer slot and a weight index (the gene whose weight scales the term, in
the genome's weight row). The buffer of one step holds the inputs, the constant 1 (a bias
gene's value), the neurons' values and the recurrent state, so a term of any kind — input,
bias, child neuron, forward jumper (both read the value computed this step) or recurrent
jumper — is one load and one product, with no branch on its kind. The descriptive arrays of
:class:`Packed` (``kind``, ``source``, ``weight``, ``arity``, ``act``) name the same terms
for inspection.

A neuron sums its terms from left to right (the stack machine's order: ``t0 + t1 +
...``), applies its activation and stores ``o``; a term is its value times its weight;
output k is ``o * w`` of output neuron k.  After a step each recurrent source's ``o``
moves into ``state``, which the recurrent jumpers of the next step read (0 before the
first step).

Agreement with the numpy population path (:class:`eantlang.Network` with a weight
population, which the crawler's numpy backend uses) and with the one-row path: the same
terms, products and left-to-right sums, and the activations of :mod:`.fpmath` (``sigmoid``,
``tanh`` and ``gauss`` built from IEEE arithmetic alone, compiled here from the same Python
functions), so every genome gives the same bits on every path and every CPU, NaN and
infinities included (no fast-math: no fused multiply-add, no reordering).

Only this module, the tasks' compiled loops and ``eantlang.evolution.compiled`` (used only
when numba is loaded already) import numba: the numpy backend never does.
numba caches the machine code in ``__pycache__`` beside the sources, so only the first call
after an install compiles (a few seconds; then about 0.2 s to load).  The cache of a
compiled caller is keyed by its own source file: after editing this module, touch the
callers (or delete their ``*.nbi``/``*.nbc`` files) so they are compiled again.
:func:`forward` is inlined into its compiled callers (``inline="always"``, numba's IR
inlining: no call, and its loops optimised with the caller's; 13% off a crawler trial of a
10-gene network); it keeps its ``Packed.code`` layout, which stale callers still read right.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from ..model import Genome
from .fpmath_jit import gauss as _gauss
from .fpmath_jit import sigmoid as _sigmoid
from .fpmath_jit import tanh as _tanh
from .packing import KernelError, Packed, flat_weights, pack

#: The kernel's own functions and what its compiled callers take from :mod:`.packing`.
__all__ = [
    "KernelError",
    "Packed",
    "evaluate",
    "flat_weights",
    "forward",
    "pack",
    "run_pairs",
    "run_sequences",
]


# -- the compiled step -------------------------------------------------------------------


@njit(cache=True, error_model="numpy", inline="always")
def forward(code, g, w, x, state, buf, out):  # pragma: no cover - compiled
    """One time step of genome ``g`` of a packed batch (``code``: :attr:`Packed.code`).

    ``w``: its weight row (one weight per gene, gene order); ``x``: the input vector;
    ``state``: its recurrent state (one value per recurrent source, 0 at the start), updated
    in place; ``buf``: scratch of at least :attr:`Packed.max_buffer`; ``out``: receives the
    outputs (at least as many as the genome has).
    """
    h = g * 8
    n_in = code[h]
    n_neurons = code[h + 1]
    n_out = code[h + 2]
    n_rec = code[h + 3]
    p = code[h + 4]
    op = code[h + 5]
    rp = code[h + 6]
    for i in range(n_in):
        buf[i] = x[i]
    buf[n_in] = 1.0
    values = n_in + 1
    base = values + n_neurons
    for j in range(n_rec):
        buf[base + j] = state[j]
    for n in range(n_neurons):
        arity = code[p]
        a = code[p + 1]
        p += 2
        # Left to right, the first term starting the sum (0.0 + -0.0 would lose a sign).
        total = buf[code[p]] * w[code[p + 1]]
        for j in range(p + 2, p + 2 * arity, 2):
            total += buf[code[j]] * w[code[j + 1]]
        p += 2 * arity
        if a == 1:
            total = _sigmoid(total)
        elif a == 2:
            total = _tanh(total)
        elif a == 3:
            if total <= 0.0:  # NaN stays NaN, -0.0 becomes 0.0 (as numpy's maximum)
                total = 0.0
        elif a == 4:
            total = _gauss(total)
        buf[values + n] = total
    for j in range(n_out):
        out[j] = buf[code[op + 2 * j]] * w[code[op + 2 * j + 1]]
    for j in range(n_rec):
        state[j] = buf[code[rp + j]]


@njit(cache=True, error_model="numpy")
def _rows(code, genes, pairs, offsets, weights, xs, state, outs, n_buf):  # pragma: no cover
    """Pair b (genome ``pairs[b]``, weights ``weights[offsets[b]:]``) over the time steps
    ``xs[:, b]`` from its recurrent state ``state[b]`` (updated); outputs into
    ``outs[:, b]``."""
    buf = np.empty(n_buf)
    for b in range(len(pairs)):
        g = pairs[b]
        w = weights[offsets[b] : offsets[b] + genes[g]]
        s = state[b]
        for t in range(xs.shape[0]):
            forward(code, g, w, xs[t, b], s, buf, outs[t, b])


# -- helpers -----------------------------------------------------------------------------


def run_pairs(
    packed: Packed,
    pairs: tuple[np.ndarray, np.ndarray, np.ndarray],
    xs: np.ndarray,
    state: np.ndarray | None = None,
) -> np.ndarray:
    """The (genome, weight row) pairs ``pairs`` (:func:`flat_weights`' result) over the time
    steps ``xs`` (T, pairs, n_inputs), from the recurrent state ``state`` (pairs, at least
    :attr:`Packed.max_recurrent`), updated in place, or from 0 (None): outputs (T, pairs,
    max outputs) (a genome of fewer outputs leaves its later columns 0)."""
    pair_genome, pair_offset, flat = pairs
    x = np.ascontiguousarray(xs, dtype=np.float64)
    if state is None:
        state = np.zeros((len(pair_genome), packed.max_recurrent))
    outs = np.zeros((x.shape[0], len(pair_genome), packed.max_outputs))
    _rows(
        packed.code, packed.genes, pair_genome, pair_offset, flat, x, state, outs,
        packed.max_buffer,
    )  # fmt: skip
    return outs


def run_sequences(
    packed: Packed,
    weights_list: Sequence[np.ndarray],
    xs: np.ndarray,
) -> np.ndarray:
    """Every (genome, weight row) pair over the same time steps ``xs`` (T, n_inputs) or
    its own ``xs`` (T, pairs, n_inputs), from a fresh state: outputs (T, pairs, max outputs)
    (a genome of fewer outputs leaves its later columns 0)."""
    pairs = flat_weights(packed, weights_list)
    x = np.asarray(xs, dtype=np.float64)
    if x.ndim == 2:
        x = np.broadcast_to(x[:, None, :], (x.shape[0], len(pairs[0]), x.shape[1]))
    return run_pairs(packed, pairs, x)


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
