"""Parse the textual genome language (reference: ``docs/language.md``).

The text spells the linear genome of the seed paper (Kassahun & Sommer, section 2,
figures 2(c) and 5), one token per gene.  The grammar is ``grammar/eant.lark``, shipped
inside the package and read through ``importlib.resources``.  Lark (LALR, strict) turns
text into a tree with one token per gene; this module turns the tokens into the immutable
model of :mod:`eantlang.model`.  Positions come from the tokens themselves (each gene,
header keyword and brace is one), so the tree propagates none: that saves a third of the
parse.  No Lark exception reaches a caller: syntax errors become
:class:`~eantlang.errors.GenomeSyntaxError` with line, column and a caret excerpt.

Parsing does not validate: :func:`eantlang.language.validate.problems` does, so that every problem
of a genome can be reported at once.
"""

from __future__ import annotations

import functools
import os
import re
import sys
from collections.abc import Sequence
from importlib import resources

from lark import Lark, Token, Tree
from lark.exceptions import LarkError, UnexpectedInput

from ..errors import ConfigurationError, FileError, GenomeSyntaxError, SelectionError
from ..fileio import read_bytes
from ..limits import MAX_INT_DIGITS, MAX_TEXT_BYTES
from ..model import Bias, ForwardJumper, Gene, Genome, Input, Neuron, RecurrentJumper, SourceMap
from .syntax_errors import GENE_FORMS, SEPARATORS, syntax_error

__all__ = [
    "GENE_FORMS",
    "SEPARATORS",
    "decode_text",
    "grammar_text",
    "lark_parser",
    "load",
    "loads",
    "parse",
    "read_text",
    "select",
]


def grammar_text() -> str:
    """The Lark grammar of the language, as shipped in the package."""
    return resources.files("eantlang.grammar").joinpath("eant.lark").read_text(encoding="utf-8")


@functools.cache
def lark_parser() -> Lark:
    """The Lark parser (built once, on first use).

    A failure to build it (lark without interegular, which ``strict=True`` needs) is a
    :class:`~eantlang.errors.ConfigurationError` of the installation, not of any text.
    """
    try:
        return _build_lark()
    except LarkError as exc:
        raise ConfigurationError(
            f"cannot build the genome parser: {str(exc).splitlines()[0]} "
            "(reinstall eantlang with its dependencies)"
        ) from None


def _build_lark() -> Lark:
    # Building the strict parser (interegular's check of every pair of terminals) costs more
    # than the rest of ``eant check`` together; lark can cache the checked parser, keyed by
    # the grammar's hash.  Without interegular no cache is read, so that lark still reports
    # the missing dependency.
    from lark.lexer import has_interegular

    cache = _cache_file() if has_interegular else None
    return Lark(
        grammar_text(),
        cache=cache or False,
        parser="lalr",
        lexer="contextual",
        strict=True,
        # Positions are read from the tokens (every gene, header keyword and brace is one),
        # so the tree needs none of its own: propagating them costs more than the rest of
        # parsing and validating together (bench/parse.py).
        propagate_positions=False,
        maybe_placeholders=False,
    )


def _cache_file() -> str | None:
    """Where the built parser is cached: the user's cache directory (not a shared /tmp,
    since lark reads the cache with pickle); None when it cannot be created."""
    import lark

    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(base, "eantlang")
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
    except OSError:
        return None
    py = "{}{}".format(*sys.version_info[:2])
    return os.path.join(folder, f"parser-lark{lark.__version__}-py{py}")


def loads(text: str, *, file: str | None = None) -> list[Genome]:
    """Parse ``text`` into its genomes: one for a bare gene list, one per ``genome`` block.

    ``file`` names the source in positions and error messages.  Raises
    :class:`GenomeSyntaxError` when the text does not follow the grammar.  The genomes are
    not validated: see :func:`eantlang.language.validate`.
    """
    if not isinstance(text, str):
        raise TypeError(f"loads: expected str but got text={text!r:.60}")
    if text.startswith("\ufeff"):
        text = text[1:]
    parser = lark_parser()  # outside the try: a broken installation is not a syntax error
    try:
        tree = parser.parse(text)
    except UnexpectedInput as exc:
        raise syntax_error(exc, text, file) from None
    except LarkError as exc:  # pragma: no cover - any other Lark failure is still a syntax error
        raise GenomeSyntaxError(str(exc).splitlines()[0], 1, 1, file=file, text=text) from None
    return _Builder(text, file).start(tree)


