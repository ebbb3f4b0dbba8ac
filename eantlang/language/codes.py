"""The problem codes of the contract, one record each: code, check, help, fix.

``docs/language.md`` ("Problems") is the table of the codes; :data:`RECORDS` is that table as
code, in its order.  Each :class:`Code` holds

- ``code`` and ``summary`` (the table's *problem* column);
- ``check``: the validator's rule, which reports the code's problems of a genome
  (:func:`eantlang.language.validate.problems` runs every record's check; ``syntax`` has none: the
  parser reports it; ``forward-depth`` is checked with ``unknown-source``, one jumper at a
  time);
- ``help``: the sentence that says how to fix one problem (the diagnostics' help line, from
  :mod:`eantlang.language.hints`' helpers; None where there is none to give);
- ``fix``: what the quick fix that the help suggests replaces (:data:`FIXES`; None: no fix),
  and ``span``: what the diagnostic underlines when the problem is a header's (``"line"``:
  the header and its value) rather than a gene's (the word);

so that a new code is one record here (and its row in the docs' table), read by the
validator, the diagnostics (:mod:`eantlang.language.diagnostics`: ``eant check``, its JSON) and the
language server (:mod:`eantlang.lsp`, which shows the diagnostics and their fixes).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from ..errors import Problem
from ..model import ACTIVATIONS, ForwardJumper, Genome, Input, Neuron, RecurrentJumper
from .hints import did_you_mean, orphan_help, respell

__all__ = ["AT_ONE_PLACE", "CODES", "FIXES", "RECORDS", "Code", "Found", "problems_of", "record"]

_KNOWN = frozenset(ACTIVATIONS)

#: What a quick fix replaces: ``activation`` the activation name (of a neuron, or the
#: ``activation`` header's value), ``gene`` the gene without its weight, ``neuron`` the same
#: where the gene is a neuron, ``jumper`` the jumper (the first word of the help's code).
FIXES: tuple[str, ...] = ("activation", "gene", "neuron", "jumper")


class Found:
    """The problems found so far in one genome, and what the checks share: the genome, its
    structure, its genes, its name as the messages say it."""

    def __init__(self, genome: Genome) -> None:
        self.genome = genome
        self.genes = genome.genes
        self.structure = genome.structure
        source = genome.source
        self.source = source
        self.file = source.file if source is not None else None
        self.has_pos = source is not None and len(source.lines) == len(self.genes)
        self.what = f"genome {genome.name!r}" if genome.name else "the genome"
        self.items: list[tuple[int, int, Problem]] = []  # (gene index or -1, order, problem)

    def at_gene(self, code: str, index: int, message: str) -> None:
        src = self.source
        line, column = (src.lines[index], src.columns[index]) if self.has_pos else (None, None)  # type: ignore[union-attr]
        problem = Problem(code, message, index, line, column, self.file)
        self.items.append((index, len(self.items), problem))

    def at_genome(self, code: str, message: str, header: str | None = None) -> None:
        src = self.source
        where = src.header(header) if (src is not None and header) else None
        if where is None and src is not None:
            where = (src.line, src.column)
        line, column = where if where is not None else (None, None)
        problem = Problem(code, message, None, line, column, self.file)
        self.items.append((-1, len(self.items), problem))


@dataclass(frozen=True, slots=True)
class Code:
    """One problem code: see the module docstring."""

    code: str
    summary: str
    check: Callable[[Found], None] | None = None
    help: Callable[[Problem, Genome], str | None] | None = field(default=None, repr=False)
    fix: str | None = None
    span: str = "word"


def _gene(problem: Problem, genome: Genome):
    i = problem.index
    return genome.genes[i] if i is not None and 0 <= i < len(genome.genes) else None


# -- the checks and helps, code by code ------------------------------------------------------


def _check_empty(f: Found) -> None:
    if not f.genes:
        f.at_genome("empty", f"{f.what} has no genes")


def _help_empty(problem: Problem, genome: Genome) -> str:
    return "a genome needs at least one neuron with its inputs, e.g. `N0/1 Ix`"


def _check_arity(f: Found) -> None:
    for i, gene in enumerate(f.genes):
        if type(gene) is Neuron and gene.arity < 1:
            f.at_gene(
                "arity", i, f"neuron N{gene.id} has arity {gene.arity}; it must be at least 1"
            )


def _help_arity(problem: Problem, genome: Genome) -> str | None:
    gene = _gene(problem, genome)
    if type(gene) is not Neuron:
        return None
    return f"a neuron has at least one input: `{respell(gene, 1)}` reads the gene after it"


def _check_duplicate_id(f: Found) -> None:
    first_id: dict[int, int] = {}
    for i, gene in enumerate(f.genes):
        if type(gene) is not Neuron:
            continue
        if gene.id in first_id:
            j = first_id[gene.id]
            other = f.genome.position(j)
            where = (
                f" (first at {other[0]}:{other[1]})"
                if other[0] is not None
                else f" (first at gene {j})"
            )
            f.at_gene("duplicate-id", i, f"neuron id {gene.id} is used twice{where}")
        else:
            first_id[gene.id] = i


def _help_duplicate_id(problem: Problem, genome: Genome) -> str | None:
    gene = _gene(problem, genome)
    if type(gene) is not Neuron:
        return None
    free = max(genome.structure.neurons, default=-1) + 1
    return f"give this neuron an unused id, e.g. `N{free}/{gene.arity}`"


def _check_orphan(f: Found) -> None:
    for i in f.structure.orphans:
        f.at_gene(
            "orphan",
            i,
            f"{f.genes[i].signature} stands outside every sub-network; the genome must be a "
            "sequence of sub-networks, each starting with a neuron",
        )


def _help_orphan(problem: Problem, genome: Genome) -> str | None:
    return None if problem.index is None else orphan_help(genome, problem.index)


def _check_incomplete(f: Found) -> None:
    s = f.structure
    for i in s.incomplete:
        gene = f.genes[i]
        have = len(s.children[i])
        f.at_gene(
            "incomplete",
            i,
            f"the genome ends before neuron N{gene.id} has all its inputs "  # type: ignore[union-attr]
            f"({have} of {gene.arity})",  # type: ignore[union-attr]
        )


def _help_incomplete(problem: Problem, genome: Genome) -> str | None:
    gene, i, s = _gene(problem, genome), problem.index, genome.structure
    if type(gene) is not Neuron:
        return None
    have = len(s.children[i])
    if have and i == max(s.incomplete):
        return (
            f"{gene.signature} gets {have} input{'s' * (have != 1)} before the genome ends: "
            f"write `{respell(gene, have)}`, or add the missing "
            f"input{'s' * (gene.arity - have > 1)}"
        )
    return None


def _check_outputs(f: Found) -> None:
    genome, s = f.genome, f.structure
    if genome.outputs is not None and genome.outputs != len(s.outputs):
        f.at_genome(
            "outputs",
            f"{f.what} declares {genome.outputs} output{'s' * (genome.outputs != 1)} but has "
            f"{len(s.outputs)} output neuron{'s' * (len(s.outputs) != 1)}",
            "outputs",
        )


def _check_jumpers(f: Found) -> None:
    """``unknown-source`` and ``forward-depth``: a jumper's source, one gene at a time."""
    s, genes = f.structure, f.genes
    for i, gene in enumerate(genes):
        kind = type(gene)
        if kind is not ForwardJumper and kind is not RecurrentJumper:
            continue
        src = s.neurons.get(gene.source)
        if src is None:
            f.at_gene(
                "unknown-source",
                i,
                f"{gene.signature} reads neuron {gene.source}, which the genome does not have",
            )
        elif kind is ForwardJumper:
            p = s.parent[i]
            if p is not None and s.depth[src] <= s.depth[p]:  # type: ignore[operator]
                f.at_gene(
                    "forward-depth",
                    i,
                    f"JF{gene.source} feeds N{genes[p].id} at depth {s.depth[p]} from "  # type: ignore[union-attr]
                    f"N{gene.source} at depth {s.depth[src]}; a forward jumper's source must "
                    "lie deeper than the neuron it feeds",
                )


