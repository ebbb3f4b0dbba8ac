"""Property tests of eantlang.operators on the shipped hypothesis strategies.

Closure of every operator, additions that keep the outputs, crossover that keeps every
neuron and gives a genome back when crossed with itself, the statistics of the
self-adaptive mutation, and a stateful lineage (eantlang.testing.LineageMachine).
"""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import eantlang
from eantlang.operators import (
    OPERATIONS,
    IdSource,
    LineageError,
    StructureError,
    apply_operation,
    crossover,
    full,
    grow,
    learning_rates,
    minimal,
    mutate_structure,
    recombine_discrete,
    recombine_intermediate,
    self_adaptive_mutation,
)
from eantlang.operators.crossover import gene_key
from eantlang.testing import (
    LineageMachine,
    check_closure,
    check_contains_neurons,
    check_lineage,
    check_preserves_outputs,
    check_valid,
    lineage_machine,
    related_genomes,
)
from eantlang.testing.strategies import genomes, input_sequences

SEEDS = st.integers(0, 2**32 - 1)
ADDITIONS = tuple(op for op in OPERATIONS if op != "remove-connection")


@given(genomes(), st.sampled_from(OPERATIONS), SEEDS)
def test_every_operation_at_every_neuron_is_closed(genome, op, seed):
    ids = IdSource.above(genome)
    for i in genome.structure.neurons.values():
        child = apply_operation(genome, i, op, np.random.default_rng(seed), ids)
        if child is None:
            continue
        check_valid(child)
        check_lineage([genome, child])
        assert child.inputs == genome.inputs and child.n_outputs == genome.n_outputs
        delta = len(child) - len(genome)
        assert delta == -1 if op == "remove-connection" else delta >= 1


@given(genomes(), SEEDS, st.sampled_from([0.0, 0.05, 0.5, 1.0]))
def test_mutate_structure_is_closed_and_deterministic(genome, seed, p_m):
    def op(g, r):
        return mutate_structure(g, r, IdSource.above(g), p_m=p_m)

    try:
        child = check_closure(op, genome, np.random.default_rng(seed))
    except StructureError:
        return  # nothing applies anywhere: no bias-free, jumper-free, input-free genome
    assert child != genome
    check_contains_neurons(child, genome)


@given(genomes(), st.sampled_from(ADDITIONS), SEEDS, st.data())
def test_additions_keep_the_outputs(genome, op, seed, data):
    xs = data.draw(input_sequences(genome))
    ids = IdSource.above(genome)

    def add(g, r):
        return mutate_structure(g, r, ids, p_m=0.5, op=op)

    with contextlib.suppress(StructureError):  # e.g. add-bias where every neuron has one
        check_preserves_outputs(add, genome, np.random.default_rng(seed), xs)


@given(genomes(), SEEDS, st.data())
def test_mutation_with_every_addition_keeps_the_outputs(genome, seed, data):
    xs = data.draw(input_sequences(genome, max_steps=4))
    ids = IdSource.above(genome)

    def add(g, r):
        return mutate_structure(g, r, ids, p_m=0.7, ops=ADDITIONS)

    # Only a genome without inputs whose neurons all have a bias and read every neuron
    # by jumpers has nothing left to add.
    with contextlib.suppress(StructureError):
        check_preserves_outputs(add, genome, np.random.default_rng(seed), xs)


@given(related_genomes(), SEEDS)
def test_crossover_of_one_lineage_keeps_every_neuron(pair, seed):
    a, b = pair
    child = check_valid(crossover(a, b, np.random.default_rng(seed)))
    check_contains_neurons(child, a, b)
    assert set(child.neuron_ids) == set(a.neuron_ids) | set(b.neuron_ids)
    check_lineage([a, b, child])
    assert child.inputs[: len(a.inputs)] == a.inputs
    assert set(child.inputs) == set(a.inputs) | set(b.inputs)
    # each neuron reads the multiset union of what it reads in either parent
    for nid in child.neuron_ids:
        got = _reads(child, nid)
        want = _reads(a, nid) | _reads(b, nid)
        assert got == want
    # the other order gives the same structure
    other = crossover(b, a, np.random.default_rng(seed))
    assert {n: _reads(other, n) for n in other.neuron_ids} == {
        n: _reads(child, n) for n in child.neuron_ids
    }


def _reads(genome, nid):
    from collections import Counter

    if nid not in genome.structure.neurons:
        return Counter()
    i = genome.neuron_index(nid)
    return Counter(gene_key(genome.genes[c]) for c in genome.structure.children[i])


@given(genomes(), SEEDS)
def test_crossing_a_genome_with_itself_gives_it_back(genome, seed):
    assert crossover(genome, genome, np.random.default_rng(seed)) == genome


