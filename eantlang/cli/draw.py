"""``eant draw FILE [--genome NAME] [--view topology|tree|genome] [--weights] (-o OUT | --dot)``.

Draws a genome with graphviz through :mod:`eantlang.pictures.draw` (seed paper, figures 2 and 5):
the format follows OUT's extension (svg, png, pdf); ``--dot`` prints the DOT source and
needs no graphviz binary.
"""

from __future__ import annotations

import argparse
import sys

import graphviz

from ..pictures.draw import VIEWS, GraphvizNotFoundError, drawing, save
from ._common import OK, PICTURE_FORMATS, USAGE, CliError, output_format, read_genome


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "draw",
        help="draw a genome with graphviz (network, tree or linear genome)",
        description="Draw a genome with graphviz: the network (topology, figure 2(a) of the "
        "paper), the tree program (tree, figure 2(b)) or the linear genome with weights, "
        "integer values and shaded sub-networks (genome, figure 5). The format follows "
        f"OUT's extension ({', '.join('.' + f for f in PICTURE_FORMATS)}); --dot prints the "
        "DOT source and needs no "
        "graphviz binary. Exit 1 when the genome has problems, 2 for usage errors, "
        "unreadable files or a missing graphviz binary.",
    )
    p.add_argument("file", metavar="FILE", help="genome file ('-' for stdin)")
    p.add_argument("--genome", metavar="NAME", help="the genome to draw, in a file of several")
    p.add_argument(
        "--view",
        choices=tuple(VIEWS),
        default="topology",
        help="what to draw (default: topology)",
    )
    p.add_argument(
        "--weights",
        action="store_true",
        help="label the edges with their weights (topology and tree; the genome view "
        "always shows them)",
    )
    out = p.add_mutually_exclusive_group(required=True)
    out.add_argument("-o", "--output", metavar="OUT", help="write the drawing to OUT")
    out.add_argument("--dot", action="store_true", help="print the DOT source on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.output is not None:
        output_format("-o", args.output)  # a bad extension is a usage error, before any reading
    genome = read_genome(args.file, args.genome)
    dot = drawing(genome, args.view, weights=args.weights)
    if args.dot:
        sys.stdout.write(dot.source)
        return OK
    try:
        save(dot, args.output)
    except GraphvizNotFoundError as exc:
        raise CliError(str(exc), USAGE) from None
    except OSError as exc:
        raise CliError(
            f"{args.output}: cannot write: {exc.strerror or exc}", USAGE
        ) from None
    except graphviz.CalledProcessError as exc:
        detail = (exc.stderr or b"").decode("utf-8", "replace").strip().splitlines()
        raise CliError(
            f"graphviz failed: {detail[0] if detail else exc}", USAGE
        ) from None
    return OK
