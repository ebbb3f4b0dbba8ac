"""Structural selection: protection holds, as properties over random
populations, and the rule is the old one wherever the old one kept every protected
structure."""

from __future__ import annotations

import math
from dataclasses import dataclass

from hypothesis import given, settings
from hypothesis import strategies as st

from eantlang.evolution.exploration import offspring_room, survivors


@dataclass(frozen=True)
class Sp:
    id: int
    fitness: float
    born: int


def _rank(pop):
    return sorted(pop, key=lambda s: (-s.fitness if not math.isnan(s.fitness) else math.inf, s.id))


def _old_rule(ranked, gen, cap, age):
    half = math.ceil(len(ranked) / 2)
    out = ranked[:half] + [s for s in ranked[half:] if gen - s.born < age]
    return out[: max(cap - 1, 1)]


populations = st.integers(0, 6).flatmap(
    lambda gen: st.tuples(
        st.just(gen),
        st.lists(
            st.tuples(
                st.one_of(st.floats(-5, 5), st.just(math.nan), st.sampled_from([0.0, 1.0])),
                st.integers(0, gen),
            ),
            min_size=1,
            max_size=14,
        ),
        st.integers(1, 10),  # max_structures
        st.integers(0, 4),  # protection_age
    )
)


@settings(max_examples=150, deadline=None)
@given(populations)
def test_protected_structures_always_survive(case):
    gen, rows, cap, age = case
    ranked = _rank([Sp(i, f, b) for i, (f, b) in enumerate(rows)])
    kept = survivors(ranked, gen, cap=cap, protection_age=age)
    protected = [s for s in ranked if gen - s.born < age]
    # every protected structure survives, and so does the best
    assert all(s in kept for s in protected)
    assert kept[0] is ranked[0]
    # best first, nothing twice, nothing from outside
    assert kept == [s for s in ranked if s in kept]
    # the non-protected survivors are the best non-protected ones, from the better half
    half = ranked[: math.ceil(len(ranked) / 2)]
    free = [s for s in kept if s not in protected]
    assert all(s in half for s in free)
    assert free == [s for s in ranked if s not in protected][: len(free)]
    # at most cap - 1 survivors, unless protection (and the best) alone need more
    limit = max(cap - 1, 1)
    assert len(kept) <= limit or (len(free) <= 1 and len(kept) <= len(protected) + 1)
    # and no more cut than needed
    assert len(kept) >= min(limit, len(set(map(id, half)) | set(map(id, protected))))
    assert offspring_room(len(kept), cap) >= 1


@settings(max_examples=150, deadline=None)
@given(populations)
def test_where_the_old_rule_kept_every_protected_structure_nothing_changes(case):
    gen, rows, cap, age = case
    ranked = _rank([Sp(i, f, b) for i, (f, b) in enumerate(rows)])
    old = _old_rule(ranked, gen, cap, age)
    protected = [s for s in ranked if gen - s.born < age]
    if all(s in old for s in protected):
        assert survivors(ranked, gen, cap=cap, protection_age=age) == old


def test_a_protected_structure_the_old_rule_dropped_survives():
    # cap 6: three in the better half, three young ones below: the old rule cut the last
    # young one; now the worst of the better half (not the best) makes room.
    ranked = [Sp(0, 5.0, 0), Sp(1, 4.0, 0), Sp(2, 3.0, 0)] + [Sp(k, 1.0 - k, 3) for k in (3, 4, 5)]
    kept = survivors(ranked, 3, cap=6, protection_age=1)
    assert [s.id for s in kept] == [0, 1, 3, 4, 5]
    assert [s.id for s in _old_rule(ranked, 3, 6, 1)] == [0, 1, 2, 3, 4]
