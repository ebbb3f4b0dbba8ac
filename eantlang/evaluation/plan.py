"""The evaluation plan of a valid genome: its neurons in evaluation order, with their terms.

Every value flows from a deeper neuron to a shallower one (children lie one level deeper,
forward jumpers come from deeper neurons by the ``forward-depth`` rule of
``docs/language.md``), so in an order where each neuron follows what it reads,
a forward jumper is a read of a value already computed in the same step (seed paper,
section 2: re-evaluating the jumper's sub-genome gives the same value).  One step then costs
time linear in the genome's length.  Both fast paths, the generated straight-line code
(:mod:`.codegen`) and the numpy plan (:mod:`.vectorised`), are built from one :class:`Plan`.
"""

from __future__ import annotations

from ..model import Bias, ForwardJumper, Genome, Input, Neuron, RecurrentJumper

__all__ = ["Plan", "dependency_order", "last_reads"]


class Plan:
    """The topology of a valid genome in evaluation order (shared by both fast paths).

    ``order`` lists the neurons' gene indices by decreasing depth (gene order within a
    depth).  Each term of a neuron is ``(kind, operand, gene index)``, kind one of ``"x"``
    (operand: input position), ``"b"``, ``"v"`` (operand: gene index of a neuron computed
    this step) and ``"r"`` (operand: position among the recurrent sources).  A neuron's terms
    are in gene order: its sum is taken from left to right, as the stack machine pops them.
    """

    def __init__(self, genome: Genome) -> None:
        genes = genome.genes
        s = genome.structure
        position = {name: k for k, name in enumerate(genome.inputs)}
        neurons = list(s.neurons.values())
        neurons.sort()
        depth = s.depth
        self.order: list[int] = sorted(neurons, key=lambda i: -depth[i])  # type: ignore[operator]
        self.depth = depth
        rec: dict[int, int] = {}  # gene index of a recurrent source -> its position

        # One rule per gene class: the term that a child gene c of a neuron contributes.
        def input_term(g: Input, c: int) -> tuple[str, int, int]:
            return ("x", position[g.name], c)

        def bias_term(g: Bias, c: int) -> tuple[str, int, int]:
            return ("b", 0, c)

        def neuron_term(g: Neuron, c: int) -> tuple[str, int, int]:
            return ("v", c, c)

        def forward_term(g: ForwardJumper, c: int) -> tuple[str, int, int]:
            return ("v", s.neurons[g.source], c)

        def recurrent_term(g: RecurrentJumper, c: int) -> tuple[str, int, int]:
            src = s.neurons[g.source]
            return ("r", rec.setdefault(src, len(rec)), c)

        term_of = {
            Input: input_term,
            Bias: bias_term,
            Neuron: neuron_term,
            ForwardJumper: forward_term,
            RecurrentJumper: recurrent_term,
        }
        self.terms: dict[int, list[tuple[str, int, int]]] = {
            i: [term_of[type(genes[c])](genes[c], c) for c in s.children[i]]  # type: ignore[operator]
            for i in neurons
        }
        self.recurrent: list[int] = sorted(rec, key=rec.__getitem__)
        self.outputs: tuple[int, ...] = s.outputs
        self.activation = {i: genome.activation_of(i) for i in neurons}


def dependency_order(plan: Plan) -> list[int]:
    """The neurons in an order where each comes after every neuron it reads this step.

    A depth-first post-order from the outputs (children and forward-jumper sources first):
    like the stack machine, it consumes a value soon after computing it, so few values are
    alive at once.  Iterative, so any depth is fine.
    """
    deps = {i: [op for kind, op, _ in ts if kind == "v"] for i, ts in plan.terms.items()}
    done: set[int] = set()
    order: list[int] = []
    for root in plan.outputs:
        stack = [(root, 0)]
        while stack:
            node, k = stack[-1]
            ds = deps[node]
            while k < len(ds) and ds[k] in done:
                k += 1
            if k < len(ds):
                stack[-1] = (node, k + 1)
                stack.append((ds[k], 0))
            else:
                stack.pop()
                if node not in done:
                    done.add(node)
                    order.append(node)
    return order


def last_reads(plan: Plan, order: list[int]) -> dict[int, int]:
    """For each neuron value read this step, the position in ``order`` of the last neuron
    that reads it; the outputs and the recurrent sources are read after the last neuron
    (position ``len(order)``).  Straight-line code frees a value's register there."""
    last: dict[int, int] = {}
    for pos, i in enumerate(order):
        for kind, op, _ in plan.terms[i]:
            if kind == "v":
                last[op] = pos
    for i in (*plan.outputs, *plan.recurrent):
        last[i] = len(order)
    return last
