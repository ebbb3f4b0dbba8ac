"""The printer: genomes to canonical text, the inverse of :mod:`eantlang.language.parser`.

One canonical format: a bare gene list for an anonymous genome whose headers say nothing
that the genes do not already say, a ``genome NAME { ... }`` block otherwise; headers in
the order ``inputs``, ``outputs``, ``activation`` (the last only when not ``linear``);
genes wrapped at :data:`WIDTH` columns, each output's sub-network starting a new line;
weights as the shortest ``repr`` that reads back to the same float, left out when 1.0.
``loads(dumps(gs)) == gs`` and formatting is idempotent (contract, "Files").  The text is
the linear genome of the seed paper (section 2, figure 5), one token per gene.
"""

from __future__ import annotations

from collections.abc import Iterable

from ..model import GENE_TYPES, Gene, Genome, Input, install_hook, name_text

__all__ = ["WIDTH", "Comments", "dumps", "gene_text"]

#: Lines of genes are wrapped before this many columns.
WIDTH = 88


def gene_text(gene: Gene) -> str:
    """The canonical text of one gene, e.g. ``N2/4=0.2`` or ``JR0=0.2`` (:meth:`Gene.text`).

    Raises :class:`~eantlang.errors.PrintError` for a gene that no text spells (possible
    only for genes built in code: a weight that is not finite, a negative id, a bad name).
    """
    if type(gene) not in GENE_TYPES:
        raise TypeError(f"gene_text: expected a gene but got gene={gene!r:.60}")
    return gene.text()


class Comments:
    """Comments of a text attached to what they stand next to, so that ``eant fmt`` keeps them.

    ``before[key]`` are whole-line comments printed on lines of their own before the item,
    ``after[key]`` a comment that ends the item's line.  Keys: ``("open", g)`` for the
    ``genome`` line of genome ``g`` (its index in the file), ``("header", g, keyword)``,
    ``("gene", g, i)``, ``("close", g)`` for the closing brace, and ``("end",)`` for comments
    after everything.
    """

    __slots__ = ("after", "before")

    def __init__(self) -> None:
        self.before: dict[tuple, list[str]] = {}
        self.after: dict[tuple, str] = {}


_NO_COMMENTS = Comments()


def _with_comment(line: str, key: tuple, comments: Comments) -> str:
    note = comments.after.get(key)
    return f"{line}  {note}" if note else line


def _gene_lines(
    genome: Genome, indent: str, g: int = 0, comments: Comments = _NO_COMMENTS
) -> list[str]:
    starts = set(genome.structure.outputs)
    lines: list[str] = []
    current: list[str] = []
    width = len(indent)
    last = None
    for i, gene in enumerate(genome.genes):
        text = gene.text()
        key = ("gene", g, i)
        ahead = comments.before.get(key)
        if current and (i in starts or ahead or width + 1 + len(text) > WIDTH):
            lines.append(_with_comment(indent + " ".join(current), last, comments))
            current, width = [], len(indent)
        if ahead:
            lines.extend(indent + c for c in ahead)
        width += len(text) + (1 if current else 0)
        current.append(text)
        last = key
        if key in comments.after:
            lines.append(_with_comment(indent + " ".join(current), key, comments))
            current, width = [], len(indent)
    if current:
        lines.append(_with_comment(indent + " ".join(current), last, comments))
    return lines


def _notes(comments: Comments, keys: list[tuple]) -> list[str]:
    return [comments.after[k] for k in keys if k in comments.after]


def _is_bare(genome: Genome) -> bool:
    if genome.name is not None or genome.outputs is not None or genome.activation != "linear":
        return False
    derived = dict.fromkeys(g.name for g in genome.genes if type(g) is Input)
    return tuple(derived) == genome.inputs


def _block(genome: Genome, g: int = 0, comments: Comments = _NO_COMMENTS) -> list[str]:
    if genome.name is not None:
        head = f"genome {name_text('genome name', genome.name, genome.name)} {{"
    else:
        head = "genome {"
    lines = list(comments.before.get(("open", g), ()))
    lines.append(_with_comment(head, ("open", g), comments))
    headers: list[tuple[str, str]] = []
    derived = tuple(dict.fromkeys(x.name for x in genome.genes if type(x) is Input))
    if genome.inputs or genome.inputs != derived:
        owner = f"inputs {' '.join(genome.inputs)}"
        names = [name_text("input name", x, owner) for x in genome.inputs]
        headers.append(("inputs", " ".join(("inputs", *names))))
    if genome.outputs is not None:
        headers.append(("outputs", f"outputs {genome.outputs}"))
    if genome.activation != "linear":
        act = name_text("activation", genome.activation, f"activation {genome.activation}")
        headers.append(("activation", f"activation {act}"))
    # A header of the text that the canonical form leaves out (`activation linear`, an empty
    # `inputs`) keeps its comments, on lines of their own where the header would stand.
    printed = dict(headers)
    for keyword in ("inputs", "outputs", "activation"):
        key = ("header", g, keyword)
        lines.extend("  " + c for c in comments.before.get(key, ()))
        if keyword in printed:
            lines.append(_with_comment("  " + printed[keyword], key, comments))
        else:
            lines.extend("  " + c for c in _notes(comments, [key]))
    lines.extend(_gene_lines(genome, "  ", g, comments))
    lines.extend("  " + c for c in comments.before.get(("close", g), ()))
    lines.append(_with_comment("}", ("close", g), comments))
    return lines


def dumps(genomes: Genome | Iterable[Genome], *, comments: Comments | None = None) -> str:
    """The canonical text of one genome or a sequence of genomes (blank line between).

    An anonymous genome prints as a bare gene list when its headers can be left out, as an
    unnamed ``genome { ... }`` block otherwise.  Several genomes always print as blocks.
    ``comments`` (from :func:`eantlang.language.fmt.attach_comments`) are kept next to their items.
    """
    c = comments if comments is not None else _NO_COMMENTS
    if isinstance(genomes, Genome):
        genomes = [genomes]
    items = list(genomes)
    for g in items:
        if not isinstance(g, Genome):
            raise TypeError(f"dumps: expected Genome objects but got {g!r:.60}")
    tail = list(c.before.get(("end",), ()))
    if len(items) == 1 and _is_bare(items[0]):
        # A block whose headers say nothing new prints bare; the comments that stood by its
        # `genome` line, headers and brace move to lines of their own around the genes.
        lines = list(c.before.get(("open", 0), ()))
        lines += _notes(c, [("open", 0)])
        for keyword in ("inputs", "outputs", "activation"):
            lines += c.before.get(("header", 0, keyword), [])
            lines += _notes(c, [("header", 0, keyword)])
        lines += _gene_lines(items[0], "", 0, c)
        lines += c.before.get(("close", 0), [])
        lines += _notes(c, [("close", 0)])
        lines += tail
        return "\n".join(lines) + "\n" if lines else ""
    chunks = ["\n".join(_block(g, k, c)) + "\n" for k, g in enumerate(items)]
    if tail:
        chunks.append("\n".join(tail) + "\n")
    return "\n".join(chunks)


install_hook("text", lambda genome: dumps([genome]))  # str(genome)
