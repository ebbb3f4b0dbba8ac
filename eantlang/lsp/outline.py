"""The outline of a genome text: each genome, its output neurons and their neurons, nested.

Built from the parse (:mod:`eantlang.lsp.analysis` only asks for it when the text parses);
the spans are those of the text: a genome from ``genome`` to its closing brace (or from its
first gene to its last), a neuron from its head to the end of its sub-genome.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ..language.diagnostics import word_end
from ..model import Genome, Neuron
from .words import Span

__all__ = ["Symbol", "symbols"]


@dataclass(slots=True)
class Symbol:
    """An outline entry: a genome or a neuron, with the span it covers, the span of its
    name and its children."""

    name: str
    kind: str  # "genome" or "neuron"
    detail: str
    span: Span
    selection: Span
    children: list[Symbol] = field(default_factory=list)


def symbols(genomes: Sequence[Genome], lines: list[str]) -> list[Symbol]:
    """The outline of ``genomes`` read from the text of ``lines``."""
    out: list[Symbol] = []
    for g, genome in enumerate(genomes):
        src = genome.source
        if src is None or len(src.lines) != len(genome.genes):
            continue
        genes, s = genome.genes, genome.structure

        def gene_span(i: int, genome: Genome = genome) -> Span:
            return _gene_span(genome, lines, i)

        def extent(i: int, genome: Genome = genome) -> Span:
            return _extent(genome, lines, i)

        name = genome.name if genome.name is not None else f"(genome {g + 1})"
        first = Span(src.line, src.column, src.column + 1)
        if src.end_line is not None:  # a block: from `genome` to its closing brace
            whole = Span(src.line, src.column, (src.end_column or 1) + 1, src.end_line)
            first = Span(src.line, src.column, src.column + len("genome"))
        elif genes:
            last = extent(len(genes) - 1)
            whole = Span(src.line, src.column, last.end_col, last.last_line)
            first = gene_span(0)
        else:
            whole = first
        top = Symbol(
            name,
            "genome",
            f"{len(s.outputs)} output{'s' * (len(s.outputs) != 1)}, {len(genes)} genes",
            whole,
            first,
        )
        made: dict[int, Symbol] = {}
        for i, gene in enumerate(genes):
            if type(gene) is not Neuron:
                continue
            sym = Symbol(
                f"N{gene.id}",
                "neuron",
                f"/{gene.arity} {genome.activation_of(i)}",
                extent(i),
                gene_span(i),
            )
            made[i] = sym
            p = s.parent[i]
            (made[p].children if p is not None and p in made else top.children).append(sym)
        out.append(top)
    return out


def _gene_span(genome: Genome, lines: list[str], i: int) -> Span:
    line, col = genome.source.lines[i], genome.source.columns[i]  # type: ignore[union-attr]
    return Span(line, col, word_end(lines, line, col))


def _extent(genome: Genome, lines: list[str], i: int) -> Span:
    """From neuron ``i`` to the end of its sub-genome."""
    a = _gene_span(genome, lines, i)
    b = _gene_span(genome, lines, genome.structure.end[i] - 1)
    return Span(a.line, a.col, b.end_col, b.line)
