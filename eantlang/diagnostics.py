"""Diagnostics: one object for every problem of a genome text, as a compiler reports them.

A :class:`Diagnostic` is a problem of the language contract (``shared/spec/genome-language.md``,
"Validity": the integer-sum rule of the seed paper, figure 5, and the rules around it) or a
syntax error, with the span of text it is about, its stable code, its message and, where one
helps, a ``help`` line (did you mean ``touch``?, the form a gene must have, the arity a
neuron was probably meant to have).  The same object feeds the three places problems are
shown: the command line (:meth:`Diagnostic.render`, a caret excerpt under the contract's
first line ``FILE:LINE:COL: error[CODE]: message``), ``eant check --format json``
(:meth:`Diagnostic.as_json`) and the language server (``eantlang.lsp``).

Positions are 1-based lines and columns as the parser counts them (a column is one
character); the end of a span is exclusive: ``end_col`` is the column just after it.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from .errors import GenomeSyntaxError, Problem
from .model import (
    ACTIVATIONS,
    ForwardJumper,
    Genome,
    Input,
    Neuron,
    RecurrentJumper,
)
from .parser import loads
from .validate import problems

__all__ = [
    "Diagnostic",
    "Fix",
    "check_text",
    "diagnose",
    "excerpt",
    "from_problem",
    "from_syntax_error",
    "word_end",
]

#: What ends a word of the language (the grammar's white space, comments and braces).
_SEPARATORS = frozenset(" \t\f\r\n#{}")


@dataclass(frozen=True, slots=True)
class Fix:
    """A suggested edit: replace ``line:col`` .. ``line:end_col`` (exclusive) by ``text``."""

    line: int
    col: int
    end_col: int
    text: str

    def as_json(self) -> dict:
        """The edit as a JSON object."""
        return {
            "line": self.line,
            "col": self.col,
            "end": {"line": self.line, "col": self.end_col},
            "text": self.text,
        }


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One problem, located by a span of the text: ``line:col`` up to ``end_line:end_col``
    (exclusive), 1-based.  ``code`` is a problem code of the contract; ``help`` is one
    sentence that says how to fix it, or None."""

    code: str
    message: str
    file: str | None = None
    line: int = 1
    col: int = 1
    end_line: int = 1
    end_col: int = 1
    help: str | None = None
    severity: str = "error"
    #: The edit that the help suggests, when it suggests one (an editor's quick fix).
    fix: Fix | None = None

    def location(self) -> str:
        """``FILE:LINE:COL`` (``<genome>`` for no file)."""
        return f"{self.file if self.file is not None else '<genome>'}:{self.line}:{self.col}"

    def __str__(self) -> str:
        """The contract's one line: ``FILE:LINE:COL: error[CODE]: message``."""
        return f"{self.location()}: {self.severity}[{self.code}]: {self.message}"

    def render(self, text: str | None = None) -> str:
        """The contract's line, then the source line with a caret under the span (when
        ``text`` is given), then ``help: ...`` (when there is help); no final newline."""
        parts = [str(self)]
        if text is not None:
            shown = excerpt(text, self.line, self.col, self.end_line, self.end_col)
            if shown:
                parts.append(shown)
        if self.help:
            parts.append(f"help: {self.help}")
        return "\n".join(parts)

    def as_json(self) -> dict:
        """The diagnostic as a JSON object (``eant check --format json``)."""
        return {
            "file": self.file,
            "line": self.line,
            "col": self.col,
            "end": {"line": self.end_line, "col": self.end_col},
            "code": self.code,
            "severity": self.severity,
            "message": self.message,
            "help": self.help,
            "fix": self.fix.as_json() if self.fix is not None else None,
        }


# -- spans -------------------------------------------------------------------------------------


def _lines(text: str) -> list[str]:
    # As the parser counts lines: only "\n" ends one; a byte-order mark is no column.
    if text.startswith("\ufeff"):
        text = text[1:]
    return text.split("\n")


