"""The genome language contract (docs/language.md), read sentence by sentence.

Written as an outside tester would: only the public API (``eantlang.loads``, ``load``,
``parse``, ``dumps``, ``problems``, ``validate``, ``Network``, ``evaluate_reference``) and an
independent evaluator built from the contract's "Evaluation" section alone (plain floats,
the math module, its own reading of the integer-sum rule), compared with ours over many
random genomes and hand-made corner cases.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import eantlang
from eantlang import (
    Bias,
    ForwardJumper,
    Genome,
    GenomeSyntaxError,
    GenomeValidationError,
    Input,
    Network,
    Neuron,
    RecurrentJumper,
    dumps,
    evaluate_reference,
    loads,
    problems,
    validate,
)
from eantlang.testing.strategies import genomes, input_sequences

# -- an independent evaluator, from the contract's words only ------------------------------


def _sigmoid(s: float) -> float:
    try:
        return 1.0 / (1.0 + math.exp(-s))
    except OverflowError:  # e^-s beyond float: s is hugely negative
        return 0.0


G = {
    "linear": lambda s: s,
    "sigmoid": _sigmoid,
    "tanh": math.tanh,
    # max(0, s); a NaN sum (inf - inf, from overflowing weights) stays NaN, as in IEEE
    # arithmetic, rather than Python's order-dependent max(0.0, nan) == 0.0.
    "relu": lambda s: s if math.isnan(s) else max(0.0, s),
    "gauss": lambda s: math.exp(-(s * s)),
}


class ContractNet:
    """One network evaluated as the contract's "Evaluation" section says, step by step.

    The tree is read left to right: a neuron starts a sub-genome of itself and its
    ``arity`` inputs; top-level neurons are the outputs, numbered left to right.
    """

    def __init__(self, genome: Genome) -> None:
        self.genes = genome.genes
        self.names = genome.inputs
        self.default = genome.activation
        self.children: list[list[int]] = [[] for _ in self.genes]
        self.outputs: list[int] = []
        open_: list[list[int]] = []  # [neuron index, inputs still missing]
        for i, gene in enumerate(self.genes):
            if open_:
                open_[-1][1] -= 1
                self.children[open_[-1][0]].append(i)
            else:
                assert isinstance(gene, Neuron), "the genome must be valid"
                self.outputs.append(i)
            if isinstance(gene, Neuron):
                open_.append([i, gene.arity])
            while open_ and open_[-1][1] == 0:
                open_.pop()
        assert not open_
        self.index = {g.id: i for i, g in enumerate(self.genes) if isinstance(g, Neuron)}
        self.reset()

    def reset(self) -> None:
        self.previous: dict[int, float] = {}  # neuron id -> o at the previous step

    def step(self, values) -> list[float]:
        if isinstance(values, dict):
            x = {name: float(values[name]) for name in self.names}
        else:
            assert len(values) == len(self.names)
            x = {name: float(v) for name, v in zip(self.names, values, strict=True)}
        o: dict[int, float] = {}

        def out(i: int) -> float:
            if i in o:
                return o[i]
            total = 0.0
            first = True
            for c in self.children[i]:
                gene = self.genes[c]
                if isinstance(gene, Neuron):
                    v = out(c) * gene.weight
                elif isinstance(gene, Input):
                    v = x[gene.name] * gene.weight
                elif isinstance(gene, Bias):
                    v = gene.weight
                elif isinstance(gene, ForwardJumper):
                    v = out(self.index[gene.source]) * gene.weight
                else:
                    v = self.previous.get(gene.source, 0.0) * gene.weight
                total = v if first else total + v
                first = False
            neuron = self.genes[i]
            o[i] = G[neuron.activation or self.default](total)
            return o[i]

        result = [out(i) * self.genes[i].weight for i in self.outputs]
        for i in self.index.values():
            out(i)
        self.previous = {self.genes[i].id: o[i] for i in self.index.values()}
        return result

    def run(self, steps) -> list[list[float]]:
        return [self.step(row) for row in steps]


def same(a: float, b: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)


def assert_same(ours, theirs) -> None:
    ours = np.asarray(ours, dtype=float).tolist()
    assert len(ours) == len(theirs)
    for t, (row, expected) in enumerate(zip(ours, theirs, strict=True)):
        assert len(row) == len(expected), t
        assert all(same(a, b) for a, b in zip(row, expected, strict=True)), (t, row, expected)


# -- genes ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "gene"),
    [
        ("N2/4=0.2", Neuron(2, 4, 0.2)),
        ("N7/1:tanh=-0.5", Neuron(7, 1, -0.5, "tanh")),
        ("N7/1:gauss", Neuron(7, 1, 1.0, "gauss")),
        ("Ix=0.1", Input("x", 0.1)),
        ("Itheta1", Input("theta1", 1.0)),
        ("I_a_9=2", Input("_a_9", 2.0)),
        ("B=0.3", Bias(0.3)),
        ("B", Bias(1.0)),
        ("JF3=0.3", ForwardJumper(3, 0.3)),
        ("JR0=0.2", RecurrentJumper(0, 0.2)),
        ("JR12", RecurrentJumper(12, 1.0)),
    ],
)
def test_each_gene_form_of_the_table(text, gene):
    # A neuron as the only gene's parent so that every gene kind stands in a valid genome.
    genome = loads(f"N99/1 {text}" if not text.startswith("N") else text)[0]
    assert gene in genome.genes


def _weight(text: str) -> float:
    return loads(f"N0/1 Ix={text}")[0].genes[1].weight


@pytest.mark.parametrize(
    ("text", "value"),
    [
        (".5", 0.5),
        ("-0.5", -0.5),
        ("-.5", -0.5),
        ("1e3", 1000.0),
        ("1E-3", 0.001),
        ("2e+2", 200.0),
        ("007", 7.0),
        ("0.1", 0.1),
        ("123456789.987654321", 123456789.987654321),
        ("-0", -0.0),
    ],
)
def test_weights_of_the_grammar(text, value):
    w = _weight(text)
    assert w == value and math.copysign(1.0, w) == math.copysign(1.0, value)


def test_an_omitted_weight_is_one():
    genome = loads("N0/2 Ix B")[0]
    assert [g.weight for g in genome.genes] == [1.0, 1.0, 1.0]


@pytest.mark.parametrize(
    "text",
    ["5.", "+1", "inf", "-inf", "nan", "NaN", "Infinity", "1e", "1.2.3", "0x10", "--1", "", "e3"],
)
def test_weights_outside_the_grammar_are_syntax_errors(text):
    with pytest.raises(GenomeSyntaxError) as info:
        loads(f"N0/1 Ix={text}", file="w.eant")
    err = info.value
    assert err.code == "syntax" and isinstance(err, eantlang.EantError)
    assert (err.line, err.column) == (1, 6)  # the offending gene
    assert [p.code for p in err.problems] == ["syntax"]


@pytest.mark.parametrize(
    "gene",
    [
        "N0",
        "N0/",
        "N/1",
        "N0/1:",
        "N0/1=0.5:tanh",
        "N0/-1",
        "I1x",
        "I",
        "Bx",
        "JX3",
        "JF",
        "JF-1",
        "JFa",
        "X3",
        "n0/1",
    ],
)
def test_malformed_genes_are_syntax_errors_at_the_gene(gene):
    with pytest.raises(GenomeSyntaxError) as info:
        loads(f"N5/2 B\n  {gene} B\n")
    assert (info.value.line, info.value.column) == (2, 3)


def test_ids_and_arities_are_decimal_integers_with_leading_zeros():
    genome = loads("N007/02 Ix JR0007")[0]
    assert genome.genes[0] == Neuron(7, 2)
    assert genome.genes[2] == RecurrentJumper(7)
    assert problems(genome) == []


def test_names_with_digits_and_underscores():
    genome = loads("N0/3 Itheta1 I_x I__9a")[0]
    assert genome.inputs == ("theta1", "_x", "__9a")


def test_names_that_spell_keywords_or_numbers_are_names():
    text = "genome inputs {\n  inputs inputs outputs genome nan inf\n  N0/2 Iinputs Inan\n}\n"
    genome = loads(text)[0]
    assert genome.name == "inputs"
    assert genome.inputs == ("inputs", "outputs", "genome", "nan", "inf")
    assert problems(genome) == []
    assert loads(dumps(genome)) == [genome]


def test_every_activation_of_the_list_is_known():
    for act in ("linear", "sigmoid", "tanh", "relu", "gauss"):
        assert problems(loads(f"N0/1:{act} Ix")[0]) == []
        assert problems(loads(f"genome g {{\n  activation {act}\n  N0/1 Ix\n}}\n")[0]) == []


def test_comments_run_to_the_end_of_the_line():
    genome = loads("N0/2 Ix # the first input\n  Iy=0.5# and N1/1 is no gene\n")[0]
    assert genome.genes == (Neuron(0, 2), Input("x"), Input("y", 0.5))


# -- files ---------------------------------------------------------------------------------


def test_the_contract_example_parses_as_stated(fig5_text):
    (genome,) = loads(fig5_text)
    assert genome.name == "fig5"
    assert genome.inputs == ("x", "y")
    assert genome.outputs == 1
    assert genome.activation == "linear"
    assert len(genome.genes) == 11  # genes span two lines
    assert validate(genome) is genome


def test_headers_in_any_order():
    a = loads("genome g {\n  inputs y x\n  outputs 1\n  activation tanh\n  N0/2 Ix Iy\n}\n")
    b = loads("genome g {\n  activation tanh\n  outputs 1\n  inputs y x\n  N0/2 Ix Iy\n}\n")
    c = loads("genome g {\n  outputs 1\n  inputs y x\n  activation tanh\n  N0/2 Ix Iy\n}\n")
    assert a == b == c
    assert a[0].inputs == ("y", "x") and a[0].activation == "tanh" and a[0].outputs == 1


@pytest.mark.parametrize("header", ["inputs x", "outputs 1", "activation tanh"])
def test_a_header_given_twice_is_a_syntax_error_on_the_second(header):
    text = f"genome g {{\n  {header}\n  {header}\n  N0/1 Ix\n}}\n"
    with pytest.raises(GenomeSyntaxError) as info:
        loads(text)
    assert (info.value.line, info.value.column) == (3, 3)


@pytest.mark.parametrize("header", ["inputs x", "outputs 1", "activation tanh"])
def test_a_header_after_the_genes_is_a_syntax_error(header):
    with pytest.raises(GenomeSyntaxError) as info:
        loads(f"genome g {{\n  N0/1 Ix\n  {header}\n}}\n")
    assert (info.value.line, info.value.column) == (3, 3)


def test_a_header_is_one_line():
    with pytest.raises(GenomeSyntaxError):
        loads("genome g {\n  outputs\n  1\n  N0/1 Ix\n}\n")
    with pytest.raises(GenomeSyntaxError):
        loads("genome g {\n  activation tanh relu\n  N0/1 Ix\n}\n")
    genome = loads("genome g {\n  inputs x y   # comment after the values\n  N0/1 Ix\n}\n")[0]
    assert genome.inputs == ("x", "y")


def test_headers_outside_a_block_are_syntax_errors():
    with pytest.raises(GenomeSyntaxError):
        loads("inputs x\nN0/1 Ix\n")


def test_several_blocks_with_unique_names():
    text = "genome a {\n  N0/1 Ix\n}\n\ngenome b {\n  inputs y z\n  N0/1:relu Iz\n}\n"
    a, b = loads(text)
    assert (a.name, a.inputs) == ("a", ("x",))
    assert (b.name, b.inputs, b.genes[0].activation) == ("b", ("y", "z"), "relu")


def test_block_names_are_unique_within_a_file():
    with pytest.raises(GenomeSyntaxError) as info:
        loads("genome a {\n  N0/1 Ix\n}\ngenome a {\n  N0/1 Ix\n}\n")
    assert info.value.line == 4


@pytest.mark.parametrize(
    "text",
    [
        "N0/1 Ix\ngenome b {\n  N0/1 Iy\n}\n",  # a bare list and a block
        "genome b {\n  N0/1 Iy\n}\nN0/1 Ix\n",  # a block and a bare list
        "genome {b} {\n  N0/1 Iy\n}\n",  # a name that is no name
        "genome 9b {\n  N0/1 Iy\n}\n",
        "genome b {\n  N0/1 Iy\n",  # unclosed
        "genome b \n  N0/1 Iy\n}\n",  # unopened
    ],
)
def test_file_shapes_outside_the_contract_are_syntax_errors(text):
    with pytest.raises(GenomeSyntaxError):
        loads(text)


def test_a_bare_gene_list_takes_its_inputs_from_its_input_genes():
    (genome,) = loads("N0/3 Iy Ix Iy")
    assert genome.name is None
    assert genome.inputs == ("y", "x")  # order of first appearance
    assert genome.activation == "linear"
    assert genome.outputs is None


def test_a_block_without_inputs_header_takes_its_inputs_from_its_genes():
    (genome,) = loads("genome g {\n  activation relu\n  N0/2 Ib N1/1 Ia\n}\n")
    assert genome.inputs == ("b", "a")


def test_genes_span_any_number_of_lines():
    one = loads("N0/3 Ix Iy B")
    many = loads("N0/3\n\nIx\n   # a comment line\n\tIy\n\n\nB\n")
    assert one == many


def test_an_empty_file_is_one_empty_genome():
    for text in ("", "\n\n", "# only a comment\n", "   \t\n"):
        (genome,) = loads(text, file="e.eant")
        found = problems(genome)
        assert [p.code for p in found] == ["empty"]
        assert (found[0].file, found[0].line, found[0].column) == ("e.eant", 1, 1)


def test_load_and_parse(fig5_text, tmp_path):
    path = tmp_path / "f.eant"
    path.write_text(fig5_text, encoding="utf-8")
    assert eantlang.load(path) == loads(fig5_text)
    assert eantlang.load(str(path)) == loads(fig5_text)
    assert eantlang.parse(fig5_text) == loads(fig5_text)[0]
    with pytest.raises(eantlang.EantError):
        eantlang.parse("genome a {\n N0/1 Ix\n}\ngenome b {\n N0/1 Ix\n}\n")


# -- structure: the integer-sum rule -------------------------------------------------------


def test_values_and_sums_of_figure_5(fig5_text):
    genome = loads(fig5_text)[0]
    values = [1 - g.arity if isinstance(g, Neuron) else 1 for g in genome.genes]
    assert values == [-1, -1, -1, 1, 1, 1, -3, 1, 1, 1, 1]
    assert sum(values) == 1


@given(genomes(max_neurons=6))
@settings(max_examples=40)
def test_sum_of_values_is_the_number_of_outputs(genome):
    values = [1 - g.arity if isinstance(g, Neuron) else 1 for g in genome.genes]
    assert sum(values) == len(ContractNet(genome).outputs)
    assert Network(genome).n_outputs == sum(values)


# -- validity: every problem code, at the offending gene -----------------------------------


@pytest.mark.parametrize(
    ("text", "code", "line", "column"),
    [
        ("", "empty", 1, 1),
        ("genome g {\n}\n", "empty", 1, 1),
        ("N0/2 Ix\n  N1/0\n", "arity", 2, 3),
        ("N0/2 N1/1 Ix\n  N1/1 Iy\n", "duplicate-id", 2, 3),
        ("N0/1 Ix\n  Iy\n", "orphan", 2, 3),
        ("Ix N0/1 Iy", "orphan", 1, 1),
        ("B N0/1 Iy", "orphan", 1, 1),
        ("N0/1 Ix JR0", "orphan", 1, 9),
        ("N0/1 Ix\n  N1/3 Ix Iy\n", "incomplete", 2, 3),
        ("genome g {\n  outputs 2\n  N0/1 Ix\n}\n", "outputs", 2, 3),
        ("genome g {\n  outputs 0\n  N0/1 Ix\n}\n", "outputs", 2, 3),
        ("N0/2 Ix\n  JR4\n", "unknown-source", 2, 3),
        ("N0/2 Ix\n  JF4\n", "unknown-source", 2, 3),
        ("N0/2 N1/2 Ix\n  JF2 N2/1 Iy\n", "forward-depth", 2, 3),  # source at the parent's depth
        ("N0/1 N1/1 JF0", "forward-depth", 1, 11),  # source shallower: a loop
        ("N0/1 N1/1 JF1", "forward-depth", 1, 11),  # its own parent
        ("N0/2 Ix\n  JF1\nN1/1 Iy\n", "forward-depth", 2, 3),  # another output
        ("genome g {\n  inputs x\n  N0/2 Ix\n    Iy\n}\n", "unknown-input", 4, 5),
        ("genome g {\n  inputs\n  N0/1 Ix\n}\n", "unknown-input", 3, 8),
        ("N0/1 N1/1:softmax Ix", "unknown-activation", 1, 6),
        ("genome g {\n  activation softmax\n  N0/1 Ix\n}\n", "unknown-activation", 2, 3),
        ("N0/1 Ix=1e999", "non-finite", 1, 6),
    ],
)
def test_each_problem_code_at_its_line_and_column(text, code, line, column):
    (genome,) = loads(text, file="p.eant")
    found = problems(genome)
    assert [p.code for p in found] == [code], [str(p) for p in found]
    p = found[0]
    assert (p.file, p.line, p.column) == ("p.eant", line, column)
    assert str(p).startswith(f"p.eant:{line}:{column}: error[{code}]: ")
    with pytest.raises(GenomeValidationError) as info:
        validate(genome)
    assert [q.code for q in info.value.problems] == [code]
    assert isinstance(info.value, eantlang.EantError)


def test_forward_jumpers_across_output_sub_networks_are_valid():
    # JF5 is read by N0 (depth 0) from N5 at depth 1 inside the second output.
    (genome,) = loads("N0/2 Ix JF5\nN1/1 N5/1 Iy\n")
    assert problems(genome) == []


def test_recurrent_jumpers_may_read_any_neuron():
    for text in ("N0/2 Ix JR0", "N0/1 N1/2 Ix JR0", "N0/2 Ix JR1\nN1/1 Iy", "N0/1 N1/1 JR1"):
        assert problems(loads(text)[0]) == [], text


def test_every_problem_is_reported_at_once():
    text = "genome g {\n  inputs x\n  outputs 3\n  N0/2 Iq JR9\n  N0/1:foo\n"
    (genome,) = loads(text + "}\n")
    codes = sorted(p.code for p in problems(genome))
    assert codes == sorted(
        [
            "unknown-input",
            "unknown-source",
            "duplicate-id",
            "unknown-activation",
            "incomplete",
            "outputs",
        ]
    )


def test_non_finite_weights_built_in_code():
    genome = Genome((Neuron(0, 1), Input("x", float("nan"))))
    assert [p.code for p in problems(genome)] == ["non-finite"]
    genome = Genome((Neuron(0, 1, float("inf")), Bias()))
    assert [p.code for p in problems(genome)] == ["non-finite"]


def test_arity_problem_built_in_code():
    assert "arity" in [p.code for p in problems(Genome((Neuron(0, 0),)))]
    assert "arity" in [p.code for p in problems(Genome((Neuron(0, -2), Bias())))]


def test_syntax_problems_carry_the_code_syntax():
    with pytest.raises(GenomeSyntaxError) as info:
        loads("N0/1 Ix\n  N1/1 Iy=+2\n", file="s.eant")
    assert str(info.value.problem).startswith("s.eant:2:8: error[syntax]: ")


# -- printing and parsing ------------------------------------------------------------------


@given(genomes(max_neurons=8))
@settings(max_examples=80)
def test_print_then_parse_gives_an_equal_genome(genome):
    text = dumps(genome)
    (back,) = loads(text)
    assert back == genome
    assert [g.weight for g in back.genes] == [g.weight for g in genome.genes]
    assert dumps(back) == text


@given(st.lists(genomes(max_neurons=4), min_size=2, max_size=3))
@settings(max_examples=30)
def test_several_named_genomes_round_trip(items):
    items = [g.replace(name=f"g{k}") for k, g in enumerate(items)]
    assert loads(dumps(items)) == items


@given(
    st.floats(allow_nan=False, allow_infinity=False)
    | st.sampled_from([0.1, 1 / 3, -0.0, 5e-324, 1.7976931348623157e308, 1e16, 1e-7, 2.5])
)
def test_weights_print_exactly_as_their_shortest_repr(w):
    genome = Genome((Neuron(0, 2, w), Input("x", w), Bias(w)))
    text = dumps(genome)
    back = loads(text)[0]
    assert [g.weight for g in back.genes] == [w, w, w]
    assert all(math.copysign(1, g.weight) == math.copysign(1, w) for g in back.genes)
    if w != 1.0:
        shown = text.split()[1].split("=")[1]
        assert float(shown) == w
        assert len(shown) <= len(repr(w))


def test_formatting_is_idempotent_on_the_contract_example(fig5_text):
    once = dumps(loads(fig5_text))
    assert dumps(loads(once)) == once
    assert loads(once) == loads(fig5_text)


def test_headers_survive_printing():
    text = (
        "genome g {\n  inputs z u x\n  outputs 2\n  activation sigmoid\n  N0/1 Ix\n  N1/1 Iz\n}\n"
    )
    (genome,) = loads(text)
    (back,) = loads(dumps(genome))
    assert back.inputs == ("z", "u", "x")  # an unused declared input and the header's order
    assert back.outputs == 2 and back.activation == "sigmoid"


# -- evaluation ----------------------------------------------------------------------------


def test_figure_5_worked_example(fig5_text):
    genome = loads(fig5_text)[0]
    expected = [[0.654], [0.68016]]
    assert_same(ContractNet(genome).run([[1, 1], [1, 1]]), expected)
    net = Network(genome)
    assert net.step([1.0, 1.0]).tolist() == pytest.approx([0.654], abs=1e-12)
    assert net.step([1.0, 1.0]).tolist() == pytest.approx([0.68016], abs=1e-12)
    assert_same(evaluate_reference(genome, [[1, 1], [1, 1]]), expected)


def test_figure_5_after_a_reset_starts_again(fig5_text):
    net = Network(loads(fig5_text)[0])
    net.step([1, 1])
    net.step([1, 1])
    net.reset()
    assert net.step([1, 1]).tolist() == pytest.approx([0.654], abs=1e-12)
    assert_same(net.run([[1, 1], [1, 1]], reset=True), [[0.654], [0.68016]])


def test_inputs_fed_in_header_order_not_gene_order():
    (genome,) = loads("genome g {\n  inputs y u x\n  N0/2 Ix=1 Iy=10\n}\n")
    assert Network(genome).step([1.0, 100.0, 2.0]).tolist() == [12.0]
    assert Network(genome).step({"x": 2.0, "y": 1.0, "u": 100.0}).tolist() == [12.0]
    assert evaluate_reference(genome, [[1.0, 100.0, 2.0]]).tolist() == [[12.0]]


def test_weights_of_each_input_kind():
    # input x*w, bias w, child neuron o*w, output o*w of the output neuron.
    (genome,) = loads("N0/3=2 Ix=3 B=0.5 N1/1=-1 Iy=4")
    assert Network(genome).step([1.0, 2.0]).tolist() == [2 * (3 * 1 + 0.5 - 1 * (4 * 2))]


def test_a_forward_jumper_uses_its_own_weight_not_the_sources():
    (genome,) = loads("N0/2 N1/1=100 Ix JF1=0.5")
    # o(N1) = x; N0 = 100*x + 0.5*x
    assert Network(genome).step([2.0]).tolist() == [201.0]


def test_a_recurrent_jumper_reads_the_previous_o_not_o_times_w():
    (genome,) = loads("N0/2=10 Ix JR0=0.5")
    # o1 = x1, out 10*o1; o2 = x2 + 0.5*o1, out 10*o2
    assert Network(genome).run([[1.0], [2.0], [0.0]]).tolist() == [[10.0], [25.0], [12.5]]


def test_recurrent_jumpers_are_zero_at_the_first_step():
    (genome,) = loads("N0/2:gauss Ix JR0=3")
    assert Network(genome).step([0.0]).tolist() == [1.0]


def test_recurrent_jumper_of_another_output_and_a_hidden_neuron():
    (genome,) = loads("N0/2 Ix JR1=2\nN1/2 N2/1 Iy JR2=-1\n")
    steps = [[1.0, 2.0], [3.0, -1.0], [0.5, 0.25], [0.0, 0.0]]
    theirs = ContractNet(genome).run(steps)
    assert_same(Network(genome).run(steps), theirs)
    assert_same(evaluate_reference(genome, steps), theirs)


def test_forward_jumper_across_output_sub_networks():
    (genome,) = loads("N0/2 Ix JF5=3\nN1/1=2 N5/1:tanh=7 Iy\n")
    steps = [[1.0, 0.3], [2.0, -0.7]]
    theirs = ContractNet(genome).run(steps)
    assert theirs[0] == [1.0 + 3 * math.tanh(0.3), 2 * 7 * math.tanh(0.3)]
    assert_same(Network(genome).run(steps), theirs)
    assert_same(evaluate_reference(genome, steps), theirs)


def test_outputs_are_numbered_left_to_right():
    (genome,) = loads("N5/1 Ix=1\nN0/1 Ix=2\nN3/1 Ix=3\n")
    assert Network(genome).step([1.0]).tolist() == [1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    ("act", "s", "value"),
    [
        ("linear", -2.5, -2.5),
        ("sigmoid", 0.0, 0.5),
        ("sigmoid", 1e6, 1.0),
        ("sigmoid", -1e6, 0.0),
        ("sigmoid", -800.0, 0.0),
        ("sigmoid", 2.0, 1 / (1 + math.exp(-2.0))),
        ("tanh", 0.7, math.tanh(0.7)),
        ("tanh", -1e6, -1.0),
        ("relu", -3.0, 0.0),
        ("relu", 3.0, 3.0),
        ("gauss", 0.0, 1.0),
        ("gauss", 1.5, math.exp(-2.25)),
        ("gauss", 1e200, 0.0),
        ("gauss", -1e200, 0.0),
    ],
)
def test_each_activation(act, s, value):
    (genome,) = loads(f"N0/1:{act} Ix")
    got = Network(genome).step([s]).tolist()[0]
    assert math.isclose(got, value, rel_tol=1e-12, abs_tol=1e-300)
    ref = evaluate_reference(genome, [[s]]).tolist()[0][0]
    assert math.isclose(ref, value, rel_tol=1e-12, abs_tol=1e-300)
    (by_default,) = loads(f"genome g {{\n  activation {act}\n  N0/1 Ix\n}}\n")
    assert Network(by_default).step([s]).tolist()[0] == got


def test_own_activation_beats_the_default():
    (genome,) = loads("genome g {\n  activation relu\n  N0/2:linear N1/1 Ix Ix\n}\n")
    # N1 uses relu (the default), N0 its own linear.
    assert Network(genome).step([-2.0]).tolist() == [0.0 + -2.0]


def test_huge_sums():
    (genome,) = loads("N0/3:sigmoid=2 N1/1:gauss Ix=1e200 N2/1:tanh Ix=1e300 Ix=1e300")
    steps = [[1e10], [-1e10], [0.0]]
    theirs = ContractNet(genome).run(steps)
    assert_same(Network(genome).run(steps), theirs)
    assert_same(evaluate_reference(genome, steps), theirs)


def test_unused_declared_inputs():
    (genome,) = loads("genome g {\n  inputs a b c\n  N0/1 Ib\n}\n")
    assert Network(genome).n_inputs == 3
    assert Network(genome).step([100.0, 2.0, 300.0]).tolist() == [2.0]
    with pytest.raises(eantlang.EantError):
        Network(genome).step([1.0, 2.0])


def test_networks_refuse_invalid_genomes():
    with pytest.raises(GenomeValidationError):
        Network(loads("N0/2 Ix")[0])
    with pytest.raises(GenomeValidationError):
        evaluate_reference(loads("N0/1 JF0")[0], [[]])


@given(st.data())
@settings(max_examples=120)
def test_random_genomes_agree_with_the_contract_evaluator(data):
    genome = data.draw(genomes(max_neurons=8, max_outputs=3))
    steps = data.draw(input_sequences(genome, min_steps=1, max_steps=5)).tolist()
    theirs = ContractNet(genome).run(steps)
    assert_same(Network(genome).run(steps), theirs)
    assert_same(evaluate_reference(genome, steps), theirs)
    # Step by step, and with inputs mapped by name.
    net = Network(genome)
    by_name = [dict(zip(genome.inputs, row, strict=True)) for row in steps]
    assert_same([net.step(row) for row in by_name], theirs)
    # Carried state: a fresh evaluator on the same steps agrees after a reset.
    net.reset()
    assert_same(net.run(steps), theirs)
    # Two rows at once (a batch), and two copies of the weights (a population), each row
    # with its own recurrent state, give the same outputs as one network.
    shape = (len(steps), 1, len(genome.inputs))
    rows = np.repeat(np.asarray(steps, dtype=float).reshape(shape), 2, axis=1)
    batch = Network(genome).run(rows)
    population = Network(genome, weights=np.stack([genome.weights] * 2)).run(rows)
    for k in (0, 1):
        assert_same(batch[:, k, :], theirs)
        assert_same(population[:, k, :], theirs)


@given(st.data())
@settings(max_examples=30)
def test_random_genomes_with_big_weights(data):
    big = st.sampled_from([1e3, -1e3, 1e150, -1e150, 40.0, -40.0, 0.0, 1.0])
    genome = data.draw(genomes(max_neurons=6, weight=big))
    steps = data.draw(input_sequences(genome, min_steps=2, max_steps=4, bound=50.0)).tolist()
    theirs = ContractNet(genome).run(steps)
    assert_same(evaluate_reference(genome, steps), theirs)
    assert_same(Network(genome).run(steps), theirs)
