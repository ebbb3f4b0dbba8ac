"""What the language server answers, without the protocol (eantlang.lsp.analysis)."""

from __future__ import annotations

import math

import pytest

from eantlang.cli import main
from eantlang.lsp.analysis import Analysis, Span

TWO = """\
genome a {
  N0/2 N1/1 Ix JR1
}
genome b {
  inputs x y
  N1/2:sigmoid=2 B=0.5 JR1
}
"""


def test_jumps_and_references_stay_in_their_block():
    a = Analysis(TWO)
    assert a.definition(2, 16) == Span(2, 8, 12)  # JR1 of a -> N1/1 of a
    assert a.definition(6, 24) == Span(6, 3, 17)  # JR1 of b -> N1/2:sigmoid=2 of b
    assert a.references(2, 8) == [Span(2, 8, 12), Span(2, 16, 19)]
    assert a.references(2, 8, declaration=False) == [Span(2, 16, 19)]
    assert a.definition(2, 3) is None and a.definition(1, 1) is None


def test_navigation_works_on_text_that_does_not_parse():
    a = Analysis("N0/2 N1/1 Ix JR1 $\n")
    assert a.diagnostics[0].code == "syntax" and not a.genomes
    assert a.definition(1, 15) == Span(1, 6, 10)
    assert a.hover(1, 15)[0].endswith("(the text does not parse)")


def test_rename_changes_the_neuron_and_every_jumper_to_it():
    a = Analysis(TWO)
    assert a.rename_target(2, 17) == Span(2, 18, 19)
    assert a.rename(2, 17, "N5") == [(Span(2, 9, 10), "5"), (Span(2, 18, 19), "5")]
    with pytest.raises(ValueError, match="already exists"):
        a.rename(2, 17, "0")
    with pytest.raises(ValueError, match="non-negative integer"):
        a.rename(2, 17, "N-1")
    with pytest.raises(ValueError, match="no neuron"):
        a.rename(2, 14, "3")  # Ix


def test_hover_gives_the_value_on_zero_inputs():
    text, span = Analysis(TWO).hover(6, 3)
    assert span == Span(6, 3, 17)
    o = 1 / (1 + math.exp(-0.5))  # sigmoid(B=0.5 + JR1 * 0)
    assert f"o = {o:.6g}" in text and "activation `sigmoid`" in text and "value −1" in text
    assert "output 0 of the network" in text
    text, _ = Analysis(TWO).hover(6, 24)
    assert "**recurrent jumper** `JR1`" in text and "previous step's output of `N1`" in text


def test_completion():
    a = Analysis("genome g {\n  inputs x y\n  N0/2:s Ix JF\n}\n")
    assert [c.label for c in a.completions(3, 9)] == ["N0/2:sigmoid"]
    assert [c.label for c in a.completions(3, 15)] == ["JF0"]
    assert [c.label for c in a.completions(3, 11)] == ["Ix", "Iy"]
    assert [c.label for c in a.completions(3, 12)] == ["Ix"]
    b = Analysis("genome g {\n  activation \n  N0/1 Ix\n}\n")
    assert [c.label for c in b.completions(2, 14)] == ["linear", "sigmoid", "tanh", "relu", "gauss"]
    assert [c.label for c in Analysis("genome g {\n  in\n}\n").completions(2, 5)] == ["inputs"]


def test_symbols_nest_the_tree_and_cope_with_deep_chains():
    (a, b) = Analysis(TWO).symbols()
    assert (a.name, b.name) == ("a", "b")
    assert a.span == Span(1, 1, 2, 3)
    assert [c.name for c in a.children] == ["N0"] and a.children[0].children[0].name == "N1"
    n = 3000
    chain = " ".join(f"N{k}/1" for k in range(n)) + " Ix\n"
    (top,) = Analysis(chain).symbols()
    depth, node = 0, top
    while node.children:
        node, depth = node.children[0], depth + 1
    assert depth == n


def test_semantic_tokens_cover_every_gene_part():
    kinds = [k for *_, k in Analysis(TWO).semantic_tokens()]
    for kind in ("keyword", "block", "neuron", "arity", "input", "recurrent", "bias", "weight"):
        assert kind in kinds


def test_eant_lsp_without_pygls_says_how_to_install(capsys, monkeypatch):
    import eantlang.lsp

    monkeypatch.setattr(eantlang.lsp, "available", lambda: False)
    assert main(["lsp"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'eantlang[lsp]'" in err


def test_hover_on_headers():
    a = Analysis("genome g {\n  inputs x y\n  outputs 2\n  N0/1 Ix\n}\n")
    assert a.hover(3, 11)[0] == "the genome has 1 output neuron: `N0` (line 4, column 3)"
    assert a.hover(2, 12)[0].endswith("0: `x`, 1: `y`")
    assert "`gauss`" in Analysis("genome g {\n  activation relu\n  N0/1 Ix\n}\n").hover(2, 15)[0]
    assert a.hover(4, 12) is None  # past the last gene
