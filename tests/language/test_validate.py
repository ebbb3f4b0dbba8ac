"""The validator: every problem code of the contract, with its line and column, and the
derived structure against an independent prefix-sum oracle (seed paper, figure 5)."""

import itertools
import math
import re
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import eantlang
from eantlang import (
    Bias,
    ForwardJumper,
    Genome,
    GenomeSyntaxError,
    GenomeValidationError,
    Input,
    Neuron,
    Problem,
    RecurrentJumper,
)
from eantlang.language.validate import CODES
from eantlang.model import Structure
from eantlang.testing.strategies import genomes

ROOT = Path(__file__).resolve().parents[2]


def only(text, code):
    """The problems of the one genome of ``text``, all of which must have ``code``."""
    (genome,) = eantlang.loads(text, file="t.eant")
    found = eantlang.problems(genome)
    assert found, f"no problem found in {text!r}"
    assert {p.code for p in found} == {code}, [str(p) for p in found]
    return found


def where(problem):
    return problem.line, problem.column


# -- one test per problem code, each with its line and column ---------------------------------


def test_empty_block_is_reported_at_its_genome_keyword():
    (p,) = only("# nothing yet\n\n  genome a {\n  }\n", "empty")
    assert where(p) == (3, 3)
    assert p.file == "t.eant"
    assert str(p) == "t.eant:3:3: error[empty]: genome 'a' has no genes"


def test_empty_text_is_an_empty_genome_at_1_1():
    (p,) = only("", "empty")
    assert where(p) == (1, 1)
    (p,) = only("# only a comment\n", "empty")
    assert where(p) == (1, 1)


def test_arity_below_one():
    (p,) = only("N0/2 N1/0 Ix\n", "arity")
    assert where(p) == (1, 6)
    assert p.index == 1
    assert "N1" in p.message and "arity 0" in p.message and "at least 1" in p.message


def test_duplicate_id_points_at_the_second_neuron_and_names_the_first():
    (p,) = only("N0/2 Ix\n  N0/1 Iy\n", "duplicate-id")
    assert where(p) == (2, 3)
    assert "id 0" in p.message and "first at 1:1" in p.message


def test_orphan_each_top_level_terminal():
    found = only("N0/1 Ix\nIy B\n", "orphan")
    assert [where(p) for p in found] == [(2, 1), (2, 4)]
    assert "Iy" in found[0].message and "B" in found[1].message


def test_incomplete_names_every_neuron_left_open():
    (p,) = only("N0/2\n  Ix\n", "incomplete")
    assert where(p) == (1, 1)
    assert "N0" in p.message and "1 of 2" in p.message
    found = only("N0/2 N1/2 Ix\n", "incomplete")
    assert [where(p) for p in found] == [(1, 1), (1, 6)]
    assert all("1 of 2" in p.message for p in found)


def test_outputs_is_reported_at_the_header():
    text = "genome a {\n  inputs x\n  outputs 2\n  N0/1 Ix\n}\n"
    (p,) = only(text, "outputs")
    assert where(p) == (3, 3)
    assert p.message == "genome 'a' declares 2 outputs but has 1 output neuron"


def test_unknown_source():
    (p,) = only("N0/2 Ix\n JR5=0.1\n", "unknown-source")
    assert where(p) == (2, 2)
    assert "JR5" in p.message and "5" in p.message
    (p,) = only("N0/2 Ix JF7\n", "unknown-source")
    assert where(p) == (1, 9)


def test_forward_depth_source_not_deeper_than_the_parent():
    # JF0 feeds N1 (depth 1) from N0 (depth 0).
    (p,) = only("N0/2 N1/1 JF0 Ix\n", "forward-depth")
    assert where(p) == (1, 11)
    assert "N1" in p.message and "N0" in p.message and "deeper" in p.message
    # A self-loop is no deeper either; a source one level down is fine.
    only("N0/2 N1/1 JF1 Ix\n", "forward-depth")
    (genome,) = eantlang.loads("N0/2 N1/1 Ix JF1\n")
    assert eantlang.problems(genome) == []