def _help_unknown_source(problem: Problem, genome: Genome) -> str | None:
    gene, s = _gene(problem, genome), genome.structure
    if type(gene) not in (ForwardJumper, RecurrentJumper):
        return None
    kind = "JF" if type(gene) is ForwardJumper else "JR"
    ids = [str(k) for k in s.neurons]
    # Ids are short: two swapped digits (31 for 13) score only 0.5.
    hint = did_you_mean(str(gene.source), ids, lambda c: f"`{kind}{c}` (reads N{c})", cutoff=0.5)
    known = ", ".join(f"N{k}" for k in s.neurons) or "none"
    return hint or f"the genome's neurons are {known}"


def _help_forward_depth(problem: Problem, genome: Genome) -> str | None:
    gene = _gene(problem, genome)
    if type(gene) is not ForwardJumper:
        return None
    return (
        f"a forward jumper reads a deeper neuron; to read N{gene.source} from here, use a "
        f"recurrent jumper `JR{gene.source}` (its previous step's output)"
    )


def _check_unknown_input(f: Found) -> None:
    declared = frozenset(f.genome.inputs)
    for i, gene in enumerate(f.genes):
        if type(gene) is Input and gene.name not in declared:
            f.at_gene(
                "unknown-input",
                i,
                f"input {gene.name!r} is not among the declared inputs ("
                + (" ".join(f.genome.inputs) or "none")
                + ")",
            )


def _help_unknown_input(problem: Problem, genome: Genome) -> str | None:
    gene = _gene(problem, genome)
    if type(gene) is not Input:
        return None
    hint = did_you_mean(gene.name, genome.inputs, lambda c: f"`I{c}`")
    declare = f"add `{gene.name}` to the block's `inputs` header"
    return f"{hint} (or {declare})" if hint else declare


