"""Unit tests of eantlang.operators on hand-made genomes (figures 5, 6, 9a of the paper)."""

from __future__ import annotations

import numpy as np
import pytest

import eantlang
from eantlang import Bias, ForwardJumper, Genome, Input, Neuron, RecurrentJumper, parse
from eantlang.evaluation import evaluate_reference
from eantlang.language.printer import gene_text
from eantlang.operators import (
    OPERATIONS,
    IdSource,
    LineageError,
    OperatorError,
    StructureError,
    applicable_operations,
    apply_operation,
    crossover,
    full,
    grow,
    minimal,
    mutate_structure,
)


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


@pytest.fixture
def fig6() -> Genome:
    return eantlang.load("examples/fig6_before.eant")[0]


# -- ids ---------------------------------------------------------------------------------


def test_id_source_counts_and_never_goes_back():
    ids = IdSource(5)
    assert [ids.fresh(), ids.fresh()] == [5, 6]
    assert ids.next_id == 7
    ids.next_id = 10
    assert ids.fresh() == 10
    with pytest.raises(OperatorError, match="never reused"):
        ids.next_id = 3
    with pytest.raises(OperatorError):
        IdSource(-1)
    with pytest.raises(TypeError):
        IdSource(1.5)  # type: ignore[arg-type]
    assert IdSource(np.int64(4)).next_id == 4


def test_id_source_above(fig6):
    assert IdSource.above(fig6).next_id == 4
    assert IdSource.above().next_id == 0
    other = parse("N17/1 Ix")
    assert IdSource.above(fig6, other).next_id == 18
    assert IdSource(30).observe(fig6).next_id == 30


# -- initial structures ------------------------------------------------------------------


def test_minimal_is_figure_9a():
    g = minimal(["theta1", "theta2", "touch"], 2, ids=IdSource())
    assert eantlang.dumps(g.replace(name="x")) == (
        "genome x {\n  inputs theta1 theta2 touch\n  outputs 2\n"
        "  N0/3 Itheta1 Itheta2 Itouch\n  N1/3 Itheta1 Itheta2 Itouch\n}\n"
    )
    assert eantlang.problems(g) == []


def test_minimal_random_weights_are_seeded():
    a = minimal(["a", "b"], 1, ids=IdSource(), rng=rng(1), weight_scale=0.5, activation="tanh")
    b = minimal(["a", "b"], 1, ids=IdSource(), rng=rng(1), weight_scale=0.5, activation="tanh")
    assert a == b and a.activation == "tanh"
    assert a.genes[0].weight == 1.0
    assert a.genes[1].weight != 1.0 and a.genes[1].weight != a.genes[2].weight


@pytest.mark.parametrize(
    ("inputs", "outputs", "match"),
    [
        ((), 1, "at least one input"),
        (("a", "a"), 1, "twice"),
        (("a",), 0, "outputs"),
        (("1x",), 1, "names"),
    ],
)
def test_minimal_rejects_bad_arguments(inputs, outputs, match):
    with pytest.raises(OperatorError, match=match):
        minimal(inputs, outputs, ids=IdSource())


def _max_depth(g: Genome) -> int:
    s = g.structure
    return max(s.depth[i] for i in s.neurons.values())


@pytest.mark.parametrize("method", [grow, full])
@pytest.mark.parametrize("depth", [0, 1, 3])
def test_grow_and_full_are_valid_bounded_and_seeded(method, depth):
    for seed in range(20):
        g = method(["a", "b", "c"], 2, depth, rng(seed), ids=IdSource())
        assert eantlang.problems(g) == []
        assert g.n_outputs == 2 and g.inputs == ("a", "b", "c")
        assert _max_depth(g) <= depth
        # repeated inputs to one neuron are edited out
        s = g.structure
        for i in s.neurons.values():
            names = [g.genes[c].name for c in s.children[i] if type(g.genes[c]) is Input]
            assert len(names) == len(set(names))
        assert g == method(["a", "b", "c"], 2, depth, rng(seed), ids=IdSource())


def test_full_reaches_max_depth_on_every_branch():
    g = full(["a", "b"], 1, 2, rng(3), ids=IdSource())
    s = g.structure
    for i in s.neurons.values():
        kids = s.children[i]
        if s.depth[i] < 2:
            assert len(kids) == 2 and all(type(g.genes[c]) is Neuron for c in kids)
        else:
            assert all(type(g.genes[c]) is Input for c in kids)
    assert len(s.neurons) == 1 + 2 + 4
    assert g.neuron_ids == tuple(range(7))


