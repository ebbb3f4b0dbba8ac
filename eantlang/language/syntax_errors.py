"""The syntax errors of the parser: a Lark exception as one message that says what was met
and what may stand there, at the whole word (:func:`syntax_error`), and what each gene must
look like (:data:`GENE_FORMS`)."""

from __future__ import annotations

from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput

from ..errors import GenomeSyntaxError

__all__ = ["GENE_FORMS", "SEPARATORS", "syntax_error"]

_ACCEPTS = {
    "GENE": "a gene",
    "NAME": "a name",
    "INT": "an integer",
    "_NL": "end of line",
    "LBRACE": "'{'",
    "RBRACE": "'}'",
    "GENOME": "'genome'",
    "INPUTS": "'inputs'",
    "OUTPUTS": "'outputs'",
    "ACTIVATION": "'activation'",
    "$END": "end of file",
}

#: What a gene that starts with this letter must look like (contract, "Genes").
GENE_FORMS = {
    "N": "a neuron is N<id>/<arity>[:<activation>][=<weight>], e.g. N2/4=0.2",
    "I": "an input gene is I<name>[=<weight>], e.g. Ix=0.1",
    "B": "a bias gene is B[=<weight>], e.g. B=0.3",
    "J": "a jumper is JF<id>[=<weight>] or JR<id>[=<weight>], e.g. JF3=0.3",
}

_HEADERS = ("inputs", "outputs", "activation")

#: What separates words in the language; anything else belongs to the word being read.
SEPARATORS = frozenset(" \t\f\r\n#{}")


def _lines(text: str) -> list[str]:
    """The lines of ``text`` as Lark counts them: split at ``\n`` only."""
    return text.split("\n")


def _end_of_text(text: str) -> tuple[int, int]:
    lines = _lines(text)
    if len(lines) > 1 and lines[-1] == "":
        lines.pop()  # a final newline ends the last line, it starts no new one
    return len(lines), len(lines[-1].rstrip("\r")) + 1


def syntax_error(exc: UnexpectedInput, text: str, file: str | None) -> GenomeSyntaxError:
    def error(message: str, line: int, column: int) -> GenomeSyntaxError:
        return GenomeSyntaxError(message, line, column, file=file, text=text)

    if isinstance(exc, UnexpectedCharacters):
        allowed = set(exc.allowed or ())
    else:
        allowed = set(getattr(exc, "expected", None) or getattr(exc, "accepts", None) or ())
    tok = getattr(exc, "token", None)
    at_end = isinstance(exc, UnexpectedEOF) or (tok is not None and tok.type == "$END")
    line = getattr(exc, "line", None)
    line = line if isinstance(line, int) and line > 0 else 1
    column = getattr(exc, "column", None)
    column = column if isinstance(column, int) and column > 0 else 1
    pos = getattr(exc, "pos_in_stream", None)
    if not isinstance(pos, int) or not 0 <= pos <= len(text):
        pos = len(text) if at_end else _offset(text, line, column)
    # LALR states are shared by the genes of a bare list and of a block, so the parser may
    # offer a closing brace where no block is open; say only what can really follow.
    inside = text.count("{", 0, pos) > text.count("}", 0, pos)
    if not inside:
        allowed.discard("RBRACE")
    expected = _expected(allowed)
    tail = f"; expected {expected}" if expected else ""
    if at_end:
        return error("unexpected end of file" + tail, *_end_of_text(text))

    # The lexer may have read the start of a word as a token of its own (`N0` of `N0/1` as
    # a name): report the whole word, from its start.
    start = pos
    while (
        0 < start < len(text)
        and text[pos] not in SEPARATORS
        and text[start - 1] not in SEPARATORS
    ):
        start -= 1
    if start < pos:
        column -= pos - start
        pos = start
    stop = pos
    while stop < len(text) and text[stop] not in SEPARATORS:
        stop += 1
    word = text[pos:stop]
    if not word:
        char = text[pos : pos + 1]
        if char in ("\n", "\r", ""):
            return error("unexpected end of line" + tail, line, column)
        return error(f"unexpected {char!r}" + tail, line, column)
    # A character that the language has no use for anywhere: point at it.
    for k, ch in enumerate(word):
        if not ("!" <= ch <= "~"):
            return error(
                f"unexpected character {ch!r} (U+{ord(ch):04X}); genes, names and numbers are "
                "ASCII, separated by spaces, tabs or line ends",
                line,
                column + k,
            )
    if word in _HEADERS and "NAME" not in allowed and "INT" not in allowed:
        if inside:
            return error(
                f"header '{word}' after the genes; headers come first in a genome block",
                line,
                column,
            )
        return error(
            f"header '{word}' outside a genome block; write genome NAME {{ ... }} to use headers",
            line,
            column,
        )
    if "GENE" in allowed and word[0] in GENE_FORMS:
        return error(f"invalid gene {word!r}: {GENE_FORMS[word[0]]}", line, column)
    if word == "genome" and "GENOME" not in allowed:
        return error(
            "a genome block after a bare gene list; a file holds one bare gene list or only "
            "genome blocks",
            line,
            column,
        )
    if allowed == {"GENOME"} and word[0] in GENE_FORMS:
        return error(
            f"gene {word!r} outside a genome block; after a block, only blocks may follow",
            line,
            column,
        )
    if "_NL" in allowed and allowed & {"NAME", "INT"}:
        tail += " (a header runs to the end of its line; genes go on the lines after it)"
    return error(f"unexpected {word!r}" + tail, line, column)


def _expected(names: object) -> str:
    words = sorted({_ACCEPTS.get(n, repr(n)) for n in names or () if not n.startswith("__")})
    if not words:
        return ""
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def _offset(text: str, line: int, column: int) -> int:
    offset = 0
    for _ in range(line - 1):
        nl = text.find("\n", offset)
        if nl < 0:
            return len(text)
        offset = nl + 1
    return min(offset + column - 1, len(text))
