"""Evaluating a linear genome, one time step after another (seed paper, section 2).

A linear genome is a postfix program (figures 2 and 5); its semantics are the "Evaluation"
section of ``docs/language.md``.  One module per concern:

- :mod:`.activations` — the five activations, one record each (scalar, vector, inline forms);
- :mod:`.reference` — :func:`evaluate_reference`, the paper's stack machine: the oracle;
- :mod:`.plan` — a valid genome's neurons in evaluation order, with their terms;
- :mod:`.codegen` — straight-line Python for one row of one network;
- :mod:`.vectorised` — the numpy plan, for batches of rows and populations of weights;
- :mod:`.mapping` — input values (arrays, mappings, JSON time steps) to rows, with the
  checks and messages every evaluator and ``eant eval`` share;
- :mod:`.network` — :class:`Network`, what evolution and the tasks use;
- :mod:`.kernel` — the compiled backend (numba), imported only when it is used.

Numerics: float64 throughout.  Finite inputs raise no warnings and no exceptions.  NaN inputs
propagate to every value that depends on them; infinite inputs follow IEEE arithmetic; sums
that overflow become infinite silently.  Every path sums a neuron's inputs from left to
right, as the stack machine pops them.  The one-row path uses the reference's formulas and
C library functions and gives the same bits; the batched paths agree to a few ulps (numpy's
vectorised ``exp`` and ``tanh``) and give each row the bits it gets in a batch of one.
"""

from ..errors import InputError, WeightsError
from .activations import ACTIVATION_TABLE, Activation, activation_function
from .mapping import check_mapping, json_steps
from .network import Network
from .reference import evaluate_reference

__all__ = [
    "ACTIVATION_TABLE",
    "Activation",
    "InputError",
    "Network",
    "WeightsError",
    "activation_function",
    "check_mapping",
    "evaluate_reference",
    "json_steps",
]
