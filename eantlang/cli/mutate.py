"""``eant mutate FILE --seed S [--op OP] [--count K]``: structural mutation (thesis §5.3.4).

Prints the genome after ``K`` structural mutations as a valid block, with the original
inputs: each mutation chooses every neuron with probability ``--p-m`` and gives a chosen
neuron one operation (``--op``, or one drawn among those that apply, as in EANT); when no
neuron was chosen, one applicable (neuron, operation) pair is drawn.  New neurons get ids
above every id of the file.  The same seed gives the same output.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..language.printer import dumps
from ..operators import OPERATIONS, IdSource, OperatorError, mutate_structure
from ._common import OK, PROBLEMS, USAGE, CliError, nonnegative_int, read_selected
from ._options import MAX_COUNT, MAX_GENES, integer

__all__ = ["register", "run", "seed_type"]


#: Seeds and counts are integers >= 0 (kept under this name for ``eant cross``).
seed_type = nonnegative_int
_count = integer(0, MAX_COUNT, what="a number of mutations")


def _probability(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1] but got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1] but got {text!r}")
    return value


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``eant mutate`` to the subcommands."""
    p = sub.add_parser(
        "mutate",
        help="print a genome after structural mutations",
        description="Print the genome after K structural mutations as a valid block. Each "
        "mutation chooses every neuron with probability P and gives it one operation (OP, or "
        "one drawn among those that apply); when no neuron was chosen, one applicable "
        "(neuron, operation) is drawn. New structure has weight 0, so additions do not change "
        "what the network computes. Exit 1 when the genome is invalid or OP applies nowhere.",
    )
    p.add_argument("file", metavar="FILE", help="a genome file ('-' for stdin)")
    p.add_argument("--seed", type=seed_type, required=True, metavar="S", help="random seed")
    p.add_argument(
        "--op", choices=OPERATIONS, metavar="OP", help="the operation: " + ", ".join(OPERATIONS)
    )
    p.add_argument(
        "--count",
        type=_count,
        default=1,
        metavar="K",
        help=f"number of mutations, 0..{MAX_COUNT:,} (default 1)",
    )
    p.add_argument(
        "--p-m",
        type=_probability,
        default=0.05,
        metavar="P",
        help="probability that a neuron is chosen (default 0.05)",
    )
    p.add_argument("--genome", metavar="NAME", help="the block to mutate in a file of several")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Mutate, print the block; the exit status."""
    genome, everything = read_selected(args.file, args.genome)
    ids = IdSource.above(*everything)
    rng = np.random.default_rng(args.seed)
    try:
        for k in range(args.count):
            genome = mutate_structure(genome, rng, ids, p_m=args.p_m, op=args.op)
            if len(genome) > MAX_GENES:
                raise CliError(
                    f"eant mutate: error: the genome outgrew {MAX_GENES:,} genes after {k + 1} "
                    "of the mutations asked for (each chooses every neuron with probability "
                    "P, so growth compounds); use a smaller --count or --p-m",
                    USAGE,
                )
    except OperatorError as exc:
        raise CliError(f"{args.file}: {exc}", PROBLEMS) from None
    if genome.name is None:
        genome = genome.replace(name="mutant")
    sys.stdout.write(dumps(genome))
    return OK
