"""The reference evaluator: the paper's stack machine, gene by gene.

Seed paper, section 2 (figures 2 and 5): a linear genome is a postfix program.  Read from
right to left, an input gene pushes its value times its weight, a neuron pops ``arity``
values, sums them, applies its activation and pushes its output times its own weight, a
recurrent jumper pushes the previous step's output of its source neuron, and a forward
jumper evaluates its source's sub-genome and pushes the result.  The semantics are those
of the "Evaluation" section of ``docs/language.md``.

It re-evaluates a forward jumper's sub-genome each time (which may take exponential time):
it is the readable oracle that every faster path (:class:`~eantlang.evaluation.Network`) is
tested against, not an evaluator for evolution.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..language.validate import validate
from ..model import Bias, ForwardJumper, Genome, Input, Neuron, RecurrentJumper
from .activations import ACTIVATION_TABLE
from .mapping import reference_rows

__all__ = ["evaluate_reference"]

# What the stack machine does with each kind of gene, by gene class.
_INPUT, _BIAS, _RECURRENT, _FORWARD, _NEURON = range(5)
_OPCODE: dict[type, int] = {
    Input: _INPUT,
    Bias: _BIAS,
    RecurrentJumper: _RECURRENT,
    ForwardJumper: _FORWARD,
    Neuron: _NEURON,
}


def evaluate_reference(genome: Genome, xs: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    """Evaluate ``genome`` on a sequence of input rows by the paper's stack machine.

    ``xs`` holds ``T`` time steps, each a sequence of input values in the order of
    ``genome.inputs`` (or a mapping from input names to values).  Returns an array of shape
    ``(T, n_outputs)``.  The recurrent state starts at 0 and is carried across the steps.

    Each step reads the genome from right to left (seed paper, section 2): an input pushes
    ``x * w``, a bias ``w``, a recurrent jumper ``o_prev(source) * w``; a forward jumper
    evaluates the sub-genome of its source neuron and pushes ``o(source) * w``; a neuron pops
    its ``arity`` inputs (leftmost first), sums them, applies its activation ``g`` and
    pushes ``g(sum) * w``.  At the end the stack holds the outputs, output 0 on top.

    The forward jumpers' sub-genomes are re-evaluated every time (nested, with an explicit
    stack of frames rather than recursion), so this can take time exponential in the number
    of jumpers: it is an oracle for tests, not for evolution.  Use
    :class:`~eantlang.evaluation.Network`.
    """
    validate(genome)
    rows = reference_rows(genome.inputs, xs)
    ops = [_OPCODE[type(g)] for g in genome.genes]
    act = [
        ACTIVATION_TABLE[genome.activation_of(i)].scalar if op == _NEURON else None
        for i, op in enumerate(ops)
    ]
    out = np.empty((len(rows), len(genome.structure.outputs)), dtype=np.float64)
    last: dict[int, float] = {}  # neuron id -> its output o at the previous step
    for t, x in enumerate(rows):
        outputs, last = _stack_pass(genome, ops, act, x, last)
        out[t] = outputs
    return out


def _stack_pass(
    genome: Genome,
    ops: list[int],
    act: list[Callable[[float], float] | None],
    x: dict[str, float],
    last: dict[int, float],
) -> tuple[list[float], dict[int, float]]:
    """One time step by the stack machine: the outputs and every neuron's ``o``."""
    genes = genome.genes
    s = genome.structure
    now: dict[int, float] = {}
    # A frame evaluates genes[lo:...] from right to left: [lo, next index, stack, weight].
    # The bottom frame is the whole genome; a forward jumper opens a frame over its source's
    # sub-genome whose result, o(source), the jumper's weight then scales.
    frames: list[list[Any]] = [[0, len(genes) - 1, [], None]]
    while True:
        frame = frames[-1]
        lo, i, stack, jumper_weight = frame
        if i < lo:
            break  # only the bottom frame ends this way
        gene = genes[i]
        op = ops[i]
        if op == _INPUT:
            stack.append(x[gene.name] * gene.weight)
        elif op == _BIAS:
            stack.append(gene.weight)
        elif op == _RECURRENT:
            stack.append(last.get(gene.source, 0.0) * gene.weight)
        elif op == _FORWARD:
            src = s.neurons[gene.source]
            frames.append([src, s.end[src] - 1, [], gene.weight])
            continue  # this gene is finished when the new frame returns its value
        else:  # a neuron: pop its inputs, leftmost (top of the stack) first
            total = stack.pop()
            for _ in range(gene.arity - 1):
                total += stack.pop()
            o = act[i](total)  # type: ignore[misc]
            if jumper_weight is not None and i == lo:
                frames.pop()
                caller = frames[-1]
                caller[2].append(o * jumper_weight)
                caller[1] -= 1
                continue
            if jumper_weight is None:
                now[gene.id] = o
            stack.append(o * gene.weight)
        frame[1] = i - 1
    return frames[0][2][::-1], now
