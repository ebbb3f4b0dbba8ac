"""Whole double-pole trials in one compiled call: the kernel's networks drive the physics.

Every (genome, weight vector, start) pair of a batch runs its full trial inside one
``@njit(cache=True)`` loop: observe (:func:`~eantlang.tasks.dpole.physics.observe`), one
network step (:func:`eantlang.evaluation.kernel.forward`), the force, two RK4 steps, the
failure check and the damping window — no Python between actions.  The results are those
of :func:`eantlang.tasks.dpole.trial.run_population` (the numpy path): bit for bit for
linear outputs, to the last bit of the C library's ``tanh``/``exp`` otherwise (see the
kernel's documentation; a trial that runs close to a limit for 100,000 actions may then
end one action apart).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

from ...evaluation.kernel import KernelError, flat_weights, forward, pack
from ...model import Genome
from .physics import advance, failed, force, observe
from .spec import (
    INPUTS,
    INPUTS_NV,
    WINDOW,
    DoublePoleError,
    damping_of,
    input_columns,
    output_is_sigmoid,
)

__all__ = ["record", "run_pairs"]


@njit(cache=True, error_model="numpy")
def _episodes(
    code,
    genes,
    sizes,
    pair_genome,
    pair_offset,
    weights,
    sigmoid,
    starts,
    velocities,
    steps,
    balanced,
    sums,
):  # pragma: no cover - compiled
    values = np.empty(max(sizes[0], 1))
    state = np.empty(max(sizes[1], 1))
    out = np.empty(max(sizes[2], 1))
    obs = np.empty(6 if velocities else 3)
    s = np.empty(6)
    ring = np.empty(WINDOW)
    for b in range(len(pair_genome)):
        g = pair_genome[b]
        w = weights[pair_offset[b] : pair_offset[b] + genes[g]]
        state[:] = 0.0
        for i in range(6):
            s[i] = starts[b, i]
        t_bal = 0
        for t in range(steps):
            observe(s, velocities, obs)
            forward(code, g, w, obs, state, values, out)
            advance(s, force(out[0], sigmoid[g]))
            if failed(s):
                break
            t_bal = t + 1
            ring[t_bal % WINDOW] = abs(s[0]) + abs(s[1]) + abs(s[2]) + abs(s[3])
        balanced[b] = t_bal
        total = 0.0
        if t_bal > WINDOW:
            for i in range(t_bal - WINDOW + 1, t_bal + 1):
                total += ring[i % WINDOW]
        sums[b] = total


def _sizes(packed) -> np.ndarray:
    """The kernel's buffer, recurrent state and output sizes for ``packed``."""
    return np.array([packed.max_buffer, packed.max_recurrent, packed.max_outputs])


def run_pairs(
    genomes: Sequence[Genome],
    weights_list: Sequence[np.ndarray],
    starts: np.ndarray,
    *,
    velocities: bool,
    steps: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Trials of every (genome, weight row) pair: genome 0's rows of ``weights_list[0]``,
    then genome 1's, ...; ``starts`` (pairs, 6) one start per pair.  Returns
    ``(balanced, damping)`` per pair: the actions balanced and Gruau's damping fitness
    (as :func:`eantlang.tasks.dpole.trial.run_population`)."""
    names = INPUTS if velocities else INPUTS_NV
    for genome in genomes:
        input_columns(genome, velocities)
    sigmoid = np.array([output_is_sigmoid(g) for g in genomes], dtype=np.bool_)
    packed = pack(genomes, names)
    try:
        pair_genome, pair_offset, flat = flat_weights(packed, weights_list)
    except KernelError as exc:
        raise DoublePoleError(f"double pole: {exc}") from None
    n = len(pair_genome)
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    if starts.shape != (n, 6):
        raise DoublePoleError(f"double pole: expected starts of shape ({n}, 6), got {starts.shape}")
    balanced = np.zeros(n, dtype=np.int64)
    sums = np.zeros(n)
    _episodes(
        packed.code,
        packed.genes,
        _sizes(packed),
        pair_genome,
        pair_offset,
        flat,
        sigmoid,
        starts,
        velocities,
        int(steps),
        balanced,
        sums,
    )
    return balanced, damping_of(balanced, sums)


@njit(cache=True, error_model="numpy")
def _recorded(code, sizes, weights, sigmoid, start, velocities, steps, states):  # pragma: no cover
    values = np.empty(max(sizes[0], 1))
    state = np.zeros(max(sizes[1], 1))
    out = np.empty(max(sizes[2], 1))
    obs = np.empty(6 if velocities else 3)
    s = start.copy()
    states[0] = s
    for t in range(steps):
        observe(s, velocities, obs)
        forward(code, 0, weights, obs, state, values, out)
        advance(s, force(out[0], sigmoid))
        states[t + 1] = s
        if failed(s):
            return t + 2
    return steps + 1


def record(genome: Genome, start: np.ndarray, *, velocities: bool, steps: int) -> np.ndarray:
    """The states of one trial of ``genome`` (its own weights) from ``start`` (6,): the
    start, the state after each action, the failing state last (what
    :func:`eantlang.tasks.dpole.trial.run_trial` records)."""
    names = INPUTS if velocities else INPUTS_NV
    input_columns(genome, velocities)
    sigmoid = output_is_sigmoid(genome)
    packed = pack([genome], names)
    states = np.empty((steps + 1, 6))
    n = _recorded(
        packed.code,
        _sizes(packed),
        np.ascontiguousarray(genome.weights),
        sigmoid,
        np.ascontiguousarray(start, dtype=np.float64),
        velocities,
        int(steps),
        states,
    )
    return states[:n].copy()
