"""Highlighting of genome text: a lexical scanner and the Pygments lexer built on it.

The scanner reads the words of the language (``docs/language.md``, "Genes"
and "Files": the linear genome of the seed paper, section 2, one token per gene) without
parsing, so that it also colours text that does not parse yet (an editor's half-typed
genome).  :func:`scan` yields :class:`Token` records; the language server's semantic tokens
and :class:`EantLexer` (registered with Pygments as ``eant``, aliases ``eantlang``, files
``*.eant``) are both made from them, so the two never disagree.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from typing import ClassVar

from pygments.lexer import Lexer
from pygments.token import (
    Comment,
    Error,
    Keyword,
    Name,
    Number,
    Operator,
    Punctuation,
    Whitespace,
)

__all__ = ["EantLexer", "Token", "scan"]

#: The kinds of :class:`Token`, by what they spell.
KINDS = (
    "comment",
    "keyword",  # genome, inputs, outputs, activation
    "block",  # the name of a genome block
    "declared",  # an input name of an ``inputs`` header
    "activation-name",  # the value of an ``activation`` header
    "count",  # the value of an ``outputs`` header
    "brace",
    "neuron",  # N<id>
    "arity",  # /<arity>
    "activation",  # :<activation> of a neuron
    "input",  # I<name>
    "bias",  # B
    "forward",  # JF<id>
    "recurrent",  # JR<id>
    "weight",  # =<weight>
    "space",
    "error",  # a word that is no gene, keyword or name where it stands
)

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_WEIGHT = r"=-?(?:[0-9]+(?:\.[0-9]+)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_GENE = re.compile(
    rf"(?:(?P<neuron>N[0-9]+)(?P<arity>/[0-9]+)(?P<activation>:{_NAME})?"
    rf"|(?P<input>I{_NAME})|(?P<bias>B)|(?P<forward>JF[0-9]+)|(?P<recurrent>JR[0-9]+))"
    rf"(?P<weight>{_WEIGHT})?"
)
_WORDS = re.compile(
    r"(?P<comment>#[^\n]*)|(?P<space>[ \t\f\r\n]+)|(?P<brace>[{}])|(?P<word>[^ \t\f\r\n#{}]+)"
)
_HEADERS = ("inputs", "outputs", "activation")


@dataclass(frozen=True, slots=True)
class Token:
    """One token: ``kind`` (one of :data:`KINDS`), its text, its offset in the text and
    its 1-based line and column."""

    kind: str
    text: str
    offset: int
    line: int
    col: int

    @property
    def end_col(self) -> int:
        """The column just after the token (tokens other than white space stay on a line)."""
        return self.col + len(self.text)


def scan(text: str) -> Iterator[Token]:
    """The tokens of ``text``, white space included, in order; their texts concatenate to
    ``text``.  Never fails: what is no word of the language is an ``error`` token."""
    line, line_start = 1, 0
    header: str | None = None  # the header keyword of the current line
    after_genome = False  # the next word may be a block name
    first_on_line = True
    for m in _WORDS.finditer(text):
        kind = m.lastgroup
        value = m.group()
        start = m.start()
        col = start - line_start + 1
        if kind == "word":
            if after_genome and re.fullmatch(_NAME, value):
                yield Token("block", value, start, line, col)
            elif header is not None:
                yield Token(_header_value(header, value), value, start, line, col)
            elif value == "genome":
                yield Token("keyword", value, start, line, col)
                after_genome = True
                first_on_line = False
                continue
            elif value in _HEADERS and first_on_line:
                yield Token("keyword", value, start, line, col)
                header = value
            else:
                yield from _gene_tokens(value, start, line, col)
            after_genome = False
            first_on_line = False
        else:
            if kind == "brace":
                after_genome = False
            yield Token(kind, value, start, line, col)  # type: ignore[arg-type]
            newlines = value.count("\n") if kind == "space" else 0
            if newlines:
                line += newlines
                line_start = start + value.rindex("\n") + 1
                header = None
                first_on_line = True
            elif kind == "brace":
                # A header may follow the opening brace on its line (`genome g { inputs x`).
                first_on_line = value == "{"


def _header_value(header: str, value: str) -> str:
    if header == "outputs":
        return "count" if value.isdigit() else "error"
    if not re.fullmatch(_NAME, value):
        return "error"
    return "declared" if header == "inputs" else "activation-name"


def _gene_tokens(word: str, start: int, line: int, col: int) -> Iterator[Token]:
    m = _GENE.fullmatch(word)
    if m is None:
        yield Token("error", word, start, line, col)
        return
    for name in (
        "neuron",
        "arity",
        "activation",
        "input",
        "bias",
        "forward",
        "recurrent",
        "weight",
    ):
        a, b = m.span(name)
        if a >= 0:
            yield Token(name, word[a:b], start + a, line, col + a)


_PYGMENTS = {
    "comment": Comment.Single,
    "keyword": Keyword,
    "block": Name.Namespace,
    "declared": Name.Variable,
    "activation-name": Name.Builtin,
    "count": Number.Integer,
    "brace": Punctuation,
    "neuron": Name.Function,
    "arity": Number.Integer,
    "activation": Name.Builtin,
    "input": Name.Variable,
    "bias": Name.Constant,
    "forward": Name.Tag,
    "recurrent": Name.Attribute,
    "weight": Number.Float,
    "space": Whitespace,
    "error": Error,
}


class EantLexer(Lexer):
    """Pygments lexer for the eantlang genome language (``.eant`` files)."""

    name = "eantlang"
    aliases: ClassVar[list[str]] = ["eant", "eantlang"]
    filenames: ClassVar[list[str]] = ["*.eant"]
    mimetypes: ClassVar[list[str]] = ["text/x-eant"]

    def get_tokens_unprocessed(self, text: str) -> Iterator[tuple[int, object, str]]:
        """Pygments' hook: ``(offset, token type, text)`` for every token."""
        for tok in scan(text):
            if tok.kind == "arity":
                yield tok.offset, Operator, "/"
                yield tok.offset + 1, Number.Integer, tok.text[1:]
            elif tok.kind == "weight":
                yield tok.offset, Operator, "="
                yield tok.offset + 1, Number.Float, tok.text[1:]
            elif tok.kind == "activation":
                yield tok.offset, Punctuation, ":"
                yield tok.offset + 1, Name.Builtin, tok.text[1:]
            else:
                yield tok.offset, _PYGMENTS[tok.kind], tok.text
