"""``eant fmt FILE... [--check] [--write]``: the canonical text of genome files.

The format is that of :mod:`eantlang.printer` (linear genomes, seed paper section 2),
comments kept by :mod:`eantlang.fmt`.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import ConfigurationError, EantError, GenomeSyntaxError, GenomeValidationError
from ..fmt import format_text
from ._common import OK, PROBLEMS, USAGE, CliError, atomic_write, eant_files, fail, read_file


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
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Format every file named (directories: their ``.eant`` files); the exit status."""
    status = OK
    for arg in args.files:
        try:
            paths = eant_files([arg])
        except CliError as exc:
            status = max(status, fail(exc))
            continue
        for path in paths:
            status = max(status, _format(path, args.check, args.write))
    return status


def _format(path: str, check: bool, write: bool) -> int:
    """Format one file as asked; print errors; return its exit status."""
    try:
        text = read_file(path)
        canonical = format_text(text, file=path)
    except CliError as exc:
        return fail(exc)
    except (GenomeSyntaxError, GenomeValidationError) as exc:
        for problem in exc.problems:
            print(str(problem), file=sys.stderr)
        return PROBLEMS
    except ConfigurationError:
        raise  # eantlang's installation, reported by main() with exit 2
    except EantError as exc:  # pragma: no cover - parsed genomes always print
        print(f"{path}: {exc}".replace("\n", " "), file=sys.stderr)
        return PROBLEMS
    status = OK
    changed = canonical != text
    if check and changed:
        hint = f" (run 'eant fmt --write {path}')" if path != "-" else ""
        print(f"{path}: not in canonical form{hint}", file=sys.stderr)
        status = PROBLEMS
    if write:
        if path == "-":
            sys.stdout.write(canonical)
        elif changed:
            try:
                atomic_write(path, canonical)
            except OSError as exc:
                return fail(CliError(f"{path}: cannot write: {exc.strerror or exc}", USAGE))
    elif not check:
        sys.stdout.write(canonical)
    return status
