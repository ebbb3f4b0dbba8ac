"""The compiled kernel against the numpy population path (its oracle) and the contract."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import eantlang
from eantlang import Network
from eantlang.errors import InputError
from eantlang.evaluation import kernel, packing
from eantlang.evaluation.backends import BackendError
from eantlang.model import Genome, Neuron
from eantlang.testing.strategies import genomes

FIG5 = """
genome fig5 {
  inputs x y
  N0/2=0.6 N1/2=0.8 N3/2=0.9 Ix=0.1 Iy=0.4 Iy=0.5
  N2/4=0.2 JF3=0.3 Ix=0.7 Iy=0.8 JR0=0.2
}
"""

# Input values: ordinary numbers, and the IEEE specials that must propagate as in numpy.
VALUES = st.floats(-3, 3) | st.sampled_from([np.nan, np.inf, -np.inf, 0.0, -0.0, 1e308])


def _exact(genome: Genome) -> bool:
    """Whether every neuron's activation is computed by plain arithmetic (no exp/tanh)."""
    return all(
        genome.activation_of(i) in ("linear", "relu")
        for i, g in enumerate(genome.genes)
        if type(g) is Neuron
    )


def _oracle(genome: Genome, w: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """(T, P, outputs) by the numpy population path, each row its own inputs."""
    return Network(genome, weights=w).run(xs)


def _agree(got: np.ndarray, want: np.ndarray, exact: bool) -> None:
    if exact:
        # Same bits (NaN where NaN; the sign of NaN is not part of the contract).
        same = (got == want) | (np.isnan(got) & np.isnan(want))
        assert same.all(), (got, want)
        assert (np.signbit(got) == np.signbit(want))[~np.isnan(want)].all()
    else:
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12, equal_nan=True)


def test_fig5_worked_example():
    genome = eantlang.loads(FIG5)[0]
    out = kernel.evaluate(genome, [[1.0, 1.0], [1.0, 1.0]])
    assert out.shape == (2, 1)
    assert out[0, 0] == pytest.approx(0.654, abs=1e-15)
    assert out[1, 0] == pytest.approx(0.68016, abs=1e-15)


@given(data=st.data(), genome=genomes(max_neurons=8, max_depth=4))
@settings(max_examples=40)
def test_random_genomes_agree_with_the_numpy_population(data, genome):
    p = data.draw(st.integers(1, 3))
    t = data.draw(st.integers(1, 4))
    n = len(genome)
    w = np.array(data.draw(st.lists(st.floats(-5, 5), min_size=p * n, max_size=p * n)))
    w = w.reshape(p, n)
    m = len(genome.inputs)
    xs = np.array(data.draw(st.lists(VALUES, min_size=t * p * m, max_size=t * p * m)))
    xs = xs.reshape(t, p, m)
    got = kernel.run_sequences(kernel.pack([genome]), [w], xs)[:, :, : genome.n_outputs]
    with np.errstate(all="ignore"):
        want = _oracle(genome, w, xs)
    _agree(got, want, _exact(genome))


@given(gs=st.lists(genomes(max_neurons=6, inputs=("a", "b", "c")), min_size=1, max_size=4))
@settings(max_examples=25)
def test_a_batch_of_genomes_gives_what_each_gives_alone(gs):
    xs = np.linspace(-1, 1, 4 * 3).reshape(4, 3)
    rows = [np.vstack([g.weights, -g.weights]) for g in gs]
    together = kernel.run_sequences(kernel.pack(gs, ("a", "b", "c")), rows, xs)
    start = 0
    for g, w in zip(gs, rows, strict=True):
        cols = [("a", "b", "c").index(name) for name in g.inputs]
        alone = kernel.run_sequences(kernel.pack([g]), [w], xs[:, cols])
        got = together[:, start : start + 2, : g.n_outputs]
        np.testing.assert_array_equal(got, alone[:, :, : g.n_outputs])
        start += 2


def _chain(depth: int, activation: str) -> Genome:
    """N0 -> N1 -> ... -> N<depth-1> -> Ix, each neuron also reading a bias and, every
    third, a forward jumper to the neuron two levels down and a recurrent jumper to N0."""
    text = []
    for i in range(depth):
        last = i == depth - 1
        extra = (i % 3 == 0) and i + 2 < depth
        arity = 1 + 1 + (2 if extra else 0)
        text.append(f"N{i}/{arity}=0.9")
        if extra:
            text.append(f"JF{i + 2}=0.3")
            text.append("JR0=-0.2")
        text.append("B=0.01")
        if last:
            text.append("Ix=1.1")
    return eantlang.loads(f"genome chain {{ activation {activation}\n{' '.join(text)} }}")[0]


@pytest.mark.parametrize("activation", ["linear", "tanh"])
def test_deep_chains(activation):
    genome = _chain(3000, activation)
    xs = np.array([[0.5], [np.nan], [np.inf], [-2.0]])
    w = np.vstack([genome.weights, genome.weights * 0.5])
    got = kernel.run_sequences(kernel.pack([genome]), [w], xs)
    with np.errstate(all="ignore"):
        want = _oracle(genome, w, xs)
    _agree(got, want, activation == "linear")


