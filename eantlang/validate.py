"""The validator: every problem of a genome, with the stable codes of the contract.

The rules are those of ``docs/language.md`` ("Problems"): the integer-sum
rule of the seed paper (figure 5) read as a structure (no orphans, no neuron left
incomplete), unique neuron ids, jumpers whose source exists, forward jumpers only from a
deeper neuron (so forward connections never form a loop; CGE paper, section 2.1.3), known
inputs and activations, finite weights.  :func:`problems` collects them all;
:func:`validate` raises one :class:`GenomeValidationError` that holds the list.
"""

from __future__ import annotations

import math

from .errors import GenomeValidationError, Problem
from .model import (
    ACTIVATIONS,
    ForwardJumper,
    Genome,
    Input,
    Neuron,
    RecurrentJumper,
    install_hook,
)

__all__ = ["CODES", "problems", "validate"]

#: Every problem code, in the order of the contract's table.
CODES: tuple[str, ...] = (
    "empty",
    "arity",
    "duplicate-id",
    "orphan",
    "incomplete",
    "outputs",
    "unknown-source",
    "forward-depth",
    "unknown-input",
    "unknown-activation",
    "non-finite",
    "syntax",
)

_KNOWN = frozenset(ACTIVATIONS)


def problems(genome: Genome) -> list[Problem]:
    """Every problem of ``genome``, in gene order (genome-wide problems first).

    Works the same for genomes read from text (problems carry file, line and column) and
    genomes built in code (problems carry the gene index).
    """
    if not isinstance(genome, Genome):
        raise TypeError(f"problems: expected a Genome but got genome={genome!r:.60}")
    genes = genome.genes
    source = genome.source
    file = source.file if source is not None else None
    has_pos = source is not None and len(source.lines) == len(genes)
    found: list[tuple[int, int, Problem]] = []  # (gene index or -1, order, problem)

    def at_gene(code: str, index: int, message: str) -> None:
        line, column = (source.lines[index], source.columns[index]) if has_pos else (None, None)
        found.append((index, len(found), Problem(code, message, index, line, column, file)))

    def at_genome(code: str, message: str, header: str | None = None) -> None:
        where = source.header(header) if (source is not None and header) else None
        if where is None and source is not None:
            where = (source.line, source.column)
        line, column = where if where is not None else (None, None)
        found.append((-1, len(found), Problem(code, message, None, line, column, file)))

    what = f"genome {genome.name!r}" if genome.name else "the genome"
    if not genes:
        at_genome("empty", f"{what} has no genes")
    if genome.activation not in _KNOWN:
        at_genome(
            "unknown-activation",
            f"unknown default activation {genome.activation!r}; expected one of "
            + ", ".join(ACTIVATIONS),
            "activation",
        )

    s = genome.structure
    declared = frozenset(genome.inputs)
    first_id: dict[int, int] = {}
    for i, gene in enumerate(genes):
        kind = type(gene)
        if not math.isfinite(gene.weight):
            at_gene(
                "non-finite",
                i,
                f"{gene.signature} has a weight that is not finite: {gene.weight!r}",
            )
        if kind is Neuron:
            if gene.arity < 1:
                at_gene(
                    "arity", i, f"neuron N{gene.id} has arity {gene.arity}; it must be at least 1"
                )
            if gene.id in first_id:
                j = first_id[gene.id]
                other = genome.position(j)
                where = (
                    f" (first at {other[0]}:{other[1]})"
                    if other[0] is not None
                    else f" (first at gene {j})"
                )
                at_gene("duplicate-id", i, f"neuron id {gene.id} is used twice{where}")
            else:
                first_id[gene.id] = i
            if gene.activation is not None and gene.activation not in _KNOWN:
                at_gene(
                    "unknown-activation",
                    i,
                    f"unknown activation {gene.activation!r} of N{gene.id}; expected one of "
                    + ", ".join(ACTIVATIONS),
                )
        elif kind is Input:
            if gene.name not in declared:
                at_gene(
                    "unknown-input",
                    i,
                    f"input {gene.name!r} is not among the declared inputs ("
                    + (" ".join(genome.inputs) or "none")
                    + ")",
                )
        elif kind is ForwardJumper or kind is RecurrentJumper:
            src = s.neurons.get(gene.source)
            if src is None:
                at_gene(
                    "unknown-source",
                    i,
                    f"{gene.signature} reads neuron {gene.source}, which the genome does not have",
                )
            elif kind is ForwardJumper:
                p = s.parent[i]
                if p is not None and s.depth[src] <= s.depth[p]:  # type: ignore[operator]
                    at_gene(
                        "forward-depth",
                        i,
                        f"JF{gene.source} feeds N{genes[p].id} at depth {s.depth[p]} from "  # type: ignore[union-attr]
                        f"N{gene.source} at depth {s.depth[src]}; a forward jumper's source must "
                        "lie deeper than the neuron it feeds",
                    )
    for i in s.orphans:
        at_gene(
            "orphan",
            i,
            f"{genes[i].signature} stands outside every sub-network; the genome must be a sequence "
            "of sub-networks, each starting with a neuron",
        )
    for i in s.incomplete:
        gene = genes[i]
        have = len(s.children[i])
        at_gene(
            "incomplete",
            i,
            f"the genome ends before neuron N{gene.id} has all its inputs "  # type: ignore[union-attr]
            f"({have} of {gene.arity})",  # type: ignore[union-attr]
        )
    if genome.outputs is not None and genome.outputs != len(s.outputs):
        at_genome(
            "outputs",
            f"{what} declares {genome.outputs} output{'s' * (genome.outputs != 1)} but has "
            f"{len(s.outputs)} output neuron{'s' * (len(s.outputs) != 1)}",
            "outputs",
        )
    # Source order: by line and column when the genome was read from text, else by gene.
    found.sort(key=lambda it: (it[2].line or 0, it[2].column or 0, it[0], it[1]))
    return [p for _, _, p in found]


def validate(genome: Genome) -> Genome:
    """Return ``genome`` if it is valid; raise :class:`GenomeValidationError` otherwise."""
    found = problems(genome)
    if found:
        raise GenomeValidationError(found, genome.name)
    return genome


install_hook("problems", problems)  # Genome.is_valid
