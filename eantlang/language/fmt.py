"""Canonical formatting of genome text that keeps the text's comments (``eant fmt``).

:func:`eantlang.dumps` prints genomes; :func:`format_text` prints the genomes of a text
and puts each of its comments back next to the gene, header or block it stood beside: a
comment on a line of its own before the next item, a comment that ends a line after the
item it followed.  Formatting is idempotent.  (The genomes are the linear genomes of the
seed paper, section 2; the format is that of :mod:`eantlang.language.printer`.)
"""

from __future__ import annotations

import math

from ..errors import GenomeValidationError
from ..model import Genome
from .parser import loads
from .printer import Comments, dumps
from .validate import problems

__all__ = ["attach_comments", "format_text"]


def _anchors(genomes: list[Genome]) -> list[tuple[int, int, tuple]]:
    """Every printed item with a source position, as ``(line, column, key)``, in order."""
    out: list[tuple[int, int, tuple]] = []
    for g, genome in enumerate(genomes):
        src = genome.source
        if src is None:
            continue
        if genome.name is not None or src.end_line is not None:
            out.append((src.line, src.column, ("open", g)))
        for keyword, line, column in src.headers:
            out.append((line, column, ("header", g, keyword)))
        for i, (line, column) in enumerate(zip(src.lines, src.columns, strict=True)):
            out.append((line, column, ("gene", g, i)))
        if src.end_line is not None:
            out.append((src.end_line, src.end_column or 1, ("close", g)))
    out.sort(key=lambda a: (a[0], a[1]))
    return out


def attach_comments(text: str, genomes: list[Genome]) -> Comments:
    """Attach the ``#`` comments of ``text`` to the items of ``genomes`` parsed from it.

    ``#`` appears nowhere in the language but in comments, so a comment is the rest of any
    line from its first ``#``.
    """
    comments = Comments()
    anchors = _anchors(genomes)
    k = 0  # first anchor not before the current line
    if text.startswith("\ufeff"):
        text = text[1:]  # as the parser does, so that columns agree
    # Lines as the parser counts them: only "\n" ends one (not form feeds or lone "\r").
    for number, raw in enumerate(text.split("\n"), start=1):
        cut = raw.find("#")
        if cut < 0:
            continue
        note = raw[cut:].rstrip()
        own_line = not raw[:cut].strip()
        while k < len(anchors) and anchors[k][0] < number:
            k += 1
        if own_line:
            # Before the first item after this line; after everything if there is none.
            j = k
            while j < len(anchors) and anchors[j][0] == number:
                j += 1
            key = anchors[j][2] if j < len(anchors) else ("end",)
            comments.before.setdefault(key, []).append(note)
        else:
            # After the last item on this line (the one the comment follows).
            j = k
            while (
                j + 1 < len(anchors) and anchors[j + 1][0] == number and anchors[j + 1][1] < cut + 1
            ):
                j += 1
            if j < len(anchors) and anchors[j][0] == number:
                key = anchors[j][2]
                comments.after[key] = (
                    f"{comments.after[key]} {note}" if key in comments.after else note
                )
            else:  # pragma: no cover - a comment after text that is no item cannot parse
                comments.before.setdefault(("end",), []).append(note)
    return comments


def format_text(text: str, *, file: str | None = None) -> str:
    """The canonical form of a genome text, comments kept.

    Raises :class:`~eantlang.errors.GenomeSyntaxError` for text that does not parse and
    :class:`~eantlang.errors.GenomeValidationError` (problems ``non-finite``) for weights
    such as ``1e999`` that read as infinity, which no canonical text can spell.  Other
    problems of the genomes do not stop formatting: ``eant check`` reports them.
    """
    genomes = loads(text, file=file)
    for genome in genomes:
        if not all(map(math.isfinite, (g.weight for g in genome.genes))):
            found = [p for p in problems(genome) if p.code == "non-finite"]
            raise GenomeValidationError(found, genome.name)
    return dumps(genomes, comments=attach_comments(text, genomes))