def word_end(text_lines: Sequence[str], line: int, col: int) -> int:
    """The column just after the word of the language that starts at ``line:col``."""
    if not 1 <= line <= len(text_lines):
        return col + 1
    src = text_lines[line - 1]
    k = col - 1
    while k < len(src) and src[k] not in _SEPARATORS:
        k += 1
    return max(k + 1, col + 1)


def _line_end(text_lines: Sequence[str], line: int, col: int) -> int:
    """The column just after the text of ``line`` from ``col`` on, without a comment."""
    if not 1 <= line <= len(text_lines):
        return col + 1
    src = text_lines[line - 1]
    cut = src.find("#")
    body = (src if cut < 0 else src[:cut]).rstrip(" \t\f\r")
    return max(len(body) + 1, col + 1)


def excerpt(
    text: str, line: int, col: int, end_line: int | None = None, end_col: int | None = None
) -> str:
    """The source line ``line`` of ``text`` with carets under ``col`` .. ``end_col``
    (to the end of the line for a span that runs on), behind a gutter with the line number.
    Empty when the line is not in the text."""
    lines = _lines(text)
    if not 1 <= line <= len(lines):
        return ""
    raw = lines[line - 1].rstrip("\r")
    # One column per character: tabs and other blanks show as one space, so that the
    # caret stays under the column reported.
    src = "".join(" " if ch.isspace() or not ch.isprintable() else ch for ch in raw)
    stop = end_col if end_line in (None, line) and end_col is not None else len(src) + 1
    width = max(stop - col, 1)
    number = str(line)
    pad = " " * len(number)
    return f" {number} | {src}".rstrip() + f"\n {pad} | {' ' * max(col - 1, 0)}{'^' * width}"


# -- from the parser and the validator -------------------------------------------------------


def from_syntax_error(exc: GenomeSyntaxError, text: str | None = None) -> Diagnostic:
    """The diagnostic of a syntax error (its span: the word at the error's position)."""
    lines = _lines(text) if text is not None else []
    end = word_end(lines, exc.line, exc.column) if text is not None else exc.column + 1
    word = ""
    if text is not None and 1 <= exc.line <= len(lines):
        word = lines[exc.line - 1][exc.column - 1 : end - 1]
    help_ = _syntax_help(word, exc.message)
    fix = None
    suggested = _suggested(help_)
    if suggested is not None and word:
        fix = Fix(exc.line, exc.column, end, suggested)
    return Diagnostic(
        "syntax", exc.message, exc.file, exc.line, exc.column, exc.line, end, help_, fix=fix
    )


def from_problem(
    problem: Problem, genome: Genome | None = None, text: str | None = None
) -> Diagnostic:
    """The diagnostic of a validation problem of ``genome`` (read from ``text``).

    Without the genome or the text, the span is one column at the problem's position.
    """
    line = problem.line if problem.line is not None else 1
    col = problem.column if problem.column is not None else 1
    lines = _lines(text) if text is not None else []
    index = problem.index
    help_ = None
    if genome is not None:
        if problem.code == "outputs":
            culprit, help_ = _outputs_culprit(genome)
            if culprit is not None:
                index = culprit
                pos = genome.position(culprit)
                if pos[0] is not None:
                    line, col = pos  # type: ignore[assignment]
        else:
            help_ = _help(problem, genome)
    if text is None:
        end = col + 1
    elif index is None and problem.code in ("outputs", "unknown-activation"):
        end = _line_end(lines, line, col)  # the header and its value
    else:
        end = word_end(lines, line, col)
    fix = None
    if text is not None and genome is not None:
        fix = _fix(problem.code, genome, index, lines, line, col, end, help_)
    return Diagnostic(
        problem.code, problem.message, problem.file, line, col, line, end, help_, fix=fix
    )


def _suggested(help_: str | None) -> str | None:
    """The code that a help suggests: ``did you mean `X`?`` or ``write `X```."""
    if not help_:
        return None
    m = re.search(r"(?:did you mean|write) `([^`]+)`", help_)
    return m.group(1) if m else None


