"""Property tests: every fast path of the evaluation agrees with the reference evaluator."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from eantlang import dumps, loads
from eantlang.evaluation import Network, evaluate_reference
from eantlang.testing.strategies import genomes, input_sequences, weights

TOL = {"rtol": 1e-12, "atol": 1e-12}

GENOMES = genomes(max_neurons=8, max_depth=4, max_arity=4, max_outputs=3)


@st.composite
def genome_and_inputs(draw, genome=GENOMES, steps=(1, 6)):
    g = draw(genome)
    xs = draw(input_sequences(g, min_steps=steps[0], max_steps=steps[1]))
    return g, xs


@given(genome_and_inputs())
def test_single_steps_agree_with_reference(case):
    g, xs = case
    ref = evaluate_reference(g, xs)
    assert ref.shape == (len(xs), g.n_outputs)
    net = Network(g)
    one = np.stack([net.step(x) for x in xs])
    np.testing.assert_allclose(one, ref, **TOL)
    np.testing.assert_allclose(net.run(xs, reset=True), ref, **TOL)


@given(genome_and_inputs(), st.integers(1, 5), st.data())
def test_batched_rows_agree_with_one_by_one(case, rows, data):
    g, _ = case
    batch = np.stack(
        [data.draw(input_sequences(g, min_steps=4, max_steps=4)) for _ in range(rows)], axis=1
    )  # (T, B, n_in)
    out = Network(g).run(batch)
    assert out.shape == (4, rows, g.n_outputs)
    for b in range(rows):
        alone = Network(g).run(batch[:, b, :])
        np.testing.assert_allclose(out[:, b, :], alone, **TOL)
        np.testing.assert_allclose(out[:, b, :], evaluate_reference(g, batch[:, b, :]), **TOL)


@given(
    genome_and_inputs(genomes(max_neurons=8, max_depth=4, max_arity=4, activations=False)),
    st.integers(2, 5),
    st.data(),
)
def test_a_batch_gives_each_row_the_bits_of_the_row_alone(case, rows, data):
    # Linear networks use no libm function: sums and products only, so the left-to-right
    # sums of every path (reference, one-row code, batch) must agree to the last bit.
    g, _ = case
    batch = np.stack(
        [data.draw(input_sequences(g, min_steps=3, max_steps=3, bound=1e6)) for _ in range(rows)],
        axis=1,
    )
    out = Network(g).run(batch)
    for b in range(rows):
        assert out[:, b, :].tolist() == Network(g).run(batch[:, b, :]).tolist()
        assert out[:, b, :].tolist() == evaluate_reference(g, batch[:, b, :]).tolist()


@given(genome_and_inputs(), st.integers(1, 4), st.data())
def test_population_equals_separate_networks(case, population, data):
    g, xs = case
    w = np.array(
        [
            data.draw(st.lists(weights(), min_size=len(g), max_size=len(g)))
            for _ in range(population)
        ]
    )
    pop = Network(g, weights=w)
    shared = pop.run(xs)  # every row gets the same inputs
    assert shared.shape == (len(xs), population, g.n_outputs)
    per_row = np.stack(
        [data.draw(input_sequences(g, min_steps=len(xs), max_steps=len(xs))) for _ in w], axis=1
    )
    own = Network(g, weights=w).run(per_row)
    for p in range(population):
        gp = g.with_weights(w[p])
        np.testing.assert_allclose(shared[:, p, :], Network(gp).run(xs), **TOL)
        np.testing.assert_allclose(shared[:, p, :], evaluate_reference(gp, xs), **TOL)
        np.testing.assert_allclose(own[:, p, :], evaluate_reference(gp, per_row[:, p, :]), **TOL)


@given(genome_and_inputs(steps=(2, 5)))
def test_reset_restores_the_first_steps_outputs(case):
    g, xs = case
    for make in (lambda: Network(g), lambda: Network(g, weights=np.stack([g.weights] * 2))):
        net = make()
        first = net.run(xs)
        net.reset()
        np.testing.assert_array_equal(net.run(xs), first)
        batched = make()
        b = batched.run(np.stack([xs, xs], axis=1) if net.population is None else xs)
        batched.reset()
        np.testing.assert_array_equal(
            batched.run(np.stack([xs, xs], axis=1) if net.population is None else xs), b
        )


@given(genome_and_inputs())
def test_mapping_inputs_equal_positional_inputs(case):
    g, xs = case
    named = [dict(zip(g.inputs, row.tolist(), strict=True)) for row in xs]
    np.testing.assert_array_equal(Network(g).run(named), Network(g).run(xs))
    np.testing.assert_allclose(evaluate_reference(g, named), evaluate_reference(g, xs), **TOL)


@given(genome_and_inputs())
def test_printing_and_parsing_keeps_the_outputs(case):
    g, xs = case
    (back,) = loads(dumps([g]))
    np.testing.assert_array_equal(Network(back).run(xs), Network(g).run(xs))


@given(genome_and_inputs(steps=(1, 3)))
def test_no_warnings_from_huge_inputs(case):
    import warnings

    g, xs = case
    huge = np.sign(xs) * 1e150 + xs
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Network(g).run(huge)
        Network(g).run(huge[:, None, :])
        evaluate_reference(g, huge)


@given(genome_and_inputs(genome=genomes(max_neurons=8, max_depth=4, activations=False)))
def test_population_sums_in_the_reference_order(case):
    # Linear neurons need no exp or tanh: the population path must give the reference's bits,
    # which holds only if every neuron's inputs are summed left to right.
    g, xs = case
    pop = Network(g, weights=np.stack([g.weights, g.weights])).run(xs)
    np.testing.assert_array_equal(pop[:, 1, :], evaluate_reference(g, xs))


@given(st.data())
def test_a_weight_vector_gives_the_same_bits_alone_and_in_any_population(data):
    # The engine evaluates species of different sizes, and a trial is replayed alone
    # (eant crawl, best.eant): every population size must give the same bits.
    genome = data.draw(genomes(max_neurons=6))
    p = data.draw(st.integers(2, 6))
    rows = data.draw(
        st.lists(
            st.lists(weights(), min_size=len(genome), max_size=len(genome)),
            min_size=p,
            max_size=p,
        )
    )
    w = np.array(rows)
    xs = data.draw(input_sequences(genome, max_steps=4))
    together = Network(genome, weights=w).run(np.repeat(xs[:, None, :], p, axis=1))
    for k in range(p):
        alone = Network(genome, weights=w[k : k + 1]).run(xs[:, None, :])
        np.testing.assert_array_equal(alone[:, 0], together[:, k])