def test_unknown_input_only_against_a_declared_header():
    text = "genome a {\n  inputs x\n  N0/2 Ix Iz\n}\n"
    (p,) = only(text, "unknown-input")
    assert where(p) == (3, 11)
    assert "'z'" in p.message and "x" in p.message
    # No header: the inputs are derived from the genes, so none is unknown.
    (genome,) = eantlang.loads("genome a {\n  N0/2 Ix Iz\n}\n")
    assert genome.inputs == ("x", "z") and eantlang.problems(genome) == []
    # An `inputs` header with no names declares none.
    found = only("genome a {\n  inputs\n  N0/2 Ix Iy\n}\n", "unknown-input")
    assert [where(p) for p in found] == [(3, 8), (3, 11)]


def test_unknown_activation_of_a_neuron_and_of_the_header():
    (p,) = only("N0/1:softmax Ix\n", "unknown-activation")
    assert where(p) == (1, 1)
    assert "'softmax'" in p.message and "sigmoid" in p.message
    (p,) = only("genome a {\n  activation step\n  N0/1 Ix\n}\n", "unknown-activation")
    assert where(p) == (2, 3)
    assert "'step'" in p.message


@pytest.mark.parametrize("weight", ["1e999", "-1e999", "123e400"])
def test_non_finite_from_text(weight):
    (p,) = only(f"N0/1 Ix={weight}\n", "non-finite")
    assert where(p) == (1, 6)
    assert "Ix" in p.message and "inf" in p.message


def test_non_finite_built_in_code_carries_the_gene_index():
    genome = Genome((Neuron(0, 2), Input("x", math.nan), Bias(-math.inf)))
    found = eantlang.problems(genome)
    assert [(p.code, p.index, p.line) for p in found] == [
        ("non-finite", 1, None),
        ("non-finite", 2, None),
    ]
    assert str(found[0]).startswith("<genome>:gene 1: error[non-finite]: ")


def test_syntax_errors_carry_line_column_and_a_caret():
    with pytest.raises(GenomeSyntaxError) as info:
        eantlang.loads("genome a {\n  N0/2Ix Iy\n}\n", file="t.eant")
    err = info.value
    assert (err.line, err.column, err.file) == (2, 3, "t.eant")
    assert err.problem.code == "syntax" and err.problems == [err.problem]
    assert str(err.problem).startswith("t.eant:2:3: error[syntax]: invalid gene 'N0/2Ix'")
    assert err.context == "      N0/2Ix Iy\n      ^"
    assert isinstance(err, ValueError) and isinstance(err, eantlang.EantError)


def test_an_integer_of_more_digits_than_eantlang_reads_is_too_long():
    # 4,300 digits are read; one more is a problem of the gene, at the gene.
    ok = "9" * 4300
    assert eantlang.problems(eantlang.parse(f"N{ok}/1 Ix")) == []
    with pytest.raises(GenomeSyntaxError) as info:
        eantlang.loads(f"genome a {{\n  N0/2 Ix JF{ok}9\n}}\n", file="t.eant")
    err = info.value
    assert (err.line, err.column, err.file) == (2, 11, "t.eant")
    assert err.problem.code == "too-long" and "4,301 digits" in err.message
    assert str(err.problem).startswith("t.eant:2:11: error[too-long]: the target of gene 'JF")


def test_every_code_of_the_contract_is_tested_here():
    # The docs' table of codes, the records (eantlang.language.codes), this file's tests.
    text = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    table = text.split("| code | problem |", 1)[1].split("\n\n", 1)[0]
    assert tuple(re.findall(r"^\| `([a-z-]+)` \|", table, flags=re.M)) == CODES
    source = Path(__file__).read_text(encoding="utf-8")
    tested = set(re.findall(r'only\(.*, "([a-z-]+)"\)', source))
    tested |= set(re.findall(r'err\.problem\.code == "([a-z-]+)"', source))
    assert tested == set(CODES)