def _fix(
    code: str,
    genome: Genome,
    index: int | None,
    lines: Sequence[str],
    line: int,
    col: int,
    end: int,
    help_: str | None,
) -> Fix | None:
    """The edit that ``help_`` suggests for a problem at ``line:col`` .. ``end``."""
    new = _suggested(help_)
    if new is None:
        return None
    word = lines[line - 1][col - 1 : end - 1] if 1 <= line <= len(lines) else ""
    head = word.partition("=")[0]  # the gene without its weight, which a fix keeps
    if code == "unknown-activation":
        if index is None:  # the header's value: the last word before the comment
            src = lines[line - 1]
            body = src.split("#", 1)[0].rstrip()
            start = len(body) - len(body.split()[-1]) + 1
            return Fix(line, start, len(body) + 1, new)
        cut = head.find(":")
        return Fix(line, col + cut + 1, col + len(head), new) if cut >= 0 else None
    if code in ("unknown-input", "unknown-source", "outputs", "incomplete"):
        if code in ("outputs", "incomplete") and not head.startswith("N"):
            return None
        if code == "unknown-source":
            new = new.split(" ", 1)[0]
        return Fix(line, col, col + len(head), new)
    return None


def check_text(text: str, file: str | None = None) -> tuple[list[Genome], list[Diagnostic]]:
    """Parse and validate ``text``: its genomes (none when it does not parse) and every
    diagnostic, in source order."""
    try:
        genomes = loads(text, file=file)
    except GenomeSyntaxError as exc:
        return [], [from_syntax_error(exc, text)]
    found = [d for g in genomes for d in diagnose(g, text)]
    found.sort(key=lambda d: (d.line, d.col))
    return genomes, found


def diagnose(genome: Genome, text: str | None = None) -> list[Diagnostic]:
    """The diagnostics of every problem of ``genome`` (read from ``text``), in the
    validator's order."""
    return [from_problem(p, genome, text) for p in problems(genome)]


# -- help ------------------------------------------------------------------------------------


def _did_you_mean(
    word: str, choices: Iterable[str], spell=lambda c: f"`{c}`", cutoff: float = 0.6
) -> str | None:
    choices = list(choices)
    close = difflib.get_close_matches(word, choices, n=1, cutoff=cutoff)
    if not close:
        # Case slips (``ITouch`` for ``touch``) are what difflib scores lowest.
        lowered = {c.lower(): c for c in choices}
        if word.lower() in lowered:
            close = [lowered[word.lower()]]
    return f"did you mean {spell(close[0])}?" if close else None


def _respell(gene: Neuron, arity: int) -> str:
    text = f"N{gene.id}/{arity}"
    if gene.activation is not None:
        text += f":{gene.activation}"
    return text


