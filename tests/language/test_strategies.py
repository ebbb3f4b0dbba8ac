"""The shipped hypothesis strategies draw what they promise."""

import numpy as np
import pytest
from hypothesis import find, given
from hypothesis import strategies as st

import eantlang
from eantlang.testing.strategies import genome_texts, genomes, input_sequences


@given(genomes())
def test_genomes_are_valid(genome):
    assert eantlang.problems(genome) == []


@given(genomes(max_neurons=5, max_depth=2, max_arity=3, max_outputs=2))
def test_bounds_are_respected(genome):
    s = genome.structure
    assert 1 <= len(s.outputs) <= 2
    assert len(s.neurons) <= 5
    assert max(d for d in s.depth if d is not None) <= 3  # terminals sit one below a neuron
    assert all(g.arity <= 3 for g in genome.genes if isinstance(g, eantlang.Neuron))


@given(genomes(jumpers=False, bias=False, activations=False, declared=False))
def test_switches_leave_out_gene_kinds(genome):
    kinds = {g.kind for g in genome.genes}
    assert kinds <= {"neuron", "input"}
    assert genome.activation == "linear" and genome.outputs is None
    assert all(g.activation is None for g in genome.genes if isinstance(g, eantlang.Neuron))


@given(genomes(inputs=("theta1", "theta2", "touch"), declared=True))
def test_fixed_inputs(genome):
    assert set(genome.inputs) <= {"theta1", "theta2", "touch"}


@pytest.mark.parametrize("kind", ["neuron", "input", "bias", "forward", "recurrent"])
def test_every_gene_kind_is_drawn(kind):
    find(genomes(), lambda g: kind in {x.kind for x in g.genes})


def test_several_outputs_and_headers_are_drawn():
    find(genomes(), lambda g: g.n_outputs > 1 and g.outputs is not None)
    find(genomes(), lambda g: len(g.inputs) > len({x.name for x in g if x.kind == "input"}))


@given(genome_texts())
def test_texts_parse_to_valid_genomes(text):
    for genome in eantlang.loads(text):
        assert eantlang.problems(genome) == []


@given(st.data())
def test_input_sequences_fit_the_genome(data):
    genome = data.draw(genomes())
    xs = data.draw(input_sequences(genome, max_steps=4))
    assert xs.dtype == np.float64 and xs.shape[1] == len(genome.inputs)
    assert 1 <= xs.shape[0] <= 4 and np.isfinite(xs).all()


@pytest.mark.parametrize(
    "kwargs",
    [
        {"max_neurons": 0},
        {"max_outputs": "2"},
        {"min_outputs": 3, "max_outputs": 2},
        {"inputs": ("x", "x")},
        {"inputs": ("1x",)},
        {"max_depth": -1},
    ],
)
def test_bad_arguments_are_named(kwargs):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        genomes(**kwargs)
