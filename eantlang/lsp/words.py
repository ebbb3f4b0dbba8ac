"""The words of a genome text as the language server sees them: tokens grouped into genes.

:func:`eantlang.language.highlight.scan` cuts a text into tokens, text that does not parse included;
here the tokens of one gene (``N3/2:tanh=0.5``: the neuron, its arity, activation and weight)
become one :class:`Word`, numbered by the ``genome`` block it stands in.  Jumps, references
and renames (:mod:`eantlang.lsp.analysis`) work on these words, so they need no parse.

Positions are 1-based lines and columns (characters); a span's end is exclusive.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from ..language.highlight import Token

__all__ = ["Span", "Word", "block_at", "id_of", "id_span", "words"]

_GENE_HEADS = ("neuron", "input", "bias", "forward", "recurrent")
_GENE_PARTS = (*_GENE_HEADS, "arity", "activation", "weight")


@dataclass(frozen=True, slots=True)
class Span:
    """A span of one line: ``line``, ``col`` up to ``end_col`` (exclusive), 1-based."""

    line: int
    col: int
    end_col: int
    end_line: int | None = None

    @property
    def last_line(self) -> int:
        return self.end_line if self.end_line is not None else self.line


@dataclass(frozen=True, slots=True)
class Word:
    """The tokens of one gene (or other word) and the block it stands in."""

    block: int
    tokens: tuple[Token, ...]

    @property
    def head(self) -> Token:
        return self.tokens[0]

    @property
    def span(self) -> Span:
        return Span(self.head.line, self.head.col, self.tokens[-1].end_col)


def _starts_block(tok: Token) -> bool:
    return tok.kind == "keyword" and tok.text == "genome"


def words(tokens: Iterable[Token]) -> Iterator[Word]:
    """The gene words of ``tokens``, in order, each with its block (0 for the first block
    and for a text without ``genome``)."""
    block = 0
    seen_genome = False
    run: list[Token] = []
    for tok in tokens:
        if tok.kind in _GENE_PARTS and tok.kind not in _GENE_HEADS and run:
            run.append(tok)
            continue
        if run:
            yield Word(block, tuple(run))
            run = []
        if _starts_block(tok):
            block += 1 if seen_genome else 0
            seen_genome = True
        if tok.kind in _GENE_HEADS:
            run = [tok]
    if run:
        yield Word(block, tuple(run))


def block_at(tokens: Iterable[Token], line: int, col: int) -> int:
    """The number of the block that holds ``line:col``."""
    block = 0
    for tok in tokens:
        if (tok.line, tok.col) > (line, col):
            break
        if _starts_block(tok):
            block += 1
    return max(block - 1, 0)


def id_of(word: Word) -> int | None:
    """The neuron id a word names: a neuron's own, the one a jumper reads; else None (and
    for an id of more digits than Python converts: a ``too-long`` problem)."""
    h = word.head
    if h.kind == "neuron":
        return _int(h.text[1:])
    if h.kind in ("forward", "recurrent"):
        return _int(h.text[2:])
    return None


def _int(digits: str) -> int | None:
    try:
        return int(digits)
    except ValueError:
        return None


def id_span(word: Word) -> Span:
    """The span of the id in a neuron's or a jumper's head (``3`` of ``N3`` or ``JF3``)."""
    h = word.head
    skip = 1 if h.kind == "neuron" else 2
    return Span(h.line, h.col + skip, h.end_col)
