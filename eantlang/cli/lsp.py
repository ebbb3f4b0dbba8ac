"""``eant lsp``: the language server over stdio (:mod:`eantlang.lsp`), for editors.

Needs the optional extra ``eantlang[lsp]`` (pygls); without it the command says how to
install it and exits 2.
"""

from __future__ import annotations

import argparse
import os
import sys

from ._common import USAGE, CliError


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``eant lsp`` to the subcommands."""
    p = sub.add_parser(
        "lsp",
        help="run the language server (LSP over stdio) for editors",
        description="Run the eantlang language server over stdin/stdout: diagnostics as you "
        "type, hover, go to definition, references, rename, completion, formatting, symbols "
        "and semantic tokens for .eant files. Needs the optional extra: "
        "pip install 'eantlang[lsp]'.",
    )
    p.add_argument(
        "--stdio", action="store_true", help="talk over stdin/stdout (the default and only way)"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Serve until the client exits; status 2 when pygls is missing."""
    from ..lsp import INSTALL_HINT, available

    if not available():
        raise CliError(
            f"eant lsp: error: the language server needs pygls, which is not installed; "
            f"install it with: {INSTALL_HINT}",
            USAGE,
        )
    from ..lsp.server import main

    status = main()
    # pygls closed standard output on exit: nothing more goes there (nor fails to).
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - for the rest of the process
    return status
