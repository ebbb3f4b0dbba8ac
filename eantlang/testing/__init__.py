"""Testing tools for eantlang's users (they need Hypothesis: ``pip install
'eantlang[hypothesis]'``): :mod:`.strategies`, Hypothesis strategies for genomes and their
inputs, and :mod:`.lineage`, the stateful checks of the genetic operators on a lineage,
whose names this package also gives (``from eantlang.testing import check_lineage``).
"""

from __future__ import annotations

from .lineage import (
    LineageMachine,
    Operator,
    check_closure,
    check_contains_neurons,
    check_fresh_ids,
    check_ids_unique,
    check_lineage,
    check_preserves_outputs,
    check_valid,
    clone_rng,
    lineage_machine,
    related_genomes,
)

__all__ = [
    "LineageMachine",
    "Operator",
    "check_closure",
    "check_contains_neurons",
    "check_fresh_ids",
    "check_ids_unique",
    "check_lineage",
    "check_preserves_outputs",
    "check_valid",
    "clone_rng",
    "lineage_machine",
    "related_genomes",
]
