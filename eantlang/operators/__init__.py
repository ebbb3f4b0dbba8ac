"""The genetic operators of EANT (thesis ch. 5; seed paper section 2).

- :mod:`~eantlang.operators.ids` — :class:`IdSource`, the run's counter of neuron ids;
- :mod:`~eantlang.operators.initial` — initial structures: :func:`minimal` (figure 9a),
  :func:`grow` and :func:`full` (§5.3.3);
- :mod:`~eantlang.operators.structural` — structural mutation (§5.3.4):
  :func:`mutate_structure`, :func:`apply_operation`, :data:`OPERATIONS` (the registry
  :data:`OPERATION_TABLE` of :class:`Operation` records);
- :mod:`~eantlang.operators.crossover` — :func:`crossover` of genomes of one lineage (p. 88);
- :mod:`~eantlang.operators.parametric` — self-adaptive mutation and recombination of
  weight vectors (§5.3.5).

Every stochastic operator takes an explicit ``numpy.random.Generator`` and returns a new
genome (or new arrays); the same seed gives the same result.
"""

from __future__ import annotations

from .crossover import crossover, gene_key
from .errors import LineageError, OperatorError, StructureError
from .ids import IdSource
from .initial import full, grow, minimal
from .parametric import (
    learning_rates,
    recombine_discrete,
    recombine_intermediate,
    self_adaptive_mutation,
)
from .structural import (
    INIT_SCALE,
    OPERATION_GROUPS,
    OPERATION_TABLE,
    OPERATIONS,
    THESIS_WEIGHTS,
    Operation,
    applicable_operations,
    apply_operation,
    mutate_structure,
)

__all__ = [
    "INIT_SCALE",
    "OPERATIONS",
    "OPERATION_GROUPS",
    "OPERATION_TABLE",
    "THESIS_WEIGHTS",
    "IdSource",
    "LineageError",
    "Operation",
    "OperatorError",
    "StructureError",
    "applicable_operations",
    "apply_operation",
    "crossover",
    "full",
    "gene_key",
    "grow",
    "learning_rates",
    "minimal",
    "mutate_structure",
    "recombine_discrete",
    "recombine_intermediate",
    "self_adaptive_mutation",
]