def test_grow_uses_the_id_source():
    ids = IdSource(100)
    g = grow(["a"], 1, 2, rng(0), ids=ids)
    assert min(g.neuron_ids) == 100 and ids.next_id == 100 + len(g.neuron_ids)


# -- structural mutation -----------------------------------------------------------------


def test_figure_6(fig6):
    """Remove-connection on N1 (its Iy) then add-recurrent JR1 on N1 gives figure 6."""
    after = eantlang.load("examples/fig6_after.eant")[0]
    ids = IdSource.above(fig6)
    n1 = fig6.neuron_index(1)
    g = apply_operation(fig6, n1, "remove-connection", rng(0), ids)  # Iy=0.5: the only choice
    assert g is not None and Input("y", 0.5) not in g.genes
    for seed in range(200):
        h = apply_operation(g, g.neuron_index(1), "add-recurrent", rng(seed), ids)
        if RecurrentJumper(1, 0.0) in h.genes:
            break
    assert h.genes == after.genes and h.inputs == after.inputs


def test_remove_connection_only_removes_terminals(fig6):
    ids = IdSource.above(fig6)
    # N1 reads N3 and Iy=0.5: only Iy can go.
    g = apply_operation(fig6, fig6.neuron_index(1), "remove-connection", rng(0), ids)
    assert g.neuron_ids == fig6.neuron_ids
    assert g.genes[1] == Neuron(1, 1, 0.8)
    # N0 reads only sub-networks: nothing can go.
    assert apply_operation(fig6, 0, "remove-connection", rng(0), ids) is None
    # single-input neuron
    one = parse("N0/1 Ix")
    assert apply_operation(one, 0, "remove-connection", rng(0), IdSource(1)) is None


def test_add_forward_only_from_deeper_neurons(fig6):
    ids = IdSource.above(fig6)
    # N2 (depth 1) reads JF3 already; N3 is the only neuron deeper than N2: nothing left.
    assert apply_operation(fig6, fig6.neuron_index(2), "add-forward", rng(0), ids) is None
    # N3 is deepest: no source.
    assert apply_operation(fig6, fig6.neuron_index(3), "add-forward", rng(0), ids) is None
    # N1 (depth 1) reads N3 as its child already: nothing left either.
    assert apply_operation(fig6, fig6.neuron_index(1), "add-forward", rng(0), ids) is None
    # N0 (depth 0) reads N1 and N2 as children; N3 is free.
    g = apply_operation(fig6, 0, "add-forward", rng(0), ids)
    assert g.genes[-1] == ForwardJumper(3, 0.0) and g.genes[0] == Neuron(0, 3, 0.6)
    assert eantlang.problems(g) == []


def test_add_recurrent_sources_are_uniform_and_skip_taken(fig6):
    ids = IdSource.above(fig6)
    i = fig6.neuron_index(2)  # reads JR0 already
    seen = set()
    for seed in range(200):
        g = apply_operation(fig6, i, "add-recurrent", rng(seed), ids)
        new = [x for x in g.genes if type(x) is RecurrentJumper and x.weight == 0.0]
        seen.update(x.source for x in new)
    assert seen == {1, 2, 3}


def test_add_bias_once(fig6):
    ids = IdSource.above(fig6)
    g = apply_operation(fig6, 0, "add-bias", rng(0), ids)
    assert g.genes[-1] == Bias(0.0) and g.genes[0].arity == 3
    assert apply_operation(g, 0, "add-bias", rng(0), ids) is None
    assert "add-bias" not in applicable_operations(g, 0)


