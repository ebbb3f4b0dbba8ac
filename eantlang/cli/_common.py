"""Helpers shared by the subcommands: one-line errors, reading genome files, exit codes.

The fixed rules (``docs/cli.md``): exit 0 success, 1 the input has problems, 2 usage
errors and unreadable files; one line on stderr per error.  The genomes read are the linear
genomes of the seed paper (section 2).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Callable
from typing import NoReturn

from ..errors import EantError, GenomeSyntaxError
from ..fileio import atomic_write  # the one atomic writer: through symlinks, umask honoured
from ..language.parser import decode_text, loads, read_text, select
from ..limits import MAX_TEXT_BYTES
from ..model import Genome

OK, PROBLEMS, USAGE = 0, 1, 2

__all__ = [
    "ANIMATION_FORMATS",
    "OK",
    "PICTURE_FORMATS",
    "PROBLEMS",
    "USAGE",
    "CliError",
    "OneLineParser",
    "ProblemsFound",
    "atomic_write",
    "each_file",
    "eant_files",
    "fail",
    "integer",
    "nonnegative_int",
    "output_format",
    "positive_int",
    "read_file",
    "read_genome",
    "read_genomes",
    "read_selected",
    "select_genome",
    "shown",
]


_PREFIX = re.compile(r"eant [a-z]+: ")
_INTEGER = re.compile(r"-?[0-9]{1,30}", re.ASCII)


def integer(
    low: int = 0, high: int | None = None, what: str = "an integer", *, bounds: str | None = None
) -> Callable:
    """An argparse type: a strictly spelt integer in ``[low, high]``; ``bounds`` words the
    expectation in messages (default ``what >= low`` or ``what in low..high``)."""
    if bounds is None:
        bounds = f"{what} >= {low}" if high is None else f"{what} in {low}..{high:,}"

    def parse(text: str) -> int:
        if not _INTEGER.fullmatch(text):
            raise argparse.ArgumentTypeError(f"expected {bounds} but got {text!r}")
        value = int(text)
        if value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"expected {bounds} but got {text!r}")
        return value

    parse.__name__ = "integer"  # argparse names the type in some messages
    return parse


#: argparse types, strictly spelt (:func:`integer`): an integer >= 0
#: (seeds, counts) and an integer >= 1 (budgets, workers).
nonnegative_int = integer(0)
positive_int = integer(1, bounds="a positive integer")


class CliError(Exception):
    """An error the CLI reports as one line on stderr, with an exit status."""

    def __init__(self, message: str, status: int = USAGE) -> None:
        super().__init__(message)
        self.status = status


class ProblemsFound(Exception):
    """Problems of the user's genome (its diagnostics, and the text they point into): ``eant``
    prints them in the default format (:mod:`eantlang.cli._report`) and exits with status 1."""

    def __init__(self, diagnostics: list, text: str | None) -> None:
        super().__init__(f"{len(diagnostics)} problem(s)")
        self.diagnostics = diagnostics
        self.text = text


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (``eant CMD: error: ...``), exit 2."""

    def error(self, message: str) -> NoReturn:
        raise CliError(f"{self.prog}: error: {message} (see '{self.prog} --help')", USAGE)


