"""The definitions of the double pole's specification (``docs/dpole.md``) every runner shares.

Input names, trial lengths, Gruau's damping fitness (Gruau, Whitley & Pyeatt 1996), the
625 starts of the generalisation test, and the checks of a genome against the task (its
input names, its one output): used by the numpy runners of :mod:`.trial` and the compiled
ones of :mod:`.compiled` alike.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ...errors import EantError
from ...model import Genome
from . import physics

__all__ = [
    "DAMPING_STEPS",
    "GENERALIZATION_STEPS",
    "GENERALIZATION_TARGET",
    "INPUTS",
    "INPUTS_NV",
    "MARKOV_STEPS",
    "PERTURBATION",
    "PERTURBED_SCALES",
    "TEST_STEPS",
    "WINDOW",
    "DoublePoleError",
    "check_steps",
    "damping_fitness",
    "damping_of",
    "generalization_starts",
    "input_columns",
    "output_is_sigmoid",
    "start_rows",
]

#: The champions' perturbed tests: the 100,000-action test from s0 once more with every
#: force scaled by 1 + ε and once by 1 − ε.  A controller whose balance hangs on the last
#: bits of the arithmetic fails one of them (measured on the 400 saved champions: of the
#: ones another implementation of tanh fails, these tests catch all; see docs/dpole.md).
PERTURBATION = 2.0**-40
PERTURBED_SCALES: tuple[float, ...] = (1.0 + PERTURBATION, 1.0 - PERTURBATION)

#: Input names with velocities (Markov) and without (non-Markov), in observation order.
INPUTS: tuple[str, ...] = ("x", "x_dot", "theta1", "theta1_dot", "theta2", "theta2_dot")
INPUTS_NV: tuple[str, ...] = ("x", "theta1", "theta2")
#: Actions of a Markov trial (its fitness, solved at this many), of a damping-fitness
#: trial, of the champion's test without velocities and of each generalisation trial.
MARKOV_STEPS = 100_000
DAMPING_STEPS = 1_000
TEST_STEPS = 100_000
GENERALIZATION_STEPS = 1_000
#: The damping fitness looks at the last this many balanced states.
WINDOW = 100
#: The generalisation test: the score of 625 needed to solve the non-Markov task.
GENERALIZATION_TARGET = 200


class DoublePoleError(EantError, ValueError):
    """A genome that does not fit the double pole (its inputs, its outputs), or a bad
    start state or number of actions."""


def damping_fitness(balanced: int, window_sum: float) -> float:
    """Gruau's damping fitness of a trial that balanced ``balanced`` actions, with
    ``window_sum`` the sum of ``|x| + |ẋ| + |θ1| + |θ̇1|`` over its last 100 balanced
    states (ignored for ``balanced ≤ 100``).  A sum of 0 (the system at rest) is infinite."""
    f1 = balanced / 1000.0
    if balanced <= WINDOW:
        return 0.1 * f1
    f2 = 0.75 / window_sum if window_sum > 0 else math.inf
    return 0.1 * f1 + 0.9 * f2


def generalization_starts() -> np.ndarray:
    """The 625 starts of the generalisation test, shape (625, 6): x, ẋ, θ1, θ̇1 each take
    ``v·span − span/2`` for v in 0.05, 0.25, 0.5, 0.75, 0.95 (x slowest, then ẋ, θ1, θ̇1);
    θ2 = θ̇2 = 0.  Spans 4.32 m, 2.70 m/s, 0.12566304 rad, 0.30019504 rad/s (NEAT's)."""
    levels = (0.05, 0.25, 0.5, 0.75, 0.95)
    spans = (4.32, 2.70, 0.12566304, 0.30019504)
    out = np.zeros((625, 6))
    k = 0
    for a in levels:
        for b in levels:
            for c in levels:
                for d in levels:
                    out[k, :4] = [
                        v * span - span / 2 for v, span in zip((a, b, c, d), spans, strict=True)
                    ]
                    k += 1
    return out


def input_columns(genome: Genome, velocities: bool) -> np.ndarray:
    """Which observation column feeds each of the genome's inputs (by name, any subset)."""
    names = INPUTS if velocities else INPUTS_NV
    unknown = [n for n in genome.inputs if n not in names]
    if unknown:
        task = "dpole" if velocities else "dpole-nv"
        raise DoublePoleError(
            f"{task}: the network reads input {unknown[0]!r}; the inputs are {', '.join(names)}"
        )
    return np.array([names.index(n) for n in genome.inputs], dtype=np.intp)


def output_is_sigmoid(genome: Genome) -> bool:
    """Check that ``genome`` has one output; True when that output neuron is a sigmoid
    (its force is ``10·(2o − 1)``), False for any other activation (``10·clip(y)``)."""
    outs = genome.structure.outputs
    if len(outs) != 1:
        raise DoublePoleError(
            f"double pole: the network must have 1 output (the force) but has {len(outs)}"
        )
    return genome.activation_of(outs[0]) == "sigmoid"


def start_rows(start: Sequence[float] | np.ndarray | None, rows: int) -> np.ndarray:
    """``rows`` start states (rows, 6) from one start (4 or 6 values; θ2 = θ̇2 = 0 when 4),
    one per row, or None (s0)."""
    if start is None:
        return np.tile(np.array(physics.START), (rows, 1))
    s = np.asarray(start, dtype=np.float64)
    if s.ndim == 1:
        s = s[None, :]
    if s.ndim != 2 or s.shape[1] not in (4, 6) or s.shape[0] not in (1, rows):
        raise DoublePoleError(
            f"double pole: a start is (x, x_dot, theta1, theta1_dot[, theta2, theta2_dot]), "
            f"got shape {np.shape(start)}"
        )
    if not np.all(np.isfinite(s)):
        raise DoublePoleError("double pole: the start state must be finite")
    if s.shape[1] == 4:
        s = np.concatenate([s, np.zeros((s.shape[0], 2))], axis=1)
    return np.ascontiguousarray(np.broadcast_to(s, (rows, 6)), dtype=np.float64).copy()


def check_steps(steps: int) -> int:
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise DoublePoleError(f"double pole: expected steps >= 1 but got steps={steps!r}")
    return int(steps)


def damping_of(balanced: np.ndarray, sums: np.ndarray) -> np.ndarray:
    """:func:`damping_fitness` of every row."""
    return np.array(
        [damping_fitness(int(t), float(s)) for t, s in zip(balanced, sums, strict=True)]
    )
