"""What the language server knows of one genome text, without any LSP machinery.

:class:`Analysis` parses and validates a text once (its diagnostics are those of
:mod:`eantlang.diagnostics`, the same as ``eant check``) and answers an editor's questions
about a position: the gene there and its place in the integer-sum structure of the seed
paper (section 2, figure 5: value ``1 - arity``, running sum, depth, the neuron it feeds),
the neuron a jumper reads, every jumper to a neuron, a rename of a neuron id, completions,
the outline and the semantic tokens.  Jumps, references and renames are lexical (the
:func:`eantlang.highlight.scan` tokens within one block), so they work on text that does not
parse yet; hover needs a text that parses.

Positions are 1-based lines and columns (characters), as everywhere in eantlang; the server
converts them to the protocol's 0-based ones.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterator
from dataclasses import dataclass, field

from ..diagnostics import check_text, word_end
from ..errors import EantError
from ..highlight import Token, scan
from ..model import ACTIVATIONS, Bias, ForwardJumper, Genome, Input, Neuron, RecurrentJumper

__all__ = ["Analysis", "Completion", "Span", "Symbol"]

#: Genomes longer than this get no zero-input values in hovers (kept cheap while typing).
CHEAP_GENES = 5000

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
class Completion:
    """One completion: the text inserted, its kind (``input``, ``jumper``, ``activation``,
    ``keyword``, ``neuron``) and a detail line."""

    label: str
    kind: str
    detail: str
    replace: Span | None = None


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


@dataclass(frozen=True, slots=True)
class _Word:
    """The tokens of one gene (or other word) and the block it stands in."""

    block: int
    tokens: tuple[Token, ...]

    @property
    def head(self) -> Token:
        return self.tokens[0]

    @property
    def span(self) -> Span:
        return Span(self.head.line, self.head.col, self.tokens[-1].end_col)


class Analysis:
    """One version of a document: parsed, validated and scanned once."""

    def __init__(self, text: str, file: str | None = None) -> None:
        self.text = text
        self.file = file
        self.genomes, self.diagnostics = check_text(text, file)
        body = text[1:] if text.startswith("\ufeff") else text  # as the parser reads it
        self._lines = body.split("\n")
        self.tokens = list(scan(body))
        self.words = list(self._words())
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

    def _words(self) -> Iterator[_Word]:
        block = 0
        seen_genome = False
        run: list[Token] = []
        for tok in self.tokens:
            if tok.kind in _GENE_PARTS and tok.kind not in _GENE_HEADS and run:
                run.append(tok)
                continue
            if run:
                yield _Word(block, tuple(run))
                run = []
            if tok.kind == "keyword" and tok.text == "genome":
                block += 1 if seen_genome else 0
                seen_genome = True
            if tok.kind in _GENE_HEADS:
                run = [tok]
        if run:
            yield _Word(block, tuple(run))

    def word_at(self, line: int, col: int) -> _Word | None:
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

    def gene_of(self, word: _Word) -> tuple[Genome, int] | None:
        """The parsed genome and gene index a word stands for (None: the text does not parse)."""
        found = self._genes.get((word.head.line, word.head.col))
        if found is None:
            return None
        g, i = found
        return self.genomes[g], i

    def _neuron_words(self, block: int, neuron_id: int) -> list[_Word]:
        return [
            w
            for w in self.words
            if w.block == block and w.head.kind == "neuron" and int(w.head.text[1:]) == neuron_id
        ]

    def _jumper_words(self, block: int, neuron_id: int) -> list[_Word]:
        return [
            w
            for w in self.words
            if w.block == block
            and w.head.kind in ("forward", "recurrent")
            and int(w.head.text[2:]) == neuron_id
        ]

    @staticmethod
    def _id_of(word: _Word) -> int | None:
        h = word.head
        if h.kind == "neuron":
            return int(h.text[1:])
        if h.kind in ("forward", "recurrent"):
            return int(h.text[2:])
        return None

    @staticmethod
    def _id_span(word: _Word) -> Span:
        h = word.head
        skip = 1 if h.kind == "neuron" else 2
        return Span(h.line, h.col + skip, h.end_col)

    # -- navigation ---------------------------------------------------------------------------

    def definition(self, line: int, col: int) -> Span | None:
        """The neuron that the jumper under the position reads (its ``N<id>`` token)."""
        w = self.word_at(line, col)
        if w is None or w.head.kind not in ("forward", "recurrent"):
            return None
        found = self._neuron_words(w.block, self._id_of(w))  # type: ignore[arg-type]
        return found[0].span if found else None

    def references(self, line: int, col: int, *, declaration: bool = True) -> list[Span]:
        """Every jumper to the neuron under the position (a neuron or a jumper to it), and
        the neuron itself when ``declaration``."""
        w = self.word_at(line, col)
        if w is None:
            return []
        nid = self._id_of(w)
        if nid is None:
            return []
        out = [x.span for x in self._neuron_words(w.block, nid)] if declaration else []
        return out + [x.span for x in self._jumper_words(w.block, nid)]

    def rename_target(self, line: int, col: int) -> Span | None:
        """The id under the position that a rename would change (``prepareRename``)."""
        w = self.word_at(line, col)
        if w is None or self._id_of(w) is None:
            return None
        return self._id_span(w)

    def rename(self, line: int, col: int, new: str) -> list[tuple[Span, str]]:
        """The edits that give the neuron under the position (or read by the jumper under it)
        the id ``new`` (``7`` or ``N7``): the neuron and every jumper to it.  ValueError for
        an id that is no non-negative integer or is taken by another neuron of the block."""
        w = self.word_at(line, col)
        nid = None if w is None else self._id_of(w)
        if w is None or nid is None:
            raise ValueError("no neuron or jumper here to rename")
        text = new.strip()
        if text[:1] in ("N", "n"):
            text = text[1:]
        if not text.isdigit() or not text.isascii():
            raise ValueError(f"a neuron id is a non-negative integer, not {new!r}")
        target = int(text)
        if target != nid and self._neuron_words(w.block, target):
            raise ValueError(f"neuron N{target} already exists in this genome")
        words = self._neuron_words(w.block, nid) + self._jumper_words(w.block, nid)
        return [(self._id_span(x), str(target)) for x in words]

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
        genome = self._genome_at(tok.line, tok.col)
        if tok.kind == "activation-name" or (tok.kind == "keyword" and tok.text == "activation"):
            return "activations: " + ", ".join(f"`{a}`" for a in ACTIVATIONS)
        if genome is None:
            return None
        if tok.kind == "count" or (tok.kind == "keyword" and tok.text == "outputs"):
            s = genome.structure
            names = ", ".join(
                f"`N{genome.genes[o].id}` ({self._where(genome, o)})" for o in s.outputs[:8]
            )
            more = ", ..." if len(s.outputs) > 8 else ""
            return f"the genome has {len(s.outputs)} output neuron{'s' * (len(s.outputs) != 1)}" + (
                f": {names}{more}" if names else ""
            )
        if tok.kind == "declared" or (tok.kind == "keyword" and tok.text == "inputs"):
            rows = [f"{k}: `{name}`" for k, name in enumerate(genome.inputs)]
            return "network inputs, in the order values are fed: " + ", ".join(rows)
        return None

    def _genome_at(self, line: int, col: int) -> Genome | None:
        """The parsed genome whose block holds the position."""
        block = self._block_at(line, col)
        return self.genomes[block] if block < len(self.genomes) else None

    def _describe(self, genome: Genome, i: int) -> str:
        genes, s = genome.genes, genome.structure
        gene = genes[i]
        running = sum(g.value for g in genes[: i + 1])
        depth = s.depth[i]
        parent = s.parent[i]
        kind = {
            Neuron: "neuron",
            Input: "input",
            Bias: "bias",
            ForwardJumper: "forward jumper",
            RecurrentJumper: "recurrent jumper",
        }[type(gene)]
        head = f"**{kind}** `{_spell(gene)}`"
        facts = [
            f"value {_signed(gene.value)}",
            f"running sum {_signed(running)}",
            f"depth {depth}" if depth is not None else "outside every sub-network",
        ]
        lines = [head, " · ".join(facts)]
        if parent is not None:
            p = genes[parent]
            k = s.children[parent].index(i) + 1
            lines.append(f"input {k} of {p.arity} of `N{p.id}` ({self._where(genome, parent)})")
        elif type(gene) is Neuron and i in s.outputs:
            lines.append(f"output {s.outputs.index(i)} of the network")
        if type(gene) is Neuron:
            act = genome.activation_of(i)
            end = s.end[i]
            size = end - i
            first, last = genome.position(i)[0], genome.position(end - 1)[0]
            where = f"lines {first}–{last}" if first != last else f"line {first}"
            lines.append(
                f"activation `{act}` · weight {gene.weight!r} · sub-genome of {size} "
                f"gene{'s' * (size != 1)} ({where})"
            )
            zero = self._zero_outputs(genome)
            if zero is not None and gene.id in zero:
                lines.append(f"on zero inputs (first step): o = {zero[gene.id]:.6g}")
        elif type(gene) in (ForwardJumper, RecurrentJumper):
            src = s.neurons.get(gene.source)
            if src is None:
                lines.append(f"reads N{gene.source}, which the genome does not have")
            else:
                when = "this step's" if type(gene) is ForwardJumper else "the previous step's"
                lines.append(
                    f"reads {when} output of `N{gene.source}` ({self._where(genome, src)}, "
                    f"depth {s.depth[src]})"
                )
        elif type(gene) is Input and gene.name in genome.inputs:
            lines.append(f"network input {genome.inputs.index(gene.name)} of {len(genome.inputs)}")
        lines.append(f"weight {gene.weight!r}" if type(gene) is not Neuron else "")
        return "\n\n".join(x for x in lines if x)

    @staticmethod
    def _where(genome: Genome, index: int) -> str:
        line, col = genome.position(index)
        return f"line {line}, column {col}" if line is not None else f"gene {index}"

    def _zero_outputs(self, genome: Genome) -> dict[int, float] | None:
        """Each neuron's output ``o`` at the first step with every input 0, for valid genomes
        of at most :data:`CHEAP_GENES` genes (else None)."""
        key = id(genome)
        if key in self._zero:
            return self._zero[key]
        result = None
        if len(genome.genes) <= CHEAP_GENES and genome.is_valid:
            try:
                result = _zero_step(genome)
            except (EantError, ValueError, OverflowError):  # pragma: no cover - defensive
                result = None
        self._zero[key] = result
        return result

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
        block = 0
        for tok in self.tokens:
            if (tok.line, tok.col) > (line, col):
                break
            if tok.kind == "keyword" and tok.text == "genome":
                block += 1
        return max(block - 1, 0)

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
                nid = int(w.head.text[1:])
                if nid not in seen:
                    seen.add(nid)
                    out.append((nid, f"line {w.head.line}"))
        return out

    # -- outline and colours -------------------------------------------------------------------

    def symbols(self) -> list[Symbol]:
        """The outline: each genome, its output neurons, their neurons, as nested symbols."""
        out: list[Symbol] = []
        lines = self._lines
        for g, genome in enumerate(self.genomes):
            src = genome.source
            if src is None or len(src.lines) != len(genome.genes):
                continue
            genes, s = genome.genes, genome.structure

            gene_span = functools.partial(self._gene_span, genome, lines)
            extent = functools.partial(self._extent, genome, lines)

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

    @staticmethod
    def _gene_span(genome: Genome, lines: list[str], i: int) -> Span:
        line, col = genome.source.lines[i], genome.source.columns[i]  # type: ignore[union-attr]
        return Span(line, col, word_end(lines, line, col))

    @classmethod
    def _extent(cls, genome: Genome, lines: list[str], i: int) -> Span:
        """From neuron ``i`` to the end of its sub-genome."""
        a = cls._gene_span(genome, lines, i)
        b = cls._gene_span(genome, lines, genome.structure.end[i] - 1)
        return Span(a.line, a.col, b.end_col, b.line)

    def semantic_tokens(self) -> list[tuple[int, int, int, str]]:
        """``(line, col, length, kind)`` of every token worth colouring, in order (length in
        characters)."""
        return [(t.line, t.col, len(t.text), t.kind) for t in self.tokens if t.kind != "space"]


def _spell(gene: object) -> str:
    from ..printer import gene_text

    try:
        return gene_text(gene)  # type: ignore[arg-type]
    except EantError:  # a weight no text can spell (1e999 reads as infinity)
        return repr(gene)


def _signed(v: int) -> str:
    return f"−{-v}" if v < 0 else str(v)


def _zero_step(genome: Genome) -> dict[int, float]:
    """Every neuron's ``o`` at the first time step with all inputs 0 (recurrent state 0):
    the contract's evaluation rules, over the tree with an explicit stack."""
    act = _activations()
    genes, s = genome.genes, genome.structure
    o: dict[int, float] = {}  # gene index -> o

    def contribution(c: int) -> float | None:
        g = genes[c]
        kind = type(g)
        if kind is Neuron:
            return o[c] * g.weight if c in o else None
        if kind is Input or kind is RecurrentJumper:
            return 0.0
        if kind is Bias:
            return g.weight
        src = s.neurons[g.source]
        return o[src] * g.weight if src in o else None

    pending = [i for i in reversed(range(len(genes))) if type(genes[i]) is Neuron]
    stack = list(pending)
    guard = 0
    while stack:
        guard += 1
        if guard > 20 * len(genes) + 100:  # pragma: no cover - valid genomes never loop
            break
        i = stack[-1]
        if i in o:
            stack.pop()
            continue
        total = 0.0
        missing = None
        for c in s.children[i]:
            v = contribution(c)
            if v is None:
                g = genes[c]
                missing = c if type(g) is Neuron else s.neurons[g.source]
                break
            total += v
        if missing is not None:
            stack.append(missing)
            continue
        o[i] = act(genome.activation_of(i))(total)
        stack.pop()
    return {genes[i].id: v for i, v in o.items()}


def _activations():
    try:
        from ..evaluation import activation_function  # type: ignore[attr-defined]
    except ImportError:
        from ..interpreter import activation_function
    return activation_function