def shown(text: object) -> str:
    """``text`` as a message may print it: every character that is not printable (a newline,
    ESC, U+2028, a byte no encoding decoded) as Python writes it in a string literal
    (``\\n``, ``\\x1b``, ``\\u2028``, ``\\udcff``), the others as they are.  A file
    named with a newline or an escape sequence stays on its one line and never reaches the
    terminal raw.  Every line the commands print about a file goes through it."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def prefixed(exc: CliError, prefix: str) -> CliError:
    """``exc`` with the command's prefix (``eant evolve: error: ...``) if it has none.

    Problems of the input (status 1: the lineage of two genomes, an operation that applies
    nowhere, a file not in canonical form) keep their file prefix, as diagnostics do."""
    message = str(exc)
    if exc.status == PROBLEMS or _PREFIX.match(message):
        return exc
    return CliError(f"{prefix}: error: {message}", exc.status)


def fail(exc: CliError, prefix: str | None = None) -> int:
    """Print the error as one line on stderr (with the command's ``prefix``, ``eant check``,
    when it is given and the error has none: :func:`prefixed`); return its exit status."""
    if prefix is not None:
        exc = prefixed(exc, prefix)
    print(shown(exc), file=sys.stderr)
    return exc.status


def eant_files(paths: list[str]) -> list[str]:
    """The files named, with each directory replaced by its ``.eant`` files (recursively,
    sorted).  A directory without any is a :class:`CliError` with status 2."""
    out: list[str] = []
    for p in paths:
        if p != "-" and os.path.isdir(p):
            found = sorted(_walk(p))
            if not found:
                raise CliError(f"{p}: no .eant files in this directory", USAGE)
            out.extend(found)
        else:
            out.append(p)
    return out


def each_file(
    args: list[str],
    visit: Callable[[str], int],
    prefix: str,
    refused: Callable[[str, CliError], int] | None = None,
) -> int:
    """Call ``visit(path)`` for every file named (directories: their ``.eant`` files, see
    :func:`eant_files`); the worst exit status.  A directory that cannot be used is reported
    as one line (with the command's ``prefix``), or by ``refused(arg, error)`` (which returns
    the status), and the others go on."""
    status = OK
    for arg in args:
        try:
            paths = eant_files([arg])
        except CliError as exc:
            status = max(status, fail(exc, prefix) if refused is None else refused(arg, exc))
            continue
        for path in paths:
            status = max(status, visit(path))
    return status


def _walk(top: str) -> list[str]:
    """The ``.eant`` files under ``top``; a directory that cannot be listed is an error (not
    "no .eant files")."""

    def refuse(exc: OSError) -> None:
        where = exc.filename or top
        raise CliError(f"{where}: cannot list this directory: {exc.strerror or exc}", USAGE)

    found = []
    for root, _dirs, files in os.walk(top, onerror=refuse):
        found.extend(os.path.join(root, f) for f in files if f.endswith(".eant"))
    return [f for f in found if os.path.isfile(f)]


def read_genomes(path: str) -> tuple[str, list[Genome]]:
    """The text and genomes of a file; unreadable → status 2, syntax error → status 1."""
    text = read_file(path)
    try:
        return text, loads(text, file=path)
    except GenomeSyntaxError as exc:
        from ..language.diagnostics import from_syntax_error

        raise ProblemsFound([from_syntax_error(exc, text)], text) from None


def read_file(path: str) -> str:
    """The text of a file, or a one-line :class:`CliError` with status 2."""
    try:
        if path != "-":
            return read_text(path)
        # The bytes, decoded strictly as a file is (sys.stdin may use surrogateescape).
        if sys.stdin is None:
            raise CliError("-: there is no standard input", USAGE)
        if not hasattr(sys.stdin, "buffer"):
            return sys.stdin.read()
        data = sys.stdin.buffer.read(MAX_TEXT_BYTES + 1)
        if len(data) > MAX_TEXT_BYTES:
            raise CliError(f"-: cannot read: larger than {MAX_TEXT_BYTES // 1024**2} MiB", USAGE)
        return decode_text(data, "-")
    except EantError as exc:
        raise CliError(str(exc), USAGE) from None


def read_genome(path: str, name: str | None = None, *, valid: bool = True) -> Genome:
    """The one genome of a file (or the one called ``name``), validated unless ``valid=False``.

    Problems of the genome raise :class:`ProblemsFound` (printed one per line, status 1).
    """
    from ..language.diagnostics import diagnose

    text, genomes = read_genomes(path)
    genome = select_genome(genomes, name, path)
    if valid:
        found = diagnose(genome, text)
        if found:
            raise ProblemsFound(found, text)
    return genome


def read_selected(path: str, name: str | None) -> tuple[Genome, list[Genome]]:
    """The valid genome ``name`` of ``path`` (or its only one) and all genomes of the file
    (``eant mutate`` and ``eant cross`` number new neurons above every id of the file).

    Problems of the genome raise :class:`ProblemsFound` (printed one per line, status 1).
    """
    from ..language.diagnostics import diagnose

    text, genomes = read_genomes(path)
    genome = select_genome(genomes, name, path)
    found = diagnose(genome, text)
    if found:
        raise ProblemsFound(found, text)
    return genome, genomes


def select_genome(genomes: list[Genome], name: str | None, path: str) -> Genome:
    """The genome called ``name`` (``--genome NAME``), or the only one; else status 2."""
    if name is None and len(genomes) > 1:
        names = ", ".join(g.name if g.name is not None else "(unnamed)" for g in genomes)
        raise CliError(
            f"{path}: holds {len(genomes)} genomes ({names}); pick one with --genome NAME", USAGE
        )
    try:
        return select(genomes, name, file=path)
    except EantError as exc:
        raise CliError(str(exc), USAGE) from None


def add_backend_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--backend compiled|numpy`` (:mod:`eantlang.evaluation.backends`; named here so
    that registering a command imports no evaluation code)."""
    parser.add_argument(
        "--backend",
        choices=("compiled", "numpy"),
        default="compiled",
        help="evaluation backend: compiled (numba, the default) or numpy (the fallback and "
        "oracle; tasks without a compiled path always use it)",
    )


#: The formats of every picture a command writes to a file the user names (``eant draw -o``,
#: ``--plot`` of ``eant crawl`` and ``eant trial``), told by the file's extension: those that
#: both graphviz and matplotlib write.  Animations (``--animate``) are GIFs.
PICTURE_FORMATS: tuple[str, ...] = ("svg", "png", "pdf")
ANIMATION_FORMATS: tuple[str, ...] = ("gif",)


def output_format(flag: str, path: str, formats: tuple[str, ...] = PICTURE_FORMATS) -> str:
    """The format that ``path``'s extension names (any case), one of ``formats``; else a usage
    error naming ``flag``, before anything runs (matplotlib would write ``X.png`` for ``X``)."""
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext in formats:
        return ext
    what = "no extension" if not ext else f"the unknown extension .{ext}"
    listed = [f".{f}" for f in formats]
    use = listed[0] if len(listed) == 1 else f"{', '.join(listed[:-1])} or {listed[-1]}"
    raise CliError(f"argument {flag}: {path!r} has {what}; use {use}", USAGE)


def draw_file(write, path: str) -> None:
    """Run ``write`` (which writes ``path``); a failure is a one-line usage error."""
    try:
        write()
    except (OSError, ValueError, EantError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CliError(f"{shown(path)}: cannot write: {reason}", USAGE) from None
