"""The parser: the grammar's edge cases, positions, error messages, and that arbitrary text
only ever raises the language's own errors (contract: docs/language.md)."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

import eantlang
from eantlang import (
    Bias,
    FileError,
    ForwardJumper,
    Genome,
    GenomeSyntaxError,
    GenomeValidationError,
    Input,
    Neuron,
    RecurrentJumper,
    SelectionError,
)
from eantlang.testing.strategies import genome_texts


def syntax_error(text):
    with pytest.raises(GenomeSyntaxError) as info:
        eantlang.loads(text, file="t.eant")
    return info.value


# -- genes -------------------------------------------------------------------------------------


def test_every_gene_kind_and_its_parts():
    (g,) = eantlang.loads("N12/3:tanh=-0.5 Itheta_1=.25 B=1e-3 JF12=2E+2 JR0\n")
    assert g.genes == (
        Neuron(12, 3, -0.5, "tanh"),
        Input("theta_1", 0.25),
        Bias(0.001),
        ForwardJumper(12, 200.0),
        RecurrentJumper(0),
    )
    assert all(type(x.weight) is float for x in g.genes)


@pytest.mark.parametrize(
    "weight, value",
    [
        ("0", 0.0),
        ("-0", -0.0),
        ("12", 12.0),
        ("1.5", 1.5),
        (".5", 0.5),
        ("-.5", -0.5),
        ("1e3", 1000.0),
        ("1E-3", 0.001),
        ("2.5e+2", 250.0),
        ("0.1", 0.1),
    ],
)
def test_weight_forms(weight, value):
    (g,) = eantlang.loads(f"N0/1 Ix={weight}")
    assert g.genes[1].weight == value


def test_omitted_weight_is_one():
    (g,) = eantlang.loads("N0/2 Ix B")
    assert [x.weight for x in g.genes] == [1.0, 1.0, 1.0]


@pytest.mark.parametrize(
    "gene",
    [
        "N0",
        "N0/",
        "N/2",
        "Nx/2",
        "N0/2:",
        "N0/2:1x",
        "N0/-1",
        "N0/2=",
        "N0/2=1.",
        "N0/2=+1",
        "N0/2=1e",
        "N0/2=inf",
        "N0/2=nan",
        "N0/2=0x1",
        "I",
        "I1x",
        "Ix=",
        "B=",
        "Bx",
        "JF",
        "JFx",
        "JX1",
        "J1",
        "JR-1",
        "N0/2=1=2",
        "n0/2",
        "b",
    ],
)
def test_malformed_genes_are_syntax_errors(gene):
    err = syntax_error(f"N9/3 Iy {gene} Iz\n")
    assert (err.line, err.column) == (1, 9)
    assert repr(gene) in err.message


def test_genes_must_be_separated():
    err = syntax_error("N0/2Ix Iy")
    assert (err.line, err.column) == (1, 1)
    assert err.message.startswith("invalid gene 'N0/2Ix': a neuron is N<id>/<arity>")
    err = syntax_error("N0/2 IxIy B=0.5B")
    assert (err.line, err.column) == (1, 11)
    assert "'B=0.5B'" in err.message


def test_white_space_tabs_crlf_bom_and_comments():
    text = (
        "\ufeff# a file with everything\r\n"
        "genome a {\t# open\r\n"
        "\tinputs\tx  y # names\r\n"
        "\r\n"
        "  # a comment line among the genes\r\n"
        "\tN0/2\fIx # x\r\n"
        "\t\tIy=2\r\n"
        "}  # done\r\n"
    )
    (g,) = eantlang.loads(text)
    assert g.name == "a" and g.inputs == ("x", "y")
    assert g.genes == (Neuron(0, 2), Input("x"), Input("y", 2.0))
    assert [g.position(i) for i in range(3)] == [(6, 2), (6, 7), (7, 3)]
    # The BOM is not a column: the first line's columns are as an editor shows them.
    (h,) = eantlang.loads("\ufeffN0/1 Ix")
    assert h.position(1) == (1, 6)


def test_comments_anywhere_and_a_comment_right_after_a_gene():
    (g,) = eantlang.loads("#c\n#c\nN0/1#c\n#c\nIx#c")
    assert g.genes == (Neuron(0, 1), Input("x"))


@pytest.mark.parametrize("char", ["\u00a0", "\v", "\u2028", "é", "\x00"])
def test_foreign_characters_are_pointed_at(char):
    err = syntax_error(f"N0/2 Ix{char}Iy")
    assert (err.line, err.column) == (1, 8)
    assert f"U+{ord(char):04X}" in err.message


# -- files, blocks, headers --------------------------------------------------------------------


def test_bare_list_derives_inputs_in_order_of_first_appearance():
    (g,) = eantlang.loads("N0/4 Iy Ix Iy B")
    assert g.name is None and g.inputs == ("y", "x") and g.activation == "linear"
    assert g.outputs is None


def test_headers_in_any_order_each_at_most_once():
    text = "genome a {\n  activation tanh\n  outputs 1\n  inputs y x z\n  N0/1 Ix\n}\n"
    (g,) = eantlang.loads(text)
    assert (g.activation, g.outputs, g.inputs) == ("tanh", 1, ("y", "x", "z"))
    assert g.source.header("outputs") == (3, 3)
    err = syntax_error("genome a {\n  outputs 1\n  inputs x\n  outputs 1\n  N0/1 Ix\n}\n")
    assert (err.line, err.column) == (4, 3)
    assert "header 'outputs' given twice" in err.message


def test_headers_only_before_the_genes():
    err = syntax_error("genome a {\n  N0/1 Ix\n  inputs x\n}\n")
    assert (err.line, err.column) == (3, 3)
    assert "header 'inputs' after the genes" in err.message


def test_headers_only_in_blocks():
    err = syntax_error("inputs x\nN0/1 Ix\n")
    assert (err.line, err.column) == (1, 1)
    assert "outside a genome block" in err.message


def test_a_header_is_one_line():
    err = syntax_error("genome a {\n  outputs\n  1\n  N0/1 Ix\n}\n")
    assert (err.line, err.column) == (2, 10)
    assert err.message == "unexpected end of line; expected an integer"
    err = syntax_error("genome a { inputs x N0/1 Ix }")
    assert (err.line, err.column) == (1, 21)
    assert "unexpected 'N0/1'" in err.message
    assert "header runs to the end of its line" in err.message


def test_inputs_with_zero_names_declares_none():
    (g,) = eantlang.loads("genome a {\n  inputs\n  N0/1 B\n}\n")
    assert g.inputs == ()
    assert eantlang.problems(g) == []


def test_an_input_declared_twice():
    err = syntax_error("genome a {\n  inputs x y x\n  N0/1 Ix\n}\n")
    assert (err.line, err.column) == (2, 14)
    assert "'x' is declared twice" in err.message


def test_keywords_can_be_names():
    text = "genome genome {\n  inputs inputs outputs activation genome\n  N0/1 Iinputs\n}\n"
    (g,) = eantlang.loads(text)
    assert g.name == "genome" and g.inputs == ("inputs", "outputs", "activation", "genome")
    (h,) = eantlang.loads("genome N0 {\n  N0/1 IN0\n}\n")
    assert h.name == "N0"


def test_several_blocks_and_their_positions():
    text = "genome a {\n  N0/1 Ix\n}\n\ngenome b { N0/1 Iy }\n"
    a, b = eantlang.loads(text, file="two.eant")
    assert (a.name, b.name) == ("a", "b")
    assert (b.source.line, b.source.column, b.source.end_line, b.source.end_column) == (5, 1, 5, 20)
    assert b.source.file == "two.eant" and b.position(1) == (5, 17)


def test_block_names_are_unique():
    err = syntax_error("genome a { N0/1 Ix }\ngenome b { N0/1 Ix }\ngenome a { N0/1 Ix }\n")
    assert (err.line, err.column) == (3, 8)
    assert "second genome named 'a'" in err.message


def test_unnamed_blocks_are_an_extension_and_may_repeat():
    a, b = eantlang.loads("genome {\n  outputs 1\n  N0/1 Ix\n}\ngenome { N0/1 Iy }\n")
    assert a.name is None and a.outputs == 1 and b.name is None
    with pytest.raises(SelectionError, match="expected exactly one genome but the text holds 2"):
        eantlang.parse("genome {\n  N0/1 Ix\n}\ngenome { N0/1 Iy }\n")


def test_bare_list_and_blocks_do_not_mix():
    err = syntax_error("N0/1 Ix\ngenome a { N0/1 Ix }\n")
    assert (err.line, err.column) == (2, 1) and "after a bare gene list" in err.message
    err = syntax_error("genome a { N0/1 Ix }\nN0/1 Ix\n")
    assert (err.line, err.column) == (2, 1) and "outside a genome block" in err.message


def test_unclosed_block_and_stray_braces():
    err = syntax_error("genome a {\n  N0/1 Ix\n")
    assert (err.line, err.column) == (2, 10)
    assert err.message == "unexpected end of file; expected '}'"
    err = syntax_error("N0/1 Ix }")
    assert (err.line, err.column) == (1, 9)
    assert err.message.startswith("unexpected '}'")
    err = syntax_error("genome a {{ N0/1 Ix }")
    assert (err.line, err.column) == (1, 11)


def test_empty_and_comment_only_texts_are_one_empty_genome():
    for text in ("", "\n\n", "# nothing\n  # at all\n", "\ufeff"):
        (g,) = eantlang.loads(text)
        assert g.genes == () and g.inputs == ()


def test_error_text_has_the_caret_under_the_column():
    err = syntax_error("genome a {\n\tN0/1 Ix $\n}\n")
    assert (err.line, err.column) == (2, 10)
    assert str(err).splitlines() == [
        "t.eant:2:10: error[syntax]: unexpected '$'; expected '}', a gene or end of line",
        "     N0/1 Ix $",
        "             ^",
    ]


# -- the API: loads, load, parse, select --------------------------------------------------------


def test_parse_takes_exactly_one_genome():
    g = eantlang.parse("genome a {\n  N0/1 Ix\n}\n")
    assert g.name == "a"
    with pytest.raises(SelectionError) as info:
        eantlang.parse("genome a { N0/1 Ix }\ngenome b { N0/1 Ix }\n")
    assert "2" in str(info.value) and "'a', 'b'" in str(info.value)
    assert isinstance(info.value, ValueError)
    assert eantlang.parse("").genes == ()  # one (empty) genome: check reports `empty`


def test_select_by_name():
    gs = eantlang.loads("genome a { N0/1 Ix }\ngenome b { N0/1 Iy }\n")
    assert eantlang.select(gs, "b").inputs == ("y",)
    with pytest.raises(SelectionError, match=r"no genome named 'c'.*'a', 'b'"):
        eantlang.select(gs, "c")


def test_loads_rejects_what_is_no_text():
    with pytest.raises(TypeError, match="text="):
        eantlang.loads(b"N0/1 Ix")


def test_load_reads_files_and_names_them(write_file, tmp_path):
    path = write_file("g.eant", "N0/1 Ix\n")
    (g,) = eantlang.load(path)
    assert g.source.file == path
    with pytest.raises(FileError, match="no such file"):
        eantlang.load(tmp_path / "missing.eant")
    with pytest.raises(FileError, match="is a directory"):
        eantlang.load(tmp_path)
    bad = write_file("bad.eant", b"N0/1 Ix\n# caf\xe9\n")
    with pytest.raises(FileError, match=r"bad.eant:2: not UTF-8"):
        eantlang.load(bad)
    with pytest.raises(GenomeSyntaxError) as info:
        eantlang.load(write_file("s.eant", "N0/1 $"))
    assert info.value.file.endswith("s.eant")


def test_grammar_ships_as_package_data():
    from eantlang.language.parser import grammar_text

    assert "GENE:" in grammar_text()


# -- size: no recursion anywhere -------------------------------------------------------------


def test_chain_of_100000_neurons():
    n = 100_000
    text = " ".join(f"N{i}/1" for i in range(n)) + " Ix\n"
    (g,) = eantlang.loads(text)
    assert len(g) == n + 1 and g.structure.depth[n] == n
    eantlang.validate(g)
    assert eantlang.loads(eantlang.dumps(g)) == [g]


def test_genome_of_100000_genes_in_a_block():
    n = 100_000
    genes = " ".join(f"Ix={i}" for i in range(n - 1))
    text = f"genome wide {{\n  inputs x\n  N0/{n - 1}\n  {genes}\n}}\n"
    (g,) = eantlang.loads(text)
    assert len(g) == n and g.genes[-1].weight == n - 2
    eantlang.validate(g)
    assert eantlang.loads(eantlang.dumps(g)) == [g]


# -- arbitrary text only ever raises the language's errors ------------------------------------


def parse_and_validate(text):
    """loads then validate: only GenomeSyntaxError or GenomeValidationError may escape."""
    try:
        genomes = eantlang.loads(text)
    except GenomeSyntaxError as err:
        lines = text.split("\n")
        assert 1 <= err.line <= len(lines)
        assert 1 <= err.column <= len(lines[err.line - 1].removeprefix("\ufeff")) + 1
        assert err.message and "\n" not in err.message
        return None
    for genome in genomes:
        try:
            eantlang.validate(genome)
        except GenomeValidationError as err:
            assert err.problems
            for p in err.problems:
                assert p.line is not None and p.column is not None
    return genomes


ALPHABET = "NIBJFR/:=.-+eE0123456789xyz_ \t\n\r#{}genomeinputsoutputsactivation\u00a0"


@given(st.text())
def test_random_text_raises_only_language_errors(text):
    parse_and_validate(text)


@given(st.text(alphabet=ALPHABET, max_size=80))
def test_random_language_like_text_raises_only_language_errors(text):
    parse_and_validate(text)


@st.composite
def mutated_texts(draw):
    text = draw(genome_texts(max_genomes=2))
    for _ in range(draw(st.integers(1, 4))):
        pos = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["insert", "delete", "replace", "duplicate", "swap"]))
        char = draw(st.sampled_from(ALPHABET) | st.characters())
        if op == "insert":
            text = text[:pos] + char + text[pos:]
        elif op == "delete":
            text = text[:pos] + text[pos + 1 :]
        elif op == "replace":
            text = text[:pos] + char + text[pos + 1 :]
        elif op == "duplicate":
            stop = draw(st.integers(pos, min(len(text), pos + 12)))
            text = text[:stop] + text[pos:stop] + text[stop:]
        elif pos + 1 < len(text):
            text = text[:pos] + text[pos + 1] + text[pos] + text[pos + 2 :]
    return text


@given(mutated_texts())
def test_mutated_valid_texts_raise_only_language_errors(text):
    genomes = parse_and_validate(text)
    if genomes is not None and all(not eantlang.problems(g) for g in genomes):
        # Whatever still parses and is valid prints and reads back the same.
        assert eantlang.loads(eantlang.dumps(genomes)) == genomes


@given(genome_texts(max_genomes=3))
def test_generated_texts_parse_to_valid_genomes(text):
    genomes = eantlang.loads(text)
    assert all(isinstance(g, Genome) and eantlang.problems(g) == [] for g in genomes)