def _check_default_activation(f: Found) -> None:
    if f.genome.activation not in _KNOWN:
        f.at_genome(
            "unknown-activation",
            f"unknown default activation {f.genome.activation!r}; expected one of "
            + ", ".join(ACTIVATIONS),
            "activation",
        )


def _check_activations(f: Found) -> None:
    for i, gene in enumerate(f.genes):
        if type(gene) is Neuron and gene.activation is not None and gene.activation not in _KNOWN:
            f.at_gene(
                "unknown-activation",
                i,
                f"unknown activation {gene.activation!r} of N{gene.id}; expected one of "
                + ", ".join(ACTIVATIONS),
            )


def _help_unknown_activation(problem: Problem, genome: Genome) -> str:
    gene = _gene(problem, genome)
    name = gene.activation if type(gene) is Neuron else genome.activation
    hint = did_you_mean(str(name), ACTIVATIONS)
    return hint or "the activations are " + ", ".join(ACTIVATIONS)


def _check_non_finite(f: Found) -> None:
    for i, gene in enumerate(f.genes):
        if not math.isfinite(gene.weight):
            f.at_gene(
                "non-finite",
                i,
                f"{gene.signature} has a weight that is not finite: {gene.weight!r}",
            )


def _help_non_finite(problem: Problem, genome: Genome) -> str:
    return "weights are finite decimal numbers; this one reads as infinity or NaN"


def _check_unknown_activation(f: Found) -> None:
    _check_default_activation(f)
    _check_activations(f)


#: Every code, in the order of the contract's table (``docs/language.md``, "Problems").
RECORDS: tuple[Code, ...] = (
    Code("empty", "no genes", _check_empty, _help_empty),
    Code("arity", "a neuron with arity < 1", _check_arity, _help_arity),
    Code("duplicate-id", "two neurons with the same id", _check_duplicate_id, _help_duplicate_id),
    Code("orphan", "a top-level gene that is not a neuron", _check_orphan, _help_orphan),
    Code(
        "incomplete",
        "the genome ends before a neuron has all its inputs",
        _check_incomplete,
        _help_incomplete,
        fix="neuron",
    ),
    Code(
        "outputs",
        "the `outputs` header differs from the number of output neurons",
        _check_outputs,
        None,  # the help names the neuron to blame: hints.outputs_culprit, which moves the span
        fix="neuron",
        span="line",
    ),
    Code(
        "unknown-source",
        "a jumper whose id is no neuron of the genome",
        _check_jumpers,
        _help_unknown_source,
        fix="jumper",
    ),
    Code(
        "forward-depth",
        "a forward jumper whose source is not deeper than the neuron it feeds",
        None,  # checked with unknown-source, one jumper at a time
        _help_forward_depth,
    ),
    Code(
        "unknown-input",
        "an input not in the block's `inputs` header",
        _check_unknown_input,
        _help_unknown_input,
        fix="gene",
    ),
    Code(
        "unknown-activation",
        "an activation name not in the list",
        _check_unknown_activation,
        _help_unknown_activation,
        fix="activation",
        span="line",
    ),
    Code("non-finite", "a weight that is NaN or infinite", _check_non_finite, _help_non_finite),
    Code("syntax", "the text does not follow the grammar"),  # the parser's
    # eantlang's own, beyond the contract's table: the parser's too.
    Code(
        "too-long",
        "an id, arity, jumper target or `outputs` of more than 4,300 digits",
    ),
)

#: Every problem code, in the order of the contract's table (and eantlang's own after it).
CODES: tuple[str, ...] = tuple(r.code for r in RECORDS)

_BY_CODE = {r.code: r for r in RECORDS}

#: The order of problems at one place (one gene, or one header of a genome), as the
#: validator reports them; problems at different places go in source order.
AT_ONE_PLACE: tuple[str, ...] = (
    "empty",
    "non-finite",
    "arity",
    "duplicate-id",
    "unknown-activation",
    "unknown-input",
    "unknown-source",
    "forward-depth",
    "orphan",
    "incomplete",
    "outputs",
)


def problems_of(genome: Genome) -> list[Problem]:
    """Every problem of ``genome``: each record's check, the problems in source order (by
    line and column when the genome was read from text, else by gene; genome-wide problems
    first), problems at one place in :data:`AT_ONE_PLACE`'s order."""
    found = Found(genome)
    for r in RECORDS:
        if r.check is not None:
            r.check(found)
    rank = {code: k for k, code in enumerate(AT_ONE_PLACE)}
    found.items.sort(
        key=lambda it: (it[2].line or 0, it[2].column or 0, it[0], rank[it[2].code], it[1])
    )
    return [p for _, _, p in found.items]


def record(code: str) -> Code:
    """The record of ``code`` (KeyError for a code that is none of the contract's)."""
    return _BY_CODE[code]
