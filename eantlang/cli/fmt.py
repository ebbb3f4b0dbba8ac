"""``eant fmt FILE... [--check] [--write]``: the canonical text of genome files.

The format is that of :mod:`eantlang.language.printer` (linear genomes, seed paper section 2),
comments kept by :mod:`eantlang.language.fmt`.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import ConfigurationError, EantError, GenomeSyntaxError, GenomeValidationError
from ..language.diagnostics import Diagnostic, word_end
from ..language.fmt import format_text
from ._common import OK, PROBLEMS, CliError, atomic_write, each_file, fail, read_file, shown
from ._report import (
    add_format_option,
    dump_json,
    from_error,
    print_diagnostics,
    resolve,
    unreadable,
)

#: The start of every error line of the command that is not a problem of a genome.
PREFIX = "eant fmt"


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``eant fmt`` to the subcommands."""
    p = sub.add_parser(
        "fmt",
        help="print genome files in canonical form",
        description="Print genome files in the canonical format (comments kept). With --check, "
        "print nothing and exit 1 when a file is not canonical; with --write, rewrite files in "
        "place (atomically). A directory stands for every .eant file in it.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="genome files or directories")
    p.add_argument("--check", action="store_true", help="exit 1 when a file is not canonical")
    p.add_argument("--write", action="store_true", help="rewrite files in place")
    add_format_option(
        p,
        json_where="stderr, stdout being the text; a file not canonical is a "
        "diagnostic of code 'format' there",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Format every file named (directories: their ``.eant`` files); the exit status."""
    how = resolve(getattr(args, "format", None))
    collected: list[Diagnostic] = []

    def refused(path: str, exc: CliError) -> int:  # in the JSON, as every problem of a file
        collected.append(unreadable(path, str(exc)))
        return exc.status

    status = each_file(
        args.files,
        lambda path: _format(path, args.check, args.write, how, collected),
        PREFIX,
        refused if how == "json" else None,
    )
    if how == "json":
        dump_json(collected, sys.stderr)
    return status


def _format(path: str, check: bool, write: bool, how: str, collected: list[Diagnostic]) -> int:
    """Format one file as asked; print errors (or collect them, for JSON); its exit status."""
    try:
        text = read_file(path)
        canonical = format_text(text, file=path)
    except CliError as exc:
        if how == "json":
            collected.append(unreadable(path, str(exc)))
            return exc.status
        return fail(exc, PREFIX)
    except (GenomeSyntaxError, GenomeValidationError) as exc:
        found = from_error(exc, text)
        if how == "json":
            collected.extend(found)
        else:
            print_diagnostics(found, text, how)
        return PROBLEMS
    except ConfigurationError:
        raise  # eantlang's installation, reported by main() with exit 2
    except EantError as exc:  # pragma: no cover - parsed genomes always print
        print(shown(f"{path}: {exc}"), file=sys.stderr)
        return PROBLEMS
    status = OK
    changed = canonical != text
    if check and changed:
        hint = f" (run 'eant fmt --write {shown(path)}')" if path != "-" else ""
        if how == "json":
            collected.append(_not_canonical(path, text, canonical, hint))
        else:
            print(f"{shown(path)}: not in canonical form{hint}", file=sys.stderr)
        status = PROBLEMS
    if write:
        if path == "-":
            sys.stdout.write(canonical)
        elif changed:
            try:
                atomic_write(path, canonical)
            except OSError as exc:
                return fail(CliError(f"{path}: cannot write: {exc.strerror or exc}"), PREFIX)
    elif not check:
        sys.stdout.write(canonical)
    return status


def _not_canonical(path: str, text: str, canonical: str, hint: str) -> Diagnostic:
    """A diagnostic of code ``format`` at the first line that differs from the canonical text."""
    have, want = text.split("\n"), canonical.split("\n")
    line = next(
        (k for k, (a, b) in enumerate(zip(have, want, strict=False), 1) if a != b),
        min(len(have), len(want)),
    )
    src = have[line - 1] if line <= len(have) else ""
    col = len(src) - len(src.lstrip()) + 1
    end = word_end(have, line, col)
    return Diagnostic(
        "format",
        f"not in canonical form{hint}",
        path,
        line,
        col,
        line,
        end,
        f"the canonical line is: {want[line - 1].strip()}" if line <= len(want) else None,
    )