def _help(problem: Problem, genome: Genome) -> str | None:
    code, i = problem.code, problem.index
    genes = genome.genes
    s = genome.structure
    gene = genes[i] if i is not None and 0 <= i < len(genes) else None
    if code == "unknown-input" and type(gene) is Input:
        hint = _did_you_mean(gene.name, genome.inputs, lambda c: f"`I{c}`")
        declare = f"add `{gene.name}` to the block's `inputs` header"
        return f"{hint} (or {declare})" if hint else declare
    if code == "unknown-activation":
        name = gene.activation if type(gene) is Neuron else genome.activation
        hint = _did_you_mean(str(name), ACTIVATIONS)
        return hint or "the activations are " + ", ".join(ACTIVATIONS)
    if code == "unknown-source" and type(gene) in (ForwardJumper, RecurrentJumper):
        kind = "JF" if type(gene) is ForwardJumper else "JR"
        ids = [str(k) for k in s.neurons]
        # Ids are short: two swapped digits (31 for 13) score only 0.5.
        hint = _did_you_mean(
            str(gene.source), ids, lambda c: f"`{kind}{c}` (reads N{c})", cutoff=0.5
        )
        known = ", ".join(f"N{k}" for k in s.neurons) or "none"
        return hint or f"the genome's neurons are {known}"
    if code == "duplicate-id" and type(gene) is Neuron:
        free = max(s.neurons, default=-1) + 1
        return f"give this neuron an unused id, e.g. `N{free}/{gene.arity}`"
    if code == "arity" and type(gene) is Neuron:
        return f"a neuron has at least one input: `{_respell(gene, 1)}` reads the gene after it"
    if code == "incomplete" and type(gene) is Neuron:
        have = len(s.children[i])
        if have and i == max(s.incomplete):
            return (
                f"{gene.signature} gets {have} input{'s' * (have != 1)} before the genome ends: "
                f"write `{_respell(gene, have)}`, or add the missing "
                f"input{'s' * (gene.arity - have > 1)}"
            )
        return None
    if code == "orphan" and i is not None:
        return _orphan_help(genome, i)
    if code == "forward-depth" and type(gene) is ForwardJumper:
        return (
            f"a forward jumper reads a deeper neuron; to read N{gene.source} from here, use a "
            f"recurrent jumper `JR{gene.source}` (its previous step's output)"
        )
    if code == "non-finite":
        return "weights are finite decimal numbers; this one reads as infinity or NaN"
    if code == "empty":
        return "a genome needs at least one neuron with its inputs, e.g. `N0/1 Ix`"
    return None


def _orphan_help(genome: Genome, i: int) -> str:
    """Orphans right after a complete sub-genome: the neuron that was probably meant to read
    them (``N0/2 Ix Iy Iz``: N0/3) -- the deepest one that closes just before them on the
    orphan's line, else the output neuron before them."""
    s, genes = genome.structure, genome.genes
    run = i
    while run - 1 in s.orphans:
        run -= 1
    before = [o for o in s.outputs if s.end[o] == run]
    if not before:
        if not s.outputs or s.outputs[0] > i:
            return "a genome starts with a neuron, e.g. `N0/1` before this gene"
        return "every gene outside a neuron's inputs must be a neuron (an output)"
    if run != i:
        return "the genes before this one stand outside every sub-network too"
    chain = [before[0]]
    while True:
        kids = s.children[chain[-1]]
        if kids and type(genes[kids[-1]]) is Neuron and s.end[kids[-1]] == run:
            chain.append(kids[-1])
        else:
            break
    line, _ = genome.position(i)
    same = [n for n in chain if line is not None and genome.position(n)[0] == line]
    culprit = same[-1] if same else chain[0]
    k = 1
    while i + k < len(genes) and (i + k) in s.orphans:
        k += 1
    neuron = genes[culprit]
    return (
        f"{neuron.signature} is complete before this gene; if it should read "
        f"{'it' if k == 1 else f'these {k} genes'}, write `{_respell(neuron, neuron.arity + k)}`"
    )


def _outputs_culprit(genome: Genome) -> tuple[int | None, str | None]:
    """The neuron that takes the wrong number of inputs when the ``outputs`` header does
    not match, as the layout of the text shows it, and the help; (None, help) when no
    neuron can be told."""
    s = genome.structure
    genes = genome.genes
    declared = genome.outputs or 0
    have = len(s.outputs)
    src = genome.source
    if src is None or len(src.lines) != len(genes):
        return None, None

    def first_on_line(i: int) -> bool:
        return i == 0 or src.lines[i - 1] != src.lines[i]

    def line_indent(i: int) -> int:
        j = i
        while j > 0 and src.lines[j - 1] == src.lines[i]:
            j -= 1
        return src.columns[j]

    if declared > have:
        # A neuron that starts a line no deeper than the line of the neuron it feeds looks
        # like an output of its own: the neuron it feeds takes one input too many.
        for c, gene in enumerate(genes):
            p = s.parent[c]
            if (
                type(gene) is Neuron
                and p is not None
                and first_on_line(c)
                and src.lines[p] < src.lines[c]
                and src.columns[c] <= line_indent(p)
            ):
                parent = genes[p]
                k = s.children[p].index(c) + 1
                fix = (
                    f"; if N{gene.id} starts an output of its own, write "
                    f"`{_respell(parent, k - 1)}`"
                    if k == len(s.children[p]) and k > 1
                    else ""
                )
                return p, (
                    f"{parent.signature} takes N{gene.id} (line {src.lines[c]}) as its "
                    f"input {k} of {parent.arity}{fix}"
                )
        return None, _outputs_listing(genome)
    if declared < have:
        # An output neuron that shares a line with the output before it looks like one of
        # that neuron's inputs: the neuron before takes one input too few.
        for k in range(1, have):
            o, before = s.outputs[k], s.outputs[k - 1]
            if not first_on_line(o):
                neuron = genes[before]
                return before, (
                    f"{neuron.signature} is complete before N{genes[o].id} on the same line, "
                    f"which so starts output {k + 1}; if it is an input of "
                    f"N{neuron.id}, write `{_respell(neuron, neuron.arity + 1)}`"
                )
        return None, _outputs_listing(genome)
    return None, None