def read_text(path: str | os.PathLike[str]) -> str:
    """Read a genome file as UTF-8; any failure is one clear :class:`FileError`."""
    name = os.fspath(path)
    try:
        data = read_bytes(name, limit=MAX_TEXT_BYTES)
    except FileNotFoundError:
        raise FileError(f"{name}: no such file") from None
    except IsADirectoryError:
        raise FileError(f"{name}: is a directory") from None
    except OSError as exc:
        raise FileError(f"{name}: cannot read: {exc.strerror or exc}") from None
    return decode_text(data, name)


def decode_text(data: bytes, name: str) -> str:
    """The bytes of the file ``name`` (``-`` for stdin) decoded strictly as UTF-8; else a
    :class:`FileError` that gives the line and byte of the first undecodable byte."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise FileError(f"{name}:{line}: not UTF-8 text (byte {exc.start})") from None


def load(path: str | os.PathLike[str]) -> list[Genome]:
    """Read and parse the genome file at ``path`` (see :func:`loads`)."""
    return loads(read_text(path), file=os.fspath(path))


def select(genomes: list[Genome], name: str | None = None, *, file: str | None = None) -> Genome:
    """Pick one genome: the one called ``name``, or the only one when ``name`` is None."""
    where = f"{file}: " if file else ""
    if name is not None:
        for g in genomes:
            if g.name == name:
                return g
        names = ", ".join(repr(g.name) for g in genomes if g.name is not None) or "none"
        raise SelectionError(f"{where}no genome named {name!r} (genomes: {names})")
    if len(genomes) != 1:
        names = ", ".join(repr(g.name) if g.name is not None else "unnamed" for g in genomes)
        raise SelectionError(
            f"{where}expected exactly one genome but the text holds {len(genomes)} ({names}); "
            "use loads() for several, or select() one by name"
        )
    return genomes[0]


def parse(text: str, *, file: str | None = None) -> Genome:
    """Parse text that holds exactly one genome; a clear error otherwise."""
    return select(loads(text, file=file), file=file)


# -- tree to model ---------------------------------------------------------------------------


class _Builder:
    """Turns the parse tree of one text into genomes."""

    __slots__ = ("file", "text")

    def __init__(self, text: str, file: str | None) -> None:
        self.text = text
        self.file = file

    def error(self, message: str, line: int, column: int) -> GenomeSyntaxError:
        return GenomeSyntaxError(message, line, column, file=self.file, text=self.text)

    def too_long(self, tok: Token, what: str, digits: int) -> GenomeSyntaxError:
        return GenomeSyntaxError(
            f"{what} has {digits:,} digits; eantlang reads ids, arities, jumper targets and "
            f"output counts of at most {_int_digits():,} digits",
            tok.line,
            tok.column,
            file=self.file,
            text=self.text,
            code="too-long",
        )

    def gene(self, tok: Token) -> Gene:
        body = str(tok).partition("=")[0]
        if body[0] == "N":  # its id and arity (not its activation's name)
            ident, _, rest = body[1:].partition("/")
            arity = rest.partition(":")[0]
            field, digits = max(("id", len(ident)), ("arity", len(arity)), key=lambda x: x[1])
        else:  # a jumper's target (not an input's name)
            field, digits = "target", len(body) - 2 if body[0] == "J" else 0
        if digits > _int_digits():
            raise self.too_long(tok, f"the {field} of gene '{str(tok)[:12]}...'", digits)
        return _gene(tok)

    def integer(self, tok: Token, what: str) -> int:
        digits = _too_long(str(tok))
        if digits is not None:
            raise self.too_long(tok, what, digits)
        return int(tok)

    def start(self, tree: Tree) -> list[Genome]:
        kids = tree.children
        if not kids:
            return [Genome((), source=SourceMap(self.file))]
        if kids[0].data == "genes":
            return [self.genome(None, None, (), kids[0], None)]
        genomes: list[Genome] = []
        seen: set[str] = set()
        for block in kids:
            parts = block.children
            keyword = parts[0]
            name_tok = parts[1] if parts[1].type == "NAME" else None
            name = None
            if name_tok is not None:
                name = str(name_tok)
                if name in seen:
                    raise self.error(
                        f"a second genome named {name!r}; block names must be unique in a file",
                        name_tok.line,
                        name_tok.column,
                    )
                seen.add(name)
            headers = [p for p in parts if type(p) is Tree and p.data == "header"]
            genes = next((p for p in parts if type(p) is Tree and p.data == "genes"), None)
            genomes.append(self.genome(name, keyword, headers, genes, parts[-1]))
        return genomes

    def genome(
        self,
        name: str | None,
        keyword: Token | None,
        headers: Sequence[Tree],
        genes_tree: Tree | None,
        close: Token | None,
    ) -> Genome:
        inputs: tuple[str, ...] | None = None
        outputs: int | None = None
        activation = "linear"
        positions: list[tuple[str, int, int]] = []
        for header in headers:
            key, *values = header.children
            keyword_text = str(key)
            if any(k == keyword_text for k, _, _ in positions):
                raise self.error(
                    f"header '{keyword_text}' given twice; each header at most once",
                    key.line,
                    key.column,
                )
            positions.append((keyword_text, key.line, key.column))
            if key.type == "INPUTS":
                names: dict[str, None] = {}
                for v in values:
                    if v in names:
                        raise self.error(
                            f"input {str(v)!r} is declared twice in 'inputs'", v.line, v.column
                        )
                    names[str(v)] = None
                inputs = tuple(names)
            elif key.type == "OUTPUTS":
                outputs = self.integer(values[0], "'outputs'")
            else:
                activation = str(values[0])
        if genes_tree is not None:
            # `genes` holds the GENE tokens only (newlines are filtered out by the grammar).
            toks = genes_tree.children
            genes = tuple(self.gene(t) for t in toks)
            lines = tuple([t.line for t in toks])
            columns = tuple([t.column for t in toks])
        else:
            genes, lines, columns = (), (), ()
        if keyword is not None:
            line, column = keyword.line, keyword.column
        elif lines:
            line, column = lines[0], columns[0]
        else:
            line, column = 1, 1
        source = SourceMap(
            self.file,
            line,
            column,
            lines,
            columns,
            tuple(positions),
            close.line if close is not None else None,
            close.column if close is not None else None,
        )
        return Genome(genes, inputs, name, activation, outputs, source)


def _too_long(text: str) -> int | None:
    """The digits of the longest integer in ``text`` if it has more than eantlang reads
    (:func:`_int_digits`), else None."""
    longest = max((len(run) for run in _DIGITS.findall(text)), default=0)
    return longest if longest > _int_digits() else None


def _int_digits() -> int:
    """The digits of an integer read at most: :data:`~eantlang.limits.MAX_INT_DIGITS`, or
    fewer if this interpreter converts fewer (:func:`sys.set_int_max_str_digits`)."""
    python = sys.get_int_max_str_digits()
    return min(MAX_INT_DIGITS, python) if python else MAX_INT_DIGITS


_DIGITS = re.compile(r"[0-9]+", re.ASCII)


def _gene(tok: str) -> Gene:
    """The gene that one GENE token spells (the lexer has checked its form)."""
    body, _, weight = tok.partition("=")
    w = float(weight) if weight else 1.0
    head = body[0]
    if head == "N":
        ident, _, rest = body[1:].partition("/")
        arity, _, act = rest.partition(":")
        return Neuron(int(ident), int(arity), w, act or None)
    if head == "I":
        return Input(body[1:], w)
    if head == "B":
        return Bias(w)
    if body[1] == "F":
        return ForwardJumper(int(body[2:]), w)
    return RecurrentJumper(int(body[2:]), w)
