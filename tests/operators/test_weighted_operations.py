"""The weighted choice of structural operations (``mutate_structure(weights=...)``) and the
activation of new sub-networks (the thesis' three operations at 1/3 each)."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from eantlang import Bias, Neuron, RecurrentJumper, parse
from eantlang.operators import (
    THESIS_WEIGHTS,
    IdSource,
    OperatorError,
    StructureError,
    minimal,
    mutate_structure,
)


def _kind(before, after) -> str:
    """Which operation turned ``before`` into ``after`` (one edit)."""

    def count(g, t):
        return sum(type(x) is t for x in g.genes)

    if len(after) < len(before):
        return "remove-connection"
    added = (("add-subnetwork", Neuron), ("add-recurrent", RecurrentJumper), ("add-bias", Bias))
    for name, t in added:
        if count(after, t) > count(before, t):
            return name
    return "add-forward"


def _counts(genome, weights, n=900, **kw) -> Counter:
    rng = np.random.default_rng(1)
    ids = IdSource.above(genome)
    return Counter(
        _kind(genome, mutate_structure(genome, rng, ids, p_m=1.0, weights=weights, **kw))
        for _ in range(n)
    )


def test_thesis_weights_give_each_of_the_three_operations_a_third():
    # One output neuron reading a and b: no deeper neuron, so "add connection" can only be
    # a recurrent jumper, and it still has its third; add-bias is not a thesis operation.
    g = minimal(("a", "b"), 1, ids=IdSource(), rng=np.random.default_rng(0))
    c = _counts(g, THESIS_WEIGHTS)
    assert set(c) == {"add-subnetwork", "add-recurrent", "remove-connection"}
    for name in c:
        assert abs(c[name] / 900 - 1 / 3) < 0.06, c


def test_a_group_splits_its_weight_among_its_applicable_members():
    # N0 reads N1 and Ib, N1 reads N2: at N0 both a forward jumper (from N2) and a
    # recurrent one apply; "add-connection" adds one of them, never anything else.
    g = parse("N0/2 N1/1 N2/1 Ia Ib")
    rng = np.random.default_rng(4)
    seen = Counter()
    for _ in range(200):
        child = mutate_structure(g, rng, IdSource.above(g), p_m=1.0, weights={"add-connection": 1})
        kinds = Counter(type(x).__name__ for x in child.genes) - Counter(
            type(x).__name__ for x in g.genes
        )
        assert set(kinds) <= {"ForwardJumper", "RecurrentJumper"} and len(child) == len(g) + 3
        seen.update(kinds)
    assert seen["ForwardJumper"] > 0 and seen["RecurrentJumper"] > 0


def test_zero_weights_are_never_drawn_and_weights_are_proportional():
    g = minimal(("a", "b"), 1, ids=IdSource(), rng=np.random.default_rng(0))
    assert set(_counts(g, {"add-bias": 1.0, "remove-connection": 0.0}, n=50)) == {"add-bias"}
    c = _counts(g, {"add-bias": 3.0, "remove-connection": 1.0}, n=800)
    assert abs(c["add-bias"] / 800 - 0.75) < 0.06, c


def test_new_subnetwork_takes_the_given_activation():
    g = minimal(("a", "b"), 1, ids=IdSource(), rng=np.random.default_rng(0))
    rng = np.random.default_rng(2)
    for weights in (None, {"add-subnetwork": 1.0}):
        kw = {"op": "add-subnetwork"} if weights is None else {"weights": weights}
        child = mutate_structure(g, rng, IdSource.above(g), p_m=1.0, activation="tanh", **kw)
        new = [x for x in child.genes if type(x) is Neuron][1:]
        assert [x.activation for x in new] == ["tanh"]
        plain = mutate_structure(g, rng, IdSource.above(g), p_m=1.0, **kw)
        assert [x.activation for x in plain.genes if type(x) is Neuron][1:] == [None]


def test_without_forced_mutation_a_child_can_equal_its_parent():
    g = minimal(("a", "b"), 2, ids=IdSource(), rng=np.random.default_rng(0))
    rng = np.random.default_rng(3)
    ids = IdSource.above(g)
    assert mutate_structure(g, rng, ids, p_m=0.0, weights=THESIS_WEIGHTS, at_least_one=False) == g
    forced = mutate_structure(g, rng, ids, p_m=0.0, weights=THESIS_WEIGHTS)
    assert forced != g


def test_weighted_choice_is_seeded():
    g = minimal(("a", "b", "c"), 2, ids=IdSource(), rng=np.random.default_rng(0))

    def run():
        return mutate_structure(
            g, np.random.default_rng(9), IdSource.above(g), p_m=0.5, weights=THESIS_WEIGHTS
        )

    assert run() == run()


def test_bad_weights_and_activations_are_refused():
    g = minimal(("a", "b"), 1, ids=IdSource(), rng=np.random.default_rng(0))
    rng = np.random.default_rng(0)
    ids = IdSource.above(g)
    for bad, match in (
        ({}, "non-empty mapping"),
        ({"add-nothing": 1.0}, "unknown operation"),
        ({"add-bias": -1.0}, "weight >= 0"),
        ({"add-bias": True}, "weight >= 0"),
        ({"add-bias": 0.0}, "every weight is 0"),
    ):
        with pytest.raises(OperatorError, match=match):
            mutate_structure(g, rng, ids, weights=bad)
    with pytest.raises(OperatorError, match="not both"):
        mutate_structure(g, rng, ids, weights=THESIS_WEIGHTS, op="add-bias")
    with pytest.raises(OperatorError, match="unknown activation"):
        mutate_structure(g, rng, ids, activation="cubic")
    lone = parse("N0/1 Ia")  # nothing to remove, only the forbidden bias would apply
    with pytest.raises(StructureError):
        mutate_structure(lone, rng, IdSource.above(lone), p_m=0.0, weights={"remove-connection": 1})