def _outputs_listing(genome: Genome) -> str | None:
    s, genes = genome.structure, genome.genes
    if not s.outputs:
        return None
    shown = []
    for o in s.outputs[:6]:
        line, _ = genome.position(o)
        shown.append(f"N{genes[o].id}" + (f" (line {line})" if line is not None else ""))
    more = ", ..." if len(s.outputs) > 6 else ""
    return "the output neurons are " + ", ".join(shown) + more


_GENE = re.compile(
    r"(N[0-9]+/[0-9]+(:[A-Za-z_][A-Za-z0-9_]*)?|I[A-Za-z_][A-Za-z0-9_]*|B|JF[0-9]+|JR[0-9]+)"
    r"(=-?([0-9]+(\.[0-9]+)?|\.[0-9]+)([eE][+-]?[0-9]+)?)?"
)

#: The form of each kind of gene (contract, "Genes"), by first letter.
FORMS = {
    "N": "a neuron is `N<id>/<arity>[:<activation>][=<weight>]`, e.g. `N2/4=0.2`",
    "I": "an input gene is `I<name>[=<weight>]`, e.g. `Ix=0.1`",
    "B": "a bias gene is `B[=<weight>]`, e.g. `B=0.3`",
    "J": "a jumper is `JF<id>[=<weight>]` or `JR<id>[=<weight>]`, e.g. `JF3=0.3`",
}


def _repairs(word: str) -> Iterable[str]:
    """Near spellings of ``word`` that are genes (first letters' case, weights' slips)."""
    body, eq, weight = word.partition("=")
    bodies = [body, body[:1].upper() + body[1:], body[:2].upper() + body[2:]]
    if body[:1].upper() == "N" and "/" not in body:
        bodies.append(body[:1].upper() + body[1:] + "/1")
    weights = [weight]
    if eq:
        w = weight
        if w.startswith("+"):
            w = w[1:]
        if w.endswith("."):
            w += "0"
        w = re.sub(r"\.(?=[eE])", ".0", w)
        if w.startswith("-."):
            w = "-0" + w[1:]
        weights.append(w)
    for b in bodies:
        for w in weights:
            yield b + (eq + w if eq else "")


def _syntax_help(word: str, message: str) -> str | None:
    if not word:
        return None
    headers = ("genome", "inputs", "outputs", "activation")
    if word[0].islower() and word not in headers:
        hint = _did_you_mean(word, headers)
        if hint:
            return hint
    for candidate in _repairs(word):
        if candidate != word and _GENE.fullmatch(candidate):
            return f"did you mean `{candidate}`?"
    _, eq, weight = word.partition("=")
    if eq and weight.lstrip("+-").lower() in ("inf", "infinity", "nan"):
        return "weights are finite decimal numbers: no `inf` or `nan`"
    if word[0] in FORMS and word[0] != "I" and "invalid gene" not in message:
        return FORMS[word[0]]
    return None
