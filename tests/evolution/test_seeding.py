"""The exploitation jobs' random streams (eantlang.evolution.seeding) are numpy's
``SeedSequence`` ones, bit for bit, whatever the entropy."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from eantlang.evolution import seeding

WORD = st.integers(0, 2**32 - 1)
SMALL = st.integers(0, 40)
WORDS = st.one_of(
    st.lists(st.one_of(WORD, SMALL), min_size=4, max_size=4),  # the fast path
    st.lists(st.integers(0, 2**70), min_size=0, max_size=6),  # numpy's, any entropy
)


@settings(max_examples=200, deadline=None)
@given(words=WORDS, spawn=st.one_of(SMALL, WORD), n=st.integers(1, 70))
def test_state_is_seed_sequences(words, spawn, n):
    ref = np.random.SeedSequence(words, spawn_key=(spawn,)).generate_state(n)
    got = seeding.state(words, spawn, n)
    assert got.dtype == np.uint32 and got.tolist() == ref.tolist()


@settings(max_examples=200, deadline=None)
@given(words=WORDS, spawn=st.one_of(SMALL, WORD))
def test_generator_is_default_rngs(words, spawn):
    ref = np.random.default_rng(np.random.SeedSequence(words, spawn_key=(spawn,)))
    got = seeding.generator(words, spawn)
    assert got.bit_generator.state == ref.bit_generator.state
    assert got.standard_normal(7).tobytes() == ref.standard_normal(7).tobytes()


def test_one_generation_of_structures_shares_the_prefix():
    # The cached mixing of the first three words never leaks into another prefix.
    for words in ([3, 1, 0, 5], [3, 1, 1, 5], [3, 1, 0, 6], [4, 1, 0, 5], [3, 1, 0, 5]):
        for spawn in (0, 1):
            ref = np.random.SeedSequence(words, spawn_key=(spawn,)).generate_state(8)
            assert seeding.state(words, spawn, 8).tolist() == ref.tolist()


@settings(max_examples=60, deadline=None)
@given(
    seed=WORD,
    generation=st.one_of(SMALL, WORD),
    ids=st.lists(st.one_of(SMALL, WORD), min_size=1, max_size=8),
    spawn=st.one_of(SMALL, WORD),
)
def test_a_generations_generators_are_default_rngs(seed, generation, ids, spawn):
    pytest.importorskip("numba")  # loaded: one compiled call for the structures
    seeds = [(seed, 1, generation, i) for i in ids]
    for got, words in zip(seeding.generators(seeds, spawn), seeds, strict=True):
        ref = np.random.default_rng(np.random.SeedSequence(list(words), spawn_key=(spawn,)))
        assert got.bit_generator.state == ref.bit_generator.state
        assert got.standard_normal(3).tobytes() == ref.standard_normal(3).tobytes()
