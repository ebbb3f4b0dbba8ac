"""``eant export FILE [--genome NAME] --to c|python|onnx [--name IDENT] -o PATH``.

Writes the controller of a genome (seed paper, section 2: one time step of its network,
the recurrent state explicit) as C99 (``PATH/NAME.h`` and ``PATH/NAME.c``), as one Python
module of the standard library, or as an ONNX model, through :mod:`eantlang.export`.
An invalid genome prints its problems as ``eant check`` does (exit 1); the ONNX target
without ``onnx`` installed says which extra to install (exit 2).
"""

from __future__ import annotations

import argparse

from ._common import OK, USAGE, CliError, read_genome

TARGETS = ("c", "python", "onnx")  # eantlang.export.TARGETS, named here to import nothing


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``eant export`` to the subcommands."""
    p = sub.add_parser(
        "export",
        help="write a genome's controller as C, Python or ONNX",
        description="Write the controller of a genome as code that runs without eantlang: "
        "C99 (-o DIR gets NAME.h and NAME.c: no heap, no globals, only <math.h>), one "
        "Python module of the standard library (-o FILE.py), or an ONNX model of one step "
        "(-o FILE.onnx; needs pip install 'eantlang[onnx]'). C and Python give the "
        "interpreter's outputs bit for bit. Existing files are replaced, each written whole "
        "or not at all. Exit 1 when the genome has problems, 2 for usage errors, unreadable "
        "files, paths that cannot be written and a missing onnx.",
    )
    p.add_argument("file", metavar="FILE", help="genome file ('-' for stdin)")
    p.add_argument("--genome", metavar="NAME", help="the genome to export, in a file of several")
    p.add_argument("--to", required=True, choices=TARGETS, help="the language to write")
    p.add_argument(
        "--name",
        metavar="IDENT",
        help="the controller's name, a C identifier that prefixes the C code's identifiers "
        "and files (default: the genome's name made a C identifier, 'genome' for an "
        "unnamed one)",
    )
    p.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="PATH",
        help="where to write: a directory for c (made if missing), the file for python and onnx",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..export import ExportError, OnnxMissingError, check_name, export
    from ..export.onnx_model import INSTALL_HINT, available

    if args.name is not None:
        try:
            check_name(args.name, "--name")
        except ExportError as exc:
            raise CliError(f"eant export: error: argument {exc}", USAGE) from None
    if args.to == "onnx" and not available():
        raise CliError(
            "eant export: error: --to onnx needs the onnx package, which is not installed; "
            f"install it with: {INSTALL_HINT}",
            USAGE,
        )
    genome = read_genome(args.file, args.genome)
    try:
        export(genome, args.to, args.output, args.name)
    except (ExportError, OnnxMissingError) as exc:
        raise CliError(f"eant export: error: {exc}", USAGE) from None
    return OK