def test_add_subnetwork_reads_a_random_half_of_the_inputs_with_a_fresh_id():
    g = parse("genome g { inputs a b c d\n N0/1 Ia }")
    ids = IdSource(7)
    h = apply_operation(g, 0, "add-subnetwork", rng(0), ids)
    assert ids.next_id == 8
    assert h.genes[0] == Neuron(0, 2, 1.0)
    new = h.genes[2]
    assert new.id == 7 and new.weight == 0.0 and new.activation is None
    names = [x.name for x in h.genes[3:]]
    assert len(names) == new.arity >= 1 and names == sorted(set(names))
    assert all(abs(x.weight) < 1 for x in h.genes[3:])
    wide = apply_operation(g, 0, "add-subnetwork", rng(0), IdSource(7), init_scale=50.0)
    assert [x.name for x in wide.genes[3:]] == names  # the scale changes the weights only
    assert max(abs(x.weight) for x in wide.genes[3:]) > 1
    # Over many draws: every number 1..n of inputs and every input, (n + 1)/2 on average.
    subsets = []
    for seed in range(400):
        h = apply_operation(g, 0, "add-subnetwork", rng(seed), IdSource(7))
        subsets.append(tuple(x.name for x in h.genes[3:]))
    assert {len(x) for x in subsets} == {1, 2, 3, 4}
    assert {n for x in subsets for n in x} == {"a", "b", "c", "d"}
    assert len(set(subsets)) == 15  # every non-empty subset
    assert abs(np.mean([len(x) for x in subsets]) - 2.5) < 0.2
    # XOR's two inputs: the new neuron reads both about half of the time.
    xor = parse("genome x { inputs a b\n N0/2 Ia Ib }")
    both = sum(
        apply_operation(xor, 0, "add-subnetwork", rng(seed), IdSource(1)).genes[3].arity == 2
        for seed in range(400)
    )
    assert 160 < both < 240
    # no inputs to read: does not apply
    bias_only = Genome((Neuron(0, 1), Bias(0.5)))
    assert apply_operation(bias_only, 0, "add-subnetwork", rng(0), IdSource(1)) is None


@pytest.mark.parametrize("op", [o for o in OPERATIONS if o != "remove-connection"])
def test_additions_keep_the_outputs_of_figure_5(fig6, op):
    xs = rng(9).uniform(-2, 2, size=(6, 2))
    before = evaluate_reference(fig6, xs)
    ids = IdSource.above(fig6)
    for i in fig6.structure.neurons.values():
        g = apply_operation(fig6, i, op, rng(i), ids)
        if g is None:
            continue
        assert eantlang.problems(g) == []
        np.testing.assert_allclose(evaluate_reference(g, xs), before, rtol=0, atol=1e-12)


def test_nested_insertions_land_in_the_right_sub_genomes():
    # N0, N1, N2 all end at the same position: each must get its own new gene.
    g = parse("N0/1 N1/1 N2/1 Ix")
    ids = IdSource(3)
    h = mutate_structure(g, rng(0), ids, p_m=1.0, op="add-bias")
    assert h.genes == parse("N0/2 N1/2 N2/2 Ix B=0 B=0 B=0").genes
    s = h.structure
    assert all(len(s.children[i]) == 2 for i in s.neurons.values())


def test_mutate_structure_is_seeded_and_changes_something(fig6):
    a = mutate_structure(fig6, rng(4), IdSource.above(fig6))
    b = mutate_structure(fig6, rng(4), IdSource.above(fig6))
    assert a == b and a != fig6
    assert eantlang.problems(a) == []


def test_mutate_structure_p_m_one_touches_every_neuron():
    g = minimal(["a", "b", "c"], 3, ids=IdSource())
    h = mutate_structure(g, rng(0), IdSource(3), p_m=1.0, op="add-bias")
    assert sum(type(x) is Bias for x in h.genes) == 3


def test_mutate_structure_without_at_least_one_may_return_the_genome(fig6):
    assert mutate_structure(fig6, rng(0), IdSource(4), p_m=0.0, at_least_one=False) is fig6


def test_mutate_structure_errors(fig6):
    ids = IdSource.above(fig6)
    with pytest.raises(StructureError, match="remove-connection"):
        mutate_structure(parse("N0/1 Ix"), rng(0), IdSource(1), op="remove-connection")
    with pytest.raises(OperatorError, match="unknown operation 'grow'"):
        mutate_structure(fig6, rng(0), ids, op="grow")
    with pytest.raises(OperatorError, match="p_m"):
        mutate_structure(fig6, rng(0), ids, p_m=1.5)
    with pytest.raises(OperatorError, match="id source would hand out 2"):
        mutate_structure(fig6, rng(0), IdSource(2), op="add-subnetwork")
    # operations that take no id work with any source
    assert mutate_structure(fig6, rng(0), IdSource(), op="add-bias") != fig6
    with pytest.raises(eantlang.GenomeValidationError):
        mutate_structure(parse("N0/2 Ix"), rng(0), IdSource(1))
    with pytest.raises(OperatorError, match="no neuron"):
        apply_operation(fig6, 3, "add-bias", rng(0), ids)
    with pytest.raises(TypeError):
        mutate_structure(fig6, 0, ids)  # type: ignore[arg-type]
    assert issubclass(StructureError, eantlang.EantError) and issubclass(StructureError, ValueError)


def _chain(n: int) -> Genome:
    genes: list = []
    for k in range(n - 1):
        genes += [Neuron(k, 2), Input("x")]
    genes += [Neuron(n - 1, 1), Input("x")]
    return Genome(tuple(genes))


