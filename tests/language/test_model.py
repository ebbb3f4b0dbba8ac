"""The model: frozen, slotted gene and genome values; equality without positions; type
errors that name the argument; the cached structure (seed paper, figure 5)."""

import dataclasses
import pickle

import numpy as np
import pytest
from hypothesis import given

import eantlang
from eantlang import (
    Bias,
    ForwardJumper,
    Genome,
    Input,
    Neuron,
    RecurrentJumper,
)
from eantlang.testing.strategies import genomes

FIG5 = "examples/fig5.eant"


def fig5():
    return eantlang.load(FIG5)[0]


@pytest.mark.parametrize(
    "gene, field",
    [
        (Neuron(0, 2), "arity"),
        (Input("x"), "name"),
        (Bias(), "weight"),
        (ForwardJumper(1), "source"),
        (RecurrentJumper(1), "source"),
    ],
)
def test_genes_are_frozen_and_slotted(gene, field):
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(gene, field, 3)
    assert not hasattr(gene, "__dict__")
    assert gene == pickle.loads(pickle.dumps(gene))


def test_genome_is_frozen_and_its_genes_a_tuple():
    g = Genome([Neuron(0, 1), Input("x")])
    assert type(g.genes) is tuple
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.genes = ()
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.name = "other"
    assert not hasattr(g, "__dict__")


def test_gene_values_and_kinds():
    assert Neuron(0, 4).value == -3 and Neuron(0, 1).value == 0
    assert {Input("x").value, Bias().value, ForwardJumper(0).value, RecurrentJumper(0).value} == {1}
    kinds = [Neuron(0, 1).kind, Input("x").kind, Bias().kind, ForwardJumper(0).kind]
    assert [*kinds, RecurrentJumper(0).kind] == ["neuron", "input", "bias", "forward", "recurrent"]


def test_weights_are_floats_and_default_to_one():
    assert Bias().weight == 1.0
    n = Neuron(0, 1, 2)
    assert type(n.weight) is float and n.weight == 2.0


def test_equality_ignores_source_positions_and_hashing_agrees():
    a = eantlang.loads("genome a {\n  N0/2 Ix Iy\n}\n", file="one.eant")[0]
    b = eantlang.loads("genome a { N0/2\n\n   Ix   Iy }", file="two.eant")[0]
    assert a.source != b.source
    assert a == b and hash(a) == hash(b)
    c = Genome(a.genes, a.inputs, "a")
    assert c == a and hash(c) == hash(a) and c.source is None
    assert len({a, b, c}) == 1
    assert a != a.replace(name="b") and a != a.with_weights([1, 1, 2])


def test_inputs_are_normalised():
    g = Genome((Neuron(0, 3), Input("y"), Input("x"), Input("y")))
    assert g.inputs == ("y", "x")
    assert Genome(g.genes, ["x", "y"]).inputs == ("x", "y")
    assert Genome(g.genes, ("y", "x")) == g  # derived and declared-equal inputs are equal


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: Neuron("0", 2), "Neuron: expected int but got id='0'"),
        (lambda: Neuron(0, 2.0), "Neuron: expected int but got arity=2.0"),
        (lambda: Neuron(True, 2), "Neuron: expected int but got id=True"),
        (lambda: Neuron(0, 2, "0.5"), "Neuron: expected a float but got weight='0.5'"),
        (lambda: Neuron(0, 2, 1.0, 3), "Neuron: expected str but got activation=3"),
        (lambda: Input(3), "Input: expected str but got name=3"),
        (lambda: Bias(None), "Bias: expected a float but got weight=None"),
        (lambda: Bias(True), "Bias: expected a float but got weight=True"),
        (lambda: ForwardJumper(1.5), "ForwardJumper: expected int but got source=1.5"),
        (lambda: RecurrentJumper("0"), "RecurrentJumper: expected int but got source='0'"),
        (lambda: Genome("N0/1 Ix"), "Genome: expected a sequence of genes but got genes='N0/1"),
        (lambda: Genome((Neuron(0, 1), "Ix")), "Genome: gene 1 is not a gene: 'Ix'"),
        (lambda: Genome((), inputs="xy"), "Genome: expected a sequence of names but got inputs="),
        (lambda: Genome((), inputs=(1,)), "Genome: expected str but got inputs=1"),
        (lambda: Genome((), name=5), "Genome: expected str but got name=5"),
        (lambda: Genome((), activation=None), "Genome: expected str but got activation=None"),
        (lambda: Genome((), outputs="1"), "Genome: expected int but got outputs='1'"),
    ],
)
def test_type_errors_name_the_argument(make, message):
    with pytest.raises(TypeError) as info:
        make()
    assert str(info.value).startswith(message)