# -- several problems, ordering, validate() ---------------------------------------------------


def test_all_problems_are_collected_in_source_order():
    text = "genome a {\n  inputs x\n  outputs 3\n  N0/2:wavy Iq JR9\n  N0/1 JF0\n  B\n}\n"
    (genome,) = eantlang.loads(text, file="f")
    got = [(p.code, p.line, p.column) for p in eantlang.problems(genome)]
    assert got == [
        ("outputs", 3, 3),
        ("unknown-activation", 4, 3),
        ("unknown-input", 4, 13),
        ("unknown-source", 4, 16),
        ("duplicate-id", 5, 3),
        ("forward-depth", 5, 8),  # JF0 reads the first N0, at depth 0 like its parent
        ("orphan", 6, 3),
    ]
    with pytest.raises(GenomeValidationError) as info:
        eantlang.validate(genome)
    assert [p.code for p in info.value.problems] == [c for c, _, _ in got]
    assert "invalid genome 'a' (7 problems)" in str(info.value)
    assert "f:6:3: error[orphan]" in str(info.value)


def test_validate_returns_a_valid_genome():
    (genome,) = eantlang.loads("N0/1 Ix")
    assert eantlang.validate(genome) is genome
    assert genome.is_valid


def test_problems_of_a_genome_built_in_code():
    genome = Genome((Neuron(0, 2), Input("x"), ForwardJumper(0), Input("y")), inputs=("x",))
    found = eantlang.problems(genome)
    assert [(p.code, p.index) for p in found] == [
        ("forward-depth", 2),
        ("unknown-input", 3),
        ("orphan", 3),
    ]
    assert all(p.line is None and p.file is None for p in found)


def test_code_built_genome_with_headers_reports_at_the_genome():
    genome = Genome((Neuron(0, 1), Bias()), outputs=2, activation="step")
    codes = [(p.code, p.index, str(p).split(":")[0]) for p in eantlang.problems(genome)]
    assert ("outputs", None, "<genome>") in codes
    assert ("unknown-activation", None, "<genome>") in codes


def test_problems_rejects_what_is_no_genome():
    with pytest.raises(TypeError, match="genome="):
        eantlang.problems("N0/1 Ix")


def test_problem_location_forms():
    assert Problem("empty", "m").location() == "<genome>"
    assert Problem("empty", "m", 3).location() == "<genome>:gene 3"
    assert Problem("empty", "m", None, 2, 5, "a.eant").location() == "a.eant:2:5"


# -- the derived structure against the prefix-sum definitions ---------------------------------


def oracle(genes):
    """Structure from the integer values alone (contract, "the integer-sum rule").

    ``S[k]`` is the sum of the values of genes ``0..k-1``.  Gene ``i``'s sub-genome ends at
    the first ``e > i`` with ``S[e] - S[i] == 1`` (``len`` if none: left incomplete); its
    parent is the innermost neuron whose sub-genome holds it; its depth is the number of
    neurons whose sub-genomes hold it.  Quadratic on purpose: nothing shared with the
    stack-based implementation.
    """
    values = [1 - g.arity if type(g) is Neuron else 1 for g in genes]
    n = len(values)
    sums = [0]
    for v in values:
        sums.append(sums[-1] + v)
    end = []
    for i in range(n):
        e = next((e for e in range(i + 1, n + 1) if sums[e] - sums[i] == 1), n)
        end.append(e)
    parent, depth = [], []
    for i in range(n):
        holders = [j for j in range(i) if end[j] > i]
        parent.append(holders[-1] if holders else None)
        if holders:
            depth.append(len(holders))
        else:
            depth.append(0 if type(genes[i]) is Neuron else None)
    neuron = [type(g) is Neuron for g in genes]
    outputs = [i for i in range(n) if parent[i] is None and neuron[i]]
    orphans = [i for i in range(n) if parent[i] is None and not neuron[i]]
    incomplete = [
        i for i in range(n) if neuron[i] and genes[i].arity >= 1 and sums[end[i]] - sums[i] != 1
    ]
    children = [[k for k in range(n) if parent[k] == i] for i in range(n)]
    return values, sums, end, parent, depth, outputs, orphans, incomplete, children


