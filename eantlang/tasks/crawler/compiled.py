"""The crawler's physics compiled: whole trials of many controllers in one call.

The same contract as the numpy step of ``eantlang.tasks.crawler.physics`` (``docs/crawler.md``),
written as one loop compiled by numba: every (genome, weight vector) pair of
a batch — all the structures and weight vectors of an ES generation — runs its full trial
of N steps inside one call, the networks evaluated by :func:`eantlang.evaluation.kernel.
forward`.  No Python runs per step; trajectories are recorded only on request.

The public entry point is :func:`eantlang.tasks.crawler.trial.run_batch`.  Agreement with
:func:`~eantlang.tasks.crawler.run_population` (the numpy backend): the same
operations in the same order — ``radians`` as ``θ · (π/180)``, ``sin``/``cos`` of the C
library (which numpy also calls here: measured identical on this machine), the arm vector
of the pose a move starts from and ends in, ``clip`` as numpy's ``min(max(x, lo), hi)``,
the fitness as numpy's mean of the rewards — so a trial gives the same bits as on the
numpy backend wherever the network does (see :mod:`eantlang.evaluation.kernel`: ``linear``
and ``relu`` networks exactly, ``sigmoid``/``tanh``/``gauss`` to the last bit of
``exp``/``tanh``, which can then grow as any rounding difference does through 50 steps
of a chaotic-free but discontinuous physics: the touch sensor switches at a threshold).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np
from numba import njit

from ...evaluation.fpmath_jit import cos as _cos
from ...evaluation.fpmath_jit import sin as _sin
from ...evaluation.kernel import Packed, flat_weights, forward
from .physics import TOUCH_TOLERANCE, CrawlerParams

__all__ = ["run_packed"]


@functools.lru_cache(maxsize=16)
def _physics(params: CrawlerParams, touch_tolerance: float = TOUCH_TOLERANCE) -> np.ndarray:
    """The parameters as the compiled loop reads them (made once per parameter record; the
    array is never written)."""
    (lo1, hi1), (lo2, hi2) = params.theta1_range, params.theta2_range
    return np.array(
        [
            params.l1,
            params.l2,
            params.H,
            lo1,
            hi1,
            lo2,
            hi2,
            params.theta0[0],
            params.theta0[1],
            params.delta_max,
            params.H - touch_tolerance,
        ]
    )


@njit(cache=True, error_model="numpy")
def _trials(code, genes, pairs, offsets, weights, sizes, p, steps, rewards, record, rec):
    """Each pair's trial (genome ``pairs[b]``, weights ``weights[offsets[b]:]``): rewards
    (pairs, steps); with ``record``, ``rec`` (5, pairs, steps + 1) receives θ1, θ2, x0, y0
    and touch at t = 0..N.  ``sizes``: the buffer, state and output sizes to allocate."""
    l1, l2, h, lo1, hi1, lo2, hi2, th1, th2, dmax, ground = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10],
    )  # fmt: skip
    rad = math.pi / 180.0
    span1 = hi1 - lo1
    span2 = hi2 - lo2
    buf = np.empty(sizes[0])
    state = np.empty(sizes[1])
    x = np.empty(3)
    out = np.empty(max(sizes[2], 2))
    for b in range(len(pairs)):
        g = pairs[b]
        w = weights[offsets[b] : offsets[b] + genes[g]]
        state[:] = 0.0
        t1 = th1
        t2 = th2
        x0 = 0.0
        y0 = h
        a1 = t1 * rad
        a2 = t2 * rad
        dx = l1 * _sin(a1) + l2 * _sin(a2)
        dy = l1 * _cos(a1) - l2 * _cos(a2)
        for t in range(steps + 1):
            touch = -dy >= ground
            if record:
                rec[0, b, t] = t1
                rec[1, b, t] = t2
                rec[2, b, t] = x0
                rec[3, b, t] = y0
                rec[4, b, t] = 1.0 if touch else 0.0
            if t == steps:
                break
            x[0] = (t1 - lo1) / span1
            x[1] = (t2 - lo2) / span2
            x[2] = 1.0 if touch else 0.0
            forward(code, g, w, x, state, buf, out)
            # δ = δmax · clip(o, −1, 1), NaN as 0 (numpy's nan_to_num, then clip).
            o = out[0]
            c1 = 0.0 if o != o else (1.0 if o > 1.0 else (-1.0 if o < -1.0 else o))
            o = out[1]
            c2 = 0.0 if o != o else (1.0 if o > 1.0 else (-1.0 if o < -1.0 else o))
            n1 = t1 + dmax * c1
            n2 = t2 + dmax * c2
            # numpy's clip: max (a > b ? a : b), then min (a < b ? a : b).
            n1 = n1 if n1 > lo1 else lo1
            n1 = n1 if n1 < hi1 else hi1
            n2 = n2 if n2 > lo2 else lo2
            n2 = n2 if n2 < hi2 else hi2
            a1 = n1 * rad
            a2 = n2 * rad
            ndx = l1 * _sin(a1) + l2 * _sin(a2)
            ndy = l1 * _cos(a1) - l2 * _cos(a2)
            if touch:
                nx0 = x0 + dx - ndx
                rewards[b, t] = nx0 - x0
                x0 = nx0
                y0 = -ndy if -ndy > h else h
            else:
                rewards[b, t] = x0 - x0
            t1 = n1
            t2 = n2
            dx = ndx
            dy = ndy


def run_packed(
    packed: Packed,
    weights_list: Sequence[np.ndarray],
    params: CrawlerParams,
    touch_tolerance: float = TOUCH_TOLERANCE,
    *,
    trajectories: bool = False,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Every (genome, weight row) pair's trial in one compiled call: ``packed`` holds the
    controllers (fed the crawler's inputs in order), ``weights_list[i]`` the rows (P_i,
    genes of genome i) to try with genome i.  Returns the fitness of each pair (genome 0's
    rows first) and, with ``trajectories``, an array (5, pairs, N + 1) of θ1, θ2, x0, y0
    and touch at t = 0..N (else None).  Public entry point:
    :func:`eantlang.tasks.crawler.trial.run_batch`."""
    pair_genome, pair_offset, flat = flat_weights(packed, weights_list)
    n = params.steps
    b = len(pair_genome)
    rewards = np.empty((b, n))
    rec = np.empty((5, b, n + 1) if trajectories else (5, 0, 0))
    sizes = np.array([packed.max_buffer, packed.max_recurrent, packed.max_outputs])
    physics = _physics(params, touch_tolerance)
    _trials(
        packed.code, packed.genes, pair_genome, pair_offset, flat, sizes, physics, n, rewards,
        trajectories, rec,
    )  # fmt: skip
    fitness = np.add.reduce(rewards, axis=1) / n  # mean(axis=1): numpy's pairwise sum
    return fitness, (rec if trajectories else None)
