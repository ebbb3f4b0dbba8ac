"""Crossover of two genomes of one lineage (thesis p. 88; KI 2007; seed paper figure 4).

Genomes descended from one initial structure share the identity of their genes: neurons by
id, inputs by name, bias genes by kind, jumpers by kind and source.  The child holds the
union of both parents: each neuron reads what it reads in either parent, so its arity is
``n(s1) + n(s2) - n(s1 ∩ s2)``; a gene present in both parents takes its weight from one
of them at random.

Choices made here (the thesis leaves them open):

- *Multisets.* A neuron may read the same input, bias or jumper more than once.  The
  child reads it as many times as the parent that reads it most (the multiset union);
  the ``j``-th occurrence in one parent matches the ``j``-th in the other.
- *Order.* A neuron's inputs are those of parent ``a`` in ``a``'s order, then those only
  ``b`` has, in ``b``'s order; the child's ``inputs`` header is ``a``'s then ``b``'s extras.
  Name, ``outputs`` and default activation are ``a``'s (a neuron of ``b`` that relied on a
  different default gets its activation written out).
- *Lineage.* Every neuron present in both parents must have the same parent neuron (and so
  the same depth) and the same activation, and the output neurons must be the same, in
  the same order; else :class:`LineageError`.  Then the child is valid: no neuron moves,
  so each keeps its depth and every forward jumper its depth rule.
- *Ids from separate runs.* Within one run all fresh ids come from one id source, so two
  structures never give one id to different neurons.  Siblings mutated in separate runs
  (two ``eant mutate`` calls on one file) may: given an id source (``ids``), a neuron of
  ``b`` whose id ``a`` uses under another parent, above every id the two share, is taken
  as a different neuron and renamed to a fresh id (with the jumpers that read it) before
  the union is formed.  A clash at or below a shared id is still a :class:`LineageError`.

``crossover(g, g, rng) == g``.  Built with an explicit stack: no recursion over depth.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from ..language.validate import validate
from ..model import Gene, Genome, Jumper, Neuron
from .errors import LineageError
from .ids import IdSource

__all__ = ["crossover", "gene_key"]


def gene_key(gene: Gene) -> tuple:
    """The identity of a gene within a lineage: ``("neuron", id)``, ``("input", name)``,
    ``("bias",)``, ``("forward", source)`` or ``("recurrent", source)``."""
    kind = gene.kind
    if kind == "neuron":
        return ("neuron", gene.id)  # type: ignore[union-attr]
    if kind == "input":
        return ("input", gene.name)  # type: ignore[union-attr]
    if kind == "bias":
        return ("bias",)
    return (kind, gene.source)  # type: ignore[union-attr]


def _keyed(genome: Genome, i: int) -> list[tuple[tuple, int]]:
    """The children of neuron ``i`` as ``((key, occurrence), index)``, left to right."""
    seen: Counter = Counter()
    out = []
    for c in genome.structure.children[i]:
        k = gene_key(genome.genes[c])
        out.append(((k, seen[k]), c))
        seen[k] += 1
    return out


def _check_lineage(a: Genome, b: Genome) -> None:
    sa, sb = a.structure, b.structure
    out_a = [a.genes[i].id for i in sa.outputs]  # type: ignore[union-attr]
    out_b = [b.genes[i].id for i in sb.outputs]  # type: ignore[union-attr]
    if out_a != out_b:
        raise LineageError(
            "the genomes are not of one lineage: their output neurons differ ("
            + " ".join(f"N{x}" for x in out_a)
            + " vs "
            + " ".join(f"N{x}" for x in out_b)
            + ")"
        )
    for nid, ia in sa.neurons.items():
        ib = sb.neurons.get(nid)
        if ib is None:
            continue
        pa, pb = sa.parent[ia], sb.parent[ib]
        par_a = None if pa is None else a.genes[pa].id  # type: ignore[union-attr]
        par_b = None if pb is None else b.genes[pb].id  # type: ignore[union-attr]
        if par_a != par_b:
            raise LineageError(
                f"the genomes are not of one lineage: neuron N{nid} is an input of "
                f"{_where(par_a)} in the first and of {_where(par_b)} in the second"
            )
        act_a, act_b = a.activation_of(ia), b.activation_of(ib)
        if act_a != act_b:
            raise LineageError(
                f"the genomes are not of one lineage: neuron N{nid} uses {act_a} in the "
                f"first and {act_b} in the second"
            )


def _where(parent: int | None) -> str:
    return "no neuron (an output)" if parent is None else f"N{parent}"


def _parent_id(genome: Genome, i: int) -> int | None:
    p = genome.structure.parent[i]
    return None if p is None else genome.genes[p].id  # type: ignore[union-attr]


def _rename_clashes(a: Genome, b: Genome, ids: IdSource) -> Genome:
    """``b`` with fresh ids for the neurons that separate runs gave ids ``a`` also uses.

    Ids of one lineage come from one counter, in increasing order, so the neurons that two
    genomes share (same id, same parent) include their common ancestor's, and every id
    handed out after the split lies above the ancestor's.  A clash (same id, another
    parent) above the highest shared id is therefore two neurons from separate id
    sources, and the one of ``b`` is renamed; a clash at or below it is a conflict in the
    common past: not one lineage (left for :func:`_check_lineage` to report).  Neurons come
    in gene order, so a parent is renamed before its children are compared.
    """
    sa, sb = a.structure, b.structure
    shared = [
        nid
        for nid, ib in sb.neurons.items()
        if nid in sa.neurons and _parent_id(b, ib) == _parent_id(a, sa.neurons[nid])
    ]
    highest = max(shared, default=-1)
    ids.observe(a, b)
    renamed: dict[int, int] = {}
    for i, gene in enumerate(b.genes):
        if type(gene) is not Neuron or gene.id not in sa.neurons or gene.id <= highest:
            continue
        par_b = _parent_id(b, i)
        par_b = renamed.get(par_b, par_b)  # type: ignore[arg-type]
        if par_b != _parent_id(a, sa.neurons[gene.id]):
            renamed[gene.id] = ids.fresh()
    if not renamed:
        return b
    genes: list[Gene] = []
    for gene in b.genes:
        if type(gene) is Neuron and gene.id in renamed:
            gene = Neuron(renamed[gene.id], gene.arity, gene.weight, gene.activation)
        elif isinstance(gene, Jumper) and gene.source in renamed:
            gene = type(gene)(renamed[gene.source], gene.weight)
        genes.append(gene)
    return b.replace(genes=tuple(genes))


def crossover(
    a: Genome, b: Genome, rng: np.random.Generator, *, ids: IdSource | None = None
) -> Genome:
    """The child of ``a`` and ``b``, two valid genomes of one lineage: a new genome.

    Raises :class:`GenomeValidationError` when a parent is invalid and :class:`LineageError`
    when they are not of one lineage; the child is always valid.  With ``ids`` (an
    :class:`IdSource`; pass the run's), a neuron of ``b`` that shares its id with a neuron
    of ``a`` under another parent, above every id the two share, gets a fresh id instead
    of raising: siblings mutated in separate runs can be crossed.
    """
    for name, g in (("a", a), ("b", b)):
        if not isinstance(g, Genome):
            raise TypeError(f"crossover: expected a Genome but got {name}={g!r:.60}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"crossover: expected a numpy.random.Generator but got rng={rng!r:.60}")
    validate(a)
    validate(b)
    if ids is not None:
        if not isinstance(ids, IdSource):
            raise TypeError(f"crossover: expected an IdSource but got ids={ids!r:.60}")
        b = _rename_clashes(a, b, ids)
    _check_lineage(a, b)
    sa, sb = a.structure, b.structure
    ga, gb = a.genes, b.genes
    fix_b = b.activation != a.activation

    def from_b(gene: Gene) -> Gene:
        # A neuron of b relying on b's default must keep it under a's default.
        if fix_b and type(gene) is Neuron and gene.activation is None:
            return Neuron(gene.id, gene.arity, gene.weight, b.activation)
        return gene

    genes: list[Gene] = []
    # Genes present in both parents: their position in the child and their weight in b.
    shared_pos: list[int] = []
    shared_wb: list[float] = []
    # Work items, popped from the end: ("m", ia, ib) a neuron of both; ("a", i) / ("b", i)
    # a gene (with its sub-genome) of one parent only; ("t", ia, ib) a terminal of both.
    stack: list[tuple] = [("m", ia, sb.outputs[k]) for k, ia in enumerate(sa.outputs)]
    stack.reverse()
    while stack:
        item = stack.pop()
        tag = item[0]
        if tag == "a":
            i = item[1]
            genes.extend(ga[i : sa.end[i]])
        elif tag == "b":
            i = item[1]
            genes.extend(map(from_b, gb[i : sb.end[i]]))
        elif tag == "t":
            shared_pos.append(len(genes))
            shared_wb.append(gb[item[2]].weight)
            genes.append(ga[item[1]])
        else:
            _, ia, ib = item
            kids_a = _keyed(a, ia)
            kids_b = dict(_keyed(b, ib))
            todo: list[tuple] = []
            for key, ca in kids_a:
                cb = kids_b.pop(key, None)
                if cb is None:
                    todo.append(("a", ca))
                elif type(ga[ca]) is Neuron:
                    todo.append(("m", ca, cb))
                else:
                    todo.append(("t", ca, cb))
            todo.extend(("b", cb) for cb in kids_b.values())  # dicts keep b's order
            n = ga[ia]
            shared_pos.append(len(genes))
            shared_wb.append(gb[ib].weight)
            genes.append(Neuron(n.id, len(todo), n.weight, n.activation))  # type: ignore[union-attr]
            stack.extend(reversed(todo))

    if shared_pos:
        take_b = rng.random(len(shared_pos)) < 0.5
        for pos, wb, flip in zip(shared_pos, shared_wb, take_b, strict=True):
            if flip:
                genes[pos] = genes[pos].with_weight(wb)
    known = set(a.inputs)
    inputs = a.inputs + tuple(x for x in b.inputs if x not in known)
    outputs = a.outputs if a.outputs is not None else b.outputs
    return Genome(tuple(genes), inputs, a.name, a.activation, outputs)
