"""Errors of eantlang: one root, :class:`EantError`, and one class per kind of failure.

Every class also derives from the builtin that fits (``ValueError``, ``OSError``...), so that
callers who know nothing of eantlang can still catch what they expect.  Messages name the
file, line, column and, for genome problems, the problem code of
``docs/language.md`` (the validity rules of the seed paper's linear genome,
section 2 and figure 5).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

__all__ = [
    "ConfigurationError",
    "EantError",
    "FileError",
    "GenomeSyntaxError",
    "GenomeValidationError",
    "InputError",
    "PrintError",
    "Problem",
    "SelectionError",
    "WeightsError",
]


class EantError(Exception):
    """The root of every error that eantlang raises on purpose."""


@dataclass(frozen=True, slots=True)
class Problem:
    """One thing wrong with a genome.

    ``code`` is one of the stable codes of the language contract (``empty``, ``arity``,
    ``duplicate-id``, ``orphan``, ``incomplete``, ``outputs``, ``unknown-source``,
    ``forward-depth``, ``unknown-input``, ``unknown-activation``, ``non-finite``, ``syntax``).
    ``index`` is the position of the offending gene in the genome (None for problems of the
    genome as a whole); ``line`` and ``column`` (1-based) are known for genomes read from text.
    """

    code: str
    message: str
    index: int | None = None
    line: int | None = None
    column: int | None = None
    file: str | None = None

    def __str__(self) -> str:
        return f"{self.location()}: error[{self.code}]: {self.message}"

    def location(self) -> str:
        """``FILE:LINE:COL`` as far as it is known (``<genome>`` for no file)."""
        where = self.file if self.file is not None else "<genome>"
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        elif self.index is not None:
            where += f":gene {self.index}"
        return where


class GenomeSyntaxError(EantError, ValueError):
    """The text does not follow the grammar of the genome language, or cannot be read into
    a genome by eantlang.

    Carries ``line`` and ``column`` (1-based), the ``file`` if known, and ``context``: the
    offending source line with a caret under the column.  ``code`` is ``syntax``, or
    ``too-long`` for an id, arity, jumper target or output count of more digits than
    eantlang reads (:data:`eantlang.limits.MAX_INT_DIGITS`).
    """

    code = "syntax"

    def __init__(
        self,
        message: str,
        line: int,
        column: int,
        *,
        file: str | None = None,
        text: str | None = None,
        code: str = "syntax",
    ) -> None:
        self.code = code
        self.message = message
        self.line = line
        self.column = column
        self.file = file
        self.context = _caret(text, line, column) if text is not None else ""
        super().__init__(str(self.problem))

    def __reduce__(self) -> tuple:
        # Errors cross process boundaries (parallel evaluation); keep every field.
        return (_rebuild, (type(self), dict(self.__dict__)))

    @property
    def problem(self) -> Problem:
        """The error as a :class:`Problem` of its :attr:`code`."""
        return Problem(self.code, self.message, None, self.line, self.column, self.file)

    @property
    def problems(self) -> list[Problem]:
        """A one-element list, for symmetry with :class:`GenomeValidationError`."""
        return [self.problem]

    def __str__(self) -> str:
        head = str(self.problem)
        return f"{head}\n{self.context}" if self.context else head


class GenomeValidationError(EantError, ValueError):
    """A genome breaks the rules of the language; ``problems`` lists every problem found."""

    def __init__(self, problems: Sequence[Problem], name: str | None = None) -> None:
        self.problems = list(problems)
        self.name = name
        what = f"genome {name!r}" if name else "genome"
        count = len(self.problems)
        lines = "\n".join(str(p) for p in self.problems)
        super().__init__(f"invalid {what} ({count} problem{'s' * (count != 1)}):\n{lines}")

    def __reduce__(self) -> tuple:
        return (type(self), (self.problems, self.name))


class PrintError(EantError, ValueError):
    """A genome cannot be written as text: a weight that is not finite, a name that is not a
    name of the language, a negative id or arity (possible only for genomes built in code)."""


class InputError(EantError, ValueError):
    """Values fed to a network do not fit its inputs (count, names, shape)."""


class WeightsError(EantError, ValueError):
    """Weights given to a :class:`~eantlang.Network` do not fit its genome (shape, finiteness)."""


class SelectionError(EantError, LookupError, ValueError):
    """A genome asked for by name (``--genome NAME``) is not in the file, or one genome was
    expected where there are several or none."""


def _caret(text: str, line: int, column: int) -> str:
    # Lines as the parser counts them: only "\n" ends a line (str.splitlines would also
    # split at form feeds and lone carriage returns, which the language treats as blanks).
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return ""
    src = lines[line - 1].rstrip("\r")
    # One column per character, as the parser counts them: tabs and other blanks show as
    # one space, so the caret stays under the column reported.
    src = "".join(" " if ch.isspace() or not ch.isprintable() else ch for ch in src)
    return f"    {src}\n    {' ' * max(column - 1, 0)}^"


class ConfigurationError(EantError, RuntimeError):
    """eantlang itself cannot work here: a missing or broken dependency, a grammar the parser
    generator rejects.  Never a problem of the user's file (the CLI reports it with exit 2)."""


class FileError(EantError, OSError):
    """A file cannot be read (missing, a directory, unreadable, not UTF-8) or written."""


def _rebuild(cls: type, state: dict) -> Exception:
    err = cls.__new__(cls)
    err.__dict__.update(state)
    Exception.__init__(err, str(err.problem))
    return err