@given(genomes(), genomes(), SEEDS)
def test_crossover_of_strangers_is_valid_or_a_lineage_error(a, b, seed):
    try:
        child = crossover(a, b, np.random.default_rng(seed))
    except LineageError as exc:
        assert "not of one lineage" in str(exc)
        return
    check_valid(child)
    check_contains_neurons(child, a, b)


@given(
    st.lists(st.sampled_from(["a", "b", "c", "d", "e"]), min_size=1, max_size=5, unique=True),
    st.integers(1, 3),
    st.integers(0, 3),
    SEEDS,
    st.sampled_from([grow, full]),
)
def test_initial_structures_are_valid(inputs, outputs, depth, seed, method):
    rng = np.random.default_rng(seed)
    g = method(inputs, outputs, depth, rng, ids=IdSource(), max_arity=min(3, len(inputs)))
    check_valid(g)
    assert g.n_outputs == outputs and g.inputs == tuple(inputs)
    assert g.neuron_ids == tuple(range(len(g.neuron_ids)))
    check_valid(minimal(inputs, outputs, ids=IdSource(), rng=rng))


# -- parametric mutation -----------------------------------------------------------------


@given(
    st.tuples(st.integers(1, 4), st.integers(1, 6)),
    SEEDS,
    st.floats(1e-6, 10.0),
)
def test_self_adaptive_mutation_shapes_floor_and_determinism(shape, seed, sigma):
    w = np.random.default_rng(seed).normal(size=shape)
    s = np.full(shape, sigma)
    w1, s1 = self_adaptive_mutation(w, s, np.random.default_rng(seed), eps0=1e-3)
    w2, s2 = self_adaptive_mutation(w, s, np.random.default_rng(seed), eps0=1e-3)
    assert w1.shape == s1.shape == shape
    assert np.array_equal(w1, w2) and np.array_equal(s1, s2)
    assert np.all(s1 >= 1e-3)
    assert not np.shares_memory(w1, w) and np.array_equal(
        w, np.random.default_rng(seed).normal(size=shape)
    )
    # one vector alone gives what it gives as the only row of a batch
    v1, t1 = self_adaptive_mutation(w[0], s[0], np.random.default_rng(seed), eps0=1e-3)
    b1, c1 = self_adaptive_mutation(w[:1], s[:1], np.random.default_rng(seed), eps0=1e-3)
    assert v1.shape == (shape[1],)
    assert np.array_equal(v1, b1[0]) and np.array_equal(t1, c1[0])


def test_self_adaptive_mutation_statistics():
    rows, n = 20_000, 8
    w = np.zeros((rows, n))
    s = np.full((rows, n), 0.5)
    w1, s1 = self_adaptive_mutation(w, s, np.random.default_rng(7), eps0=1e-9)
    tp, t = learning_rates(n)
    assert tp == pytest.approx(1 / np.sqrt(16)) and t == pytest.approx(1 / np.sqrt(2 * np.sqrt(8)))
    log = np.log(s1 / 0.5)
    assert abs(log.mean()) < 0.01
    assert log.var() == pytest.approx(tp**2 + t**2, rel=0.03)
    # the common factor: coordinates of one row are correlated by τ'^2 / (τ'^2 + τ^2)
    corr = np.corrcoef(log[:, 0], log[:, 1])[0, 1]
    assert corr == pytest.approx(tp**2 / (tp**2 + t**2), abs=0.03)
    # the weights move by the new step sizes
    z = w1 / s1
    assert abs(z.mean()) < 0.01 and z.std() == pytest.approx(1.0, rel=0.02)


def test_self_adaptive_mutation_floor_and_errors():
    w, s = np.zeros(3), np.full(3, 1e-12)
    _, s1 = self_adaptive_mutation(w, s, np.random.default_rng(0))
    assert np.all(s1 == 1e-4)
    with pytest.raises(eantlang.EantError, match="shape"):
        self_adaptive_mutation(np.zeros(3), np.ones(4), np.random.default_rng(0))
    with pytest.raises(ValueError, match="sigmas"):
        self_adaptive_mutation(np.zeros(3), -np.ones(3), np.random.default_rng(0))
    with pytest.raises(ValueError, match="n >= 1"):
        self_adaptive_mutation(np.zeros(0), np.ones(0), np.random.default_rng(0))
    with pytest.raises(TypeError):
        self_adaptive_mutation(w, s, 0)  # type: ignore[arg-type]


