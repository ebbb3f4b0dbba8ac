"""What the language server knows of one genome text, without any LSP machinery.

:class:`Analysis` parses and validates a text once (its diagnostics are those of
:mod:`eantlang.language.diagnostics`, the same as ``eant check``) and answers an editor's questions
about a position: the gene there and its place in the integer-sum structure of the seed
paper (section 2, figure 5: value ``1 - arity``, running sum, depth, the neuron it feeds),
the neuron a jumper reads, every jumper to a neuron, a rename of a neuron id, completions,
the outline and the semantic tokens.  Jumps, references and renames are lexical (the
:func:`eantlang.language.highlight.scan` tokens within one block, grouped into gene words by
:mod:`eantlang.lsp.words`), so they work on text that does not parse yet; hover
(:mod:`eantlang.lsp.hover`) and the outline (:mod:`eantlang.lsp.outline`) need a text that
parses.

Positions are 1-based lines and columns (characters), as everywhere in eantlang; the server
converts them to the protocol's 0-based ones.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..language.diagnostics import check_text
from ..language.highlight import Token, scan
from ..limits import MAX_INT_DIGITS
from ..model import ACTIVATIONS, Genome
from . import hover as _hover
from .outline import Symbol, symbols
from .words import Span, Word, block_at, id_of, id_span, words

__all__ = ["Analysis", "Completion", "Span", "Symbol"]

#: Genomes longer than this get no zero-input values in hovers (kept cheap while typing).
CHEAP_GENES = _hover.CHEAP_GENES


@dataclass(frozen=True, slots=True)
class Completion:
    """One completion: the text inserted, its kind (``input``, ``jumper``, ``activation``,
    ``keyword``, ``neuron``) and a detail line."""

    label: str
    kind: str
    detail: str
    replace: Span | None = None


class Analysis:
    """One version of a document: parsed, validated and scanned once."""

    def __init__(self, text: str, file: str | None = None) -> None:
        self.text = text
        self.file = file
        self.genomes, self.diagnostics = check_text(text, file)
        body = text[1:] if text.startswith("\ufeff") else text  # as the parser reads it
        self._lines = body.split("\n")
        self.tokens = list(scan(body))
        self.words = list(words(self.tokens))
        # Gene index of each word that is a gene of a parsed genome: (genome, index).
        self._genes: dict[tuple[int, int], tuple[int, int]] = {}
        for g, genome in enumerate(self.genomes):
            src = genome.source
            if src is None or len(src.lines) != len(genome.genes):
                continue
            for i, (line, col) in enumerate(zip(src.lines, src.columns, strict=True)):
                self._genes[(line, col)] = (g, i)
        self._zero: dict[int, dict[int, float] | None] = {}

    # -- words and blocks --------------------------------------------------------------------

    def word_at(self, line: int, col: int) -> Word | None:
        """The gene word under ``line:col`` (the column just after a word counts too)."""
        best = None
        for w in self.words:
            h = w.head
            if h.line == line and h.col <= col <= w.tokens[-1].end_col:
                best = w
                if col < w.tokens[-1].end_col:
                    return w
        return best

    def token_at(self, line: int, col: int) -> Token | None:
        """The token under ``line:col`` (white space excluded)."""
        for tok in self.tokens:
            if tok.kind != "space" and tok.line == line and tok.col <= col < tok.end_col:
                return tok
        return None

    def gene_of(self, word: Word) -> tuple[Genome, int] | None:
        """The parsed genome and gene index a word stands for (None: the text does not parse)."""
        found = self._genes.get((word.head.line, word.head.col))
        if found is None:
            return None
        g, i = found
        return self.genomes[g], i

    def _neuron_words(self, block: int, neuron_id: int) -> list[Word]:
        return [
            w
            for w in self.words
            if w.block == block and w.head.kind == "neuron" and id_of(w) == neuron_id
        ]

    def _jumper_words(self, block: int, neuron_id: int) -> list[Word]:
        return [
            w
            for w in self.words
            if w.block == block
            and w.head.kind in ("forward", "recurrent")
            and id_of(w) == neuron_id
        ]

    # -- navigation  ---------------------------------------------------------------------------

    def definition(self, line: int, col: int) -> Span | None:
        """The neuron that the jumper under the position reads (its ``N<id>`` token)."""
        w = self.word_at(line, col)
        if w is None or w.head.kind not in ("forward", "recurrent"):
            return None
        found = self._neuron_words(w.block, id_of(w))  # type: ignore[arg-type]
        return found[0].span if found else None

    def references(self, line: int, col: int, *, declaration: bool = True) -> list[Span]:
        """Every jumper to the neuron under the position (a neuron or a jumper to it), and
        the neuron itself when ``declaration``."""
        w = self.word_at(line, col)
        if w is None:
            return []
        nid = id_of(w)
        if nid is None:
            return []
        out = [x.span for x in self._neuron_words(w.block, nid)] if declaration else []
        return out + [x.span for x in self._jumper_words(w.block, nid)]

    def rename_target(self, line: int, col: int) -> Span | None:
        """The id under the position that a rename would change (``prepareRename``)."""
        w = self.word_at(line, col)
        if w is None or id_of(w) is None:
            return None
        return id_span(w)

    def rename(self, line: int, col: int, new: str) -> list[tuple[Span, str]]:
        """The edits that give the neuron under the position (or read by the jumper under it)
        the id ``new`` (``7`` or ``N7``): the neuron and every jumper to it.  ValueError for
        an id that is no non-negative integer or is taken by another neuron of the block."""
        w = self.word_at(line, col)
        nid = None if w is None else id_of(w)
        if w is None or nid is None:
            raise ValueError("no neuron or jumper here to rename")
        text = new.strip()
        if text[:1] in ("N", "n"):
            text = text[1:]
        if not text.isdigit() or not text.isascii():
            raise ValueError(f"a neuron id is a non-negative integer, not {new!r}")
        if len(text) > MAX_INT_DIGITS:
            raise ValueError(f"a neuron id has at most {MAX_INT_DIGITS:,} digits")
        target = int(text)
        if target != nid and self._neuron_words(w.block, target):
            raise ValueError(f"neuron N{target} already exists in this genome")
        words = self._neuron_words(w.block, nid) + self._jumper_words(w.block, nid)
        return [(id_span(x), str(target)) for x in words]

    # -- hover ---------------------------------------------------------------------------------

    def hover(self, line: int, col: int) -> tuple[str, Span] | None:
        """Markdown about the gene under the position, and the gene's span."""
        w = self.word_at(line, col)
        if w is None:
            tok = self.token_at(line, col)
            text = None if tok is None else self._describe_header(tok)
            return (text, Span(tok.line, tok.col, tok.end_col)) if text else None  # type: ignore[union-attr]
        at = self.gene_of(w)
        if at is None:
            return f"`{''.join(t.text for t in w.tokens)}` (the text does not parse)", w.span
        genome, i = at
        return self._describe(genome, i), w.span

    def _describe_header(self, tok: Token) -> str | None:
        """Markdown about a header keyword or value: what the genome has against it."""
        return _hover.describe_header(self._genome_at(tok.line, tok.col), tok)

    def _genome_at(self, line: int, col: int) -> Genome | None:
        """The parsed genome whose block holds the position."""
        block = self._block_at(line, col)
        return self.genomes[block] if block < len(self.genomes) else None

    def _describe(self, genome: Genome, i: int) -> str:
        return _hover.describe(genome, i, self._zero_outputs(genome))

    def _zero_outputs(self, genome: Genome) -> dict[int, float] | None:
        """Each neuron's output on zero inputs (:func:`eantlang.lsp.hover.zero_outputs`),
        computed once per genome."""
        key = id(genome)
        if key not in self._zero:
            self._zero[key] = _hover.zero_outputs(genome)
        return self._zero[key]

    # -- completion ----------------------------------------------------------------------------

    def completions(self, line: int, col: int) -> list[Completion]:
        """What may be typed at the position: input names, jumpers to the block's neurons,
        activations, header keywords."""
        lines = self._lines
        src = lines[line - 1] if 1 <= line <= len(lines) else ""
        before = src[: col - 1]
        m = re.search(r"[^ \t\f\r#{}]*$", before)
        word = m.group() if m else ""
        start = col - len(word)
        replace = Span(line, start, col)
        block = self._block_at(line, col)
        stripped = before.lstrip()
        if stripped.startswith("activation") and " " in stripped:
            return [Completion(a, "activation", "activation", replace) for a in ACTIVATIONS]
        if re.fullmatch(r"N[0-9]+/[0-9]+:[A-Za-z_0-9]*", word):
            head = word[: word.index(":") + 1]
            return [
                Completion(head + a, "activation", f"activation {a}", replace)
                for a in ACTIVATIONS
                if (head + a).startswith(word)
            ]
        out: list[Completion] = []
        if word == "" or word.startswith("I"):
            for name in self._inputs_of(block):
                out.append(Completion(f"I{name}", "input", f"network input {name}", replace))
        if word == "" or word.startswith("J"):
            for nid, where in self._neurons_of(block):
                out.append(
                    Completion(
                        f"JF{nid}", "jumper", f"this step's output of N{nid} ({where})", replace
                    )
                )
                out.append(
                    Completion(
                        f"JR{nid}", "jumper", f"last step's output of N{nid} ({where})", replace
                    )
                )
        if word == "" or word.startswith("B"):
            out.append(Completion("B", "bias", "bias: a constant input of value 1", replace))
        if word == "" or word.startswith("N"):
            ids = [nid for nid, _ in self._neurons_of(block)]
            free = max(ids, default=-1) + 1
            out.append(
                Completion(f"N{free}/", "neuron", f"a new neuron (N{free} is unused)", replace)
            )
        if word and word[0].islower() and not stripped[len(word) :].strip():
            for key in ("genome", "inputs", "outputs", "activation"):
                if key.startswith(word):
                    out.append(
                        Completion(
                            key, "keyword", "header" if key != "genome" else "block", replace
                        )
                    )
        return [c for c in out if c.label.startswith(word)]

    def _block_at(self, line: int, col: int) -> int:
        return block_at(self.tokens, line, col)

    def _inputs_of(self, block: int) -> list[str]:
        if block < len(self.genomes):
            return list(self.genomes[block].inputs)
        names: dict[str, None] = {}
        b = -1
        declared: list[str] = []
        for tok in self.tokens:
            if tok.kind == "keyword" and tok.text == "genome":
                b += 1
            if max(b, 0) != block:
                continue
            if tok.kind == "declared":
                declared.append(tok.text)
            elif tok.kind == "input":
                names[tok.text[1:]] = None
        return declared or list(names)

    def _neurons_of(self, block: int) -> list[tuple[int, str]]:
        out = []
        seen = set()
        for w in self.words:
            if w.block == block and w.head.kind == "neuron":
                nid = id_of(w)
                if nid is not None and nid not in seen:
                    seen.add(nid)
                    out.append((nid, f"line {w.head.line}"))
        return out

    # -- outline and colours -------------------------------------------------------------------

    def symbols(self) -> list[Symbol]:
        """The outline: each genome, its output neurons, their neurons, as nested symbols."""
        return symbols(self.genomes, self._lines)

    def semantic_tokens(self) -> list[tuple[int, int, int, str]]:
        """``(line, col, length, kind)`` of every token worth colouring, in order (length in
        characters)."""
        return [(t.line, t.col, len(t.text), t.kind) for t in self.tokens if t.kind != "space"]
