"""Whole double-pole trials in one compiled call: the kernel's networks drive the physics.

Every (genome, weight vector, start) pair of a batch runs its full trial inside one
``@njit(cache=True)`` loop: observe (:func:`~eantlang.tasks.dpole.physics.observe`), one
network step (:func:`eantlang.evaluation.kernel.forward`), the force, two RK4 steps, the
failure check and the damping window — no Python between actions.  The results are those
of :func:`eantlang.tasks.dpole.trial.run_population` (the numpy path): bit for bit for
linear outputs, to the last bit of the C library's ``tanh``/``exp`` otherwise (see the
kernel's documentation; a trial that runs close to a limit for 100,000 actions may then
end one action apart).

The champion tests use two more loops over the same trial (:func:`_trial`): :func:`resume`
continues a trial from where :func:`run_pairs` left it (``ends=True``), with the same bits
as the uninterrupted trial, and :func:`grid` runs the starts of the generalisation test in
order, stopping once the score is decided against a target.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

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

__all__ = ["Ends", "grid", "record", "resume", "run_pairs"]


@njit(cache=True, error_model="numpy")
def _trial(
    code, g, w, sigmoid, s, state, values, out, obs, ring, velocities, steps, scale
):  # pragma: no cover - compiled
    """At most ``steps`` actions of genome ``g`` from the physical state ``s`` and the
    network's recurrent ``state`` (both advanced in place); the actions balanced.  ``ring``
    receives |x| + |ẋ| + |θ1| + |θ̇1| of the balanced states (the damping window).  The
    force is multiplied by ``scale`` (1.0 but in the champions' perturbed tests: x·1.0 is
    x, bit for bit)."""
    t_bal = 0
    for t in range(steps):
        observe(s, velocities, obs)
        forward(code, g, w, obs, state, values, out)
        advance(s, force(out[0], sigmoid) * scale)
        if failed(s):
            break
        t_bal = t + 1
        ring[t_bal % WINDOW] = abs(s[0]) + abs(s[1]) + abs(s[2]) + abs(s[3])
    return t_bal


@njit(cache=True)
def _scratch(sizes, velocities):  # pragma: no cover - compiled
    """A trial's buffers: the kernel's values, recurrent state and outputs, the
    observation, the physical state and the damping window."""
    return (
        np.empty(max(sizes[0], 1)),
        np.empty(max(sizes[1], 1)),
        np.empty(max(sizes[2], 1)),
        np.empty(6 if velocities else 3),
        np.empty(6),
        np.empty(WINDOW),
    )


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
    finals,
    nets,
):  # pragma: no cover - compiled
    values, state, out, obs, s, ring = _scratch(sizes, velocities)
    for b in range(len(pair_genome)):
        g = pair_genome[b]
        w = weights[pair_offset[b] : pair_offset[b] + genes[g]]
        state[:] = 0.0
        for i in range(6):
            s[i] = starts[b, i]
        t_bal = _trial(
            code, g, w, sigmoid[g], s, state, values, out, obs, ring, velocities, steps, 1.0
        )
        balanced[b] = t_bal
        total = 0.0
        if t_bal > WINDOW:
            for i in range(t_bal - WINDOW + 1, t_bal + 1):
                total += ring[i % WINDOW]
        sums[b] = total
        # Where the trial ended: a trial that balanced all its actions can be continued.
        finals[b, :] = s
        nets[b, :] = state


@njit(cache=True, error_model="numpy")
def _resume(code, sizes, w, sigmoid, s, state, velocities, steps, scale):  # pragma: no cover
    values, _, out, obs, _, ring = _scratch(sizes, velocities)
    return _trial(code, 0, w, sigmoid, s, state, values, out, obs, ring, velocities, steps, scale)


@njit(cache=True, error_model="numpy")
def _grid(
    code, sizes, w, sigmoid, starts, order, velocities, steps, target, balanced
):  # pragma: no cover - compiled
    values, state, out, obs, s, ring = _scratch(sizes, velocities)
    score = 0
    n = len(order)
    for k in range(n):
        b = order[k]
        state[:] = 0.0
        for i in range(6):
            s[i] = starts[b, i]
        t_bal = _trial(
            code, 0, w, sigmoid, s, state, values, out, obs, ring, velocities, steps, 1.0
        )
        balanced[b] = t_bal
        if t_bal == steps:
            score += 1
        if target >= 0 and (score >= target or score + n - 1 - k < target):
            break
    return score


def _sizes(packed) -> np.ndarray:
    """The kernel's buffer, recurrent state and output sizes for ``packed``."""
    return np.array([packed.max_buffer, packed.max_recurrent, packed.max_outputs])


