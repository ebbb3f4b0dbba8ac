"""The validator: every problem of a genome, with the stable codes of the contract.

The rules are those of ``docs/language.md`` ("Problems"): the integer-sum
rule of the seed paper (figure 5) read as a structure (no orphans, no neuron left
incomplete), unique neuron ids, jumpers whose source exists, forward jumpers only from a
deeper neuron (so forward connections never form a loop; CGE paper, section 2.1.3), known
inputs and activations, finite weights.  :func:`problems` collects them all;
:func:`validate` raises one :class:`GenomeValidationError` that holds the list.  The
rules themselves are the checks of the problem codes' records, :mod:`eantlang.language.codes`.
"""

from __future__ import annotations

from ..errors import GenomeValidationError, Problem
from ..model import Genome, install_hook
from .codes import CODES, problems_of

__all__ = ["CODES", "problems", "validate"]


def problems(genome: Genome) -> list[Problem]:
    """Every problem of ``genome``, in gene order (genome-wide problems first): the check
    of every problem code's record (:mod:`eantlang.language.codes`).

    Works the same for genomes read from text (problems carry file, line and column) and
    genomes built in code (problems carry the gene index).
    """
    if not isinstance(genome, Genome):
        raise TypeError(f"problems: expected a Genome but got genome={genome!r:.60}")
    return problems_of(genome)


def validate(genome: Genome) -> Genome:
    """Return ``genome`` if it is valid; raise :class:`GenomeValidationError` otherwise."""
    found = problems(genome)
    if found:
        raise GenomeValidationError(found, genome.name)
    return genome


install_hook("problems", problems)  # Genome.is_valid