@given(st.integers(1, 5), st.integers(1, 6), SEEDS)
def test_recombination(k, n, seed):
    rng = np.random.default_rng(seed)
    parents = rng.normal(size=(k, n))
    mean = recombine_intermediate(parents)
    assert mean.shape == (n,) and np.allclose(mean, parents.sum(axis=0) / k)
    child = recombine_discrete(parents, np.random.default_rng(seed))
    assert child.shape == (n,)
    assert all(child[i] in parents[:, i] for i in range(n))
    assert np.array_equal(child, recombine_discrete(parents, np.random.default_rng(seed)))
    with pytest.raises(ValueError, match=r"\(k, n\)"):
        recombine_intermediate(parents[0])


def test_genome_weights_round_trip_through_parametric_mutation():
    g = eantlang.load("examples/fig5.eant")[0]
    w, _ = self_adaptive_mutation(g.weights, np.full(len(g), 0.1), np.random.default_rng(0))
    h = g.with_weights(w)
    assert h.genes != g.genes and [type(x) for x in h] == [type(x) for x in g]
    check_valid(h)


# -- the checks of eantlang.testing catch broken operators --------------------------------


def test_checks_catch_broken_operators():
    g = eantlang.load("examples/fig5.eant")[0]
    rng = np.random.default_rng(0)
    with pytest.raises(AssertionError, match="invalid"):
        check_closure(lambda x, r: x.replace(genes=x.genes[:-1]), g, rng)
    with pytest.raises(AssertionError, match="not deterministic"):
        check_closure(
            lambda x, r: x.with_weights(r.normal(size=len(x)) if r is rng else x.weights), g, rng
        )
    with pytest.raises(AssertionError, match="outputs changed"):
        check_preserves_outputs(lambda x, r: x.with_weights(x.weights * 2), g, rng)
    with pytest.raises(AssertionError, match="lost neurons"):
        check_contains_neurons(eantlang.parse("N0/1 Ix"), g)
    with pytest.raises(AssertionError, match="moved"):
        check_lineage([g, eantlang.parse("N0/1 N3/1 Ix")])


# -- a stateful lineage -------------------------------------------------------------------

TestLineage = LineageMachine.TestCase
TestLineage.settings = settings(max_examples=25, stateful_step_count=12, deadline=None)

TestMinimalLineage = lineage_machine(
    st.builds(
        lambda n, k: minimal([f"x{i}" for i in range(n)], k, ids=IdSource()),
        st.integers(1, 4),
        st.integers(1, 2),
    )
).TestCase
TestMinimalLineage.settings = settings(max_examples=15, stateful_step_count=15, deadline=None)


@settings(max_examples=60)
@given(genomes(max_neurons=6), st.data())
def test_siblings_of_separate_runs_cross_with_an_id_source(root, data):
    # Two runs that each number their new neurons from the same start give one id to
    # different neurons; with an id source crossover renames them instead of refusing.
    start = IdSource.above(root).next_id
    mutants = []
    for _ in range(2):
        i = data.draw(
            st.sampled_from(root.structure.outputs + tuple(root.structure.neurons.values()))
        )
        rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
        mutants.append(apply_operation(root, i, "add-subnetwork", rng, IdSource(start)) or root)
    a, b = mutants
    child = crossover(a, b, np.random.default_rng(0), ids=IdSource.above(a, b))
    assert eantlang.problems(child) == []
    assert set(a.neuron_ids) <= set(child.neuron_ids)
    assert len(child.neuron_ids) == len(set(a.neuron_ids) | set(b.neuron_ids)) + (
        start in a.neuron_ids
        and start in b.neuron_ids
        and a.structure.parent[a.neuron_index(start)] is not None
        and a.genes[a.structure.parent[a.neuron_index(start)]].id
        != b.genes[b.structure.parent[b.neuron_index(start)]].id
    )


def test_renamed_neuron_keeps_its_jumpers():
    a = eantlang.parse("genome r {\n  inputs x\n  N0/2 N1/1 Ix N5/1 Ix\n}")
    b = eantlang.parse("genome r {\n  inputs x\n  N0/2 N1/2 Ix N5/1 Ix JR5\n}")
    with pytest.raises(LineageError, match="N5"):
        crossover(a, b, np.random.default_rng(0))
    child = crossover(a, b, np.random.default_rng(0), ids=IdSource.above(a, b))
    assert eantlang.problems(child) == []
    assert eantlang.dumps(child).splitlines()[2] == "  N0/3 N1/2 Ix N6/1 Ix N5/1 Ix JR6"


def test_a_clash_below_a_shared_id_is_no_lineage_even_with_an_id_source():
    a = eantlang.parse("N0/2 N1/1 Ix N2/1 Iy")
    b = eantlang.parse("N0/1 N2/1 N1/1 Ix")  # N2 is shared, N1 (below it) moved
    with pytest.raises(LineageError, match="N1"):
        crossover(a, b, np.random.default_rng(0), ids=IdSource.above(a, b))