def _deep_lineage(n: int) -> None:
    g = _chain(n)
    ids = IdSource(n)
    a = mutate_structure(g, rng(0), ids, p_m=0.05)
    b = mutate_structure(g, rng(1), ids, p_m=0.05)
    assert eantlang.problems(a) == [] and len(a) > len(g) - n // 10
    child = crossover(a, b, rng(2))
    assert eantlang.problems(child) == []
    assert set(child.neuron_ids) == set(a.neuron_ids) | set(b.neuron_ids)
    assert crossover(child, child, rng(3)) == child


def test_deep_chains_mutate_and_cross_without_recursion():
    # A chain 20,000 deep: no recursion, one pass per call.
    _deep_lineage(20_000)


@pytest.mark.slow
def test_chains_100000_deep():
    _deep_lineage(100_000)


# -- crossover ---------------------------------------------------------------------------


def test_crossover_union_of_figure_6(fig6):
    after = eantlang.load("examples/fig6_after.eant")[0]
    child = crossover(fig6, after, rng(0))
    assert eantlang.problems(child) == []
    n1 = child.neuron_index(1)
    kids = [child.genes[c] for c in child.structure.children[n1]]
    assert [type(k) for k in kids] == [Neuron, Input, RecurrentJumper]
    assert child.genes[n1].arity == 3
    assert crossover(after, fig6, rng(0)).genes[n1].arity == 3


def test_crossover_weights_come_from_either_parent(fig6):
    other = fig6.with_weights(fig6.weights + 10)
    seen = set()
    for seed in range(20):
        child = crossover(fig6, other, rng(seed))
        for w, wa, wb in zip(child.weights, fig6.weights, other.weights, strict=True):
            assert w in (wa, wb)
            seen.add(w == wa)
    assert seen == {True, False}


def test_crossover_multiset_takes_the_larger_count():
    a = parse("genome a { inputs x y\n N0/3 Ix=1 Ix=2 Iy=3 }")
    b = parse("genome b { inputs x z\n N0/2 Ix=5 Iz=6 }")
    child = crossover(a, b, rng(1))
    assert [gene_text(x) for x in child.genes][1:] in (
        ["Ix", "Ix=2", "Iy=3", "Iz=6"],
        ["Ix=5", "Ix=2", "Iy=3", "Iz=6"],
    )
    assert child.inputs == ("x", "y", "z") and child.name == "a"


def test_crossover_rejects_other_lineages():
    a = parse("N0/2 N1/1 Ix N2/1 Iy")
    with pytest.raises(LineageError, match="N1 is an input of N0 in the first and of N2"):
        crossover(a, parse("N0/1 N2/1 N1/1 Ix"), rng(0))
    with pytest.raises(LineageError, match="output neurons differ"):
        crossover(a, parse("N5/1 Ix"), rng(0))
    with pytest.raises(LineageError, match="tanh"):
        crossover(a, parse("N0/2 N1/1:tanh Ix N2/1 Iy"), rng(0))
    assert issubclass(LineageError, eantlang.EantError) and issubclass(LineageError, ValueError)


def test_crossover_keeps_the_activation_of_neurons_of_b():
    a = parse("genome a { activation tanh\n N0/1:linear Ix }")
    b = parse("genome b { activation linear\n N0/2 Ix N1/1 Iy }")
    child = crossover(a, b, rng(0))
    assert child.activation == "tanh"
    assert child.activation_of(child.neuron_index(1)) == "linear"
    assert eantlang.problems(child) == []


def test_crossover_with_itself(fig6):
    assert crossover(fig6, fig6, rng(3)) == fig6


def test_a_chosen_neuron_gets_each_applicable_operation_equally_often():
    g = parse("N0/2 Ix Iy")  # no deeper neuron: add-forward cannot apply
    counts: dict[str, int] = {}
    for seed in range(400):
        h = mutate_structure(g, rng(seed), IdSource(1), p_m=1.0)
        kinds = {type(x) for x in h.genes[1:]}
        if Neuron in kinds:
            op = "add-subnetwork"
        elif RecurrentJumper in kinds:
            op = "add-recurrent"
        elif Bias in kinds:
            op = "add-bias"
        else:
            assert len(h) == 2
            op = "remove-connection"
        counts[op] = counts.get(op, 0) + 1
    assert set(counts) == {"add-subnetwork", "add-recurrent", "add-bias", "remove-connection"}
    assert all(60 <= c <= 140 for c in counts.values()), counts
