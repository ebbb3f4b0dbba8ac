"""The population a run starts from (thesis §5.3.3; seed paper section 3, figure 9(a)).

Generation 0 holds ``initial_structures`` structures: copies of the task's initial structure
(:meth:`eantlang.tasks.base.Task.initial`, or the minimal network — one neuron of the task's
activation per output reading every input — with a bias gene per output when
``initial_bias`` says so) with independent random weights; or, for a run started from a
genome of the user's (``evolve(..., initial=genome)``), that genome and structural
mutations of it, its weights kept.  Every random number comes from
``SeedSequence([seed, 0])``, the exploration generator the checkpoint carries on.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..evaluation import fpmath_arrays
from ..model import Bias, Genome, Neuron
from ..tasks.base import Task
from .checkpoint import RunState
from .config import EvolutionConfig
from .records import Species
from .rundir import RunError

__all__ = ["check_initial", "initial_state"]


def check_initial(genome: object, task: Task) -> None:
    """Refuse a starting genome that is invalid or does not fit ``task`` (its inputs, in
    order, and its number of outputs)."""
    from ..language.validate import validate

    if not isinstance(genome, Genome):
        raise TypeError(f"evolve: expected a Genome but got initial={genome!r:.60}")
    validate(genome)
    if tuple(genome.inputs) != tuple(task.inputs) or len(genome.structure.outputs) != task.outputs:
        raise RunError(
            f"evolve: the initial genome has inputs {' '.join(genome.inputs)} and "
            f"{len(genome.structure.outputs)} output(s); the task {task.name} needs inputs "
            f"{' '.join(task.inputs)} (in this order) and {task.outputs}"
        )


def initial_state(
    task: Task, config: EvolutionConfig, seed: int, initial: Genome | None = None
) -> RunState:
    """The state before generation 0: copies of the initial structure, random weights (or
    ``initial`` and structural mutations of it, its weights kept)."""
    from ..operators import IdSource, minimal

    st = RunState(task.name, seed)
    st.rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    ids = IdSource()
    scale = config.initial_weight_scale
    if initial is not None:
        return _from_genome(st, ids, config, initial)
    g0 = task.initial(ids=ids, rng=st.rng)
    if g0 is not None:
        ids.observe(g0)
    else:
        g0 = minimal(
            task.inputs,
            task.outputs,
            ids=ids,
            activation=task.activation,
            rng=st.rng,
            weight_scale=scale,
        )
        bias = config.initial_bias
        if bias is None:
            bias = bool(task.initial_bias)
        if bias:
            g0 = _with_bias(g0, st.rng, scale)
    outputs = set(g0.structure.outputs)
    for k in range(config.initial_structures):
        if k == 0:
            g = g0
        else:
            w = fpmath_arrays.normal(st.rng, 0.0, scale, len(g0))
            w[list(outputs)] = [g0.genes[i].weight for i in sorted(outputs)]
            g = g0.with_weights(w)
        st.population.append(
            Species(k, g.replace(name=f"s{k}"), np.full(len(g), config.sigma0), math.nan, 0)
        )
    st.next_species = config.initial_structures
    st.next_id = ids.next_id
    return st


def _with_bias(genome: Genome, rng: np.random.Generator, scale: float) -> Genome:
    """``genome`` with one more input per output neuron: a bias gene (EANT2's bias)."""
    s = genome.structure
    ends = {s.end[i]: i for i in s.outputs}
    genes = []
    for i, gene in enumerate(genome.genes):
        if i in ends:
            genes.append(Bias(float(fpmath_arrays.normal(rng, 0.0, scale))))
        if i in s.outputs:
            gene = Neuron(gene.id, gene.arity + 1, gene.weight, gene.activation)
        genes.append(gene)
    if len(genome) in ends:
        genes.append(Bias(float(fpmath_arrays.normal(rng, 0.0, scale))))
    return genome.replace(genes=tuple(genes))


def _from_genome(st: RunState, ids: Any, config: EvolutionConfig, g0: Genome) -> RunState:
    """The population of a run started from ``g0``: ``g0`` itself, then structural mutations
    of it (new genes' weights as exploration gives them, the others ``g0``'s)."""
    from ..operators import StructureError, mutate_structure
    from .exploration import mutation_options

    options = mutation_options(config)
    ids.observe(g0)
    for k in range(config.initial_structures):
        g = g0
        if k > 0:
            try:
                g = mutate_structure(g0, st.rng, ids, p_m=config.p_m, **options)
            except StructureError:
                g = g0
        st.population.append(
            Species(k, g.replace(name=f"s{k}"), np.full(len(g), config.sigma0), math.nan, 0)
        )
    st.next_species = config.initial_structures
    st.next_id = ids.next_id
    return st
