"""Large genomes: deep chains and long genomes evaluate without recursion, in linear time."""

from __future__ import annotations

import numpy as np

from eantlang.evaluation import Network, evaluate_reference
from eantlang.model import Bias, ForwardJumper, Genome, Input, Neuron, RecurrentJumper

TOL = {"rtol": 1e-12, "atol": 1e-12}


def deep_chain(depth: int) -> Genome:
    """N0 ... N<depth-1>, each neuron the child of the one before, with inputs on the way.

    The deepest neuron feeds the output directly by a forward jumper and reads the output's
    previous value by a recurrent jumper, so both kinds of jumper span the whole chain.
    """
    genes: list = [Neuron(0, 3, 0.5, "tanh"), ForwardJumper(depth - 1, 0.25)]
    for i in range(1, depth - 1):
        genes += [Neuron(i, 2, 0.999, "linear" if i % 3 else "tanh"), Input("x", 0.01)]
    genes += [Neuron(depth - 1, 2, 1.0, "sigmoid"), Input("y", 2.0), RecurrentJumper(0, -1.5)]
    genes.append(Bias(0.1))  # the third input of N0
    return Genome(tuple(genes))


def long_genome(hidden: int) -> Genome:
    """One output fed by ``hidden`` neurons of nine inputs each (10 genes per neuron)."""
    genes: list = [Neuron(0, hidden + 1, 1.0, "tanh")]
    for h in range(1, hidden + 1):
        w = (h % 7 - 3) / 10
        genes += [
            Neuron(h, 9, w, ("sigmoid", "relu", "gauss", "linear")[h % 4]),
            Input("x", 0.3),
            Input("y", -w),
            Bias(w),
            RecurrentJumper(0, 0.2),
            RecurrentJumper(h, 0.5),
            Input("z", 1.0),
            Input("x", w),
            Bias(0.05),
            RecurrentJumper(max(h - 1, 1), -0.1),
        ]
    genes.append(ForwardJumper(1, 1.0))
    return Genome(tuple(genes), inputs=("x", "y", "z"))


def test_chain_20000_deep():
    g = deep_chain(20_000)
    s = g.structure
    assert max(s.depth[i] for i in s.neurons.values()) == 19_999
    xs = [[1.0, 0.5], [-1.0, 2.0], [0.3, 0.3]]
    ref = evaluate_reference(g, xs)
    np.testing.assert_allclose(Network(g).run(xs), ref, **TOL)
    batched = Network(g).run(np.stack([xs, xs], axis=1))
    np.testing.assert_allclose(batched[:, 1, :], ref, **TOL)


def test_chain_100000_deep_single_step():
    g = deep_chain(50_000)  # 100,000 genes, 50,000 neurons deep
    assert len(g) == 100_002
    out = Network(g).step([1.0, 1.0])
    np.testing.assert_allclose(out, evaluate_reference(g, [[1.0, 1.0]])[0], **TOL)


def test_genome_of_100000_genes():
    g = long_genome(10_000)
    assert len(g) == 100_002
    xs = [[1.0, 2.0, -1.0], [0.5, -0.5, 3.0]]
    ref = evaluate_reference(g, xs)
    net = Network(g)
    np.testing.assert_allclose(net.run(xs), ref, **TOL)
    pop = Network(g, weights=np.stack([g.weights, g.weights])).run(xs)
    np.testing.assert_allclose(pop[:, 0, :], ref, **TOL)


def test_neuron_with_thousands_of_inputs():
    # One sum of 5,000 terms: the generated code splits it, the order stays left to right.
    n = 5_000
    genes = [Neuron(0, n)] + [Input("x", (-1.0) ** k * (1 + k / n)) for k in range(n)]
    g = Genome(tuple(genes))
    x = np.array([[0.7], [1e-3]])
    ref = evaluate_reference(g, x)
    np.testing.assert_array_equal(Network(g).run(x), ref)
    np.testing.assert_allclose(Network(g).run(x[:, None, :])[:, 0], ref, **TOL)
