"""Straight-line Python for one step of one network, generated from its :class:`~.plan.Plan`.

The one-row path of :class:`~eantlang.evaluation.Network` (seed paper, section 2: one time
step of the network; semantics: ``docs/language.md``, "Evaluation").  The
source is built from integers and ``repr`` of finite floats only — never from text of the
genome's file — and compiled with no builtins, so evaluating a file never runs code from
it.  It sums a neuron's terms from left to right and uses the reference's formulas
(:attr:`.activations.Activation.inline`) and :mod:`.fpmath`'s functions: the same bits as
:func:`~eantlang.evaluation.evaluate_reference`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

from ..errors import WeightsError
from . import fpmath
from .activations import ACTIVATION_TABLE
from .plan import Plan, dependency_order, last_reads

__all__ = ["compile_step", "step_source"]

# Generated sums are split into statements of at most this many terms: CPython's compiler
# recurses over nested binary operators, so one sum of 100,000 terms would overflow it.
_CHUNK = 64


def step_source(plan: Plan, weights: Sequence[float], n_inputs: int) -> str:
    """Straight-line Python for one step of one network: ``_step(x, r) -> (outputs, r)``.

    Built from integers and ``repr`` of finite floats only.  Neuron values live in
    variables ``v<k>`` that are reused once a value has been read for the last time, so a
    genome of 100,000 genes needs only as many variables as values alive at once.
    """
    order = dependency_order(plan)
    last = last_reads(plan, order)  # outputs and recurrent sources: after the last neuron
    register: dict[int, int] = {}
    free: list[int] = []
    count = 0

    def term(kind: str, operand: int, gene: int) -> str:
        w = weights[gene]
        if kind == "b":
            return repr(w)
        value = f"v{register[operand]}" if kind == "v" else f"{kind}{operand}"
        return value if w == 1.0 else f"{value}*{w!r}"

    lines = ["def _step(x, r):"]
    if n_inputs:
        lines.append("    " + ", ".join(f"x{k}" for k in range(n_inputs)) + ", = x")
    if plan.recurrent:
        lines.append("    " + ", ".join(f"r{k}" for k in range(len(plan.recurrent))) + ", = r")
    for pos, i in enumerate(order):
        parts = [term(*t) for t in plan.terms[i]]
        # The operands are still alive here, so the free list cannot hand out theirs.
        if free:
            reg = free.pop()
        else:
            reg, count = count, count + 1
        register[i] = reg
        v = f"v{reg}"
        for start in range(0, len(parts), _CHUNK):
            chunk = " + ".join(parts[start : start + _CHUNK])
            lines.append(f"    {v} = {chunk}" if start == 0 else f"    {v} = {v} + {chunk}")
        inline = ACTIVATION_TABLE[plan.activation[i]].inline
        if inline is not None:
            lines.append(f"    {v} = {inline.format(v=v)}")
        for op in dict.fromkeys(op for kind, op, _ in plan.terms[i] if kind == "v"):
            if last[op] == pos:
                free.append(register[op])
    outs = []
    for i in plan.outputs:
        w = weights[i]
        v = f"v{register[i]}"
        outs.append(v if w == 1.0 else f"{v}*{w!r}")
    state = "".join(f"v{register[i]}, " for i in plan.recurrent)
    lines.append(f"    return [{', '.join(outs)}], ({state})")
    return "\n".join(lines) + "\n"


def compile_step(plan: Plan, weights: Sequence[float], n_inputs: int) -> Callable[..., Any]:
    """The function ``_step(x, r) -> (outputs, r)`` of :func:`step_source`, compiled."""
    for w in weights:
        # Validation guarantees this; the generated source relies on it.
        if type(w) is not float or not math.isfinite(w):  # pragma: no cover
            raise WeightsError(f"a weight is not a finite float: {w!r}")
    source = step_source(plan, weights, n_inputs)
    namespace: dict[str, Any] = {
        "_sigmoid": fpmath.sigmoid,
        "_tanh": fpmath.tanh,
        "_gauss": fpmath.gauss,
    }
    namespace["__builtins__"] = {}
    exec(compile(source, "<eantlang network>", "exec"), namespace)
    return namespace["_step"]
