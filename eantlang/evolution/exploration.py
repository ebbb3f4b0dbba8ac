"""Structural selection and exploration, EANT's large time-scale (thesis §5.3.5–5.3.6).

:func:`explore` makes the population of the next generation from the ranked one: the
survivors (:func:`survivors`) and their structurally mutated offspring.

Selection.  The structures ranked best first, the better half survives, and so does every structure
younger than ``protection_age`` exploration generations (M) "regardless of its fitness".
Survivors leave room for at least one offspring, so that exploration never stalls: they are
at most ``max_structures - 1`` — cut from the worst *non-protected* survivors up, never a
protected one and never the best structure.  When protected structures alone (with the best)
fill the cap, they all survive and one offspring is still made: the population then exceeds
``max_structures`` for one generation (until those structures come of age).

(Before this rule the survivors were cut to ``max_structures - 1`` after the protected ones
were added, which could drop a protected structure: 2 of 227 over seeds 600–609.)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

import numpy as np

from ..evaluation import fpmath_arrays
from ..model import Genome
from .config import EvolutionConfig
from .records import ProgressScan, Species

if TYPE_CHECKING:
    from .checkpoint import RunState
    from .records import GenerationRecord

#: A rise of the best fitness by more than this fraction of its size counts as progress for
#: :func:`restart_due` (the crawler's plateau creeps from 0.471 to 0.473 cm/step).
PROGRESS = 1e-3

__all__ = [
    "explore",
    "mutation_options",
    "offspring_room",
    "restart_due",
    "restart_weights",
    "survivors",
    "windows",
]


class _Ranked(Protocol):
    born: int


S = TypeVar("S", bound=_Ranked)


def survivors(
    ranked: Sequence[S], generation: int, *, cap: int, protection_age: int
) -> list[S]:
    """The survivors of ``ranked`` (the population best first) after exploration
    generation ``generation``, best first: the better half and every protected structure
    (``generation - born < protection_age``), the worst non-protected ones (never the best)
    cut while there are more than ``max(cap - 1, 1)``."""
    half = math.ceil(len(ranked) / 2)
    protected = [generation - sp.born < protection_age for sp in ranked]
    keep = [k for k in range(len(ranked)) if k < half or protected[k]]
    excess = len(keep) - max(cap - 1, 1)
    if excess > 0:
        dropped = set()
        for k in reversed(keep[1:]):
            if excess == 0:
                break
            if not protected[k]:
                dropped.add(k)
                excess -= 1
        keep = [k for k in keep if k not in dropped]
    return [ranked[k] for k in keep]


def offspring_room(survivors: int, cap: int) -> int:
    """Offspring places beside ``survivors`` structures under the cap: at least one."""
    return max(cap - survivors, 1)


def mutation_options(config: EvolutionConfig) -> dict[str, Any]:
    """The keyword arguments of :func:`eantlang.operators.mutate_structure` that
    ``config`` sets (the operations' weights, forced mutation, new neurons' activation and
    input weights); ``p_m`` apart."""
    options: dict[str, Any] = {"init_scale": config.subnetwork_weight_scale}
    if config.operation_weights is not None:
        options["weights"] = dict(config.operation_weights)
    if not config.force_mutation:
        options["at_least_one"] = False
    if config.hidden_activation is not None:
        options["activation"] = config.hidden_activation
    return options


def restart_weights(genome: Genome, rng: np.random.Generator, scale: float) -> Genome:
    """``genome`` with every weight but the output neurons' own redrawn ``N(0, scale²)``:
    the structure in a fresh basin."""
    w = genome.weights.copy()
    redraw = np.ones(w.size, dtype=bool)
    redraw[list(genome.structure.outputs)] = False
    w[redraw] = fpmath_arrays.normal(rng, 0.0, scale, int(redraw.sum()))
    return genome.with_weights(w)


def windows(elapsed: int, trials: int, growth: float = 1.0) -> int:
    """How many restart windows have ended ``elapsed`` interactions after the last
    progress: the first is ``trials`` long, each next one ``growth`` times the one before
    (ends at K, K + gK, K + gK + g²K, ...; ``growth`` 1: every K)."""
    if growth == 1:
        return elapsed // trials
    n, end, width = 0, 0.0, float(trials)
    while end + width <= elapsed:
        end, width, n = end + width, width * growth, n + 1
    return n


def restart_due(
    history: Sequence[GenerationRecord],
    trials: int,
    scan: ProgressScan | None = None,
    growth: float = 1.0,
) -> bool:
    """Whether the run restarts after the last generation of ``history``: the best fitness
    has not risen (by more than :data:`PROGRESS` of its size) for ``trials`` interactions,
    or for another window since the last restart, each window ``growth`` times the one
    before (:func:`windows`; a fresh start must beat the run's best, not only its own).  A
    function of the history alone, so a resumed run restarts where the uninterrupted one
    does; ``scan`` (kept by the caller between calls on one growing history) reads only the
    records added since the last call, and the whole history again if it is not the one
    read before."""
    if not history:
        return False
    scan = ProgressScan() if scan is None else scan
    if scan.seen > len(history) or (scan.seen and history[scan.seen - 1] is not scan.last):
        scan.__init__()  # another history: read it from the start
    for rec in history[scan.seen :]:
        f = -math.inf if math.isnan(rec.best_fitness) else rec.best_fitness
        margin = PROGRESS * abs(scan.best) if math.isfinite(scan.best) else 0.0
        if f > scan.best + margin:
            scan.best, scan.since = f, rec.interactions
    scan.seen, scan.last = len(history), history[-1]
    since = scan.since
    now = history[-1].interactions
    before = max(history[-2].interactions, since) if len(history) > 1 else since
    return windows(now - since, trials, growth) > windows(before - since, trials, growth)


def restarted(config: EvolutionConfig, st: RunState, gen: int, root: Genome) -> list[Species]:
    """The population after a restart: ``initial_structures`` copies of ``root``, the
    initial structure, with fresh weights (:func:`restart_weights`), as at the start of a
    run.  (The run's best controller stays its result, ``st.best``.)"""
    assert config.initial_weight_scale is not None  # filled in by for_task
    return [
        _newborn(st, restart_weights(root, st.rng, config.initial_weight_scale), config, gen + 1)
        for _ in range(config.initial_structures)
    ]


def _newborn(st: RunState, genome: Genome, config: EvolutionConfig, born: int) -> Species:
    """A new structure of the population, born in generation ``born``: the run's next
    species id (its name ``s<id>``), step sizes ``sigma0`` and no fitness yet."""
    sid = st.next_species
    st.next_species += 1
    sigmas = np.full(len(genome), config.sigma0)
    return Species(sid, genome.replace(name=f"s{sid}"), sigmas, math.nan, born)


def explore(
    ranked: list[Species],
    config: EvolutionConfig,
    st: RunState,
    gen: int,
    root: Callable[[], Genome] | None = None,
) -> list[Species]:
    """The population of generation ``gen + 1``: the survivors of ``ranked`` (best first)
    and their offspring.

    Each survivor, best first, yields ``offspring`` children while there is room
    (:func:`offspring_room`); with probability ``p_crossover`` a child is first the
    crossover child of its parent and another survivor; then it is structurally mutated
    (:func:`mutation_options`; a child that nothing changed, with ``force_mutation``
    False, is a copy of its parent — a new structure all the same); with probability
    ``restart_fraction`` its weights are redrawn (:func:`restart_weights`).  Every random
    number comes from the run's exploration generator ``st.rng``, in that order (the
    restart draw only when ``restart_fraction > 0``).

    With ``stagnation_trials`` > 0 and :func:`restart_due` (windows growing by
    ``stagnation_growth``), the run starts over instead: fresh copies of the initial
    structure ``root()`` (:func:`restarted`).
    """
    k = config.stagnation_trials
    growth = 1.0 if config.stagnation_growth is None else config.stagnation_growth
    if k and root is not None and restart_due(st.history, k, st.progress, growth):
        return restarted(config, st, gen, root())
    from ..operators import IdSource, LineageError, StructureError, crossover, mutate_structure

    kept = survivors(ranked, gen, cap=config.max_structures, protection_age=config.protection_age)
    room = offspring_room(len(kept), config.max_structures)
    options = mutation_options(config)
    ids = IdSource(st.next_id)
    rng = st.rng
    children: list[Species] = []
    for k in range(min(room, len(kept) * config.offspring)):
        parent = kept[k % len(kept)]
        genome = parent.genome
        if len(kept) > 1 and rng.random() < config.p_crossover:
            others = [sp for sp in kept if sp is not parent]
            other = others[int(rng.integers(len(others)))]
            try:
                genome = crossover(genome, other.genome, rng)
            except LineageError:
                genome = parent.genome
        try:
            child = mutate_structure(genome, rng, ids, p_m=config.p_m, **options)
        except StructureError:
            continue
        if config.restart_fraction > 0 and rng.random() < config.restart_fraction:
            assert config.initial_weight_scale is not None  # filled in by for_task
            child = restart_weights(child, rng, config.initial_weight_scale)
        born = _newborn(st, child, config, gen + 1)
        if parent.carried is not None and child.genes == parent.genome.genes:
            # A copy of its parent's structure continues a copy of its CMA-ES (cmaes_carry).
            born = dataclasses.replace(born, carried=parent.carried.copy())
        children.append(born)
    st.next_id = ids.next_id
    return kept + children
