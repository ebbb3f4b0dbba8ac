"""``eant cross FILE_A FILE_B --seed S``: the crossover child of two genomes (thesis p. 88).

Neurons are matched by id, inputs by name, bias genes and jumpers by kind and source (a
neuron that the two parents gained under one id in separate runs, at different places, is
taken as two neurons and the second renamed); the child reads the union of what each
neuron reads in either parent and takes the weights of shared genes from a parent drawn
at random.  Prints the child as a valid block named after
the first parent (``child`` when it has no name); exit 1 with one line when the genomes
are not of one lineage.  The same seed gives the same output.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..language.printer import dumps
from ..operators import IdSource, LineageError, crossover
from ._common import OK, PROBLEMS, CliError, read_selected
from .mutate import seed_type

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``eant cross`` to the subcommands."""
    p = sub.add_parser(
        "cross",
        help="print the crossover child of two genomes of one lineage",
        description="Print the crossover child of two genomes of one lineage as a valid block: "
        "every neuron reads the union of what it reads in either parent; genes of both parents "
        "take their weight from one drawn at random. Exit 1 when the genomes are invalid or "
        "not of one lineage (a neuron with different parents or activations, other outputs).",
    )
    p.add_argument("file_a", metavar="FILE_A", help="the first parent's file")
    p.add_argument("file_b", metavar="FILE_B", help="the second parent's file")
    p.add_argument("--seed", type=seed_type, required=True, metavar="S", help="random seed")
    p.add_argument("--genome", metavar="NAME", help="the block to take from both files")
    p.add_argument("--genome-a", metavar="NAME", help="the block to take from FILE_A")
    p.add_argument("--genome-b", metavar="NAME", help="the block to take from FILE_B")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Cross, print the child; the exit status."""
    if args.file_a == "-" and args.file_b == "-":
        raise CliError("only one of FILE_A and FILE_B can be '-' (stdin)")
    a, _ = read_selected(args.file_a, args.genome_a or args.genome)
    b, _ = read_selected(args.file_b, args.genome_b or args.genome)
    try:
        # New ids above both files: a neuron that each parent gained in a separate
        # `eant mutate` under the same id is two neurons, the second renamed.
        ids = IdSource.above(a, b)
        child = crossover(a, b, np.random.default_rng(args.seed), ids=ids)
    except LineageError as exc:
        raise CliError(f"{args.file_a}, {args.file_b}: {exc}", PROBLEMS) from None
    if child.name is None:
        child = child.replace(name="child")
    sys.stdout.write(dumps(child))
    return OK
