"""``eant check FILE...``: parse and validate; every problem on stderr; exit 1 if any.

The rules checked are those of the linear genome (seed paper, section 2, figure 5), as the
language reference ``docs/language.md`` states them.  Problems are shown as
:mod:`eantlang.language.diagnostics` builds them, in the format of ``--format`` (see ``_report``).
"""

from __future__ import annotations

import argparse

from ..language.diagnostics import Diagnostic, check_text, diagnose
from ..language.hints import did_you_mean
from ..language.parser import select
from ._common import OK, PROBLEMS, USAGE, CliError, each_file, fail, read_file, shown
from ._report import (
    add_format_option,
    dump_json,
    no_genome,
    print_diagnostics,
    resolve,
    unreadable,
)

#: The start of every error line of the command that is not a problem of a genome.
PREFIX = "eant check"


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``eant check`` to the subcommands."""
    p = sub.add_parser(
        "check",
        help="parse and validate genome files",
        description="Parse and validate genome files. Every problem is printed on stderr as "
        "FILE:LINE:COL: error[CODE]: message (on a terminal, or with --format full, followed "
        "by the source line with a caret under the problem and a help line). A directory "
        "stands for every .eant file in it. Exit 0 when all is valid, 1 when any genome has "
        "problems, 2 for unreadable files.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="genome files or directories")
    p.add_argument(
        "--genome",
        metavar="NAME",
        help="check only the genome block called NAME (default: every genome of each file)",
    )
    p.add_argument("-v", "--verbose", action="store_true", help="also say which files are valid")
    add_format_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Check every file named (directories: their ``.eant`` files); the exit status."""
    how = resolve(getattr(args, "format", None))
    collected: list[Diagnostic] = []

    def visit(path: str) -> int:
        status, found = _check(path, args.genome, args.verbose and how != "json", how)
        collected.extend(found)
        return status

    def refused(path: str, exc: CliError) -> int:  # in the JSON, as every problem of a file
        collected.append(unreadable(path, str(exc)))
        return exc.status

    status = each_file(args.files, visit, PREFIX, refused if how == "json" else None)
    if how == "json":
        dump_json(collected)
    return status


def _check(path: str, name: str | None, verbose: bool, how: str) -> tuple[int, list[Diagnostic]]:
    """Check one file; print its problems (unless JSON); its exit status and diagnostics."""
    try:
        text = read_file(path)
    except CliError as exc:
        if how == "json":
            return exc.status, [unreadable(path, str(exc))]
        return fail(exc, PREFIX), []
    genomes, found = check_text(text, path)
    if name is not None and genomes:
        try:
            chosen = select(genomes, name, file=path)
        except LookupError as exc:
            if how == "json":
                names = [g.name for g in genomes if g.name is not None]
                return USAGE, [no_genome(path, str(exc), did_you_mean(name, names))]
            return fail(CliError(str(exc), USAGE), PREFIX), []
        found = diagnose(chosen, text)
        genomes = [chosen]
    if how != "json":
        print_diagnostics(found, text, how)
    if found:
        return PROBLEMS, found
    if verbose:
        n = len(genomes)
        print(f"{shown(path)}: ok ({n} genome{'s' * (n != 1)})")
    return OK, found