def test_inputs_by_name_and_errors():
    genome = eantlang.loads("N0/2 Iy=2 Ix=3")[0]
    packed = kernel.pack([genome], ("x", "z", "y"))
    out = kernel.run_sequences(packed, [genome.weights], [[1, 9, 10]])
    assert out[0, 0, 0] == 23.0
    with pytest.raises(kernel.KernelError, match="reads input 'y'"):
        kernel.pack([genome], ("x",))
    with pytest.raises(kernel.KernelError, match="shape"):
        kernel.flat_weights(kernel.pack([genome]), [np.ones((1, 2))])
    with pytest.raises(kernel.KernelError, match="finite"):
        kernel.flat_weights(kernel.pack([genome]), [np.array([1.0, np.nan, 1.0])])
    with pytest.raises(eantlang.GenomeValidationError):
        kernel.pack([eantlang.loads("N0/2 Ix")[0]])


def test_the_packed_arrays_describe_the_genome():
    genome = eantlang.loads(FIG5)[0]
    packed = kernel.pack([genome, genome])
    assert packed.n_genomes == 2
    assert list(packed.genes) == [11, 11]
    assert list(packed.n_inputs) == [2, 2] and packed.max_outputs == 1
    assert packed.max_recurrent == 1
    # Post-order from the output: N3, N1 (which reads it), N2 (reads N3 by JF3), N0.
    assert list(packed.arity[:4]) == [2, 2, 4, 2]
    assert list(packed.act[:4]) == [0, 0, 0, 0]
    kinds = list(packed.kind[: packed.term_off[1]])
    assert kinds.count(packing.RECURRENT) == 1 and kinds.count(packing.VALUE) == 4
    assert list(packed.neuron_off) == [0, 4, 8]
    assert len(packed.code) == 2 * packing.HEADER + 2 * (4 * 2 + 10 * 2 + 2 + 1)


# -- Network(genome, backend="compiled"): the kernel behind the Network API ---------------


@given(data=st.data(), genome=genomes(max_neurons=8, max_depth=4))
@settings(max_examples=30, deadline=None)
def test_compiled_network_agrees_with_numpy(data, genome):
    n_in = len(genome.inputs)
    exact = _exact(genome)
    t = data.draw(st.integers(1, 4))
    xs = np.array(data.draw(st.lists(VALUES, min_size=t * 3 * n_in, max_size=t * 3 * n_in)))
    xs = xs.reshape(t, 3, n_in)
    # One row, step by step and in one run.
    a, b = Network(genome), Network(genome, backend="compiled")
    _agree(np.array([b.step(x) for x in xs[:, 0]]), np.array([a.step(x) for x in xs[:, 0]]), exact)
    _agree(b.run(xs[:, 0], reset=True), a.run(xs[:, 0], reset=True), exact)
    # A batch of rows, each with its own state; two runs continue the state.
    a, b = Network(genome), Network(genome, backend="compiled")
    _agree(b.run(xs[:1]), a.run(xs[:1]), exact)
    _agree(b.run(xs[1:]), a.run(xs[1:]), exact)
    # A population of weight vectors.
    w = np.array(
        data.draw(st.lists(st.floats(-2, 2), min_size=3 * len(genome), max_size=3 * len(genome)))
    )
    w = w.reshape(3, len(genome))
    a, b = Network(genome, weights=w), Network(genome, weights=w, backend="compiled")
    _agree(b.step(xs[0, 0]), a.step(xs[0, 0]), exact)
    _agree(b.run(xs), a.run(xs), exact)


def test_compiled_network_shapes_state_and_errors():
    genome = eantlang.loads(FIG5)[0]
    net = Network(genome, backend="compiled")
    assert net.backend == "compiled" and Network(genome).backend == "numpy"
    first = net.step({"x": 1.0, "y": 1.0})
    assert first.shape == (1,) and first[0] == pytest.approx(0.654, abs=1e-15)
    assert net.step([1.0, 1.0])[0] == pytest.approx(0.68016, abs=1e-15)  # the recurrent state
    with pytest.raises(InputError, match="reset"):
        net.step(np.ones((2, 2)))  # the state belongs to one unbatched row
    net.reset()
    assert net.step(np.ones((2, 2))).shape == (2, 1)
    assert net.run(np.ones((0, 2, 2))).shape == (0, 2, 1)
    pop = Network(genome, weights=np.ones((3, len(genome))), backend="compiled")
    assert pop.run(np.ones((4, 2))).shape == (4, 3, 1)
    with pytest.raises(InputError, match="3 weight vectors"):
        pop.step(np.ones((2, 2)))
    with pytest.raises(BackendError, match="unknown backend"):
        Network(genome, backend="fortran")