def test_inputs_named_twice_is_an_error():
    with pytest.raises(eantlang.EantError, match="'x' is named twice"):
        Genome((), inputs=("x", "y", "x"))


def test_with_weights():
    g = fig5()
    w = g.weights
    assert w.dtype == np.float64 and w.tolist() == [x.weight for x in g.genes]
    h = g.with_weights(np.arange(len(g), dtype=np.float64))
    assert h.weights.tolist() == list(map(float, range(len(g))))
    assert [type(x) for x in h.genes] == [type(x) for x in g.genes]
    assert h.structure.parent == g.structure.parent and h.inputs == g.inputs
    assert g.weights.tolist() == w.tolist()  # the original is untouched
    with pytest.raises(ValueError, match="expected 11 weights"):
        g.with_weights([1.0, 2.0])
    assert g.with_weights(w) == g


@pytest.mark.parametrize(
    "weights",
    [
        np.linspace(-2, 2, 11),
        np.linspace(-2, 2, 11).astype(np.float32),
        list(range(11)),
        np.arange(11),
        [np.float64(0.5)] * 11,
    ],
)
def test_with_weights_is_the_genome_built_anew(weights):
    # The quick path (no checks again, the structure shared) gives the genome the
    # constructor gives, with every weight a float.
    g = fig5().replace(name="g")
    assert g.with_weights(weights).structure == g.structure  # derived anew (none yet)
    h = g.with_weights(weights)  # now the structure is shared
    new = [x.with_weight(float(v)) for x, v in zip(g.genes, weights, strict=True)]
    built = Genome(tuple(new), g.inputs, g.name, g.activation, g.outputs, g.source)
    assert h == built and repr(h) == repr(built)
    assert all(type(x.weight) is float for x in h.genes)
    assert h.structure == built.structure and h.structure is g.structure
    assert h.source is g.source and h.name == "g"


def test_gene_with_weight_copies_what_the_constructor_makes():
    genes = [Neuron(3, 2, 0.5, "tanh"), Neuron(1, 1), Input("x", 2.0), Bias(-1.0)]
    genes += [ForwardJumper(4, 0.1), RecurrentJumper(5)]
    for g in genes:
        for w in (0.25, -0.0, 3, np.float64(1.5), 7.0):
            h = g.with_weight(w)
            fields = [f.name for f in dataclasses.fields(g)]
            made = type(g)(*[getattr(g, f) if f != "weight" else w for f in fields])
            assert h == made and hash(h) == hash(made) and repr(h) == repr(made)
            assert type(h.weight) is float
    with pytest.raises(TypeError):
        Input("x").with_weight("1")


def test_gene_with_weight():
    n = Neuron(3, 2, 0.5, "tanh")
    assert n.with_weight(2) == Neuron(3, 2, 2.0, "tanh")
    assert Input("x").with_weight(0) == Input("x", 0.0)
    assert ForwardJumper(1).with_weight(3) == ForwardJumper(1, 3.0)


def test_replace_drops_positions_only_with_new_genes():
    g = fig5()
    assert g.replace(name="other").source is g.source
    assert g.replace(genes=g.genes).source is None
    with pytest.raises(TypeError, match="unknown field"):
        g.replace(colour="red")


def test_structure_is_cached_and_figure_5_is_right():
    g = fig5()
    assert g.structure is g.structure
    assert g.values == (-1, -1, -1, 1, 1, 1, -3, 1, 1, 1, 1)
    assert g.n_outputs == 1 and g.neuron_ids == (0, 1, 3, 2)
    assert g.neuron_index(2) == 6 and g.activation_of(6) == "linear"
    with pytest.raises(KeyError, match="no neuron N9"):
        g.neuron_index(9)
    with pytest.raises(ValueError, match="gene 3 is no neuron"):
        g.activation_of(3)
    assert g.position(6) == (7, 51) and Genome(g.genes).position(6) == (None, None)
    assert len(g) == 11 and g[6] == Neuron(2, 4, 0.2) and list(g) == list(g.genes)


def test_activation_of_uses_the_default():
    (g,) = eantlang.loads("genome a {\n  activation tanh\n  N0/2:relu N1/1 Ix Iy\n}\n")
    assert [g.activation_of(0), g.activation_of(1)] == ["relu", "tanh"]


@given(genomes())
def test_generated_genomes_are_hashable_values(genome):
    copy = Genome(genome.genes, genome.inputs, genome.name, genome.activation, genome.outputs)
    assert copy == genome and hash(copy) == hash(genome)
    assert pickle.loads(pickle.dumps(genome)) == genome
    assert genome.with_weights(genome.weights) == genome
