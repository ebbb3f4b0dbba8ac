"""Diagnostics: one object for every problem of a genome text, as a compiler reports them.

A :class:`Diagnostic` is a problem of the genome language (``docs/language.md``, "Problems":
the integer-sum rule of the seed paper, figure 5, and the rules around it) or a
syntax error, with the span of text it is about, its stable code, its message and, where one
helps, a ``help`` line (did you mean ``touch``?, the form a gene must have, the arity a
neuron was probably meant to have).  The same object feeds the three places problems are
shown: the command line (:meth:`Diagnostic.render`, a caret excerpt under the contract's
first line ``FILE:LINE:COL: error[CODE]: message``), ``eant check --format json``
(:meth:`Diagnostic.as_json`) and the language server (``eantlang.lsp``).  The help lines
themselves are built in :mod:`eantlang.language.hints`.

Positions are 1-based lines and columns as the parser counts them (a column is one
character); the end of a span is exclusive: ``end_col`` is the column just after it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..errors import GenomeSyntaxError, Problem
from ..model import Genome
from .codes import record
from .hints import outputs_culprit, suggested, syntax_help
from .parser import SEPARATORS, loads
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
    while k < len(src) and src[k] not in SEPARATORS:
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
    fix = None
    if exc.code == "too-long":
        help_: str | None = (
            "ids need only differ from each other, and no genome has that many inputs or outputs"
        )
    else:
        help_ = syntax_help(word, exc.message)
        new = suggested(help_)
        if new is not None and word:
            fix = Fix(exc.line, exc.column, end, new)
    return Diagnostic(
        exc.code, exc.message, exc.file, exc.line, exc.column, exc.line, end, help_, fix=fix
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
    kind = record(problem.code)
    if genome is not None:
        if problem.code == "outputs":
            # The neuron to blame, as the layout of the text shows it: the span moves there.
            culprit, help_ = outputs_culprit(genome)
            if culprit is not None:
                index = culprit
                pos = genome.position(culprit)
                if pos[0] is not None:
                    line, col = pos  # type: ignore[assignment]
        elif kind.help is not None:
            help_ = kind.help(problem, genome)
    if text is None:
        end = col + 1
    elif index is None and kind.span == "line":
        end = _line_end(lines, line, col)  # the header and its value
    else:
        end = word_end(lines, line, col)
    fix = None
    if text is not None and genome is not None and kind.fix is not None:
        fix = _fix(kind.fix, index, lines, line, col, end, help_)
    return Diagnostic(
        problem.code, problem.message, problem.file, line, col, line, end, help_, fix=fix
    )


def _fix(
    what: str,
    index: int | None,
    lines: Sequence[str],
    line: int,
    col: int,
    end: int,
    help_: str | None,
) -> Fix | None:
    """The edit that ``help_`` suggests for a problem at ``line:col`` .. ``end``; ``what``
    it replaces is the code's record's (:data:`eantlang.language.codes.FIXES`)."""
    new = suggested(help_)
    if new is None:
        return None
    word = lines[line - 1][col - 1 : end - 1] if 1 <= line <= len(lines) else ""
    head = word.partition("=")[0]  # the gene without its weight, which a fix keeps
    if what == "activation":
        if index is None:  # the header's value: the last word before the comment
            src = lines[line - 1]
            body = src.split("#", 1)[0].rstrip()
            start = len(body) - len(body.split()[-1]) + 1
            return Fix(line, start, len(body) + 1, new)
        cut = head.find(":")
        return Fix(line, col + cut + 1, col + len(head), new) if cut >= 0 else None
    if what == "neuron" and not head.startswith("N"):
        return None
    if what == "jumper":
        new = new.split(" ", 1)[0]
    return Fix(line, col, col + len(head), new)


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
