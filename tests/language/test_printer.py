"""The printer: canonical text, exact weights, and ``loads(dumps(g)) == g`` (contract,
"Files"); the inverse of the parser."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

import eantlang
from eantlang import (
    Bias,
    ForwardJumper,
    Genome,
    Input,
    Neuron,
    PrintError,
    RecurrentJumper,
)
from eantlang.language.printer import WIDTH, gene_text
from eantlang.testing.strategies import genomes, names


def test_figure_5_prints_canonically(fig5_text, fig5_canonical):
    (g,) = eantlang.loads(fig5_text)  # comments, optional headers and line breaks drop out
    assert eantlang.dumps(g) == fig5_canonical
    assert eantlang.dumps([g]) == fig5_canonical
    assert str(g) == fig5_canonical


def test_anonymous_genome_prints_bare_when_its_headers_say_nothing_new():
    (g,) = eantlang.loads("genome {\n  inputs x y\n  N0/2 Ix Iy\n}\n")
    assert eantlang.dumps(g) == "N0/2 Ix Iy\n"
    assert eantlang.dumps(Genome(())) == ""
    assert eantlang.dumps(Genome((Neuron(0, 1), Bias()), inputs=())) == "N0/1 B\n"


@pytest.mark.parametrize(
    "genome, head",
    [
        (Genome((Neuron(0, 1), Input("x")), inputs=("y", "x")), "genome {\n  inputs y x\n"),
        (Genome((Neuron(0, 1), Input("x")), inputs=()), "genome {\n  inputs\n"),
        (Genome((Neuron(0, 1), Bias()), outputs=1), "genome {\n  outputs 1\n"),
        (Genome((Neuron(0, 1), Bias()), activation="tanh"), "genome {\n  activation tanh\n"),
    ],
)
def test_anonymous_genome_with_headers_prints_an_unnamed_block(genome, head):
    text = eantlang.dumps(genome)
    assert text.startswith(head)
    assert eantlang.loads(text) == [genome]


def test_headers_in_canonical_order_and_linear_left_out():
    g = Genome(
        (Neuron(0, 1, activation="relu"), Input("b")),
        inputs=("a", "b"),
        name="n",
        activation="sigmoid",
        outputs=1,
    )
    assert eantlang.dumps(g) == (
        "genome n {\n  inputs a b\n  outputs 1\n  activation sigmoid\n  N0/1:relu Ib\n}\n"
    )
    assert "activation" not in eantlang.dumps(g.replace(activation="linear"))


def test_several_genomes_print_as_blocks_with_a_blank_line_between():
    a = Genome((Neuron(0, 1), Input("x")), name="a")
    b = Genome((Neuron(0, 1), Bias()))
    text = eantlang.dumps([a, b])
    assert text == "genome a {\n  inputs x\n  N0/1 Ix\n}\n\ngenome {\n  N0/1 B\n}\n"
    assert eantlang.loads(text) == [a, b]


@pytest.mark.parametrize(
    "weight, text",
    [
        (1.0, ""),
        (0.1, "=0.1"),
        (20.0, "=20"),
        (-0.0, "=-0"),
        (0.0, "=0"),
        (1e-05, "=1e-05"),
        (1e16, "=1e+16"),
        (123456789.0, "=123456789"),
        (0.30000000000000004, "=0.30000000000000004"),
        (5e-324, "=5e-324"),
        (1.7976931348623157e308, "=1.7976931348623157e+308"),
    ],
)
def test_weights_print_as_the_shortest_text_that_reads_back(weight, text):
    assert gene_text(Bias(weight)) == "B" + text
    (g,) = eantlang.loads(f"N0/1 B{text}")
    assert g.genes[1].weight == weight
    assert math.copysign(1, g.genes[1].weight) == math.copysign(1, weight)


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_every_finite_weight_reads_back_exactly(w):
    (g,) = eantlang.loads(eantlang.dumps(Genome((Neuron(0, 1, w), Input("x", w)))))
    assert [x.weight for x in g.genes] == [w, w]
    assert all(math.copysign(1, x.weight) == math.copysign(1, w) for x in g.genes)


def test_every_gene_kind_prints():
    genes = [
        Neuron(7, 3, -0.5, "tanh"),
        Input("theta1", 0.25),
        Bias(0.3),
        ForwardJumper(3, 0.3),
        RecurrentJumper(0),
    ]
    assert [gene_text(g) for g in genes] == [
        "N7/3:tanh=-0.5",
        "Itheta1=0.25",
        "B=0.3",
        "JF3=0.3",
        "JR0",
    ]


def test_lines_wrap_and_each_output_starts_a_line():
    genes = [Neuron(0, 40)] + [Input("x", 0.123456789) for _ in range(40)]
    genes += [Neuron(1, 1), Bias()]
    text = eantlang.dumps(Genome(tuple(genes), name="wide"))
    lines = text.splitlines()
    assert all(len(line) <= WIDTH for line in lines)
    assert len(lines) > 5
    assert lines[-2] == "  N1/1 B"
    assert eantlang.loads(text)[0].genes == tuple(genes)


@pytest.mark.parametrize(
    "genome, what",
    [
        (Genome((Neuron(0, 1, math.nan), Input("x"))), "not finite"),
        (Genome((Neuron(0, 1), Input("x", math.inf))), "not finite"),
        (Genome((Neuron(-1, 1), Input("x"))), "id -1 is negative"),
        (Genome((Neuron(0, -2), Input("x"))), "arity -2 is negative"),
        (Genome((Neuron(0, 1), RecurrentJumper(-3))), "source id -3 is negative"),
        (Genome((Neuron(0, 1), Input("two words"))), "'two words' is not a name"),
        (Genome((Neuron(0, 1, activation="x-y"), Bias())), "activation 'x-y'"),
        (Genome((Neuron(0, 1, activation=""), Bias())), "empty string"),
        (Genome((Neuron(0, 1), Bias()), name="1st"), "genome name '1st'"),
        (Genome((Neuron(0, 1), Bias()), inputs=("ok", "not ok")), "'not ok'"),
        (Genome((Neuron(0, 1), Bias()), activation="s s"), "activation 's s'"),
    ],
)
def test_genomes_that_no_text_spells_raise_print_error(genome, what):
    with pytest.raises(PrintError, match=what) as info:
        eantlang.dumps(genome)
    assert isinstance(info.value, eantlang.EantError) and isinstance(info.value, ValueError)


def test_dumps_rejects_what_is_no_genome():
    with pytest.raises(TypeError, match="Genome"):
        eantlang.dumps(["N0/1 Ix"])
    with pytest.raises(TypeError, match="gene="):
        gene_text("N0/1")


def test_a_chain_of_100000_neurons_prints_and_reads_back():
    n = 100_000
    g = Genome((*(Neuron(i, 1) for i in range(n)), Input("x")))
    text = eantlang.dumps(g)
    assert text.count("\n") > n // 20
    assert eantlang.loads(text) == [g]


# -- round trip and idempotence over generated genomes -------------------------------------


@given(genomes())
def test_round_trip(genome):
    text = eantlang.dumps(genome)
    (back,) = eantlang.loads(text)
    assert back == genome
    assert eantlang.dumps(back) == text
    assert eantlang.problems(back) == []


@given(genomes(max_neurons=20, max_depth=8, max_arity=6, max_outputs=4))
def test_round_trip_of_larger_genomes(genome):
    assert eantlang.loads(eantlang.dumps(genome)) == [genome]


@st.composite
def genome_lists(draw):
    items = draw(st.lists(genomes(max_neurons=5), min_size=1, max_size=4))
    # Named blocks must be unique in a file; unnamed ones may repeat.
    taken = draw(st.lists(st.none() | names(), min_size=len(items), max_size=len(items)))
    seen, out = set(), []
    for genome, name in zip(items, taken, strict=True):
        if name in seen:
            name = None
        seen.add(name)
        out.append(genome.replace(name=name))
    return out


@given(genome_lists())
def test_round_trip_of_several_genomes_per_file(items):
    text = eantlang.dumps(items)
    assert eantlang.loads(text) == items
    assert eantlang.dumps(eantlang.loads(text)) == text