def _prepare(genomes: Sequence[Genome], weights_list: Sequence[np.ndarray], velocities: bool):
    """The kernel's arrays of (genome, weight row) pairs, checked: the packed genomes,
    whether each one's output is a sigmoid, and :func:`flat_weights`' pair arrays."""
    names = INPUTS if velocities else INPUTS_NV
    for genome in genomes:
        input_columns(genome, velocities)
    sigmoid = np.array([output_is_sigmoid(g) for g in genomes], dtype=np.bool_)
    packed = pack(genomes, names)
    try:
        pair_genome, pair_offset, flat = flat_weights(packed, weights_list)
    except KernelError as exc:
        raise DoublePoleError(f"double pole: {exc}") from None
    return packed, sigmoid, pair_genome, pair_offset, flat


class Ends(NamedTuple):
    """Where each trial of :func:`run_pairs` ended: the physical state (pairs, 6) and the
    network's recurrent state (pairs, at least 1 column), after its last action."""

    states: np.ndarray
    nets: np.ndarray


def run_pairs(
    genomes: Sequence[Genome],
    weights_list: Sequence[np.ndarray],
    starts: np.ndarray,
    *,
    velocities: bool,
    steps: int,
    ends: bool = False,
) -> tuple[np.ndarray, np.ndarray] | tuple[np.ndarray, np.ndarray, Ends]:
    """Trials of every (genome, weight row) pair: genome 0's rows of ``weights_list[0]``,
    then genome 1's, ...; ``starts`` (pairs, 6) one start per pair.  Returns
    ``(balanced, damping)`` per pair: the actions balanced and Gruau's damping fitness
    (as :func:`eantlang.tasks.dpole.trial.run_population`); with ``ends`` also the
    :class:`Ends` of the trials (a trial that balanced ``steps`` actions continues from
    there by :func:`resume` as if it had never stopped)."""
    packed, sigmoid, pair_genome, pair_offset, flat = _prepare(genomes, weights_list, velocities)
    n = len(pair_genome)
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    if starts.shape != (n, 6):
        raise DoublePoleError(f"double pole: expected starts of shape ({n}, 6), got {starts.shape}")
    balanced = np.zeros(n, dtype=np.int64)
    sums = np.zeros(n)
    sizes = _sizes(packed)
    finals = np.empty((n, 6))
    nets = np.empty((n, max(int(sizes[1]), 1)))
    _episodes(
        packed.code,
        packed.genes,
        sizes,
        pair_genome,
        pair_offset,
        flat,
        sigmoid,
        starts,
        velocities,
        int(steps),
        balanced,
        sums,
        finals,
        nets,
    )
    damping = damping_of(balanced, sums)
    if ends:
        return balanced, damping, Ends(finals, nets)
    return balanced, damping


def _one(genome: Genome, velocities: bool):
    packed, sigmoid, _, _, w = _prepare([genome], [genome.weights], velocities)
    return packed, w, sigmoid[0]


def resume(
    genome: Genome,
    state: np.ndarray,
    net: np.ndarray,
    *,
    velocities: bool,
    steps: int,
    scale: float = 1.0,
) -> tuple[int, Ends]:
    """Continue a trial of ``genome`` (its own weights) that balanced every action so far
    and ended in the physical ``state`` (6,) with the recurrent state ``net`` (an
    :class:`Ends` row of :func:`run_pairs`) for at most ``steps`` more actions: the actions
    balanced of those, and where it ended (one row).  The arguments are left as they were.
    ``scale`` multiplies every force (the champions' perturbed tests; 1.0 changes nothing)."""
    packed, w, sigmoid = _one(genome, velocities)
    s = np.array(state, dtype=np.float64)
    rec = np.zeros(max(int(packed.max_recurrent), 1))
    k = min(len(net), len(rec))
    rec[:k] = net[:k]
    t = _resume(
        packed.code, _sizes(packed), w, sigmoid, s, rec, velocities, int(steps), float(scale)
    )
    return int(t), Ends(s[None, :], rec[None, :])


def grid(
    genome: Genome,
    starts: np.ndarray,
    *,
    velocities: bool,
    steps: int,
    target: int = -1,
    order: np.ndarray | None = None,
) -> tuple[int, np.ndarray]:
    """Trials of ``genome`` (its own weights) from each row of ``starts`` in order (or in
    the order of the row indices ``order``, a permutation), for at most ``steps`` actions:
    the number balanced throughout, and each start's T (in the rows' order).  With
    ``target`` ≥ 0, stops as soon as the score is decided against it (reached, or out of
    reach): the starts not run get T = -1.  The order changes only which starts an early
    stop leaves out, never whether the score reaches the target."""
    packed, w, sigmoid = _one(genome, velocities)
    starts = np.ascontiguousarray(starts, dtype=np.float64)
    n = len(starts)
    if order is None:
        order = np.arange(n, dtype=np.int64)
    order = np.ascontiguousarray(order, dtype=np.int64)
    if sorted(order.tolist()) != list(range(n)):
        raise DoublePoleError(f"double pole: order must be a permutation of range({n})")
    balanced = np.full(n, -1, dtype=np.int64)
    score = _grid(
        packed.code,
        _sizes(packed),
        w,
        sigmoid,
        starts,
        order,
        velocities,
        int(steps),
        int(target),
        balanced,
    )
    return int(score), balanced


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
