"""Reusable checks for genetic operators, for eantlang's tests and for users' own operators.

The invariants of EANT's operators (thesis ch. 5; seed paper section 2) as plain functions
that raise ``AssertionError`` with a clear message, so that they work in any test runner:

- :func:`check_valid`, :func:`check_ids_unique` — a genome breaks no rule of the language;
- :func:`check_closure` — an operator maps a valid genome to a valid new genome, leaves its
  argument alone and gives the same result for the same RNG state;
- :func:`check_preserves_outputs` — an operator that only *adds* structure does not change
  what the network computes (new weights start at 0);
- :func:`check_contains_neurons`, :func:`check_fresh_ids`, :func:`check_lineage` — children
  keep their parents' neurons, new neurons get new ids, and a neuron never moves within a
  lineage (the condition that makes crossover by id closed).

:class:`LineageMachine` is a hypothesis ``RuleBasedStateMachine`` that evolves a lineage by
random mutations and crossovers and checks all of the above at every step; subclass it to
test your own operators, and :func:`lineage_machine` to start from other genomes.  See
``docs/testing.md``.  This module needs hypothesis (a test dependency).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import numpy as np

from ..language.printer import dumps
from ..language.validate import problems
from ..model import Genome, Neuron
from ..operators import OPERATIONS, IdSource, apply_operation, crossover, mutate_structure

try:
    from hypothesis import strategies as st
    from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, rule
except ImportError as exc:  # pragma: no cover - hypothesis is a test dependency
    raise ImportError(
        "eantlang.testing needs hypothesis: pip install 'eantlang[hypothesis]'"
    ) from exc

from .strategies import genomes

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

#: An operator as the checks call it: a genome and an RNG in, a new genome out.
Operator = Callable[[Genome, np.random.Generator], Genome]


def _show(genome: Genome) -> str:
    try:
        return dumps(genome).strip()
    except Exception:  # a genome with non-finite weights cannot be printed
        return repr(genome)


def check_valid(genome: object, *, what: str = "genome") -> Genome:
    """``genome`` is a :class:`Genome` without problems; return it."""
    if not isinstance(genome, Genome):
        raise AssertionError(f"{what}: expected a Genome but got {genome!r:.80}")
    found = problems(genome)
    if found:
        lines = "\n  ".join(str(p) for p in found)
        raise AssertionError(f"{what} is invalid:\n  {lines}\n{_show(genome)}")
    return genome


def check_ids_unique(genome: Genome, *, what: str = "genome") -> None:
    """No two neurons of ``genome`` share an id."""
    ids = genome.neuron_ids
    if len(set(ids)) != len(ids):
        dup = sorted({x for x in ids if ids.count(x) > 1})
        raise AssertionError(f"{what}: neuron ids used twice: {dup}\n{_show(genome)}")


def clone_rng(rng: np.random.Generator) -> np.random.Generator:
    """A new generator in the same state as ``rng`` (``rng`` is not advanced)."""
    bit = type(rng.bit_generator)()
    bit.state = rng.bit_generator.state
    return np.random.Generator(bit)


def check_closure(
    operator: Operator,
    genome: Genome,
    rng: np.random.Generator,
    *,
    deterministic: bool = True,
) -> Genome:
    """``operator(genome, rng)`` is a valid genome; return it.

    Also checks that ``genome`` is unchanged afterwards and, if ``deterministic``, that a
    second call with an RNG in the same state gives an equal genome.  An operator that
    takes an :class:`IdSource` should make its own in the wrapper, e.g.
    ``lambda g, r: mutate_structure(g, r, IdSource.above(g))``, so that both calls see the
    same ids.
    """
    check_valid(genome, what="the operator's argument")
    before = (genome.genes, genome.inputs, genome.name, genome.activation, genome.outputs)
    twin = clone_rng(rng) if deterministic else None
    child = check_valid(operator(genome, rng), what="the operator's result")
    after = (genome.genes, genome.inputs, genome.name, genome.activation, genome.outputs)
    if after != before:
        raise AssertionError("the operator changed its argument")
    if twin is not None:
        again = operator(genome, twin)
        if again != child:
            raise AssertionError(
                "the operator is not deterministic: the same RNG state gave\n"
                f"{_show(child)}\nand\n{_show(again)}"
            )
    return child


def check_preserves_outputs(
    operator: Operator,
    genome: Genome,
    rng: np.random.Generator,
    xs: Sequence[Sequence[float]] | np.ndarray | None = None,
    *,
    steps: int = 5,
    atol: float = 1e-12,
    rtol: float = 1e-12,
) -> Genome:
    """``operator(genome, rng)`` computes what ``genome`` computes; return the result.

    Both networks are run by :func:`eantlang.evaluation.evaluate_reference` on ``xs``
    (default: ``steps`` random time steps in [-1, 1], drawn from ``rng`` after the
    operator ran), recurrent state carried across steps; outputs must agree within
    ``atol + rtol * |output|`` (summing an extra 0 is exact; the tolerance allows for an
    interpreter that sums in another order).  The result must keep the inputs and the
    number of outputs.
    """
    from ..evaluation import evaluate_reference

    child = check_valid(operator(genome, rng), what="the operator's result")
    if child.inputs != genome.inputs:
        raise AssertionError(f"the inputs changed: {genome.inputs} -> {child.inputs}")
    if xs is None:
        xs = rng.uniform(-1.0, 1.0, size=(steps, len(genome.inputs)))
    before = evaluate_reference(genome, xs)
    after = evaluate_reference(child, xs)
    if before.shape != after.shape or not np.allclose(
        before, after, rtol=rtol, atol=atol, equal_nan=True
    ):
        raise AssertionError(
            f"the outputs changed:\n{before}\n->\n{after}\nbefore: {_show(genome)}\n"
            f"after: {_show(child)}"
        )
    return child


def check_contains_neurons(child: Genome, *parents: Genome) -> None:
    """Every neuron id of every parent is a neuron of ``child``."""
    have = set(child.neuron_ids)
    for k, parent in enumerate(parents):
        missing = sorted(set(parent.neuron_ids) - have)
        if missing:
            raise AssertionError(
                f"the child lost neurons {missing} of parent {k}\n"
                f"parent: {_show(parent)}\nchild: {_show(child)}"
            )


def check_fresh_ids(child: Genome, parents: Iterable[Genome], before: int, after: int) -> None:
    """The neurons of ``child`` that no parent has got ids from ``[before, after)``: the
    ids an :class:`IdSource` handed out between ``next_id == before`` and ``after``."""
    old: set[int] = set()
    for parent in parents:
        old.update(parent.neuron_ids)
    new = sorted(set(child.neuron_ids) - old)
    bad = [x for x in new if not before <= x < after]
    if bad:
        raise AssertionError(
            f"new neurons {bad} do not have fresh ids (the source handed out {before}..{after - 1})"
        )


def check_lineage(
    genomes_: Iterable[Genome], known: dict[int, tuple[int | None, str]] | None = None
) -> dict[int, tuple[int | None, str]]:
    """Genomes of one lineage: each neuron id has one parent neuron and one activation in
    all of them (and in ``known``, updated in place).  Returns the map id → (parent id,
    activation)."""
    seen = known if known is not None else {}
    for genome in genomes_:
        s = genome.structure
        for i, gene in enumerate(genome.genes):
            if type(gene) is not Neuron:
                continue
            p = s.parent[i]
            entry = (None if p is None else genome.genes[p].id, genome.activation_of(i))  # type: ignore[union-attr]
            old = seen.setdefault(gene.id, entry)
            if old != entry:
                raise AssertionError(
                    f"neuron N{gene.id} moved: (parent, activation) was {old}, now {entry}\n"
                    f"{_show(genome)}"
                )
    return seen


@st.composite
def related_genomes(
    draw: st.DrawFn,
    root: st.SearchStrategy[Genome] | None = None,
    *,
    max_steps: int = 4,
    p_m: float = 0.3,
) -> tuple[Genome, Genome]:
    """Two genomes of one lineage: a root (default: ``genomes(max_neurons=5)``) mutated by
    up to ``max_steps`` structural mutations along two branches that share one id source."""
    start = draw(root if root is not None else genomes(max_neurons=5, max_depth=3))
    ids = IdSource.above(start)
    pair = []
    for _ in range(2):
        g = start
        for seed in draw(st.lists(st.integers(0, 2**32 - 1), max_size=max_steps)):
            g = mutate_structure(g, np.random.default_rng(seed), ids, p_m=p_m)
        pair.append(g)
    return pair[0], pair[1]


_SEEDS = st.integers(0, 2**32 - 1)
_PICKS = st.integers(0, 2**16)


class LineageMachine(RuleBasedStateMachine):
    """A lineage evolved by random structural mutations and crossovers, checked at every
    step: every genome valid with unique ids, new neurons with fresh ids of the run's one
    :class:`IdSource`, children keeping their parents' neurons, no neuron ever moving.

    Override :meth:`mutate` and :meth:`cross` to test your own operators; set
    ``max_population`` (the oldest members leave first) and ``keeps_neurons`` (False for
    operators that may remove neurons).  ``TestX = MyMachine.TestCase`` runs it in pytest.
    """

    max_population: int = 6
    keeps_neurons: bool = True

    def __init__(self) -> None:
        super().__init__()
        self.population: list[Genome] = []
        self.ids = IdSource()
        self.lineage: dict[int, tuple[int | None, str]] = {}
        self.steps = 0

    # -- the operators under test (override these) ----------------------------------------

    def mutate(self, genome: Genome, rng: np.random.Generator, ids: IdSource) -> Genome:
        """One mutation of ``genome`` (default: EANT's structural mutation, ``p_m`` 0.2)."""
        return mutate_structure(genome, rng, ids, p_m=0.2)

    def cross(self, a: Genome, b: Genome, rng: np.random.Generator) -> Genome:
        """The child of ``a`` and ``b`` (default: :func:`eantlang.operators.crossover`)."""
        return crossover(a, b, rng)

    # -- bookkeeping ----------------------------------------------------------------------

    def start_with(self, root: Genome) -> None:
        """Begin the lineage at ``root``; the id source starts above its ids."""
        check_valid(root, what="the root")
        self.population = [root]
        self.ids = IdSource.above(root)
        check_lineage([root], self.lineage)

    def add(self, child: Genome, parents: Sequence[Genome], before: int) -> None:
        """Check ``child`` of ``parents`` (ids handed out from ``before``) and keep it."""
        check_valid(child, what="the child")
        check_ids_unique(child)
        if self.keeps_neurons:
            check_contains_neurons(child, *parents)
        # Fresh ids come from this run's source and name no neuron of the lineage yet.
        check_fresh_ids(child, parents, before, self.ids.next_id)
        reused = sorted(
            x
            for x in set(child.neuron_ids) - {i for p in parents for i in p.neuron_ids}
            if x in self.lineage
        )
        if reused:
            raise AssertionError(f"ids {reused} were used in the lineage before")
        check_lineage([child], self.lineage)
        self.population.append(child)
        if len(self.population) > self.max_population:
            del self.population[0]
        self.steps += 1

    # -- rules ----------------------------------------------------------------------------

    @initialize(root=genomes(max_neurons=5, max_depth=3))
    def start(self, root: Genome) -> None:
        self.start_with(root)

    @rule(pick=_PICKS, seed=_SEEDS)
    def mutation(self, pick: int, seed: int) -> None:
        parent = self.population[pick % len(self.population)]
        before = self.ids.next_id
        child = self.mutate(parent, np.random.default_rng(seed), self.ids)
        self.add(child, [parent], before)

    @rule(pick=_PICKS, neuron=_PICKS, op=st.sampled_from(OPERATIONS), seed=_SEEDS)
    def operation(self, pick: int, neuron: int, op: str, seed: int) -> None:
        parent = self.population[pick % len(self.population)]
        where = parent.structure.neurons
        index = sorted(where.values())[neuron % len(where)]
        before = self.ids.next_id
        child = apply_operation(parent, index, op, np.random.default_rng(seed), self.ids)
        if child is not None:
            self.add(child, [parent], before)

    @rule(pick_a=_PICKS, pick_b=_PICKS, seed=_SEEDS)
    def crossing(self, pick_a: int, pick_b: int, seed: int) -> None:
        a = self.population[pick_a % len(self.population)]
        b = self.population[pick_b % len(self.population)]
        before = self.ids.next_id
        child = self.cross(a, b, np.random.default_rng(seed))
        self.add(child, [a, b], before)
        if a == b and child != a:
            raise AssertionError(f"crossing a genome with itself changed it:\n{_show(child)}")

    @invariant()
    def population_is_valid(self) -> None:
        for k, genome in enumerate(self.population):
            check_valid(genome, what=f"member {k}")
        check_lineage(self.population)


def lineage_machine(
    root: st.SearchStrategy[Genome], base: type[LineageMachine] = LineageMachine
) -> type[LineageMachine]:
    """A subclass of ``base`` whose lineages start from genomes drawn from ``root``."""

    class Machine(base):  # type: ignore[valid-type, misc]
        @initialize(root=root)
        def start(self, root: Genome) -> None:
            self.start_with(root)

    Machine.__name__ = Machine.__qualname__ = f"{base.__name__}From"
    return Machine