def agree(genes):
    s = Structure.of(genes)
    values, _, end, parent, depth, outputs, orphans, incomplete, children = oracle(genes)
    assert list(s.end) == end
    assert list(s.parent) == parent
    assert list(s.depth) == depth
    assert list(s.outputs) == outputs
    assert list(s.orphans) == orphans
    assert list(s.incomplete) == incomplete
    assert [list(c) for c in s.children] == children
    assert tuple(values) == Genome(genes).values


any_gene = st.one_of(
    st.builds(Neuron, st.integers(0, 5), st.integers(0, 3)),
    st.builds(Input, st.sampled_from("xyz")),
    st.builds(Bias),
    st.builds(ForwardJumper, st.integers(0, 5)),
    st.builds(RecurrentJumper, st.integers(0, 5)),
)


@given(st.lists(any_gene, max_size=30))
def test_structure_of_any_gene_list_agrees_with_the_prefix_sums(genes):
    agree(tuple(genes))


@given(genomes(max_neurons=10, max_outputs=3))
def test_valid_genomes_obey_the_sum_rule(genome):
    genes = genome.genes
    values, sums, *_ = oracle(genes)
    s = genome.structure
    agree(genes)
    # Every sub-genome sums to exactly 1; the genome to the number of outputs.
    for i in range(len(genes)):
        assert sum(values[i : s.end[i]]) == 1
    assert sums[-1] == genome.n_outputs == len(s.outputs)
    # Outputs tile the genome; children tile their parent's sub-genome.
    starts = [*s.outputs, len(genes)]
    assert starts[0] == 0 and all(s.end[a] == b for a, b in itertools.pairwise(starts))
    for i, kids in enumerate(s.children):
        if kids:
            assert kids[0] == i + 1 and s.end[kids[-1]] == s.end[i]
            assert all(s.end[a] == b for a, b in itertools.pairwise(kids))
            assert len(kids) == genes[i].arity
    for i, p in enumerate(s.parent):
        if p is not None:
            assert p < i < s.end[i] <= s.end[p]
            assert s.depth[i] == s.depth[p] + 1
        else:
            assert s.depth[i] == 0
    assert s.orphans == () and s.incomplete == ()


def test_figure_5_structure():
    (genome,) = eantlang.load("examples/fig5.eant")
    assert list(genome.values) == [-1, -1, -1, 1, 1, 1, -3, 1, 1, 1, 1]
    s = genome.structure
    assert s.parent == (None, 0, 1, 2, 2, 1, 0, 6, 6, 6, 6)
    assert s.depth == (0, 1, 2, 3, 3, 2, 1, 2, 2, 2, 2)
    assert s.end == (11, 6, 5, 4, 5, 6, 11, 8, 9, 10, 11)
    assert s.children[0] == (1, 6) and s.children[1] == (2, 5) and s.children[6] == (7, 8, 9, 10)
    assert s.outputs == (0,) and s.neurons == {0: 0, 1: 1, 3: 2, 2: 6}
    running = [sum(genome.values[: k + 1]) for k in range(len(genome))]
    assert running == [-1, -2, -3, -2, -1, 0, -3, -2, -1, 0, 1]
    assert eantlang.problems(genome) == []


def test_deep_and_long_genomes_validate_without_recursion():
    n = 100_000
    chain = Genome((*(Neuron(i, 1) for i in range(n)), Input("x")))
    assert eantlang.problems(chain) == []
    assert chain.structure.depth[-1] == n
    open_chain = Genome(tuple(Neuron(i, 1) for i in range(n)))
    found = eantlang.problems(open_chain)
    assert len(found) == n and {p.code for p in found} == {"incomplete"}
    wide = Genome((Neuron(0, n - 1), *(Input("x") for _ in range(n - 1))))
    assert len(wide) == n and eantlang.problems(wide) == []
