"""How the command line shows diagnostics (:mod:`eantlang.language.diagnostics`): ``--format``.

- ``short``: the fixed one line per problem, ``FILE:LINE:COL: error[CODE]: message``
  (``docs/cli.md``); the default when stderr is not a terminal (logs, pipes, tests).
- ``full``: that line, then the source line with a caret under the span and a ``help:``
  line where one helps; the default on a terminal.
- ``json``: one JSON array of diagnostic objects (``file``, ``line``, ``col``, ``end``,
  ``code``, ``severity``, ``message``, ``help``), for editors and CI.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterable, Sequence
from typing import NoReturn, TextIO

from ..errors import GenomeSyntaxError, GenomeValidationError
from ..language.diagnostics import Diagnostic, from_problem, from_syntax_error

FORMATS = ("short", "full", "json")

__all__ = [
    "FORMATS",
    "ProblemsShown",
    "add_format_option",
    "no_genome",
    "print_diagnostics",
    "print_error",
    "report",
    "resolve",
    "unreadable",
]


class ProblemsShown(Exception):
    """The problems of the user's file have been printed: ``eant`` exits with status 1."""


def report(diagnostics: Sequence[Diagnostic], text: str | None) -> NoReturn:
    """Print the diagnostics on stderr in the default format, then raise
    :class:`ProblemsShown` (the command stops with status 1)."""
    print_diagnostics(diagnostics, text, resolve(None))
    raise ProblemsShown


def add_format_option(parser: argparse.ArgumentParser, *, json_where: str = "stdout") -> None:
    """Add ``--format short|full|json`` to a subcommand's parser."""
    parser.add_argument(
        "--format",
        choices=FORMATS,
        default=None,
        help="how problems are shown: 'short' (one line each, the default when stderr is not "
        "a terminal), 'full' (with the source line, a caret and help; the default on a "
        f"terminal) or 'json' (one JSON array of diagnostics on {json_where})",
    )


def resolve(fmt: str | None, stream: TextIO | None = None) -> str:
    """The format asked for, or the default for ``stream`` (stderr)."""
    if fmt is not None:
        return fmt
    stream = stream if stream is not None else sys.stderr
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):
        tty = False
    return "full" if tty else "short"


def print_diagnostics(
    diagnostics: Sequence[Diagnostic], text: str | None, fmt: str, stream: TextIO | None = None
) -> None:
    """Print diagnostics in the text formats (``short`` or ``full``) on ``stream`` (stderr)."""
    out = stream if stream is not None else sys.stderr
    for d in diagnostics:
        print(_shown(d, text, fmt), file=out)


def dump_json(diagnostics: Iterable[Diagnostic], stream: TextIO | None = None) -> None:
    """Print the diagnostics as one JSON array (and a newline)."""
    out = stream if stream is not None else sys.stdout
    print(json.dumps([d.as_json() for d in diagnostics]), file=out)


def unreadable(path: str, message: str) -> Diagnostic:
    """A file that cannot be read (missing, a directory, a FIFO, not UTF-8: ``message``, the
    one line that says so) as a diagnostic of code ``unreadable``, for ``--format json``: at
    1:1, or at the line of the first byte that is not UTF-8."""
    import re

    rest = message[len(path) + 1 :].lstrip() if message.startswith(f"{path}:") else message
    line = 1
    at = re.match(r"([0-9]+): (.*)", rest)
    if at is not None:
        line, rest = int(at.group(1)), at.group(2)
    return Diagnostic("unreadable", rest, path, line, 1, line, 1)


def no_genome(path: str, message: str, help_: str | None = None) -> Diagnostic:
    """``--genome NAME`` naming no block of the file (``message``, the one line that says
    so) as a diagnostic of code ``no-genome`` at 1:1, for ``--format json``."""
    rest = message[len(path) + 1 :].lstrip() if message.startswith(f"{path}:") else message
    return Diagnostic("no-genome", rest, path, 1, 1, 1, 1, help_)


def from_error(
    exc: GenomeSyntaxError | GenomeValidationError, text: str | None = None
) -> list[Diagnostic]:
    """The diagnostics of an error raised by the library, without a genome at hand: their
    spans read from ``text`` (the text that raised it), else from the problem's file, when
    there is one."""
    if isinstance(exc, GenomeSyntaxError):
        return [from_syntax_error(exc, text if text is not None else _text_of(exc.file))]
    return [
        from_problem(p, None, text if text is not None else _text_of(p.file)) for p in exc.problems
    ]


def print_error(exc: GenomeSyntaxError | GenomeValidationError, fmt: str | None = None) -> None:
    """Print a library error's problems on stderr in the default (or given) text format."""
    how = resolve(fmt)
    texts: dict[str | None, str | None] = {}
    for d in from_error(exc):
        if how == "full" and d.file not in texts:
            texts[d.file] = _text_of(d.file)
        print(_shown(d, texts.get(d.file), how), file=sys.stderr)


def _shown(d: Diagnostic, text: str | None, fmt: str) -> str:
    """The diagnostic in the text format ``fmt``, its file's name and every line with their
    control characters escaped (a file named with a newline or an escape sequence:
    :func:`eantlang.cli._common.shown`)."""
    import dataclasses

    from ._common import shown

    if d.file is not None:
        d = dataclasses.replace(d, file=shown(d.file))
    lines = d.render(text) if fmt == "full" else str(d)
    return "\n".join(shown(line) for line in lines.split("\n"))


def _text_of(path: str | None) -> str | None:
    if not path or path == "-":
        return None
    from ..fileio import read_bytes
    from ..limits import MAX_TEXT_BYTES

    try:
        return read_bytes(path, limit=MAX_TEXT_BYTES).decode("utf-8")
    except (OSError, UnicodeDecodeError):
        return None
