"""Hover texts: what the language server says about a gene or a header under the cursor.

The gene's place in the integer-sum structure of the seed paper (section 2, figure 5: value
``1 - arity``, running sum, depth, the neuron it feeds), the neuron a jumper reads and, for
small valid genomes, each neuron's output on zero inputs.  Markdown, for a text that parses.
"""

from __future__ import annotations

from ..errors import EantError
from ..language.highlight import Token
from ..model import ACTIVATIONS, Bias, ForwardJumper, Genome, Input, Neuron, RecurrentJumper

__all__ = ["CHEAP_GENES", "describe", "describe_header", "where", "zero_outputs"]

#: Genomes longer than this get no zero-input values in hovers (kept cheap while typing).
CHEAP_GENES = 5000

_KIND = {
    Neuron: "neuron",
    Input: "input",
    Bias: "bias",
    ForwardJumper: "forward jumper",
    RecurrentJumper: "recurrent jumper",
}


def where(genome: Genome, index: int) -> str:
    """``line L, column C`` of gene ``index`` (``gene I`` for a genome without positions)."""
    line, col = genome.position(index)
    return f"line {line}, column {col}" if line is not None else f"gene {index}"


def describe_header(genome: Genome | None, tok: Token) -> str | None:
    """Markdown about a header keyword or value: what ``genome`` (the block's parse, None
    when it does not parse) has against it."""
    if tok.kind == "activation-name" or (tok.kind == "keyword" and tok.text == "activation"):
        return "activations: " + ", ".join(f"`{a}`" for a in ACTIVATIONS)
    if genome is None:
        return None
    if tok.kind == "count" or (tok.kind == "keyword" and tok.text == "outputs"):
        s = genome.structure
        names = ", ".join(f"`N{genome.genes[o].id}` ({where(genome, o)})" for o in s.outputs[:8])
        more = ", ..." if len(s.outputs) > 8 else ""
        return f"the genome has {len(s.outputs)} output neuron{'s' * (len(s.outputs) != 1)}" + (
            f": {names}{more}" if names else ""
        )
    if tok.kind == "declared" or (tok.kind == "keyword" and tok.text == "inputs"):
        rows = [f"{k}: `{name}`" for k, name in enumerate(genome.inputs)]
        return "network inputs, in the order values are fed: " + ", ".join(rows)
    return None


def describe(genome: Genome, i: int, zero: dict[int, float] | None = None) -> str:
    """Markdown about gene ``i`` of ``genome``; ``zero``: each neuron's output on zero
    inputs by id (:func:`zero_outputs`), when known."""
    genes, s = genome.genes, genome.structure
    gene = genes[i]
    running = sum(g.value for g in genes[: i + 1])
    depth = s.depth[i]
    parent = s.parent[i]
    head = f"**{_KIND[type(gene)]}** `{_spell(gene)}`"
    facts = [
        f"value {_signed(gene.value)}",
        f"running sum {_signed(running)}",
        f"depth {depth}" if depth is not None else "outside every sub-network",
    ]
    lines = [head, " · ".join(facts)]
    if parent is not None:
        p = genes[parent]
        k = s.children[parent].index(i) + 1
        lines.append(f"input {k} of {p.arity} of `N{p.id}` ({where(genome, parent)})")
    elif type(gene) is Neuron and i in s.outputs:
        lines.append(f"output {s.outputs.index(i)} of the network")
    if type(gene) is Neuron:
        act = genome.activation_of(i)
        end = s.end[i]
        size = end - i
        first, last = genome.position(i)[0], genome.position(end - 1)[0]
        span = f"lines {first}–{last}" if first != last else f"line {first}"
        lines.append(
            f"activation `{act}` · weight {gene.weight!r} · sub-genome of {size} "
            f"gene{'s' * (size != 1)} ({span})"
        )
        if zero is not None and gene.id in zero:
            lines.append(f"on zero inputs (first step): o = {zero[gene.id]:.6g}")
    elif type(gene) in (ForwardJumper, RecurrentJumper):
        src = s.neurons.get(gene.source)
        if src is None:
            lines.append(f"reads N{gene.source}, which the genome does not have")
        else:
            when = "this step's" if type(gene) is ForwardJumper else "the previous step's"
            lines.append(
                f"reads {when} output of `N{gene.source}` ({where(genome, src)}, "
                f"depth {s.depth[src]})"
            )
    elif type(gene) is Input and gene.name in genome.inputs:
        lines.append(f"network input {genome.inputs.index(gene.name)} of {len(genome.inputs)}")
    lines.append(f"weight {gene.weight!r}" if type(gene) is not Neuron else "")
    return "\n\n".join(x for x in lines if x)


def zero_outputs(genome: Genome) -> dict[int, float] | None:
    """Each neuron's output ``o`` (by id) at the first step with every input 0, for valid
    genomes of at most :data:`CHEAP_GENES` genes (else None)."""
    if len(genome.genes) > CHEAP_GENES or not genome.is_valid:
        return None
    try:
        return _zero_step(genome)
    except (EantError, ValueError, OverflowError):  # pragma: no cover - defensive
        return None


def _spell(gene: object) -> str:
    from ..language.printer import gene_text

    try:
        return gene_text(gene)  # type: ignore[arg-type]
    except EantError:  # a weight no text can spell (1e999 reads as infinity)
        return repr(gene)


def _signed(v: int) -> str:
    return f"−{-v}" if v < 0 else str(v)


def _zero_step(genome: Genome) -> dict[int, float]:
    """Every neuron's ``o`` at the first time step with all inputs 0 (recurrent state 0):
    the evaluation plan (:class:`eantlang.evaluation.plan.Plan`) summed with the inputs and
    the previous step's outputs 0."""
    from ..evaluation.activations import activation_function
    from ..evaluation.plan import Plan

    plan = Plan(genome)
    genes = genome.genes
    o: dict[int, float] = {}  # gene index -> o
    for i in plan.order:  # deepest first: every neuron read this step is computed before
        total = 0.0
        for kind, operand, c in plan.terms[i]:
            if kind == "v":  # a neuron or a forward jumper to one
                total += o[operand] * genes[c].weight
            elif kind == "b":
                total += genes[c].weight
            # "x" and "r": an input and the previous step's output, both 0
        o[i] = activation_function(plan.activation[i])(total)
    return {genes[i].id: v for i, v in o.items()}
